"""Issue 6 acceptance, the round trip through a tlog with the closed-loop flight:
``simulate --tlog a.tlog`` (JSBSim + cable, the default sensors), then ``replay a.tlog`` (default
``--start auto``: the equilibrium, since the log starts on an orbit) with the log's cable and start
(its settings) reproduces the simulated drogue path within 2 % of the drogue radius and the tow
tension within 3 % over the steady part (simulate's own steady window: the last whole orbits
after two orbits).

What the replay has to get right for this: the towpoint from the logged CG position and
attitude plus the lever arm the log carries (``tow_arm_*`` channels: 0.5 m below and behind the
CG for the light aircraft, which moves the drogue by ~0.4 m in altitude if ignored), and a start
on the same equilibrium simulate starts from (the log's settings: centre, radius, omega, drogue
altitude), as a flight on the GPS flies an orbit whose centre drifts off the commanded one.
The tlog quantises positions to 1e-7 deg (1 cm) and 1 mm at 10 Hz; the replay's towpoint is a
spline through those samples.

Measured (n = 50, 200 s, light default orbit on the default sensors, drogue radius 1.75 m): drogue
path within 0.015 m (0.9 %) after 65 s (the ideal-sensor flight: 0.013 m, 0.7 %).
"""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

from flighttow.cli import main
from flighttow.flight.record import FlightRecord
from flighttow.geodesy import LocalFrame

# about 6-10 s on 2 shared cores (JSBSim flight 200 s at n = 50, then the replay): not marked slow


@pytest.fixture(scope="module")
def round_trip(tmp_path_factory):
    """(simulate JSON, simulated record, replay JSON, replayed record)."""
    d = tmp_path_factory.mktemp("roundtrip")

    def call(*argv):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            rc = main([*map(str, argv), "--json"])
        assert rc == 0
        return json.loads(buf.getvalue())

    # on the default sensors: the orbit flown is centred off the commanded centre by the GPS's error
    sim = call("simulate", "--aircraft", "light", "--duration", "200", "--masses", "50",
               "--tlog", d / "a.tlog", "--out", d / "sim")
    # no --start: the default (auto) starts on the equilibrium because the log starts on an orbit; no
    # cable options: the log's cable and the equilibrium the flight started from (its settings). With
    # the cable given on the command line the start is the equilibrium of the circle fitted to the
    # whole track instead, whose centre the GPS's drift puts ~1.3 m from the flight's start: the
    # drogue paths then differ by 1.7 m at the start, 0.3 m at 65 s and 0.05 m at 180 s (the cable's
    # slowest mode, ~60 s), the 0.32 m (17 %) the previous sensor round trip saw.
    rep = call("replay", d / "a.tlog", "--record", d / "replay.npz")
    return sim, FlightRecord.load(d / "sim" / "flight.npz"), rep, FlightRecord.load(d / "replay.npz")


def in_sim_frame(sim_rec: FlightRecord, rep_rec: FlightRecord, enu_m):
    """Replay-frame ENU points (origin below the fitted orbit centre) in the simulation's frame."""
    rep_frame = LocalFrame(rep_rec.lat0_deg, rep_rec.lon0_deg, rep_rec.h0_m)
    return LocalFrame(sim_rec.lat0_deg, sim_rec.lon0_deg, sim_rec.h0_m).to_enu(*rep_frame.to_geodetic(enu_m))


def on_sim_times(sim_rec, rep_rec, values):
    """Replay values interpolated to the simulation's sample times (both clocks start at the first sample)."""
    v = np.asarray(values, dtype=float)
    if v.ndim == 1:
        return np.interp(sim_rec.t_s, rep_rec.t_s, v)
    return np.stack([np.interp(sim_rec.t_s, rep_rec.t_s, v[:, k]) for k in range(v.shape[1])], axis=1)


def test_replay_towpoint_is_the_simulated_towpoint(round_trip):
    """Lever arm, frames and clocks: the replayed towpoint lies on the simulated one (< 3 cm)."""
    sim, srec, rep, rrec = round_trip
    assert rep["start"] == "equilibrium" and rep["start_requested"] == "auto"
    assert rep["lever_arm_b_m"] == pytest.approx(srec.meta["towpoint_b_m"], abs=1e-4)  # float32 channels
    tp = on_sim_times(srec, rrec, in_sim_frame(srec, rrec, rrec.towpoint_enu_m))
    err = np.linalg.norm(tp - srec.towpoint_enu_m, axis=1)
    assert err.max() < 0.03, err.max()


def test_round_trip_reproduces_drogue_path_and_tension(round_trip):
    sim, srec, rep, rrec = round_trip
    steady = srec.t_s >= sim["steady_from_s"]
    ref_d = srec.drogue_enu_m[steady]
    got_d = on_sim_times(srec, rrec, in_sim_frame(srec, rrec, rrec.drogue_enu_m))[steady]
    rd = float(np.mean(np.hypot(ref_d[:, 0], ref_d[:, 1])))
    assert rd == pytest.approx(sim["drogue"]["radius_about_target_m"], rel=1e-3)
    assert rep["start_orbit_source"] == "the log's settings"
    assert rep["cable"]["from_log"] == ["length", "diameter_mm", "masses", "material", "drogue_mass", "drogue_cda"]
    path_err = np.linalg.norm(got_d - ref_d, axis=1)
    assert path_err.max() < 0.02 * rd, f"drogue path off by {path_err.max():.4f} m (r_d = {rd:.3f} m)"

    ref_t = np.linalg.norm(srec.tow_force_enu_n[steady], axis=1)
    got_t = on_sim_times(srec, rrec, np.linalg.norm(rrec.tow_force_enu_n, axis=1))[steady]
    ten_err = np.abs(got_t - ref_t)
    assert ten_err.max() < 0.03 * ref_t.mean(), f"tension off by {ten_err.max():.3f} N of {ref_t.mean():.1f} N"
    # the replay's summary agrees with the log's own cable channels (written by simulate)
    assert rep["mean_tension_n"] == pytest.approx(rep["logged"]["tow_tens"]["mean"], rel=0.01)
    # (drg_rad is the radius about the flight's commanded centre, the replay's own summary about the centre
    # fitted to the track, ~1 m away on a GPS: the replayed drogue is compared about the flight's)
    all_d = in_sim_frame(srec, rrec, rrec.drogue_enu_m)
    assert np.mean(np.hypot(all_d[:, 0], all_d[:, 1])) == pytest.approx(rep["logged"]["drg_rad"]["mean"], rel=0.02)
