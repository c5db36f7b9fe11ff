"""Quasi-stationary cable states in the rotating frame (paper Sec. IV.A, Eqs. 33-36).

Differentially flat inverse march
---------------------------------
In the frame rotating at omega with the aircraft, a steady state has every node at rest, so its
inertial acceleration is the centripetal -omega^2 (x, y, 0) and its velocity relative to the
(still) air is omega z-hat x p. Given the drogue position p_1, every force on the drogue except
the tension of the segment above it is known, so (Eq. 33)

    T_1 = m_1 a_1 - F^a_1 - F^g_1 = (-m_1 omega^2 x_1, -m_1 omega^2 y_1, m_1 g) - F^a_1,

the segment's stretched length follows from Hooke's law (Eq. 34), l_1 = L_s (1 + |T_1| / EA),
and the next node is p_2 = p_1 + l_1 T_1 / |T_1| (Eq. 35). Because the aerodynamic force on mass
j uses the orientation of the segment below it (already known) and the velocity of mass j, the
march continues node by node (Eq. 36),

    T_j = T_{j-1} + m_j a_j - F^a_j - F^g_j,

until the last segment ends at the towpoint. A slack (zero-tension) segment ends the march with
an error, as a compression-free cable cannot hold that state.

Centred lumping (``march_centred_kernel``, issue 12): node k's balance holds half the drag of
the segments below and above it, the latter depending on the unknown T_k through the segment's
orientation and its upper end (midpoint velocity omega z x p_mid, air at the midpoint), so

    T_k = T_{k-1} + m_k a_k - F^g_k - F^a_{k-1} / 2 - F^a_k(T_k) / 2

is solved per node by damped Newton iteration (finite-difference 3x3 Jacobian, |residual| <=
1e-13 |T|; for coarse cables half a segment's drag can exceed the tension, where plain
fixed-point iteration diverges). The march ends at the towpoint's half node:
the pull the aircraft applies, T_{n-1} + (m_{n-1}/2)(a_tow + g z) - F^a_{n-1} / 2, is
``CableEquilibrium.pull_rot_n`` (``tension_rot_n`` and ``top_tension_n`` report it).

Shooting
--------
The problem is axisymmetric, so the drogue is placed at (rho_d, 0, z_d) and rho_d is found by
a bracketed root search (a geometric scan from small radii for the first sign change, then
Brent's method) such that the towpoint lands at radius r; the solution is then rotated about z
so the towpoint lies on the +x axis (Sec. IV.A, last paragraph).

Residual check
--------------
As the paper does, the state is substituted into the dynamic model (``rhs_rotating`` with zero
relative velocities): the largest node acceleration divided by the largest force-per-mass term
is the ``residual`` (1e-10 is typical; the tests require < 1e-8).

Tests: tests/test_lumping.py (the centred march: second-order convergence, residual in the
dynamic model), tests/test_equilibrium.py — the elastic catenary limit (omega -> 0, no aerodynamics), the
whirling-string / conical-pendulum limit (no aerodynamics), a time integration to rest in the
rotating frame, the residual bound, and Table 3 of the paper (tests/test_paper_table3.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.optimize import brentq

from .cable.aero import air_at, segment_force
from .cable.model import CableModel, pack_state, rhs_rotating
from .errors import SolverError
from .geodesy import rotation_z
from .specs import CableSpec, DrogueSpec, check_range
from .units import G0


@njit(cache=True)
def march_kernel(rho_d, z_d, omega, f_end, mass, ls, ea, diam, cda, g, law, cn0, ct0, rho_tab, sound_tab, pos, tvec):
    """March Eqs. 33-36 from the drogue at (rho_d, 0, z_d); fills pos (n+1,3) and tvec (n,3).

    ``f_end`` (3,) is an extra force on the drogue (zero for the paper's problem; a ground anchor
    or the elastic-catenary check use it). pos[n] is the towpoint. Returns the index of the first
    slack segment, or -1.
    """
    n = mass.size
    tmp = np.empty(3)
    pos[0, 0] = rho_d
    pos[0, 1] = 0.0
    pos[0, 2] = z_d
    tx = 0.0
    ty = 0.0
    tz = 0.0
    ux = 0.0
    uy = 0.0
    uz = 1.0
    w2 = omega * omega
    for k in range(n):
        x = pos[k, 0]
        y = pos[k, 1]
        z = pos[k, 2]
        vx = -omega * y
        vy = omega * x
        fx = 0.0
        fy = 0.0
        fz = 0.0
        rho, sound = air_at(z, rho_tab, sound_tab)
        if k == 0:
            v = math.sqrt(vx * vx + vy * vy)
            c = 0.5 * rho * cda * v
            fx = -c * vx + f_end[0]
            fy = -c * vy + f_end[1]
            fz = f_end[2]
        else:
            segment_force(vx, vy, 0.0, ux, uy, uz, rho, sound, diam, ls, law, cn0, ct0, tmp)
            fx = tmp[0]
            fy = tmp[1]
            fz = tmp[2]
        m = mass[k]
        tx += -m * w2 * x - fx
        ty += -m * w2 * y - fy
        tz += m * g - fz
        t = math.sqrt(tx * tx + ty * ty + tz * tz)
        if not t > 0.0:
            return k
        tvec[k, 0] = tx
        tvec[k, 1] = ty
        tvec[k, 2] = tz
        ux = tx / t
        uy = ty / t
        uz = tz / t
        l = ls * (1.0 + t / ea)
        pos[k + 1, 0] = x + ux * l
        pos[k + 1, 1] = y + uy * l
        pos[k + 1, 2] = z + uz * l
    return -1


@njit(cache=True)
def _half_drag(px, py, pz, tx, ty, tz, t, omega, ls, ea, diam, law, cn0, ct0, rho_tab, sound_tab, out, nxt):
    """Half of the drag of the segment from (px, py, pz) along the tension (tx, ty, tz), |T| = t, in
    the steady whirl (air velocity omega z x p at its midpoint, air at the midpoint's altitude);
    ``nxt`` receives the segment's upper end."""
    ux = tx / t
    uy = ty / t
    uz = tz / t
    l = ls * (1.0 + t / ea)
    nxt[0] = px + ux * l
    nxt[1] = py + uy * l
    nxt[2] = pz + uz * l
    mx = 0.5 * (px + nxt[0])
    my = 0.5 * (py + nxt[1])
    rho, sound = air_at(0.5 * (pz + nxt[2]), rho_tab, sound_tab)
    segment_force(-omega * my, omega * mx, 0.0, ux, uy, uz, rho, sound, diam, ls, law, cn0, ct0, out)
    out[0] *= 0.5
    out[1] *= 0.5
    out[2] *= 0.5


@njit(cache=True)
def _node_residual(x, y, z, bx, by, bz, tx, ty, tz, omega, ls, ea, diam, law, cn0, ct0, rho_tab, sound_tab, half, nxt,
                   g):
    """g = T - b + F_k(T) / 2 (zero at the node's balance); False when T is not a tension."""
    t = math.sqrt(tx * tx + ty * ty + tz * tz)
    if not t > 0.0:
        return False
    _half_drag(x, y, z, tx, ty, tz, t, omega, ls, ea, diam, law, cn0, ct0, rho_tab, sound_tab, half, nxt)
    g[0] = tx - bx + half[0]
    g[1] = ty - by + half[1]
    g[2] = tz - bz + half[2]
    return True


@njit(cache=True)
def _solve3(a, b):
    """-a^-1 b for a 3x3 a (Cramer's rule); NaN when a is singular."""
    det = (a[0, 0] * (a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]) - a[0, 1] * (a[1, 0] * a[2, 2] - a[1, 2] * a[2, 0])
           + a[0, 2] * (a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]))
    out = np.empty(3)
    if det == 0.0 or not det == det:
        out[:] = math.nan
        return out
    for j in range(3):
        m = a.copy()
        m[:, j] = b
        out[j] = -(m[0, 0] * (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]) - m[0, 1] * (m[1, 0] * m[2, 2] - m[1, 2] * m[2, 0])
                   + m[0, 2] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0])) / det
    return out


