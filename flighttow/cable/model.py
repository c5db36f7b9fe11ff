"""The lumped-mass elastic cable with a drogue (paper Sec. III), in Cartesian node coordinates.

Layout
------
n lumped masses, node 0 = the drogue end (the paper's mass 1) ... node n-1 = the last deployed
mass (the paper's mass n). Segment k (k = 0..n-1) joins node k to node k+1; segment n-1 joins
node n-1 to the towpoint. Each node carries one unstrained segment's mass m = rho_c A L_s; node 0
also carries the drogue. The state vector is

    x = [p_0, p_1, ..., p_{n-1}, v_0, ..., v_{n-1}]   (6n,), p_k, v_k in R^3,

positions in m and velocities in m/s (``STATE_UNITS``); ``positions(x)`` / ``velocities(x)``
return (n, 3) views. The paper uses spherical segment coordinates (l, alpha, beta), which are
singular for a horizontal segment; an equilibrium's eigenvalues do not depend on the choice.

Forces on node k (Eqs. 14-17, 30-32)
------------------------------------
* tension, Hooke and tension-only (Eq. 15): T_k = EA / L_s (l_k - L_s) if l_k > L_s else 0,
  acting along the unit segment vector u_k (from node k towards node k+1): T_k u_k - T_{k-1} u_{k-1};
* gravity (Eq. 17): -m_k g z-hat;
* aerodynamics (``flighttow.cable.aero``): node k >= 1 with the velocity of node k relative to
  the air and the orientation u_{k-1} of the segment below it; node 0 the drogue's sphere drag;
* optional ground contact below ``ground_z_m``: a spring-damper normal force (each node's
  stiffness m_k w_g^2, critical damping) and Coulomb friction (regularised below 0.05 m/s).

Lumpings (``lumping``, issue 12)
--------------------------------
* ``"paper"`` (above; the default of ``equilibrium``, ``optimize``, ``paper``): m_k = rho_c A L_s,
  node k >= 1 takes segment k-1's drag at its own velocity, the drogue node none, the top
  segment's drag goes to no node. First order in 1/n (the light baseline's top tension is 4.2 %
  high at n = 200).
* ``"centred"`` (MoorDyn's lumping; the default of ``tow``, ``simulate``, ``replay``): half a
  segment's mass at each end, m_0 = rho_c A L_s / 2 + m_drogue, m_k = rho_c A L_s inside, and
  rho_c A L_s / 2 carried by the towpoint; segment k's drag F_k = segment_force(v_mid, u_k,
  air at z_mid) with v_mid = (v_k + v_{k+1}) / 2 relative to the air (the towpoint's own velocity
  for the top segment) goes half to each end, the top segment's upper half to the towpoint
  (``tow_aero``). The towpoint then feels -T_top u_top + F_top / 2 - (m_top / 2)(g z + a_tow).
  Second order (tests/test_lumping.py: within 1 % of the Richardson limit at n = 200, and
  within 0.4 % of MoorDyn, tests/test_moordyn_crosscheck.py).

Equations of motion
-------------------
Inertial local frame (ENU), towpoint prescribed:  dp/dt = v,  dv/dt = F(p, v - w(z)) / m,
with w(z) the wind at altitude z (uniform, or a power law w_ref (z / z_ref)^a).

Frame rotating at omega about z (towpoint fixed at (r, 0, h), air at rest in the inertial
frame, so the air-relative velocity is v + omega x p):
    dv/dt = F / m - 2 omega x v - omega x (omega x p).

Tests: tests/test_cable_model.py (tension-only springs, gravity, aero against a transcription of
Eqs. 22-31, rotating vs inertial frame consistency), tests/test_lumping.py, tests/test_implicit.py
(the centred forces against the implicit integrator's separate kernel), tests/test_equilibrium.py (catenary,
whirling-string and pendulum limits; march vs time integration to rest).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..specs import CableSpec, DrogueSpec
from ..units import G0
from .numerics import check_lumping, default_lumping
from .aero import DRAG_LAWS, RHO_TABLE, SOUND_TABLE, air_at, segment_force

GROUND_OMEGA_RAD_S = 30.0
"""Natural frequency of a node resting on the ground spring (well below the axial limit)."""
GROUND_FRICTION = 0.5
"""Coulomb friction coefficient of nodes on the ground."""
LUMPINGS = {"paper": 0, "centred": 1}
"""Mass and drag lumpings (module docstring): the kernels take the integer code."""


def state_names(n: int) -> list[str]:
    """Names of the 6n state entries, e.g. ``p3_x`` (position of node 3, x) or ``v0_z``."""
    return [f"p{k}_{c}" for k in range(n) for c in "xyz"] + [f"v{k}_{c}" for k in range(n) for c in "xyz"]


def state_units(n: int) -> list[str]:
    """Units of the 6n state entries."""
    return ["m"] * (3 * n) + ["m/s"] * (3 * n)


def positions(x: np.ndarray) -> np.ndarray:
    """(n, 3) view of the node positions in a state vector."""
    n = x.size // 6
    return x[: 3 * n].reshape(n, 3)


def velocities(x: np.ndarray) -> np.ndarray:
    """(n, 3) view of the node velocities in a state vector."""
    n = x.size // 6
    return x[3 * n :].reshape(n, 3)


def pack_state(pos: np.ndarray, vel: np.ndarray) -> np.ndarray:
    """State vector (6n,) from positions and velocities (n, 3)."""
    return np.concatenate([np.asarray(pos, float).ravel(), np.asarray(vel, float).ravel()])


@dataclass(frozen=True)
class CableModel:
    """Numerical parameters of the lumped-mass cable (built from specs by ``from_specs``)."""

    cable: CableSpec
    drogue: DrogueSpec
    mass_kg: np.ndarray
    wind_enu_m_s: np.ndarray
    wind_ref_altitude_m: float = 10.0
    wind_shear_exponent: float = 0.0
    ground_z_m: float = math.nan
    aero: bool = True
    drag_law: str = "paper"
    cn_const: float = 0.0
    ct_const: float = 0.0
    rho_const_kg_m3: float = math.nan
    lumping: str = "paper"

    @classmethod
    def from_specs(
        cls,
        cable: CableSpec,
        drogue: DrogueSpec,
        wind_enu_m_s=(0.0, 0.0, 0.0),
        *,
        wind_shear_exponent: float = 0.0,
        wind_ref_altitude_m: float = 10.0,
        ground_z_m: float | None = None,
        aero: bool = True,
        drag_law: str = "paper",
        cn_const: float = 1.2,
        ct_const: float = 0.0,
        rho_const_kg_m3: float | None = None,
        lumping: str | None = None,
    ) -> "CableModel":
        """Model of ``cable`` with ``drogue`` at node 0.

        ``wind_enu_m_s`` is the wind (air velocity) in the inertial frame; with a shear exponent
        a > 0 it is the wind at ``wind_ref_altitude_m`` and scales as (z / z_ref)^a above ground
        (zero at and below ``ground_z_m`` or 0 m). ``ground_z_m`` switches on ground contact.
        ``aero=False`` removes every aerodynamic force (cable and drogue), for closed-form checks.
        ``drag_law="constant"`` replaces Eqs. 18-21 by constant normal/tangential coefficients
        (``cn_const``, ``ct_const``, no lift) and, with ``rho_const_kg_m3``, a uniform air
        density: the aerodynamics MoorDyn can express, for the cross-check. ``lumping`` is
        ``"paper"`` (full segment masses, drag of the segment below at the node's velocity) or
        ``"centred"`` (half segments at the ends, each segment's drag shared by its two nodes;
        see the module docstring; None: ``numerics.default_lumping()``, "paper" unless a run set it).
        """
        if drag_law not in DRAG_LAWS:
            raise ValueError(f"drag_law = {drag_law!r} must be one of {', '.join(DRAG_LAWS)}")
        lumping = default_lumping() if lumping is None else check_lumping(lumping)
        m = np.full(cable.n_masses, cable.mass_per_length_kg_m * cable.segment_length_m)
        if lumping == "centred":
            m[0] *= 0.5
        m[0] += drogue.mass_kg
        wind = np.asarray(wind_enu_m_s, dtype=float).reshape(3)
        if not np.all(np.isfinite(wind)):
            raise ValueError("wind must be finite")
        return cls(
            cable=cable,
            drogue=drogue,
            mass_kg=m,
            wind_enu_m_s=wind,
            wind_ref_altitude_m=float(wind_ref_altitude_m),
            wind_shear_exponent=float(wind_shear_exponent),
            ground_z_m=math.nan if ground_z_m is None else float(ground_z_m),
            aero=bool(aero),
            drag_law=drag_law,
            cn_const=float(cn_const),
            ct_const=float(ct_const),
            rho_const_kg_m3=math.nan if rho_const_kg_m3 is None else float(rho_const_kg_m3),
            lumping=lumping,
        )

    @property
    def n(self) -> int:
        """Number of lumped masses."""
        return self.cable.n_masses

    @property
    def towpoint_mass_kg(self) -> float:
        """Cable mass carried by the towpoint: half the top segment (centred), none (paper)."""
        if self.lumping == "centred":
            return 0.5 * self.cable.mass_per_length_kg_m * self.cable.segment_length_m
        return 0.0

    def params(self) -> tuple:
        """Arguments of the numba kernels, in order (see ``cable_forces``).

        The diameter and drogue C_D A enter only the aerodynamic forces; both are 0 when
        ``aero`` is False.
        """
        c = self.cable
        return (
            self.mass_kg,
            c.segment_length_m,
            c.ea_n,
            c.diameter_m if self.aero else 0.0,
            self.drogue.cda_m2 if self.aero else 0.0,
            G0,
            self.ground_z_m,
            DRAG_LAWS[self.drag_law],
            self.cn_const,
            self.ct_const,
            RHO_TABLE if math.isnan(self.rho_const_kg_m3) else np.full(2, self.rho_const_kg_m3),
            SOUND_TABLE if math.isnan(self.rho_const_kg_m3) else np.full(2, 340.0),
            LUMPINGS[self.lumping],
        )

    def wind_params(self) -> tuple:
        """(wind vector, reference altitude, shear exponent, ground level) for the kernels."""
        zg = 0.0 if math.isnan(self.ground_z_m) else self.ground_z_m
        return (self.wind_enu_m_s, self.wind_ref_altitude_m, self.wind_shear_exponent, zg)


@njit(cache=True)
def cable_forces(pos, vair, tow, tow_vair, mass, ls, ea, diam, cda, g, ground_z, law, cn0, ct0, rho_tab, sound_tab, lump,
                 force, tension, tow_aero):
    """Total force on every node (n,3) and tension of every segment (n,), in place.

    pos (n,3): node positions; vair (n,3): node velocities relative to the air; tow (3,):
    towpoint position; tow_vair (3,) its velocity relative to the air (used by the centred
    lumping only); ``lump`` 0 paper, 1 centred. Returns nothing; ``force``, ``tension`` and
    ``tow_aero`` (3,), the aerodynamic force the cable puts on the towpoint (half the top
    segment's drag with the centred lumping, zero with the paper's), are overwritten.
    """
    if lump == 1:
        cable_forces_centred(pos, vair, tow, tow_vair, mass, ls, ea, diam, cda, g, ground_z, law, cn0, ct0,
                             rho_tab, sound_tab, force, tension, tow_aero)
        return
    tow_aero[0] = 0.0
    tow_aero[1] = 0.0
    tow_aero[2] = 0.0
    n = pos.shape[0]
    k_ax = ea / ls
    tmp = np.empty(3)
    ux_prev = 0.0
    uy_prev = 0.0
    uz_prev = 0.0
    t_prev = 0.0
    for k in range(n):
        if k + 1 < n:
            dx = pos[k + 1, 0] - pos[k, 0]
            dy = pos[k + 1, 1] - pos[k, 1]
            dz = pos[k + 1, 2] - pos[k, 2]
        else:
            dx = tow[0] - pos[k, 0]
            dy = tow[1] - pos[k, 1]
            dz = tow[2] - pos[k, 2]
        l = math.sqrt(dx * dx + dy * dy + dz * dz)
        ux = dx / l
        uy = dy / l
        uz = dz / l
        t = k_ax * (l - ls)
        if t < 0.0:
            t = 0.0
        tension[k] = t
        fx = t * ux - t_prev * ux_prev
        fy = t * uy - t_prev * uy_prev
        fz = t * uz - t_prev * uz_prev - mass[k] * g
        rho, sound = air_at(pos[k, 2], rho_tab, sound_tab)
        vx = vair[k, 0]
        vy = vair[k, 1]
        vz = vair[k, 2]
        if k == 0:
            v = math.sqrt(vx * vx + vy * vy + vz * vz)
            c = 0.5 * rho * cda * v
            fx -= c * vx
            fy -= c * vy
            fz -= c * vz
        else:
            segment_force(vx, vy, vz, ux_prev, uy_prev, uz_prev, rho, sound, diam, ls, law, cn0, ct0, tmp)
            fx += tmp[0]
            fy += tmp[1]
            fz += tmp[2]
        if ground_z == ground_z:  # not NaN: ground contact on
            pen = ground_z - pos[k, 2]
            if pen > 0.0:
                kg = mass[k] * GROUND_OMEGA_RAD_S * GROUND_OMEGA_RAD_S
                cg = 2.0 * mass[k] * GROUND_OMEGA_RAD_S
                fn = kg * pen - cg * vair[k, 2]
                if fn > 0.0:
                    fz += fn
                    vh = math.sqrt(vx * vx + vy * vy)
                    mu = GROUND_FRICTION * fn / max(vh, 0.05)
                    fx -= mu * vx
                    fy -= mu * vy
        force[k, 0] = fx
        force[k, 1] = fy
        force[k, 2] = fz
        ux_prev = ux
        uy_prev = uy
        uz_prev = uz
        t_prev = t


@njit(cache=True, inline="always")
def ground_force(k, pos, vair, mass, ground_z, force):
    """Add the ground's spring-damper normal force and Coulomb friction on node k (if below ground)."""
    pen = ground_z - pos[k, 2]
    if pen > 0.0:
        kg = mass[k] * GROUND_OMEGA_RAD_S * GROUND_OMEGA_RAD_S
        cg = 2.0 * mass[k] * GROUND_OMEGA_RAD_S
        fn = kg * pen - cg * vair[k, 2]
        if fn > 0.0:
            force[k, 2] += fn
            vh = math.sqrt(vair[k, 0] * vair[k, 0] + vair[k, 1] * vair[k, 1])
            mu = GROUND_FRICTION * fn / max(vh, 0.05)
            force[k, 0] -= mu * vair[k, 0]
            force[k, 1] -= mu * vair[k, 1]


@njit(cache=True)
def cable_forces_centred(pos, vair, tow, tow_vair, mass, ls, ea, diam, cda, g, ground_z, law, cn0, ct0, rho_tab,
                         sound_tab, force, tension, tow_aero):
    """``cable_forces`` with the centred lumping: segment k's drag, evaluated with its chord and
    the mean air-relative velocity and the air of its two end nodes, goes half to each end
    (the top segment's upper half to ``tow_aero``); the masses are already halved at the ends."""
    n = pos.shape[0]
    k_ax = ea / ls
    tmp = np.empty(3)
    for k in range(n):
        force[k, 0] = 0.0
        force[k, 1] = 0.0
        force[k, 2] = -mass[k] * g
    for k in range(n):
        if k + 1 < n:
            qx, qy, qz = pos[k + 1, 0], pos[k + 1, 1], pos[k + 1, 2]
            wx, wy, wz = vair[k + 1, 0], vair[k + 1, 1], vair[k + 1, 2]
        else:
            qx, qy, qz = tow[0], tow[1], tow[2]
            wx, wy, wz = tow_vair[0], tow_vair[1], tow_vair[2]
        dx = qx - pos[k, 0]
        dy = qy - pos[k, 1]
        dz = qz - pos[k, 2]
        l = math.sqrt(dx * dx + dy * dy + dz * dz)
        ux = dx / l
        uy = dy / l
        uz = dz / l
        t = k_ax * (l - ls)
        if t < 0.0:
            t = 0.0
        tension[k] = t
        rho, sound = air_at(0.5 * (pos[k, 2] + qz), rho_tab, sound_tab)
        segment_force(0.5 * (vair[k, 0] + wx), 0.5 * (vair[k, 1] + wy), 0.5 * (vair[k, 2] + wz),
                      ux, uy, uz, rho, sound, diam, ls, law, cn0, ct0, tmp)
        fx = t * ux + 0.5 * tmp[0]
        fy = t * uy + 0.5 * tmp[1]
        fz = t * uz + 0.5 * tmp[2]
        force[k, 0] += fx
        force[k, 1] += fy
        force[k, 2] += fz
        if k + 1 < n:
            force[k + 1, 0] += 0.5 * tmp[0] - t * ux
            force[k + 1, 1] += 0.5 * tmp[1] - t * uy
            force[k + 1, 2] += 0.5 * tmp[2] - t * uz
        else:
            tow_aero[0] = 0.5 * tmp[0]
            tow_aero[1] = 0.5 * tmp[1]
            tow_aero[2] = 0.5 * tmp[2]
    rho, _ = air_at(pos[0, 2], rho_tab, sound_tab)
    v = math.sqrt(vair[0, 0] ** 2 + vair[0, 1] ** 2 + vair[0, 2] ** 2)
    c = 0.5 * rho * cda * v
    force[0, 0] -= c * vair[0, 0]
    force[0, 1] -= c * vair[0, 1]
    force[0, 2] -= c * vair[0, 2]
    if ground_z == ground_z:  # not NaN: ground contact on
        for k in range(n):
            ground_force(k, pos, vair, mass, ground_z, force)


@njit(cache=True, inline="always")
def wind_at(z, wind, z_ref, shear, z_ground):
    """Wind vector scale factor at altitude z: 1 (uniform) or ((z - z_g) / z_ref)^shear."""
    if shear == 0.0:
        return 1.0
    h = z - z_ground
    if h <= 0.0:
        return 0.0
    return (h / z_ref) ** shear


@njit(cache=True)
def air_relative_velocity(pos, vel, wind, z_ref, shear, z_ground, vair):
    """Node velocities relative to the air, v - w(z), written into ``vair`` (n,3)."""
    for k in range(pos.shape[0]):
        s = wind_at(pos[k, 2], wind, z_ref, shear, z_ground)
        vair[k, 0] = vel[k, 0] - s * wind[0]
        vair[k, 1] = vel[k, 1] - s * wind[1]
        vair[k, 2] = vel[k, 2] - s * wind[2]


@njit(cache=True)
def rhs_inertial_kernel(pos, vel, tow, wind, z_ref, shear, z_ground, mass, ls, ea, diam, cda, g, ground_z, law, cn0, ct0, rho_tab, sound_tab, lump, acc, tension, tow_vel):
    """Accelerations (n,3) in the inertial frame with the towpoint at ``tow`` (velocity ``tow_vel``) and a wind."""
    n = pos.shape[0]
    vair = np.empty((n, 3))
    air_relative_velocity(pos, vel, wind, z_ref, shear, z_ground, vair)
    s = wind_at(tow[2], wind, z_ref, shear, z_ground)
    tow_vair = np.empty(3)
    tow_aero = np.empty(3)
    for i in range(3):
        tow_vair[i] = tow_vel[i] - s * wind[i]
    cable_forces(pos, vair, tow, tow_vair, mass, ls, ea, diam, cda, g, ground_z, law, cn0, ct0, rho_tab, sound_tab, lump, acc, tension, tow_aero)
    for k in range(n):
        im = 1.0 / mass[k]
        acc[k, 0] *= im
        acc[k, 1] *= im
        acc[k, 2] *= im


@njit(cache=True)
def rhs_rotating_kernel(pos, vel, tow, omega, mass, ls, ea, diam, cda, g, ground_z, law, cn0, ct0, rho_tab, sound_tab, lump, acc, tension):
    """Relative accelerations (n,3) in the frame rotating at omega about z (air at rest, towpoint fixed)."""
    n = pos.shape[0]
    vair = np.empty((n, 3))
    for k in range(n):
        vair[k, 0] = vel[k, 0] - omega * pos[k, 1]
        vair[k, 1] = vel[k, 1] + omega * pos[k, 0]
        vair[k, 2] = vel[k, 2]
    tow_vair = np.empty(3)
    tow_vair[0] = -omega * tow[1]
    tow_vair[1] = omega * tow[0]
    tow_vair[2] = 0.0
    tow_aero = np.empty(3)
    cable_forces(pos, vair, tow, tow_vair, mass, ls, ea, diam, cda, g, ground_z, law, cn0, ct0, rho_tab, sound_tab, lump, acc, tension, tow_aero)
    w2 = omega * omega
    for k in range(n):
        im = 1.0 / mass[k]
        acc[k, 0] = acc[k, 0] * im + 2.0 * omega * vel[k, 1] + w2 * pos[k, 0]
        acc[k, 1] = acc[k, 1] * im - 2.0 * omega * vel[k, 0] + w2 * pos[k, 1]
        acc[k, 2] = acc[k, 2] * im


def rhs_rotating(model: CableModel, x: np.ndarray, omega_rad_s: float, towpoint_rot_m) -> np.ndarray:
    """dx/dt (6n,) of the cable in the frame rotating at ``omega_rad_s`` (towpoint fixed)."""
    pos = np.ascontiguousarray(positions(x))
    vel = np.ascontiguousarray(velocities(x))
    acc = np.empty_like(pos)
    ten = np.empty(pos.shape[0])
    rhs_rotating_kernel(pos, vel, np.asarray(towpoint_rot_m, float), float(omega_rad_s), *model.params(), acc, ten)
    return np.concatenate([vel.ravel(), acc.ravel()])


def rhs_inertial(model: CableModel, x: np.ndarray, towpoint_enu_m, towpoint_vel_enu_m_s=(0.0, 0.0, 0.0)) -> np.ndarray:
    """dx/dt (6n,) of the cable in the inertial ENU frame with the towpoint at ``towpoint_enu_m``.

    The towpoint's velocity enters the centred lumping's top-segment drag only.
    """
    pos = np.ascontiguousarray(positions(x))
    vel = np.ascontiguousarray(velocities(x))
    acc = np.empty_like(pos)
    ten = np.empty(pos.shape[0])
    rhs_inertial_kernel(pos, vel, np.asarray(towpoint_enu_m, float), *model.wind_params(), *model.params(), acc, ten,
                        np.asarray(towpoint_vel_enu_m_s, float))
    return np.concatenate([vel.ravel(), acc.ravel()])


def segment_tensions(model: CableModel, pos: np.ndarray, towpoint_m) -> np.ndarray:
    """Tension of every segment (n,), N (zero where slack)."""
    p = np.vstack([np.asarray(pos, float), np.asarray(towpoint_m, float)[None, :]])
    length = np.linalg.norm(np.diff(p, axis=0), axis=1)
    ls = model.cable.segment_length_m
    return np.maximum(model.cable.ea_n / ls * (length - ls), 0.0)


def towpoint_force(model: CableModel, pos: np.ndarray, towpoint_m) -> np.ndarray:
    """Force (3,) N the cable exerts on the towpoint: -T_top u_top (towards the last mass)."""
    d = np.asarray(towpoint_m, float) - np.asarray(pos, float)[-1]
    length = float(np.linalg.norm(d))
    ls = model.cable.segment_length_m
    t = max(model.cable.ea_n / ls * (length - ls), 0.0)
    return -t * d / length


def hanging_positions(model: CableModel, towpoint_m) -> np.ndarray:
    """Node positions (n,3) of the cable hanging straight down, at rest, from ``towpoint_m``.

    Each segment is stretched by the weight below it (drogue plus nodes), so the static
    tension balance holds exactly; aerodynamic forces vanish at rest in still air.
    """
    c = model.cable
    w_below = np.cumsum(model.mass_kg) * G0  # weight hanging on segment k
    stretched = c.segment_length_m * (1.0 + w_below / c.ea_n)
    depth_above = np.cumsum(stretched[::-1])[::-1]  # distance from node k up to the towpoint
    tow = np.asarray(towpoint_m, float)
    pos = np.tile(tow, (model.n, 1))
    pos[:, 2] -= depth_above
    return pos
