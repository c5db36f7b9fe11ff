"""The JSBSim models against their point-mass presets, and JSBSim's own trim against trim_turn.

Truths used: the presets (flighttow.specs: mass, S, b, C_L(alpha), the polar, the power or
thrust limit), the point-mass turn trim (flighttow.trim, Eqs. 40-46), the exact geodesy
(flighttow.geodesy), and JSBSim's own trim (do_trim, an independent solver of the full
six-degree-of-freedom equilibrium).

JSBSim's turn trim holds the Euler roll phi_ic and sets the turn rate to g tan(phi_ic) / V, so
phi_ic = atan(omega V / g) puts JSBSim on the point-mass orbit (same V and omega). It then
solves with sideslip (~1-2 deg) because the Euler roll of a coordinated turn is not
atan(omega V / g). Comparison: (1) JSBSim's wind-axis bank mu against the point-mass bank
raw (differs by the sideslip's side force: 0.3-0.76 deg, bounded by 1 deg); (2) the
comparison that counts, the same with JSBSim's side force (aerodynamic side force plus the thrust's
component along the wind y axis) fed to the point-mass trim as an extra external force, like
the tow, which must agree to 0.1 deg — this shows the whole raw difference is the sideslip's
side force. Alpha within 0.5 deg, thrust within 5 %.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from flighttow.flight.airframes import airframe
from flighttow.flight.autopilot import OrbitCommand
from flighttow.flight.cosim import start_on_orbit
from flighttow.flight.jsbsim_fdm import JSBSimAircraft, wind_axis_bank
from flighttow.geodesy import LocalFrame
from flighttow.specs import aircraft
from flighttow.trim import trim_turn
from flighttow.units import DEG, G0

ROOT = Path(__file__).resolve().parents[1]
NAMES = ("orion", "light", "fighter")
# default orbits (optimum with the 5 % limit margin, flighttow optimize --limit-margin 0.05):
# radius m, omega rad/s, altitude m
ORBITS = {"orion": (501.71, 0.2120, 1921.2), "light": (229.17, 0.2327, 2868.6), "fighter": (608.07, 0.1926, 1505.6)}


def make(name):
    return JSBSimAircraft(name, LocalFrame(45.0, 0.0, 0.0))


def test_generated_xml_is_committed():
    """aircraft/ equals scripts/gen_aircraft.py's output (re-run it after changing a preset)."""
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "gen_aircraft.py"), "--check"], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


@pytest.mark.parametrize("name", NAMES)
def test_mass_and_geometry_match_preset(name):
    ac, a = aircraft(name), make(name)
    a.set_initial_state((ORBITS[name][0], 0, ORBITS[name][2]), (0, 60.0, 0))
    assert a.mass_kg() == pytest.approx(ac.mass_kg, rel=1e-6)
    g = a.geometry()
    assert g["area_m2"] == pytest.approx(ac.area_m2, rel=1e-6)
    assert g["span_m"] == pytest.approx(ac.span_m, rel=1e-6)
    assert g["chord_m"] == pytest.approx(ac.mean_chord_m, rel=1e-6)
    # mass stays put (fuel frozen) over a second of flight
    a.step(120)
    assert a.mass_kg() == pytest.approx(ac.mass_kg, rel=1e-6)


@pytest.mark.parametrize("name", NAMES)
def test_lift_and_drag_match_preset_polar(name):
    """C_L and C_D from JSBSim's forces at several alpha equal the preset's lift curve and polar."""
    ac, fr, a = aircraft(name), airframe(name), make(name)
    r, w, h = ORBITS[name]
    a_lin = ac.alpha0_rad + fr.cl_linear_end / ac.cl_alpha
    for alpha in np.linspace(-4 * DEG, a_lin, 6):
        a.set_initial_state((r, 0, h), (0, w * r, 0), alpha_rad=float(alpha))
        c = a.aero_coefficients()
        assert a.property("aero/alpha-rad") == pytest.approx(alpha, abs=1e-9)
        cl = ac.lift_coefficient(alpha)
        assert c["cl"] == pytest.approx(cl, rel=1e-6, abs=1e-9)
        assert c["cd"] == pytest.approx(ac.drag_coefficient(cl), rel=1e-6)
    # a true stall above the design C_Lmax: lift peaks at cl_stall and then falls
    peak = []
    for alpha in np.linspace(a_lin, a_lin + 12 * DEG, 25):
        a.set_initial_state((r, 0, h), (0, w * r, 0), alpha_rad=float(alpha))
        peak.append(a.aero_coefficients()["cl"])
    assert max(peak) == pytest.approx(fr.cl_stall, rel=5e-3)  # sampled every 0.5 deg
    assert max(peak) >= 1.2 * ac.cl_max
    assert peak[-1] < 0.85 * max(peak)


