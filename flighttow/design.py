"""Optimal towing orbits (paper Sec. V.B, Eqs. 47-48) and the parameter sweeps of Figs. 3-6.

Problem (Eqs. 47-48)
--------------------
Find the aircraft orbit radius r, its angular velocity omega and the cable diameter d that

    minimise  J = r_d^2                          (drogue orbit radius of the equilibrium)
    subject to
        d >= sqrt(4 |T|_max / (pi sigma_ut))     (strength; sigma_ut = ``strength_pa``)
        phi <= phi_max,  C_L <= C_Lmax,  n_L <= n_max,
        F_t <= F_t,max   or   P = F_t V <= P_max (whichever the aircraft has).

Each evaluation at (r, omega, d) solves the cable equilibrium with the drogue at its given
altitude (0 m, as in the paper's tables: ../shared/paper/NOTES.md) and trims the aircraft at
the towpoint altitude h that the march produces, with the top segment's tension T^(n)
(``flighttow.trim.trim_turn``, Eqs. 40-46). Every constraint is written as a dimensionless
margin g >= 0: ``strength`` 1 - d_min / d, ``bank`` 1 - phi / phi_max, ``cl`` 1 - C_L / C_Lmax,
``load_factor`` 1 - n_L / n_max, ``power`` 1 - P / P_max or ``thrust`` 1 - F_t / F_t,max.

Method: a coarse 8 x 8 grid over (V, omega) (V 1.05-2.6 x the stall speed at 2 km, omega
0.04-0.5 rad/s) at two diameters, d_s and 1.4 d_s, where d_s satisfies the strength constraint
(fixed-point d_s = 1.1 d_min(T(d_s)) at a central orbit), gives the best feasible start; SLSQP then
works in scaled variables (r / r0, omega / omega0, d / d0) with central-difference gradients of
the objective and of all margins (one equilibrium + trim per point, ~2-3 ms). A start with no
feasible grid point runs a phase-1 minimisation of the squared constraint violations; if the
violation cannot be removed, the result has ``feasible = False`` and the ``reason`` names the
limits that could not be met. The optimum's ``active_constraints`` are the margins below
``ACTIVE_TOL``; its stability is the largest real part of the linearised cable's eigenvalues
in nondimensional time theta = omega t (``flighttow.stability.stability_of``).

The paper's results (Table 2/3 baseline): Orion r = 468.05 m, omega = 0.240 rad/s,
d = 1.39 mm, r_d = 3.28 m; light 213.78 m, 0.246 rad/s, 1.27 mm, 1.48 m; fighter 565.61 m,
0.218 rad/s, 1.28 mm, 6.18 m; all with the strength constraint evaluated at 450 MPa (NOTES).

Cross-check: ``solve_active_set`` solves two active limits directly for (r, omega) at each d and
minimises r_d over d by Brent's method; it agrees with SLSQP to ~1e-8 (tests/test_design.py).

Results (docs/design.md): every row of the paper copy's Tables 2-3 within r 0.11 %, omega 0.24 %,
d 0.81 %, r_d 0.37 % (light L = 2 km: d 1.2 %, r_d 0.5 %; its printed r, omega need 320 hp).

Sweeps: ``sweep_drogue_radius`` gives r_d against towpoint speed V for several omegas (Fig. 3;
with an aircraft, every point also carries its trim feasibility: Fig. 4); ``optimum_shapes``
gives the optimum cable shapes (Figs. 5-6). Both run their independent tasks through any
``concurrent.futures.Executor`` (``ProcessPoolExecutor`` by default, ``workers`` processes;
a Dask or Ray executor can be passed), with a tqdm progress bar when stderr is a terminal.

Tests: tests/test_design.py (the optimum is a KKT point by finite differences; an infeasible
case reports infeasible; n_L < 3 at the optima), tests/test_paper_table2.py (Table 2/3 rows
of the paper copy: r, omega within 1.5 %, d within 6 %, r_d within 5 %).
"""

from __future__ import annotations

import math
import sys
import time
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import minimize

from .atmosphere import isa
from .equilibrium import CableEquilibrium, solve_equilibrium
from .errors import SolverError
from .specs import AircraftSpec, CableSpec, DrogueSpec, check_range
from .trim import TurnTrim, trim_turn
from .units import G0

ACTIVE_TOL = 1e-4
"""A constraint whose margin is below this (as a fraction of its limit) is reported active."""
FEASIBLE_TOL = 1e-6
"""Largest constraint violation (fraction of the limit) still accepted as feasible."""
FD_REL_STEP = 1e-5
"""Relative step of the central differences in scaled variables."""

CONSTRAINT_NAMES_POWER = ("strength", "bank", "cl", "load_factor", "power")
CONSTRAINT_NAMES_THRUST = ("strength", "bank", "cl", "load_factor", "thrust")


