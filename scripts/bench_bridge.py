#!/usr/bin/env python
"""The cable's Python bridge in ``simulate``, layer by layer (issue 12, cable bridge).

Flies the light aircraft 20 s (``--ideal-sensors``) once to capture the first ``--steps`` control
steps' tow point path and the ``CableTow`` at the start (a deep copy), then replays that path
``--repeats`` times on fresh copies and times, by CPU (``time.process_time``), per control step:
the compiled kernel alone (``cable.implicit.advance_implicit_kernel`` with the integrator's own
arguments), ``ImplicitCableIntegrator.advance`` (the kernel plus its Python wrapper) and
``CableTow.step`` (plus the breaking check and the node history). The differences are the bridge's
Python. Also ``timeit`` of the flight loop's per-step JSBSim calls (``state``, ``set_controls``,
``set_tow_force_enu``, ``cosim.towpoint_state``, one control step of JSBSim). Best of the repeats;
prints a table, writes JSON (``--out``, default bench_bridge.json).

Usage: python scripts/bench_bridge.py [--steps 1200] [--repeats 5]
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import sys
import time
import timeit

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from flighttow import Mission, fly_mission  # noqa: E402
from flighttow.cable import implicit  # noqa: E402
from flighttow.flight import cable_load  # noqa: E402
from flighttow.flight.cosim import towpoint_state  # noqa: E402
from flighttow.flight.jsbsim_fdm import JSBSimAircraft  # noqa: E402
from flighttow.geodesy import LocalFrame  # noqa: E402


def capture(steps: int):
    """(the CableTow at the first exchange, the first ``steps`` step() arguments) of a light flight."""
    cap = {"obj": None, "calls": []}
    orig = cable_load.CableTow.step

    def spy(self, *a):
        if cap["obj"] is None:
            cap["obj"] = copy.deepcopy(self)
        if len(cap["calls"]) < steps:
            cap["calls"].append(tuple(np.array(x) if isinstance(x, np.ndarray) else x for x in a))
        return orig(self, *a)

    cable_load.CableTow.step = spy
    try:
        fly_mission(Mission(aircraft="light", duration_s=20.0, plots=False, ideal_sensors=True), progress=False)
    finally:
        cable_load.CableTow.step = orig
    return cap["obj"], cap["calls"]


def replay(obj, calls, kind: str) -> float:
    """CPU seconds per step of ``kind`` (kernel, advance, step) over the captured path, one fresh copy."""
    load = copy.deepcopy(obj)
    ig = load.integ
    if kind == "step":
        t0 = time.process_time()
        for a in calls:
            load.step(*a)
        return (time.process_time() - t0) / len(calls)
    load.step(*calls[0])  # places the shape; the rest replays from there
    rest = calls[1:]
    t0 = time.process_time()
    if kind == "advance":
        for a in rest:
            ig.advance(a[1], *a[2:])
    else:
        out, kernel = np.empty(3), implicit.advance_implicit_kernel
        for a in rest:
            kernel(ig.pos, ig.vel, a[1], a[2], a[3], a[4], a[5], *ig._wind, ig.mass_kg, ig.segment_lengths_m,
                   *ig._params, ig.tension_limit_n, ig.tol_position, ig.tol_velocity_m_s, out, ig.tensions_n,
                   ig._info, ig._work, ig._min_halving)
    return (time.process_time() - t0) / len(rest)


def fdm_calls(number: int) -> dict:
    """us per call of the flight loop's JSBSim-side per-step calls (light, after 10 steps)."""
    fdm = JSBSimAircraft("light", LocalFrame(45.0, 7.0, 0.0), dt_s=1.0 / 120.0)
    fdm.step(10)
    st = fdm.state()
    lever = tuple(float(x) for x in fdm.towpoint_b_m)
    force = np.array((1.0, 2.0, 3.0))
    calls = {"state": fdm.state, "set_controls": lambda: fdm.set_controls(0.1, 0.0, 0.0, 0.5),
             "set_tow_force_enu": lambda: fdm.set_tow_force_enu(force), "towpoint_state": lambda: towpoint_state(st, lever),
             "jsbsim_step_2": lambda: fdm.step(2)}
    return {k: 1e6 * min(timeit.repeat(f, number=number, repeat=3)) / number for k, f in calls.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--steps", type=int, default=1200)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default="bench_bridge.json")
    args = ap.parse_args(argv)
    out = {"load_average_1min": os.getloadavg()[0], "steps": args.steps}
    obj, calls = capture(args.steps)
    for kind in ("kernel", "advance", "step"):
        out[f"{kind}_us"] = 1e6 * min(replay(obj, calls, kind) for _ in range(args.repeats))
    out["bridge_us"] = out["step_us"] - out["kernel_us"]
    out["fdm_us"] = fdm_calls(5000)
    out["load_average_1min_end"] = os.getloadavg()[0]
    print(f"{'layer':24s} {'us per control step':>20s}")
    for kind in ("kernel", "advance", "step", "bridge"):
        print(f"{kind:24s} {out[kind + '_us']:20.1f}")
    for k, v in out["fdm_us"].items():
        print(f"{k:24s} {v:20.2f}")
    print(f"load average {out['load_average_1min']:.2f} -> {out['load_average_1min_end']:.2f}; JSON: {args.out}")
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