@pytest.mark.parametrize("name", NAMES)
def test_max_power_or_thrust_at_the_orbit(name):
    """Full throttle at the orbit's altitude and speed gives the preset's P_max = F_t V or T_max.

    Jet: in free flight after 10 s (throttle servo and spool), T_max to JSBSim's N -> lbf
    constant (5e-5), and thrust ~ throttle^2 at half throttle (the turbine's N2^2 law the
    autopilot inverts). Propeller aircraft: held at the design point (the default orbit's h, V;
    the propeller's thrust power varies with speed), P_max within 0.2 % (the piston's
    calibration to 1e-3), and the measured throttle law the autopilot inverts gives half the
    full thrust at ``throttle_for(0.5)`` within 2 % of full thrust.
    """
    ac, fr = aircraft(name), airframe(name)
    if ac.power_limited:
        from flighttow.flight.jsbsim_fdm import JSBSimProbe

        probe = JSBSimProbe(name, ROOT)
        h, v = fr.design_altitude_m, fr.design_airspeed_m_s
        assert (h, v) == pytest.approx((ORBITS[name][2], ORBITS[name][0] * ORBITS[name][1]), rel=2e-3)
        full = probe.held_thrust_at_throttle(h, v, 0.1, 1.0, settle_s=15.0)
        assert full * v == pytest.approx(ac.power_max_w, rel=2e-3)
        half = probe.held_thrust_at_throttle(h, v, 0.1, fr.throttle_for(0.5), settle_s=15.0)
        assert half / full == pytest.approx(0.5, abs=0.02)
        return
    a = make(name)
    r, w, h = ORBITS[name]
    a.set_initial_state((r, 0, h), (0, w * r, 0), alpha_rad=5 * DEG, throttle=1.0)
    a.step(1200)  # 10 s: the throttle servo (0.1 s, full range in 1 s) and the spool (fighter: 90 % in 5.2 s)
    assert a.state().thrust_n == pytest.approx(ac.thrust_max_n, rel=1e-4)
    a.set_controls(0.0, 0.0, 0.0, 0.5)
    a.step(1200)
    assert a.state().thrust_n == pytest.approx(0.25 * ac.thrust_max_n, rel=1e-3)


@pytest.mark.parametrize("name", NAMES)
def test_state_conversion_is_exact(name):
    """Position/velocity/attitude read back in ENU equal what was set; mu equals the set bank."""
    a = make(name)
    r, w, h = ORBITS[name]
    a.set_initial_state((r, 30.0, h), (-5.0, w * r, 0.0), bank_wind_rad=-60 * DEG, alpha_rad=8 * DEG,
                        turn_rate_rad_s=w)
    st = a.state()
    # JSBSim places the IC at h-sl (its sea level differs from the ellipsoid by millimetres)
    np.testing.assert_allclose(st.pos_enu_m, [r, 30.0, h], atol=0.05)
    np.testing.assert_allclose(st.vel_enu_m_s, [-5.0, w * r, 0.0], atol=1e-6)
    assert st.bank_wind_rad == pytest.approx(-60 * DEG, abs=1e-9)
    assert st.alpha_rad == pytest.approx(8 * DEG, abs=1e-9)
    # body x axis in ENU from c_enu_b vs the velocity turned by alpha about the wing
    fwd = st.c_enu_b @ np.array([1.0, 0.0, 0.0])
    assert float(fwd @ st.vel_enu_m_s) / np.linalg.norm(st.vel_enu_m_s) == pytest.approx(math.cos(8 * DEG), abs=1e-9)
    # the tow force written in ENU comes back as JSBSim's body external force
    f_enu = np.array([300.0, -200.0, -500.0])
    a.set_tow_force_enu(f_enu)
    a.step(1)
    st = a.state()
    np.testing.assert_allclose(st.c_enu_b @ a.external_force_b_n(), f_enu, rtol=2e-3, atol=1.0)