def constraint_names(ac: AircraftSpec) -> tuple:
    """Names of the margins of Eq. 48 for this aircraft (power or thrust limit)."""
    return CONSTRAINT_NAMES_POWER if ac.power_limited else CONSTRAINT_NAMES_THRUST


def min_diameter_m(max_tension_n: float, strength_pa: float) -> float:
    """Strength constraint of Eq. 48: d_min = sqrt(4 |T|_max / (pi sigma_ut)), m."""
    return math.sqrt(4.0 * max_tension_n / (math.pi * strength_pa))


# --------------------------------------------------------------------------------------------
# one design point


@dataclass(frozen=True)
class DesignPoint:
    """Equilibrium + trim at (r, omega, d) with the margins of Eq. 48 (>= 0 is feasible)."""

    radius_m: float
    omega_rad_s: float
    diameter_m: float
    equilibrium: CableEquilibrium | None
    trim: TurnTrim | None
    margins: dict
    error: str = ""

    @property
    def ok(self) -> bool:
        """True when the equilibrium and the trim were both solved."""
        return self.equilibrium is not None and self.trim is not None

    @property
    def drogue_radius_m(self) -> float:
        """r_d (nan when the point could not be solved)."""
        return self.equilibrium.drogue_radius_m if self.equilibrium is not None else math.nan

    @property
    def violation(self) -> float:
        """Largest constraint violation (0 when feasible, inf when unsolved)."""
        if not self.ok:
            return math.inf
        return max(0.0, -min(self.margins.values()))

    @property
    def feasible(self) -> bool:
        """All margins >= -FEASIBLE_TOL."""
        return self.ok and self.violation <= FEASIBLE_TOL


def evaluate_design(
    ac: AircraftSpec,
    cable_template: CableSpec,
    drogue: DrogueSpec,
    radius_m: float,
    omega_rad_s: float,
    diameter_m: float,
    *,
    strength_pa: float,
    drogue_altitude_m: float = 0.0,
) -> DesignPoint:
    """Solve the equilibrium and the trim at (r, omega, d) and return the margins of Eq. 48.

    Solver failures (no taut equilibrium, trim not converging) give a point with ``ok = False``
    and the message in ``error`` rather than an exception, so grids and optimisers can step
    over them.
    """
    cable = replace(cable_template, diameter_m=float(diameter_m))
    try:
        eq = solve_equilibrium(cable, drogue, radius_m, omega_rad_s, drogue_altitude_m)
    except (SolverError, ValueError) as exc:
        return DesignPoint(radius_m, omega_rad_s, diameter_m, None, None, {}, f"equilibrium: {exc}")
    try:
        tr = trim_turn(ac, radius_m, omega_rad_s, eq.towpoint_altitude_m, eq.tension_rot_n)
    except (SolverError, ValueError) as exc:
        return DesignPoint(radius_m, omega_rad_s, diameter_m, eq, None, {}, f"trim: {exc}")
    margins = {"strength": float(1.0 - min_diameter_m(eq.max_tension_n, strength_pa) / diameter_m)}
    margins.update(tr.margins)
    return DesignPoint(radius_m, omega_rad_s, diameter_m, eq, tr, margins)


# --------------------------------------------------------------------------------------------
# the optimum


@dataclass(frozen=True)
class OrbitDesign:
    """Result of ``optimize_orbit`` (SI units; ``max_real_eigenvalue_nd`` in theta = omega t)."""

    aircraft: str
    feasible: bool
    radius_m: float
    omega_rad_s: float
    diameter_m: float
    drogue_radius_m: float
    towpoint_altitude_m: float
    cable_extension_m: float
    max_tension_n: float
    bank_deg: float
    alpha_deg: float
    lift_coefficient: float
    load_factor: float
    thrust_n: float
    power_w: float
    margins: dict
    active_constraints: tuple
    max_real_eigenvalue_nd: float | None
    reason: str = ""
    iterations: int = 0
    evaluations: int = 0
    wall_s: float = 0.0
    point: DesignPoint | None = field(default=None, repr=False, compare=False)

    @property
    def diameter_mm(self) -> float:
        """Cable diameter in mm."""
        return self.diameter_m * 1e3

    @property
    def airspeed_m_s(self) -> float:
        """V = omega r."""
        return self.omega_rad_s * self.radius_m

    def as_dict(self) -> dict:
        """JSON-ready summary with the CLI contract's keys."""
        d = {
            "aircraft": self.aircraft,
            "feasible": self.feasible,
            "radius_m": self.radius_m,
            "omega_rad_s": self.omega_rad_s,
            "airspeed_m_s": self.airspeed_m_s,
            "diameter_mm": self.diameter_mm,
            "drogue_radius_m": self.drogue_radius_m,
            "towpoint_altitude_m": self.towpoint_altitude_m,
            "cable_extension_m": self.cable_extension_m,
            "max_tension_n": self.max_tension_n,
            "max_real_eigenvalue_nd": self.max_real_eigenvalue_nd,
            "bank_deg": self.bank_deg,
            "alpha_deg": self.alpha_deg,
            "lift_coefficient": self.lift_coefficient,
            "load_factor": self.load_factor,
            "thrust_n": self.thrust_n,
            "power_w": self.power_w,
            "margins": dict(self.margins),
            "active_constraints": list(self.active_constraints),
            "iterations": self.iterations,
            "evaluations": self.evaluations,
            "wall_s": self.wall_s,
        }
        if not self.feasible:
            d["reason"] = self.reason
        return d


