"""The path design in wind (flighttow.wind_optimum), on a small cable for speed."""

import numpy as np
import pytest

from flighttow.path_trim import trim_along
from flighttow.specs import CableSpec, DrogueSpec, aircraft
from flighttow.wind_optimum import optimize_in_wind


@pytest.fixture(scope="module")
def design():
    return optimize_in_wind(aircraft("orion"), CableSpec(n_masses=20), DrogueSpec(), (5.0, 0.0, 0.0), freedom="ellipse",
                            design_masses=20, max_evaluations=20, limit_margin=0.05)


def test_design_meets_its_limits_on_an_independent_retrim(design):
    """Re-trim the returned path with the returned periodic pull: every limit (5 % margin) holds
    at every phase, the drogue mean is on the target, the tension stays below the breaking load."""
    assert design.feasible, design.reason
    st, path = design.state, design.path
    t = st.t_s[:-1]
    p, v, a = path.sample(t)
    top = st.nodes_enu_m[:-1, -1] - st.towpoint_enu_m[:-1]
    f = st.tensions_n[:-1, -1, None] * top / np.linalg.norm(top, axis=1)[:, None]
    tr = trim_along(aircraft("orion"), t, p, v, a, (5.0, 0.0, 0.0), f, limit_margin=0.05)
    assert min(tr.margins.values()) > -2e-3
    d = design.as_dict()["drogue"]
    assert d["offset_from_target_m"] < 0.05 and abs(d["altitude_mean_m"]) <= 1.05
    assert st.max_segment_tension_n < 0.95 * design.breaking_tension_n


def test_more_freedom_never_ends_worse(design):
    j = [s.j_m for s in design.stages]
    assert [s.freedom for s in design.stages] == ["circle", "ellipse"]
    assert all(s.feasible for s in design.stages)
    assert j[1] <= j[0] + 1e-9


def test_json_contract(design):
    d = design.as_dict()
    for key in ("feasible", "reason", "path", "drogue", "tension_min_n", "tension_max_n", "breaking_tension_n",
                "active_constraints", "floquet"):
        assert key in d
    assert {"max_multiplier_abs", "stable"} <= set(d["floquet"])
    assert {"offset_from_target_m", "altitude_mean_m", "altitude_range_m", "excursion_radius_m", "drift_m_s"} <= set(d["drogue"])


def test_wind_faster_than_the_airspeed_is_infeasible():
    d = optimize_in_wind(aircraft("light"), CableSpec(n_masses=20), DrogueSpec(), (60.0, 0.0, 0.0), design_masses=20)
    assert not d.feasible and "not slower than the airspeed" in d.reason


def test_non_finite_wind_is_refused():
    with pytest.raises(ValueError, match="wind"):
        optimize_in_wind(aircraft("light"), CableSpec(n_masses=20), DrogueSpec(), (float("nan"), 0.0, 0.0))
