#!/usr/bin/env python3
"""Real-time factor of JSBSim + orbit autopilot, without and with the cable, one core.

    python scripts/bench_flight.py [--aircraft light] [--duration 300] [--repeat 3]
                                   [--cable-masses 200] [--cable-duration 200] [--wind 0]

Pins the process to one core (``os.sched_setaffinity``). Prints one JSON line per case:

* ``"case": "no cable"`` per aircraft: the flight loop's real-time factor (simulated s / wall s
  of the loop: JSBSim steps, state conversion, autopilot, recording) and the whole ``fly``
  call's (including model loading and the start on the orbit). Target (issue 4): >= 150x.
* ``"case": "cable"`` per aircraft: the same loop with the lumped-mass cable (``CableTow``,
  ``--cable-masses`` nodes, the default orbit's 1 mm Spectra, 3000 m) co-simulated; the
  ``simulate`` command's flight (its loop is this ``fly`` call; the equilibrium start and the
  plots are outside the loop and reported separately as ``start_s``). Target (issue 5): >= 50x at
  n = 200. ``--wind M_S`` adds a steady wind from the west (the wind code path). ``--sensors``:
  the autopilot on the truth (``ideal``), on the default simulated sensors and their estimator
  (``realistic``, what ``simulate`` flies by default; issue 17) or one line each (``both``, default).

The best of ``--repeat`` runs is reported (other processes on the machine only ever slow a run
down), with the loop's CPU-time real-time factor (simulated s / CPU s of this process: what one
uncontended core achieves, robust against other load on the machine) beside the wall one.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from flighttow.flight.autopilot import OrbitCommand  # noqa: E402
from flighttow.flight.cosim import FlightSetup, fly  # noqa: E402
from flighttow.specs import aircraft  # noqa: E402

ORBITS = {"orion": (501.71, 0.2120, 1921.2), "light": (229.17, 0.2327, 2868.6), "fighter": (608.07, 0.1926, 1505.6)}


def main(argv=None) -> int:
    """Run the benchmark and print one JSON line per aircraft."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--aircraft", nargs="*", default=list(ORBITS))
    p.add_argument("--duration", type=float, default=300.0)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--cable-masses", type=int, default=200, help="n of the with-cable case (0: skip it)")
    p.add_argument("--cable-duration", type=float, default=200.0)
    p.add_argument("--cable-aircraft", nargs="*", default=["light"])
    p.add_argument("--wind", type=float, default=0.0, help="steady wind from the west, m/s, in the with-cable case")
    p.add_argument("--no-nocable", action="store_true", help="skip the cases without the cable")
    p.add_argument("--sensors", choices=("ideal", "realistic", "both"), default="both", help="the with-cable case's sensors")
    args = p.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})  # one core
    fly(FlightSetup(aircraft("light"), OrbitCommand((0, 0), 229.17, 2868.6, 53.3), duration_s=2.0), progress=False)  # warm-up
    for name in [] if args.no_nocable else args.aircraft:
        r, w, h = ORBITS[name]
        best_loop = best_total = best_cpu = float("inf")
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            rec = fly(FlightSetup(aircraft(name), OrbitCommand((0, 0), r, h, w * r), duration_s=args.duration), progress=False)
            best_total = min(best_total, time.perf_counter() - t0)
            best_loop = min(best_loop, rec.meta["wall_s"])
            best_cpu = min(best_cpu, rec.meta["cpu_s"])
        print(json.dumps({"case": "no cable", "aircraft": name, "duration_s": args.duration, "loop_wall_s": round(best_loop, 3),
                          "loop_realtime_factor": round(args.duration / best_loop, 1), "total_wall_s": round(best_total, 3),
                          "total_realtime_factor": round(args.duration / best_total, 1),
                          "loop_cpu_s": round(best_cpu, 3), "cpu_realtime_factor": round(args.duration / best_cpu, 1)}))
    if args.cable_masses > 0:
        for name in args.cable_aircraft:
            for mode in ("ideal", "realistic") if args.sensors == "both" else (args.sensors,):
                bench_cable(name, args.cable_masses, args.cable_duration, args.repeat, args.wind, mode)
    return 0


def bench_cable(name: str, n: int, duration: float, repeat: int, wind: float, sensors: str = "ideal") -> None:
    """The with-cable case: simulate's flight (default orbit, CableTow with n masses) on ``sensors``."""
    from flighttow.flight.sensors import sensor_spec
    from flighttow.flight.orbit_plan import cable_start, default_orbit
    from flighttow.flight.cable_load import CableTow
    from flighttow.flight.cosim import wind_from
    from flighttow.specs import CableSpec, DrogueSpec

    ac = aircraft(name)
    drogue = DrogueSpec()
    orb = default_orbit(name, 0.05, CableSpec(n_masses=n), drogue)
    cable = CableSpec(n_masses=n, diameter_m=orb["diameter_mm"] * 1e-3 if orb["diameter_mm"] else 1e-3)
    r, w = orb["radius_m"], orb["omega_rad_s"]
    t0 = time.perf_counter()
    eq, off = cable_start(ac, cable, drogue, r, w, 0.0)
    start_s = time.perf_counter() - t0
    cmd = OrbitCommand((0.0, 0.0), r, eq.towpoint_altitude_m - off[2], w * r, 1)
    wind_enu = wind_from(wind, 270.0) if wind > 0 else None
    kw = {} if wind_enu is None else {"wind_enu_m_s": wind_enu}
    kw["sensors"] = sensor_spec(ideal=sensors == "ideal")
    # warm-up (numba kernels compiled or loaded from their cache)
    load_kw = {k: v for k, v in kw.items() if k != "sensors"}
    fly(FlightSetup(ac, cmd, duration_s=1.0, **kw), CableTow(eq, cmd.centre_enu_m, 1, **load_kw), progress=False)
    best_loop = best_cpu = float("inf")
    substeps = None
    for _ in range(repeat):
        load = CableTow(eq, cmd.centre_enu_m, 1, **load_kw)
        rec = fly(FlightSetup(ac, cmd, duration_s=duration, **kw), load, progress=False)
        best_loop = min(best_loop, rec.meta["wall_s"])
        best_cpu = min(best_cpu, rec.meta["cpu_s"])
        substeps = round(rec.meta["dt_s"] * rec.meta["control_every"] / load.integ.substep_s)
    print(json.dumps({"case": "cable", "aircraft": name, "sensors": sensors, "masses": n, "wind_m_s": wind, "duration_s": duration,
                      "cable_substeps_per_control_step": substeps, "start_s": round(start_s, 3),
                      "loop_wall_s": round(best_loop, 3), "wall_realtime_factor": round(duration / best_loop, 1),
                      "loop_cpu_s": round(best_cpu, 3), "cpu_realtime_factor": round(duration / best_cpu, 1),
                      "target_realtime_factor": 50.0, "meets_target": duration / best_cpu >= 50.0}))


if __name__ == "__main__":
    sys.exit(main())
