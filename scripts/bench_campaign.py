#!/usr/bin/env python3
"""Speed of a campaign on a local Dask cluster against the same runs one after another (issue 14).

    python scripts/bench_campaign.py [--workers 2] [--duration 300] [--out bench_campaign.json] [--quick]

The study: the three aircraft x wind speeds 3 and 6 m/s x wind from 0, 90, 180 and 270 deg
(24 runs), each a ``simulate`` flight of ``--duration`` s with the cable and station keeping
(the defaults of ``simulate`` in wind). Both measurements in this one process run:

* ``serial``: every run by ``flighttow.campaign.run_point`` (what a worker executes), one after
  another in this process;
* ``campaign``: ``run_campaign`` on a new LocalCluster of ``--workers`` process workers, the
  cluster's start and the results' writing included (into a fresh temporary folder).

Target: campaign wall time <= 0.6 x serial wall time with 2 workers. Also checks that both gave
the same JSON run for run (wall times and paths aside) and records the load average before and
after (the machine is shared: under the kernel's per-session CPU share, other users' load takes
the second core from the cluster as well) and the CPU time the runs used in each case. ``--quick``: 6 runs of 60 s, to try the script.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

TARGET_RATIO = 0.6


def study(duration_s: float, quick: bool) -> dict:
    """The benchmark's spec as the TOML's dict."""
    grid = {"aircraft": ["orion", "light", "fighter"], "wind_speed": [3.0, 6.0], "wind_from_deg": [0, 90, 180, 270]}
    if quick:
        grid = {"aircraft": ["orion", "light", "fighter"], "wind_speed": [3.0], "wind_from_deg": [0, 180]}
    return {"campaign": {"name": "bench"}, "base": {"duration": duration_s}, "grid": grid}


def _load() -> list:
    return [round(x, 2) for x in os.getloadavg()]


def main(argv=None) -> int:
    """Run both measurements; print the table; write the JSON."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=2, help="local cluster's worker processes")
    p.add_argument("--duration", type=float, default=300.0, metavar="S", help="simulated time of each run, s")
    p.add_argument("--out", default="bench_campaign.json", metavar="FILE", help="JSON output")
    p.add_argument("--quick", action="store_true", help="6 runs of 60 s instead of 24 of --duration")
    a = p.parse_args(argv)
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    from flighttow.campaign import ResultStore, parse_spec, run_campaign, run_point
    from flighttow.campaign.runner import deterministic_part

    spec = parse_spec(study(60.0 if a.quick else a.duration, a.quick))
    load_before = _load()
    t0 = time.perf_counter()
    serial = {r.run_id: run_point(r.params) for r in spec.runs}
    serial_s = time.perf_counter() - t0
    load_mid = _load()
    with tempfile.TemporaryDirectory() as tmp:
        t1 = time.perf_counter()
        res = run_campaign(spec, out_dir=tmp, workers=a.workers, plots=False, show_progress=False)
        campaign_s = time.perf_counter() - t1
        rows = {r["run_id"]: r for r in ResultStore(Path(tmp) / "results").read()}
    same = all(rows[k]["status"] == v["status"]
               and deterministic_part(rows[k]["result"]) == deterministic_part(v.get("result"))
               for k, v in serial.items())
    ratio = campaign_s / serial_s
    out = {"runs": len(spec.runs), "duration_s": spec.runs[0].params["duration"], "workers": a.workers,
           "serial_wall_s": serial_s, "campaign_wall_s": campaign_s, "ratio": ratio, "target_ratio": TARGET_RATIO,
           "met": ratio <= TARGET_RATIO, "same_results": same,
           "statuses": {s: res[s] for s in ("ok", "failed", "refused")}, "lost": len(res["lost"]),
           "loadavg_before": load_before, "loadavg_between": load_mid, "loadavg_after": _load(), "cpus": os.cpu_count(),
           "serial_cpu_s": sum(v["cpu_s"] for v in serial.values()),
           "campaign_worker_cpu_s": sum(r["cpu_s"] for r in rows.values()),
           "per_run_serial_wall_s": {k: v["wall_s"] for k, v in serial.items()},
           "per_run_campaign_wall_s": {k: r["wall_s"] for k, r in rows.items()}}
    print(f"{'case':<28}{'runs':>6}{'wall, s':>10}{'run CPU, s':>12}")
    print(f"{'serial (one process)':<28}{out['runs']:>6}{serial_s:>10.1f}{out['serial_cpu_s']:>12.1f}")
    print(f"{f'campaign ({a.workers} workers)':<28}{out['runs']:>6}{campaign_s:>10.1f}{out['campaign_worker_cpu_s']:>12.1f}")
    print(f"ratio {ratio:.3f} (target <= {TARGET_RATIO}: {'met' if out['met'] else 'MISSED'}); same results run for run: "
          f"{same}; statuses {out['statuses']}; load average before/between/after {load_before} {load_mid} {out['loadavg_after']}")
    Path(a.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {a.out}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
