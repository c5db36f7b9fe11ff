#!/usr/bin/env python
"""Benchmark of the cable kernels and solvers at n = 50, 200, 1000 (issue 2, item 9).

Case: the light-aircraft baseline: L = 3000 m, d = 1.27 mm, Spectra, drogue 10 kg / 2 m^2,
towpoint on the 213.78 m circle at 0.246 rad/s, towpoint altitude from the equilibrium (drogue
at 0 m). For every n it times

* one right-hand-side evaluation: the numba kernels ``rhs_rotating_kernel`` and
  ``rhs_inertial_kernel`` on preallocated arrays, and the ``rhs_rotating`` wrapper (which
  allocates and concatenates: what ``linearize`` calls); JIT compilation is excluded (warm-up);
* one equilibrium solve (``solve_equilibrium``: geometric bracket scan + Brent);
* the banded central-difference Jacobian (``linearize``, 36 rhs calls);
* the 20 least-damped eigenpairs (``eigen_analysis(eigs="sparse")``; below 6n = 300 states it
  takes the dense path, reported as such) and the full dense spectrum (``eigs="full"``;
  ``--quick`` skips it at n >= 1000);
* the ``tow`` real-time factor: ``simulate_tow`` from the equilibrium start (0.02 s caller
  steps) for both lumpings and both integrators (issue 12): ``explicit`` substeps at 0.9 x the
  axial limit L_s / c, ``implicit`` one ROS2 step of 0.02 s; the "tow xRT" column and the old
  ratio are the paper lumping with the explicit integrator, "C/impl ratio" the centred lumping
  with the implicit one against MoorDyn; each also by CPU time (``time.process_time`` of the whole
  ``simulate_tow`` call, best of the repeats: robust to other load on the machine);
* the "simulate" row (``bench_simulate``, issue 12): ``simulate --aircraft light`` for
  ``--simulate-s`` seconds with and without the cable, best of ``--repeats``, pinned to one core: the flight loop's
  real-time factors by wall and by CPU time (``time.process_time``: what one core delivers
  whatever else runs on the machine), with the load average;
* the "top segment" row (``bench_top_segment``): the implicit tow at n = 200 with a 1.5 m top
  segment against the uniform 15 m one;
* where ``moordyn`` (MoorDyn v2, the optional ``bench`` extra) is importable, the same tow in
  MoorDyn in the same process: RK4 at its largest stable step (1.9 ms at 15 m segments,
  scaled with the segment length), the coupled towpoint moved on the circle every 0.02 s,
  started from flighttow's equilibrium under MoorDyn's drag law (``scripts/moordyn_case.py``),
  and the flighttow / MoorDyn speed ratio;
* the "winch deploy" row (``scripts/bench_winch.py``, issue 13): ``tow`` paying the light baseline
  cable out from 50 m to 3000 m at 5 m/s on its orbit, 900 s, real-time factor (``--no-winch`` skips it);
* the "periodic" row (``bench_periodic``): the time to a periodic cable state at n = 200 in a
  steady wind with ``flighttow.periodic.solve_periodic`` (the light aircraft's default orbit of
  /work/shared/notes/wind.md: r = 229.17 m, omega = 0.23267 rad/s, d = 1.303 mm, 3 km Spectra,
  10 kg / 2 m^2 drogue, 5 m/s toward +x, ground-fixed circle about the origin), JIT excluded;
  then, separately, the 4 leading Floquet multipliers; ``--periodic-compare`` adds Anderson,
  Newton-Krylov and plain long-integration (Picard) solves of the same case straight from the
  calm start, without the coarse level (~50 s more); then the same state with the centred
  lumping and the implicit integrator's period map (what station keeping flies since issue 12);
  ``--no-periodic`` skips the row.

Timings are the best of several repeats (wall clock, ``time.perf_counter``); the tow runs of
both codes are interleaved round by round so that other load on the machine hits both alike.
MoorDyn at n = 1000 runs below real time, so its run is shorter (20 s; 5 s with ``--quick``). The table goes to
stdout, the numbers to JSON (``--out``, default ``bench.json``). Results and command lines:
docs/bench.md.

BLAS threads: OpenBLAS's threading makes the small ARPACK shift-invert solves 3-6x slower on
this 2-core machine (worse when other processes run), so the benchmark pins BLAS to one thread
by default (``--blas-threads``; 0 keeps the library default). The dense n = 1000 spectrum is the
only step that could gain from more threads.

Usage:  python scripts/bench.py [--quick] [--out bench.json] [--sizes 50 200 1000] [--blas-threads 1]
        [--no-periodic] [--periodic-compare] [--simulate-s 300]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time


def _blas_threads(argv) -> int:
    """Value of ``--blas-threads`` (default 1), read before numpy is imported."""
    for i, a in enumerate(argv):
        if a == "--blas-threads" and i + 1 < len(argv):
            return int(argv[i + 1])
        if a.startswith("--blas-threads="):
            return int(a.split("=", 1)[1])
    return 1


BLAS_THREADS = _blas_threads(sys.argv[1:])
if BLAS_THREADS > 0:  # must precede the first numpy import; 0 leaves the BLAS default
    for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[_var] = str(BLAS_THREADS)

import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))  # run from a checkout without installing
sys.path.insert(0, HERE)

from flighttow.cable.model import CableModel, rhs_inertial_kernel, rhs_rotating, rhs_rotating_kernel  # noqa: E402
from flighttow.equilibrium import solve_equilibrium  # noqa: E402
from flighttow.specs import CableSpec, DrogueSpec, material  # noqa: E402
from flighttow.stability import eigen_analysis, linearize  # noqa: E402
from flighttow.tow import simulate_tow  # noqa: E402

RADIUS_M = 213.78
OMEGA_RAD_S = 0.246
LENGTH_M = 3000.0
DIAMETER_M = 1.27e-3
DROGUE = DrogueSpec(mass_kg=10.0, cda_m2=2.0)
MOORDYN_DT_AT_15M_S = 1.9e-3
"""RK4's largest stable step for 15 m Spectra segments (issue 2); scaled with L_s."""
MOORDYN_COUPLING_S = 0.02
"""Coupling step: the towpoint is moved on the circle (position + chord velocity) every 20 ms,
the caller's step of ``simulate_tow`` too."""
MOORDYN_CN, MOORDYN_CT, MOORDYN_RHO = 1.2, 0.038, 1.225
"""Constant drag law of the MoorDyn run (normal, tangential coefficient; air density)."""

