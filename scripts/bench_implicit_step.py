#!/usr/bin/env python
"""Cost of the implicit cable step's parts at n = 200 (issue 12, third pass).

Times, by CPU time (``time.process_time``, per call in the fastest of 9 chunks of many calls, JIT excluded: the machine is shared), the compiled parts
of ``flighttow.cable.implicit`` on the light baseline (L = 3000 m, d = 1.27 mm, centred lumping,
the equilibrium at r = 213.78 m, omega = 0.246 rad/s): the force evaluation ``forces_jacobian``
without and with the Jacobian (in a compiled loop, so without numba's call overhead) and the n
ISA lookups (density and speed of sound, ``aero.air_at``) one evaluation makes, the block
factorisation ``factor``, one block solve ``solve``, one stage ``_stage`` (K x plus the solve) and
``_k_times``; then
``ImplicitCableIntegrator.advance`` at the flight's 1/60 s step along the orbit with a fresh
Jacobian every step (``reuse_steps`` 1), with the default reuse, and with two substeps per step
(``dt_max`` 1/120 s, what a flight takes since the fourth pass). Prints a table, writes JSON
(``--out``, default bench_implicit_step.json).

Usage: python scripts/bench_implicit_step.py [--n 200] [--steps 3000] [--out bench_implicit_step.json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np
from numba import njit

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from flighttow.cable import implicit as imp  # noqa: E402
from flighttow.cable.aero import air_at  # noqa: E402
from flighttow.equilibrium import solve_equilibrium  # noqa: E402
from flighttow.specs import CableSpec, DrogueSpec  # noqa: E402


REPEATS = 9
"""Each kernel is timed in this many chunks and the fastest chunk kept (the machine is shared)."""


def _per_call_us(f, calls: int) -> float:
    f()
    best = float("inf")
    for _ in range(REPEATS):
        t = time.process_time()
        for _ in range(max(1, calls // REPEATS)):
            f()
        best = min(best, (time.process_time() - t) / max(1, calls // REPEATS))
    return best * 1e6


@njit
def _forces_loop(calls, pos, vair, tow, tow_v, mass, seg_len, ea, diam, cda, g, ground_z, law, cn0, ct0, rho_tab,
                 sound_tab, lump, force, tension, tow_aero, kseg, cdiag, coff, kground, jac):
    for _ in range(calls):
        imp.forces_jacobian(pos, vair, tow, tow_v, mass, seg_len, ea, diam, cda, g, ground_z, law, cn0, ct0, rho_tab,
                            sound_tab, lump, force, tension, tow_aero, kseg, cdiag, coff, kground, jac)


@njit
def _air_loop(calls, z, rho_tab, sound_tab):
    s = 0.0
    for _ in range(calls):
        for k in range(z.shape[0]):
            rho, sound = air_at(z[k], rho_tab, sound_tab)
            s += rho + sound
    return s


def force_cost(integ, tow, tow_v, calls: int) -> dict:
    """Mean CPU time (us) of one ``forces_jacobian`` without and with the Jacobian, JIT and call overhead excluded."""
    n = integ.model.n
    out = [np.empty((n, 3)), np.empty(n), np.empty(3), np.empty((n, 3, 3)), np.empty((n, 3, 3)), np.empty((n, 3, 3)),
           np.empty(n)]
    res = {}
    for name, jac in (("forces_us", False), ("forces_jac_us", True)):
        args = (integ.pos, integ.vel, tow, tow_v, integ.mass_kg, integ.segment_lengths_m, *integ._params, *out, jac)
        _forces_loop(1, *args)
        res[name] = _per_call_us(lambda: _forces_loop(100, *args), calls // 100) / 100
    z, tabs = integ.pos[:, 2].copy(), integ._params[-3:-1]  # the n ISA lookups (density, speed of sound) of one evaluation
    _air_loop(1, z, *tabs)
    res["isa_lookups_us"] = _per_call_us(lambda: _air_loop(100, z, *tabs), calls // 100) / 100
    return res


def kernel_parts(eq, calls: int) -> dict:
    """Mean CPU time (us) of the linear-algebra kernels on the equilibrium's own Jacobian."""
    n = eq.model.n
    integ = imp.ImplicitCableIntegrator(eq.model, *eq.inertial_state(0.0))
    tow = np.array([213.78, 0.0, eq.towpoint_altitude_m])
    integ.advance(1.0 / 60.0, tow, np.array([0.0, 52.6, 0.0]), tow, np.array([0.0, 52.6, 0.0]))
    mass = integ.mass_kg
    _, mat, sc, _, _ = integ._work
    ks, cd, co, kg = mat[0], mat[1], mat[2], sc[1]
    dinv, off = np.empty((n, 3, 3)), np.empty((n, 3, 3))
    b = np.random.default_rng(0).normal(size=(n, 3))
    x, tmp, kp, kv = (np.empty((n, 3)) for _ in range(4))
    gh = imp.GAMMA / 60.0
    imp.factor(mass, ks, cd, co, kg, gh, dinv, off)
    return {**force_cost(integ, tow, np.array([0.0, 52.6, 0.0]), 4 * calls),"factor_us": _per_call_us(lambda: imp.factor(mass, ks, cd, co, kg, gh, dinv, off), calls),
            "solve_us": _per_call_us(lambda: imp.solve(dinv, off, b, x), calls),
            "stage_us": _per_call_us(lambda: imp._stage(mass, ks, kg, dinv, off, gh, b, b, kp, kv, tmp), calls),
            "k_times_us": _per_call_us(lambda: imp._k_times(ks, kg, b, tmp), calls)}


def advance_cost(eq, steps: int, reuse: int, dt_max: float | None = None) -> float:
    """Mean CPU time (us) of one ``advance`` along the orbit at 1/60 s."""
    r, w, z, h = 213.78, 0.246, eq.towpoint_altitude_m, 1.0 / 60.0

    def state(t):
        return (np.array([r * np.cos(w * t), r * np.sin(w * t), z]),
                np.array([-r * w * np.sin(w * t), r * w * np.cos(w * t), 0.0]))

    path = [state(k * h) for k in range(steps + 51)]
    integ = imp.ImplicitCableIntegrator(eq.model, *eq.inertial_state(0.0), dt_max=dt_max)
    integ._work[4][5] = float(reuse)
    for k in range(50):
        integ.advance(h, *path[k], *path[k + 1])
    best, chunk = float("inf"), max(1, steps // REPEATS)
    for c in range(REPEATS):
        t = time.process_time()
        for k in range(50 + c * chunk, 50 + (c + 1) * chunk):
            integ.advance(h, *path[k], *path[k + 1])
        best = min(best, (time.process_time() - t) / chunk)
    return best * 1e6


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--out", default="bench_implicit_step.json")
    args = ap.parse_args(argv)
    eq = solve_equilibrium(CableSpec(diameter_m=1.27e-3, n_masses=args.n), DrogueSpec(), 213.78, 0.246,
                           lumping="centred")
    out = {"n": args.n, "load_average_1min": os.getloadavg()[0], **kernel_parts(eq, 3000)}
    out["advance_fresh_us"] = advance_cost(eq, args.steps, 1)
    out["advance_reused_us"] = advance_cost(eq, args.steps, imp.REUSE_STEPS)
    out["advance_two_substeps_us"] = advance_cost(eq, args.steps, imp.REUSE_STEPS, 1.0 / 120.0)
    for k, v in out.items():
        print(f"{k:20s} {v:10.2f}" if isinstance(v, float) else f"{k:20s} {v}")
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
