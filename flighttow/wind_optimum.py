"""The tow-point path that holds the drogue stillest over its target in a steady wind.

Problem (the paper's Eqs. 47-48 carried into wind, where the cable's state is periodic, not
quasi-stationary; ``flighttow.periodic``): over the path parameters q of a ``TowPath`` flown at
the aircraft's constant airspeed (``wind_design.airspeed_circle``) and the cable diameter d,

    minimise   J(q)^2 = rho_exc^2 + (Delta z / 2)^2
    subject to the drogue's periodic mean on the target (centre and altitude: solved exactly by
               ``wind_design.compensate`` inside each evaluation, so not a constraint here),
               every aircraft limit (bank, C_L, load factor, power or thrust; shrunk by the
               limit margin) at every phase of the path (``path_trim.trim_along`` with the
               periodic pull), and the largest segment tension below the breaking load
               (sigma_ut pi d^2 / 4, shrunk by the same margin),

with rho_exc the excursion radius (largest horizontal distance of the drogue from its mean) and
Delta z its altitude range over the period. Freedom is added in stages, each started from the
previous optimum, so that the table shows what each lever buys:

    circle     radius r, airspeed V_a, diameter d
    ellipse    + ellipse amplitude e and orientation psi_e
    altitude   + first harmonic of altitude (z_c cos phi + z_s sin phi: a tilted orbit)
    speed      + a first harmonic of phase on top of the constant-airspeed timing (da, db)

Optimiser: COBYLA (derivative-free, with inequality constraints): J is a maximum over the
period's samples and the constraints are minima over phases, so both are only piecewise
smooth; finite-difference gradients of SLSQP stalled on the kinks in trial runs. Evaluations
use a reduced cable of ``design_masses`` lumped masses (40 by default: at the light aircraft's
calm optimum in a 5 m/s wind the n = 40 excursion radius and altitude range are within 1 % of
n = 200's, measured: 26.16 / 105.8 m against 26.33 / 105.4 m); the optimum is then re-solved
with the cable's own masses, and its numbers, limits and Floquet multipliers are the ones
reported (the reduced optimum keeps ``REDUCED_SAFETY`` = 0.5 % of every limit in hand for that).

No path meets the limits (even the start, the calm optimum with its margin, moved onto the
target): ``feasible = False`` with the limits that fail; a wind at or above the airspeed:
``feasible = False`` with that reason.

Tests (tests/test_wind_optimum.py, small n): the result meets the limits it reports at every
phase of an independent re-trim; more freedom never ends worse than less (each stage starts
from the previous optimum); a wind faster than the airspeed is infeasible with its reason.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .specs import AircraftSpec, CableSpec, DrogueSpec, check_int, check_range, check_wind

STAGES = ("circle", "ellipse", "altitude", "speed")
"""The freedom stages, in order (see the module docstring)."""

_VARS = {
    "circle": ("radius", "airspeed", "diameter"),
    "ellipse": ("ellipse", "ellipse_angle"),
    "altitude": ("altitude_cos", "altitude_sin"),
    "speed": ("speed_sin", "speed_cos"),
}
REDUCED_SAFETY = 0.005
"""Margin (fraction of each limit) the reduced-cable optimum keeps, so that the re-solve with the
full cable still meets the limits: the light aircraft in 10 m/s, designed on the limit at n = 40,
exceeded its power limit by 0.26 % at n = 200 (measured)."""
CONSTRAINT_TOL = 1e-3
"""Tolerance on the limits at the re-solved optimum; a limit whose margin there is below
REDUCED_SAFETY + CONSTRAINT_TOL counts as active (the optimiser pushed against it)."""


@dataclass
class WindStage:
    """One freedom stage's optimum (reduced model): J, excursion, altitude range, margins, cost."""

    freedom: str
    variables: dict
    j_m: float
    excursion_radius_m: float
    altitude_range_m: float
    margins: dict
    feasible: bool
    evaluations: int
    wall_s: float

    def as_dict(self) -> dict:
        """JSON-ready."""
        return dict(self.__dict__)


