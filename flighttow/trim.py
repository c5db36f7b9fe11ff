"""Point-mass aircraft in a steady banked turn with the cable's pull (paper Sec. IV.B, Eqs. 40-46).

Frame: the rotating frame of the equilibrium (x from the orbit centre out to the aircraft,
y along the velocity, z up). ``tension_rot_n`` is the paper's T^(n): the tension of the top
segment pointing from the last mass m_n towards the aircraft, so the cable pulls the aircraft
with -T^(n). With V = omega r, q = rho(h) V^2 / 2 and a level turn (gamma = 0):

    (40)  m V^2 / r = (F_t sin alpha + q S C_L) sin phi + T_x1
    (41)  F_t cos alpha - q S C_D - T_x2 = 0
    (42)  (F_t sin alpha + q S C_L) cos phi - m g - T_x3 = 0

Eliminating the lift-plus-thrust-normal force gives the bank in closed form (Eq. 43, with the
vertical component T_x3 in the denominator, as NOTES.md reads the misprint):

    (43)  tan phi = (m V^2 / r - T_x1) / (m g + T_x3)

and (41)-(42) are solved for alpha and F_t by Newton's method from the paper's initial guesses
(Eqs. 44-45: C_L = (m g + T_x3) / (q S cos phi), F_t = q S C_D + T_x2). Aerodynamics as in
Eq. 46 (``AircraftSpec``): C_D = C_D0 + K C_L^2, C_L = C_L_alpha (alpha - alpha_0).
Outputs: load factor n_L = q S C_L / (m g + T_x3) (Sec. IV.B.5), power P = F_t V (IV.B.4).

Tests (tests/test_trim.py): with zero tension the result is the textbook coordinated turn
(tan phi = V^2 / (g r), n = 1 / cos phi, thrust = drag); the residuals of (40)-(42) are below
1e-8; the tension enters as the equations say (finite perturbation of each component).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .atmosphere import isa
from .errors import SolverError
from .specs import AircraftSpec, check_range
from .units import G0


@dataclass(frozen=True)
class TurnTrim:
    """Steady banked-turn trim of the point-mass aircraft (SI, radians)."""

    radius_m: float
    omega_rad_s: float
    altitude_m: float
    airspeed_m_s: float
    dynamic_pressure_pa: float
    bank_rad: float
    alpha_rad: float
    lift_coefficient: float
    drag_coefficient: float
    thrust_n: float
    power_w: float
    load_factor: float
    tension_rot_n: tuple
    margins: dict
    violated: tuple
    residual: float
    iterations: int

    @property
    def feasible(self) -> bool:
        """True when no limit is exceeded."""
        return not self.violated

    @property
    def bank_deg(self) -> float:
        """Bank angle in degrees."""
        return math.degrees(self.bank_rad)

    @property
    def alpha_deg(self) -> float:
        """Angle of attack in degrees."""
        return math.degrees(self.alpha_rad)

    def as_dict(self) -> dict:
        """JSON-ready summary (the CLI contract's keys plus margins)."""
        return {
            "radius_m": self.radius_m,
            "omega_rad_s": self.omega_rad_s,
            "altitude_m": self.altitude_m,
            "airspeed_m_s": self.airspeed_m_s,
            "bank_deg": self.bank_deg,
            "alpha_deg": self.alpha_deg,
            "lift_coefficient": self.lift_coefficient,
            "drag_coefficient": self.drag_coefficient,
            "load_factor": self.load_factor,
            "thrust_n": self.thrust_n,
            "power_w": self.power_w,
            "tension_rot_n": list(self.tension_rot_n),
            "margins": dict(self.margins),
            "feasible": self.feasible,
            "violated": list(self.violated),
            "residual": self.residual,
        }


def limit_margins(ac: AircraftSpec, bank_rad, cl, load_factor, thrust_n, power_w) -> dict:
    """Signed margins of every limit, as fractions of the limit (negative = violated)."""
    m = {
        "bank": (ac.bank_max_rad - bank_rad) / ac.bank_max_rad,
        "cl": (ac.cl_max - cl) / ac.cl_max,
        "load_factor": (ac.load_factor_max - load_factor) / ac.load_factor_max,
    }
    if ac.power_limited:
        m["power"] = (ac.power_max_w - power_w) / ac.power_max_w
    else:
        m["thrust"] = (ac.thrust_max_n - thrust_n) / ac.thrust_max_n
    return m


def solve_alpha_thrust(ac: AircraftSpec, qs: float, lift_req: float, t_along: float, *, tol: float = 1e-12,
                       max_iter: int = 50):
    """Angle of attack and thrust that give the required forces (Eqs. 41-42 with 44-45 as the start).

    Newton on f(alpha, F) = [F cos a - qS C_D - t_along, F sin a + qS C_L - lift_req]: ``t_along``
    is the force the thrust must supply along the air-relative velocity beyond the drag, and
    ``lift_req`` the force normal to it (lift plus the thrust's normal part). Returns
    ``(alpha, thrust, relative residual, iterations)``; the caller judges convergence.
    """
    cl_guess = lift_req / qs  # Eq. 44
    alpha = ac.alpha0_rad + cl_guess / ac.cl_alpha
    thrust = qs * ac.drag_coefficient(cl_guess) + t_along  # Eq. 45
    scale = max(lift_req, abs(thrust), 1.0)
    it = 0
    res = math.inf
    for it in range(1, max_iter + 1):
        cl = ac.lift_coefficient(alpha)
        cd = ac.drag_coefficient(cl)
        f = np.array([thrust * math.cos(alpha) - qs * cd - t_along, thrust * math.sin(alpha) + qs * cl - lift_req])
        res = float(np.max(np.abs(f)) / scale)
        if res < tol:
            break
        dcl = ac.cl_alpha
        dcd = 2.0 * ac.k_induced * cl * dcl
        jac = np.array(
            [
                [-thrust * math.sin(alpha) - qs * dcd, math.cos(alpha)],
                [thrust * math.cos(alpha) + qs * dcl, math.sin(alpha)],
            ]
        )
        try:
            da, dt = np.linalg.solve(jac, -f)
        except np.linalg.LinAlgError:
            raise SolverError("trim: singular Jacobian in Newton's method") from None
        alpha += float(np.clip(da, -0.2, 0.2))
        thrust += float(dt)
        if not (math.isfinite(alpha) and math.isfinite(thrust)):
            break
    else:
        it = max_iter
    return alpha, thrust, res, it


def trim_turn(
    ac: AircraftSpec,
    radius_m: float,
    omega_rad_s: float,
    altitude_m: float,
    tension_rot_n=(0.0, 0.0, 0.0),
    *,
    tol: float = 1e-12,
    max_iter: int = 50,
) -> TurnTrim:
    """Solve Eqs. 40-46 for bank, angle of attack and thrust; see the module docstring.

    Raises ValueError for bad inputs and SolverError if Newton's method does not converge
    (for example when no angle of attack can produce the required lift with the linear
    lift curve at a negative thrust solution).
    """
    r = check_range("radius", radius_m, 0, None, lo_open=True, unit="m")
    w = check_range("omega", omega_rad_s, 0, None, lo_open=True, unit="rad/s")
    h = check_range("altitude", altitude_m, -500, 30000, unit="m")
    t1, t2, t3 = (float(c) for c in tension_rot_n)
    if not all(math.isfinite(c) for c in (t1, t2, t3)):
        raise ValueError("tension components must be finite")
    v = w * r
    rho = float(isa(h)[2])
    q = 0.5 * rho * v * v
    qs = q * ac.area_m2
    m, g = ac.mass_kg, G0
    vertical = m * g + t3
    if vertical <= 0:
        raise SolverError("the cable pulls the aircraft up by more than its weight: no steady turn")
    bank = math.atan2(m * v * v / r - t1, vertical)  # Eq. 43
    lift_req = vertical / math.cos(bank)  # F_t sin(alpha) + q S C_L

    alpha, thrust, res, it = solve_alpha_thrust(ac, qs, lift_req, t2, tol=tol, max_iter=max_iter)
    if not (res < 1e-8 and math.isfinite(alpha) and math.isfinite(thrust)):
        raise SolverError(
            f"turn trim did not converge (residual {res:.2e} after {it} Newton steps) at "
            f"r = {r:g} m, omega = {w:g} rad/s, h = {h:g} m"
        )
    cl = ac.lift_coefficient(alpha)
    cd = ac.drag_coefficient(cl)
    load_factor = qs * cl / vertical
    power = thrust * v
    margins = limit_margins(ac, bank, cl, load_factor, thrust, power)
    violated = tuple(k for k, val in margins.items() if val < -1e-9)
    return TurnTrim(
        radius_m=r,
        omega_rad_s=w,
        altitude_m=h,
        airspeed_m_s=v,
        dynamic_pressure_pa=q,
        bank_rad=bank,
        alpha_rad=alpha,
        lift_coefficient=cl,
        drag_coefficient=cd,
        thrust_n=thrust,
        power_w=power,
        load_factor=load_factor,
        tension_rot_n=(t1, t2, t3),
        margins=margins,
        violated=violated,
        residual=residual_of(ac, r, w, h, (t1, t2, t3), bank, alpha, thrust),
        iterations=it,
    )


def residual_of(ac: AircraftSpec, radius_m, omega_rad_s, altitude_m, tension_rot_n, bank_rad, alpha_rad, thrust_n) -> float:
    """Largest residual of Eqs. 40-42, relative to the aircraft's weight."""
    v = omega_rad_s * radius_m
    q = 0.5 * float(isa(altitude_m)[2]) * v * v
    qs = q * ac.area_m2
    cl = ac.lift_coefficient(alpha_rad)
    cd = ac.drag_coefficient(cl)
    t1, t2, t3 = tension_rot_n
    normal = thrust_n * math.sin(alpha_rad) + qs * cl
    e40 = ac.mass_kg * v * v / radius_m - normal * math.sin(bank_rad) - t1
    e41 = thrust_n * math.cos(alpha_rad) - qs * cd - t2
    e42 = normal * math.cos(bank_rad) - ac.mass_kg * G0 - t3
    return max(abs(e40), abs(e41), abs(e42)) / (ac.mass_kg * G0)
