"""The centre of the orbit actually flown, and the drogue's circle about the centre it actually circles.

Why: on a GPS the aircraft flies the circle its *estimate* puts on the commanded centre c, so the
true tow point circles c - e(t), e the GPS's slowly varying error (metres, correlated over
minutes: ``sensors.GpsSpec``). The drogue's circle (a few metres for a well-designed orbit) then
moves with that centre and, measured about c, looks larger (or smaller) than it is: the mean of
|r_d u(t) + delta| over an orbit is not r_d once |delta| is comparable with r_d.

Flown centre (``revolution_means``): at each sample i the mean of a path over one revolution of
the tow point about c, the samples j with azimuth psi_j in [psi_i - pi, psi_i + pi) (psi
unwrapped; the window is held to the first or last whole revolution near the record's ends).
For a circle flown at a steady rate about a centre that moves slowly (little over one revolution)
this mean is the centre, to second order in the centre's acceleration times the period. Taken
over one revolution in azimuth, not over the commanded period: a 1 % airspeed scale error flies
the orbit 1 % faster, and a mean over 1.01 revolutions is off the centre by ~0.01 r / pi (0.7 m on
a 230 m orbit).

Drogue circle (``drogue_circle``): the drogue's radius about its own revolution mean,
r_d = mean_i |d_i - cbar_d,i|, the quantity the rotating-frame equilibrium (paper Eqs. 33-36)
predicts for the flown orbit's radius and rate. Beside it, the offsets a user flies for:
the flown centre's distance from the commanded target (the GPS's error, passed to the tow point),
the drogue circle's centre from the flown centre (the cable's lagged response to the centre's
drift: a slowly moving orbit drags the drogue behind it; in calm, steady flight, zero), and the
drogue circle's centre from the target (their sum); also the radius about the flown centre at the
same times and about the target, the two measures that mix the drift into the radius. The
radius's sensitivity to a centre error delta is second order, |r u + delta| averaged over a
revolution = r (1 + delta^2 / (4 r^2) + ...), so a residual centre error of 0.3 m on a 1.75 m
drogue circle adds 0.7 %.

Tests: tests/test_orbit_centre.py (synthetic circles whose centres drift along known paths: the
metric recovers the known radius and offsets, where the radius about the commanded centre does
not).
"""

from __future__ import annotations

import math

import numpy as np


def revolution_windows(towpoint_xy, centre_xy):
    """(lo, hi) sample index bounds of each sample's one-revolution window (module docstring), or None when
    the record holds less than one revolution of the tow point about ``centre_xy``."""
    p = np.asarray(towpoint_xy, dtype=float)[:, :2] - np.asarray(centre_xy, dtype=float)[:2]
    psi = np.unwrap(np.arctan2(p[:, 1], p[:, 0]))
    psi = psi * (1.0 if psi[-1] >= psi[0] else -1.0)
    psi = np.maximum.accumulate(psi)  # monotonic for the search (a rare backward step is held)
    if psi[-1] - psi[0] < 2.0 * math.pi:
        return None
    a = np.clip(psi - math.pi, psi[0], psi[-1] - 2.0 * math.pi)  # held to the first/last whole revolution
    lo = np.searchsorted(psi, a, side="left")
    hi = np.searchsorted(psi, a + 2.0 * math.pi, side="left")
    return lo, np.maximum(hi, lo + 1)


def revolution_means(x, windows):
    """Per-sample mean of ``x`` ((N, k)) over each sample's window ``windows = (lo, hi)``."""
    x = np.asarray(x, dtype=float)
    lo, hi = windows
    cs = np.vstack([np.zeros((1, x.shape[1])), np.cumsum(x, axis=0)])
    return (cs[hi] - cs[lo]) / (hi - lo)[:, None]


def _dist(a, b):
    return np.hypot(a[:, 0] - b[0] if np.ndim(b) == 1 else a[:, 0] - b[:, 0],
                    a[:, 1] - b[1] if np.ndim(b) == 1 else a[:, 1] - b[:, 1])


def drogue_circle(towpoint_xy, drogue_xy, target_xy, sel=None) -> dict | None:
    """The drogue's circle and the centres' offsets over the samples ``sel`` (module docstring), metres:
    ``drogue_radius_m`` (about its own revolution mean), ``drogue_radius_about_flown_centre_m`` and
    ``drogue_radius_about_target_m``, ``towpoint_radius_m`` (about the flown centre), and the mean and
    largest distance of the flown centre from the target (``flown_centre_offset_*``), of the drogue's
    centre from the flown centre (``drogue_centre_lag_*``) and from the target
    (``drogue_centre_offset_*``). None when the record holds less than one revolution."""
    tp = np.asarray(towpoint_xy, dtype=float)[:, :2]
    d = np.asarray(drogue_xy, dtype=float)[:, :2]
    c = np.asarray(target_xy, dtype=float)[:2]
    w = revolution_windows(tp, c)
    if w is None:
        return None
    ctp, cd = revolution_means(tp, w), revolution_means(d, w)
    s = np.ones(len(tp), bool) if sel is None else np.asarray(sel)
    out = {"drogue_radius_m": _dist(d[s], cd[s]).mean(),
           "drogue_radius_about_flown_centre_m": _dist(d[s], ctp[s]).mean(),
           "drogue_radius_about_target_m": _dist(d[s], c).mean(),
           "towpoint_radius_m": _dist(tp[s], ctp[s]).mean()}
    for key, dist in (("flown_centre_offset", _dist(ctp[s], c)), ("drogue_centre_lag", _dist(cd[s], ctp[s])),
                      ("drogue_centre_offset", _dist(cd[s], c))):
        out[f"{key}_mean_m"] = dist.mean()
        out[f"{key}_max_m"] = dist.max()
    return {k: float(v) for k, v in out.items()}


def drogue_circle_radius_series(towpoint_xy, drogue_xy, target_xy):
    """Per-sample distance of the drogue from its own revolution mean (None under one revolution):
    the series whose orbit means the settling check compares (``steady.settling``)."""
    w = revolution_windows(towpoint_xy, target_xy)
    if w is None:
        return None
    d = np.asarray(drogue_xy, dtype=float)[:, :2]
    return _dist(d, revolution_means(d, w))
