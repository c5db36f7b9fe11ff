"""The orbit autopilot without JSBSim: feed-forward against closed forms and the point-mass
trim, pole placement against the eigenvalues of the one-axis models, and the guidance law
flying a point mass (ideal bank tracking) onto the circle.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from flighttow.atmosphere import isa
from flighttow.flight.airframes import airframe, inertia_kg_m2
from flighttow.flight.autopilot import TARGETS, OrbitAutopilot, OrbitCommand, bank_feedforward, design_gains
from flighttow.specs import aircraft
from flighttow.trim import trim_turn
from flighttow.units import G0

ORBITS = {"orion": (501.71, 0.2120, 1921.2), "light": (229.17, 0.2327, 2868.6), "fighter": (608.07, 0.1926, 1505.6)}
NAMES = tuple(ORBITS)


def _cmd(name, direction=1):
    r, w, h = ORBITS[name]
    return OrbitCommand((0.0, 0.0), r, h, w * r, direction)


def _on_circle_state(ac, cmd, angle=0.3, mu=None, e_r=0.0, rdot=0.0):
    """A point-mass-consistent state on (or off) the circle, flying tangentially."""
    r = cmd.radius_m + e_r
    v = cmd.airspeed_m_s
    ux, uy = math.cos(angle), math.sin(angle)
    tx, ty = -uy * cmd.direction, ux * cmd.direction
    tt = trim_turn(ac, cmd.radius_m, cmd.omega_rad_s, cmd.altitude_m)
    mu = -cmd.direction * tt.bank_rad if mu is None else mu
    return SimpleNamespace(
        pos_enu_m=np.array([r * ux, r * uy, cmd.altitude_m]),
        vel_enu_m_s=np.array([v * tx + rdot * ux, v * ty + rdot * uy, 0.0]),
        euler_rad=np.array([mu, 0.0, 0.0]),
        rates_b_rad_s=np.zeros(3),
        alpha_rad=tt.alpha_rad,
        beta_rad=0.0,
        airspeed_m_s=math.hypot(v, rdot),
        bank_wind_rad=mu,
        thrust_n=tt.thrust_n,
        altitude_m=cmd.altitude_m,
    )


@pytest.mark.parametrize("name", NAMES)
def test_bank_feedforward_is_coordinated_turn_and_eq43(name):
    ac = aircraft(name)
    r, w, h = ORBITS[name]
    v = w * r
    assert bank_feedforward(ac, v, r) == pytest.approx(math.atan(v * v / (G0 * r)), abs=1e-12)
    # with a force on the aircraft: inward 800 N, down 1500 N -> trim_turn with T^(n) = -F
    f_in, f_up = 800.0, -1500.0
    tt = trim_turn(ac, r, w, h, (f_in, 0.0, -f_up))  # rotating x is outward: force -f_in -> T_x1 = +f_in
    assert bank_feedforward(ac, v, r, force_in_n=f_in, force_up_n=f_up) == pytest.approx(tt.bank_rad, abs=1e-12)


def _torque_aileron(ac, fr, tt, cmd):
    """Aileron (normalised) that balances the propellers' torque at the trim's thrust (0 for a jet)."""
    if getattr(fr, "engine_kind", "turbine") == "turbine":
        return 0.0
    from dataclasses import replace as _replace

    from flighttow.atmosphere import isa
    from flighttow.flight.powerplant_gen import design_point

    v = cmd.airspeed_m_s
    dp = design_point(_replace(ac, power_max_w=tt.thrust_n * v),
                      _replace(fr, design_altitude_m=cmd.altitude_m, design_airspeed_m_s=v))
    torque = -fr.prop_sense * dp["shaft_power_w"] * len(fr.engines_y_m) / (2 * math.pi * fr.prop_rpm / 60.0)
    qsb = 0.5 * float(isa(cmd.altitude_m)[2]) * v * v * ac.area_m2 * ac.span_m
    return -torque / (qsb * fr.cl_da * fr.aileron_max_rad)


@pytest.mark.parametrize("direction", [1, -1])
@pytest.mark.parametrize("name", NAMES)
def test_on_the_circle_commands_the_trim(name, direction):
    """On the circle at the trim: bank command = coordinated bank (left turn negative), alpha command = trim alpha."""
    ac = aircraft(name)
    cmd = _cmd(name, direction)
    ap = OrbitAutopilot(ac, airframe(name), cmd)
    st = _on_circle_state(ac, cmd)
    u = ap.update(st, 1 / 120)
    tt = trim_turn(ac, cmd.radius_m, cmd.omega_rad_s, cmd.altitude_m)
    assert u.bank_cmd_rad == pytest.approx(-direction * tt.bank_rad, abs=1e-9)
    assert u.alpha_cmd_rad == pytest.approx(tt.alpha_rad, abs=1e-6)
    assert u.thrust_cmd_n == pytest.approx(tt.thrust_n, rel=1e-6)
    # roll is on target: no aileron beyond the p-damping of the steady-turn rate residual, and the
    # propellers' torque reaction -sense P_shaft / Omega (P_shaft from the blade-element model at
    # the trim's thrust, orbit V and h: a second route to the torque) balanced by C_l,da da q S b
    assert abs(u.aileron - _torque_aileron(ac, airframe(name), tt, cmd)) < 0.05
    assert 0.0 <= u.throttle <= 1.0


@pytest.mark.parametrize("name", NAMES)
def test_radial_error_changes_bank_the_right_way_and_is_limited(name):
    ac = aircraft(name)
    cmd = _cmd(name)
    u0 = OrbitAutopilot(ac, airframe(name), cmd).update(_on_circle_state(ac, cmd), 0.01)
    u_out = OrbitAutopilot(ac, airframe(name), cmd).update(_on_circle_state(ac, cmd, e_r=+20.0), 0.01)
    u_in = OrbitAutopilot(ac, airframe(name), cmd).update(_on_circle_state(ac, cmd, e_r=-20.0), 0.01)
    assert abs(u_out.bank_cmd_rad) > abs(u0.bank_cmd_rad) > abs(u_in.bank_cmd_rad)
    ap = OrbitAutopilot(ac, airframe(name), cmd)
    u_far = ap.update(_on_circle_state(ac, cmd, e_r=+2000.0), 0.01)
    assert abs(u_far.bank_cmd_rad) == pytest.approx(ap.bank_limit_rad)
    assert ap.bank_limit_rad >= ac.bank_max_rad


@pytest.mark.parametrize("name", NAMES)
def test_pole_placement(name):
    """Closed-loop eigenvalues of the one-axis models equal the design targets."""
    ac, fr = aircraft(name), airframe(name)
    cmd = _cmd(name)
    tg = TARGETS[name]
    g = design_gains(ac, fr, cmd, tg)
    v = cmd.airspeed_m_s
    qbar = 0.5 * float(isa(cmd.altitude_m)[2]) * v * v
    s, b, c, m = ac.area_m2, ac.span_m, ac.mean_chord_m, ac.mass_kg
    ixx, iyy, izz = inertia_kg_m2(m, b, fr)

    def wz(eigs):
        """Natural frequency sqrt(l1 l2) and damping -(l1 + l2) / (2 w) of a 2x2 system."""
        w = math.sqrt(float(np.real(eigs[0] * eigs[1])))
        return w, -float(np.real(eigs[0] + eigs[1])) / (2 * w)

    # pitch: x = (alpha, q), de = k_a alpha + k_q q (positive de = nose down)
    z_a = qbar * s * ac.cl_alpha / (m * v)
    m_a = qbar * s * c * (-fr.static_margin * ac.cl_alpha) / iyy
    m_q = qbar * s * c * fr.cm_q * c / (2 * v) / iyy
    m_de = qbar * s * c * fr.cm_de * fr.elevator_max_rad / iyy
    a = np.array([[-z_a, 1.0], [m_a + m_de * g.k_a, m_q + m_de * g.k_q]])
    w, z = wz(np.linalg.eigvals(a))
    assert w == pytest.approx(tg.pitch_w, rel=1e-9) and z == pytest.approx(0.8, rel=1e-9)
    # roll: x = (mu, p), da = -k_mu mu - k_p p (regulating mu to 0)
    l_da = qbar * s * b * fr.cl_da * fr.aileron_max_rad / ixx
    l_p = qbar * s * b * fr.cl_p * b / (2 * v) / ixx
    a = np.array([[0.0, 1.0], [-l_da * g.k_mu, l_p - l_da * g.k_p]])
    w, z = wz(np.linalg.eigvals(a))
    assert w == pytest.approx(tg.roll_w, rel=1e-9)
    if g.k_p > 0:
        assert z == pytest.approx(0.8, rel=1e-9)
    else:  # open-loop roll damping already above the target: more damped, never less
        assert z > 0.8
    # yaw: x = (beta, r), dr = -k_b beta + k_rr r
    y_b = qbar * s * fr.cy_beta / (m * v)
    n_b = qbar * s * b * fr.cn_beta / izz
    n_r = qbar * s * b * fr.cn_r * b / (2 * v) / izz
    n_dr = qbar * s * b * fr.cn_dr * fr.rudder_max_rad / izz
    a = np.array([[y_b, -1.0], [n_b - n_dr * g.k_b, n_r + n_dr * g.k_rr]])
    w, z = wz(np.linalg.eigvals(a))
    assert w == pytest.approx(tg.yaw_w, rel=1e-9) and z == pytest.approx(0.7, rel=1e-9)
    # radial guidance: e'' = -(omega^2 + k_r) e - k_rd e'
    assert math.sqrt(cmd.omega_rad_s**2 + g.k_r) == pytest.approx(tg.radial_w, rel=1e-9)


@pytest.mark.parametrize("name", NAMES)
def test_guidance_flies_a_point_mass_onto_the_circle(name):
    """Point mass at constant speed, bank following the command with a 0.3 s lag: an orbit
    started 10 % outside with a heading error converges to the commanded radius."""
    ac, fr = aircraft(name), airframe(name)
    cmd = _cmd(name)
    ap = OrbitAutopilot(ac, fr, cmd)
    v = cmd.airspeed_m_s
    r0 = 1.1 * cmd.radius_m
    pos = np.array([r0, 0.0])
    chi = math.radians(95.0)  # track from east, counter-clockwise; tangent would be 90 deg
    mu = -bank_feedforward(ac, v, cmd.radius_m)
    dt = 0.02
    tt = trim_turn(ac, cmd.radius_m, cmd.omega_rad_s, cmd.altitude_m)
    rs = []
    for k in range(int(3 * 2 * math.pi / cmd.omega_rad_s / dt)):
        vel = v * np.array([math.cos(chi), math.sin(chi)])
        st = SimpleNamespace(pos_enu_m=np.array([pos[0], pos[1], cmd.altitude_m]),
                             vel_enu_m_s=np.array([vel[0], vel[1], 0.0]), euler_rad=np.array([mu, 0.0, 0.0]),
                             rates_b_rad_s=np.zeros(3), alpha_rad=tt.alpha_rad, beta_rad=0.0, airspeed_m_s=v,
                             bank_wind_rad=mu, thrust_n=tt.thrust_n, altitude_m=cmd.altitude_m)
        u = ap.update(st, dt)
        mu += (u.bank_cmd_rad - mu) * dt / 0.3
        chi += -G0 * math.tan(mu) / v * dt  # left bank (mu < 0) turns counter-clockwise
        pos = pos + vel * dt
        rs.append(math.hypot(*pos))
    rs = np.array(rs)
    last = rs[-int(2 * math.pi / cmd.omega_rad_s / dt):]
    assert np.max(np.abs(last - cmd.radius_m)) < 0.005 * cmd.radius_m


@pytest.mark.parametrize("angle", [0.0, 1.0, 2.5, 4.0])
def test_wind_bank_feedforward_uses_ground_speed_and_drift_angle(angle):
    """On the ground circle in a steady wind, holding the airspeed: tan mu = V_g^2 / (g R cos delta)
    (V_g the ground speed, delta the drift angle between air and ground velocity); a zero wind
    gives the calm-air commands bit for bit."""
    ac = aircraft("light")
    cmd = _cmd("light")
    ap = OrbitAutopilot(ac, airframe("light"), cmd)
    st = _on_circle_state(ac, cmd, angle=angle)
    calm = ap.update(st, 1 / 60, (0.0, 0.0, 0.0))
    ap2 = OrbitAutopilot(ac, airframe("light"), cmd)
    assert ap2.update(st, 1 / 60, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)) == calm
    wind = np.array([4.0, -3.0, 0.0])
    t = st.vel_enu_m_s / np.linalg.norm(st.vel_enu_m_s)
    va = cmd.airspeed_m_s
    tw = float(t @ wind)
    vg = tw + math.sqrt(tw * tw - wind @ wind + va * va)  # |vg t - w| = V_a
    st.vel_enu_m_s = vg * t
    v_air = st.vel_enu_m_s - wind
    cos_d = float(v_air @ st.vel_enu_m_s) / (va * vg)
    ap3 = OrbitAutopilot(ac, airframe("light"), cmd)
    u = ap3.update(st, 1 / 60, (0.0, 0.0, 0.0), tuple(wind))
    assert abs(u.bank_cmd_rad) == pytest.approx(math.atan(vg * vg / (G0 * cmd.radius_m * cos_d)), abs=1e-9)
    assert u.bank_cmd_rad < 0  # counter-clockwise = left turn


def test_power_limited_deficit_is_taken_from_airspeed_within_the_band_first():
    """Throttle saturated by a tangential drag the engine cannot pay for. In turbulence (the
    band opened by a vertical-gust rms of ``speed_band_m_s``) the altitude hold keeps its climb
    command while the filtered airspeed error is inside the band (the speed absorbs the deficit,
    no height traded); beyond the band the speed priority trades height (energy limited, lower
    alpha command). In calm air (no gusts, band closed) the same deficit is energy limited at
    once: the speed priority of the calm law. The speed integrator never winds down while the
    throttle is saturated below the commanded speed."""
    ac, fr = aircraft("light"), airframe("light")
    cmd = _cmd("light")
    band = TARGETS["light"].speed_band_m_s
    tt = trim_turn(ac, cmd.radius_m, cmd.omega_rad_s, cmd.altitude_m)

    def fly_static(dv, gust_rms):
        ap = OrbitAutopilot(ac, fr, cmd)
        st = _on_circle_state(ac, cmd)
        st.airspeed_m_s = cmd.airspeed_m_s - dv
        st.vel_enu_m_s = st.vel_enu_m_s * (st.airspeed_m_s / cmd.airspeed_m_s)
        # 900 N of drag against a ~200-500 N power reserve (trim alpha held, drag at the lower q)
        drag = -900.0 * st.vel_enu_m_s / np.linalg.norm(st.vel_enu_m_s)
        for _ in range(600):  # 10 s: the airspeed-error filter settles
            ap._gust_var = gust_rms**2  # the gust rms filter's state in that turbulence
            u = ap.update(st, 1 / 60, tuple(drag))
            assert u.throttle == 1.0 and ap._i_v >= 0.0
        return ap, u

    ap_in, u_in = fly_static(0.5 * band, band)
    assert ap_in.speed_band_m_s == pytest.approx(band)
    assert not ap_in.energy_limited  # height kept: the deficit goes into airspeed
    assert abs(u_in.alpha_cmd_rad - tt.alpha_rad) < math.radians(1.5)  # the level turn's normal force
    ap_out, u_out = fly_static(band + 2.0, band)
    assert ap_out.energy_limited  # speed first beyond the band: the aircraft gives up height
    assert u_out.alpha_cmd_rad < u_in.alpha_cmd_rad - math.radians(0.1)
    ap_calm, u_calm = fly_static(0.5 * band, 0.0)
    assert ap_calm.speed_band_m_s == 0.0 and ap_calm.energy_limited  # calm air: speed priority
    assert u_calm.alpha_cmd_rad < u_in.alpha_cmd_rad
