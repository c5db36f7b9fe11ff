"""Flights on the winch (flighttow.flight.winch_load / winch_mission): short, coarse cables.

The deployment's length out against the winch's closed-form run (accelerate at a_max to the rate,
then constant), the cable's mass against the length out; a timed pickup's mass; a payload the
winch's brake cannot lift stops with the named limit and the partial record; bad input refused
in one line (exit 2).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flighttow.cli import main
from flighttow.flight.mission import Mission, fly_mission
from flighttow.flight.record import FlightRecord

pytestmark = pytest.mark.slow


def _winch_time_history(t, l0, rate, accel, start=0.0):
    """Length out of a winch started at rest at ``start`` that accelerates at ``accel`` to ``rate``."""
    tt = np.clip(np.asarray(t) - start, 0.0, None)
    ta = rate / accel
    return l0 + np.where(tt < ta, 0.5 * accel * tt**2, 0.5 * accel * ta**2 + rate * (tt - ta))


def test_deployment_length_and_mass(tmp_path):
    from flighttow.records import RecordOptions

    m = Mission(aircraft="light", duration_s=16.0, masses=40, start="straight", transition_after_s=5.0,
                deploy_from_m=50.0, winch_rate_m_s=8.0, winch_max_speed_m_s=8.0, out_dir=str(tmp_path), plots=False,
                records=RecordOptions(tlog=str(tmp_path / "f.tlog"), rrd=str(tmp_path / "f.rrd")))
    res = fly_mission(m, progress=False)
    rec = res.record
    # the winch's speed limit is the rate, so it accelerates at 1 m/s^2 to 8 m/s and stays there;
    # the discrete steps (rate raised by a dt each step, then run) lag the continuous form by a dt t_a / 2 = 0.067 m
    expected = _winch_time_history(rec.t_s, 50.0, 8.0, 1.0)
    assert np.max(np.abs(rec.winch_length_m - expected)) < 0.08
    d = res.as_dict()
    w = d["winch"]
    assert w["final_length_m"] == pytest.approx(float(expected[-1]), abs=0.08)
    assert w["breaking_tension_n"] > w["peak_tension_n"] > 0.0
    # the saved record keeps the channels
    back = FlightRecord.load(d["files"]["record"])
    assert np.allclose(back.winch_length_m, rec.winch_length_m)
    # the rate run equals the slope of the length out
    slope = np.gradient(rec.winch_length_m, rec.t_s)
    assert np.max(np.abs(slope[5:-5] - rec.winch_rate_m_s[5:-5])) < 0.1
    # the tlog's winch channels, decoded on their own, are the record's (float32 on the wire)
    from flighttow.records import mavlink

    got = {}
    for _, msg in mavlink.read_tlog(tmp_path / "f.tlog").messages("NAMED_VALUE_FLOAT"):
        name = msg.name.decode() if isinstance(msg.name, bytes) else msg.name
        got.setdefault(name.rstrip("\x00"), []).append((msg.time_boot_ms * 1e-3, msg.value))
    t_len, v_len = np.array(got["winch_len"]).T
    assert len(t_len) >= 5 * 16 - 1
    assert np.max(np.abs(v_len - np.interp(t_len, rec.t_s, rec.winch_length_m))) < 0.2
    assert {"winch_rate", "winch_pull"} <= set(got)
    assert d["records"]["rrd"]["bytes"] > 0


def _fly_keeping_load(m):
    """``fly_mission(m)`` and the tow load it flew (caught on its way into ``mission._fly``)."""
    from flighttow.flight import mission as mission_mod

    seen = {}
    orig = mission_mod._fly

    def spy(mm, setup, load, *a, **k):
        seen["load"] = load
        return orig(mm, setup, load, *a, **k)

    mission_mod._fly = spy
    try:
        res = fly_mission(m, progress=False)
    finally:
        mission_mod._fly = orig
    return res, seen["load"]


def test_reeling_cable_mass_in_flight(tmp_path):
    """The reel's cable mass is mu L + drogue + payload at the end of a pickup at a given time."""
    m = Mission(aircraft="light", duration_s=6.0, masses=40, ground=True, payload_mass_kg=20.0, payload_at_s=2.0,
                reel_in_to_m=2900.0, winch_rate_m_s=5.0, out_dir=str(tmp_path), plots=False)
    res, load = _fly_keeping_load(m)
    reel = load.reel
    mu = reel.model.cable.mass_per_length_kg_m
    assert reel.cable_mass_kg == pytest.approx(mu * reel.length_out_m + 10.0 + 20.0, rel=1e-12)
    p = res.as_dict()["payload"]
    assert p["attached_at_s"] == pytest.approx(2.0, abs=0.02) and p["mass_kg"] == 20.0
    # reeling in at the acceleration limit from rest at the attachment
    assert res.record.winch_length_m[-1] == pytest.approx(float(_winch_time_history(6.0, 3000.0, -5.0, -1.0, 2.0)), abs=0.1)