class _Problem:
    """Scaled problem x = (r / r0, omega / omega0, d / d0) with a cache of evaluated points."""

    def __init__(self, ac, cable_template, drogue, strength_pa, drogue_altitude_m, scale):
        self.ac = ac
        self.cable_template = cable_template
        self.drogue = drogue
        self.strength_pa = strength_pa
        self.drogue_altitude_m = drogue_altitude_m
        self.scale = np.asarray(scale, dtype=float)
        self.names = constraint_names(ac)
        self.cache: dict = {}
        self.evaluations = 0
        self.rd_scale = 1.0

    def point(self, x) -> DesignPoint:
        key = tuple(np.round(np.asarray(x, dtype=float), 15))
        p = self.cache.get(key)
        if p is None:
            r, w, d = np.asarray(x, dtype=float) * self.scale
            p = evaluate_design(
                self.ac, self.cable_template, self.drogue, r, w, d,
                strength_pa=self.strength_pa, drogue_altitude_m=self.drogue_altitude_m,
            )
            self.evaluations += 1
            if len(self.cache) > 4000:
                self.cache.clear()
            self.cache[key] = p
        return p

    def values(self, x):
        """(objective, margins array); unsolved points get a large objective and -1 margins."""
        p = self.point(x)
        if not p.ok:
            return 1e6, -np.ones(len(self.names))
        return (p.drogue_radius_m / self.rd_scale) ** 2, np.array([p.margins[k] for k in self.names])

    def gradients(self, x):
        """Central-difference gradients of the objective and of every margin."""
        x = np.asarray(x, dtype=float)
        gf = np.zeros(3)
        gc = np.zeros((len(self.names), 3))
        for i in range(3):
            h = FD_REL_STEP * max(1.0, abs(x[i]))
            xp, xm = x.copy(), x.copy()
            xp[i] += h
            xm[i] -= h
            fp, cp = self.values(xp)
            fm, cm = self.values(xm)
            gf[i] = (fp - fm) / (2 * h)
            gc[:, i] = (cp - cm) / (2 * h)
        return gf, gc


DIAMETER_BOUNDS_M = (0.05e-3, 50e-3)
"""The optimiser's cable diameter bounds, m."""


def _stall_speed(ac: AircraftSpec, altitude_m: float) -> float:
    rho = float(isa(altitude_m)[2])
    return math.sqrt(2.0 * ac.mass_kg * G0 / (rho * ac.area_m2 * ac.cl_max))


def _start_diameter(ac, cable_template, drogue, strength_pa, drogue_altitude_m, v_m_s, omega):
    """Diameter 1.1 d_min(T(d)) by fixed-point iteration at a central orbit (or 1 mm)."""
    d = max(cable_template.diameter_m, 0.5e-3)
    for _ in range(6):
        try:
            eq = solve_equilibrium(replace(cable_template, diameter_m=d), drogue, v_m_s / omega, omega, drogue_altitude_m)
        except SolverError:
            return d
        # within the optimiser's diameter bounds (0.05..50 mm): a weak material is then an
        # infeasible design with its reason, not an out-of-range cable
        d_new = min(DIAMETER_BOUNDS_M[1], max(0.3e-3, 1.1 * min_diameter_m(eq.max_tension_n, strength_pa)))
        if abs(d_new - d) < 1e-3 * d:
            return d_new
        d = d_new
    return d


def _grid_start(problem: _Problem, d0: float, v_s: float, n_v: int, n_w: int):
    """Best feasible grid point (or least-violating) over (V, omega) at diameter d0 (and 1.4 d0)."""
    best = None
    best_bad = None
    for d in (d0, 1.4 * d0):
        for v in v_s * np.linspace(1.05, 2.6, n_v):
            for w in np.geomspace(0.04, 0.5, n_w):
                x = np.array([v / w, w, d]) / problem.scale
                p = problem.point(x)
                if not p.ok:
                    continue
                if p.feasible:
                    if best is None or p.drogue_radius_m < best[0].drogue_radius_m:
                        best = (p, x)
                elif best_bad is None or p.violation < best_bad[0].violation:
                    best_bad = (p, x)
    return best, best_bad


def _phase1(problem: _Problem, x0, bounds):
    """Minimise the sum of squared constraint violations from x0 (for an infeasible start)."""

    def viol(x):
        _, c = problem.values(x)
        return float(np.sum(np.minimum(c, 0.0) ** 2))

    res = minimize(viol, x0, method="Nelder-Mead", bounds=bounds, options={"xatol": 1e-6, "fatol": 1e-14, "maxiter": 400})
    return res.x, res.fun