@njit(cache=True)
def _node_tension(x, y, z, bx, by, bz, omega, ls, ea, diam, law, cn0, ct0, rho_tab, sound_tab, half, nxt):
    """Solve T = b - F_k(T) / 2 for the tension of the segment above node k (centred march):
    damped Newton with a finite-difference 3x3 Jacobian from the fixed-point guess (the half
    segment's drag may exceed the tension for coarse cables, where plain iteration diverges).
    Returns (converged, Tx, Ty, Tz)."""
    g = np.empty(3)
    g2 = np.empty(3)
    jac = np.empty((3, 3))
    tv = np.array([bx, by, bz])
    if not _node_residual(x, y, z, bx, by, bz, tv[0], tv[1], tv[2], omega, ls, ea, diam, law, cn0, ct0, rho_tab,
                          sound_tab, half, nxt, g):
        return False, 0.0, 0.0, 0.0
    tv -= half * 1.0  # the fixed-point step as the first guess
    for _ in range(60):
        if not _node_residual(x, y, z, bx, by, bz, tv[0], tv[1], tv[2], omega, ls, ea, diam, law, cn0, ct0,
                              rho_tab, sound_tab, half, nxt, g):
            return False, 0.0, 0.0, 0.0
        tn = math.sqrt(tv[0] ** 2 + tv[1] ** 2 + tv[2] ** 2)
        gn = math.sqrt(g[0] ** 2 + g[1] ** 2 + g[2] ** 2)
        if gn <= 1e-13 * tn:
            return True, tv[0], tv[1], tv[2]
        d = 1e-7 * tn
        for j in range(3):
            tv[j] += d
            _node_residual(x, y, z, bx, by, bz, tv[0], tv[1], tv[2], omega, ls, ea, diam, law, cn0, ct0, rho_tab,
                           sound_tab, half, nxt, g2)
            tv[j] -= d
            for i in range(3):
                jac[i, j] = (g2[i] - g[i]) / d
        step = _solve3(jac, g)
        if not step[0] == step[0]:
            return False, 0.0, 0.0, 0.0
        alpha = 1.0
        while alpha > 1e-3:
            tt = tv + alpha * step
            if _node_residual(x, y, z, bx, by, bz, tt[0], tt[1], tt[2], omega, ls, ea, diam, law, cn0, ct0,
                              rho_tab, sound_tab, half, nxt, g2):
                if math.sqrt(g2[0] ** 2 + g2[1] ** 2 + g2[2] ** 2) < (1.0 - 0.25 * alpha) * gn:
                    break
            alpha *= 0.5
        tv += alpha * step
    return False, 0.0, 0.0, 0.0


