"""Closed-loop limits of the default towed orbit on the sensors, beside the ideal-sensor run, against the GPS noise.

For each aircraft: one ``flighttow simulate`` flight (``fly_mission``, default orbit, calm, the
cable) on the truth (``--ideal-sensors``) and one per GPS noise level (``--gps-noise``: the sigma
of the slowly varying position error per horizontal axis, m; the other sensors at their
defaults), and the deviations the acceptance of issue 17 names: the mean radius against the
commanded (limit 1 %), the largest altitude deviation (5 m), the wind-axis bank against the trim at
the flown orbit (1 deg), the tow tension (3 %) and the drogue radius (10 %) against the
equilibrium at the flown orbit (the drogue's circle about its own centre,
``flighttow.flight.orbit_centre``); beside them the drogue's mean radius about the commanded target
(what the validation read before: it mixes the GPS's drift of the orbit into the radius), how far
the flown orbit's centre and the drogue circle's centre lie from the target (mean and largest over
the window: what a user flying for the target sees), the drogue's excursion radius and the loop's
real-time factor by wall and by CPU time (``cosim.fly``'s ``cpu_s``: robust to the other load on
the machine).

    python scripts/sensor_sweep.py [--aircraft light orion fighter] [--noise 0 0.5 1.0 1.7 3.0]
                                   [--duration 600] [--seed 1] [--json sensor_sweep.json]

Prints the table and writes the JSON (one row per flight). Columns: ``r@tgt %`` the drogue's mean
radius about the target against the equilibrium's, ``ctr m`` the flown centre's distance from the
target (mean/largest), ``drogue ctr m`` the drogue circle's centre's (mean/largest).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile

LIMITS = {"radius_pct": 1.0, "altitude_m": 5.0, "bank_deg": 1.0, "tension_pct": 3.0, "drogue_radius_pct": 10.0}


def row(aircraft: str, duration: float, seed: int, noise: float | None) -> dict:
    """One flight's deviations (``noise`` None: the ideal sensors)."""
    from flighttow.flight.mission import Mission, fly_mission

    with tempfile.TemporaryDirectory() as out:
        m = Mission(aircraft=aircraft, duration_s=duration, plots=False, out_dir=out, ideal_sensors=noise is None,
                    sensor_seed=seed, gps_noise_m=noise)
        result = fly_mission(m, progress=False)
        res = result.as_dict()
    s = res["steady"]
    d = res["drogue"]

    def rel(k):
        return 100.0 * (s[k]["flown"] - s[k]["predicted"]) / s[k]["predicted"]

    out = {"aircraft": aircraft, "sensors": "ideal" if noise is None else "realistic", "gps_noise_m": noise, "seed": seed,
           "duration_s": duration, "radius_pct": 100.0 * res["deviations"]["radius_rel"],
           "altitude_m": res["deviations"]["altitude_max_m"], "bank_deg": s["bank_deg"]["flown"] - s["bank_deg"]["predicted"],
           "tension_pct": rel("tow_tension_n"), "drogue_radius_pct": rel("drogue_radius_m"),
           "drogue_radius_m": s["drogue_radius_m"]["flown"], "drogue_excursion_m": res["drogue"]["excursion_radius_m"],
           "drogue_about_target_pct": 100.0 * (d["radius_about_target_m"] / s["drogue_radius_m"]["predicted"] - 1.0),
           "flown_centre_offset_mean_m": d["flown_centre_offset_mean_m"],
           "flown_centre_offset_max_m": d["flown_centre_offset_max_m"],
           "drogue_centre_offset_mean_m": d["centre_offset_mean_m"], "drogue_centre_offset_max_m": d["centre_offset_max_m"],
           "airspeed_m_s": s["airspeed_m_s"]["flown"], "realtime_factor": res["realtime_factor"],
           "cpu_realtime_factor": duration / result.record.meta["cpu_s"], "settled": res["settling"]["settled"]}
    out["meets"] = all(abs(out[k]) <= lim for k, lim in LIMITS.items())
    return out


def main(argv=None) -> int:
    """Fly the sweep, print the table, write the JSON."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--aircraft", nargs="+", default=["light", "orion", "fighter"])
    p.add_argument("--noise", nargs="+", type=float, default=[0.0, 0.5, 1.0, 1.7, 3.0], metavar="M")
    p.add_argument("--duration", type=float, default=600.0)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--json", default="sensor_sweep.json")
    a = p.parse_args(argv)
    rows = []
    head = (f"{'aircraft':<8} {'sensors':<9} {'gps m':>6} {'radius %':>9} {'alt m':>6} {'bank deg':>9} {'T %':>7} "
            f"{'drogue r %':>10} {'drogue m':>8} {'r@tgt %':>8} {'ctr m':>11} {'drogue ctr m':>12} {'excurs m':>8} "
            f"{'x real':>6} {'x cpu':>6} meets settled")
    print(head)
    for ac in a.aircraft:
        for noise in [None] + list(a.noise):
            r = row(ac, a.duration, a.seed, noise)
            rows.append(r)
            print(f"{ac:<8} {r['sensors']:<9} {'-' if noise is None else f'{noise:g}':>6} {r['radius_pct']:+9.3f} "
                  f"{r['altitude_m']:6.2f} {r['bank_deg']:+9.3f} {r['tension_pct']:+7.2f} {r['drogue_radius_pct']:+10.1f} "
                  f"{r['drogue_radius_m']:8.2f} {r['drogue_about_target_pct']:+8.1f} "
                  f"{r['flown_centre_offset_mean_m']:5.2f}/{r['flown_centre_offset_max_m']:5.2f} "
                  f"{r['drogue_centre_offset_mean_m']:6.2f}/{r['drogue_centre_offset_max_m']:5.2f} "
                  f"{r['drogue_excursion_m']:8.2f} {r['realtime_factor']:6.0f} {r['cpu_realtime_factor']:6.0f} "
                  f"{'yes' if r['meets'] else 'NO':<5} {'yes' if r['settled'] else 'NO'}", flush=True)
    with open(a.json, "w") as f:
        json.dump({"limits": LIMITS, "rows": rows}, f, indent=1)
    print(f"written {a.json}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