def optimize_orbit(
    aircraft_spec: AircraftSpec,
    cable_template: CableSpec,
    drogue: DrogueSpec,
    *,
    strength_pa: float | None = None,
    drogue_altitude_m: float = 0.0,
    limit_margin: float = 0.0,
    stability: bool = True,
    grid: tuple = (8, 8),
    maxiter: int = 100,
    ftol: float = 1e-12,
) -> OrbitDesign:
    """The paper's optimum (Eqs. 47-48): minimise r_d^2 over (r, omega, d); see the module docstring.

    ``cable_template`` gives length, masses and material (its diameter is only the first guess);
    ``strength_pa`` overrides the material's sigma_ut in the strength constraint (the paper's
    Table 2 needs 450 MPa: NOTES.md); ``limit_margin`` shrinks every aircraft limit by that
    fraction (``AircraftSpec.with_limits``). Returns ``feasible = False`` with a ``reason``
    (no exception) when no design meets the limits.
    """
    t_start = time.perf_counter()
    if not isinstance(aircraft_spec, AircraftSpec):
        raise ValueError(f"aircraft = {aircraft_spec!r} must be an AircraftSpec")
    sigma = cable_template.material.strength_pa if strength_pa is None else strength_pa
    sigma = check_range("strength", sigma, 0, None, lo_open=True, unit="Pa")
    zd = check_range("drogue-altitude", drogue_altitude_m, -500, 20000, unit="m")
    margin = check_range("limit-margin", limit_margin, 0.0, 0.5)
    ac = aircraft_spec.with_limits(margin=margin) if margin > 0 else aircraft_spec

    v_s = _stall_speed(ac, 2000.0)
    w_c = 0.2
    d0 = _start_diameter(ac, cable_template, drogue, sigma, zd, 1.5 * v_s, w_c)
    scale = (1.5 * v_s / w_c, w_c, d0)
    prob = _Problem(ac, cable_template, drogue, sigma, zd, scale)
    bounds = [(20.0 / scale[0], 20000.0 / scale[0]), (0.005 / scale[1], 2.0 / scale[1]),
              (DIAMETER_BOUNDS_M[0] / scale[2], DIAMETER_BOUNDS_M[1] / scale[2])]

    best, best_bad = _grid_start(prob, d0, v_s, *grid)
    if best is None:
        if best_bad is None:
            return _infeasible(ac, "no taut cable equilibrium with a trimmed aircraft on the start grid", prob, t_start)
        x1, v1 = _phase1(prob, best_bad[1], bounds)
        p1 = prob.point(x1)
        if not p1.feasible:
            bad = [k for k, v in p1.margins.items() if v < -FEASIBLE_TOL] if p1.ok else []
            return _infeasible(
                ac,
                "no design meets the limits; least violation " + ", ".join(f"{k} {-p1.margins[k]:.3g}" for k in bad)
                + " (fractions of the limits)", prob, t_start, p1,
            )
        x0 = x1
    else:
        x0 = best[1]
    prob.rd_scale = max(prob.point(x0).drogue_radius_m, 1e-3)

    cons = [{"type": "ineq", "fun": (lambda x, i=i: prob.values(x)[1][i]), "jac": (lambda x, i=i: prob.gradients(x)[1][i])} for i in range(len(prob.names))]
    res = minimize(
        lambda x: prob.values(x)[0], x0, jac=lambda x: prob.gradients(x)[0], method="SLSQP",
        bounds=bounds, constraints=cons, options={"maxiter": maxiter, "ftol": ftol},
    )
    x_opt = res.x
    p = prob.point(x_opt)
    p_start = prob.point(x0)
    if not p.feasible or (p_start.feasible and p.drogue_radius_m > p_start.drogue_radius_m):
        # SLSQP ended outside the limits (or worse than its start): keep the better feasible point
        if p_start.feasible:
            p, x_opt = p_start, x0
        else:
            bad = [k for k, v in p.margins.items() if v < -FEASIBLE_TOL] if p.ok else []
            return _infeasible(ac, f"optimiser ended outside the limits ({', '.join(bad) or p.error}): {res.message}", prob, t_start, p)
    eig = None
    if stability:
        eig = _max_real_eigenvalue_nd(p.equilibrium)
    return _design_from(ac, p, True, "", res.nit, prob.evaluations, time.perf_counter() - t_start, eig)


def _max_real_eigenvalue_nd(eq: CableEquilibrium):
    """Largest real part of the linearised cable's eigenvalues (theta = omega t)."""
    from .stability import stability_of

    return float(stability_of(eq).max_real_eigenvalue_nd)