COMBOS = (("paper", "explicit"), ("centred", "explicit"), ("paper", "implicit"), ("centred", "implicit"))
"""(lumping, integrator) pairs of the tow rows (issue 12)."""

TARGETS = {
    "tow_implicit_vs_moordyn_min": 10.0,
    "tow_implicit_n1000_realtime_min": 50.0,
    "top_segment_cost_ratio_max": 1.0,
    "periodic_s_max": 10.0,
    "equilibrium_ms_max": 50.0,
    "jacobian_plus_eigs20_s_max": 0.3,
    "tow_speed_vs_moordyn_min": 5.0,
    "simulate_light_realtime_min": 150.0,
}
"""Issue 2 acceptance targets, at n = 200 on a 2-core machine."""


def best_time(fn, *, repeat: int = 5, min_s: float = 0.05) -> float:
    """Best wall time of one call of ``fn`` (s): ``repeat`` rounds of enough calls to last ``min_s``."""
    fn()  # warm-up (JIT, caches)
    t0 = time.perf_counter()
    fn()
    one = max(time.perf_counter() - t0, 1e-9)
    loops = max(1, int(min_s / one))
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(loops):
            fn()
        best = min(best, (time.perf_counter() - t0) / loops)
    return best


def cable_spec(n: int) -> CableSpec:
    """The baseline cable with n lumped masses."""
    return CableSpec(length_m=LENGTH_M, diameter_m=DIAMETER_M, n_masses=n, material=material("spectra"))


