"""Campaign specs (flighttow.campaign.spec): refusals before anything runs, expansion, draws, keys.

The expected expansions are written out by hand (itertools' product of the lists, the ranges'
values listed), the draws' bounds come from their distributions' definitions, and each bad
spec's message must name the key the user wrote; none of it flies.
"""

import itertools
import json
from pathlib import Path

import pytest

from flighttow.campaign import load_spec, parse_spec
from flighttow.campaign.spec import run_id
from flighttow.cli import main

BAD = [
    ("[base]\naircraft = 'light'\nwind_sped = 3.0\n", "wind_sped"),
    ("[base]\naircraft = 'light'\n[grid]\nwind_speed = []\n", "wind_speed"),
    ("[base]\naircraft = 'light'\n[grid]\nwind_speed = {start = 5, stop = 1, step = 1}\n", "wind_speed"),
    ("[base]\naircraft = 'light'\n[grid]\nwind_speed = [2.0, 61.0]\n", "wind_speed"),
    ("[base]\naircraft = 'light'\n[grid]\nlimit_margin = [0.1, 0.7]\n", "limit_margin"),
    ("[base]\naircraft = 'light'\ndrogue_mass = -1.0\n", "drogue-mass"),
    ("[base]\naircraft = 'light'\nmasses = 2.5\n", "masses"),
    ("[base]\naircraft = 'light'\nstart = 'sideways'\n", "start"),
    ("[base]\naircraft = 'jet'\n", "aircraft"),
    ("[base]\naircraft = 'light'\n[random]\nn = 4\nseed = 1\ndrogue_mass = {uniform = [-9.0, -1.0]}\n", "drogue_mass"),
    ("[base]\naircraft = 'light'\n[random]\nn = 0\nseed = 1\ndrogue_mass = {uniform = [1.0, 2.0]}\n", "n"),
    ("[base]\naircraft = 'light'\n[random]\nn = 2\nseed = 1\ndrogue_mass = {gamma = [1.0, 2.0]}\n", "drogue_mass"),
    ("[base]\naircraft = 'light'\nout = 'x'\n", "out"),
    ("[base]\naircraft = 'light'\n[grdi]\nwind_speed = [1.0]\n", "grdi"),
    ("[base]\naircraft = 'light'\n[grid\nwind_speed = [1.0]\n", "malformed TOML"),
    ("[base]\nwind_speed = 3.0\n", "aircraft"),
]