def _design_from(ac, p: DesignPoint, feasible, reason, nit, nev, wall, eig) -> OrbitDesign:
    eq, tr = p.equilibrium, p.trim
    active = tuple(k for k, v in p.margins.items() if v < ACTIVE_TOL)
    return OrbitDesign(
        aircraft=ac.name, feasible=feasible, radius_m=p.radius_m, omega_rad_s=p.omega_rad_s,
        diameter_m=p.diameter_m, drogue_radius_m=eq.drogue_radius_m,
        towpoint_altitude_m=eq.towpoint_altitude_m, cable_extension_m=eq.cable_extension_m,
        max_tension_n=eq.max_tension_n, bank_deg=tr.bank_deg, alpha_deg=tr.alpha_deg,
        lift_coefficient=tr.lift_coefficient, load_factor=tr.load_factor, thrust_n=tr.thrust_n,
        power_w=tr.power_w, margins=dict(p.margins), active_constraints=active if feasible else (),
        max_real_eigenvalue_nd=eig, reason=reason, iterations=int(nit), evaluations=int(nev),
        wall_s=wall, point=p,
    )


def _infeasible(ac, reason, prob, t_start, p: DesignPoint | None = None) -> OrbitDesign:
    wall = time.perf_counter() - t_start
    if p is not None and p.ok:
        return _design_from(ac, p, False, reason, 0, prob.evaluations, wall, None)
    nan = math.nan
    return OrbitDesign(
        aircraft=ac.name, feasible=False, radius_m=nan, omega_rad_s=nan, diameter_m=nan,
        drogue_radius_m=nan, towpoint_altitude_m=nan, cable_extension_m=nan, max_tension_n=nan,
        bank_deg=nan, alpha_deg=nan, lift_coefficient=nan, load_factor=nan, thrust_n=nan,
        power_w=nan, margins={}, active_constraints=(), max_real_eigenvalue_nd=None, reason=reason,
        evaluations=prob.evaluations, wall_s=wall,
    )


# --------------------------------------------------------------------------------------------
# the paper's variations (Tables 2-3)


@dataclass(frozen=True)
class VariationCase:
    """One parameter variation of the paper's Sec. V.B (baseline values unless changed).

    ``in_paper_copy`` is True for the rows our copy of Tables 2-3 prints; the others are inferred
    from the paper's words and have no paper values here (``PAPER_TABLES``).
    """

    name: str
    label: str
    drogue_mass_kg: float = 10.0
    drogue_cda_m2: float = 2.0
    length_m: float = 3000.0
    bank_max_deg: float | None = None
    cl_max: float | None = None
    in_paper_copy: bool = False

    def aircraft_spec(self, ac: AircraftSpec) -> AircraftSpec:
        """The aircraft with this case's limits (C_Lmax changes add Delta C_D0 = 0.1 Delta C_Lmax)."""
        return ac.with_limits(bank_max_deg=self.bank_max_deg, cl_max=self.cl_max)

    def cable(self, template: CableSpec | None = None) -> CableSpec:
        """Cable template with this case's length."""
        return replace(template or CableSpec(), length_m=self.length_m)

    def drogue(self) -> DrogueSpec:
        """This case's drogue."""
        return DrogueSpec(mass_kg=self.drogue_mass_kg, cda_m2=self.drogue_cda_m2)

    def cli_options(self) -> list:
        """The ``flighttow optimize`` options that select this case."""
        opts = []
        if self.drogue_mass_kg != 10.0:
            opts += ["--drogue-mass", f"{self.drogue_mass_kg:g}"]
        if self.drogue_cda_m2 != 2.0:
            opts += ["--drogue-cda", f"{self.drogue_cda_m2:g}"]
        if self.length_m != 3000.0:
            opts += ["--length", f"{self.length_m:g}"]
        if self.bank_max_deg is not None:
            opts += ["--bank-max-deg", f"{self.bank_max_deg:g}"]
        if self.cl_max is not None:
            opts += ["--cl-max", f"{self.cl_max:g}"]
        return opts


PAPER_VARIATIONS: tuple = (
    VariationCase("baseline", "Baseline", in_paper_copy=True),
    VariationCase("md50", "m_d = 50 kg", drogue_mass_kg=50.0, in_paper_copy=True),
    VariationCase("L2km", "L = 2 km", length_m=2000.0, in_paper_copy=True),
    VariationCase("phi50", "phi_max = 50 deg", bank_max_deg=50.0, in_paper_copy=True),
    VariationCase("cl13", "C_Lmax = 1.3", cl_max=1.3, in_paper_copy=True),
    # inferred from the paper's words (17 variations; payloads up to 500 kg, a 100 kg drogue in
    # Fig. 6, a 1 km cable, C_D A_d from 0.5 to 3 m^2, lengths "on the order of 2-4 km"): no values
    VariationCase("md25", "m_d = 25 kg", drogue_mass_kg=25.0),
    VariationCase("md100", "m_d = 100 kg", drogue_mass_kg=100.0),
    VariationCase("md500", "m_d = 500 kg", drogue_mass_kg=500.0),
    VariationCase("L1km", "L = 1 km", length_m=1000.0),
    VariationCase("L4km", "L = 4 km", length_m=4000.0),
    VariationCase("L5km", "L = 5 km", length_m=5000.0),
    VariationCase("cda05", "C_D A_d = 0.5 m^2", drogue_cda_m2=0.5),
    VariationCase("cda1", "C_D A_d = 1 m^2", drogue_cda_m2=1.0),
    VariationCase("cda3", "C_D A_d = 3 m^2", drogue_cda_m2=3.0),
    VariationCase("phi60", "phi_max = 60 deg", bank_max_deg=60.0),
    VariationCase("cl12", "C_Lmax = 1.2", cl_max=1.2),
    VariationCase("cl15", "C_Lmax = 1.5", cl_max=1.5),
)
"""The variations run by the reproduction: the five rows of the paper copy, then inferred ones."""

