"""The orbit a flight commands and the cable state it starts from.

* ``default_orbit``: the baseline optimum (``flighttow.design.optimize_orbit``, the problem of
  paper Eqs. 47-48) with a margin on every aircraft limit and on the cable's breaking strength.
* ``validate_orbit``: refuses an orbit the aircraft model cannot fly. Coordinated turn:
  tan mu = V^2 / (g r) against the bank limit; the turn's stall speed
  V_min = sqrt(2 m g / (cos mu rho S C_L,lin)) (C_L,lin: the end of the JSBSim model's linear
  lift curve); the power (or thrust) of the point-mass turn trim (Eqs. 40-46) against its limit.
* ``cable_start``: the rotating-frame equilibrium (Eqs. 33-36) for the tow point's orbit. The CG
  flies the commanded circle of radius r; the tow point sits a lever arm away (rotated by the
  trimmed bank and alpha), so its orbit radius is |(r + dx, dy)| and its altitude the CG's + dz.
  Two fixed-point passes of equilibrium -> trim -> lever arm converge it (the lever arm is a few
  metres against a 200-m orbit).

Tests: tests/test_flight_nocable.py (the default orbits fly within their limits),
tests/test_cosim.py (a start from ``cable_start`` stays steady), tests/test_mission.py
(refusals name the limit).
"""

from __future__ import annotations

import math

from ..specs import AircraftSpec, CableSpec, DrogueSpec, aircraft, check_range

BANK_TOLERANCE_DEG = 0.1
"""Allowance above the bank limit: the paper's optima sit on 70 deg with the cable's pull and
need up to ~0.02 deg more without it."""


def default_orbit(aircraft_name: str, limit_margin: float, cable: CableSpec | None = None,
                  drogue: DrogueSpec | None = None) -> dict:
    """The default orbit: the baseline optimum with ``limit_margin`` on every aircraft limit.

    Uses ``flighttow.design.optimize_orbit`` (the problem ``flighttow optimize`` solves, without
    the stability analysis) with the given cable/drogue (default: the paper's baseline). The
    margin also keeps the cable below its breaking load (an optimum on the strength constraint
    would otherwise fly at exactly the breaking tension). No feasible design: ValueError with the
    optimiser's reason. Returns radius_m, omega_rad_s, altitude_m, diameter_mm,
    drogue_altitude_m, source.
    """
    from ..design import optimize_orbit

    ac = aircraft(aircraft_name)
    margin = check_range("limit-margin", limit_margin, 0.0, 0.5)
    cable = CableSpec() if cable is None else cable
    drogue = DrogueSpec() if drogue is None else drogue
    d = optimize_orbit(ac, cable, drogue, limit_margin=margin, stability=False,
                       strength_pa=cable.material.strength_pa * (1.0 - margin))
    if not d.feasible:
        raise ValueError(
            f"limit-margin/cable options: no feasible optimal orbit for the {ac.name} ({d.reason}); "
            "give the orbit with --radius and --omega"
        )
    return {
        "radius_m": d.radius_m, "omega_rad_s": d.omega_rad_s, "altitude_m": d.towpoint_altitude_m,
        "diameter_mm": d.diameter_mm, "drogue_altitude_m": 0.0,
        "source": f"flighttow.design.optimize_orbit (limit margin {margin:g})",
    }


def validate_orbit(ac: AircraftSpec, radius_m: float, omega_rad_s: float, altitude_m: float):
    """Refuse (ValueError naming the limit) an orbit the model cannot fly; returns the TurnTrim.

    Limits: the coordinated-turn bank atan(V^2 / (g r)) against the preset's bank limit
    (+ ``BANK_TOLERANCE_DEG``); the speed against the turn's minimum speed, where C_L reaches
    the model's usable lift (the end of its linear lift curve, below its stall); the thrust or
    thrust power against the preset's limit.
    """
    from ..atmosphere import isa
    from ..trim import trim_turn
    from ..units import G0
    from .airframes import airframe

    r = check_range("radius", radius_m, 10.0, 1e5, unit="m")
    w = check_range("omega", omega_rad_s, 0, 10, lo_open=True, unit="rad/s")
    h = check_range("altitude", altitude_m, 200.0, 15000.0, unit="m")
    v = w * r
    fr = airframe(ac.name)
    bank = math.atan(v * v / (G0 * r))
    lim = ac.bank_max_rad + math.radians(BANK_TOLERANCE_DEG)
    if bank > lim:
        raise ValueError(
            f"radius/omega: the coordinated-turn bank {math.degrees(bank):.2f} deg exceeds the bank limit "
            f"{math.degrees(ac.bank_max_rad):.1f} deg (V = {v:.1f} m/s, r = {r:.1f} m)"
        )
    rho = float(isa(h)[2])
    v_min = math.sqrt(2.0 * ac.mass_kg * G0 / math.cos(bank) / (rho * ac.area_m2 * fr.cl_linear_end))
    if v < v_min:
        raise ValueError(
            f"omega/radius: airspeed {v:.1f} m/s is below the stall speed {v_min:.1f} m/s of this turn "
            f"(C_L would exceed {fr.cl_linear_end:g}, where the model's lift curve bends towards its stall at "
            f"C_L {fr.cl_stall:g}; bank {math.degrees(bank):.1f} deg)"
        )
    tt = trim_turn(ac, r, w, h)
    if ac.power_limited and tt.power_w > ac.power_max_w:
        raise ValueError(f"radius/omega: thrust power {tt.power_w / 1e3:.1f} kW exceeds the power limit {ac.power_max_w / 1e3:.1f} kW")
    if not ac.power_limited and tt.thrust_n > ac.thrust_max_n:
        raise ValueError(f"radius/omega: thrust {tt.thrust_n / 1e3:.1f} kN exceeds the thrust limit {ac.thrust_max_n / 1e3:.1f} kN")
    return tt


