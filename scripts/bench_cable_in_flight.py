#!/usr/bin/env python
"""The cable's own cost inside ``simulate`` (issue 12, fourth pass).

Flies ``simulate --aircraft A --duration D`` (default light, 300 s, calm, the run's default
numerics: centred lumping, implicit integrator, n = 200) ``--repeats`` times per sensor mode
(realistic, the default, and ``--ideal-sensors``) and measures, by CPU time
(``time.process_time``) around ``flight.cable_load.CableTow.step`` (the cable's bridge: the
integrator's step, the breaking check, the node history), the cable's cost per simulated second
and per control step, with the flight loop's CPU time and real-time factor, the number of caller
steps that took a fresh Jacobian and the number that were split. The cable's cost is taken
directly rather than as a difference of two flights (with and without the cable), which on a
shared machine spreads by more than the cable costs. Best of the repeats. Prints a table,
writes JSON (``--out``, default bench_cable_in_flight.json).

Usage: python scripts/bench_cable_in_flight.py [--aircraft light] [--duration 300] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from flighttow.cable import implicit  # noqa: E402
from flighttow.cli import build_parser  # noqa: E402
from flighttow.commands.simulate import mission_from_args  # noqa: E402
from flighttow.flight import cable_load  # noqa: E402
from flighttow.flight.mission import fly_mission  # noqa: E402


def fly(aircraft: str, duration_s: float, extra: list[str]) -> dict:
    """One flight with the cable's step timed; returns its numbers."""
    step, advance = cable_load.CableTow.step, implicit.ImplicitCableIntegrator.advance
    acc = {"cpu_s": 0.0, "steps": 0, "fresh": 0, "split": 0}

    def timed_step(self, *a):
        t0 = time.process_time()
        try:
            return step(self, *a)
        finally:
            acc["cpu_s"] += time.process_time() - t0

    def counted_advance(self, *a):
        out = advance(self, *a)
        acc["steps"] += 1
        acc["fresh"] += int(self._work[4][7] == 0.0)
        acc["split"] += int(self.substeps > 1)
        return out

    cable_load.CableTow.step, implicit.ImplicitCableIntegrator.advance = timed_step, counted_advance
    try:
        with tempfile.TemporaryDirectory() as tmp:
            args = build_parser().parse_args(["simulate", "--aircraft", aircraft, "--duration", str(duration_s),
                                              "--out", os.path.join(tmp, "f"), *extra])
            meta = fly_mission(mission_from_args(args), progress=False).record.meta
    finally:
        cable_load.CableTow.step, implicit.ImplicitCableIntegrator.advance = step, advance
    return {"loop_cpu_s": meta["cpu_s"], "realtime_cpu": duration_s / meta["cpu_s"], "cable_cpu_s": acc["cpu_s"],
            "cable_ms_per_simulated_s": 1e3 * acc["cpu_s"] / duration_s,
            "cable_us_per_step": 1e6 * acc["cpu_s"] / max(acc["steps"], 1), "caller_steps": acc["steps"],
            "fresh_jacobian_steps": acc["fresh"], "split_steps": acc["split"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--aircraft", default="light")
    ap.add_argument("--duration", type=float, default=300.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default="bench_cable_in_flight.json")
    args = ap.parse_args(argv)
    fly(args.aircraft, 5.0, ["--ideal-sensors"])  # warm-up: JIT caches, JSBSim model files
    out = {"aircraft": args.aircraft, "duration_s": args.duration, "load_average_1min": os.getloadavg()[0]}
    for mode, extra in (("realistic_sensors", []), ("ideal_sensors", ["--ideal-sensors"])):
        runs = [fly(args.aircraft, args.duration, extra) for _ in range(args.repeats)]
        best = min(runs, key=lambda r: r["cable_cpu_s"])
        out[mode] = {**best, "realtime_cpu": max(r["realtime_cpu"] for r in runs),
                     "cable_cpu_s_all": [r["cable_cpu_s"] for r in runs], "loop_cpu_s_all": [r["loop_cpu_s"] for r in runs]}
    out["load_average_1min_end"] = os.getloadavg()[0]
    print(f"{'sensors':18s} {'cable ms/sim s':>14s} {'cable us/step':>13s} {'loop xRT CPU':>12s} {'fresh J':>8s} {'split':>6s}")
    for mode in ("realistic_sensors", "ideal_sensors"):
        r = out[mode]
        print(f"{mode:18s} {r['cable_ms_per_simulated_s']:14.2f} {r['cable_us_per_step']:13.1f} {r['realtime_cpu']:12.1f} "
              f"{r['fresh_jacobian_steps']:8d} {r['split_steps']:6d}")
    print(f"load average {out['load_average_1min']:.2f} -> {out['load_average_1min_end']:.2f}; JSON: {args.out}")
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
