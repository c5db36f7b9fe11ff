"""Station keeping in a closed-loop flight (simulate in wind, issue 10), on a 40-mass cable."""

import json

import pytest

from flighttow.cli import main
from flighttow.flight.record import FlightRecord


def _simulate(args, capsys):
    code = main(["simulate", *args, "--json"])
    out = capsys.readouterr()
    return code, (json.loads(out.out) if code == 0 else None), out.err


@pytest.fixture(scope="module")
def flights(tmp_path_factory):
    """The light aircraft in a 5 m/s west wind for 300 s, compensated and not."""
    base = tmp_path_factory.mktemp("sk")
    out = {}
    for label, extra in (("comp", []), ("nocomp", ["--no-compensation"])):
        import contextlib
        import io

        buf = io.StringIO()
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
            code = main(["simulate", "--aircraft", "light", "--wind-speed", "5", "--wind-from-deg", "270", "--duration", "300",
                         "--masses", "40", "--out", str(base / label), "--json", *extra])
        assert code == 0
        out[label] = (json.loads(buf.getvalue()), base / label)
    return out


def test_compensated_flight_holds_the_drogue_over_the_target(flights):
    res, _ = flights["comp"]
    d = res["drogue"]
    assert d["offset_from_target_m"] < 5.0
    assert abs(d["altitude_mean_m"] - d["target_altitude_m"]) < 5.0
    rows = res["station_keeping"]["rows"]
    for q in ("drogue_excursion_radius_m", "tension_min_n", "tension_max_n", "drogue_altitude_range_m"):
        assert rows[q]["flown"] == pytest.approx(rows[q]["predicted"], rel=0.2), q
    assert res["station_keeping"]["path"]["centre_east_m"] < -1000.0     # flown upwind of the target


def test_uncompensated_flight_leaves_the_drogue_downwind(flights):
    res, _ = flights["nocomp"]
    assert res["drogue"]["offset_from_target_m"] > 500.0       # and still drifting downwind after 300 s
    assert "station_keeping" not in res


def test_station_keeping_records(flights):
    """The record carries the target and the periodic path; the plot shows them."""
    res, folder = flights["comp"]
    rec = FlightRecord.load(folder / "flight.npz")
    sk = rec.meta["station_keeping"]
    assert sk["target_enu_m"] == [0.0, 0.0, 0.0] and len(sk["predicted_drogue_enu_m"]) >= 100
    assert any(p.endswith("station_keeping.png") for p in res["files"]["plots"])


@pytest.mark.parametrize("args, message", [
    (["--wind-speed", "58"], "wind-speed"),
    (["--wind-speed", "nan"], "wind-speed = nan"),
    (["--wind-speed", "5", "--drogue-gps-rate", "0"], "drogue-gps-rate"),
    (["--wind-speed", "5", "--keeper-gain", "2"], "keeper-gain"),
    (["--wind-speed", "5", "--kick", "10"], "kick: --kick in wind needs --no-compensation"),
])
def test_bad_wind_input_exits_2(args, message, capsys):
    code, _, err = _simulate(["--aircraft", "light", "--duration", "30", "--masses", "20", *args], capsys)
    assert code == 2
    assert message in err and "Traceback" not in err