def bench_size(n: int, *, full: bool, tow_s: float, moordyn_s: float, repeats: int, log) -> dict:
    """All timings for one n (see the module docstring)."""
    cable = cable_spec(n)
    row: dict = {"n": n, "segment_m": cable.segment_length_m}
    eq = solve_equilibrium(cable, DROGUE, RADIUS_M, OMEGA_RAD_S)
    model = eq.model
    row["towpoint_altitude_m"] = eq.towpoint_altitude_m
    row["drogue_radius_m"] = eq.drogue_radius_m
    row["top_tension_n"] = eq.top_tension_n

    # right-hand side
    x0 = eq.state()
    pos = np.ascontiguousarray(eq.positions_rot_m) + 1e-3  # slightly off equilibrium
    vel = np.full_like(pos, 0.01)
    acc = np.empty_like(pos)
    ten = np.empty(n)
    tow = np.ascontiguousarray(eq.towpoint_rot_m)
    tow_vel = np.zeros(3)
    params = model.params()
    wind = model.wind_params()
    row["rhs_rotating_kernel_us"] = 1e6 * best_time(
        lambda: rhs_rotating_kernel(pos, vel, tow, OMEGA_RAD_S, *params, acc, ten), min_s=0.05
    )
    row["rhs_inertial_kernel_us"] = 1e6 * best_time(
        lambda: rhs_inertial_kernel(pos, vel, tow, *wind, *params, acc, ten, tow_vel), min_s=0.05
    )
    row["rhs_rotating_wrapper_us"] = 1e6 * best_time(lambda: rhs_rotating(model, x0, OMEGA_RAD_S, tow), min_s=0.05)
    log(f"  n={n}: rhs {row['rhs_rotating_kernel_us']:.2f} us")

    # equilibrium, Jacobian, eigenpairs
    row["equilibrium_ms"] = 1e3 * best_time(
        lambda: solve_equilibrium(cable, DROGUE, RADIUS_M, OMEGA_RAD_S), repeat=5, min_s=0.2
    )
    lin = linearize(model, x0, OMEGA_RAD_S, tow)
    row["jacobian_ms"] = 1e3 * best_time(lambda: linearize(model, x0, OMEGA_RAD_S, tow), repeat=3, min_s=0.2)
    row["eigs20_method"] = "dense (6n <= 300)" if 6 * n <= 300 else "sparse shift-invert"
    row["eigs20_ms"] = 1e3 * best_time(lambda: eigen_analysis(lin, n_modes=20, eigs="sparse"), repeat=3, min_s=0.2)
    row["jacobian_plus_eigs20_ms"] = row["jacobian_ms"] + row["eigs20_ms"]
    stab = eigen_analysis(lin, n_modes=20, eigs="sparse")
    row["max_real_eigenvalue_nd"] = stab.max_real_eigenvalue_nd
    log(f"  n={n}: equilibrium {row['equilibrium_ms']:.1f} ms, Jacobian {row['jacobian_ms']:.1f} ms, "
        f"20 eigenpairs {row['eigs20_ms']:.1f} ms")
    if full:
        t0 = time.perf_counter()
        full_stab = eigen_analysis(lin, n_modes=20, eigs="full")
        row["full_spectrum_s"] = time.perf_counter() - t0
        row["full_max_real_eigenvalue_nd"] = full_stab.max_real_eigenvalue_nd
        log(f"  n={n}: full spectrum {row['full_spectrum_s']:.2f} s")
    else:
        row["full_spectrum_s"] = None

    # tow real-time factor (equilibrium start; the loop's wall time only) for each lumping and
    # integrator, interleaved with the MoorDyn run of the same case; best of ``repeats`` rounds
    # each (robust to other load)
    for lumping, integrator in COMBOS:  # JIT warm-up
        simulate_tow(cable, DROGUE, RADIUS_M, OMEGA_RAD_S, 0.1, start="equilibrium", progress=False,
                     lumping=lumping, integrator=integrator)
    md = moordyn_runner(cable) if moordyn_s > 0 else None
    tow_best, tow_cpu, md_best = {}, {}, None
    for _ in range(repeats):
        for combo in COMBOS:
            c0 = time.process_time()
            res = simulate_tow(cable, DROGUE, RADIUS_M, OMEGA_RAD_S, tow_s, start="equilibrium", progress=False,
                               lumping=combo[0], integrator=combo[1])
            cpu = time.process_time() - c0  # the whole call: the loop plus the equilibrium start
            tow_cpu[combo] = min(cpu, tow_cpu.get(combo, math.inf))
            if combo not in tow_best or res.wall_s < tow_best[combo].wall_s:
                tow_best[combo] = res
        if md is not None:
            run = md(moordyn_s)
            if md_best is None or run.realtime_factor > md_best.realtime_factor:
                md_best = run
    for (lumping, integrator), res in tow_best.items():
        key = f"tow_{lumping}_{integrator}"
        row[f"{key}_realtime_factor"] = res.sim_s / res.wall_s
        row[f"{key}_realtime_factor_cpu"] = res.sim_s / tow_cpu[(lumping, integrator)]
        row[f"{key}_step_ms"] = 1e3 * res.dt_s
        row[f"{key}_reduced_steps"] = res.extra.get("reduced_steps")
        row[f"{key}_top_tension_n"] = res.top_tension_n
        row[f"{key}_drogue_radius_m"] = res.drogue_radius_m
        log(f"  n={n}: tow {lumping}/{integrator} {row[f'{key}_realtime_factor']:.1f}x real time "
            f"({res.sim_s:g} s in {res.wall_s:.2f} s, step {1e3 * res.dt_s:.2f} ms, best of {repeats}; "
            f"by CPU time {row[f'{key}_realtime_factor_cpu']:.1f}x)")
    res = tow_best[("paper", "explicit")]  # the issue-2 row (today's defaults before issue 12)
    row["tow_sim_s"] = res.sim_s
    row["tow_wall_s"] = res.wall_s
    row["tow_realtime_factor"] = res.sim_s / res.wall_s
    row["tow_substep_ms"] = 1e3 * res.dt_s
    row["tow_drogue_radius_m"] = res.drogue_radius_m
    if md_best is None:
        row["moordyn_realtime_factor"] = None
        row["speed_ratio_vs_moordyn"] = None
        row["implicit_speed_ratio_vs_moordyn"] = None
    else:
        row["moordyn_realtime_factor"] = md_best.realtime_factor
        row["moordyn_sim_s"] = md_best.sim_s
        row["moordyn_wall_s"] = md_best.wall_s
        row["moordyn_dt_ms"] = 1e3 * md_best.dt_s
        row["moordyn_scheme"] = "RK4"
        row["moordyn_coupling_ms"] = 1e3 * MOORDYN_COUPLING_S
        row["speed_ratio_vs_moordyn"] = row["tow_realtime_factor"] / row["moordyn_realtime_factor"]
        row["implicit_speed_ratio_vs_moordyn"] = (row["tow_centred_implicit_realtime_factor"]
                                                  / row["moordyn_realtime_factor"])
        log(f"  n={n}: MoorDyn RK4 {md_best.realtime_factor:.1f}x real time ({md_best.sim_s:g} s in "
            f"{md_best.wall_s:.2f} s, dt {1e3 * md_best.dt_s:.2f} ms, best of {repeats})")
    return row