def _jsbsim_turn_trim(name, force_b_n=(0.0, 0.0, 0.0)):
    ac, a = aircraft(name), make(name)
    r, w, h = ORBITS[name]
    v = w * r
    start_on_orbit(a, ac, OrbitCommand((0.0, 0.0), r, h, v, 1))
    a.set_tow_force_body(force_b_n)
    a.fdm["ic/phi-rad"] = -math.atan(w * v / G0)  # left turn at omega (see module docstring)
    assert a.trim("turn"), f"JSBSim turn trim failed for {name}"
    return ac, a, a.state(), (r, w, h)


def _side_force_enu(a, st):
    """JSBSim's side force along the wind y axis (aero SIDE + thrust component), N, ENU."""
    lbf = 4.4482216152605
    al, be = st.alpha_rad, st.beta_rad
    yw_b = np.array([-math.cos(al) * math.sin(be), math.cos(be), -math.sin(al) * math.sin(be)])
    f_aero_b = np.array([a.property(f"forces/fb{c}-aero-lbs") for c in "xyz"]) * lbf
    f_thr_b = np.array([st.thrust_n, 0.0, 0.0])
    return (float((f_aero_b + f_thr_b) @ yw_b)) * (st.c_enu_b @ yw_b)


JET = ("fighter",)
PROPS = ("orion", "light")
"""JSBSim's do_trim fails for constant-speed propellers (flighttow/flight/held_trim.py): the
propeller aircraft are trimmed by the held-body trim there instead."""


@pytest.mark.parametrize("name", PROPS)
def test_held_turn_trim_matches_point_mass(name):
    """JSBSim's equations (held body, engines running) in the orbit's coordinated turn against trim_turn.

    At beta = 0 and gamma = 0 the wind-axis bank is sin(mu) = sin(phi) cos(theta); the point-mass
    bank, alpha and thrust at the same (R, omega, h) are the truth, with JSBSim's side force (the
    rudder's, which balances the propellers' torque and gyroscopic moments; along body y at
    beta = 0) fed to trim_turn as an external force as in the jet's test: bank 0.1 deg, alpha
    0.3 deg, thrust 3 %.
    """
    from flighttow.flight.held_trim import held_level_trim
    from flighttow.flight.jsbsim_fdm import JSBSimProbe

    ac = aircraft(name)
    r, w, h = ORBITS[name]
    v = w * r
    pm = trim_turn(ac, r, w, h)
    probe = JSBSimProbe(name, ROOT)
    tr = held_level_trim(probe, h, v, x0=(pm.alpha_rad, pm.bank_rad, 0.8, 0.0, 0.0, 0.0), turn_rate_rad_s=w)
    assert tr.converged, tr
    theta = math.atan2(math.cos(tr.lateral_rad) * math.sin(tr.alpha_rad), math.cos(tr.alpha_rad))
    mu = math.asin(math.sin(tr.lateral_rad) * math.cos(theta))
    # right turn: body y (right wing) = (-cos phi, 0, -sin phi) in (outward, along velocity, up)
    fy = probe.fdm["forces/fby-aero-lbs"] * 4.4482216152605
    phi = tr.lateral_rad
    pm_s = trim_turn(ac, r, w, h, (fy * math.cos(phi), 0.0, fy * math.sin(phi)))  # T^(n) = minus the force
    assert math.degrees(abs(mu - pm_s.bank_rad)) < 0.1
    assert math.degrees(abs(tr.alpha_rad - pm.alpha_rad)) < 0.3
    assert tr.thrust_n == pytest.approx(pm.thrust_n, rel=0.03)