def test_payload_the_brake_cannot_lift_stops(tmp_path, capsys):
    out = tmp_path / "heavy"
    rc = main(["simulate", "--aircraft", "light", "--duration", "60", "--masses", "40", "--ground", "--payload-mass", "20",
               "--payload-at", "1", "--winch-brake-pull", "250", "--winch-capacity", "3500", "--out", str(out), "--json"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and len(err) == 1
    assert "cannot lift" in err[0] and "brake pull 250 N" in err[0], err
    part = FlightRecord.load(out / "flight_partial.npz")
    assert len(part.winch_pull_n) == len(part.t_s) > 100
    assert np.max(part.winch_pull_n) > 250.0


@pytest.mark.parametrize("argv,needle", [
    (["--start", "straight", "--deploy-from", "50", "--winch-rate", "-1"], "winch-rate"),
    (["--start", "straight", "--deploy-from", "50", "--winch-rate", "nan"], "winch-rate"),
    (["--start", "straight", "--deploy-from", "5"], "deploy-from"),
    (["--start", "straight", "--deploy-from", "50", "--winch-capacity", "2000"], "winch-capacity"),
    (["--ground", "--payload-mass", "0"], "payload-mass"),
    (["--ground", "--payload-mass", "-3"], "payload-mass"),
    (["--ground", "--payload-mass", "20", "--reel-in-to", "1"], "reel-in-to"),
    (["--drogue-altitude-steps", "0:0", "x"], "drogue-altitude-steps"),
    (["--payload-mass", "20"], "ground"),
])
def test_bad_winch_input(argv, needle, tmp_path, capsys):
    rc = main(["simulate", "--aircraft", "light", "--duration", "40", "--masses", "40", *argv, "--out", str(tmp_path), "--json"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and needle in err[0], err


def test_delivery_releases_on_the_ground(tmp_path):
    """A payload hung on a drogue held 5 m up: its weight stretches the cable (s ~ -1, 196 N more) and
    sets the drogue on the ground, where it is released; the cable's mass is then mu L + drogue again."""
    m = Mission(aircraft="light", duration_s=12.0, masses=40, ground=True, drogue_altitude_m=5.0, payload_mass_kg=20.0,
                payload_deliver=True, drogue_altitude_steps=((0.0, 5.0),), winch_capacity_m=3100.0,
                out_dir=str(tmp_path), plots=False)
    res, load = _fly_keeping_load(m)
    p = res.as_dict()["payload"]
    assert p["mode"] == "delivery" and p["attached_at_s"] == 0.0 and p["released_at_s"] is not None
    i = int(np.searchsorted(res.record.t_s, p["released_at_s"]))
    assert res.record.drogue_enu_m[i, 2] <= 1.0 + 0.5  # on the ground (1 m tolerance), sampled at 30 Hz
    reel = load.reel
    assert reel.payload_mass_kg == 0.0
    assert reel.cable_mass_kg == pytest.approx(reel.model.cable.mass_per_length_kg_m * reel.length_out_m + 10.0, rel=1e-12)


def test_altitude_hold_moves_the_length_by_the_equilibrium_gain(tmp_path):
    """A 5 m step of the drogue altitude with tau 8 s: at the end (7 tau later) the drogue is within
    0.15 m of the command and the length out has changed by 5 m / s, s = dz/dL of the equilibrium
    solved at L +- 30 m (a second method: the flown cable against the static equilibria).

    On the truth (``ideal_sensors``): the law's gain is under test. On the default sensors the
    aircraft's own altitude wanders by about a metre (baro and GPS drift, tens of seconds), which
    the hold at tau 8 s follows late: the drogue reads 4.45-5.83 m from 20 s to 60 s there."""
    m = Mission(aircraft="light", duration_s=60.0, masses=40, drogue_altitude_steps=((0.0, 0.0), (2.0, 5.0)),
                hold_tau_s=8.0, ideal_sensors=True, out_dir=str(tmp_path), plots=False)
    res = fly_mission(m, progress=False)
    d = res.as_dict()
    s = d["altitude_hold"]["sensitivity"]
    rec = res.record
    assert rec.drogue_enu_m[-1, 2] == pytest.approx(5.0, abs=0.15)  # 4.925 m flown
    assert rec.winch_length_m[-1] - 3000.0 == pytest.approx(5.0 / s, rel=0.03)  # -4.875 m flown, -4.926 m static
    assert -1.1 < s < -1.0  # stretch adds to the geometric -1