def bench_periodic(*, compare: bool, log) -> dict:
    """Time to the periodic state of the wind.md case at n = 200 (see the module docstring)."""
    from flighttow.cable.model import CableModel
    from flighttow.periodic import PeriodMap, floquet_multipliers, solve_periodic
    from flighttow.tow_path import TowPath

    cable = CableSpec(length_m=3000.0, diameter_m=1.303e-3, n_masses=200, material=material("spectra"))
    eq = solve_equilibrium(cable, DROGUE, 229.17, 0.23267)
    path = TowPath(229.17, 0.23267, eq.towpoint_altitude_m)
    model = CableModel.from_specs(cable, DROGUE, (5.0, 0.0, 0.0))
    # JIT warm-up on a small cable
    small = CableModel.from_specs(cable_spec(30), DROGUE, (5.0, 0.0, 0.0))
    solve_periodic(small, TowPath(RADIUS_M, OMEGA_RAD_S, 2800.0), floquet=2)
    row: dict = {"n": 200, "case": "wind.md: ground-fixed circle about the origin, 5 m/s toward +x"}
    runs = [("anderson", "anderson", "auto")]
    if compare:  # the other solvers straight from the calm start (no coarse level)
        runs += [("anderson-direct", "anderson", ()), ("newton-krylov", "newton-krylov", ()), ("picard", "picard", ())]
    for key, method, levels in runs:
        t0 = time.perf_counter()
        ps = solve_periodic(model, path, method=method, coarse_n=levels, floquet=0, max_periods=600)
        wall = time.perf_counter() - t0
        row[key] = {"wall_s": wall, "period_maps": ps.period_maps, "iterations": ps.iterations,
                    "residual": ps.residual, "levels": [h["n"] for h in ps.history],
                    "level_period_maps": [h["period_maps"] for h in ps.history]}
        log(f"  periodic n=200 ({key}, levels {row[key]['levels']}): {wall:.2f} s, {ps.period_maps} period maps")
        if key == "anderson":
            best = ps
    ps = best
    row["periodic_s"] = row["anderson"]["wall_s"]
    pm0 = PeriodMap(model, path)
    row["period_map_s"] = best_time(lambda: pm0.run(best.x0), repeat=3, min_s=0.2)
    pm = PeriodMap(model, path, steps=ps.t_s.size - 1)
    t0 = time.perf_counter()
    fl = floquet_multipliers(pm, ps.x0, k=4)
    row["floquet_s"] = time.perf_counter() - t0
    row["floquet_matvecs"] = fl.matvecs
    row["multipliers_abs"] = [float(abs(m)) for m in fl.multipliers]
    summary = ps.as_dict()
    for key in ("drogue_mean_enu_m", "excursion_radius_m", "altitude_range_m", "top_tension_min_n",
                "top_tension_max_n", "first_harmonic_cos_sin_m"):
        row[key] = summary[key]
    log(f"  periodic n=200: Floquet (4 multipliers) {row['floquet_s']:.2f} s, {fl.matvecs} products")
    # what station keeping flies since issue 12: the centred lumping, the implicit integrator's map
    centred = CableModel.from_specs(cable, DROGUE, (5.0, 0.0, 0.0), lumping="centred")
    solve_periodic(CableModel.from_specs(cable_spec(30), DROGUE, (5.0, 0.0, 0.0), lumping="centred"),
                   TowPath(RADIUS_M, OMEGA_RAD_S, 2800.0), floquet=0, integrator="implicit")  # JIT warm-up
    t0 = time.perf_counter()
    ps = solve_periodic(centred, path, floquet=0, integrator="implicit")
    pmi = PeriodMap(centred, path, integrator="implicit")
    row["centred_implicit"] = {"wall_s": time.perf_counter() - t0, "period_maps": ps.period_maps,
                               "residual": ps.residual, "levels": [h["n"] for h in ps.history],
                               "period_map_s": best_time(lambda: pmi.run(ps.x0), repeat=3, min_s=0.2),
                               "steps_per_period": pmi.steps * pmi.every}
    c = row["centred_implicit"]
    log(f"  periodic n=200 centred/implicit map: {c['wall_s']:.2f} s, {c['period_maps']} period maps, |G| "
        f"{c['residual']:.1e}; one period {1e3 * c['period_map_s']:.0f} ms ({c['steps_per_period']} ROS2 steps)")
    return row


