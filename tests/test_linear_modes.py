"""The held-trim linearisation (flighttow.flight.held_linear) against JSBSim's own nonlinear flight.

Second method: JSBSim integrates the light aircraft from its straight-and-level held trim with a
small perturbation and the controls fixed (``held_linear.free_response``); a damped sinusoid
fitted to that response must have the root the linearisation predicts:

* phugoid: u + 1 m/s, theta(t) on 5-60 s (after the short period, before the unstable spiral,
  doubling in ~18 s, has grown from the trim's 0.04 m/s of side velocity): sigma and omega_d.
  Tolerance: 5 % of sigma, 1 % of omega_d (the free flight climbs and sinks ~5 m through the
  density gradient the 8-state linearisation leaves out; its effect on omega is ~0.4 %,
  V^2 / (4 g H_rho), H_rho ~ 9 km).
* the same for the phugoid in the orbit's left turn, where it diverges (u + 0.3 m/s, 5-40 s);
* short period: q + 0.01 rad/s, alpha(t) on 0-4 s with a linear drift (the phugoid's start):
  omega_n within 5 %, zeta within 0.03 (a single damped pair fitted to a zeta ~ 0.9 transient).

And the matrix pencil of ``flighttow.flight.mode_fit`` on a synthetic sum of modes (exact roots).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import least_squares

from flighttow.flight import held_linear
from flighttow.flight.aircraft_gen import ROOT_DIR
from flighttow.flight.held_trim import held_level_trim
from flighttow.flight.jsbsim_fdm import JSBSimProbe
from flighttow.flight.orbit_plan import default_orbit
from flighttow.units import FT, G0


@pytest.fixture(scope="module")
def light_level():
    orb = default_orbit("light", 0.05)
    probe = JSBSimProbe("light", ROOT_DIR)
    tr = held_level_trim(probe, orb["altitude_m"], orb["radius_m"] * orb["omega_rad_s"], x0=(0.1, 0.0, 0.6, 0, 0, 0))
    assert tr.converged
    x0 = held_linear.trim_state(probe)
    lam = [m[0] for m in held_linear.modes(held_linear.system_matrix(probe, x0))]
    return probe, x0, lam


def _fit_pair(t, y, s0, w0, drift=False):
    """sigma, omega_d of c (+ d t) + exp(sigma t)(a cos w t + b sin w t) fitted to y(t)."""
    def res(p):
        s, w, a, b, c, d = p
        return c + d * t * drift + np.exp(s * t) * (a * np.cos(w * t) + b * np.sin(w * t)) - y

    sol = least_squares(res, [s0, w0, np.ptp(y) / 2, 0.0, float(np.mean(y)), 0.0], x_scale="jac")
    assert np.sqrt(np.mean(sol.fun**2)) < 0.01 * np.ptp(y)
    return sol.x[0], abs(sol.x[1])


def _assert_phugoid_flies_as_linearised(probe, x0, lam, *, du_m_s, duration_s):
    """JSBSim's free flight from the trim ``x0`` with u + ``du_m_s``: theta(t) after 5 s fits the
    linearisation's phugoid (the slowest complex root of ``lam``), growth within 5 %, omega_d within 1 %."""
    ph = min((l for l in lam if l.imag > 1e-6), key=abs)
    xp = dict(x0)
    xp["u"] += du_m_s / FT
    fr = held_linear.free_response(probe, xp, duration_s)
    sel = fr["t_s"] > 5.0
    s, w = _fit_pair(fr["t_s"][sel], fr["theta"][sel], ph.real, ph.imag)
    assert s == pytest.approx(ph.real, rel=0.05)
    assert w == pytest.approx(ph.imag, rel=0.01)


def test_phugoid_root_matches_free_flight(light_level):
    probe, x0, lam = light_level
    _assert_phugoid_flies_as_linearised(probe, x0, lam, du_m_s=1.0, duration_s=60.0)


def test_short_period_root_matches_free_flight(light_level):
    probe, x0, lam = light_level
    sp = max((l for l in lam if l.imag > 1e-6), key=lambda l: abs(l.real) if abs(l) > 3.0 else 0.0)
    xq = dict(x0)
    xq["q"] += 0.01
    fr = held_linear.free_response(probe, xq, 4.0, every_s=probe.dt_s)
    s, w = _fit_pair(fr["t_s"], fr["alpha"], sp.real, sp.imag, drift=True)
    wn_fit, wn = math.hypot(s, w), abs(sp)
    assert wn_fit == pytest.approx(wn, rel=0.05)
    assert -s / wn_fit == pytest.approx(-sp.real / wn, abs=0.03)


def test_linearisation_is_finite_and_at_equilibrium(light_level):
    """The trim the modes are taken about is an equilibrium: f(x0) small against the A x scale."""
    probe, x0, lam = light_level
    assert all(math.isfinite(l.real) and math.isfinite(l.imag) for l in lam) and len(lam) == 8
    f0 = held_linear.derivatives(probe, x0)
    assert np.max(np.abs(f0)) < 1e-3


def test_left_turn_phugoid_matches_free_flight():
    """In the orbit's (left) turn the light aircraft's phugoid diverges; JSBSim's free flight agrees.

    u + 0.3 m/s at the held trim of the left turn at the default orbit's rate; theta(t) on 5-40 s
    (the spiral is stable there, -0.15 1/s, the roll and Dutch roll decayed): the fitted growth
    rate within 5 %, omega_d within 1 % of the linearisation's.
    """
    orb = default_orbit("light", 0.05)
    v = orb["radius_m"] * orb["omega_rad_s"]
    probe = JSBSimProbe("light", ROOT_DIR)
    phi0 = -math.atan(v * orb["omega_rad_s"] / G0)
    tr = held_level_trim(probe, orb["altitude_m"], v, x0=(0.2, phi0, 0.8, 0, 0, 0), turn_rate_rad_s=-orb["omega_rad_s"])
    assert tr.converged and tr.lateral_rad < 0
    x0 = held_linear.trim_state(probe)
    lam = [m[0] for m in held_linear.modes(held_linear.system_matrix(probe, x0))]
    assert min((l for l in lam if l.imag > 1e-6), key=abs).real > 0  # the finding: unstable in the left turn
    _assert_phugoid_flies_as_linearised(probe, x0, lam, du_m_s=0.3, duration_s=40.0)


def test_matrix_pencil_recovers_synthetic_roots():
    """Two signals sharing a damped pair and a real root (plus offsets): the roots exactly."""
    from flighttow.flight.mode_fit import amplitudes, matrix_pencil

    dt = 0.25
    t = np.arange(200) * dt
    l1, l2 = -0.3 + 0.4j, -0.8
    y1 = 2.0 + np.real(1.5 * np.exp(l1 * t + 0.3j)) + 0.5 * np.exp(l2 * t)
    y2 = -1.0 + np.real(0.7 * np.exp(l1 * t)) - 1.2 * np.exp(l2 * t)
    lam = matrix_pencil([y1, y2], dt)
    assert len(lam) == 4
    for want in (l1, l1.conjugate(), l2, 0.0):
        assert min(abs(l - want) for l in lam) < 1e-6
    amp = amplitudes([y1], dt, [l1, l1.conjugate(), l2, 0.0])
    assert amp[0] == pytest.approx([0.75, 0.75, 0.5, 2.0], abs=1e-6)
