"""A recorded flight replayed as one call: ``LogReplay`` describes it, ``replay_log`` runs it.

The chain (each step documented where it lives): read the tlog (``mavlink.read_tlog``), extract
the towpoint track (``mavlink.extract_track``: GLOBAL_POSITION_INT + ATTITUDE, fallback
GPS_RAW_INT, retimed against the logged velocities), select the window (``--from/--to`` or
the longest segment of a flight mode: ``track.select_window``, ``track.mode_window``), convert
it to the local ENU frame with the lever arm (``track.local_track``), drive the cable with it
(``replay.replay_cable``), and write what was asked (FlightRecord .npz, rerun .rrd, a tlog of the
input's messages with the cable channels merged in, or the same streamed live).

``replay_log`` returns a ``LogReplayResult``: ``summary`` is the JSON of ``flighttow replay
--json``; ``cable`` the ``ReplayResult`` (None with ``view_only``); ``track`` the local track.

Tests: tests/test_replay.py (the ArduPilot log, damaged logs, starts), tests/test_mission.py
(the command's output unchanged against its pre-refactor output).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..outputs import check_outputs
from ..cable.numerics import RUN_DEFAULTS, cable_numerics, check_integrator, check_lumping
from ..specs import CableSpec, DrogueSpec, check_drogue_for_time_domain, check_range

MAX_LOG_BYTES = 2 << 30
"""Largest tlog replayed, bytes (2 GiB: about 100 h of a 10-message-per-second log)."""


def check_log_file(path) -> None:
    """Refuse (ValueError naming LOG) a log that is missing, not a regular file or too large."""
    import os

    if not os.path.exists(path):
        raise ValueError(f"LOG = '{path}' does not exist")
    if not os.path.isfile(path):
        raise ValueError(f"LOG = '{path}' is not a regular file (a tlog is read whole: pipes and devices are refused)")
    size = os.path.getsize(path)
    if size > MAX_LOG_BYTES:
        raise ValueError(f"LOG = '{path}' is {size / 2**30:.1f} GiB: at most {MAX_LOG_BYTES / 2**30:g} GiB is replayed "
                         "(cut it first, e.g. with mavlogdump.py --condition)")

START_MODES = ("auto", "hanging", "equilibrium")


@dataclass(frozen=True)
class LogReplay:
    """A replay of ``log`` (a tlog path), validated on construction (SI units).

    ``t_from_s``/``t_to_s``: window in seconds since the log's first position sample; ``mode``:
    replay the longest segment flown in that flight mode; ``view_only``: no cable; ``start``:
    auto, hanging or equilibrium; ``step_s``: towpoint exchange step; ``lever_arm_b_m``: tow
    point from the CG, body forward/right/down (None: the log's channels, else zero);
    ``smoothing_m``: RMS tolerance of the track spline; ``retime``: velocity-consistent retiming;
    ``cable``/``drogue``: specs; when None, ``cable_options`` (the cable options given, by
    argparse dest: length, diameter_mm, masses, material, drogue_mass, drogue_cda) over the
    settings flighttow wrote into the log (``records.settings``) over the paper's baseline.
    ``ground_altitude_m``: the ground, m AMSL (None: the log's home altitude, else 0).
    ``step_s``, ``lumping``, ``integrator``: None takes the flight's (``cable_step_s``, ``lumping``,
    ``integrator`` in the log's settings: the implicit integrator reproduces a flight only at the
    flight's own step), else 0.05 s and ``cable.numerics.RUN_DEFAULTS``. Outputs: ``record`` (.npz),
    ``rrd``, ``tlog``, ``mavlink`` URL, ``pace``, ``cable_rate_hz`` (cable shapes in the rrd).
    """

    log: str
    t_from_s: float | None = None
    t_to_s: float | None = None
    mode: str | None = None
    view_only: bool = False
    start: str = "auto"
    step_s: float | None = None
    lever_arm_b_m: tuple | None = None
    smoothing_m: float = 0.0
    retime: bool = True
    cable: CableSpec | None = None
    drogue: DrogueSpec | None = None
    cable_options: dict | None = None
    ground_altitude_m: float | None = None
    lumping: str | None = None
    integrator: str | None = None
    record: str | None = None
    rrd: str | None = None
    tlog: str | None = None
    mavlink: str | None = None
    pace: float = 1.0
    cable_rate_hz: float = 5.0

    def __post_init__(self):
        if self.step_s is not None:
            object.__setattr__(self, "step_s", check_range("step", self.step_s, 1e-3, 1.0, unit="s"))
        if self.lumping is not None:
            check_lumping(self.lumping)
        if self.integrator is not None:
            check_integrator(self.integrator)
        object.__setattr__(self, "smoothing_m", check_range("smooth", self.smoothing_m, 0, 100, unit="m"))
        object.__setattr__(self, "cable_rate_hz", check_range("cable-rate", self.cable_rate_hz, 0, 1000, lo_open=True, unit="Hz"))
        check_range("pace", self.pace, 0, 1000, unit="x real time")
        for name, v in (("from", self.t_from_s), ("to", self.t_to_s)):
            if v is not None:
                check_range(name, v, 0, 1e7, unit="s")
        if self.lever_arm_b_m is not None:
            if len(self.lever_arm_b_m) != 3:
                raise ValueError(f"lever-arm = {self.lever_arm_b_m!r} needs three numbers X Y Z, m")
            object.__setattr__(self, "lever_arm_b_m", tuple(check_range("lever-arm", v, -100.0, 100.0, unit="m")
                                                            for v in self.lever_arm_b_m))
        if self.start not in START_MODES:
            raise ValueError(f"start = {self.start!r} is unknown: choose one of {', '.join(START_MODES)}")
        if self.cable_options:
            from .settings import BASELINE, specs_from_values

            _, given_drogue = specs_from_values({**BASELINE, **self.cable_options})  # the given options' ranges, before the log is read
            if not self.view_only:
                check_drogue_for_time_domain(given_drogue.mass_kg, given_drogue.cda_m2)
        if self.ground_altitude_m is not None:
            object.__setattr__(self, "ground_altitude_m",
                               check_range("ground-altitude", self.ground_altitude_m, -500.0, 9000.0, unit="m"))
        if self.drogue is not None and not self.view_only:
            check_drogue_for_time_domain(self.drogue.mass_kg, self.drogue.cda_m2)
        check_log_file(self.log)
        check_outputs({"--record": self.record, "--rrd": self.rrd, "--tlog": self.tlog}, inputs={"LOG": self.log})


@dataclass
class LogReplayResult:
    """What ``replay_log`` returns: the JSON ``summary``, the cable's ``ReplayResult`` (or None),
    the local ENU ``track`` replayed and the ``FlightRecord`` written (None when none was asked)."""

    summary: dict
    cable: object
    track: object
    record: object = None


def _track_summary(r: LogReplay, geo, sel, local, lever, segments) -> dict:
    """The log's and the window's part of the summary (NaN placeholders for the cable's)."""
    out = {
        "log": str(r.log),
        "samples": sel.n_samples,
        "duration_s": sel.duration_s,
        "track_messages": geo.track_messages,
        "messages": geo.messages,
        "source": geo.source,
        "from_s": float(sel.t_s[0]),
        "to_s": float(sel.t_s[-1]),
        "mode": r.mode.upper() if r.mode else None,
        "modes": [{"mode": n, "from_s": a, "to_s": b} for n, a, b in segments],
        "orbit_centre_lat_deg": local.frame.lat0_deg,
        "orbit_centre_lon_deg": local.frame.lon0_deg,
        "orbiting": local.orbiting,
        "lever_arm_b_m": list(lever),
        "clock": geo.stats.get("clock"),
        "retime_rms_s": geo.stats.get("retime_rms_s", 0.0),
        "max_gap_s": geo.stats.get("max_gap_s", float(np.max(np.diff(geo.t_s)))),
        "warnings": list(geo.warnings),
        # no cable flown yet (stays so with --view-only): null, and the reason beside it
        "drogue_radius_m": None,
        "max_tension_n": None,
        "null_values": {"drogue_radius_m": "no cable replayed (--view-only)", "max_tension_n": "no cable replayed (--view-only)"},
    }
    logged = {}
    for name, (tc, vc) in geo.cable.items():
        m = (tc >= sel.t_s[0]) & (tc <= sel.t_s[-1])
        if m.any():
            logged[name] = {"mean": float(np.mean(vc[m])), "max": float(np.max(vc[m]))}
    if logged:
        out["logged"] = logged
    return out


def _numerics(r: LogReplay, geo, out: dict) -> tuple[float, str, str]:
    """(step, lumping, integrator) of the replay: given, else the flight's from the log's settings,
    else 0.05 s and the run defaults; noted in ``out`` (``numerics_from_log``: those from the log)."""
    s, used = geo.settings, []
    step = r.step_s
    if step is None:
        step = s.get("cable_step_s")
        if isinstance(step, (int, float)) and 1e-3 <= step <= 1.0:
            used.append("step")
        else:
            step = 0.05
    lumping, integrator = r.lumping, r.integrator
    for name, value, check in (("lumping", lumping, check_lumping), ("integrator", integrator, check_integrator)):
        if value is None:
            logged = s.get(name)
            value = check(logged) if logged is not None else RUN_DEFAULTS[name]
            if logged is not None:
                used.append(name)
        if name == "lumping":
            lumping = value
        else:
            integrator = value
    out.update(step_s=float(step), lumping=lumping, integrator=integrator, numerics_from_log=used)
    return float(step), lumping, integrator


def _cable(r: LogReplay, geo, out: dict):
    """The cable and drogue replayed (see ``LogReplay``); notes them in the summary ``out``."""
    from .settings import cable_option_values, cable_settings, specs_from_values

    if r.cable is not None or r.drogue is not None:
        cable = CableSpec() if r.cable is None else r.cable
        drogue = DrogueSpec() if r.drogue is None else r.drogue
        used = []
    else:
        from types import SimpleNamespace

        values, used = cable_option_values(SimpleNamespace(**(r.cable_options or {})), geo.settings)
        cable, drogue = specs_from_values(values)
    out["cable"] = dict(cable_settings(cable, drogue), from_log=used)
    return cable, drogue


def _ground_and_load(r: LogReplay, geo, result, cable, out: dict) -> list:
    """The ground (``--ground-altitude``, else the log's home altitude, else 0) and the warnings of
    ``flighttow.ground``: drogue or cable below it, long slack, snatch loads; numbers into ``out``."""
    from ..ground import ground_report, load_warnings

    if r.ground_altitude_m is not None:
        ground, where = r.ground_altitude_m, "--ground-altitude"
    elif geo.home_alt_m is not None:
        ground, where = geo.home_alt_m, f"the log's home altitude, {geo.home_source}"
    else:
        ground, where = 0.0, "sea level: the log gives no home altitude"
    warnings, numbers = ground_report(result.t_s, result.drogue_enu_m[:, 2], ground, t_nodes_s=result.t_nodes_s,
                                      nodes_z_m=result.nodes_enu_m[..., 2] if result.nodes_enu_m.size else None,
                                      where=where)
    out.update(numbers, ground_source=where)
    duration = float(result.t_s[-1] - result.t_s[0])
    return warnings + load_warnings(duration, out.get("slack_time_s", 0.0), out["max_tension_n"], cable.breaking_tension_n)


ORBIT_KEYS = ("orbit_centre_lat_deg", "orbit_centre_lon_deg", "start_radius_m", "start_omega_rad_s",
              "start_drogue_altitude_m")
"""Settings of the equilibrium a flighttow flight started from (calm orbit start)."""


def _logged_orbit(r: LogReplay, geo, local, out: dict):
    """The flown start equilibrium from the log's settings, for the replay's equilibrium start:
    used when the cable is the flown one (no cable option given, no spec passed) and all its
    settings are present; else None (the fitted orbit)."""
    s = geo.settings
    if r.cable is not None or r.drogue is not None or r.cable_options or not all(k in s for k in ORBIT_KEYS):
        return None
    if out["cable"]["from_log"] != ["length", "diameter_mm", "masses", "material", "drogue_mass", "drogue_cda"]:
        return None
    centre = local.frame.to_enu(s["orbit_centre_lat_deg"], s["orbit_centre_lon_deg"], 0.0)
    return ((float(np.ravel(centre[0])[0]), float(np.ravel(centre[1])[0])), float(s["start_radius_m"]),
            float(s["start_omega_rad_s"]), float(s["start_drogue_altitude_m"]))


def _fitted_circle(local) -> dict:
    """The orbit a replayed track flew, as the record's ``commanded`` circle (empty when not orbiting):
    the least-squares circle through the CG's horizontal positions at their mean altitude, and its
    sense (``direction`` +1 counter-clockwise seen from above)."""
    if not local.orbiting or len(local.t_s) < 3:
        return {}
    from .track import fit_circle

    centre, radius, rms = fit_circle(local.cg_enu_m[:, :2])
    d = local.cg_enu_m[:, :2] - centre
    turn = np.sum(d[:-1, 0] * np.diff(d[:, 1]) - d[:-1, 1] * np.diff(d[:, 0]))  # > 0: counter-clockwise
    return {"radius_m": radius, "altitude_m": float(np.mean(local.cg_enu_m[:, 2])), "centre_enu_m": centre.tolist(),
            "direction": 1 if turn >= 0 else -1, "fit_rms_m": rms, "source": "circle fitted to the logged track"}


def _telemetry(r: LogReplay, tlog, geo, local, record, result, records: dict, step_s: float) -> None:
    """The input log's messages over the window with the replay's cable channels (~10 Hz, on the
    vehicle's boot clock), to a tlog and/or live: the same packets to both."""
    from . import mavlink

    channels = {}
    t_unix = geo.t0_unix_s + record.t_s
    if result is not None:
        every = max(1, int(round(0.1 / step_s)))
        idx = np.arange(0, len(record.t_s), every)
        t_unix = t_unix[idx]
        d = result.drogue_enu_m[idx]
        lat_a, lon_a, _ = local.frame.to_geodetic(record.pos_enu_m[idx])
        lat_d, lon_d, h_d = local.frame.to_geodetic(d)
        channels = {"tow_tens": result.tension_n[idx], "drg_rad": np.hypot(d[:, 0], d[:, 1]),
                    "drg_alt": h_d, "drg_dlat": lat_d - lat_a, "drg_dlon": lon_d - lon_a}
    sysid = mavlink.vehicle_id(tlog) or 1
    # the window only (with the settings and home before it), to the file and the link alike
    window = mavlink.window_records(tlog, geo.t0_unix_s + float(record.t_s[0]) - 0.5, geo.t0_unix_s + float(record.t_s[-1]) + 0.5)
    packets = mavlink.merge_channels(window, t_unix if channels else [], channels, system_id=sysid)
    if r.tlog:
        records["tlog"] = {"path": str(r.tlog), "records": mavlink.write_packets(packets, r.tlog)}
    if r.mavlink:
        records["mavlink"] = {"path": r.mavlink, "packets": mavlink.stream_packets(packets, r.mavlink, pace=r.pace),
                              "sent": True, "confirmed": False}


def replay_log(r: LogReplay, *, progress=None, warn=None) -> LogReplayResult:
    """Read, select, replay and write; ``progress(fraction)`` and ``warn(message)`` are optional callbacks.

    ValueError for a log that cannot be read or holds no usable positions (the good part of a
    damaged log is replayed, its damage passed to ``warn``); SimulationError if the cable diverges.
    """
    from . import mavlink, track as trk
    from .replay import replay_cable, replay_record

    try:
        tlog = mavlink.read_tlog(r.log)
    except OSError as exc:
        raise ValueError(f"log {r.log} cannot be read: {exc.strerror or exc}") from None
    geo = mavlink.extract_track(tlog, retime=r.retime)
    for w in geo.warnings:
        if warn is not None:
            warn(w)
    segments = trk.mode_segments(geo)
    t_from, t_to = r.t_from_s, r.t_to_s
    if r.mode:
        m0, m1 = trk.mode_window(geo, r.mode)
        t_from = m0 if t_from is None else max(m0, t_from)
        t_to = m1 if t_to is None else min(m1, t_to)
    sel = trk.select_window(geo, t_from, t_to)
    lever = r.lever_arm_b_m if r.lever_arm_b_m is not None else (geo.lever_arm_b_m or (0.0, 0.0, 0.0))
    local = trk.local_track(sel, lever)
    out = _track_summary(r, geo, sel, local, lever, segments)
    result = None
    step_s, lumping, integrator = _numerics(r, geo, out)
    if not r.view_only:
        cable, drogue = _cable(r, geo, out)
        with cable_numerics(lumping, integrator):
            result = replay_cable(local, cable, drogue, step_s=step_s, start=r.start, node_rate_hz=max(r.cable_rate_hz, 1.0),
                                  smoothing_m=r.smoothing_m, drogue_altitude_m=None, progress=progress,
                                  orbit=_logged_orbit(r, geo, local, out))
        out.pop("null_values")
        out.update(result.summary())
        out.update(result.info)
        for w in _ground_and_load(r, geo, result, cable, out):
            out["warnings"].append(w)
            if warn is not None:
                warn(w)
    records, record = {}, None
    if r.rrd or r.tlog or r.mavlink or r.record:
        record = replay_record(local, result, airspeed_m_s=None if geo.airspeed_m_s is None else sel.airspeed_m_s,
                               t_airspeed_s=sel.t_s, commanded=_fitted_circle(local),
                               meta={"start_unix_s": geo.t0_unix_s, "log": str(r.log)})
        if result is not None and result.equilibrium is not None:
            from ..flight.cable_shape import attach_cable_prediction

            attach_cable_prediction(record, equilibrium=result.equilibrium, label="equilibrium of the fitted orbit")
        if r.record:
            record.save(r.record)
            records["record"] = {"path": str(r.record)}
        if r.rrd:
            from . import rerun_log

            records["rrd"] = rerun_log.write_flight_rrd(record, r.rrd, cable_rate_hz=r.cable_rate_hz)
        if r.tlog or r.mavlink:
            _telemetry(r, tlog, geo, local, record, result, records, step_s)
    out["records"] = records
    return LogReplayResult(out, result, local, record)
