"""The sensors (flighttow.flight.sensors) and the estimator (flighttow.flight.estimation).

Independent truths: the Gauss-Markov and white-noise statistics of the specification (sample
sigma and lag correlation exp(-T/tau)), the fixes' rate and latency, the steady turn's closed-form
acceleration, JSBSim's own wind-axis bank (``jsbsim_fdm.wind_axis_bank`` on attitudes built by
``jsbsim_fdm.body_attitude``), a kinematic circle with a known wind, and the closed-loop limits of
a short flight on the sensors.
"""

from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from flighttow.flight.estimation import Estimator, wind_axis_bank_enu
from flighttow.flight.sensors import GpsSpec, SensorSpec, SensorSuite, sensor_spec

P_NED_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # ENU <-> NED (its own inverse)


def _level_state(t, vel=(0.0, 50.0, 0.0), pos=(0.0, 0.0, 1000.0)):
    """Straight, level flight north (body x north, y east, z down) at constant velocity."""
    c = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    p = np.asarray(pos, float) + t * np.asarray(vel, float)
    return SimpleNamespace(t_s=t, pos_enu_m=p, vel_enu_m_s=np.asarray(vel, float), euler_rad=np.zeros(3),
                           rates_b_rad_s=np.zeros(3), alpha_rad=0.05, beta_rad=0.0, airspeed_m_s=50.0,
                           bank_wind_rad=0.0, thrust_n=0.0, c_enu_b=c, altitude_m=float(p[2]))


def _fly_suite(spec, n_steps, dt=1.0 / 60.0, state=_level_state):
    suite = SensorSuite(spec, dt)
    out = [suite.read(state(k * dt), np.zeros(3)) for k in range(n_steps)]
    return suite, out


def test_gps_rate_latency_and_velocity_noise():
    spec = SensorSpec(gps=GpsSpec(rate_hz=5.0, latency_s=0.2, vel_sigma_m_s=0.05))
    _, rs = _fly_suite(spec, 60 * 200)
    fixes = [(r.t_s, f) for r in rs for f in r.gps_fixes]
    assert abs(len(fixes) - 200 * 5) <= 2
    lat = np.array([t - f[0] for t, f in fixes])
    assert np.all(np.abs(lat - 0.2) <= 1.0 / 60.0 + 1e-9)
    t_fix = np.array([f[0] for _, f in fixes])
    assert np.allclose(np.diff(t_fix), 0.2, atol=1.0 / 60.0 + 1e-9)
    dv = np.array([f[2] for _, f in fixes]) - np.array([0.0, 50.0, 0.0])
    assert np.std(dv, axis=0) == pytest.approx([0.05] * 3, rel=0.1)


def test_gps_position_error_is_the_specified_gauss_markov():
    """Sample sigma (horizontal, vertical x1.5) and lag-1 correlation exp(-T/tau) of the bias."""
    spec = SensorSpec(gps=GpsSpec(pos_sigma_m=2.0, pos_tau_s=2.0, pos_white_m=0.0, vert_factor=1.5))
    _, rs = _fly_suite(spec, 60 * 1200)
    fixes = [f for r in rs for f in r.gps_fixes]
    err = np.array([np.asarray(f[1]) - _level_state(f[0]).pos_enu_m for f in fixes])
    assert np.std(err, axis=0) == pytest.approx([2.0, 2.0, 3.0], rel=0.1)
    rho = np.mean(err[1:, 0] * err[:-1, 0]) / np.var(err[:, 0])
    assert rho == pytest.approx(math.exp(-0.2 / 2.0), abs=0.03)


def test_same_seed_same_readings_other_seed_other():
    _, a = _fly_suite(sensor_spec(seed=7), 300)
    _, b = _fly_suite(sensor_spec(seed=7), 300)
    _, c = _fly_suite(sensor_spec(seed=8), 300)
    assert [r.airspeed_m_s for r in a] == [r.airspeed_m_s for r in b]
    assert [r.euler_rad for r in a] == [r.euler_rad for r in b]
    assert [r.airspeed_m_s for r in a] != [r.airspeed_m_s for r in c]


def _quiet():
    """Sensors without any error (to check the kinematics)."""
    from flighttow.flight.sensors import AhrsSpec, AirDataSpec, LoadCellSpec

    z = lambda cls: cls(**{k: 0.0 for k in cls.__dataclass_fields__ if not k.endswith("_tau_s")})  # noqa: E731
    g = replace(GpsSpec(), pos_sigma_m=0.0, pos_white_m=0.0, vel_sigma_m_s=0.0)
    return SensorSpec(gps=g, ahrs=z(AhrsSpec), air=z(AirDataSpec), load_cell=replace(z(LoadCellSpec), latency_s=0.0))