def moordyn_runner(cable: CableSpec):
    """A function duration_s -> MoorDynRun for the tow in MoorDyn (``scripts/moordyn_case.py``),
    or None when ``moordyn`` is not importable. RK4 at its largest stable step, towpoint moved
    every ``MOORDYN_COUPLING_S``, started from flighttow's equilibrium under MoorDyn's drag law."""
    try:
        import moordyn  # noqa: F401
    except ImportError:
        return None
    from moordyn_case import MoorDynCase, flighttow_start, run_tow

    dt = MOORDYN_DT_AT_15M_S * cable.segment_length_m / 15.0
    case = MoorDynCase(cable, DROGUE, RADIUS_M, OMEGA_RAD_S, cn=MOORDYN_CN, ct=MOORDYN_CT,
                       rho_kg_m3=MOORDYN_RHO, dt_s=dt, scheme="RK4")
    nodes, vel = flighttow_start(case)
    return lambda duration_s: run_tow(case, duration_s, coupling_s=MOORDYN_COUPLING_S,
                                      initial_nodes_m=nodes, initial_velocities_m_s=vel)


def _fmt(v, spec):
    return "-" if v is None else format(v, spec)


def table(rows: list[dict]) -> str:
    """Plain-text table of the rows."""
    cols = [
        ("n", "n", "d"),
        ("rhs rot us", "rhs_rotating_kernel_us", ".2f"),
        ("rhs inert us", "rhs_inertial_kernel_us", ".2f"),
        ("rhs wrap us", "rhs_rotating_wrapper_us", ".1f"),
        ("equil ms", "equilibrium_ms", ".1f"),
        ("jac ms", "jacobian_ms", ".1f"),
        ("eig20 ms", "eigs20_ms", ".1f"),
        ("jac+eig s", "jacobian_plus_eigs20_ms", ".3f"),
        ("full s", "full_spectrum_s", ".2f"),
        ("tow xRT", "tow_realtime_factor", ".1f"),
        ("C/expl xRT", "tow_centred_explicit_realtime_factor", ".1f"),
        ("P/impl xRT", "tow_paper_implicit_realtime_factor", ".1f"),
        ("C/impl xRT", "tow_centred_implicit_realtime_factor", ".1f"),
        ("MoorDyn xRT", "moordyn_realtime_factor", ".1f"),
        ("ratio", "speed_ratio_vs_moordyn", ".1f"),
        ("C/impl ratio", "implicit_speed_ratio_vs_moordyn", ".1f"),
    ]
    head = " ".join(f"{c[0]:>12}" for c in cols)
    lines = [head, "-" * len(head)]
    for r in rows:
        vals = []
        for _, key, spec in cols:
            v = r.get(key)
            if key == "jacobian_plus_eigs20_ms" and v is not None:
                v = v / 1e3
            vals.append(f"{_fmt(v, spec):>12}")
        lines.append(" ".join(vals))
    return "\n".join(lines)


def bench_top_segment(*, tow_s: float, repeats: int, log) -> dict:
    """The implicit tow (centred lumping) of a 201-mass cable whose top segment is 15 m (uniform,
    3015 m, from its equilibrium) or 1.5 m (a winch's short top segment: the n = 200 equilibrium
    shifted 1.5 m down its top segment with a node inserted 1.5 m below the towpoint), wall times
    interleaved, best of ``repeats``. The explicit integrator's substep would shrink 10x with the
    shortest segment (0.9 L_min / c): given, not run."""
    from dataclasses import replace

    from flighttow.cable.implicit import ImplicitCableIntegrator
    from flighttow.tow import CircularTowpoint

    base = cable_spec(200)
    ls, rho_a = base.segment_length_m, base.mass_per_length_kg_m
    long_cable = replace(base, length_m=base.length_m + ls, n_masses=201)
    steps = int(round(tow_s / 0.02))

    def setup(top_m):
        if top_m == ls:
            eq = solve_equilibrium(long_cable, DROGUE, RADIUS_M, OMEGA_RAD_S, lumping="centred")
            return eq, ImplicitCableIntegrator(eq.model, *eq.inertial_state(0.0))
        eq = solve_equilibrium(base, DROGUE, RADIUS_M, OMEGA_RAD_S, lumping="centred")
        pos, vel = eq.inertial_state(0.0)
        tow = eq.towpoint_rot_m  # theta = 0: the rotating and inertial frames coincide
        u = (tow - pos[-1]) / np.linalg.norm(tow - pos[-1])
        stretch = 1.0 + eq.top_tension_n / base.ea_n
        pos = pos - u * top_m * stretch
        new = tow - u * top_m * stretch
        vel_new = eq.omega_rad_s * np.array([-new[1], new[0], 0.0])
        model = CableModel.from_specs(long_cable, DROGUE, lumping="centred")
        integ = ImplicitCableIntegrator(model, np.vstack([pos, new]), np.vstack([vel, vel_new]))
        integ.segment_lengths_m[-1] = top_m
        integ.mass_kg[-1] = rho_a * 0.5 * (ls + top_m)
        return eq, integ

    def run(top_m):
        eq, integ = setup(top_m)
        tp = CircularTowpoint(RADIUS_M, OMEGA_RAD_S, eq.towpoint_altitude_m)
        states = [tp.state(k * 0.02)[:2] for k in range(steps + 1)]
        t0 = time.perf_counter()
        for k in range(steps):
            integ.advance(0.02, *states[k], *states[k + 1])
        return time.perf_counter() - t0, integ

    best = {ls: math.inf, 1.5: math.inf}
    info = {}
    for _ in range(repeats):
        for top in best:
            wall, integ = run(top)
            best[top] = min(best[top], wall)
            info[top] = integ.report()
            info[top]["top_tension_n"] = float(integ.tensions_n[-1])
    row = {"n": 201, "tow_s": tow_s, "wall_s_top_15m": best[ls], "wall_s_top_1p5m": best[1.5],
           "cost_ratio_1p5_vs_15": best[1.5] / best[ls], "integrator_15m": info[ls], "integrator_1p5m": info[1.5],
           "explicit_substep_ms_top_15m": 1e3 * 0.9 * ls / base.material.wave_speed_m_s,
           "explicit_substep_ms_top_1p5m": 1e3 * 0.9 * 1.5 / base.material.wave_speed_m_s}
    log(f"  top segment 1.5 m vs 15 m (implicit, {tow_s:g} s): {best[1.5]:.3f} s vs {best[ls]:.3f} s "
        f"(ratio {row['cost_ratio_1p5_vs_15']:.2f}; reduced steps {info[1.5]['reduced_steps']})")
    return row