@pytest.mark.parametrize("name", PROPS)
def test_held_level_trim_shows_propeller_torque(name):
    """Straight and level at the orbit's h and V: thrust = drag, C_L = W / (q S) (point-mass truth), and
    the aileron trim balances the propellers' torque: (C_l,da da + C_l,beta beta + C_l,dr dr) q S b = -L_prop
    within 2 % (the aerodynamic roll moments of the model; no roll rate)."""
    from flighttow.atmosphere import isa
    from flighttow.flight.held_trim import held_level_trim
    from flighttow.flight.jsbsim_fdm import JSBSimProbe

    ac, fr = aircraft(name), airframe(name)
    r, w, h = ORBITS[name]
    v = w * r
    tr = held_level_trim(JSBSimProbe(name, ROOT), h, v)
    assert tr.converged, tr
    qs = 0.5 * float(isa(h)[2]) * v * v * ac.area_m2
    assert qs * tr.cl + tr.thrust_n * math.sin(tr.alpha_rad) == pytest.approx(ac.mass_kg * G0, rel=5e-3)
    assert tr.thrust_n * math.cos(tr.alpha_rad) == pytest.approx(qs * ac.drag_coefficient(tr.cl), rel=1e-2)
    assert abs(tr.propulsion_roll_moment_n_m) > 0.005 * qs * ac.span_m * fr.cl_da  # visible: > 0.3 deg of aileron
    lat = fr.lateral_at(tr.cl)  # the small sideslip and rudder of the trim roll the aircraft too
    cl_roll = fr.cl_da * tr.aileron_rad + lat["cl_beta"] * tr.lateral_rad + fr.cl_dr * tr.rudder_rad
    assert cl_roll * qs * ac.span_m == pytest.approx(-tr.propulsion_roll_moment_n_m, rel=0.02)


@pytest.mark.parametrize("with_tow", [False, True], ids=["no-tow", "tow-body"])
@pytest.mark.parametrize("name", JET)
def test_jsbsim_turn_trim_matches_point_mass(name, with_tow):
    ac = aircraft(name)
    r, w, h = ORBITS[name]
    f_b = np.zeros(3)
    if with_tow:
        # a cable-like pull, aft and down in body axes: 5 % of the weight down, aft by half the thrust reserve
        pm0 = trim_turn(ac, r, w, h)
        reserve = (ac.power_max_w / (w * r) if ac.power_limited else ac.thrust_max_n) - pm0.thrust_n
        f_b = np.array([-0.5 * reserve, 0.0, 0.05 * ac.mass_kg * G0])
    ac, a, st, _ = _jsbsim_turn_trim(name, f_b)
    # orbit: JSBSim flies V, turn rate g tan(phi)/V = omega, level
    assert st.airspeed_m_s == pytest.approx(w * r, rel=1e-6)
    # JSBSim's trim leaves a flight-path angle of ~0.1 deg (its tolerance on the accelerations)
    assert abs(math.degrees(math.asin(st.vel_enu_m_s[2] / st.airspeed_m_s))) < 0.3
    f_enu = st.c_enu_b @ f_b
    # rotating frame at the IC point (east of the centre, flying north): x = east, y = north, z = up;
    # T^(n) is minus the force on the aircraft
    pm = trim_turn(ac, r, w, h, tuple(-f_enu))
    mu = abs(st.bank_wind_rad)
    # raw: differs by the sideslip's side force (up to 0.76 deg for the fighter); bounded loosely
    assert math.degrees(abs(mu - pm.bank_rad)) < 1.0
    assert math.degrees(abs(st.alpha_rad - pm.alpha_rad)) < 0.5
    assert st.thrust_n == pytest.approx(pm.thrust_n, rel=0.05)
    # with JSBSim's sideslip side force added as an external force, the banks agree closely
    f_side = _side_force_enu(a, st)
    pm_s = trim_turn(ac, r, w, h, tuple(-(f_enu + f_side)))
    assert math.degrees(abs(mu - pm_s.bank_rad)) < 0.1
    # the Euler roll is what JSBSim's trim held; the wind-axis bank is smaller (|mu| < |phi|)
    assert abs(st.euler_rad[0]) > mu