def _circle_state(v_air, omega, wind=(0.0, 0.0, 0.0), mu=-0.8, alpha=0.1, r0=(0.0, 0.0, 2000.0)):
    """A kinematic circle of the AIR velocity (speed V, rate omega, CCW) drifting with a steady wind, with
    the attitude of wind-axis bank mu and alpha (``jsbsim_fdm.body_attitude``)."""
    from flighttow.flight.jsbsim_fdm import body_attitude

    w = np.asarray(wind, float)
    rr = v_air / omega

    def state(t):
        th = omega * t
        va = v_air * np.array([-math.sin(th), math.cos(th), 0.0])
        p = np.asarray(r0) + rr * np.array([math.cos(th), math.sin(th), 0.0]) + w * t
        c_ned = body_attitude(P_NED_ENU @ va, mu, alpha, 0.0)
        return SimpleNamespace(t_s=t, pos_enu_m=p, vel_enu_m_s=va + w, euler_rad=np.zeros(3),
                               rates_b_rad_s=np.zeros(3), alpha_rad=alpha, beta_rad=0.0, airspeed_m_s=v_air,
                               bank_wind_rad=mu, thrust_n=0.0, c_enu_b=P_NED_ENU @ c_ned, altitude_m=float(p[2]))
    return state


def test_accelerometer_in_a_steady_turn():
    """Specific force = C^T (a + g z): a = -V omega e_r on the circle (closed form)."""
    v, om = 50.0, 0.2
    st = _circle_state(v, om)
    _, rs = _fly_suite(_quiet(), 120, state=st)
    t = rs[-1].t_s
    th = om * t
    a = -v * om * np.array([math.cos(th), math.sin(th), 0.0]) + np.array([0.0, 0.0, 9.80665])
    f = st(t).c_enu_b.T @ a
    assert np.allclose(rs[-1].specific_force_b_m_s2, f, atol=v * om * om * (1.0 / 60.0))


def test_wind_axis_bank_against_jsbsim_bridge():
    from flighttow.flight.jsbsim_fdm import body_attitude, wind_axis_bank

    rng = np.random.default_rng(3)
    for _ in range(50):
        v_ned = rng.normal(size=3) * [40.0, 40.0, 5.0]
        mu, al, be = rng.uniform(-1.2, 1.2), rng.uniform(-0.1, 0.3), rng.uniform(-0.1, 0.1)
        c_ned = body_attitude(v_ned, mu, al, be)
        assert wind_axis_bank_enu((P_NED_ENU @ c_ned).tolist(), al, be) == pytest.approx(mu, abs=1e-9)
        assert wind_axis_bank(c_ned, al, be) == pytest.approx(mu, abs=1e-9)


@pytest.mark.parametrize("wind", [(0.0, 0.0, 0.0), (4.0, -3.0, 0.0)])
def test_estimator_on_a_circle_recovers_velocity_and_wind(wind):
    """Fighter sensors (alpha vane) on a kinematic circle in a known wind: the filter's velocity
    error stays at the GPS/AHRS level and the orbit-averaged wind triangle finds the wind."""
    from flighttow.flight.airframes import airframe
    from flighttow.flight.autopilot import OrbitAutopilot, OrbitCommand
    from flighttow.specs import aircraft

    ac, fr = aircraft("fighter"), airframe("fighter")
    v, om = 117.0, 0.19
    st = _circle_state(v, om, wind, mu=-1.1, alpha=0.09)
    ap = OrbitAutopilot(ac, fr, OrbitCommand((0.0, 0.0), v / om, 2000.0, v, 1))
    suite = SensorSuite(sensor_spec(seed=2), 1.0 / 60.0, aoa_vane=True)
    est = Estimator(ac, fr, ap, suite, st(0.0), np.zeros(3), 0.5)
    dv, mu_err = [], []
    for k in range(60 * 70):
        s = st(k / 60.0)
        e, _, w = est.update(s, np.zeros(3), 0.5)
        dv.append(np.asarray(e.vel_enu_m_s) - s.vel_enu_m_s)
        mu_err.append(e.bank_wind_rad - s.bank_wind_rad)
    dv = np.array(dv[60 * 10:])
    assert np.sqrt(np.mean(dv**2)) < 0.15  # GPS 0.05 m/s, AHRS tilt 0.1 deg x 1.5 g x tau_v 0.5 s
    assert np.allclose(w[:2], wind[:2], atol=0.5)  # airspeed 1 % x 117 m/s and 0.2 deg vane bias average out
    assert abs(np.mean(mu_err[60 * 10:])) < math.radians(1.0)


@pytest.mark.slow
def test_flight_on_sensors_meets_the_limits_and_is_deterministic():
    """Light aircraft, default orbit with the cable, 120 s on the default sensors: radius within 1 %,
    altitude within 5 m of the command; the same seed flies the same record."""
    from flighttow.cable.numerics import cable_numerics
    from flighttow.flight.cosim import fly, steady_values
    from flighttow.flight.mission import Mission, _prepare

    def run(duration):
        m = Mission(aircraft="light", duration_s=duration, plots=False)
        with cable_numerics(m.lumping, m.integrator):
            *_, setup, load, _, _ = _prepare(m)
            assert setup.sensors is not None and not setup.sensors.ideal
            return fly(setup, load, progress=False), setup.orbit

    rec, cmd = run(120.0)
    sv = steady_values(rec, 60.0)
    assert abs(sv["orbit_radius_m"] - cmd.radius_m) < 0.01 * cmd.radius_m
    assert sv["altitude_dev_m"] < 5.0
    assert rec.meta["sensors"]["mode"] == "realistic"
    rec2, _ = run(10.0)
    n = len(rec2.t_s)
    assert np.array_equal(rec.pos_enu_m[:n], rec2.pos_enu_m)