def bench_simulate(duration_s: float, *, repeats: int = 3, log) -> dict:
    """The "simulate" row (issue 12): ``flighttow simulate --aircraft light --duration D`` (calm,
    default orbit, n = 200, the run's default numerics: centred, implicit) and the same flight
    ``--no-cable``, both on the default (realistic) sensors and with ``--ideal-sensors``, each ``repeats`` times (best wall and best CPU time: other load only ever slows
    a run) after a short warm-up flight, pinned to one core. The real-time
    factors are the flight loop's (simulated s over the loop's wall and CPU seconds, the loop
    being JSBSim, the autopilot, the cable, the records' telemetry; the design before and the
    plots after are outside it), with the 1-min load average at the start of each run. The cable's
    own cost, ``cable_cpu_ms_per_simulated_s``, is the best CPU time with the cable minus the best
    without, per simulated second (per sensor mode)."""
    import tempfile

    from flighttow.cli import build_parser
    from flighttow.commands.simulate import mission_from_args
    from flighttow.flight.mission import fly_mission

    affinity = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    if affinity:
        os.sched_setaffinity(0, {sorted(affinity)[0]})
    out = {"duration_s": duration_s, "pinned_to_one_core": bool(affinity)}
    try:
        with tempfile.TemporaryDirectory() as tmp:
            def flight(extra, seconds):
                args = build_parser().parse_args(["simulate", "--aircraft", "light", "--duration", str(seconds),
                                                  "--out", os.path.join(tmp, "f"), *extra])
                return fly_mission(mission_from_args(args), progress=False).record.meta

            flight([], 5.0)  # warm-up: JIT caches, JSBSim model files
            for key, extra in (("cable", []), ("no_cable", ["--no-cable"]), ("cable_ideal_sensors", ["--ideal-sensors"]),
                               ("no_cable_ideal_sensors", ["--no-cable", "--ideal-sensors"])):
                load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
                log(f"simulate light {duration_s:g} s ({key}, best of {repeats}) ...")
                metas = [flight(extra, duration_s) for _ in range(repeats)]
                wall = min(m["wall_s"] for m in metas)
                cpu = min(m["cpu_s"] for m in metas)
                out[key] = {"loop_wall_s": wall, "loop_cpu_s": cpu, "realtime_wall": duration_s / wall,
                            "realtime_cpu": duration_s / cpu, "load_average_1min": load, "repeats": repeats,
                            "loop_cpu_s_all": [m["cpu_s"] for m in metas]}
            for suffix in ("", "_ideal_sensors"):
                out["cable_cpu_ms_per_simulated_s" + suffix] = 1e3 * (
                    out["cable" + suffix]["loop_cpu_s"] - out["no_cable" + suffix]["loop_cpu_s"]) / duration_s
    finally:
        if affinity:
            os.sched_setaffinity(0, affinity)
    return out


