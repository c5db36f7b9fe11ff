"""The point-mass aircraft along any prescribed path in a steady wind, with the cable's pull.

The generalisation of the steady turn (paper Sec. IV.B, Eqs. 40-46; ``flighttow.trim``) to a
path that is not a level circle in still air: at every sample of the path the aircraft's
inertial velocity v and acceleration a are known (from the path), the air moves with the wind
w(z), and the cable pulls with F_c. Newton's second law for the point mass,

    m a = F_A + m g_vec + F_c,          g_vec = (0, 0, -g)  (ENU),

fixes the force F_A = m (a + g z-hat) - F_c that the aerodynamics and the thrust must supply.
With the air-relative velocity V_a = v - w and its unit vector e_V, split F_A into the part
along e_V and the part normal to it, N = F_A - (F_A . e_V) e_V:

    F_t cos alpha - q S C_D = F_A . e_V                      (Eq. 41's role)
    F_t sin alpha + q S C_L = |N|                             (Eqs. 40 and 42 combined)
    mu = atan2(N . e_h, N . e_n)                              (Eq. 43's role)

where q = rho(z) |V_a|^2 / 2, e_n the unit vector normal to e_V in the vertical plane
containing it (upwards) and e_h = e_V x e_n; mu is the wind-axis bank of the lift vector
(positive towards e_h, to the right of the air-relative velocity: right wing down, the aviation
convention, so a counter-clockwise orbit banks negative). The first two are solved for alpha and F_t by the same Newton iteration
as the turn (``trim.solve_alpha_thrust``, Eqs. 44-45 as the start); C_D = C_D0 + K C_L^2 and
C_L = C_L_alpha (alpha - alpha_0) as Eq. 46. Load factor n_L = q S C_L / (F_A . z-hat) (the
turn's q S C_L / (m g + T_x3) of Sec. IV.B.5), thrust power P = F_t |V_a|.

In a level circle in still air, v = omega r y-hat, a = -omega^2 r x-hat, F_c = -T^(n): then
F_A . e_V = T_x2, |N| = sqrt((m V^2 / r - T_x1)^2 + (m g + T_x3)^2) and tan mu =
(m V^2 / r - T_x1) / (m g + T_x3), which are Eqs. 41-43 exactly.

The tow point, where the cable's tension acts and whose path the periodic cable states are
solved for, is taken as the point mass (the lever arm from the CG, a few metres against a
200-m orbit, is left out here; ``flight.orbit_plan.cable_start`` carries it for the calm start).

Limits at every sample (``trim.limit_margins`` with ``AircraftSpec.with_limits(margin=...)``):
bank, C_L against C_Lmax, load factor, and power or thrust; the path is feasible when the
smallest margin over all samples is non-negative.

``trim_periodic`` applies it over one period of a periodic cable state (its path, its pull).

Tests (tests/test_path_trim.py): the calm circle against ``trim_turn`` (an independent closed
form, Eq. 43, plus its own Newton) at several tensions; a straight, level, unaccelerated
flight in wind against the force balance (bank 0, thrust = drag, lift = weight); the force
residual of Newton's law at every sample of an elliptic path in wind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .atmosphere import isa
from .errors import SolverError
from .specs import AircraftSpec, check_range
from .trim import limit_margins, solve_alpha_thrust
from .units import G0


@dataclass(frozen=True)
class PathTrim:
    """The trim at every sample of a path (arrays of the samples' length; SI, radians).

    ``margins``: the smallest margin of each limit over the samples (fraction of the limit,
    negative = violated); ``worst``: {limit: index of the sample with the smallest margin};
    ``violated``: the limits exceeded somewhere; ``limit_margin``: the margin the limits were
    shrunk by; ``residual``: the largest force residual of Newton's law, relative to m g.
    """

    t_s: np.ndarray
    airspeed_m_s: np.ndarray
    bank_rad: np.ndarray
    alpha_rad: np.ndarray
    lift_coefficient: np.ndarray
    load_factor: np.ndarray
    thrust_n: np.ndarray
    power_w: np.ndarray
    margins: dict
    worst: dict
    violated: tuple
    limit_margin: float
    residual: float

    @property
    def feasible(self) -> bool:
        """True when no limit is exceeded at any sample."""
        return not self.violated

    def as_dict(self) -> dict:
        """JSON-ready ranges over the path and the margins."""
        def rng(x, f=1.0):
            return [float(np.min(x) * f), float(np.max(x) * f)]

        return {
            "airspeed_m_s": rng(self.airspeed_m_s), "bank_deg": rng(self.bank_rad, 180.0 / math.pi),
            "alpha_deg": rng(self.alpha_rad, 180.0 / math.pi), "lift_coefficient": rng(self.lift_coefficient),
            "load_factor": rng(self.load_factor), "thrust_n": rng(self.thrust_n), "power_w": rng(self.power_w),
            "margins": dict(self.margins), "violated": list(self.violated), "feasible": self.feasible,
            "limit_margin": self.limit_margin, "residual": self.residual,
        }


def _frame(e_v):
    """Unit vectors normal to e_v: e_n (upwards, in the vertical plane of e_v) and e_h = e_v x e_n."""
    up = np.array([0.0, 0.0, 1.0])
    e_n = up - (up @ e_v) * e_v
    norm = np.linalg.norm(e_n)
    if norm < 1e-9:
        raise SolverError("path trim: the air-relative velocity is vertical")
    e_n /= norm
    return e_n, np.cross(e_v, e_n)


def trim_along(ac: AircraftSpec, t_s, pos_enu_m, vel_enu_m_s, acc_enu_m_s2, wind_enu_m_s, force_on_aircraft_n,
               *, limit_margin: float = 0.0) -> PathTrim:
    """Trim the point-mass aircraft at every sample of a path (see the module docstring).

    ``pos``/``vel``/``acc``: (N, 3) ENU samples of the path; ``wind``: (N, 3) or (3,) air velocity
    at the samples; ``force_on_aircraft_n``: (N, 3) or (3,) the cable's force on the aircraft
    (minus the paper's T^(n)). ``limit_margin`` (0..0.5) shrinks every aircraft limit. Raises
    SolverError where no trim exists (the cable lifts the aircraft, or Newton fails).
    """
    margin = check_range("limit-margin", limit_margin, 0.0, 0.5)
    lim = ac.with_limits(margin=margin)
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    p, v, a = (np.asarray(x, dtype=float).reshape(len(t), 3) for x in (pos_enu_m, vel_enu_m_s, acc_enu_m_s2))
    w = np.broadcast_to(np.asarray(wind_enu_m_s, dtype=float), (len(t), 3))
    fc = np.broadcast_to(np.asarray(force_on_aircraft_n, dtype=float), (len(t), 3))
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v)) and np.all(np.isfinite(a))
            and np.all(np.isfinite(w)) and np.all(np.isfinite(fc))):
        raise ValueError("path, wind and force samples must be finite")
    m = ac.mass_kg
    rho = np.asarray(isa(p[:, 2])[2], dtype=float).reshape(len(t))
    out = {k: np.empty(len(t)) for k in ("va", "mu", "alpha", "cl", "n", "ft", "pw")}
    res_max = 0.0
    margins, worst = {}, {}
    for i in range(len(t)):
        va = v[i] - w[i]
        speed = float(np.linalg.norm(va))
        if speed <= 0.0:
            raise SolverError(f"path trim: zero airspeed at t = {t[i]:g} s")
        e_v = va / speed
        e_n, e_h = _frame(e_v)
        f_a = m * (a[i] + np.array([0.0, 0.0, G0])) - fc[i]
        along = float(f_a @ e_v)
        normal = f_a - along * e_v
        lift_req = float(np.linalg.norm(normal))
        vertical = float(f_a[2])
        if vertical <= 0.0:
            raise SolverError(f"path trim: the cable pulls the aircraft up by more than its weight at t = {t[i]:g} s")
        qs = 0.5 * float(rho[i]) * speed * speed * ac.area_m2
        alpha, thrust, res, it = solve_alpha_thrust(ac, qs, lift_req, along)
        if not (res < 1e-8 and math.isfinite(alpha) and math.isfinite(thrust)):
            raise SolverError(f"path trim did not converge at t = {t[i]:g} s (residual {res:.2e} after {it} steps)")
        mu = math.atan2(float(normal @ e_h), float(normal @ e_n))
        cl = ac.lift_coefficient(alpha)
        # Newton's law with the solved forces: thrust along the body axis (alpha above e_V in the
        # lift plane), lift normal to e_V in that plane, drag against e_V
        e_l = math.cos(mu) * e_n + math.sin(mu) * e_h
        f_model = (thrust * math.cos(alpha) - qs * ac.drag_coefficient(cl)) * e_v + (thrust * math.sin(alpha) + qs * cl) * e_l
        res_max = max(res_max, float(np.max(np.abs(f_model - f_a))) / (m * G0))
        n_load = qs * cl / vertical
        power = thrust * speed
        for k, val in limit_margins(lim, abs(mu), cl, n_load, thrust, power).items():
            if k not in margins or val < margins[k]:
                margins[k], worst[k] = float(val), i
        for k, val in zip(("va", "mu", "alpha", "cl", "n", "ft", "pw"), (speed, mu, alpha, cl, n_load, thrust, power)):
            out[k][i] = val
    return PathTrim(
        t_s=t, airspeed_m_s=out["va"], bank_rad=out["mu"], alpha_rad=out["alpha"], lift_coefficient=out["cl"],
        load_factor=out["n"], thrust_n=out["ft"], power_w=out["pw"], margins=margins, worst=worst,
        violated=tuple(k for k, val in margins.items() if val < -1e-9), limit_margin=margin, residual=res_max,
    )


def trim_periodic(ac: AircraftSpec, state, wind_at, *, limit_margin: float = 0.0) -> PathTrim:
    """``trim_along`` over one period of a periodic cable state (``flighttow.periodic.PeriodicState``).

    The path is ``state.path`` sampled at the state's times (the repeated endpoint left out), the
    pull its ``tow_force_enu_n``, the air ``wind_at(z) -> (3,)`` ENU m/s at each sample's altitude.
    """
    t = state.t_s[:-1]
    p, v, a = state.path.sample(t)
    wind = np.array([wind_at(z) for z in p[:, 2]], dtype=float)
    return trim_along(ac, t, p, v, a, wind, state.tow_force_enu_n[:-1], limit_margin=limit_margin)