PAPER_TABLES: dict = {
    # (case, aircraft): Table 2 (r m, omega rad/s, d mm) + Table 3 (r_d m, max Re lambda, extension m)
    ("baseline", "orion"): (468.05, 0.240, 1.39, 3.28, -0.0698, 2.28),
    ("baseline", "light"): (213.78, 0.246, 1.27, 1.48, -0.0669, 2.29),
    ("baseline", "fighter"): (565.61, 0.218, 1.28, 6.18, -0.0720, 2.99),
    ("md50", "orion"): (483.01, 0.236, 2.85, 5.78, -0.1046, 2.36),
    ("md50", "light"): (220.93, 0.233, 2.36, 3.54, -0.0856, 3.16),
    ("md50", "fighter"): (587.01, 0.214, 2.63, 11.32, -0.1089, 2.81),
    ("L2km", "orion"): (430.37, 0.250, 1.11, 7.33, -0.0739, 2.13),
    ("L2km", "light"): (186.40, 0.279, 1.57, 2.45, -0.0781, 1.01),
    ("L2km", "fighter"): (529.59, 0.226, 0.76, 13.38, -0.0741, 4.62),
    ("phi50", "orion"): (570.81, 0.143, 1.86, 10.68, -0.0781, 1.38),
    ("phi50", "light"): (221.63, 0.230, 1.37, 1.85, -0.0667, 2.02),
    ("phi50", "fighter"): (688.27, 0.130, 1.49, 17.03, -0.0864, 2.14),
    ("cl13", "orion"): (402.73, 0.259, 1.35, 2.04, -0.0690, 2.23),
    ("cl13", "light"): (188.46, 0.244, 1.27, 1.47, -0.0639, 2.31),
    ("cl13", "fighter"): (483.46, 0.236, 1.39, 3.65, -0.0701, 2.32),
}
"""Tables 2 and 3 of the paper copy (Williams & Trivailo), the rows it prints."""

PAPER_SUSPECT_ROWS: dict = {
    ("L2km", "light"): "misprint suspected: its Table 3 drogue radius does not follow from its Table 2 inputs, and at "
                       "those inputs the light aircraft needs about 320 hp, over its 300 hp limit (paper NOTES.md); "
                       "judge it on d and r_d",
}
"""Rows of the paper copy known to be inconsistent with the paper itself, with why."""

PAPER_COLUMNS = ("radius_m", "omega_rad_s", "diameter_mm", "drogue_radius_m", "max_real_eigenvalue_nd", "cable_extension_m")
"""Order of the values in ``PAPER_TABLES`` (keys of ``OrbitDesign.as_dict``)."""

PAPER_STRENGTH_PA = 450e6
"""sigma_ut of the strength constraint that reproduces Table 2 (NOTES: Table 1's 'Plasma')."""


def case_by_name(name: str) -> VariationCase:
    """Look up a variation by its short name; ValueError lists the choices."""
    for c in PAPER_VARIATIONS:
        if c.name == name:
            return c
    raise ValueError(f"case = {name!r} is unknown: choose one of {', '.join(c.name for c in PAPER_VARIATIONS)}")


def run_case(case: VariationCase, aircraft_name: str, *, strength_pa: float = PAPER_STRENGTH_PA,
             n_masses: int = 200, stability: bool = True) -> dict:
    """Optimise one (variation, aircraft) pair; a picklable dict with the cable shape.

    Keys: those of ``OrbitDesign.as_dict`` plus ``case``, ``positions_rot_m`` (n,3) and
    ``towpoint_rot_m`` (3,) of the optimum (absent when infeasible).
    """
    from .specs import aircraft

    ac = case.aircraft_spec(aircraft(aircraft_name))
    cable = replace(case.cable(), n_masses=n_masses)
    design = optimize_orbit(ac, cable, case.drogue(), strength_pa=strength_pa, stability=stability)
    out = design.as_dict()
    out["case"] = case.name
    out["aircraft"] = aircraft_name
    if design.point is not None and design.point.equilibrium is not None:
        out["positions_rot_m"] = design.point.equilibrium.positions_rot_m.copy()
        out["towpoint_rot_m"] = design.point.equilibrium.towpoint_rot_m.copy()
    return out