@njit(cache=True)
def march_centred_kernel(rho_d, z_d, omega, f_end, mass, ls, ea, diam, cda, g, law, cn0, ct0, rho_tab, sound_tab, pos,
                         tvec, pull):
    """The march of Eqs. 33-36 with the centred lumping (module docstring); fills pos (n+1,3),
    tvec (n,3) and ``pull`` (3,), the force the towpoint applies to the cable. Returns the index
    of the first slack segment, or -1 (also when the per-node fixed point does not converge)."""
    n = mass.size
    half = np.zeros(3)
    nxt = np.empty(3)
    pos[0, 0] = rho_d
    pos[0, 1] = 0.0
    pos[0, 2] = z_d
    w2 = omega * omega
    bx = by = bz = 0.0  # T_{k-1} + m a + m g z - F_{k-1}/2 - other known forces
    for k in range(n):
        x, y, z = pos[k, 0], pos[k, 1], pos[k, 2]
        m = mass[k]
        bx += -m * w2 * x - half[0]
        by += -m * w2 * y - half[1]
        bz += m * g - half[2]
        if k == 0:
            rho, _ = air_at(z, rho_tab, sound_tab)
            c = 0.5 * rho * cda * abs(omega) * math.hypot(x, y)
            bx -= -c * (-omega * y) + f_end[0]
            by -= -c * (omega * x) + f_end[1]
            bz -= f_end[2]
        ok, tx, ty, tz = _node_tension(x, y, z, bx, by, bz, omega, ls, ea, diam, law, cn0, ct0, rho_tab, sound_tab,
                                       half, nxt)
        t = math.sqrt(tx * tx + ty * ty + tz * tz)
        if not ok or not t > 0.0:
            return k
        _half_drag(x, y, z, tx, ty, tz, t, omega, ls, ea, diam, law, cn0, ct0, rho_tab, sound_tab, half, nxt)
        tvec[k, 0], tvec[k, 1], tvec[k, 2] = tx, ty, tz
        pos[k + 1, 0], pos[k + 1, 1], pos[k + 1, 2] = nxt[0], nxt[1], nxt[2]
        bx, by, bz = tx, ty, tz
    mh = 0.5 * mass[n - 1]
    pull[0] = bx - mh * w2 * pos[n, 0] - half[0]
    pull[1] = by - mh * w2 * pos[n, 1] - half[1]
    pull[2] = bz + mh * g - half[2]
    return -1


