"""rerun recordings: every file written passes ``rerun rrd verify``, and reading it back (rerun's
``RrdReader``) finds the cable polylines and the tension series with the values logged."""

from __future__ import annotations

import argparse
import shutil
import subprocess

import numpy as np
import pytest

from flighttow.records import add_record_options, rerun_log, write_records
from flighttow.records.synthetic import orbit_record


def verify(path) -> None:
    """``rerun rrd verify FILE`` must pass (skip if the rerun CLI is not installed)."""
    exe = shutil.which("rerun")
    if exe is None:
        pytest.skip("the rerun CLI is not on PATH")
    res = subprocess.run([exe, "rrd", "verify", str(path)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert "verified without error" in res.stdout + res.stderr


@pytest.fixture(scope="module")
def record():
    return orbit_record(duration_s=20.0, rate_hz=50.0, n_nodes=40, node_rate_hz=10.0)


def test_flight_rrd_verifies_and_reads_back(record, tmp_path):
    path = tmp_path / "flight.rrd"
    info = rerun_log.write_flight_rrd(record, path, cable_rate_hz=5.0)
    verify(path)
    ents = rerun_log.read_rrd_entities(path)
    for e in ("/world", "/world/aircraft", "/world/aircraft/shape", "/world/cable", "/world/drogue",
              "/world/drogue_trail", "/world/commanded_circle", "/map/aircraft", "/map/track",
              *(f"/plots/{s}" for s in rerun_log.SERIES)):
        assert e in ents, e
    assert any("ViewCoordinates:xyz" in names for names, _ in ents["/world"])
    # cable: 5 Hz over 20 s -> 101 strips of 40 nodes + towpoint, equal to the record's shapes
    strips = rerun_log.read_rrd_column(path, "world/cable", "LineStrips3D:strips")
    assert len(strips) == info["cable_frames"] == 101
    first = np.array(strips[0][0])
    assert first.shape == (41, 3)
    assert np.allclose(first[:-1], record.nodes_enu_m[0], atol=1e-3)
    assert np.allclose(first[-1], record.towpoint_enu_m[0], atol=1e-3)
    # tension: every sample, the magnitude of the tow force
    ten = np.array(rerun_log.read_rrd_column(path, "plots/tow_tension_n", "Scalars:scalars")).ravel()
    assert len(ten) == record.n_samples
    assert np.allclose(ten, np.linalg.norm(record.tow_force_enu_n, axis=1))
    bank = np.array(rerun_log.read_rrd_column(path, "plots/bank_deg", "Scalars:scalars")).ravel()
    assert np.allclose(bank, np.degrees(record.bank_wind_rad))
    # aircraft pose: translation per sample
    tr = rerun_log.read_rrd_column(path, "world/aircraft", "Transform3D:translation")
    assert len(tr) == record.n_samples and np.allclose(np.array(tr[7]).ravel(), record.pos_enu_m[7], atol=1e-3)
    # map view: geodetic points near the origin
    geo = np.array([p[0] for p in rerun_log.read_rrd_column(path, "map/aircraft", "GeoPoints:positions")])
    assert np.all(np.abs(geo[:, 0] - record.lat0_deg) < 0.01) and np.all(np.abs(geo[:, 1] - record.lon0_deg) < 0.02)


def test_cable_rate_option(record, tmp_path):
    p1, p2 = tmp_path / "one.rrd", tmp_path / "ten.rrd"
    n1 = rerun_log.write_flight_rrd(record, p1, cable_rate_hz=1.0)["cable_frames"]
    n10 = rerun_log.write_flight_rrd(record, p2, cable_rate_hz=10.0)["cable_frames"]
    assert n1 == 21 and n10 == 201
    verify(p1)
    # scalars do not depend on the cable rate
    assert len(rerun_log.read_rrd_column(p1, "plots/altitude_m", "Scalars:scalars")) == record.n_samples


def test_flight_without_cable(tmp_path):
    rec = orbit_record(duration_s=5.0, cable=False)
    path = tmp_path / "nocable.rrd"
    rerun_log.write_flight_rrd(rec, path)
    verify(path)
    ents = rerun_log.read_rrd_entities(path)
    assert "/world/cable" not in ents and "/plots/tow_tension_n" not in ents and "/plots/airspeed_m_s" in ents


def test_equilibrium_and_tow_rrd(tmp_path):
    from flighttow.equilibrium import solve_equilibrium
    from flighttow.specs import CableSpec, DrogueSpec
    from flighttow.tow import simulate_tow

    cable, drogue = CableSpec(length_m=1000.0, n_masses=20), DrogueSpec()
    eq = solve_equilibrium(cable, drogue, 500.0, 0.12)
    p = tmp_path / "eq.rrd"
    rerun_log.write_cable_rrd(eq, p)  # the call the equilibrium command makes
    verify(p)
    strip = np.array(rerun_log.read_rrd_column(p, "world/cable", "LineStrips3D:strips")[0][0])
    assert strip.shape == (21, 3) and np.allclose(strip[-1], eq.towpoint_rot_m, atol=1e-3)
    res = simulate_tow(cable, drogue, 500.0, 0.12, 20.0, start="equilibrium", progress=False, node_rate_hz=2.0)
    p = tmp_path / "tow.rrd"
    info = rerun_log.write_tow_rrd(res, p, cable_rate_hz=2.0)
    verify(p)
    assert info["cable_frames"] == len(res.t_nodes_s)
    ten = np.array(rerun_log.read_rrd_column(p, "plots/tow_tension_n", "Scalars:scalars")).ravel()
    assert np.allclose(ten, np.linalg.norm(res.top_force_enu_n, axis=1))
    # the hooks take a TowResult too (the towpoint flown as the aircraft in the tlog)
    parser = argparse.ArgumentParser()
    add_record_options(parser)
    out = write_records(parser.parse_args(["--tlog", str(tmp_path / "tow.tlog")]), res)
    from flighttow.records import mavlink

    geo = mavlink.read_track(tmp_path / "tow.tlog")
    assert out["tlog"]["records"] > 0 and geo.n_samples == 201 and "tow_tens" in geo.cable


def test_record_hooks_for_commands(record, tmp_path):
    parser = argparse.ArgumentParser()
    add_record_options(parser)
    args = parser.parse_args(["--rrd", str(tmp_path / "r.rrd"), "--tlog", str(tmp_path / "r.tlog"), "--cable-rate", "2"])
    out = write_records(args, record)
    assert set(out) == {"rrd", "tlog"} and out["rrd"]["cable_frames"] == 41
    verify(tmp_path / "r.rrd")
    from flighttow.records import mavlink

    assert mavlink.read_track(tmp_path / "r.tlog").n_samples == 201
    bad = parser.parse_args(["--rrd", str(tmp_path / "x.rrd"), "--cable-rate", "0"])
    with pytest.raises(ValueError, match="cable-rate"):
        write_records(bad, record)
    assert write_records(parser.parse_args([]), record) == {}


# --- the default blueprint (issue 16): read back with rerun's RrdReader ---------------------------


def _angle_deg(eye, look, pts) -> np.ndarray:
    """Angle of each point from the camera's line of sight, deg."""
    eye, look = np.asarray(eye, float), np.asarray(look, float)
    axis = (look - eye) / np.linalg.norm(look - eye)
    v = np.asarray(pts, float) - eye
    return np.degrees(np.arccos(np.clip(v @ axis / np.linalg.norm(v, axis=1), -1.0, 1.0)))


def _views(path) -> dict:
    return {v["name"]: v for v in rerun_log.read_rrd_blueprint(path)}


@pytest.fixture(scope="module")
def small_circle(tmp_path_factory):
    """A tall system (3 km of height) with the drogue on a 2 m circle, over 1.3 orbits."""
    rec = orbit_record(radius_m=230.0, speed_m_s=53.0, altitude_m=2870.0, duration_s=200.0, rate_hz=10.0,
                       drogue_radius_m=2.0, drogue_altitude_m=0.0, n_nodes=60, node_rate_hz=2.0)
    rec.commanded["drogue_altitude_m"] = 0.0
    path = tmp_path_factory.mktemp("bp") / "flight.rrd"
    rerun_log.write_flight_rrd(rec, path)
    return rec, path


def test_whole_system_camera_holds_aircraft_cable_drogue_and_target(small_circle):
    rec, path = small_circle
    verify(path)
    views = _views(path)
    whole = [v for v in views.values() if v["kind"] == "3D" and v.get("contents") == ["$origin/**"]]
    assert len(whole) == 1 and whole[0]["origin"] == "world"
    eye = whole[0]["eye"]
    pts = np.vstack([rec.pos_enu_m, rec.nodes_enu_m.reshape(-1, 3), rec.drogue_enu_m, [[0.0, 0.0, 0.0]]])
    ang = _angle_deg(eye["position"], eye["look_target"], pts)
    # within rerun's vertical half field of view (the view is wider than tall), with a margin
    assert ang.max() < 0.85 * rerun_log.FOV_Y_DEG / 2
    # and the system is not a speck: its farthest point is beyond 60 % of the half field of view
    assert ang.max() > 0.6 * rerun_log.FOV_Y_DEG / 2
    assert eye["eye_up"] == [0.0, 0.0, 1.0]


def test_drogue_zoom_shows_the_circle_and_the_target(small_circle):
    rec, path = small_circle
    zoom = [v for v in _views(path).values() if v["kind"] == "3D" and "world/drogue_circle" in v.get("contents", [])]
    assert len(zoom) == 1 and "world/target" in zoom[0]["contents"] and "world/aircraft" not in zoom[0]["contents"]
    circle = np.array(rerun_log.read_rrd_column(path, "world/drogue_circle", "LineStrips3D:strips")[0][0])
    # the drogue's mean circle: radius 2 m about the orbit centre at the drogue's altitude
    assert np.allclose(np.hypot(circle[:, 0], circle[:, 1]), 2.0, rtol=1e-3) and np.allclose(circle[:, 2], 0.0, atol=1e-6)
    target = np.array(rerun_log.read_rrd_column(path, "world/target", "Points3D:positions")[0])
    assert np.allclose(target, [[0.0, 0.0, 0.0]])
    eye = zoom[0]["eye"]
    ang = _angle_deg(eye["position"], eye["look_target"], np.vstack([circle, target]))
    assert ang.max() < rerun_log.FOV_Y_DEG / 2  # all in view
    assert ang.max() > 0.3 * rerun_log.FOV_Y_DEG / 2  # and large: zoomed on 2 m, not the 3 km system


def test_one_unit_per_time_series_panel(small_circle):
    _, path = small_circle
    series = [v for v in _views(path).values() if v["kind"] == "TimeSeries"]
    assert len(series) >= 6
    seen = set()
    for v in series:
        units = set()
        for ent in v["contents"]:
            names = rerun_log.read_rrd_column(path, ent, "SeriesLines:names")
            assert names, ent
            label = names[0][0]
            units.add(label[label.rindex("[") + 1:label.rindex("]")])
            seen.add(ent)
        assert len(units) == 1, (v["name"], units)
        assert v["name"].endswith(f"[{units.pop()}]")
    assert {"plots/airspeed_m_s", "plots/altitude_m", "plots/tow_tension_n"} <= seen
    panel_of = {e: v["name"] for v in series for e in v["contents"]}
    assert panel_of["plots/airspeed_m_s"] != panel_of["plots/altitude_m"]


def test_local_top_view_beside_the_map(small_circle):
    rec, path = small_circle
    views = _views(path)
    top = [v for v in views.values() if v["kind"] == "2D"]
    assert len(top) == 1 and top[0]["origin"] == "top" and any(v["kind"] == "Map" for v in views.values())
    track = np.array(rerun_log.read_rrd_column(path, "top/path", "LineStrips2D:strips")[0][0])
    # east right, north up: rerun's 2-D y points down, so the track is logged as (east, -north)
    assert np.allclose(track[0], [rec.pos_enu_m[0, 0], -rec.pos_enu_m[0, 1]], atol=1e-2)
    b = top[0]["bounds"]
    assert b["x_range"][0] < track[:, 0].min() and track[:, 0].max() < b["x_range"][1]
    assert b["y_range"][0] < track[:, 1].min() and track[:, 1].max() < b["y_range"][1]
    assert "/top/drogue_circle" in rerun_log.read_rrd_entities(path)


def test_station_keeping_target_and_excursion_circle(tmp_path):
    """In wind the drogue circles a point 30 m east of the orbit centre: the excursion circle is
    centred there with the drogue's 2 m radius (closed form), the target where the meta puts it."""
    rec = orbit_record(duration_s=130.0, rate_hz=10.0, speed_m_s=60.0, radius_m=600.0, drogue_radius_m=2.0,
                       drogue_altitude_m=5.0)
    rec.drogue_enu_m = rec.drogue_enu_m + np.array([30.0, 0.0, 0.0])
    one_orbit_s = 2.0 * np.pi / (60.0 / 600.0)  # the window: the last whole orbit
    rec.meta["station_keeping"] = {"target_enu_m": [25.0, 1.0, 0.0], "window_from_s": 130.0 - one_orbit_s,
                                   "predicted_drogue_enu_m": (rec.drogue_enu_m[::50] + 1.0).tolist()}
    path = tmp_path / "wind.rrd"
    rerun_log.write_flight_rrd(rec, path)
    verify(path)
    circle = np.array(rerun_log.read_rrd_column(path, "world/drogue_circle", "LineStrips3D:strips")[0][0])
    assert np.allclose(np.hypot(circle[:, 0] - 30.0, circle[:, 1]), 2.0, atol=0.02)
    assert np.allclose(circle[:, 2], 5.0, atol=1e-6)
    target = np.array(rerun_log.read_rrd_column(path, "world/target", "Points3D:positions")[0])
    assert np.allclose(target, [[25.0, 1.0, 0.0]])
    assert "/world/predicted_drogue_path" in rerun_log.read_rrd_entities(path)


def test_equilibrium_recording_frames_the_cable_and_zooms_on_the_drogue_orbit(tmp_path):
    from flighttow.equilibrium import solve_equilibrium
    from flighttow.specs import CableSpec, DrogueSpec

    eq = solve_equilibrium(CableSpec(length_m=1000.0, n_masses=20), DrogueSpec(), 200.0, 0.25)
    path = tmp_path / "eq.rrd"
    rerun_log.write_equilibrium_rrd(eq, path)
    views = rerun_log.read_rrd_blueprint(path)
    whole = next(v for v in views if v["kind"] == "3D" and v["contents"] == ["$origin/**"])
    pts = np.vstack([eq.positions_rot_m, eq.towpoint_rot_m])
    assert _angle_deg(whole["eye"]["position"], whole["eye"]["look_target"], pts).max() < rerun_log.FOV_Y_DEG / 2
    zoom = next(v for v in views if v["kind"] == "3D" and "world/drogue_circle" in v["contents"])
    circle = np.array(rerun_log.read_rrd_column(path, "world/drogue_circle", "LineStrips3D:strips")[0][0])
    # the drogue's orbit: a circle about the axis through the drogue
    assert np.allclose(np.hypot(circle[:, 0], circle[:, 1]), np.hypot(*eq.positions_rot_m[0, :2]), rtol=1e-6)
    assert _angle_deg(zoom["eye"]["position"], zoom["eye"]["look_target"], circle).max() < rerun_log.FOV_Y_DEG / 2
    assert any(v["kind"] == "TextDocument" for v in views)
    text = rerun_log.read_rrd_column(path, "summary", "TextDocument:text")[0][0]
    assert f"{eq.drogue_radius_m:.6g}" in text and f"{eq.top_tension_n:.6g}" in text
