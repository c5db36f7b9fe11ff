"""rerun recordings (.rrd) of flights, replays and cable shapes (the only module importing rerun).

Implemented here, for rerun-sdk 0.46 (``rr.Scalars``, ``set_time(..., duration=...)``,
``send_columns``): recordings are written straight to a file (``RecordingStream.save``), with
no viewer and no network.

Entities (world = the local ENU frame of the record, metres, ``RIGHT_HAND_Z_UP``):

=============================  ===============================================================
``world``                      ``ViewCoordinates`` (static)
``world/aircraft``             ``Transform3D`` per sample: CG position, attitude (FRD body axes)
``world/aircraft/shape``       static wireframe (fuselage, wing, tail) in body FRD axes, scaled
                               so it stays visible at the scale of the orbit
``world/aircraft/axes``        static body-axes arrows (x forward red, y right green, z down blue)
``world/cable``                ``LineStrips3D`` per logged cable frame (``cable_rate_hz``),
                               drogue -> top mass -> towpoint
``world/drogue``               ``Points3D`` per sample
``world/drogue_trail``         ``LineStrips3D`` per cable frame: the last ``trail_s`` of the drogue
``world/commanded_circle``     static circle of the commanded orbit (when the record has one)
``world/path``                 static polyline of the aircraft's whole path
``plots/<name>``               ``Scalars`` every sample, sent as columns: ``tow_tension_n``,
                               ``drogue_radius_m``, ``drogue_altitude_m``, ``bank_deg``,
                               ``alpha_deg``, ``airspeed_m_s``, ``altitude_m`` (NaN samples dropped)
``map/aircraft``, ``map/drogue``  ``GeoPoints`` (WGS-84) per cable frame; ``map/track`` static
                               ``GeoLineStrings`` of the aircraft's path
=============================  ===============================================================

One timeline, ``sim_time`` (a duration, seconds from the start of the record). The default
blueprint puts the 3-D view beside a column of time-series panels and the map.

Functions: ``write_flight_rrd`` (a ``FlightRecord``), ``write_cable_rrd`` (one cable shape,
e.g. an equilibrium in the rotating frame, or a sequence of shapes from the ``tow`` command),
``write_tow_rrd`` (a ``tow.TowResult``), ``write_equilibrium_rrd`` (a ``CableEquilibrium``).
Each returns a small summary dict (path, entities, frames, bytes).
"""

from __future__ import annotations

import math
import os
import uuid

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from ..geodesy import LocalFrame
from .track import enu_from_body

APPLICATION_ID = "flighttow"

SERIES = {
    "tow_tension_n": ("tow tension [N]", (230, 60, 40)),
    "drogue_radius_m": ("drogue radius [m]", (40, 120, 230)),
    "drogue_altitude_m": ("drogue altitude [m]", (60, 170, 90)),
    "bank_deg": ("bank (wind axes) [deg]", (200, 120, 30)),
    "alpha_deg": ("alpha [deg]", (150, 60, 200)),
    "airspeed_m_s": ("true airspeed [m/s]", (30, 160, 160)),
    "altitude_m": ("aircraft altitude [m]", (120, 120, 120)),
}
"""Time-series entity names under ``plots/``: (label, colour)."""

PANELS = (
    ("tension", ("tow_tension_n",)),
    ("drogue", ("drogue_radius_m", "drogue_altitude_m")),
    ("attitude", ("bank_deg", "alpha_deg")),
    ("flight", ("airspeed_m_s", "altitude_m")),
)


def _recording(path, blueprint=None) -> rr.RecordingStream:
    """A recording stream that writes to ``path`` (no viewer, no network)."""
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=str(uuid.uuid4()))
    rec.save(os.fspath(path), default_blueprint=blueprint)
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    return rec


def _close(rec: rr.RecordingStream, path) -> int:
    rec.flush()
    rec.disconnect()
    return os.path.getsize(path)


def _blueprint(with_map: bool = True, panels=PANELS) -> rrb.Blueprint:
    """3-D view on the left; time series (and the map) stacked on the right."""
    right = [
        rrb.TimeSeriesView(origin="plots", name=name, contents=[f"plots/{s}" for s in series])
        for name, series in panels
    ]
    if with_map:
        right.append(rrb.MapView(origin="map", name="map"))
    return rrb.Blueprint(
        rrb.Horizontal(rrb.Spatial3DView(origin="world", name="3-D (ENU, m)"), rrb.Vertical(*right),
                       column_shares=[3, 2]),
        collapse_panels=True,
    )