@dataclass(frozen=True)
class CableEquilibrium:
    """A quasi-stationary cable state in the rotating frame (x to the aircraft, y along its velocity, z up)."""

    radius_m: float
    omega_rad_s: float
    drogue_altitude_m: float
    positions_rot_m: np.ndarray  # (n,3) nodes, node 0 = drogue
    towpoint_rot_m: np.ndarray  # (3,) = (r, 0, h)
    tension_vectors_rot_n: np.ndarray  # (n,3) tension of segment k along it (towards the towpoint)
    tensions_n: np.ndarray  # (n,)
    residual: float
    model: CableModel
    pull_rot_n: np.ndarray | None = None  # (3,) the towpoint's pull on the cable (centred lumping)

    @property
    def lumping(self) -> str:
        """The cable model's lumping ("paper" or "centred")."""
        return self.model.lumping

    @property
    def tension_rot_n(self) -> np.ndarray:
        """T^(n): the force the aircraft applies to the cable (towards the aircraft).

        Paper lumping: the top segment's tension vector. Centred: that plus the top
        half-segment's weight, drag and centripetal inertia, which the towpoint carries.
        """
        if self.pull_rot_n is not None:
            return self.pull_rot_n
        return self.tension_vectors_rot_n[-1]

    @property
    def drogue_radius_m(self) -> float:
        """Horizontal distance of the drogue from the orbit axis."""
        return float(math.hypot(*self.positions_rot_m[0, :2]))

    @property
    def towpoint_altitude_m(self) -> float:
        """Altitude h of the towpoint (the aircraft)."""
        return float(self.towpoint_rot_m[2])

    @property
    def cable_extension_m(self) -> float:
        """Stretched length minus unstrained length."""
        p = np.vstack([self.positions_rot_m, self.towpoint_rot_m])
        return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum() - self.model.cable.length_m)

    @property
    def top_tension_n(self) -> float:
        """Tension at the aircraft (the magnitude of ``tension_rot_n``)."""
        if self.pull_rot_n is not None:
            return float(np.linalg.norm(self.pull_rot_n))
        return float(self.tensions_n[-1])

    @property
    def max_tension_n(self) -> float:
        """Largest segment tension (or the pull at the towpoint, if larger)."""
        return max(float(self.tensions_n.max()), self.top_tension_n)

    @property
    def drogue_speed_m_s(self) -> float:
        """Inertial speed of the drogue, omega rho_d."""
        return self.omega_rad_s * self.drogue_radius_m

    def state(self) -> np.ndarray:
        """Rotating-frame state vector (6n,) with zero relative velocities."""
        return pack_state(self.positions_rot_m, np.zeros_like(self.positions_rot_m))

    def inertial_state(self, theta_rad: float = 0.0):
        """(positions, velocities) (n,3) in the inertial frame when the aircraft is at angle theta.

        The rotating x axis points at azimuth theta (counter-clockwise from the inertial x
        axis); inertial velocities are omega z-hat x p.
        """
        p = self.positions_rot_m @ rotation_z(theta_rad).T
        v = self.omega_rad_s * np.stack([-p[:, 1], p[:, 0], np.zeros(len(p))], axis=1)
        return p, v

    def warnings(self) -> list[str]:
        """Physical-validity warnings: strength exceeded, strain beyond a few percent, supersonic flow,
        the drogue or a node more than ``ground.GROUND_TOLERANCE_M`` below the ground at 0 m."""
        out = []
        c = self.model.cable
        if self.max_tension_n > c.breaking_tension_n:
            out.append(
                f"max tension {self.max_tension_n:.4g} N exceeds the cable's breaking load "
                f"{c.breaking_tension_n:.4g} N ({c.material.name}, d = {c.diameter_m * 1e3:g} mm)"
            )
        strain = self.max_tension_n / c.ea_n
        if strain > 0.05:
            out.append(f"max strain {strain:.1%}: far outside the linear-elastic (Hooke) range")
        from .atmosphere import speed_of_sound

        v = self.omega_rad_s * float(np.max(np.hypot(self.positions_rot_m[:, 0], self.positions_rot_m[:, 1])))
        if v > 0.8 * float(speed_of_sound(max(self.towpoint_altitude_m, 0.0))):
            out.append(f"cable speeds up to {v:.0f} m/s: beyond the subsonic range of Eqs. 20-21")
        from .ground import GROUND_TOLERANCE_M

        low = float(np.min(self.positions_rot_m[:, 2]))
        if low < -GROUND_TOLERANCE_M:
            part = "the drogue" if low >= self.drogue_altitude_m - 1e-9 else "the cable's lowest node"
            out.append(f"{part} is {-low:.1f} m below the ground at 0 m (sea level)")
        return out

    def placed_at(self, towpoint_enu_m, centre_enu_m=(0.0, 0.0), direction: int = 1):
        """(positions, velocities) (n,3) in the inertial frame with the top end on ``towpoint_enu_m``.

        The shape is mirrored (y -> -y) for a clockwise orbit (``direction`` < 0), rotated about
        the vertical through ``centre_enu_m`` to the towpoint's azimuth and translated by what is
        left (altitude, a small radius mismatch); velocities are the rigid rotation
        direction omega z-hat x (p - c) of the rotated shape.
        """
        c = np.array([centre_enu_m[0], centre_enu_m[1], 0.0])
        p = self.positions_rot_m.copy()
        top = self.towpoint_rot_m.copy()
        if direction < 0:
            p[:, 1] *= -1.0
            top[1] *= -1.0
        tow = np.asarray(towpoint_enu_m, dtype=float)
        rot = rotation_z(math.atan2(tow[1] - c[1], tow[0] - c[0]))
        p = p @ rot.T
        w = self.omega_rad_s if direction >= 0 else -self.omega_rad_s
        v = w * np.stack([-p[:, 1], p[:, 0], np.zeros(len(p))], axis=1)
        return p + (tow - c - rot @ top) + c, v

    def as_dict(self) -> dict:
        """JSON-ready summary (the CLI contract's keys)."""
        return {
            "radius_m": self.radius_m,
            "omega_rad_s": self.omega_rad_s,
            "airspeed_m_s": self.radius_m * self.omega_rad_s,
            "drogue_radius_m": self.drogue_radius_m,
            "drogue_speed_m_s": self.drogue_speed_m_s,
            "drogue_altitude_m": self.drogue_altitude_m,
            "towpoint_altitude_m": self.towpoint_altitude_m,
            "cable_extension_m": self.cable_extension_m,
            "top_tension_n": self.top_tension_n,
            "max_tension_n": self.max_tension_n,
            "tension_rot_n": self.tension_rot_n.tolist(),
            "residual": self.residual,
            "lumping": self.lumping,
            "max_strain": self.max_tension_n / self.model.cable.ea_n,
            "warnings": self.warnings(),
        }