def check_targets(rows: list[dict], periodic: dict | None = None, top: dict | None = None,
                  sim: dict | None = None) -> dict:
    """The issue's speed targets at n = 200 (None where not measured)."""
    out = {}
    if sim:
        v = sim["cable"]["realtime_cpu"]
        out["simulate_light_realtime_cpu"] = {"value": v, "min": TARGETS["simulate_light_realtime_min"],
                                              "ok": v >= TARGETS["simulate_light_realtime_min"]}
    if top:
        out["top_segment_cost_ratio"] = {"value": top["cost_ratio_1p5_vs_15"],
                                         "max": TARGETS["top_segment_cost_ratio_max"],
                                         "ok": top["cost_ratio_1p5_vs_15"] <= TARGETS["top_segment_cost_ratio_max"]}
    r1000 = next((r for r in rows if r["n"] == 1000), None)
    if r1000 is not None:
        v = r1000.get("tow_centred_implicit_realtime_factor")
        out["tow_implicit_n1000_realtime"] = {"value": v, "min": TARGETS["tow_implicit_n1000_realtime_min"],
                                              "ok": None if v is None else v >= TARGETS["tow_implicit_n1000_realtime_min"]}
        v = r1000.get("tow_centred_implicit_realtime_factor_cpu")
        out["tow_implicit_n1000_realtime_cpu"] = {"value": v, "min": TARGETS["tow_implicit_n1000_realtime_min"],
                                                  "ok": None if v is None else v >= TARGETS["tow_implicit_n1000_realtime_min"]}
    if periodic:
        out["periodic_s"] = {"value": periodic["periodic_s"], "max": TARGETS["periodic_s_max"],
                             "ok": periodic["periodic_s"] <= TARGETS["periodic_s_max"]}
    r = next((r for r in rows if r["n"] == 200), None)
    if r is None:
        return out
    ratio = r.get("speed_ratio_vs_moordyn")
    return {**out,
        "equilibrium_ms": {"value": r["equilibrium_ms"], "max": TARGETS["equilibrium_ms_max"],
                           "ok": r["equilibrium_ms"] <= TARGETS["equilibrium_ms_max"]},
        "jacobian_plus_eigs20_s": {"value": r["jacobian_plus_eigs20_ms"] / 1e3,
                                   "max": TARGETS["jacobian_plus_eigs20_s_max"],
                                   "ok": r["jacobian_plus_eigs20_ms"] / 1e3 <= TARGETS["jacobian_plus_eigs20_s_max"]},
        "tow_speed_vs_moordyn": {"value": ratio, "min": TARGETS["tow_speed_vs_moordyn_min"],
                                 "ok": None if ratio is None else ratio >= TARGETS["tow_speed_vs_moordyn_min"]},
        "tow_implicit_vs_moordyn": {"value": r.get("implicit_speed_ratio_vs_moordyn"),
                                    "min": TARGETS["tow_implicit_vs_moordyn_min"],
                                    "ok": None if r.get("implicit_speed_ratio_vs_moordyn") is None else
                                    r["implicit_speed_ratio_vs_moordyn"] >= TARGETS["tow_implicit_vs_moordyn_min"]},
    }