def _quat_xyzw(r: np.ndarray) -> np.ndarray:
    """Unit quaternions (N, 4) x, y, z, w of rotation matrices (N, 3, 3)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(r).as_quat()


def _aircraft_shape(scale_m: float) -> list[np.ndarray]:
    """Wireframe strips (body FRD, m): fuselage, wing, horizontal tail, fin."""
    s = scale_m
    return [
        np.array([[1.0, 0, 0], [-1.0, 0, 0]]) * s,
        np.array([[0.15, -1.0, 0], [0.3, 0, 0], [0.15, 1.0, 0]]) * s,
        np.array([[-0.9, -0.35, 0], [-0.8, 0, 0], [-0.9, 0.35, 0]]) * s,
        np.array([[-0.8, 0, 0], [-1.0, 0, -0.35]]) * s,
    ]


def _scalars(rec, name, t_s, values):
    """One time series under ``plots/``, finite samples only, as columns."""
    v = np.asarray(values, dtype=float)
    ok = np.isfinite(v)
    if not ok.any():
        return
    label, colour = SERIES[name]
    rec.log(f"plots/{name}", rr.SeriesLines(names=label, colors=[colour]), static=True)
    rec.send_columns(
        f"plots/{name}",
        indexes=[rr.TimeColumn("sim_time", duration=np.asarray(t_s, dtype=float)[ok])],
        columns=rr.Scalars.columns(scalars=v[ok]),
    )


def _frame_indices(t_s: np.ndarray, rate_hz: float) -> np.ndarray:
    """Indices of the samples nearest a regular grid at ``rate_hz`` (at least the first and last)."""
    t = np.asarray(t_s, dtype=float)
    if len(t) == 0:
        return np.zeros(0, dtype=int)
    if rate_hz <= 0:
        return np.array([0, len(t) - 1]) if len(t) > 1 else np.array([0])
    grid = np.arange(t[0], t[-1] + 1e-9, 1.0 / rate_hz)
    idx = np.unique(np.clip(np.searchsorted(t, grid), 0, len(t) - 1))
    return idx


def _circle(radius_m: float, altitude_m: float, n: int = 256) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * math.pi, n)
    return np.stack([radius_m * np.cos(a), radius_m * np.sin(a), np.full(n, altitude_m)], axis=1)


def write_flight_rrd(record, path, *, cable_rate_hz: float = 5.0, trail_s: float = 60.0,
                     shape_scale_m: float | None = None, extra_series: dict | None = None) -> dict:
    """Write a ``FlightRecord`` (simulated or replayed flight) to an .rrd file.

    ``cable_rate_hz`` sets how often the cable, the drogue trail and the map points are
    logged (the record's cable frames are resampled to it; scalars go out every sample).
    ``shape_scale_m`` is the aircraft wireframe half-length (default: 2 % of the track's
    horizontal extent, at least 10 m). ``extra_series`` maps more ``plots/`` names to
    ``(t_s, values)``. Returns a summary dict.
    """
    if cable_rate_hz < 0 or not math.isfinite(cable_rate_hz):
        raise ValueError(f"cable rate = {cable_rate_hz} Hz must be >= 0")
    t = np.asarray(record.t_s, dtype=float)
    if len(t) == 0:
        raise ValueError("the record holds no samples: nothing to write to the rrd")
    t_rel = t - t[0]
    pos = np.asarray(record.pos_enu_m, dtype=float)
    frame = LocalFrame(record.lat0_deg, record.lon0_deg, record.h0_m)
    rec = _recording(path, _blueprint())

    # aircraft pose and shape
    extent = float(np.ptp(pos[:, :2], axis=0).max()) if len(pos) > 1 else 0.0
    scale = shape_scale_m if shape_scale_m is not None else max(10.0, 0.02 * extent)
    rec.log("world/aircraft/shape", rr.LineStrips3D(_aircraft_shape(scale), colors=[(240, 240, 240)],
                                                    radii=[scale * 0.02]), static=True)
    rec.log("world/aircraft/axes", rr.Arrows3D(vectors=np.eye(3) * scale * 0.8,
                                               colors=[(230, 40, 40), (40, 200, 40), (40, 80, 230)]), static=True)
    euler = np.asarray(record.euler_rad, dtype=float)
    euler = np.where(np.isfinite(euler), euler, 0.0)
    quat = _quat_xyzw(enu_from_body(euler))
    time_col = [rr.TimeColumn("sim_time", duration=t_rel)]
    rec.send_columns("world/aircraft", indexes=time_col,
                     columns=rr.Transform3D.columns(translation=pos, quaternion=quat))
    rec.log("world/path", rr.LineStrips3D([pos[:: max(1, len(pos) // 5000)]], colors=[(180, 180, 180)]),
            static=True)

    cmd = record.commanded or {}
    if "radius_m" in cmd and "altitude_m" in cmd and np.isfinite(cmd["radius_m"]):
        centre = np.array([*cmd.get("centre_enu_m", (0.0, 0.0))[:2], 0.0], dtype=float)
        rec.log("world/commanded_circle", rr.LineStrips3D([_circle(float(cmd["radius_m"]), float(cmd["altitude_m"])) + centre],
                                                          colors=[(250, 200, 0)]), static=True)
    sk = (record.meta or {}).get("station_keeping")
    if sk:
        # station keeping in wind: the target and the periodic solution's drogue path
        rec.log("world/target", rr.Points3D([sk["target_enu_m"]], colors=[(255, 60, 60)], radii=[3.0]), static=True)
        pred = np.asarray(sk["predicted_drogue_enu_m"], dtype=float)
        rec.log("world/predicted_drogue_path", rr.LineStrips3D([np.vstack([pred, pred[:1]])], colors=[(60, 200, 255)]),
                static=True)

    # cable, drogue
    drogue = np.asarray(record.drogue_enu_m, dtype=float)
    has_drogue = drogue.shape == pos.shape and np.isfinite(drogue).all(axis=1)
    frames = 0
    if has_drogue.any():
        rec.send_columns("world/drogue", indexes=[rr.TimeColumn("sim_time", duration=t_rel[has_drogue])],
                         columns=rr.Points3D.columns(positions=drogue[has_drogue]).partition(
                             np.ones(int(has_drogue.sum()), dtype=int)))
    t_nodes = np.asarray(record.t_nodes_s, dtype=float)
    nodes = np.asarray(record.nodes_enu_m, dtype=float)
    tow = np.asarray(record.towpoint_enu_m, dtype=float)
    if len(t_nodes) and nodes.ndim == 3 and len(nodes) == len(t_nodes):
        keep = _frame_indices(t_nodes, cable_rate_hz)
        tops = np.stack([np.interp(t_nodes[keep], t, tow[:, c]) for c in range(3)], axis=1)
        strips = list(np.concatenate([nodes[keep], tops[:, None, :]], axis=1))
        frames = len(keep)
        rec.send_columns("world/cable", indexes=[rr.TimeColumn("sim_time", duration=t_nodes[keep] - t[0])],
                         columns=rr.LineStrips3D.columns(strips=strips).partition(np.ones(frames, dtype=int)))
    if has_drogue.any():
        keep = _frame_indices(t, cable_rate_hz)
        keep = keep[has_drogue[keep]]
        trails = []
        for k in keep:
            sel = np.nonzero((t >= t[k] - trail_s) & (t <= t[k]) & has_drogue)[0]
            sel = sel[:: max(1, len(sel) // 100)]
            trails.append(drogue[np.append(sel, k)] if sel[-1] != k else drogue[sel])
        rec.send_columns("world/drogue_trail", indexes=[rr.TimeColumn("sim_time", duration=t_rel[keep])],
                         columns=rr.LineStrips3D.columns(strips=trails).partition(np.ones(len(keep), dtype=int)))

    # map
    lat, lon, h = frame.to_geodetic(pos)
    mk = _frame_indices(t, cable_rate_hz if cable_rate_hz > 0 else 1.0)
    rec.send_columns("map/aircraft", indexes=[rr.TimeColumn("sim_time", duration=t_rel[mk])],
                     columns=rr.GeoPoints.columns(positions=np.stack([lat[mk], lon[mk]], 1)).partition(
                         np.ones(len(mk), dtype=int)))
    step = max(1, len(lat) // 5000)
    rec.log("map/track", rr.GeoLineStrings(lat_lon=[np.stack([lat[::step], lon[::step]], 1)],
                                           colors=[(40, 120, 230)]), static=True)
    if has_drogue.any():
        dk = mk[has_drogue[mk]]
        dlat, dlon, _ = frame.to_geodetic(drogue[dk])
        rec.send_columns("map/drogue", indexes=[rr.TimeColumn("sim_time", duration=t_rel[dk])],
                         columns=rr.GeoPoints.columns(positions=np.stack([dlat, dlon], 1)).partition(
                             np.ones(len(dk), dtype=int)))

    # time series
    force = np.asarray(record.tow_force_enu_n, dtype=float)
    _scalars(rec, "tow_tension_n", t_rel, np.linalg.norm(force, axis=1) if force.shape == pos.shape else [])
    _scalars(rec, "drogue_radius_m", t_rel, np.where(has_drogue, np.hypot(drogue[:, 0], drogue[:, 1]), np.nan)
             if drogue.shape == pos.shape else [])
    _scalars(rec, "drogue_altitude_m", t_rel, np.where(has_drogue, drogue[:, 2] + record.h0_m, np.nan)
             if drogue.shape == pos.shape else [])
    _scalars(rec, "bank_deg", t_rel, np.degrees(record.bank_wind_rad))
    _scalars(rec, "alpha_deg", t_rel, np.degrees(record.alpha_rad))
    _scalars(rec, "airspeed_m_s", t_rel, record.airspeed_m_s)
    _scalars(rec, "altitude_m", t_rel, h)
    for name, (ts, vals) in (extra_series or {}).items():
        SERIES.setdefault(name, (name, (200, 200, 200)))
        _scalars(rec, name, np.asarray(ts, dtype=float) - t[0], vals)
    size = _close(rec, path)
    return {"path": os.fspath(path), "bytes": size, "samples": int(len(t)), "cable_frames": int(frames)}


def write_cable_rrd(path, nodes_m, *, t_nodes_s=None, towpoint_m=None, t_s=None, tension_n=None,
                    drogue_m=None, circle_radius_m=None, circle_altitude_m=None, cable_rate_hz: float = 5.0,
                    frame_name: str = "inertial ENU") -> dict:
    """Write one cable shape or a sequence of them to an .rrd file.

    ``write_cable_rrd(equilibrium, path)`` (a ``CableEquilibrium`` first) is
    ``write_equilibrium_rrd(equilibrium, path)``.

    ``nodes_m`` is (n, 3) for one shape (logged at ``sim_time`` 0) or (K, n, 3) at
    ``t_nodes_s`` (K,). ``towpoint_m`` (3,) or (N, 3) at ``t_s`` closes each strip at the
    towpoint; ``tension_n`` (N,) at ``t_s`` goes to ``plots/tow_tension_n`` and ``drogue_m``
    (N, 3) to ``world/drogue`` and the drogue radius/altitude series. ``circle_radius_m`` /
    ``circle_altitude_m`` draw the towpoint orbit. ``frame_name`` labels the 3-D view (e.g.
    "rotating frame" for an equilibrium). Returns a summary dict.
    """
    if hasattr(path, "positions_rot_m"):  # write_cable_rrd(eq, path)
        return write_equilibrium_rrd(path, nodes_m)
    nodes = np.asarray(nodes_m, dtype=float)
    single = nodes.ndim == 2
    if single:
        nodes = nodes[None]
        t_nodes = np.zeros(1)
    else:
        if t_nodes_s is None or len(t_nodes_s) != len(nodes):
            raise ValueError("a sequence of cable shapes needs t_nodes_s of the same length")
        t_nodes = np.asarray(t_nodes_s, dtype=float)
    panels = (("tension", ("tow_tension_n",)), ("drogue", ("drogue_radius_m", "drogue_altitude_m")))
    bp = rrb.Blueprint(
        rrb.Horizontal(rrb.Spatial3DView(origin="world", name=f"3-D ({frame_name}, m)"),
                       rrb.Vertical(*[rrb.TimeSeriesView(origin="plots", name=n, contents=[f"plots/{s}" for s in ss])
                                      for n, ss in panels]), column_shares=[3, 2]),
        collapse_panels=True)
    rec = _recording(path, bp)
    tow_t = None if t_s is None else np.asarray(t_s, dtype=float)
    tow = None if towpoint_m is None else np.asarray(towpoint_m, dtype=float)
    keep = np.arange(len(t_nodes)) if single else _frame_indices(t_nodes, cable_rate_hz)
    strips = []
    for k in keep:
        strip = nodes[k]
        if tow is not None:
            top = tow if tow.ndim == 1 else np.array([np.interp(t_nodes[k], tow_t, tow[:, c]) for c in range(3)])
            strip = np.vstack([strip, top[None, :]])
        strips.append(strip)
    rec.send_columns("world/cable", indexes=[rr.TimeColumn("sim_time", duration=t_nodes[keep])],
                     columns=rr.LineStrips3D.columns(strips=strips).partition(np.ones(len(keep), dtype=int)))
    if tow is not None:
        if tow.ndim == 1:
            rec.log("world/towpoint", rr.Points3D([tow], colors=[(240, 240, 240)]), static=True)
        else:
            tk = _frame_indices(tow_t, cable_rate_hz)
            rec.send_columns("world/towpoint", indexes=[rr.TimeColumn("sim_time", duration=tow_t[tk])],
                             columns=rr.Points3D.columns(positions=tow[tk]).partition(np.ones(len(tk), dtype=int)))
    if circle_radius_m is not None and circle_altitude_m is not None:
        rec.log("world/commanded_circle", rr.LineStrips3D([_circle(float(circle_radius_m), float(circle_altitude_m))],
                                                          colors=[(250, 200, 0)]), static=True)
    if tension_n is not None:
        if tow_t is None:
            raise ValueError("tension_n needs t_s")
        _scalars(rec, "tow_tension_n", tow_t, tension_n)
    if drogue_m is not None:
        d = np.asarray(drogue_m, dtype=float)
        if d.ndim == 1:
            rec.log("world/drogue", rr.Points3D([d], colors=[(250, 120, 0)], radii=[2.0]), static=True)
        else:
            if tow_t is None:
                raise ValueError("drogue_m (N, 3) needs t_s")
            rec.send_columns("world/drogue", indexes=[rr.TimeColumn("sim_time", duration=tow_t)],
                             columns=rr.Points3D.columns(positions=d).partition(np.ones(len(d), dtype=int)))
            _scalars(rec, "drogue_radius_m", tow_t, np.hypot(d[:, 0], d[:, 1]))
            _scalars(rec, "drogue_altitude_m", tow_t, d[:, 2])
    size = _close(rec, path)
    return {"path": os.fspath(path), "bytes": size, "cable_frames": int(len(keep))}


def write_tow_rrd(result, path, *, cable_rate_hz: float = 5.0) -> dict:
    """Write a ``tow.TowResult`` (prescribed circular towpoint) to an .rrd file.

    Without stored node frames the cable is drawn as one straight strip drogue -> towpoint
    at the end of the run.
    """
    if len(result.t_nodes_s):
        nodes, t_nodes = result.nodes_enu_m, result.t_nodes_s
    else:
        nodes, t_nodes = result.drogue_enu_m[-1:][None], np.array([result.t_s[-1]])
    return write_cable_rrd(
        path, nodes, t_nodes_s=t_nodes, towpoint_m=result.towpoint_enu_m, t_s=result.t_s,
        tension_n=np.linalg.norm(result.top_force_enu_n, axis=1), drogue_m=result.drogue_enu_m,
        circle_radius_m=result.radius_m, circle_altitude_m=result.altitude_m, cable_rate_hz=cable_rate_hz)


def write_equilibrium_rrd(eq, path) -> dict:
    """Write a ``CableEquilibrium`` (one shape, rotating frame) to an .rrd file."""
    return write_cable_rrd(
        path, eq.positions_rot_m, towpoint_m=eq.towpoint_rot_m, drogue_m=eq.positions_rot_m[0],
        t_s=np.zeros(1), tension_n=np.array([eq.top_tension_n]),
        circle_radius_m=eq.radius_m, circle_altitude_m=eq.towpoint_altitude_m, frame_name="rotating frame")


def read_rrd_entities(path) -> dict:
    """Entity path -> list of (column names, number of rows) of the chunks in an .rrd (for checks)."""
    from rerun.chunk import RrdReader

    out: dict[str, list] = {}
    for chunk in RrdReader(os.fspath(path)).stream().to_chunks():
        batch = chunk.to_record_batch()
        out.setdefault(str(chunk.entity_path), []).append((batch.schema.names, batch.num_rows))
    return out


def read_rrd_column(path, entity: str, column: str, *, with_time: bool = False):
    """All values of one component column (e.g. ``Scalars:scalars``) of an entity, in file order.

    ``with_time`` also returns the ``sim_time`` of each row in seconds: ``(times, values)``.
    """
    import pyarrow as pa
    from rerun.chunk import RrdReader

    vals, times = [], []
    for chunk in RrdReader(os.fspath(path)).stream().to_chunks():
        if str(chunk.entity_path).strip("/") != entity.strip("/"):
            continue
        batch = chunk.to_record_batch()
        if column in batch.schema.names:
            vals += batch.column(column).to_pylist()
            if with_time:
                if "sim_time" in batch.schema.names:
                    ns = batch.column("sim_time").cast(pa.int64()).to_numpy(zero_copy_only=False)
                    times += list(ns * 1e-9)
                else:
                    times += [math.nan] * batch.num_rows
    return (np.array(times), vals) if with_time else vals
