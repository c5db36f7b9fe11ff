"""Two models of JSBSim's own library fly a towed orbit, checked against the point-mass trim and the cable.

jsbsim:c172p (propeller) and jsbsim:A4 (jet) are identified (point mass from trims, airframe
derivatives with the rigid body held), given a tow hook and flown with the cable on the
optimiser's orbit (limit margin 5 %). Truths: the commanded orbit; the point-mass turn trim with
the cable's pull at the flown orbit (bank); the cable equilibrium at the flown orbit (tension,
drogue radius). Limits: the acceptance of issue 15 (radius 1 %, altitude 5 m, bank 1 deg, tension
3 %, drogue radius 10 %). 20 lumped masses keep the flights short; the README quotes the
default 200.
"""

from __future__ import annotations

import pytest

from flighttow.flight.mission import Mission, fly_mission


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))


@pytest.mark.slow
@pytest.mark.parametrize("name, ideal", [("jsbsim:c172p", True), ("jsbsim:A4", False)])
def test_library_model_flies_the_towed_orbit(name, ideal, tmp_path):
    """The c172p on the truth: its 0.95 m drogue circle does not hold 10 % under the default GPS's
    wandering error (+66 %, the light aircraft's case, docs/flight.md section 12); the A4 on the sensors."""
    m = Mission(aircraft=name, duration_s=600.0, masses=20, out_dir=str(tmp_path / "out"), plots=False,
                ideal_sensors=ideal)
    res = fly_mission(m, progress=False)
    d = res.as_dict()
    s, c = d["steady"], d["commanded"]
    assert d["aircraft_model"]["source"] == "jsbsim library" and d["aircraft_model"]["parameters_from"] == "identified"
    assert s["orbit_radius_m"]["flown"] == pytest.approx(c["radius_m"], rel=0.01)
    assert abs(s["altitude_m"]["flown"] - c["altitude_m"]) < 5.0
    assert abs(d["deviations"]["altitude_max_m"]) < 5.0
    assert abs(s["bank_deg"]["flown"] - s["bank_deg"]["predicted"]) < 1.0
    assert s["tow_tension_n"]["flown"] == pytest.approx(s["tow_tension_n"]["predicted"], rel=0.03)
    assert s["drogue_radius_m"]["flown"] == pytest.approx(s["drogue_radius_m"]["predicted"], rel=0.10)
    assert "identified" in d["predictions_from"]["bank_deg"]
