"""``flighttow plot RECORD.npz [--out DIR]``: the figures of records from simulate, replay and a
station-keeping flight are written (valid PNGs, the files ``plot_flight`` names); bad input is
one line on stderr and exit status 2."""

from __future__ import annotations

import json

import numpy as np
import pytest

from flighttow.cli import main
from flighttow.records import mavlink
from flighttow.records.synthetic import orbit_record



def png_size(path) -> tuple[int, int]:
    """(width, height) from a PNG's IHDR chunk; asserts the signature."""
    import struct

    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return struct.unpack(">II", head[16:24])

BASE = ["ground_track.png", "altitude.png", "airspeed.png", "bank.png"]
CABLE = ["drogue.png", "tension.png", "cable_shape.png"]


def plot_json(capsys, *argv):
    rc = main(["plot", *map(str, argv), "--json"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    return json.loads(out)


def check_files(res, names):
    assert [f.rsplit("/", 1)[-1] for f in res["files"]] == names
    for f in res["files"]:
        w, h = png_size(f)
        assert w >= 500 and h >= 300


def test_plot_a_replay_record(tmp_path, capsys):
    tlog, npz = tmp_path / "orbit.tlog", tmp_path / "replay.npz"
    mavlink.write_tlog(orbit_record(duration_s=40.0, radius_m=300.0, speed_m_s=40.0), tlog, rate_hz=10.0)
    assert main(["replay", str(tlog), "--record", str(npz), "--length", "500", "--masses", "10", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    res = plot_json(capsys, npz, "--out", tmp_path / "figs")
    check_files(res, BASE + CABLE)
    assert res["aircraft"] == "replay" and res["cable"]
    # the replay started on the fitted orbit's equilibrium: that is the shape drawn against it
    assert rep["start"] == "equilibrium" and res["cable_prediction"]["kind"] == "equilibrium"
    from flighttow import plots
    from flighttow.flight.record import FlightRecord

    side = plots.cable_shape_data(FlightRecord.load(npz))["side_predicted"]
    assert side[0, 0] == pytest.approx(rep["start_equilibrium_drogue_radius_m"], rel=1e-9)


def test_plot_a_station_keeping_record_defaults_to_its_folder(tmp_path, capsys):
    rec = orbit_record(duration_s=60.0, rate_hz=10.0, drogue_radius_m=2.0)
    rec.meta["station_keeping"] = {"target_enu_m": [0.0, 0.0, 200.0], "window_from_s": 30.0,
                                   "predicted_drogue_enu_m": rec.drogue_enu_m[::20].tolist()}
    rec.meta["wind_enu_m_s"] = [5.0, 0.0, 0.0]
    rec.save(tmp_path / "flight.npz")
    res = plot_json(capsys, tmp_path / "flight.npz")
    check_files(res, BASE + CABLE + ["station_keeping.png"])
    assert res["out_dir"] == str(tmp_path)


@pytest.mark.slow
def test_plot_a_simulate_record(tmp_path, capsys):
    """A 30 s flight of the light aircraft: the record carries the equilibrium at the flown orbit,
    whose drogue radius the side view's predicted end shows."""
    from flighttow.flight.mission import Mission, fly_mission

    res = fly_mission(Mission(aircraft="light", duration_s=30.0, masses=40, out_dir=str(tmp_path / "sim"), plots=False),
                      progress=False)
    out = plot_json(capsys, res.files["record"], "--out", tmp_path / "figs")
    check_files(out, BASE + CABLE)
    assert out["cable_prediction"]["kind"] == "equilibrium"
    from flighttow import plots
    from flighttow.flight.record import FlightRecord

    d = plots.cable_shape_data(FlightRecord.load(res.files["record"]))
    assert d["side_predicted"][0, 0] == pytest.approx(res.equilibrium.drogue_radius_m, rel=1e-9)
    assert d["side_predicted"][-1, 1] == pytest.approx(res.equilibrium.towpoint_altitude_m, rel=1e-9)


def _bad(tmp_path):
    (tmp_path / "text.json").write_text('{"not": "a record"}')
    np.savez(tmp_path / "other.npz", a=np.arange(3))
    return [(tmp_path / "missing.npz", "does not exist"), (tmp_path / "text.json", "not an .npz archive"),
            (tmp_path / "other.npz", "without the record's fields"), (tmp_path, "is not a file")]


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    for path, needle in _bad(tmp_path):
        rc = main(["plot", str(path)])
        out, err = capsys.readouterr()
        assert rc == 2 and out == ""
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "RECORD" in lines[0] and needle in lines[0], lines
    orbit_record(duration_s=5.0).save(tmp_path / "ok.npz")
    (tmp_path / "file").write_text("x")
    rc = main(["plot", str(tmp_path / "ok.npz"), "--out", str(tmp_path / "file")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "out" in err[0]