@pytest.mark.parametrize("text,key", BAD)
def test_bad_spec_refused_in_one_line_before_anything_runs(tmp_path, capsys, text, key):
    spec = tmp_path / "bad.toml"
    spec.write_text(text)
    out = tmp_path / "study"
    rc = main(["campaign", str(spec), "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert key in err
    assert not out.exists()  # nothing ran, nothing was written


def test_unreadable_spec_refused(tmp_path, capsys):
    rc = main(["campaign", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "missing.toml" in err
    binary = tmp_path / "b.toml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    assert main(["campaign", str(binary)]) == 2
    assert "b.toml" in capsys.readouterr().err


def test_grid_is_the_product_in_file_order_with_inclusive_ranges():
    spec = parse_spec({
        "base": {"duration": 30, "no_cable": True},
        "grid": {"aircraft": ["orion", "light", "fighter"], "wind_speed": [2, 6.5],
                 "wind_from_deg": {"start": 0, "stop": 270, "step": 90}},
    })
    expected = [{"duration": 30.0, "no_cable": True, "aircraft": a, "wind_speed": float(w), "wind_from_deg": float(d)}
                for a, w, d in itertools.product(["orion", "light", "fighter"], [2, 6.5], [0, 90, 180, 270])]
    assert [r.params for r in spec.runs] == expected
    assert len({r.run_id for r in spec.runs}) == 24
    assert spec.varied == ("aircraft", "wind_speed", "wind_from_deg")
    lin = parse_spec({"base": {"aircraft": "light"}, "grid": {"drogue_mass": {"start": 5.0, "stop": 10.0, "num": 3}}})
    assert [r.params["drogue_mass"] for r in lin.runs] == [5.0, 7.5, 10.0]
    ints = parse_spec({"base": {"aircraft": "light"}, "grid": {"turbulence_seed": {"start": 1, "stop": 7, "step": 3}}})
    assert [r.params["turbulence_seed"] for r in ints.runs] == [1, 4, 7]


def test_draws_keep_their_bounds_and_prefix_when_n_grows():
    def draws(n, extra=None):
        rnd = {"n": n, "seed": 11, "drogue_mass": {"uniform": [5.0, 20.0]}, "turbulence_seed": {"integers": [1, 3]},
               **(extra or {})}
        spec = parse_spec({"base": {"aircraft": "light", "turbulence": True}, "grid": {"wind_speed": [3.0, 6.0]},
                           "random": rnd})
        return spec

    small, big = draws(5), draws(40)
    assert len(small.runs) == 10 and len(big.runs) == 80
    assert small.random["drogue_mass"] == big.random["drogue_mass"][:5]
    assert all(5.0 <= m <= 20.0 for m in big.random["drogue_mass"])
    assert set(big.random["turbulence_seed"]) == {1, 2, 3}  # both ends drawn (40 draws of 3 values)
    # the same draws at every grid point; adding an option leaves the others' draws alone
    assert [r.params["drogue_mass"] for r in small.runs[:5]] == [r.params["drogue_mass"] for r in small.runs[5:]]
    more = draws(5, {"drogue_cda": {"normal": [2.0, 0.1]}})
    assert more.random["drogue_mass"] == small.random["drogue_mass"]
    assert {r.run_id for r in small.runs}.isdisjoint({r.run_id for r in more.runs})


def test_run_key_is_the_resolved_options_not_their_spelling(tmp_path):
    a = tmp_path / "a.toml"
    a.write_text("[base]\naircraft = 'light'\nduration = 30\n[grid]\nwind_speed = [3]\n")
    b = tmp_path / "b.toml"
    b.write_text("[grid]\nwind_speed = [3.0]\n[base]\nduration = 30.0\naircraft = 'light'\n")
    ra, rb = load_spec(a).runs, load_spec(b).runs
    assert ra[0].run_id == rb[0].run_id
    assert ra[0].run_id == run_id(json.loads('{"duration": 30.0, "aircraft": "light", "wind_speed": 3.0}'))


def test_conflicting_combination_is_a_refused_run_not_a_bad_spec():
    spec = parse_spec({"base": {"aircraft": "light", "duration": 30}, "grid": {"start": ["orbit", "straight"],
                                                                             "wind_speed": [0.0]}})
    refused = {r.params["start"]: r.refused for r in spec.runs}
    assert refused["orbit"] is None
    assert "calm-air only" in refused["straight"]


def test_example_specs_are_valid():
    examples = sorted((Path(__file__).resolve().parents[1] / "examples").glob("campaign_*.toml"))
    assert examples
    sizes = {p.name: len(load_spec(p).runs) for p in examples}
    assert sizes["campaign_wind.toml"] == 3 * 2 * 4
    assert sizes["campaign_monte_carlo.toml"] == 2 * 8


def _row(i, status, wind, offset=None, message=None):
    return {"run_id": f"r{i:015d}", "status": status, "message": message, "params": {"aircraft": "light", "wind_speed": wind},
            "drogue_offset_m": offset, "altitude_dev_max_m": float("nan") if status != "ok" else 0.5 * i,
            "result": {"steady": {"x": float("inf")}} if status == "ok" else None}


def test_report_remakes_the_envelope_from_the_results_alone(tmp_path, capsys):
    from flighttow.campaign import ResultStore

    store = ResultStore(tmp_path / "study" / "results")
    rows = [_row(1, "ok", 3.0, 1.5), _row(2, "ok", 3.0, 4.0), _row(3, "ok", 6.0, 2.5),
            _row(4, "failed", 6.0, message="simulation stopped: stall at 12 s"), _row(5, "refused", 9.0, message="bank")]
    for r in rows:
        store.write(r)
    (store.folder / ".r9.123.tmp").write_bytes(b"half a file")  # what a crash mid-write leaves: ignored
    assert main(["campaign", "--report", str(store.folder), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert (res["runs_total"], res["ok"], res["failed"], res["refused"]) == (5, 3, 1, 1)
    groups = {g["value"]: g for g in res["groups"]["wind_speed"]}
    assert groups[3.0]["drogue_offset_m_max"] == 4.0 and groups[6.0]["drogue_offset_m_max"] == 2.5
    assert groups[3.0]["altitude_dev_max_m_max"] == 1.0 and groups[9.0]["drogue_offset_m_max"] is None
    assert {f["message"] for f in res["failures"]} == {"simulation stopped: stall at 12 s", "bank"}
    assert Path(res["files"][0]).is_file()
    stored = {r["run_id"]: r for r in store.read()}
    assert stored["r000000000000001"]["result"] == {"steady": {"x": None},  # no NaN/inf in the JSON, as simulate
                                                    "null_values": {"steady.x": "not a finite number (inf)"}}
    assert stored["r000000000000004"]["altitude_dev_max_m"] is None


def test_unwritable_out_and_missing_results_refused(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text("[base]\naircraft = 'light'\nno_cable = true\n")
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["campaign", str(spec), "--out", str(blocker / "sub")]) == 2
    assert "--out" in capsys.readouterr().err
    assert main(["campaign", "--report", str(tmp_path / "none")]) == 2
    assert "--report" in capsys.readouterr().err
