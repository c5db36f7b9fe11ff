"""Identification of the point-mass model from JSBSim, against truths it did not use.

Truth 1 (identification against a truth): the three built-in JSBSim models were generated from
the presets (flighttow.specs.AIRCRAFT); identified as if foreign, at their default orbit's
altitude, they must give back the presets' lift slope, C_D0, K and thrust power or thrust
(within 3 %, the acceptance), and be classified power- or thrust-limited as the presets are.
Truth 2: a TOML description's generated model, identified, gives back the description's numbers.
Bad input and refusals: one line, exit 2.
"""

from __future__ import annotations

import json
import subprocess
from dataclasses import replace

import pytest

from flighttow.flight.aircraft_gen import ROOT_DIR, model_files
from flighttow.flight.airframes import AIRFRAMES
from flighttow.flight.identify import identify, identify_cached
from flighttow.specs import AIRCRAFT

ALTITUDE_M = {"orion": 1921.2, "light": 2868.6, "fighter": 1505.6}  # default orbits (test_jsbsim_models)


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))


@pytest.mark.parametrize("name", ("orion", "light", "fighter"))
def test_builtins_identified_as_foreign_give_back_their_presets(name):
    ac = AIRCRAFT[name]
    # a propeller's thrust power varies with speed (its efficiency eta(J)): the preset's P_max holds
    # at the design orbit's airspeed (powerplant_gen's sizing point), so that is where it is measured
    fr = AIRFRAMES[name]
    v_design = fr.design_airspeed_m_s if fr.engine_kind != "turbine" else None
    ident = identify(name, ROOT_DIR, altitude_m=ALTITUDE_M[name], airspeed_m_s=v_design)
    p = {k: v.value for k, v in ident.params.items()}
    assert ident.power_limited == ac.power_limited
    assert p["mass_kg"] == pytest.approx(ac.mass_kg, rel=1e-6)
    assert p["area_m2"] == pytest.approx(ac.area_m2, rel=1e-6)
    assert p["cl_alpha_per_rad"] == pytest.approx(ac.cl_alpha, rel=0.03)
    assert p["cd0"] == pytest.approx(ac.cd0, rel=0.03)
    assert p["k_induced"] == pytest.approx(ac.k_induced, rel=0.03)
    assert abs(p["alpha0_rad"] - ac.alpha0_rad) < 0.002
    if ac.power_limited:
        assert p["power_available_w"] == pytest.approx(ac.power_max_w, rel=0.03)
    else:
        assert p["thrust_available_n"] == pytest.approx(ac.thrust_max_n, rel=0.03)
    # the linear range ends where the model's lift table leaves its line (airframes.cl_linear_end)
    assert p["cl_linear_end"] == pytest.approx(AIRFRAMES[name].cl_linear_end, abs=0.08)
    assert ident.params["cd0"].fit_residual < 1e-6


def test_cache_serves_the_second_call_and_survives_a_read_only_cache(tmp_path, monkeypatch):
    first = identify_cached("light", ROOT_DIR, altitude_m=2000.0)
    files = list((tmp_path / "cache" / "flighttow").glob("light-*-h2000.json"))
    assert len(files) == 1
    # a doctored cache entry is what the second call returns: it was read, not recomputed
    d = json.loads(files[0].read_text())
    d["identified"]["cd0"]["value"] = 0.5
    files[0].write_text(json.dumps(d))
    assert identify_cached("light", ROOT_DIR, altitude_m=2000.0).params["cd0"].value == 0.5
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    monkeypatch.setenv("XDG_CACHE_HOME", str(ro))
    again = identify_cached("light", ROOT_DIR, altitude_m=2000.0)
    assert again.params["cd0"].value == pytest.approx(first.params["cd0"].value, rel=1e-12)


@pytest.fixture
def cli(capfd):
    """Run ``flighttow`` in this process (the cache is the test's own); returns (exit status, stdout, stderr)."""
    from flighttow.cli import main

    def run(*args):
        rc = main(list(args))
        out = capfd.readouterr()
        return subprocess.CompletedProcess(args, rc, out.out, out.err)

    return run


TRIM = ("trim", "--radius", "150", "--omega", "0.3", "--length", "1000", "--diameter-mm", "0.5", "--masses", "20")


def _one_line_exit_2(res, *words):
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    for w in words:
        assert w in lines[0], lines[0]