def cable_start(ac: AircraftSpec, cable: CableSpec, drogue: DrogueSpec, radius_m: float, omega_rad_s: float,
                z_drogue_m: float, altitude_m: float | None = None):
    """The cable equilibrium to start from and the tow point's offset from the CG (rotating frame).

    Solved for the tow point's orbit in the turn trim with that cable's pull. With ``altitude_m``
    (the CG's) given, the drogue altitude follows from it instead of ``z_drogue_m``. Returns
    ``(CableEquilibrium, offset (3,) m)``.
    """
    import numpy as np

    from ..equilibrium import solve_equilibrium
    from ..trim import trim_turn
    from .airframes import airframe
    from .cable_load import towpoint_offset_rot

    lever = airframe(ac.name).towpoint_b_m
    eq = solve_equilibrium(cable, drogue, radius_m, omega_rad_s, z_drogue_m)
    off = np.zeros(3)
    for _ in range(2):
        tt = trim_turn(ac, radius_m, omega_rad_s, eq.towpoint_altitude_m - off[2], eq.tension_rot_n)
        off = towpoint_offset_rot(tt.bank_rad, tt.alpha_rad, lever, radius_m * omega_rad_s)
        r_tp = math.hypot(radius_m + off[0], off[1])
        eq = solve_equilibrium(cable, drogue, r_tp, omega_rad_s, z_drogue_m)
        if altitude_m is not None:
            eq = solve_equilibrium(cable, drogue, r_tp, omega_rad_s,
                                   _drogue_altitude_for(altitude_m, float(off[2]), eq, z_drogue_m))
    return eq, off


def _drogue_altitude_for(altitude_m: float, towpoint_dz_m: float, eq, z_drogue_m: float) -> float:
    """The drogue altitude that puts the CG at ``altitude_m`` (tow point ``towpoint_dz_m`` above
    it; the cable's drop taken from ``eq``); refused naming ``--altitude`` when the drogue would
    leave its altitude range [-500, 20000] m."""
    drop = eq.towpoint_altitude_m - z_drogue_m - towpoint_dz_m
    zd = altitude_m - drop
    if not -500.0 <= zd <= 20000.0:
        raise ValueError(
            f"altitude = {altitude_m:.6g} m is out of range for this cable: the drogue hangs {drop:.0f} m below the aircraft "
            f"on this orbit, so it would be at {zd:.0f} m, outside [-500, 20000] m; fly between {max(drop - 500, 200):.0f} "
            f"and {drop + 20000:.0f} m (or change --length)")
    return zd


def compensated_orbit(ac: AircraftSpec, cable: CableSpec, drogue: DrogueSpec, cmd, eq, tp_offset, setup,
                      target_enu_m, *, log=None):
    """The orbit that holds the drogue's mean over ``target_enu_m`` in the flight's steady wind.

    From the calm start (``cmd``: the CG's circle, ``eq``/``tp_offset``: its equilibrium and the
    tow point's offset): the tow point's ground circle at constant airspeed in the wind at its
    altitude (``wind_design.airspeed_circle``), moved in centre and altitude until the periodic
    drogue mean sits on the target (``wind_design.compensate``, periodic states of the flight's
    own cable model). Returns ``(OrbitCommand for the CG, Compensation)``; the command keeps the
    radius and airspeed and takes the path's centre and the tow point's altitude minus the lever
    arm's vertical offset. ValueError when the wind leaves no circle to fly.
    """
    from dataclasses import replace

    from ..cable.model import CableModel
    from ..wind_design import airspeed_circle, compensate

    r_tp = math.hypot(cmd.radius_m + tp_offset[0], tp_offset[1])
    h_tp = cmd.altitude_m + tp_offset[2]
    w = setup.wind_at_m_s(h_tp)
    path0 = airspeed_circle(r_tp, cmd.airspeed_m_s * r_tp / cmd.radius_m, h_tp, w[:2],
                            centre_en_m=cmd.centre_enu_m, direction=cmd.direction)
    model = CableModel.from_specs(cable, drogue, setup.wind_enu_m_s, wind_shear_exponent=setup.wind_shear_exponent,
                                  wind_ref_altitude_m=setup.wind_ref_altitude_m)
    comp = compensate(model, path0, target_enu_m, log=log)
    p = comp.path
    new = replace(cmd, centre_enu_m=(p.centre_east_m, p.centre_north_m), altitude_m=p.altitude_m - float(tp_offset[2]))
    return new, comp