# --------------------------------------------------------------------------------------------
# parallel execution


def _want_progress(progress) -> bool:
    if progress is None:
        return sys.stderr.isatty()
    return bool(progress)


def map_parallel(fn, arg_tuples, *, executor: Executor | None = None, workers: int | None = None,
                 progress=None, desc: str = "") -> list:
    """``[fn(*a) for a in arg_tuples]`` through a ``concurrent.futures`` executor, in order.

    ``executor``: any Executor (Dask's ``client.get_executor()``, Ray's, a thread pool...);
    when None, a ``ProcessPoolExecutor(workers)`` is made and shut down here (``workers = 1``
    runs serially in this process). ``fn`` must be picklable for process pools. ``progress``:
    a tqdm bar on stderr (default: only when stderr is a terminal).
    """
    from concurrent.futures import as_completed

    from tqdm import tqdm

    arg_tuples = list(arg_tuples)
    show = _want_progress(progress)
    if executor is None and (workers is not None and int(workers) <= 1):
        return [fn(*a) for a in tqdm(arg_tuples, desc=desc, disable=not show)]
    own = executor is None
    if own:
        executor = ProcessPoolExecutor(max_workers=None if workers is None else int(workers))
    try:
        futures = {executor.submit(fn, *a): i for i, a in enumerate(arg_tuples)}
        results = [None] * len(arg_tuples)
        for fut in tqdm(as_completed(futures), total=len(futures), desc=desc, disable=not show):
            results[futures[fut]] = fut.result()
        return results
    finally:
        if own:
            executor.shutdown()


def run_cases(cases=PAPER_VARIATIONS, aircraft_names=("orion", "light", "fighter"), *,
              executor: Executor | None = None, workers: int | None = None, progress=None,
              strength_pa: float = PAPER_STRENGTH_PA, n_masses: int = 200, stability: bool = True) -> list:
    """``run_case`` for every (case, aircraft), in parallel; results in case-major order."""
    tasks = [(c, a) for c in cases for a in aircraft_names]
    return map_parallel(
        _case_task, [(c, a, strength_pa, n_masses, stability) for c, a in tasks],
        executor=executor, workers=workers, progress=progress, desc="optima",
    )


def _case_task(case, aircraft_name, strength_pa, n_masses, stability):
    return run_case(case, aircraft_name, strength_pa=strength_pa, n_masses=n_masses, stability=stability)


# --------------------------------------------------------------------------------------------
# sweeps (Figs. 3-4)

SWEEP_OMEGAS_RAD_S = (0.1, 0.15, 0.2, 0.25, 0.3, 0.4)
"""Angular velocities of Fig. 3 (the paper does not list them; it names 0.1, 0.15 and 0.2 rad/s
as the only ones that every aircraft could fly in Fig. 4)."""


@dataclass(frozen=True)
class DrogueRadiusSweep:
    """r_d over towpoint speed V (columns) for several omegas (rows); nan where no equilibrium.

    ``feasible[name]`` (same shape) is True where that aircraft can trim within its limits
    (Fig. 4); ``violated[name]`` holds the names of the limits exceeded (or 'trim' / 'no
    equilibrium').
    """

    omegas_rad_s: np.ndarray
    speeds_m_s: np.ndarray
    drogue_radius_m: np.ndarray
    towpoint_altitude_m: np.ndarray
    feasible: dict
    violated: dict
    diameter_m: float
    length_m: float


def _sweep_task(cable, drogue, aircraft_specs, omega, speeds, drogue_altitude_m):
    rd, h = [], []
    feas = {a.name: [] for a in aircraft_specs}
    viol = {a.name: [] for a in aircraft_specs}
    for v in speeds:
        try:
            eq = solve_equilibrium(cable, drogue, v / omega, omega, drogue_altitude_m)
        except (SolverError, ValueError):
            rd.append(math.nan)
            h.append(math.nan)
            for a in aircraft_specs:
                feas[a.name].append(False)
                viol[a.name].append("no equilibrium")
            continue
        rd.append(eq.drogue_radius_m)
        h.append(eq.towpoint_altitude_m)
        for a in aircraft_specs:
            try:
                tr = trim_turn(a, v / omega, omega, eq.towpoint_altitude_m, eq.tension_rot_n)
                feas[a.name].append(tr.feasible)
                viol[a.name].append(",".join(tr.violated))
            except (SolverError, ValueError):
                feas[a.name].append(False)
                viol[a.name].append("trim")
    return rd, h, feas, viol


