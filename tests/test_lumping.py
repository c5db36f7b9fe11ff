"""The centred lumping (issue 12): second-order convergence of the whirled cable at n = 200.

Independent checks, no number taken from the code under test:

* Richardson: at n = 200 the tension at the towpoint and the drogue radius of the centred
  lumping are within 1 % of the second-order Richardson limit from n = 800 and 1600, for the
  light baseline (paper drag law) and for the bare cable;
* two discretisations, one continuum: the paper's lumping (first order, Richardson from the same
  n) and the centred one converge to the same limits (within 0.2 %);
* the centred march (``equilibrium.march_centred_kernel``) and the centred forces of the dynamic
  model (``cable.model.cable_forces_centred``) are separate codes: the march's state is at rest in
  the dynamic model (residual < 1e-8);
* the banded Jacobian equals the column-by-column one with the centred lumping too (its drag
  couples a node to both neighbours' velocities: still within the 3-colouring).
"""

from __future__ import annotations

import numpy as np
import pytest

from flighttow.equilibrium import solve_equilibrium
from flighttow.specs import CableSpec, DrogueSpec
from flighttow.stability import linearize

CASES = {"light-baseline": DrogueSpec(10.0, 2.0), "bare-cable": DrogueSpec(0.0, 0.0)}


def _solve(drogue, n, lumping):
    return solve_equilibrium(CableSpec(diameter_m=1.27e-3, n_masses=n), drogue, 213.78, 0.246, lumping=lumping)


@pytest.mark.parametrize("name", list(CASES))
def test_centred_lumping_is_converged_at_n200(name):
    drogue = CASES[name]
    c = {n: _solve(drogue, n, "centred") for n in (200, 800, 1600)}
    p = {n: _solve(drogue, n, "paper") for n in (800, 1600)}

    def limit(e, order):
        f = 2.0**order
        return ((f * e[1600].top_tension_n - e[800].top_tension_n) / (f - 1),
                (f * e[1600].drogue_radius_m - e[800].drogue_radius_m) / (f - 1))

    t_c, r_c = limit(c, 2)
    t_p, r_p = limit(p, 1)
    assert c[200].top_tension_n == pytest.approx(t_c, rel=0.01)
    assert c[200].drogue_radius_m == pytest.approx(r_c, rel=0.01)
    # the paper's first-order limit keeps an O(1/n^2) remainder: 0.11 % on the bare tip radius
    assert t_c == pytest.approx(t_p, rel=2e-3)
    assert r_c == pytest.approx(r_p, rel=2e-3)
    assert c[200].residual < 1e-8
    assert c[200].lumping == "centred" and c[200].as_dict()["lumping"] == "centred"


def test_centred_banded_jacobian_equals_full():
    eq = solve_equilibrium(CableSpec(length_m=300.0, diameter_m=1.27e-3, n_masses=10), DrogueSpec(), 60.0, 0.6,
                           lumping="centred")
    banded = linearize(eq.model, eq.state(), 0.6, eq.towpoint_rot_m).a_matrix.toarray()
    full = linearize(eq.model, eq.state(), 0.6, eq.towpoint_rot_m, banded=False).a_matrix.toarray()
    assert np.max(np.abs(banded - full)) <= 1e-9 * np.max(np.abs(full))


def test_unknown_lumping_names_the_option():
    with pytest.raises(ValueError, match="--lumping"):
        _solve(DrogueSpec(), 10, "midpoint")
