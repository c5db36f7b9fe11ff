"""Run settings in the tlog (flighttow.records.settings) and the replay of a simulated flight.

Independent reference: the flight's own record (flight.npz, written by the JSBSim co-simulation)
against the replay of its tlog, which only sees the towpoint track and the settings text.
"""

import numpy as np
import pytest

pytest.importorskip("pymavlink")

from flighttow.records.settings import cable_option_values, decode_text, encode_texts  # noqa: E402


def test_settings_text_round_trip_is_exact():
    settings = {"length_m": 3000.0, "diameter_m": 0.0013031230117431712, "masses": 20, "material": "spectra",
                "drogue_mass_kg": 1e-3, "integrator": "rk4"}
    back = dict(decode_text(t.encode()) for t in encode_texts(settings))
    assert back == settings
    assert all(len(t) <= 50 for t in encode_texts(settings))
    assert decode_text(b"EKF2 IMU1 switching to compass 1") is None


def test_given_options_win_over_the_log_and_the_baseline():
    from types import SimpleNamespace

    args = SimpleNamespace(length=None, diameter_mm=2.0, masses=None, material=None, drogue_mass=None, drogue_cda=None)
    values, used = cable_option_values(args, {"diameter_m": 0.0013, "masses": 20})
    assert values["diameter_mm"] == 2.0 and values["masses"] == 20 and values["length"] == 3000.0
    assert used == ["masses"]


@pytest.mark.slow
def test_simulate_tlog_then_replay_reproduces_the_flight(tmp_path):
    """Acceptance: tension within 3 %, drogue path within 2 % of its radius, no cable options."""
    from flighttow.cli import main
    from flighttow.flight.record import FlightRecord
    from flighttow.records import mavlink

    tlog, out = tmp_path / "a.tlog", tmp_path / "sim"
    assert main(["simulate", "--aircraft", "light", "--duration", "40", "--masses", "50", "--tlog", str(tlog),
                 "--out", str(out), "--json"]) == 0
    flown = FlightRecord.load(out / "flight.npz")
    d_mm = flown.meta["settings"]["diameter_m"] * 1e3
    assert abs(d_mm - 1.0) > 0.1  # the design chose a cable the baseline would get wrong
    assert mavlink.read_track(tlog).settings == flown.meta["settings"]
    assert main(["replay", str(tlog), "--record", str(tmp_path / "r.npz"), "--json"]) == 0
    rep = FlightRecord.load(tmp_path / "r.npz")
    t = rep.t_s + (rep.meta["start_unix_s"] - flown.meta["start_unix_s"])  # on the flight's clock
    sel = (flown.t_s >= t[0]) & (flown.t_s <= t[-1]) & (flown.t_s > 5.0)
    tension_rep = np.interp(flown.t_s[sel], t, np.linalg.norm(rep.tow_force_enu_n, axis=1))
    tension = np.linalg.norm(flown.tow_force_enu_n[sel], axis=1)
    assert np.max(np.abs(tension_rep / tension - 1)) < 0.03
    # the replay's frame is centred on the fitted orbit: map its drogue into the flight's frame
    from flighttow.geodesy import LocalFrame

    geo = LocalFrame(rep.lat0_deg, rep.lon0_deg, rep.h0_m).to_geodetic(rep.drogue_enu_m)
    drogue_in_flight = LocalFrame(flown.lat0_deg, flown.lon0_deg, flown.h0_m).to_enu(*geo)
    drogue_rep = np.stack([np.interp(flown.t_s[sel], t, drogue_in_flight[:, k]) for k in range(3)], axis=1)
    radius = np.mean(np.hypot(flown.drogue_enu_m[sel, 0], flown.drogue_enu_m[sel, 1]))
    assert np.max(np.linalg.norm(drogue_rep - flown.drogue_enu_m[sel], axis=1)) < 0.02 * radius
