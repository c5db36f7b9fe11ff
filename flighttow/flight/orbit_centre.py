"""The centre of the orbit actually flown, and the drogue's circle about the centre it actually circles.

Why: on a GPS the aircraft flies the circle its *estimate* puts on the commanded centre c, so the
true tow point circles c - e(t), e the GPS's slowly varying error (metres, correlated over
minutes: ``sensors.GpsSpec``). The drogue's circle (a few metres for a well-designed orbit) then
moves with that centre and, measured about c, looks larger (or smaller) than it is: the mean of
|r_d u(t) + delta| over an orbit is not r_d once |delta| is comparable with r_d.

Flown centre (``revolution_means``): at each sample i the mean of a path over one revolution of
the tow point about c: cbar_i = (1 / (t_b - t_a)) int_{t_a}^{t_b} x dt, with t_a and t_b the
times at which the tow point's azimuth psi about c (unwrapped) reads psi_i - pi and psi_i + pi
(the window held to the first or last whole revolution near the record's ends). For a circle
flown at a steady rate about a centre that moves slowly (little over one revolution) this mean
is the centre, to second order in the centre's motion over a revolution. Taken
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


def tow_azimuth(towpoint_xy, centre_xy):
    """The tow point's azimuth about ``centre_xy`` (a point, or one per sample), unwrapped, increasing (rad),
    or None under one revolution."""
    p = np.asarray(towpoint_xy, dtype=float)[:, :2] - np.asarray(centre_xy, dtype=float)[..., :2]
    psi = np.unwrap(np.arctan2(p[:, 1], p[:, 0]))
    psi = np.maximum.accumulate(psi * (1.0 if psi[-1] >= psi[0] else -1.0))  # a rare backward step is held
    return psi if psi[-1] - psi[0] >= 2.0 * math.pi else None


def revolution_means(x, psi, t):
    """Per-sample time mean of ``x`` ((N, k)) over one revolution about the sample: from the time the
    azimuth ``psi`` reads psi_i - pi to the time it reads psi_i + pi (held to the first or last whole
    revolution near the ends), (1 / (t_b - t_a)) int x dt, the integral by the trapezoidal rule and
    interpolated at the window's ends, so that the window is exactly one revolution (a one-sample
    excess would shift a 230 m orbit's mean by 230 m / 800 samples = 0.3 m)."""
    x = np.asarray(x, dtype=float)
    t = np.asarray(t, dtype=float)
    a = np.clip(psi - math.pi, psi[0], psi[-1] - 2.0 * math.pi)
    ta, tb = np.interp(a, psi, t), np.interp(a + 2.0 * math.pi, psi, t)
    cum = np.vstack([np.zeros((1, x.shape[1])), np.cumsum(0.5 * (x[1:] + x[:-1]) * np.diff(t)[:, None], axis=0)])
    return np.stack([np.interp(tb, t, cum[:, j]) - np.interp(ta, t, cum[:, j]) for j in range(x.shape[1])],
                    axis=1) / (tb - ta)[:, None]


def flown_centres(t_s, towpoint_xy, target_xy, iterations: int = 1):
    """Per-sample centre of the orbit flown (module docstring), or None under one revolution: the
    revolution mean of the tow point, its azimuth taken about the target first and then about the
    previous pass's centres (one pass: the second changes nothing; about the target, a centre drifting by v over a revolution of period P
    skews the window by ~v P / r rad and the mean by ~v P / 2 pi: 0.05-0.1 m for a GPS's drift)."""
    tp = np.asarray(towpoint_xy, dtype=float)[:, :2]
    psi = tow_azimuth(tp, target_xy)
    if psi is None:
        return None, None
    c = revolution_means(tp, psi, t_s)
    for _ in range(iterations):
        psi = tow_azimuth(tp, c)
        c = revolution_means(tp, psi, t_s)
    return c, psi


def _dist(a, b):
    return np.hypot(a[:, 0] - b[0] if np.ndim(b) == 1 else a[:, 0] - b[:, 0],
                    a[:, 1] - b[1] if np.ndim(b) == 1 else a[:, 1] - b[:, 1])


def drogue_circle(t_s, towpoint_xy, drogue_xy, target_xy, sel=None) -> dict | None:
    """The drogue's circle and the centres' offsets over the samples ``sel`` (module docstring), metres:
    ``drogue_radius_m`` (about its own revolution mean), ``drogue_radius_about_flown_centre_m`` and
    ``drogue_radius_about_target_m``, ``towpoint_radius_m`` (about the flown centre), and the mean and
    largest distance of the flown centre from the target (``flown_centre_offset_*``), of the drogue's
    centre from the flown centre (``drogue_centre_lag_*``) and from the target
    (``drogue_centre_offset_*``). None when the record holds less than one revolution."""
    tp = np.asarray(towpoint_xy, dtype=float)[:, :2]
    d = np.asarray(drogue_xy, dtype=float)[:, :2]
    c = np.asarray(target_xy, dtype=float)[:2]
    ctp, psi = flown_centres(t_s, tp, c)
    if psi is None:
        return None
    cd = revolution_means(d, psi, t_s)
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


def drogue_circle_radius_series(t_s, towpoint_xy, drogue_xy, target_xy):
    """Per-sample distance of the drogue from its own revolution mean (None under one revolution):
    the series whose orbit means the settling check compares (``steady.settling``)."""
    _, psi = flown_centres(t_s, towpoint_xy, target_xy)
    if psi is None:
        return None
    d = np.asarray(drogue_xy, dtype=float)[:, :2]
    return _dist(d, revolution_means(d, psi, t_s))