def test_bad_aircraft_inputs_are_one_line_exit_2(tmp_path, cli):
    _one_line_exit_2(cli(*TRIM, "--aircraft", "jsbsim:c172"), "jsbsim:c172p", "close matches")
    empty = tmp_path / "nomodel"
    empty.mkdir()
    _one_line_exit_2(cli(*TRIM, "--aircraft", str(empty)), "nomodel.xml")
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "junk.xml").write_text("<notjsbsim/>")
    _one_line_exit_2(cli(*TRIM, "--aircraft", str(tmp_path / "junk")), "not a JSBSim model")
    toml = tmp_path / "tug.toml"
    toml.write_text('name = "tug"\nmass_kg = 1500\nspan_m = 11\narea_m2 = 16\npower_max_w = 150000\n')
    _one_line_exit_2(cli(*TRIM, "--aircraft", str(toml)), "missing field 'cd0'")
    toml.write_text('name = "tug"\nmass_kg = -1\nspan_m = 11\narea_m2 = 16\ncd0 = 0.02\npower_max_w = 150000\n')
    _one_line_exit_2(cli(*TRIM, "--aircraft", str(toml)), "mass_kg", "valid range")


def test_refusals_say_why(tmp_path, cli):
    """A glider (no engine) and a model without the thrust to trim level: one line each, exit 2."""
    _one_line_exit_2(cli(*TRIM, "--aircraft", "jsbsim:sgs233"), "no engine")
    weak_ac = replace(AIRCRAFT["light"], name="weak", power_max_w=2000.0)
    for path, text in model_files("weak", tmp_path / "aircraft", weak_ac, replace(AIRFRAMES["light"], name="weak")).items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    _one_line_exit_2(cli(*TRIM, "--aircraft", str(tmp_path / "aircraft" / "weak")), "does not trim")


def test_description_model_identifies_back_to_the_description(tmp_path, cli):
    """TOML -> generated JSBSim model -> identification: the description's numbers come back."""
    from flighttow.flight.aircraft_source import resolve_aircraft

    toml = tmp_path / "tug.toml"
    toml.write_text('name = "tug"\nclass = "light"\nmass_kg = 1500\nspan_m = 11\narea_m2 = 16\ncd0 = 0.022\n'
                    'power_max_w = 150000\noswald_e = 0.8\n')
    res = cli(*TRIM, "--aircraft", str(toml), "--json")
    assert res.returncode == 0, res.stderr
    assert res.stdout.lstrip().startswith("{"), res.stdout[:300]
    assert json.loads(res.stdout)["aircraft_model"]["source"] == "description"
    model = resolve_aircraft(str(toml), 2000.0)
    assert model.source == "description" and model.identification is None
    ident = identify("tug", model.root, model.aircraft_dir, altitude_m=2000.0)
    p = {k: v.value for k, v in ident.params.items()}
    assert p["mass_kg"] == pytest.approx(1500.0, rel=1e-6)
    assert p["cd0"] == pytest.approx(0.022, rel=0.03)
    assert p["k_induced"] == pytest.approx(model.spec.k_induced, rel=0.03)
    assert p["power_available_w"] == pytest.approx(150000.0, rel=0.03)


def test_library_model_trim_json_is_clean_and_reports_its_fits(tmp_path):
    """jsbsim:c172p through the real command: JSBSim's trim chatter stays off stdout; fits reported."""
    import os
    import sys

    env = dict(os.environ, XDG_CACHE_HOME=str(tmp_path / "cache"), PYTHONPATH=str(ROOT_DIR))
    res = subprocess.run([sys.executable, "-m", "flighttow.cli", *TRIM, "--aircraft", "jsbsim:c172p", "--json"],
                         capture_output=True, text=True, env=env, timeout=300)
    assert res.returncode == 0, res.stderr
    d = json.loads(res.stdout)
    m = d["aircraft_model"]
    assert m["source"] == "jsbsim library" and m["parameters_from"] == "identified"
    for key in ("cl_alpha_per_rad", "cd0", "k_induced", "cl_max_usable", "mass_kg"):
        assert set(m["identified"][key]) >= {"value", "fit_residual"}
    # the mass and area are JSBSim's own (read here straight from stock JSBSim)
    import jsbsim

    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    fdm.load_model("c172p")
    fdm.run_ic()
    assert m["identified"]["mass_kg"]["value"] == pytest.approx(fdm["inertia/weight-lbs"] * 0.45359237, rel=1e-3)
    assert m["identified"]["area_m2"]["value"] == pytest.approx(fdm["metrics/Sw-sqft"] * 0.09290304, rel=1e-9)
