"""The point-mass trim along a path in wind (flighttow.path_trim) against independent results."""

import math

import numpy as np
import pytest

from flighttow.atmosphere import isa
from flighttow.path_trim import trim_along
from flighttow.specs import aircraft
from flighttow.trim import trim_turn
from flighttow.units import G0


def circle(r, w, h, n=24, direction=1):
    """Samples of a level circle about the origin (ENU): position, velocity, acceleration."""
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    c, s = np.cos(th), np.sin(th)
    p = np.stack([r * c, r * s, np.full(n, h)], axis=1)
    v = direction * w * r * np.stack([-s, c, np.zeros(n)], axis=1)
    a = -w * w * r * np.stack([c, s, np.zeros(n)], axis=1)
    return th / w, p, v, a, th


@pytest.mark.parametrize("name, r, w, h, t_rot", [
    ("light", 229.17, 0.23267, 2868.0, (0.0, 0.0, 0.0)),
    ("light", 229.17, 0.23267, 2868.0, (-12.0, 40.0, -140.0)),   # the cable's T^(n) at the default orbit, roughly
    ("orion", 474.0, 0.2, 3000.0, (30.0, 150.0, -800.0)),
    ("fighter", 1200.0, 0.18, 1600.0, (-100.0, 500.0, -2000.0)),
])
def test_calm_circle_is_the_turn_trim(name, r, w, h, t_rot):
    """Still air, level circle: every sample equals trim_turn (Eqs. 40-46) with the same T^(n)."""
    ac = aircraft(name)
    ref = trim_turn(ac, r, w, h, t_rot)
    t, p, v, a, th = circle(r, w, h)
    # T^(n) is in the rotating frame (x out, y along v, z up); the cable pulls with -T^(n)
    ex = np.stack([np.cos(th), np.sin(th), 0 * th], axis=1)
    ey = np.stack([-np.sin(th), np.cos(th), 0 * th], axis=1)
    f = -(t_rot[0] * ex + t_rot[1] * ey + t_rot[2] * np.array([0, 0, 1.0]))
    tr = trim_along(ac, t, p, v, a, (0.0, 0.0, 0.0), f)
    assert np.allclose(-tr.bank_rad, ref.bank_rad, rtol=0, atol=1e-10)          # CCW: negative bank
    assert np.allclose(tr.alpha_rad, ref.alpha_rad, rtol=0, atol=1e-10)
    assert np.allclose(tr.thrust_n, ref.thrust_n, rtol=1e-9)
    assert np.allclose(tr.power_w, ref.power_w, rtol=1e-9)
    assert np.allclose(tr.load_factor, ref.load_factor, rtol=1e-9)
    assert np.allclose(tr.lift_coefficient, ref.lift_coefficient, rtol=1e-9)
    for k, val in ref.margins.items():
        assert tr.margins[k] == pytest.approx(val, abs=1e-9)
    assert tr.residual < 1e-9


def test_clockwise_circle_banks_positive():
    ac = aircraft("light")
    t, p, v, a, _ = circle(229.17, 0.23267, 2868.0, direction=-1)
    tr = trim_along(ac, t, p, v, a, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    assert np.all(tr.bank_rad > 0)
    assert tr.bank_rad[0] == pytest.approx(math.atan((0.23267 * 229.17) ** 2 / (G0 * 229.17)), abs=1e-12)


def test_straight_level_flight_in_wind():
    """Unaccelerated, level, into a 10 m/s headwind at 50 m/s ground speed: bank 0, lift = weight,
    thrust cos(alpha) = drag at the 60 m/s airspeed."""
    ac = aircraft("light")
    n = 5
    p = np.zeros((n, 3)) + [0, 0, 2000.0]
    v = np.tile([50.0, 0, 0], (n, 1))
    tr = trim_along(ac, np.arange(n), p, v, np.zeros((n, 3)), (-10.0, 0, 0), (0, 0, 0))
    qs = 0.5 * float(isa(2000.0)[2]) * 60.0 ** 2 * ac.area_m2
    assert np.allclose(tr.airspeed_m_s, 60.0)
    assert np.allclose(tr.bank_rad, 0.0, atol=1e-12)
    cl = tr.lift_coefficient[0]
    alpha, ft = tr.alpha_rad[0], tr.thrust_n[0]
    assert ft * math.sin(alpha) + qs * cl == pytest.approx(ac.mass_kg * G0, rel=1e-10)
    assert ft * math.cos(alpha) == pytest.approx(qs * ac.drag_coefficient(cl), rel=1e-10)
    assert tr.power_w[0] == pytest.approx(ft * 60.0, rel=1e-12)


def test_ellipse_in_wind_satisfies_newtons_law_and_reports_limits():
    """An ellipse flown at constant ground-angular rate in a sheared wind: the force residual is
    at round-off at every sample, and a tight margin makes the tightest limit fail first."""
    ac = aircraft("light")
    n, w, a_, b_ = 60, 0.2327, 260.0, 200.0
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    p = np.stack([a_ * np.cos(th), b_ * np.sin(th), 2868.0 + 10 * np.sin(th)], axis=1)
    v = w * np.stack([-a_ * np.sin(th), b_ * np.cos(th), 10 * np.cos(th)], axis=1)
    acc = -w * w * np.stack([a_ * np.cos(th), b_ * np.sin(th), 10 * np.sin(th)], axis=1)
    wind = np.tile([5.0, 0.0, 0.0], (n, 1))
    tr = trim_along(ac, th / w, p, v, acc, wind, (0.0, 0.0, -150.0))
    assert tr.residual < 1e-9
    assert tr.airspeed_m_s.max() - tr.airspeed_m_s.min() > 5.0       # the wind changes the airspeed round the path
    tight = trim_along(ac, th / w, p, v, acc, wind, (0.0, 0.0, -150.0), limit_margin=0.5)
    assert not tight.feasible and min(tight.margins.values()) < min(tr.margins.values())


def test_bad_input():
    ac = aircraft("light")
    t, p, v, a, _ = circle(229.17, 0.23267, 2868.0)
    with pytest.raises(ValueError, match="limit-margin"):
        trim_along(ac, t, p, v, a, (0, 0, 0), (0, 0, 0), limit_margin=0.9)
    with pytest.raises(ValueError, match="finite"):
        trim_along(ac, t, p, v, a, (float("nan"), 0, 0), (0, 0, 0))
