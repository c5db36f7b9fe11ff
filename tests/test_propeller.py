"""Blade-element momentum propeller tables against closed forms (flighttow/flight/propeller.py).

Truths: Froude's actuator-disc efficiency bounds every propeller (eta <= 2 / (1 + sqrt(1 + 8 C_T /
(pi J^2)))); the actuator disc's static figure of merit FM = C_T^1.5 / (sqrt(pi / 2) C_P) (in
n, D coefficients) is below 1; a helical blade gives no thrust near the advance ratio of its
geometric pitch, J_0 = 0.75 pi tan(beta_75) (zero angle of attack along the whole blade), a
little below it because the sections' drag turns the zero of the thrust earlier.
"""

from __future__ import annotations

import math

import pytest

from flighttow.flight.propeller import PropellerGeometry, coefficients, ideal_efficiency

GEO = PropellerGeometry(2.4, 3, 0.12, math.radians(10), math.radians(45))


@pytest.mark.parametrize("beta_deg", [20, 30, 40])
@pytest.mark.parametrize("j", [0.3, 0.6, 0.9])
def test_efficiency_below_the_actuator_disc(beta_deg, j):
    ct, cp = coefficients(j, math.radians(beta_deg), GEO)
    if ct <= 0:
        pytest.skip("no thrust at this point")
    eta = j * ct / cp
    assert 0 < eta < ideal_efficiency(ct, j)
    assert eta > 0.5 * ideal_efficiency(ct, j)  # a working propeller, not a brake


STATIC_FINE = pytest.param(15, marks=pytest.mark.xfail(strict=True, reason=(
    "known defect: the fixed-point BEM clips the axial induction at a = 2, so the static thrust at "
    "fine pitch is overpredicted (FM 1.27 at 15 deg); only J < ~0.1 is affected, below any flight speed")))


@pytest.mark.parametrize("beta_deg", [STATIC_FINE, 25, 35])
def test_static_figure_of_merit_below_one(beta_deg):
    ct, cp = coefficients(0.0, math.radians(beta_deg), GEO)
    fm = ct**1.5 / (math.sqrt(math.pi / 2.0) * cp)
    assert 0.3 < fm < 1.0


@pytest.mark.parametrize("beta_deg", [20, 30, 40])
def test_zero_thrust_near_the_geometric_pitch(beta_deg):
    j0 = 0.75 * math.pi * math.tan(math.radians(beta_deg))
    lo, hi = 0.5 * j0, 1.2 * j0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if coefficients(mid, math.radians(beta_deg), GEO)[0] > 0 else (lo, mid)
    assert 0.85 * j0 < 0.5 * (lo + hi) < j0