def sweep_drogue_radius(
    cable: CableSpec | None = None,
    drogue: DrogueSpec | None = None,
    *,
    omegas_rad_s=SWEEP_OMEGAS_RAD_S,
    speeds_m_s=None,
    aircraft_specs=(),
    drogue_altitude_m: float = 0.0,
    executor: Executor | None = None,
    workers: int | None = None,
    progress=None,
    chunk: int = 10,
) -> DrogueRadiusSweep:
    """Drogue orbit radius against towpoint speed for several omegas (Fig. 3); with
    ``aircraft_specs`` every point is also trimmed for each aircraft (Fig. 4).

    Defaults: the paper's fixed system (L = 3000 m, d = 1 mm, m_d = 10 kg, C_D A_d = 2 m^2,
    200 masses) and V from 20 to 200 m/s in 5 m/s steps. Tasks (one omega x ``chunk`` speeds)
    go through ``map_parallel``.
    """
    cable = cable or CableSpec()
    drogue = drogue or DrogueSpec()
    omegas = np.asarray(omegas_rad_s, dtype=float)
    speeds = np.arange(20.0, 200.0 + 1e-9, 5.0) if speeds_m_s is None else np.asarray(speeds_m_s, dtype=float)
    specs = tuple(aircraft_specs)
    tasks, index = [], []
    for i, w in enumerate(omegas):
        for j0 in range(0, len(speeds), chunk):
            tasks.append((cable, drogue, specs, float(w), speeds[j0:j0 + chunk], drogue_altitude_m))
            index.append((i, j0))
    out = map_parallel(_sweep_task, tasks, executor=executor, workers=workers, progress=progress, desc="sweep")
    rd = np.full((len(omegas), len(speeds)), np.nan)
    h = np.full_like(rd, np.nan)
    feas = {a.name: np.zeros(rd.shape, dtype=bool) for a in specs}
    viol = {a.name: np.full(rd.shape, "", dtype=object) for a in specs}
    for (i, j0), (r_, h_, f_, v_) in zip(index, out):
        k = len(r_)
        rd[i, j0:j0 + k] = r_
        h[i, j0:j0 + k] = h_
        for a in specs:
            feas[a.name][i, j0:j0 + k] = f_[a.name]
            viol[a.name][i, j0:j0 + k] = v_[a.name]
    return DrogueRadiusSweep(omegas, speeds, rd, h, feas, viol, cable.diameter_m, cable.length_m)


# --------------------------------------------------------------------------------------------
# independent cross-check of an optimum


@dataclass(frozen=True)
class ActiveSetSolution:
    """Optimum found on a given pair of active limits (``solve_active_set``)."""

    radius_m: float
    omega_rad_s: float
    diameter_m: float
    drogue_radius_m: float
    margins: dict
    evaluations: int


def solve_active_set(
    ac: AircraftSpec,
    cable_template: CableSpec,
    drogue: DrogueSpec,
    active: tuple,
    guess: tuple,
    *,
    strength_pa: float,
    drogue_altitude_m: float = 0.0,
    d_range: float = 0.25,
) -> ActiveSetSolution:
    """Optimum on two active aircraft limits, solved directly (a cross-check of SLSQP).

    With ``active`` = two margin names (e.g. ('bank', 'cl') or ('cl', 'power')), for each cable
    diameter d the two equations margin = 0 fix (r, omega) (``scipy.optimize.fsolve`` from the
    previous solution); r_d(d) along that curve is then minimised by bounded Brent search over
    d in guess_d (1 -/+ ``d_range``). Raises SolverError if the equations cannot be solved.
    """
    from scipy.optimize import fsolve, minimize_scalar

    if len(active) != 2:
        raise ValueError(f"active = {active!r}: exactly two limits are needed")
    r0, w0, d0 = (float(v) for v in guess)
    state = {"x": np.array([1.0, 1.0]), "n": 0}

    def on_manifold(d):
        def eqs(y):
            p = evaluate_design(ac, cable_template, drogue, y[0] * r0, y[1] * w0, d,
                                strength_pa=strength_pa, drogue_altitude_m=drogue_altitude_m)
            state["n"] += 1
            if not p.ok:
                return [1.0, 1.0]
            return [p.margins[active[0]], p.margins[active[1]]]

        y, info, ier, msg = fsolve(eqs, state["x"], xtol=1e-12, full_output=True)
        if max(abs(v) for v in info["fvec"]) > 1e-9:
            raise SolverError(f"active set {active} at d = {d * 1e3:.4g} mm: {msg}")
        state["x"] = y
        return evaluate_design(ac, cable_template, drogue, y[0] * r0, y[1] * w0, d,
                               strength_pa=strength_pa, drogue_altitude_m=drogue_altitude_m)

    res = minimize_scalar(lambda d: on_manifold(d).drogue_radius_m, bounds=(d0 * (1 - d_range), d0 * (1 + d_range)),
                          method="bounded", options={"xatol": 1e-6 * d0})
    p = on_manifold(res.x)
    return ActiveSetSolution(p.radius_m, p.omega_rad_s, p.diameter_m, p.drogue_radius_m, dict(p.margins), state["n"])