def march(model: CableModel, drogue_radius_m: float, omega_rad_s: float, drogue_altitude_m: float = 0.0, drogue_force_n=(0.0, 0.0, 0.0)):
    """One inverse march (Eqs. 33-36) from the drogue at (rho_d, 0, z_d), rotating-frame axes.

    ``drogue_force_n`` is an extra force on the drogue (default none). The model's lumping
    chooses the march (``march_kernel`` or ``march_centred_kernel``).

    Returns (positions (n+1,3) with the towpoint last, tension vectors (n,3), slack index or -1);
    ``march_pull`` also returns the towpoint's pull on the cable.
    """
    pos, tvec, slack, _ = march_pull(model, drogue_radius_m, omega_rad_s, drogue_altitude_m, drogue_force_n)
    return pos, tvec, slack


def march_pull(model: CableModel, drogue_radius_m: float, omega_rad_s: float, drogue_altitude_m: float = 0.0,
               drogue_force_n=(0.0, 0.0, 0.0)):
    """``march`` and the force (3,) the towpoint applies to the cable (T^(n) for the paper's lumping)."""
    n = model.n
    pos = np.empty((n + 1, 3))
    tvec = np.empty((n, 3))
    mass, ls, ea, diam, cda, g, _ground, law, cn0, ct0, rho_tab, sound_tab, lump = model.params()
    args = (float(drogue_radius_m), float(drogue_altitude_m), float(omega_rad_s),
            np.asarray(drogue_force_n, dtype=float).reshape(3), mass, ls, ea, diam, cda, g, law, cn0, ct0, rho_tab,
            sound_tab, pos, tvec)
    if lump == 1:
        pull = np.zeros(3)
        slack = march_centred_kernel(*args, pull)
    else:
        slack = march_kernel(*args)
        pull = tvec[-1].copy()
    return pos, tvec, int(slack), pull


