"""Ground awareness (flighttow.ground): every command that can put the drogue below ground says so.

References: synthetic altitude histories with a dip of known depth and duration; the ArduPilot
SITL log's HOME_POSITION read with pymavlink's own reader; the closed-form hanging depth
(each segment stretched by the weight below it) for ``tow --start hanging``.
"""

import json

import numpy as np
import pytest

from flighttow.ground import GROUND_TOLERANCE_M, ground_report, load_warnings

SITL = "/work/shared/data/ardupilot-sitl-quadplane-loiter.tlog"


def test_dip_below_ground_is_reported_with_its_depth_and_duration():
    t = np.linspace(0.0, 100.0, 1001)
    z = np.where((t >= 40) & (t < 50), -12.0, 5.0)  # 10 s at 12 m below the ground
    warnings, num = ground_report(t, z, 0.0)
    assert num["drogue_min_altitude_m"] == -12.0
    assert num["drogue_below_ground_s"] == pytest.approx(10.0, abs=0.11)
    assert len(warnings) == 1 and "12.0 m below" in warnings[0] and "t = 40.0 s" in warnings[0]
    # within the tolerance: no warning; the same dip under a raised ground: one
    assert ground_report(t, np.full_like(t, -0.5 * GROUND_TOLERANCE_M), 0.0)[0] == []
    assert len(ground_report(t, np.full_like(t, 100.0), 200.0)[0]) == 1


def test_slack_and_snatch_warnings():
    assert load_warnings(46.0, 45.0, 2580.0, 2000.0) and len(load_warnings(46.0, 45.0, 2580.0, 2000.0)) == 2
    assert load_warnings(46.0, 1.0, 200.0, 2000.0) == []


def test_equilibrium_below_ground_warns(capsys):
    from flighttow.cli import main

    assert main(["equilibrium", "--radius", "213.78", "--omega", "0.246", "--masses", "20",
                 "--drogue-altitude", "-50", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert any("50.0 m below the ground" in w for w in out["warnings"])


def test_tow_hanging_start_drogue_starts_at_its_altitude():
    from flighttow.cable.model import CableModel
    from flighttow.specs import CableSpec, DrogueSpec, material
    from flighttow.tow import simulate_tow

    cable, drogue = CableSpec(3000.0, 1.3e-3, 20, material("spectra")), DrogueSpec()
    res = simulate_tow(cable, drogue, 213.78, 0.246, 2.0, start="hanging", drogue_altitude_m=50.0, progress=False)
    model = CableModel.from_specs(cable, drogue)
    w_below = np.cumsum(model.mass_kg) * 9.80665
    depth = float(np.sum(cable.segment_length_m * (1.0 + w_below / cable.ea_n)))
    assert res.altitude_m == pytest.approx(50.0 + depth, abs=1e-3)
    assert res.drogue_enu_m[0, 2] == pytest.approx(50.0, abs=1e-3)
    assert res.as_dict()["warnings"] == []
    low = simulate_tow(cable, drogue, 213.78, 0.246, 2.0, start="hanging", altitude_m=2900.0, progress=False)
    assert any("below the ground" in w for w in low.as_dict()["warnings"])


@pytest.mark.slow
def test_replay_of_the_sitl_log_puts_the_ground_at_home_and_warns():
    pytest.importorskip("pymavlink")
    from pymavlink import mavutil

    from flighttow.records.log_replay import LogReplay, replay_log

    conn = mavutil.mavlink_connection(SITL)
    homes = []
    while (m := conn.recv_match(type="HOME_POSITION")) is not None:
        homes.append(m.altitude * 1e-3)
    res = replay_log(LogReplay(SITL, t_from_s=0.0, t_to_s=30.0)).summary
    assert res["ground_altitude_m"] == pytest.approx(homes[-1], abs=1e-6)
    assert res["drogue_min_altitude_m"] < homes[-1] - 1000.0
    assert any("below the ground" in w for w in res["warnings"])
    own = replay_log(LogReplay(SITL, t_from_s=0.0, t_to_s=30.0, ground_altitude_m=100.0)).summary
    assert own["ground_altitude_m"] == 100.0 and any("(--ground-altitude)" in w for w in own["warnings"])
    with pytest.raises(ValueError, match="ground-altitude"):
        LogReplay(SITL, ground_altitude_m=-3000.0)


@pytest.mark.slow
def test_simulate_below_ground_warns(tmp_path, capsys):
    from flighttow.cli import main

    assert main(["simulate", "--aircraft", "light", "--duration", "20", "--masses", "50", "--drogue-altitude", "-40",
                 "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ground"]["drogue_min_altitude_m"] < -30.0
    assert any("below the ground at 0.0 m" in w for w in out["warnings"])
