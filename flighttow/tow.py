"""The cable alone behind a towpoint prescribed on a horizontal circle (inertial ENU frame).

Towpoint: p(t) = (r cos theta, r sin theta, h), counter-clockwise seen from above (the paper's
omega about +z). From a hanging start the orbit rate ramps up smoothly,

    omega(t) = omega s(t / T),  s(u) = 3 u^2 - 2 u^3  (0 <= u <= 1),  theta = int omega dt,

so the towpoint starts at rest; from the equilibrium start the rate is omega from t = 0 and
the cable starts in the rotating-frame equilibrium shape moved into the inertial frame.

Cable numerics: ``lumping`` and ``integrator`` (``flighttow.cable.numerics``; the ``tow`` command
uses the centred lumping and the implicit integrator unless told otherwise); the result's JSON
says which, with the implicit integrator's step report (``step_s``, ``reduced_steps``).

Reported steady values are means over the last whole orbit: the drogue's horizontal distance
from the orbit axis and the top tension. The test (tests/test_tow.py) checks that a hanging
start settles to the equilibrium's drogue radius (within 5 %) and that the equilibrium start
stays there.

Hanging start: without ``altitude_m`` the tow point is put where the hanging drogue starts at
``drogue_altitude_m`` (the hanging cable reaches further down than the orbiting one), and the
reference equilibrium is the one for that tow point altitude. The result's ``warnings``
(``flighttow.ground``) say when the drogue or the cable goes more than 1 m below sea level
(the ground plane of ``--ground``).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from .cable.implicit import make_integrator
from .cable.model import CableModel, hanging_positions
from .cable.numerics import check_integrator, check_lumping, default_integrator, default_lumping
from .equilibrium import solve_equilibrium
from .errors import SimulationError
from .specs import CableSpec, DrogueSpec, check_range


@dataclass(frozen=True)
class CircularTowpoint:
    """Towpoint on a circle with an optional smooth ramp-up of the rate."""

    radius_m: float
    omega_rad_s: float
    altitude_m: float
    ramp_s: float = 0.0

    def theta(self, t: float) -> tuple[float, float, float]:
        """(theta, theta_dot, theta_ddot) at time t."""
        w, T = self.omega_rad_s, self.ramp_s
        if T <= 0.0 or t >= T:
            return w * (t - T / 2.0) if T > 0 else w * t, w, 0.0
        u = max(t, 0.0) / T
        return w * T * (u**3 - u**4 / 2.0), w * (3 * u**2 - 2 * u**3), w * (6 * u - 6 * u**2) / T

    def state(self, t: float):
        """(position, velocity, acceleration) (3,) each, ENU."""
        th, thd, thdd = self.theta(t)
        c, s = math.cos(th), math.sin(th)
        r = self.radius_m
        p = np.array([r * c, r * s, self.altitude_m])
        v = np.array([-r * s * thd, r * c * thd, 0.0])
        a = np.array([-r * s * thdd - r * c * thd**2, r * c * thdd - r * s * thd**2, 0.0])
        return p, v, a


@dataclass
class TowResult:
    """Time histories and steady summary of a prescribed-towpoint run."""

    t_s: np.ndarray
    towpoint_enu_m: np.ndarray
    drogue_enu_m: np.ndarray
    top_force_enu_n: np.ndarray
    t_nodes_s: np.ndarray
    nodes_enu_m: np.ndarray
    sim_s: float
    wall_s: float
    dt_s: float
    radius_m: float
    omega_rad_s: float
    altitude_m: float
    start: str
    equilibrium: object = None
    extra: dict = field(default_factory=dict)

    def last_orbit(self) -> np.ndarray:
        """Boolean mask of the samples in the last whole orbit."""
        period = 2 * math.pi / self.omega_rad_s
        return self.t_s >= self.t_s[-1] - period

    @property
    def drogue_radius_m(self) -> float:
        """Mean drogue distance from the orbit axis over the last orbit."""
        m = self.last_orbit()
        return float(np.mean(np.hypot(self.drogue_enu_m[m, 0], self.drogue_enu_m[m, 1])))

    @property
    def top_tension_n(self) -> float:
        """Mean tension at the towpoint over the last orbit."""
        m = self.last_orbit()
        return float(np.mean(np.linalg.norm(self.top_force_enu_n[m], axis=1)))

    @property
    def drogue_altitude_m(self) -> float:
        """Mean drogue altitude over the last orbit."""
        return float(np.mean(self.drogue_enu_m[self.last_orbit(), 2]))

    def as_dict(self) -> dict:
        """JSON-ready summary (the CLI contract's keys and more)."""
        d = {
            "radius_m": self.radius_m,
            "omega_rad_s": self.omega_rad_s,
            "altitude_m": self.altitude_m,
            "start": self.start,
            "sim_s": self.sim_s,
            "wall_s": self.wall_s,
            "realtime_factor": self.sim_s / self.wall_s if self.wall_s > 0 else math.inf,
            "dt_s": self.dt_s,
            "drogue_radius_m": self.drogue_radius_m,
            "drogue_altitude_m": self.drogue_altitude_m,
            "top_tension_n": self.top_tension_n,
        }
        if self.equilibrium is not None:
            d["equilibrium_drogue_radius_m"] = self.equilibrium.drogue_radius_m
            d["equilibrium_top_tension_n"] = self.equilibrium.top_tension_n
        d.update(self.extra)
        return d


def simulate_tow(
    cable: CableSpec,
    drogue: DrogueSpec,
    radius_m: float,
    omega_rad_s: float,
    duration_s: float,
    *,
    altitude_m: float | None = None,
    drogue_altitude_m: float = 0.0,
    start: str = "hanging",
    ramp_s: float | None = None,
    step_s: float = 0.02,
    ground: bool = False,
    node_rate_hz: float = 2.0,
    progress: bool | None = None,
    lumping: str | None = None,
    integrator: str | None = None,
) -> TowResult:
    """Run the cable behind a circular towpoint; see the module docstring.

    ``altitude_m`` defaults to the equilibrium's towpoint altitude for ``drogue_altitude_m``.
    ``start`` is "hanging" or "equilibrium". ``ground`` puts a ground plane at 0 m. ``lumping``
    ("paper"/"centred") and ``integrator`` ("explicit"/"implicit"): None takes
    ``cable.numerics``' defaults (the CLI passes "centred" and "implicit").
    """
    lumping = default_lumping() if lumping is None else check_lumping(lumping)
    integrator = default_integrator() if integrator is None else check_integrator(integrator)
    r = check_range("radius", radius_m, 0, 1e5, lo_open=True, unit="m")
    w = check_range("omega", omega_rad_s, 0, 10, lo_open=True, unit="rad/s")
    dur = check_range("duration", duration_s, 0, 1e6, lo_open=True, unit="s")
    step = check_range("step", step_s, 0, 1.0, lo_open=True, unit="s")
    if start not in ("hanging", "equilibrium"):
        raise ValueError(f"start = {start!r} must be 'hanging' or 'equilibrium'")
    eq = None
    try:
        eq = solve_equilibrium(cable, drogue, r, w, drogue_altitude_m, lumping=lumping)
    except Exception:  # noqa: BLE001 - the equilibrium is only a reference here
        if start == "equilibrium" or altitude_m is None:
            raise
    h = eq.towpoint_altitude_m if altitude_m is None else check_range("altitude", altitude_m, 0, 20000, unit="m")
    if start == "hanging" and altitude_m is None:
        h, eq = _hanging_altitude(cable, drogue, r, w, drogue_altitude_m, eq, lumping)
    model = CableModel.from_specs(cable, drogue, ground_z_m=0.0 if ground else None, lumping=lumping)
    if start == "equilibrium":
        if altitude_m is not None and abs(altitude_m - eq.towpoint_altitude_m) > 1e-6:
            raise ValueError("altitude cannot be set with --start equilibrium (it is the equilibrium's)")
        tp = CircularTowpoint(r, w, h, 0.0)
        pos, vel = eq.inertial_state(0.0)
    else:
        tp = CircularTowpoint(r, w, h, 2 * math.pi / w if ramp_s is None else float(ramp_s))
        pos, vel = hanging_positions(model, tp.state(0.0)[0]), None
    integ = make_integrator(model, pos, vel, integrator=integrator)
    n_steps = int(math.ceil(dur / step))
    node_every = max(1, int(round(1.0 / (node_rate_hz * step)))) if node_rate_hz > 0 else n_steps + 1
    t_s = np.empty(n_steps + 1)
    tow = np.empty((n_steps + 1, 3))
    drg = np.empty((n_steps + 1, 3))
    frc = np.empty((n_steps + 1, 3))
    t_nodes, nodes = [], []
    p0, v0, _ = tp.state(0.0)
    t_s[0], tow[0], drg[0], frc[0] = 0.0, p0, integ.pos[0], 0.0
    show = sys.stderr.isatty() if progress is None else progress
    bar = None
    if show:
        from tqdm import tqdm

        bar = tqdm(total=n_steps, unit="step", desc="tow", leave=False)
    wall0 = time.perf_counter()
    k = 0
    try:
        for k in range(1, n_steps + 1):
            t1 = k * step
            p1, v1, _ = tp.state(t1)
            f = integ.advance(step, p0, v0, p1, v1)
            t_s[k], tow[k], drg[k], frc[k] = t1, p1, integ.pos[0], f
            if k % node_every == 0:
                t_nodes.append(t1)
                nodes.append(integ.pos.copy())
            p0, v0 = p1, v1
            if bar is not None and k % 500 == 0:
                bar.update(500)
    except SimulationError as exc:
        raise SimulationError(f"{exc} (tow run, {k * step:.2f} of {dur:g} s simulated)") from None
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - wall0
    frc[0] = frc[1]
    res = TowResult(
        t_s=t_s,
        towpoint_enu_m=tow,
        drogue_enu_m=drg,
        top_force_enu_n=frc,
        t_nodes_s=np.array(t_nodes),
        nodes_enu_m=np.array(nodes) if nodes else np.zeros((0, model.n, 3)),
        sim_s=n_steps * step,
        wall_s=wall,
        dt_s=integ.substep_s,
        radius_m=r,
        omega_rad_s=w,
        altitude_m=h,
        start=start,
        equilibrium=eq,
        extra={"lumping": lumping, **integ.report()},
    )
    from .ground import ground_report

    warnings, numbers = ground_report(t_s, drg[:, 2], 0.0, t_nodes_s=res.t_nodes_s,
                                      nodes_z_m=res.nodes_enu_m[..., 2] if res.nodes_enu_m.size else None,
                                      where="sea level" + (", the --ground plane" if ground else ", no ground contact"))
    res.extra.update(numbers, warnings=warnings)
    return res


def _hanging_altitude(cable, drogue, radius_m, omega_rad_s, drogue_altitude_m, eq, lumping="paper"):
    """Tow point altitude of a hanging start with the drogue at ``drogue_altitude_m``, and the
    equilibrium for that tow point altitude (the reference the run settles to; None if unsolvable).

    A cable hanging at rest reaches further down than the spun-up one, so the tow point of the
    equilibrium for ``drogue_altitude_m`` would start the drogue below it (by ~100 m for the
    baseline); the tow point is raised by the difference and the drogue climbs from there.
    """
    model = CableModel.from_specs(cable, drogue, lumping=lumping)
    h = drogue_altitude_m - float(hanging_positions(model, (0.0, 0.0, 0.0))[0, 2])
    if eq is not None:
        try:
            eq = solve_equilibrium(cable, drogue, radius_m, omega_rad_s, drogue_altitude_m + h - eq.towpoint_altitude_m,
                                   lumping=lumping)
        except Exception:  # noqa: BLE001 - the equilibrium is only a reference here
            eq = None
    return h, eq
