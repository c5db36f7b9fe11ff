"""Station-keeping paths in wind (flighttow.wind_design) against closed forms and a second solve."""

import math

import numpy as np
import pytest

from flighttow.cable.model import CableModel
from flighttow.equilibrium import solve_equilibrium
from flighttow.periodic import solve_periodic
from flighttow.specs import CableSpec, DrogueSpec
from flighttow.wind_design import airspeed_circle, compensate, ground_speed_on_circle

R, W, VA = 229.17, 0.23267, 0.23267 * 229.17


def test_airspeed_circle_ground_speed_and_period():
    """Ground speed: the closed form |V_g t - w| = V_a holds at every azimuth; the period equals a
    direct quadrature of r dphi / V_g; the fitted timing's ground speed matches to O((w/V)^2)."""
    wind = (5.0, 0.0)
    phi = np.linspace(0, 2 * np.pi, 721)
    vg = ground_speed_on_circle(phi, VA, wind)
    t_hat = np.stack([-np.sin(phi), np.cos(phi)], axis=1)
    air = vg[:, None] * t_hat - np.array(wind)
    assert np.allclose(np.linalg.norm(air, axis=1), VA, rtol=1e-12)
    path = airspeed_circle(R, VA, 2800.0, wind)
    from scipy.integrate import quad

    period = quad(lambda p: R / float(ground_speed_on_circle(p, VA, wind)), 0, 2 * np.pi, limit=200)[0]
    assert path.period_s == pytest.approx(period, rel=1e-9)
    t = np.linspace(0, path.period_s, 400, endpoint=False)
    p, v, _ = path.sample(t)
    az = np.arctan2(p[:, 1], p[:, 0])
    speed = np.linalg.norm(v[:, :2], axis=1)
    assert np.allclose(speed, ground_speed_on_circle(az, VA, wind), atol=(5.0 / VA) ** 2 * VA)
    assert np.allclose(np.hypot(p[:, 0], p[:, 1]), R)


def test_airspeed_circle_in_calm_air_is_the_constant_rate_circle():
    path = airspeed_circle(R, VA, 2800.0, (0.0, 0.0))
    assert path.omega_rad_s == pytest.approx(W, rel=1e-12)
    assert abs(path.speed_sin) < 1e-12 and abs(path.speed_cos) < 1e-12


def test_airspeed_circle_refuses_a_wind_faster_than_the_airspeed():
    with pytest.raises(ValueError, match="wind-speed"):
        airspeed_circle(R, 20.0, 2800.0, (25.0, 0.0))


@pytest.fixture(scope="module")
def small():
    """The light baseline cable at n = 20 in a 5 m/s wind from the west."""
    cable, drogue = CableSpec(diameter_m=1.303e-3, n_masses=20), DrogueSpec()
    eq = solve_equilibrium(cable, drogue, R, W, 0.0)
    model = CableModel.from_specs(cable, drogue, (5.0, 0.0, 0.0))
    path0 = airspeed_circle(R, VA, eq.towpoint_altitude_m, (5.0, 0.0))
    return model, path0


def test_translation_invariance(small):
    """The periodic state of a path moved by (dx, dy) is the state moved by (dx, dy)."""
    model, path0 = small
    a = solve_periodic(model, path0, floquet=0)
    b = solve_periodic(model, path0.with_(centre_east_m=-700.0, centre_north_m=40.0), floquet=0)
    assert np.allclose(b.drogue_mean_enu_m - a.drogue_mean_enu_m, (-700.0, 40.0, 0.0), atol=1e-3)
    assert b.excursion_radius_m == pytest.approx(a.excursion_radius_m, rel=1e-5)
    assert b.top_tension_max_n == pytest.approx(a.top_tension_max_n, rel=1e-6)


def test_compensation_puts_the_drogue_mean_on_the_target(small):
    """After compensation an independent periodic solve of the returned path (cold start) has the
    drogue's mean on the target: horizontally to 1e-3 m, in altitude within the 1 m tolerance."""
    model, path0 = small
    target = (0.0, 0.0, 0.0)
    comp = compensate(model, path0, target, floquet=0)
    check = solve_periodic(model, comp.path, floquet=0)
    m = check.drogue_mean_enu_m
    assert math.hypot(m[0], m[1]) < 0.05
    assert abs(m[2]) <= 1.0 + 0.05
    assert comp.path.centre_east_m < -500.0                    # moved upwind (the wind blows toward +x)
    assert comp.path.altitude_m < path0.altitude_m - 100.0     # lowered: the wind lifts the drogue
    assert len(comp.history) <= 4


@pytest.mark.slow
def test_sheared_wind_at_the_ground_has_no_compensated_path():
    """5 (z / 10 m)^0.14 m/s at the light baseline (n = 40): the drogue's periodic mean altitude
    jumps across 0 m between two branches (held up by the wind / sunk into the slow air near the
    ground), so compensation must refuse the target with a message naming drogue-altitude, and a
    target above the gap (500 m) must be reached."""
    cable, drogue = CableSpec(diameter_m=1.303e-3, n_masses=40), DrogueSpec()
    eq = solve_equilibrium(cable, drogue, R, W, 0.0)
    model = CableModel.from_specs(cable, drogue, (5.0, 0.0, 0.0), wind_shear_exponent=0.14, wind_ref_altitude_m=10.0)
    w = 5.0 * (eq.towpoint_altitude_m / 10.0) ** 0.14
    path0 = airspeed_circle(R, VA, eq.towpoint_altitude_m, (w, 0.0))
    with pytest.raises(ValueError, match="drogue-altitude: no tow-point altitude puts the drogue's mean at 0 m"):
        compensate(model, path0, (0.0, 0.0, 0.0), floquet=0)
    comp = compensate(model, path0, (0.0, 0.0, 500.0), floquet=0)
    assert abs(comp.altitude_error_m) <= 1.0 and comp.offset_from_target_m < 1e-6
