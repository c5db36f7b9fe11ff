"""Cost of writing records while ``simulate`` flies (issue 11): the streamed tlog and the checkpoints.

One process, the light aircraft's default orbit (cable n = 200 unless ``--masses``), ``--duration``
simulated seconds, three variants interleaved ``--repeats`` times so that other load on the
machine hits them alike:

* ``none``: no records (the flight loop alone);
* ``tlog``: ``--tlog`` streamed from the loop (``records.FlightTelemetry``), checkpoints off;
* ``checkpoints``: ``--tlog --rrd`` with a checkpoint (``flight_partial.npz`` and the rrd of the
  record so far) every ``--checkpoint-s`` seconds of wall time.

First the telemetry encoding alone (a synthetic orbit at 10 Hz): one state at a time, as for a
live link, against batches of 50, as for a tlog alone. Then per variant: the best flight-loop wall time (``record.meta["wall_s"]``) and its overhead
against ``none``, and the number of checkpoints written. The table goes to stdout, the numbers to
``--out`` (JSON).

Usage: python scripts/bench_streaming.py [--duration 300] [--masses 200] [--repeats 3] [--checkpoint-s 2]
       [--out bench_streaming.json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing


def fly_once(variant: str, duration_s: float, masses: int, checkpoint_s: float, folder: Path) -> dict:
    """One flight of ``variant``; returns its loop wall time and the checkpoints written."""
    from flighttow.flight import mission as ms
    from flighttow.records import RecordOptions

    rec_opts = RecordOptions()
    if variant in ("tlog", "checkpoints"):
        rec_opts = RecordOptions(tlog=str(folder / f"{variant}.tlog"),
                                 rrd=str(folder / f"{variant}.rrd") if variant == "checkpoints" else None)
    ms.CHECKPOINT_WALL_S = checkpoint_s if variant == "checkpoints" else 1e9
    counts = []
    original = ms._FlightMonitor.checkpoint

    def counting(self, partial):
        original(self, partial)
        counts.append(1)

    ms._FlightMonitor.checkpoint = counting
    try:
        m = ms.Mission(aircraft="light", duration_s=duration_s, masses=masses, out_dir=str(folder / variant),
                       records=rec_opts, plots=False)
        orb, cable, drogue, eq, steq, setup, load, comp, keeper = ms._prepare(m)
        settings = ms._run_settings(m, setup, cable, drogue, eq, comp)
        rec, _ = ms._fly(m, setup, load, False, keeper, settings)
    finally:
        ms._FlightMonitor.checkpoint = original
    return {"loop_wall_s": float(rec.meta["wall_s"]), "checkpoints": len(counts)}


def encode_costs(duration_s: float, repeats: int) -> dict:
    """Best wall time to encode a ``duration_s`` synthetic orbit at 10 Hz one state at a time
    (``TelemetryStream.push``, the live path) and in batches of 50 (``take`` + ``encode``, the tlog path)."""
    import numpy as np

    from flighttow.geodesy import LocalFrame
    from flighttow.records import mavlink
    from flighttow.records.synthetic import orbit_record

    rec = orbit_record(duration_s=duration_s, rate_hz=10.0)
    state = dict(pos_enu_m=rec.pos_enu_m, vel_enu_m_s=rec.vel_enu_m_s, euler_rad=rec.euler_rad,
                 rates_b_rad_s=rec.rates_b_rad_s, airspeed_m_s=rec.airspeed_m_s, throttle=rec.throttle,
                 tension_n=np.linalg.norm(rec.tow_force_enu_n, axis=1), drogue_enu_m=rec.drogue_enu_m)
    new = lambda: mavlink.TelemetryStream(LocalFrame(rec.lat0_deg, rec.lon0_deg, 0.0), start_unix_s=1.7e9)  # noqa: E731
    one, batch = [], []
    for _ in range(repeats):
        st, t0 = new(), time.perf_counter()
        for k in range(rec.n_samples):
            st.push(float(rec.t_s[k]), **{n: v[k] for n, v in state.items()})
        one.append(time.perf_counter() - t0)
        st, t0 = new(), time.perf_counter()
        for a in range(0, rec.n_samples, 50):
            sl = slice(a, a + 50)
            for t in rec.t_s[sl]:
                st.take(float(t))
            st.encode(rec.t_s[sl], **{n: v[sl] for n, v in state.items()})
        batch.append(time.perf_counter() - t0)
    return {"samples": rec.n_samples, "one_at_a_time_s": min(one), "batches_of_50_s": min(batch)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=300.0, help="simulated seconds")
    ap.add_argument("--masses", type=int, default=200, help="cable lumped masses")
    ap.add_argument("--repeats", type=int, default=3, help="rounds of the three variants (best of)")
    ap.add_argument("--checkpoint-s", type=float, default=2.0, help="wall seconds between checkpoints")
    ap.add_argument("--out", default="bench_streaming.json", help="JSON output file")
    a = ap.parse_args(argv)
    enc = encode_costs(a.duration, a.repeats)
    variants = ("none", "tlog", "checkpoints")
    runs = {v: [] for v in variants}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(a.repeats):
            for v in variants:
                runs[v].append(fly_once(v, a.duration, a.masses, a.checkpoint_s, Path(tmp)))
    best = {v: min(r["loop_wall_s"] for r in runs[v]) for v in variants}
    result = {"duration_s": a.duration, "masses": a.masses, "checkpoint_s": a.checkpoint_s, "repeats": a.repeats,
              "load_average": os.getloadavg()[0], "time": time.strftime("%Y-%m-%d %H:%M:%S"),
              "encoding": enc, "runs": runs, "best_loop_wall_s": best,
              "overhead": {v: best[v] / best["none"] - 1.0 for v in variants}}
    print(f"telemetry encoding, {enc['samples']} samples at 10 Hz (best of {a.repeats}): one state at a time "
          f"{enc['one_at_a_time_s']:.3f} s (live path), batches of 50 {enc['batches_of_50_s']:.3f} s (tlog path)")
    print(f"simulate --aircraft light --duration {a.duration:g} --masses {a.masses} (flight loop, best of {a.repeats})")
    print(f"  {'variant':<12} {'loop wall, s':>12} {'overhead':>9} {'checkpoints':>12}")
    for v in variants:
        print(f"  {v:<12} {best[v]:>12.2f} {100 * result['overhead'][v]:>8.1f}% "
              f"{max(r['checkpoints'] for r in runs[v]):>12d}")
    with open(a.out, "w") as f:
        json.dump(result, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