@pytest.mark.parametrize("name", JET)
def test_jsbsim_straight_level_trim(name):
    """do_trim(full) in straight and level flight: thrust = drag, C_L = W / (q S) (point-mass truth)."""
    ac, a = aircraft(name), make(name)
    r, w, h = ORBITS[name]
    v = 1.1 * w * r
    a.set_initial_state((r, 0, h), (0, v, 0), alpha_rad=5 * DEG, throttle=0.6)
    assert a.trim("full")
    st = a.state()
    # level flight: L + T sin(alpha) = W, T cos(alpha) = D
    from flighttow.atmosphere import isa

    qs = 0.5 * float(isa(st.altitude_m)[2]) * v * v * ac.area_m2
    cl = ac.lift_coefficient(st.alpha_rad)
    assert qs * cl + st.thrust_n * math.sin(st.alpha_rad) == pytest.approx(ac.mass_kg * G0, rel=5e-3)
    assert st.thrust_n * math.cos(st.alpha_rad) == pytest.approx(qs * ac.drag_coefficient(cl), rel=5e-3)
    assert abs(wind_axis_bank(np.eye(3), 0.0, 0.0)) == 0.0


@pytest.mark.parametrize("name", PROPS)
def test_stock_jsbsim_runs_the_propeller_models(name):
    """Stock JSBSim loads each propeller model from reset00 and, engines started, its governors hold the
    propellers at their governed speed (the FCS governor; JSBSim's do_trim does not trim them)."""
    import jsbsim

    fr = airframe(name)
    fdm = jsbsim.FGFDMExec(str(ROOT))
    fdm.set_debug_level(0)
    assert fdm.load_model(name), f"stock JSBSim could not load {name}"
    assert fdm.load_ic("reset00", True)
    fdm["propulsion/fuel_freeze"] = 1  # 10 kg of fuel: the preset's mass stays put, as in flighttow's flights
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    fdm["fcs/throttle-cmd-norm"] = 0.8
    for p in ("simulation/integrator/rate/rotational", "simulation/integrator/rate/translational",
              "simulation/integrator/position/rotational", "simulation/integrator/position/translational"):
        fdm[p] = 0  # the rigid body held: JSBSim's engine start leaves a one-step force transient
    for _ in range(int(20.0 / fdm.get_delta_t())):
        fdm.run()
    for i in range(len(fr.engines_y_m)):
        assert fdm[f"propulsion/engine[{i}]/propeller-rpm"] == pytest.approx(fr.prop_rpm, rel=0.01)
    assert fdm["forces/fbx-prop-lbs"] > 0


@pytest.mark.parametrize("name", JET)
def test_stock_jsbsim_loads_and_trims_our_models(name):
    """Stock JSBSim (default engine path, no flighttow code) loads each model and trims it level.

    Truth: the level trim of the point-mass model, C_L = W / (q S) and thrust = drag, from the
    preset (JSBSim's own trim is the independent solver).
    """
    import jsbsim

    ac = aircraft(name)
    fdm = jsbsim.FGFDMExec(str(ROOT))
    fdm.set_debug_level(0)
    assert fdm.load_model(name), f"stock JSBSim could not load {name}"
    assert fdm.load_ic("reset00", True)
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    fdm.do_trim(1)
    qs = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"] * 4.4482216152605
    cl = fdm["forces/fwz-aero-lbs"] * 4.4482216152605 / qs  # JSBSim stores lift positive
    thrust = fdm["propulsion/engine/thrust-lbs"] * 4.4482216152605
    alpha = fdm["aero/alpha-rad"]
    # level trim: lift + thrust's normal part = weight
    assert cl + thrust * math.sin(alpha) / qs == pytest.approx(ac.mass_kg * G0 / qs, rel=2e-3)
    assert thrust * math.cos(alpha) == pytest.approx(qs * ac.drag_coefficient(cl), rel=1e-2)


@pytest.mark.parametrize("name", NAMES)
def test_jsbsim_command_runs_our_models(name, tmp_path):
    """The ``jsbsim`` command of the jsbsim package (the JSBSim executable's Python twin) flies each model."""
    import shutil

    exe = shutil.which("JSBSim") or shutil.which("jsbsim")
    assert exe, "neither JSBSim nor jsbsim (from the jsbsim package) is on PATH"
    res = subprocess.run([exe, f"--root={ROOT}", f"--aircraft={name}", "--initfile=reset00", "--end=2"],
                         capture_output=True, text=True, cwd=tmp_path, timeout=120)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-2000:]
    assert "Could not open" not in out and "Execution beginning" in out
