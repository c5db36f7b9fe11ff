"""The flown orbit's centre and the drogue's circle (flighttow.flight.orbit_centre) on synthetic paths.

Independent truth: circles built in closed form, a tow point circle of radius R whose centre moves
along a known path e(t) and a drogue circle of known radius r_d whose centre follows e(t - lag);
the metric must recover r_d, the centre's distance from the target |e| and the drogue's lag
|e(t - lag) - e(t)|, where the radius about the target does not.
"""

import math

import numpy as np
import pytest

from flighttow.flight.orbit_centre import drogue_circle, drogue_circle_radius_series

R_M, OMEGA, R_D_M, LAG_S = 230.0, 0.2352, 1.75, 80.0
T = np.arange(0.0, 600.0, 1.0 / 30.0)


def _drift(t):
    """A smooth centre path of ~3 m over minutes (the GPS error's scale and time scale)."""
    return np.stack([2.5 * np.sin(2 * math.pi * t / 410.0 + 0.3), 2.0 * np.cos(2 * math.pi * t / 730.0) + 0.8], axis=1)


def _gauss_markov(t, sigma, tau, seed):
    """A first-order Gauss-Markov path per axis (the GPS model of flight.sensors)."""
    rng = np.random.default_rng(seed)
    phi = math.exp(-(t[1] - t[0]) / tau)
    e = np.empty((len(t), 2))
    e[0] = sigma * rng.standard_normal(2)
    for k in range(1, len(t)):
        e[k] = phi * e[k - 1] + sigma * math.sqrt(1 - phi * phi) * rng.standard_normal(2)
    return e


def _paths(drift, r_d=R_D_M, omega=OMEGA):
    """Tow point on a circle about drift(t), drogue on a circle of r_d about drift(t - lag), lagging in phase."""
    u = np.stack([np.cos(omega * T), np.sin(omega * T)], axis=1)
    u_d = np.stack([np.cos(omega * T - 2.0), np.sin(omega * T - 2.0)], axis=1)
    e, e_lag = drift(T), drift(T - LAG_S)
    return e + R_M * u, e_lag + r_d * u_d, e, e_lag


@pytest.mark.parametrize("r_d", [1.75, 2.0, 6.0])
def test_smooth_drift_recovers_the_drogue_circle_and_the_offsets(r_d):
    tp, d, e, e_lag = _paths(_drift, r_d)
    sel = T >= 60.0
    c = drogue_circle(T, tp, d, (0.0, 0.0), sel)
    assert c["drogue_radius_m"] == pytest.approx(r_d, rel=0.005)
    assert c["towpoint_radius_m"] == pytest.approx(R_M, rel=1e-4)
    assert c["flown_centre_offset_mean_m"] == pytest.approx(np.hypot(*e[sel].T).mean(), abs=0.03)
    assert c["flown_centre_offset_max_m"] == pytest.approx(np.hypot(*e[sel].T).max(), abs=0.05)
    assert c["drogue_centre_lag_mean_m"] == pytest.approx(np.hypot(*(e_lag - e)[sel].T).mean(), abs=0.03)
    assert c["drogue_centre_offset_mean_m"] == pytest.approx(np.hypot(*e_lag[sel].T).mean(), abs=0.03)
    # the measure about the target mixes the drift into the radius (what the validation used to report)
    about_target = np.hypot(*d[sel].T).mean()
    assert c["drogue_radius_about_target_m"] == pytest.approx(about_target, rel=1e-12)
    if r_d < 2.5:
        assert abs(about_target / r_d - 1.0) > 0.10