def residual_of(model: CableModel, pos: np.ndarray, towpoint: np.ndarray, omega_rad_s: float) -> float:
    """Largest rotating-frame acceleration at rest, relative to the largest force-per-mass term."""
    from .cable.model import segment_tensions

    x = pack_state(pos, np.zeros_like(pos))
    acc = rhs_rotating(model, x, omega_rad_s, towpoint)[3 * model.n :].reshape(-1, 3)
    ten = segment_tensions(model, pos, towpoint)
    rad = np.hypot(pos[:, 0], pos[:, 1])
    scale = np.max(np.maximum.reduce([ten, np.r_[0.0, ten[:-1]], model.mass_kg * G0, model.mass_kg * omega_rad_s**2 * rad]) / model.mass_kg)
    return float(np.max(np.linalg.norm(acc, axis=1)) / scale)


def _taut_edge(error, x_taut: float, x_slack: float, iterations: int = 60):
    """The last drogue radius before the march goes slack, between ``x_taut`` (taut) and
    ``x_slack`` (slack), by bisection; returns ``(x, error(x))`` there, or ``(x_slack, nan)``
    when the boundary is not resolved."""
    lo, hi = x_taut, x_slack
    f_lo = error(lo)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        f = error(mid)
        if math.isnan(f):
            hi = mid
        else:
            lo, f_lo = mid, f
        if hi - lo <= 1e-12 * max(1.0, hi):
            break
    return (lo, f_lo) if not math.isnan(f_lo) and lo > x_taut else (x_slack, math.nan)


ISA_TOP_M = 32000.0
"""Top of the ISA model (flighttow.atmosphere): no equilibrium is reported with its tow point above."""