def main(argv=None) -> int:
    """Run the benchmark; prints the table, writes the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="bench.json", help="JSON output file (default bench.json)")
    ap.add_argument("--quick", action="store_true",
                    help="skip the dense full spectrum at n >= 1000 and shorten the tow runs (~2 min)")
    ap.add_argument("--sizes", type=int, nargs="+", default=[50, 200, 1000], help="numbers of lumped masses")
    ap.add_argument("--tow-s", type=float, default=None,
                    help="simulated seconds of each tow run (default 60; 20 with --quick)")
    ap.add_argument("--repeats", type=int, default=None,
                    help="rounds of (flighttow tow, MoorDyn tow); best of each is reported (default 3; 2 quick)")
    ap.add_argument("--no-moordyn", action="store_true", help="skip the MoorDyn runs")
    ap.add_argument("--no-periodic", action="store_true", help="skip the periodic-state row")
    ap.add_argument("--simulate-s", type=float, default=300.0,
                    help="simulated seconds of the simulate row (light aircraft, with and without the cable; "
                         "0 skips it; default 300)")
    ap.add_argument("--periodic-compare", action="store_true",
                    help="also time the Newton-Krylov and plain-integration periodic solves (~45 s)")
    ap.add_argument("--no-winch", action="store_true", help="skip the winch deployment row (scripts/bench_winch.py)")
    ap.add_argument("--simulate-only", action="store_true",
                    help="only the simulate row (no tow sizes, top segment, periodic or winch rows)")
    ap.add_argument("--blas-threads", type=int, default=1,
                    help="BLAS/LAPACK threads (default 1: OpenBLAS threading slows the small sparse "
                         "eigen-solves 3-6x, more under load; 0 = library default)")
    args = ap.parse_args(argv)
    tow_s = args.tow_s if args.tow_s is not None else (20.0 if args.quick else 60.0)
    if args.repeats is None:
        args.repeats = 2 if args.quick else 3

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    try:
        import moordyn  # noqa: F401

        from importlib.metadata import version

        md_version = version("moordyn")
    except Exception:  # noqa: BLE001 - optional
        md_version = None
    load0 = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    if load0 is not None and load0 > 0.5:
        log(f"note: 1-min load average {load0:.2f} before the run (other processes share the cores)")
    rows = []
    t_all = time.perf_counter()
    if args.simulate_only:
        args.sizes, args.no_periodic, args.no_winch = [], True, True
    for n in args.sizes:
        log(f"n = {n} ...")
        full = not (args.quick and n >= 1000)
        # MoorDyn at n = 1000 runs near real time: keep its run short
        md_s = 0.0 if (args.no_moordyn or md_version is None) else (min(tow_s, 5.0 if args.quick else 20.0) if n >= 1000 else tow_s)
        rows.append(bench_size(n, full=full, tow_s=tow_s, moordyn_s=md_s, repeats=args.repeats, log=log))
    top = None
    if not args.simulate_only:
        log("top segment 1.5 m vs 15 m, n = 200 ...")
        top = bench_top_segment(tow_s=tow_s, repeats=args.repeats, log=log)
    periodic = None
    if not args.no_periodic:
        log("periodic state, n = 200 ...")
        periodic = bench_periodic(compare=args.periodic_compare, log=log)
    sim = None
    if args.simulate_s > 0:
        sim = bench_simulate(args.simulate_s, repeats=args.repeats, log=log)
    winch = None
    if not args.no_winch:
        log("winch deployment 50 -> 3000 m in tow ...")
        from bench_winch import bench_deploy

        winch = bench_deploy(log=log)
    total = time.perf_counter() - t_all
    import numba
    import scipy

    result = {
        "command": " ".join(["python", "scripts/bench.py", *(argv if argv is not None else sys.argv[1:])]),
        "case": {"length_m": LENGTH_M, "diameter_m": DIAMETER_M, "material": "spectra",
                 "drogue_mass_kg": DROGUE.mass_kg, "drogue_cda_m2": DROGUE.cda_m2,
                 "radius_m": RADIUS_M, "omega_rad_s": OMEGA_RAD_S, "drogue_altitude_m": 0.0,
                 "moordyn_drag": {"cn": MOORDYN_CN, "ct": MOORDYN_CT, "rho_kg_m3": MOORDYN_RHO}},
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform(),
                    "numpy": np.__version__, "scipy": scipy.__version__, "numba": numba.__version__,
                    "moordyn": md_version},
        "load_average_1min": {"start": load0, "end": os.getloadavg()[0] if hasattr(os, "getloadavg") else None},
        "blas_threads": BLAS_THREADS if BLAS_THREADS > 0 else "library default",
        "quick": args.quick,
        "tow_s": tow_s,
        "repeats": args.repeats,
        "total_s": total,
        "rows": rows,
        "periodic": periodic,
        "top_segment": top,
        "simulate": sim,
        "winch_deploy": winch,
        "targets_n200": check_targets(rows, periodic, top, sim),
    }
    print(table(rows))
    if periodic is not None:
        p = periodic
        extra = "".join(f", {m} {p[m]['wall_s']:.1f} s / {p[m]['period_maps']} maps"
                        for m in ("anderson-direct", "newton-krylov", "picard") if m in p)
        print(f"periodic n=200: {p['periodic_s']:.2f} s (anderson, levels {p['anderson']['levels']}: "
              f"{p['anderson']['level_period_maps']} period maps; one n=200 period {1e3 * p['period_map_s']:.0f} ms"
              f"{extra}); Floquet 4 multipliers {p['floquet_s']:.2f} s")
    if top is not None:
        print(f"top segment n=201 implicit: 1.5 m {top['wall_s_top_1p5m']:.3f} s vs 15 m {top['wall_s_top_15m']:.3f} s "
              f"for {top['tow_s']:g} s (ratio {top['cost_ratio_1p5_vs_15']:.2f})")
    if sim is not None:
        for key in ("cable", "no_cable", "cable_ideal_sensors", "no_cable_ideal_sensors"):
            r = sim[key]
            print(f"simulate light {sim['duration_s']:g} s {key.replace('_', ' ')}: loop {r['loop_wall_s']:.2f} s wall "
                  f"({r['realtime_wall']:.1f}x real time), {r['loop_cpu_s']:.2f} s CPU ({r['realtime_cpu']:.1f}x); "
                  f"load average {r['load_average_1min']}")
        print(f"simulate light: the cable costs {sim['cable_cpu_ms_per_simulated_s']:.2f} ms CPU per simulated s "
              f"(realistic sensors), {sim['cable_cpu_ms_per_simulated_s_ideal_sensors']:.2f} ms (ideal sensors)")
    if winch is not None:
        print(f"winch deploy 50 -> 3000 m (tow, n=200 at 3000 m): {winch['realtime_factor']:.0f}x real time (>= 50 -> "
              f"{'ok' if winch['realtime_factor'] >= 50 else 'MISSED'}), reached at {winch['reached_s']:.0f} s, peak "
              f"tension {winch['peak_tension_n']:.0f} N of {winch['breaking_tension_n']:.0f}")
    for name, t in result["targets_n200"].items():
        bound = f"<= {t['max']}" if "max" in t else f">= {t['min']}"
        print(f"target n=200 {name}: {_fmt(t['value'], '.3g')} ({bound}) -> "
              f"{'n/a' if t['ok'] is None else ('ok' if t['ok'] else 'MISSED')}")
    la = result["load_average_1min"]
    print(f"total {total:.1f} s; load average {la['start']} -> {la['end']}; JSON: {args.out}")
    with open(args.out, "w") as f:
        json.dump(result, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