def test_orbit_flown_faster_than_commanded_does_not_bias_the_centre():
    """The window is one revolution in azimuth, not one commanded period: a 1 % fast orbit is still centred."""
    tp, d, e, _ = _paths(lambda t: np.zeros((len(t), 2)) + (1.0, -0.5), omega=1.01 * OMEGA)
    c = drogue_circle(T, tp, d, (0.0, 0.0))
    assert c["flown_centre_offset_max_m"] == pytest.approx(math.hypot(1.0, -0.5), abs=0.01)
    assert c["drogue_radius_m"] == pytest.approx(R_D_M, rel=0.002)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_gauss_markov_drift_of_the_default_gps(seed):
    """A tow point centre with the default GPS's statistics (1.7 m, 300 s, rough at every step) and a drogue
    centre that follows it through a first-order lag (60 s, the cable's slow response): the circle within
    1 %, the flown centre's mean distance from the target within 5 cm."""
    dt = T[1] - T[0]
    e = _gauss_markov(T, 1.7, 300.0, seed)
    e_lag = np.empty_like(e)
    e_lag[0] = e[0]
    for k in range(1, len(T)):
        e_lag[k] = e_lag[k - 1] + (e[k] - e_lag[k - 1]) * dt / 60.0
    u = np.stack([np.cos(OMEGA * T), np.sin(OMEGA * T)], axis=1)
    u_d = np.stack([np.cos(OMEGA * T - 2.0), np.sin(OMEGA * T - 2.0)], axis=1)
    tp, d = e + R_M * u, e_lag + R_D_M * u_d
    sel = T >= 60.0
    c = drogue_circle(T, tp, d, (0.0, 0.0), sel)
    assert c["drogue_radius_m"] == pytest.approx(R_D_M, rel=0.01)
    assert c["flown_centre_offset_mean_m"] == pytest.approx(np.hypot(*e[sel].T).mean(), abs=0.05)
    assert c["drogue_centre_offset_mean_m"] == pytest.approx(np.hypot(*e_lag[sel].T).mean(), abs=0.05)


def test_series_and_short_record():
    tp, d, _, _ = _paths(_drift)
    rd = drogue_circle_radius_series(T, tp, d, (0.0, 0.0))
    assert rd.shape == (len(T),) and rd[T >= 60.0].mean() == pytest.approx(R_D_M, rel=0.005)
    short = T < 20.0  # under one revolution (26.7 s)
    assert drogue_circle(T[short], tp[short], d[short], (0.0, 0.0)) is None
    assert drogue_circle_radius_series(T[short], tp[short], d[short], (0.0, 0.0)) is None


def test_kick_fit_on_the_twin_difference_cancels_a_drifting_centre():
    """flight.kick on synthetic records: a drogue whose centre drifts like the GPS's error at the orbit frequency
    in the rotating frame, plus a decaying rotating mode of known sigma and w. Fitted on the drogue's position the
    drift spoils the decay rate; on the displacement from an unkicked twin (the same drift) it is recovered.
    (Independent truth: the mode's sigma, w set in closed form.)"""
    from types import SimpleNamespace

    from flighttow.flight.kick import drogue_rotating, fit_decay

    sigma, w = -0.016, 0.2317
    t = np.arange(0.0, 900.0, 0.1)
    e = 2.5 * np.stack([np.sin(2 * math.pi * t / 410.0 + 0.3), np.cos(2 * math.pi * t / 730.0)], axis=1)
    theta = OMEGA * t
    u = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    base = e + R_D_M * np.stack([np.cos(theta - 2.0), np.sin(theta - 2.0)], axis=1)
    mode = 6.0 * np.exp((sigma + 1j * w) * t) * np.exp(1j * theta)  # rotating-frame mode, seen inertially
    kicked = base + np.stack([mode.real, mode.imag], axis=1)

    def rec(d):
        z3 = np.zeros((len(t), 1))
        return SimpleNamespace(t_s=t, pos_enu_m=np.hstack([R_M * u, z3]), drogue_enu_m=np.hstack([d, z3]),
                               commanded={"centre_enu_m": [0.0, 0.0]})

    sel = t >= 200.0
    _, z_twin = drogue_rotating(rec(kicked), rec(base))
    s_twin, _, rms_twin = fit_decay(t[sel], z_twin[sel], -0.012, 0.23)
    # (one mode only: the fit's second term is free, so its first term's frequency is not compared)
    assert s_twin == pytest.approx(sigma, rel=0.01) and rms_twin < 0.01
    _, z_alone = drogue_rotating(rec(kicked))
    s_alone, _, _ = fit_decay(t[sel], z_alone[sel], -0.012, 0.23)
    assert abs(s_alone / sigma - 1.0) > 0.15