@dataclass
class WindDesign:
    """The result of ``optimize_in_wind`` (SI units; see the module docstring).

    ``path``: the designed ``TowPath`` (compensated: its centre and altitude put the drogue mean
    on the target); ``state``: its periodic state with the cable's own masses; ``trim``: the
    aircraft along it; ``stages``: each freedom stage's optimum on the reduced model.
    """

    feasible: bool
    reason: str | None
    path: object = None
    diameter_mm: float | None = None
    state: object = None
    trim: object = None
    breaking_tension_n: float | None = None
    active_constraints: tuple = ()
    stages: list = field(default_factory=list)
    wind: dict = field(default_factory=dict)
    target_enu_m: tuple = (0.0, 0.0, 0.0)
    wall_s: float = 0.0

    def as_dict(self) -> dict:
        """The JSON of ``flighttow optimize --wind-speed``."""
        out = {"feasible": self.feasible, "reason": self.reason, "wind": self.wind,
               "target_enu_m": list(self.target_enu_m), "stages": [s.as_dict() for s in self.stages],
               "wall_s": self.wall_s, "breaking_tension_n": self.breaking_tension_n,
               "active_constraints": list(self.active_constraints), "diameter_mm": self.diameter_mm,
               "path": None, "drogue": None, "tension_min_n": None, "tension_max_n": None, "floquet": None}
        if self.state is not None:
            st = self.state
            m = st.drogue_mean_enu_m
            out.update({
                "path": self.path.as_dict(),
                "drogue": {
                    "target_altitude_m": float(self.target_enu_m[2]),
                    "offset_from_target_m": float(math.hypot(m[0] - self.target_enu_m[0], m[1] - self.target_enu_m[1])),
                    "altitude_mean_m": float(m[2]), "altitude_range_m": float(st.altitude_range_m),
                    "excursion_radius_m": float(st.excursion_radius_m), "drift_m_s": [0.0, 0.0],
                },
                "tension_min_n": float(st.top_tension_min_n), "tension_max_n": float(st.top_tension_max_n),
                "max_segment_tension_n": float(st.max_segment_tension_n),
                "floquet": None if st.floquet is None else st.floquet.as_dict(),
                "trim": None if self.trim is None else self.trim.as_dict(),
                "periodic": {"residual": st.residual, "masses": st.model.n, "wall_s": st.wall_s},
            })
        return out


class _Problem:
    """Evaluations of J and the constraints at scaled variables (cached; warm-started solves)."""

    def __init__(self, ac, length_m, material, n, drogue, wind, shear, z_ref, target, limit_margin, base):
        self.ac, self.length_m, self.material, self.n = ac, length_m, material, n
        self.drogue, self.wind, self.shear, self.z_ref = drogue, np.asarray(wind, float), shear, z_ref
        self.target = np.asarray(target, float)
        self.margin = limit_margin
        self.base = dict(base)        # variable values the current stage does not change
        self.names: tuple = ()
        self.scale: dict = {}
        self.cache: dict = {}
        self.evaluations = 0
        self._warm = None             # (centre_e, centre_n, altitude, masses) of the last good solve

    def values_of(self, z) -> dict:
        """Physical variables from scaled ones (stage variables) and the base."""
        v = dict(self.base)
        for name, zi in zip(self.names, z):
            v[name] = float(zi) * self.scale[name]
        return v

    def wind_at(self, z_m: float) -> np.ndarray:
        """The steady wind at altitude z (ENU, m/s)."""
        from .cable.model import wind_at

        return self.wind * float(wind_at(float(z_m), self.wind, self.z_ref, self.shear, 0.0))

    def evaluate(self, z):
        """(J, constraints (array, >= 0 feasible), details) at scaled variables ``z``."""
        key = tuple(np.round(np.asarray(z, float), 12))
        if key in self.cache:
            return self.cache[key]
        self.evaluations += 1
        try:
            out = self._evaluate(self.values_of(z))
        except Exception as exc:  # noqa: BLE001 - any failure of a candidate is a bad candidate
            out = (1e6, np.full(len(self.constraint_names()), -1.0), {"error": f"{type(exc).__name__}: {exc}"})
        self.cache[key] = out
        return out

    def constraint_names(self) -> list[str]:
        """Names of the inequality constraints."""
        lim = ["bank", "cl", "load_factor", "power" if self.ac.power_limited else "thrust"]
        return lim + ["strength"]

    def _evaluate(self, v: dict, *, n: int | None = None, floquet: int = 0):
        from .cable.model import CableModel
        from .errors import SolverError
        from .path_trim import trim_periodic
        from .periodic import solve_periodic
        from .wind_design import airspeed_circle, compensate

        n = self.n if n is None else n
        cable = CableSpec(self.length_m, v["diameter"], n, self.material)
        model = CableModel.from_specs(cable, self.drogue, tuple(self.wind), wind_shear_exponent=self.shear,
                                      wind_ref_altitude_m=self.z_ref)
        # the last good candidate's centre and altitude start the compensation (its state does not:
        # Newton from a neighbour's periodic state took ~10x longer than from the calm start, measured)
        warm = self._warm if (self._warm is not None and self._warm[3] == n) else None
        ce, cn, h0 = (warm[0], warm[1], warm[2]) if warm else (self.base["centre_east"], self.base["centre_north"],
                                                             self.base["altitude"])
        va = v["airspeed"]
        circ = airspeed_circle(v["radius"], va, h0, self.wind_at(h0)[:2], centre_en_m=(ce, cn))
        path = circ.with_(ellipse_m=v["ellipse"], ellipse_angle_rad=v["ellipse_angle"], altitude_cos_m=v["altitude_cos"],
                          altitude_sin_m=v["altitude_sin"], speed_sin=circ.speed_sin + v["speed_sin"],
                          speed_cos=circ.speed_cos + v["speed_cos"])

        def solve(m, p, x0):
            """A periodic solve (from the compensation's moved state, else the calm start)."""
            try:
                return solve_periodic(m, p, x0=x0, floquet=floquet, coarse_n=() if n <= 40 else "auto")
            except (SolverError, ValueError):
                if x0 is None:
                    raise
                return solve_periodic(m, p, floquet=floquet, coarse_n=() if n <= 40 else "auto")

        comp = compensate(model, path, self.target, solve=solve)
        st = comp.state
        self._warm = (comp.path.centre_east_m, comp.path.centre_north_m, comp.path.altitude_m, n)
        tr = trim_periodic(self.ac, st, self.wind_at, limit_margin=self.margin)
        breaking = cable.breaking_tension_n * (1.0 - self.margin)
        cons = np.array([tr.margins[k] for k in self.constraint_names()[:-1]]
                        + [1.0 - st.max_segment_tension_n / breaking])
        j = math.hypot(st.excursion_radius_m, 0.5 * st.altitude_range_m)
        return j, cons, {"comp": comp, "trim": tr, "cable": cable}


