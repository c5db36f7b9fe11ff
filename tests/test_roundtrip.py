"""Issue 6 acceptance, the round trip through a tlog with the closed-loop flight:
``simulate --tlog a.tlog`` (JSBSim + cable), then ``replay a.tlog`` (default ``--start auto``: the
equilibrium, since the log starts on an orbit) with the same cable reproduces the simulated drogue path within 2 % of the drogue radius and the tow
tension within 3 % over the steady part (simulate's own steady window: the last whole orbits
after two orbits).

What the replay has to get right for this: the towpoint from the logged CG position and
attitude plus the lever arm the log carries (``tow_arm_*`` channels: 0.5 m below and behind the
CG for the light aircraft, which moves the drogue by ~0.4 m in altitude if ignored), and a start
on the same equilibrium simulate starts from (the tow point's orbit, placed on the tow point).
The tlog quantises positions to 1e-7 deg (1 cm) and 1 mm at 10 Hz; the replay's towpoint is a
spline through those samples.

Measured (n = 50, 200 s, light baseline, drogue radius 1.82 m): drogue path within 0.013 m
(0.7 %), tension within 0.7 N of 165 N (0.4 %).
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

    # on the truth: the path flown on the sensors carries the GPS-driven guidance jitter, which the
    # tlog's samples do not carry at 2 % of the drogue radius (0.32 m of drogue path, 17 %)
    sim = call("simulate", "--aircraft", "light", "--duration", "200", "--masses", "50", "--ideal-sensors",
               "--tlog", d / "a.tlog", "--out", d / "sim")
    c = sim["commanded"]
    # no --start: the default (auto) starts on the equilibrium because the log starts on an orbit
    rep = call("replay", d / "a.tlog", "--masses", c["masses"], "--length", c["length_m"],
               "--diameter-mm", repr(c["diameter_mm"]), "--drogue-mass", c["drogue_mass_kg"],
               "--drogue-cda", c["drogue_cda_m2"], "--record", d / "replay.npz")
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
    assert rd == pytest.approx(sim["steady"]["drogue_radius_m"]["flown"], rel=1e-3)
    path_err = np.linalg.norm(got_d - ref_d, axis=1)
    assert path_err.max() < 0.02 * rd, f"drogue path off by {path_err.max():.4f} m (r_d = {rd:.3f} m)"

    ref_t = np.linalg.norm(srec.tow_force_enu_n[steady], axis=1)
    got_t = on_sim_times(srec, rrec, np.linalg.norm(rrec.tow_force_enu_n, axis=1))[steady]
    ten_err = np.abs(got_t - ref_t)
    assert ten_err.max() < 0.03 * ref_t.mean(), f"tension off by {ten_err.max():.3f} N of {ref_t.mean():.1f} N"
    # the replay's summary agrees with the log's own cable channels (written by simulate)
    assert rep["mean_tension_n"] == pytest.approx(rep["logged"]["tow_tens"]["mean"], rel=0.01)
    assert rep["drogue_radius_m"] == pytest.approx(rep["logged"]["drg_rad"]["mean"], rel=0.02)
