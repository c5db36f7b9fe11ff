#!/usr/bin/env python3
"""Speed of station keeping in wind (issue 10 targets), one core.

    python scripts/bench_wind.py [--aircraft light] [--wind 5] [--duration 600] [--out bench_wind.json]

Pins the process to one core and prints a table, then writes the JSON:

* ``compensation``: the compensated path for the aircraft's default orbit (periodic states at
  n = 200, centre and altitude onto the target: ``flight.orbit_plan.compensated_orbit``, the
  pre-flight design of ``simulate`` in wind);
* ``flight``: ``simulate``'s compensated flight (``fly_mission``) for ``--duration`` s: the flight
  loop's real-time factor (target >= 50x) and the whole call's wall time;
* ``design``: ``optimize --wind-speed`` (``wind_optimum.optimize_in_wind``, all four freedom
  stages, re-solved at n = 200). Target: <= 5 min.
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


def main(argv=None) -> int:
    """Run the three cases; print the table; write the JSON."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--aircraft", default="light", help="aircraft preset")
    p.add_argument("--wind", type=float, default=5.0, metavar="M_S", help="wind speed from the west, m/s")
    p.add_argument("--duration", type=float, default=600.0, metavar="S", help="simulated time of the flight case, s")
    p.add_argument("--out", default="bench_wind.json", metavar="FILE", help="JSON output")
    p.add_argument("--no-design", action="store_true", help="skip the design case")
    a = p.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from flighttow import Mission, fly_mission
    from flighttow.flight.cosim import wind_from
    from flighttow.specs import CableSpec, DrogueSpec, aircraft
    from flighttow.wind_optimum import optimize_in_wind

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        fly_mission(Mission(aircraft=a.aircraft, duration_s=5.0, masses=20, wind_speed_m_s=a.wind, wind_from_deg=270.0,
                            out_dir=tmp, plots=False))  # compile the kernels
        t0 = time.perf_counter()
        res = fly_mission(Mission(aircraft=a.aircraft, duration_s=a.duration, wind_speed_m_s=a.wind, wind_from_deg=270.0,
                                  out_dir=tmp, plots=False))
        total = time.perf_counter() - t0
    sk = res.station_keeping
    rows.append({"case": "compensation", "aircraft": a.aircraft, "wall_s": sk["design_s"],
                 "periodic_solves": len(sk["design"]), "target_s": None})
    loop = res.record.meta["wall_s"]
    rows.append({"case": "flight", "aircraft": a.aircraft, "duration_s": a.duration, "loop_wall_s": loop,
                 "realtime_factor": a.duration / loop, "call_wall_s": total, "target_realtime_factor": 50.0})
    if not a.no_design:
        t0 = time.perf_counter()
        d = optimize_in_wind(aircraft(a.aircraft), CableSpec(), DrogueSpec(), wind_from(a.wind, 270.0))
        rows.append({"case": "design", "aircraft": a.aircraft, "wall_s": time.perf_counter() - t0, "feasible": d.feasible,
                     "evaluations": sum(s.evaluations for s in d.stages), "target_s": 300.0})
    print(f"{'case':<14} {'wall, s':>9} {'real-time factor':>17}  notes")
    for r in rows:
        rtf = f"{r['realtime_factor']:.1f}" if "realtime_factor" in r else "-"
        wall = r.get("wall_s", r.get("loop_wall_s"))
        note = {"compensation": f"{r.get('periodic_solves')} periodic solves at n = 200",
                "flight": f"{r.get('duration_s', 0):.0f} s simulated (target >= 50x)",
                "design": f"{r.get('evaluations')} evaluations (target <= 300 s)"}[r["case"]]
        print(f"{r['case']:<14} {wall:>9.1f} {rtf:>17}  {note}")
    Path(a.out).write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