def _start(ac, cable_template, drogue, target_z, limit_margin):
    """The calm optimum with the limit margin (the start of the circle stage)."""
    from .design import optimize_orbit

    d = optimize_orbit(ac, cable_template, drogue, limit_margin=limit_margin, stability=False,
                       drogue_altitude_m=target_z, strength_pa=cable_template.material.strength_pa * (1.0 - limit_margin))
    return d


def optimize_in_wind(ac: AircraftSpec, cable_template: CableSpec, drogue: DrogueSpec, wind_enu_m_s, *,
                     wind_shear_exponent: float = 0.0, wind_ref_altitude_m: float = 10.0, drogue_altitude_m: float = 0.0,
                     limit_margin: float = 0.05, freedom: str = "speed", design_masses: int = 40,
                     max_evaluations: int = 60, log=None) -> WindDesign:
    """Design the path in wind (see the module docstring); ``freedom`` is the last stage to run.

    ``cable_template`` gives length, masses (of the final re-solve) and material; its diameter is
    replaced by the design's. ``max_evaluations`` bounds each stage's COBYLA run.
    """
    from scipy.optimize import minimize

    t_start = time.perf_counter()
    w = np.asarray(wind_enu_m_s, dtype=float)
    if w.shape != (3,) or not np.all(np.isfinite(w)):
        raise ValueError(f"wind = {wind_enu_m_s!r} must be three finite ENU components, m/s")
    if freedom not in STAGES:
        raise ValueError(f"freedom = {freedom!r} is unknown: choose one of {', '.join(STAGES)}")
    margin = check_range("limit-margin", limit_margin, 0.0, 0.5)
    n_design = check_int("design-masses", design_masses, 4, 1000)
    max_ev = check_int("max-evaluations", max_evaluations, 1, 100000)
    _, _, shear, z_ref = check_wind(None, None, wind_shear_exponent, wind_ref_altitude_m)
    target = (0.0, 0.0, check_range("drogue-altitude", drogue_altitude_m, -500.0, 20000.0, unit="m"))
    wind_info = {"enu_m_s": [float(x) for x in w], "speed_m_s": float(math.hypot(w[0], w[1])),
                 "shear_exponent": shear, "ref_altitude_m": z_ref}
    calm = _start(ac, cable_template, drogue, target[2], margin)
    if not calm.feasible:
        return WindDesign(False, f"no calm optimum to start from: {calm.reason}", wind=wind_info, target_enu_m=target,
                          wall_s=time.perf_counter() - t_start)
    va0 = calm.radius_m * calm.omega_rad_s
    base = {"radius": calm.radius_m, "airspeed": va0, "diameter": calm.diameter_mm * 1e-3, "ellipse": 0.0,
            "ellipse_angle": 0.0, "altitude_cos": 0.0, "altitude_sin": 0.0, "speed_sin": 0.0, "speed_cos": 0.0,
            "centre_east": 0.0, "centre_north": 0.0, "altitude": calm.towpoint_altitude_m}
    if math.hypot(w[0], w[1]) >= va0:
        return WindDesign(False, f"a wind of {math.hypot(w[0], w[1]):.1f} m/s is not slower than the airspeed {va0:.1f} m/s: "
                          "no ground-fixed orbit can be flown", wind=wind_info, target_enu_m=target,
                          wall_s=time.perf_counter() - t_start)
    prob = _Problem(ac, cable_template.length_m, cable_template.material, n_design, drogue, w, shear, z_ref, target, margin, base)
    scales = {"radius": calm.radius_m, "airspeed": va0, "diameter": calm.diameter_mm * 1e-3, "ellipse": 0.1 * calm.radius_m,
              "ellipse_angle": math.pi, "altitude_cos": 50.0, "altitude_sin": 50.0, "speed_sin": 0.1, "speed_cos": 0.1}
    stages = []
    for stage in STAGES[: STAGES.index(freedom) + 1]:
        t0 = time.perf_counter()
        prob.names = tuple(n for s in STAGES[: STAGES.index(stage) + 1] for n in _VARS[s])
        prob.scale = {k: scales[k] for k in prob.names}
        prob.cache.clear()
        z0 = np.array([prob.base[k] / prob.scale[k] for k in prob.names])
        ev0 = prob.evaluations
        cons = [{"type": "ineq", "fun": (lambda z, i=i: prob.evaluate(z)[1][i] - REDUCED_SAFETY)}
                for i in range(len(prob.constraint_names()))]
        res = minimize(lambda z: prob.evaluate(z)[0], z0, method="COBYLA", constraints=cons,
                       options={"rhobeg": 0.05, "maxiter": max_ev, "tol": 1e-3})
        # the best feasible point met (COBYLA's last iterate may sit slightly outside)
        best = min(((j, k) for k, (j, c, _) in prob.cache.items() if np.all(c >= REDUCED_SAFETY - 1e-6)), default=None)
        if best is None:
            j0, c0, info0 = prob.evaluate(z0)
            names = prob.constraint_names()
            bad = [f"{names[i]} {-c0[i]:.3g}" for i in range(len(c0)) if c0[i] < 0]
            why = info0.get("error") or ("limits exceeded at the start (fractions of the limits): " + ", ".join(bad))
            stages.append(WindStage(stage, prob.values_of(z0), j0, math.nan, math.nan,
                                    dict(zip(names, map(float, c0))), False, prob.evaluations - ev0, time.perf_counter() - t0))
            if not any(s.feasible for s in stages):
                return WindDesign(False, f"no path meets the limits ({stage} stage): {why}", stages=stages, wind=wind_info,
                                  target_enu_m=target, wall_s=time.perf_counter() - t_start)
            break
        z_best = np.array(best[1])
        j, c, info = prob.evaluate(z_best)
        st = info["comp"].state
        prev = stages[-1] if stages and stages[-1].feasible else None
        if prev is not None and j > prev.j_m:
            # no improvement on the previous stage (its optimum re-evaluated here can differ by the
            # compensation's 1 m altitude tolerance): keep it, the extra freedom at zero
            stages.append(WindStage(stage, dict(prev.variables), prev.j_m, prev.excursion_radius_m, prev.altitude_range_m,
                                    dict(prev.margins), True, prob.evaluations - ev0, time.perf_counter() - t0))
            continue
        stages.append(WindStage(stage, prob.values_of(z_best), j, st.excursion_radius_m, st.altitude_range_m,
                                dict(zip(prob.constraint_names(), map(float, c))), True, prob.evaluations - ev0,
                                time.perf_counter() - t0))
        prob.base.update(prob.values_of(z_best))
        if log:
            log(f"{stage}: J {j:.2f} m (excursion {st.excursion_radius_m:.2f} m, altitude range {st.altitude_range_m:.2f} m), "
                f"{prob.evaluations - ev0} evaluations, {time.perf_counter() - t0:.1f} s")
        if res.status not in (0, 1, 2) and log:
            log(f"{stage}: COBYLA: {res.message}")
    # the best stage's variables, re-solved with the cable's own masses
    good = [s for s in stages if s.feasible]
    chosen = min(good, key=lambda s: s.j_m)
    j, c, info = prob._evaluate(chosen.variables, n=cable_template.n_masses, floquet=6)
    names = prob.constraint_names()
    active = tuple(names[i] for i in range(len(c)) if c[i] < REDUCED_SAFETY + CONSTRAINT_TOL)
    feasible = bool(np.all(c >= -CONSTRAINT_TOL))
    reason = None if feasible else ("the re-solve with the full cable exceeds " +
                                    ", ".join(f"{names[i]} by {-c[i]:.3g}" for i in range(len(c)) if c[i] < -CONSTRAINT_TOL))
    comp = info["comp"]
    return WindDesign(feasible, reason, comp.path, chosen.variables["diameter"] * 1e3, comp.state, info["trim"],
                      info["cable"].breaking_tension_n, active, stages, wind_info, target, time.perf_counter() - t_start)
