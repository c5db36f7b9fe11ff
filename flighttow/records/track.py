"""Flight tracks read from telemetry: local frame, lever arm, smooth interpolation, selection.

Implemented here (no pymavlink, no rerun; the tlog parsing lives in ``records.mavlink``):

* ``GeoTrack``: time-ordered geodetic samples of the aircraft (lat/lon in degrees, altitude in
  metres above mean sea level, optional NED velocity and Euler attitude at the same instants),
  the flight-mode segments and the message counts of the log it came from.
* ``select_window`` / ``mode_window``: cut a track to a time window (seconds since the first
  position sample of the log) or to the longest contiguous segment of one flight mode.
* ``orbit_centre``: the horizontal centre of the track: the least-squares (Kasa) circle fit
  when the track orbits, otherwise the centre of its bounding box.
* ``local_track``: the track in the local ENU frame of ``flighttow.geodesy.LocalFrame``.
  **Origin**: on the WGS-84 ellipsoid (height 0, taken as mean sea level: the geoid
  separation is ignored) directly below ``orbit_centre`` of the selected samples, so that
  ``z`` is the altitude above sea level (the convention of ``--drogue-altitude`` and of the
  ISA atmosphere) and ``hypot(x, y)`` is the radius about the orbit centre. The towpoint is
  the CG plus the body-axes lever arm rotated by the attitude (``towpoint_offset_enu``).
* ``SmoothTrack``: per-axis cubic smoothing splines (C2) of the position; velocity and
  acceleration are the spline's exact derivatives, so the three are consistent by
  construction. The default interpolates the samples exactly; a smoothing tolerance
  (RMS distance from the samples) can be set for noisy GPS tracks.
* ``retime`` / ``retime_track``: sample instants made consistent with the logged velocities
  (autopilots stamp positions with a jittering send time; see ``retime``).

Euler angles follow MAVLink ATTITUDE and ``FlightRecord``: roll phi, pitch theta, yaw psi
(heading from north, clockwise), body axes forward-right-down (FRD), 3-2-1 sequence.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.interpolate import UnivariateSpline
from scipy.linalg import solveh_banded

from ..geodesy import LocalFrame, ned_to_enu

# NED -> ENU as a matrix (a proper rotation: determinant +1)
_ENU_FROM_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def ned_from_body(euler_rad) -> np.ndarray:
    """Rotation matrices (..., 3, 3) taking FRD body vectors to NED, from (roll, pitch, yaw)."""
    e = np.asarray(euler_rad, dtype=float)
    cr, sr = np.cos(e[..., 0]), np.sin(e[..., 0])
    cp, sp = np.cos(e[..., 1]), np.sin(e[..., 1])
    cy, sy = np.cos(e[..., 2]), np.sin(e[..., 2])
    r = np.empty(e.shape[:-1] + (3, 3))
    r[..., 0, 0] = cp * cy
    r[..., 0, 1] = sr * sp * cy - cr * sy
    r[..., 0, 2] = cr * sp * cy + sr * sy
    r[..., 1, 0] = cp * sy
    r[..., 1, 1] = sr * sp * sy + cr * cy
    r[..., 1, 2] = cr * sp * sy - sr * cy
    r[..., 2, 0] = -sp
    r[..., 2, 1] = sr * cp
    r[..., 2, 2] = cr * cp
    return r


def enu_from_body(euler_rad) -> np.ndarray:
    """Rotation matrices (..., 3, 3) taking FRD body vectors to ENU."""
    return _ENU_FROM_NED @ ned_from_body(euler_rad)


def towpoint_offset_enu(euler_rad, lever_arm_b_m) -> np.ndarray:
    """ENU offset (..., 3) m of the towpoint from the CG for a body-axes (FRD) lever arm."""
    return enu_from_body(euler_rad) @ np.asarray(lever_arm_b_m, dtype=float)


def lever_arm_body(euler_rad, offset_enu_m) -> np.ndarray:
    """Inverse of ``towpoint_offset_enu``: the FRD lever arm (..., 3) from an ENU offset."""
    r = enu_from_body(euler_rad)
    return np.einsum("...ji,...j->...i", r, np.asarray(offset_enu_m, dtype=float))


def interp_angles(t_new, t, angles_rad) -> np.ndarray:
    """Linear interpolation of angles (..., K) that wraps at +-pi (unwrap, interpolate, rewrap)."""
    a = np.unwrap(np.asarray(angles_rad, dtype=float), axis=0)
    out = np.stack([np.interp(t_new, t, a[:, k]) for k in range(a.shape[1])], axis=-1)
    return (out + np.pi) % (2.0 * np.pi) - np.pi


@dataclass
class GeoTrack:
    """Geodetic aircraft track from a log, sorted by time with duplicates removed.

    ``t_s`` are seconds since ``t0_unix_s`` (the first position sample of the whole log, so a
    window keeps the log's clock). ``alt_m`` is altitude above mean sea level.
    ``vel_ned_m_s`` and ``euler_rad`` are NaN where the log has no value. ``modes`` is a list
    of ``(t_s, name)`` mode changes (the mode holds until the next entry). ``lever_arm_b_m``
    is the FRD towpoint lever arm written in the log by flighttow (None for other logs).
    ``cable`` holds cable channels found in the log (name -> (t_s, values)); ``stats`` notes
    on the clock used, duplicates removed and the largest gap; ``warnings`` damage found;
    ``settings`` the run settings flighttow wrote (``records.settings``); ``home_alt_m`` the
    vehicle's home altitude AMSL (None if the log does not give it) and ``home_source`` whence.
    """

    t_s: np.ndarray
    lat_deg: np.ndarray
    lon_deg: np.ndarray
    alt_m: np.ndarray
    vel_ned_m_s: np.ndarray
    euler_rad: np.ndarray
    t0_unix_s: float = 0.0
    source: str = ""
    airspeed_m_s: np.ndarray | None = None
    modes: list = field(default_factory=list)
    lever_arm_b_m: tuple | None = None
    track_messages: int = 0
    messages: int = 0
    warnings: list = field(default_factory=list)
    cable: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    home_alt_m: float | None = None
    home_source: str | None = None

    @property
    def n_samples(self) -> int:
        """Number of position samples."""
        return int(len(self.t_s))

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample, s."""
        return float(self.t_s[-1] - self.t_s[0]) if len(self.t_s) else 0.0

    def subset(self, keep: np.ndarray) -> "GeoTrack":
        """The samples where the boolean mask ``keep`` is true (modes and metadata kept)."""
        out = {}
        for name in ("t_s", "lat_deg", "lon_deg", "alt_m", "vel_ned_m_s", "euler_rad", "airspeed_m_s"):
            v = getattr(self, name)
            out[name] = None if v is None else v[keep]
        return replace(self, **out)

    def mode_at(self, t_s) -> list[str]:
        """Mode name in force at each time (``"?"`` before the first heartbeat)."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        if not self.modes:
            return ["?"] * len(t)
        starts = np.array([m[0] for m in self.modes])
        names = [m[1] for m in self.modes]
        idx = np.searchsorted(starts, t, side="right") - 1
        return [names[i] if i >= 0 else "?" for i in idx]


def mode_segments(track: GeoTrack) -> list[tuple[str, float, float]]:
    """Contiguous mode segments ``(name, t_start_s, t_end_s)`` over the track's time span."""
    if not track.modes or track.n_samples == 0:
        return []
    t_end = float(track.t_s[-1])
    segs = []
    for k, (t0, name) in enumerate(track.modes):
        t1 = track.modes[k + 1][0] if k + 1 < len(track.modes) else t_end
        if segs and segs[-1][0] == name:
            segs[-1] = (name, segs[-1][1], t1)
        else:
            segs.append((name, float(t0), float(t1)))
    return segs


def mode_window(track: GeoTrack, name: str) -> tuple[float, float]:
    """(t_from_s, t_to_s) of the longest contiguous segment flown in mode ``name``.

    Raises ValueError naming the modes present when ``name`` never occurs.
    """
    want = str(name).strip().upper()
    segs = [s for s in mode_segments(track) if s[0].upper() == want]
    if not segs:
        present = sorted({s[0] for s in mode_segments(track)})
        raise ValueError(
            f"mode = {name!r} does not occur in the log: modes present are "
            f"{', '.join(present) if present else 'none (no HEARTBEAT from the vehicle)'}"
        )
    best = max(segs, key=lambda s: s[2] - s[1])
    return best[1], best[2]


def select_window(track: GeoTrack, t_from_s=None, t_to_s=None, *, min_samples: int = 4) -> GeoTrack:
    """The samples with ``t_from_s <= t <= t_to_s`` (None: open end); ValueError if too few."""
    lo = -np.inf if t_from_s is None else float(t_from_s)
    hi = np.inf if t_to_s is None else float(t_to_s)
    if hi <= lo:
        raise ValueError(f"to = {t_to_s} s must be after from = {t_from_s} s")
    keep = (track.t_s >= lo) & (track.t_s <= hi)
    n = int(keep.sum())
    if n < min_samples:
        span = f"[{track.t_s[0]:.1f}, {track.t_s[-1]:.1f}] s" if track.n_samples else "empty"
        raise ValueError(
            f"from/to = [{t_from_s}, {t_to_s}] s selects {n} position samples (need >= {min_samples}); "
            f"the log's position samples span {span}"
        )
    return track.subset(keep)


def fit_circle(xy_m) -> tuple[np.ndarray, float, float]:
    """Least-squares (Kasa) circle through horizontal points: (centre (2,), radius, rms error)."""
    xy = np.asarray(xy_m, dtype=float)
    m = xy.mean(axis=0)
    d = xy - m
    a = np.column_stack([2.0 * d, np.ones(len(d))])
    b = (d * d).sum(axis=1)
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    c = sol[:2]
    r = float(np.sqrt(max(sol[2] + c @ c, 0.0)))
    rms = float(np.sqrt(np.mean((np.hypot(*(d - c).T) - r) ** 2)))
    return c + m, r, rms


def orbit_centre(track: GeoTrack) -> tuple[float, float, bool]:
    """(lat_deg, lon_deg, orbiting): the horizontal centre of the track.

    The circle fit is used when the track turns through at least half a circle about the
    fitted centre and the fit's RMS error is under 25 % of the radius; otherwise the
    centre of the bounding box (``orbiting`` False).
    """
    lat_c = 0.5 * (np.min(track.lat_deg) + np.max(track.lat_deg))
    lon_c = 0.5 * (np.min(track.lon_deg) + np.max(track.lon_deg))
    frame = LocalFrame(lat_c, lon_c, 0.0)
    xy = frame.to_enu(track.lat_deg, track.lon_deg, track.alt_m)[:, :2]
    if len(xy) >= 5:
        c, r, rms = fit_circle(xy)
        turn = np.unwrap(np.arctan2(xy[:, 1] - c[1], xy[:, 0] - c[0]))
        if r > 0 and rms < 0.25 * r and np.ptp(turn) >= np.pi:
            lat, lon, _ = frame.to_geodetic(np.array([c[0], c[1], 0.0]))
            return float(lat), float(lon), True
    return float(lat_c), float(lon_c), False


@dataclass
class LocalTrack:
    """A track in the local ENU frame (see the module docstring for the origin).

    ``cg_enu_m`` and ``towpoint_enu_m`` are (N, 3) at ``t_s``; ``vel_enu_m_s`` the logged
    velocity (NaN where absent); ``frame`` converts back to geodetic.
    """

    t_s: np.ndarray
    cg_enu_m: np.ndarray
    towpoint_enu_m: np.ndarray
    vel_enu_m_s: np.ndarray
    euler_rad: np.ndarray
    frame: LocalFrame
    orbiting: bool
    lever_arm_b_m: tuple


def local_track(track: GeoTrack, lever_arm_b_m=(0.0, 0.0, 0.0), origin=None) -> LocalTrack:
    """Convert a GeoTrack to the local ENU frame and add the towpoint lever arm.

    ``origin`` is ``(lat_deg, lon_deg)`` or None for ``orbit_centre(track)``. Samples without
    attitude take the nearest known attitude for the lever arm (level flight if none).
    """
    if origin is None:
        lat0, lon0, orbiting = orbit_centre(track)
    else:
        (lat0, lon0), orbiting = origin, True
    frame = LocalFrame(lat0, lon0, 0.0)
    cg = frame.to_enu(track.lat_deg, track.lon_deg, track.alt_m)
    # logged NED velocity, taken as ENU at the origin (the frames differ by the meridian
    # convergence between aircraft and origin: 1e-4 rad per km of distance, negligible here)
    vel = ned_to_enu(track.vel_ned_m_s)
    euler = np.array(track.euler_rad, dtype=float)
    ok = np.all(np.isfinite(euler), axis=1)
    if not ok.any():
        euler = np.zeros_like(euler)
    elif not ok.all():
        euler = interp_angles(track.t_s, track.t_s[ok], euler[ok])
    arm = tuple(float(v) for v in lever_arm_b_m)
    tow = cg + towpoint_offset_enu(euler, arm) if any(arm) else cg.copy()
    return LocalTrack(track.t_s.copy(), cg, tow, vel, euler, frame, orbiting, arm)


def retime(t_s, pos_m, vel_m_s, *, sigma_clock_s: float = 0.05, sigma_pos_m: float = 0.05,
           min_speed_m_s: float = 2.0, max_turn_rad: float = 1.0) -> np.ndarray:
    """Sample instants consistent with the logged positions and velocities.

    Autopilots stamp a position message when they send it, not when the position was valid:
    in the ArduPilot SITL log the ``time_boot_ms`` steps jitter by +-60 ms while the positions
    are evenly spaced (1.4 m of along-track error at 24 m/s, and a spline through the stamped
    times then shows accelerations of 80 m/s^2). This solves the linear least-squares problem

        min sum_k ((t'_k - t_k) / sigma_clock)^2 + sum_k ((t'_{k+1} - t'_k - dt_k) / sigma_dt_k)^2

    where ``dt_k`` is the time the aircraft needs for the arc between samples k and k+1 at the
    mean logged speed (3-D; horizontal when the log has no vertical velocity) (arc = chord x (theta/2) / sin(theta/2), theta the turn
    of the velocity between the samples) and ``sigma_dt_k = sqrt(2) sigma_pos / speed``. Pairs
    slower than ``min_speed_m_s``, turning more than ``max_turn_rad`` or without velocity keep
    only the clock equation. Returns the corrected times (the input times when the
    correction would not keep them strictly increasing).
    """
    t = np.asarray(t_s, dtype=float)
    v3 = np.asarray(vel_m_s, dtype=float)
    dims = 3 if np.all(np.isfinite(v3[:, 2])) else 2  # vertical velocity is absent in GPS_RAW_INT
    p = np.asarray(pos_m, dtype=float)[:, :dims]
    v = v3[:, :dims]
    n = len(t)
    if n < 3:
        return t.copy()
    sp = np.linalg.norm(v, axis=1)
    chord = np.linalg.norm(p[1:] - p[:-1], axis=1)
    v0, v1 = v[:-1], v[1:]
    cosang = (v0 * v1).sum(axis=1) / np.maximum(sp[:-1] * sp[1:], 1e-12)
    theta = np.arccos(np.clip(cosang, -1.0, 1.0))
    half = np.maximum(theta / 2.0, 1e-9)
    arc = chord * half / np.sin(half)
    vbar = 0.5 * (sp[:-1] + sp[1:])
    ok = np.isfinite(arc) & np.isfinite(vbar) & (np.minimum(sp[:-1], sp[1:]) > min_speed_m_s) & (theta < max_turn_rad)
    dt = np.where(ok, arc / np.where(ok, vbar, 1.0), 0.0)
    w_pair = np.where(ok, (vbar / (np.sqrt(2.0) * sigma_pos_m)) ** 2, 0.0)
    w_clock = 1.0 / sigma_clock_s**2
    # normal equations: (w_clock I + D^T W D) t' = w_clock t + D^T W dt, D the forward difference
    diag = np.full(n, w_clock)
    diag[:-1] += w_pair
    diag[1:] += w_pair
    off = -w_pair
    rhs = w_clock * t
    rhs[:-1] -= w_pair * dt
    rhs[1:] += w_pair * dt
    ab = np.zeros((2, n))
    ab[0, 1:] = off
    ab[1] = diag
    t_new = solveh_banded(ab, rhs)
    if not np.all(np.diff(t_new) > 0):
        return t.copy()
    return t_new


def retime_track(track: GeoTrack, **kw) -> GeoTrack:
    """A copy of ``track`` with ``retime``-corrected sample times (``stats['retime_rms_s']``)."""
    if track.n_samples < 3:
        return track
    frame = LocalFrame(float(track.lat_deg[0]), float(track.lon_deg[0]), 0.0)
    pos = frame.to_enu(track.lat_deg, track.lon_deg, track.alt_m)
    t_new = retime(track.t_s, pos, ned_to_enu(track.vel_ned_m_s), **kw)
    shift = t_new - track.t_s
    t0 = float(t_new[0])
    out = replace(track, t_s=t_new - t0, t0_unix_s=track.t0_unix_s + t0,
                  modes=[(tm - t0, name) for tm, name in track.modes],
                  cable={k: (tv - t0, vv) for k, (tv, vv) in track.cable.items()})
    out.stats = dict(track.stats, retime_rms_s=float(np.sqrt(np.mean(shift**2))),
                     retime_max_s=float(np.abs(shift).max()))
    return out


def _spline(t, y, s):
    """Cubic smoothing spline; falls back to interpolation if FITPACK cannot meet ``s``."""
    if s > 0:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                return UnivariateSpline(t, y, k=3, s=s)
            except Exception:  # FITPACK warns when the knot limit stops it short of s
                pass
    return UnivariateSpline(t, y, k=3, s=0)


class SmoothTrack:
    """C2 cubic smoothing spline through positions (N, 3) at times (N,), per axis.

    ``tolerance_m`` is the target RMS distance per axis between the spline and the samples
    (``UnivariateSpline`` smoothing factor ``s = N tolerance^2``); 0 interpolates exactly.
    ``position``, ``velocity`` and ``acceleration`` evaluate the spline and its exact
    first and second derivatives, so they are mutually consistent. Outside the sample span
    the spline is not extrapolated: times are clipped to ``[t_start_s, t_end_s]``.
    """

    def __init__(self, t_s, pos_m, tolerance_m: float = 0.0):
        t = np.asarray(t_s, dtype=float)
        p = np.asarray(pos_m, dtype=float)
        if t.ndim != 1 or len(t) < 4 or p.shape != (len(t), 3):
            raise ValueError(f"track needs >= 4 samples of (t, x, y, z); got {len(t)}")
        if np.any(np.diff(t) <= 0):
            raise ValueError("track times must be strictly increasing")
        if not np.all(np.isfinite(p)):
            raise ValueError("track positions contain NaN or inf")
        s = len(t) * float(tolerance_m) ** 2
        self.t_start_s, self.t_end_s = float(t[0]), float(t[-1])
        self._splines = [_spline(t, p[:, k], s) for k in range(3)]
        self._d1 = [sp.derivative(1) for sp in self._splines]
        self._d2 = [sp.derivative(2) for sp in self._splines]

    def _eval(self, parts, t_s):
        t = np.clip(np.asarray(t_s, dtype=float), self.t_start_s, self.t_end_s)
        return np.stack([f(t) for f in parts], axis=-1)

    def position(self, t_s) -> np.ndarray:
        """Position (..., 3) m."""
        return self._eval(self._splines, t_s)

    def velocity(self, t_s) -> np.ndarray:
        """Velocity (..., 3) m/s (exact derivative of ``position``)."""
        return self._eval(self._d1, t_s)

    def acceleration(self, t_s) -> np.ndarray:
        """Acceleration (..., 3) m/s^2 (exact second derivative of ``position``)."""
        return self._eval(self._d2, t_s)