def solve_equilibrium(
    cable: CableSpec,
    drogue: DrogueSpec,
    radius_m: float,
    omega_rad_s: float,
    drogue_altitude_m: float = 0.0,
    *,
    aero: bool = True,
    xtol_m: float = 1e-12,
    **model_options,
) -> CableEquilibrium:
    """Quasi-stationary state with the towpoint on the circle of radius ``radius_m``.

    Shoots on the drogue's orbit radius so that the inverse march ends at radius r; see the
    module docstring. ``aero=False`` switches off all aerodynamic forces (for closed-form
    checks); other ``model_options`` go to ``CableModel.from_specs`` (e.g. ``drag_law``). Raises SolverError when no bracket is found, the march goes slack, or the root
    search fails.
    """
    r = check_range("radius", radius_m, 0, 1e5, lo_open=True, unit="m")
    w = check_range("omega", omega_rad_s, 0, 10, lo_open=True, unit="rad/s")
    zd = check_range("drogue-altitude", drogue_altitude_m, -500, 20000, unit="m")
    model = CableModel.from_specs(cable, drogue, aero=aero, **model_options)

    def radius_error(rho_d: float) -> float:
        pos, _, slack = march(model, rho_d, w, zd)
        if slack >= 0:
            return math.nan
        return math.hypot(pos[-1, 0], pos[-1, 1]) - r

    # geometric scan for the first sign change (the smallest drogue radius: the practical branch);
    # beyond r for the drag-free case, where the drogue swings outside the towpoint circle
    grid = np.concatenate([[0.0], r * np.geomspace(1e-6, 1.0, 121), r + cable.length_m * np.linspace(0.02, 1.0, 50)])
    prev_x, prev_f = grid[0], radius_error(grid[0])
    bracket = None
    for x in grid[1:]:
        f = radius_error(x)
        if math.isnan(f) and not math.isnan(prev_f):
            # the march went slack between two scan points: the root may lie just below the
            # slack boundary (coarse centred cables); find the boundary and look there
            x, f = _taut_edge(radius_error, prev_x, x)
        if math.isnan(f):
            raise SolverError(
                f"the cable goes slack in the inverse march (drogue radius {x:.4g} m): no taut "
                f"equilibrium for r = {r:g} m, omega = {w:g} rad/s"
            )
        if prev_f <= 0.0 <= f or prev_f >= 0.0 >= f:
            bracket = (prev_x, x)
            break
        prev_x, prev_f = x, f
    if bracket is None:
        raise SolverError(
            f"no bracket: the towpoint radius never reaches r = {r:g} m for drogue radii up to "
            f"r + L (omega = {w:g} rad/s)"
        )
    try:
        rho_d = brentq(radius_error, *bracket, xtol=xtol_m, rtol=4 * np.finfo(float).eps, maxiter=200)
    except (ValueError, RuntimeError) as exc:
        raise SolverError(f"shooting on the drogue radius did not converge: {exc}") from None
    pos, tvec, _, pull = march_pull(model, rho_d, w, zd)
    psi = math.atan2(pos[-1, 1], pos[-1, 0])
    rot = rotation_z(-psi)
    pos = pos @ rot.T
    tvec = tvec @ rot.T
    pull = pull @ rot.T
    tow = pos[-1].copy()
    tow[1] = 0.0  # exactly on the x axis (round-off of the rotation)
    if tow[2] > ISA_TOP_M:
        # the cable's length and load, not an altitude the user gave, put the tow point there
        raise ValueError(
            f"length = {cable.length_m:g} m: with the drogue ({drogue.mass_kg:g} kg) at {zd:g} m this cable puts the tow "
            f"point at {tow[2]:.0f} m on this orbit, above the ISA's {ISA_TOP_M:.0f} m; shorten --length or raise "
            "--drogue-altitude")
    nodes = pos[:-1]
    res = residual_of(model, nodes, tow, w)
    return CableEquilibrium(
        radius_m=r,
        omega_rad_s=w,
        drogue_altitude_m=zd,
        positions_rot_m=nodes,
        towpoint_rot_m=tow,
        tension_vectors_rot_n=tvec,
        tensions_n=np.linalg.norm(tvec, axis=1),
        residual=res,
        model=model,
        pull_rot_n=pull if model.lumping == "centred" else None,
    )
