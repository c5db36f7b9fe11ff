"""Holding the drogue over its target in flight: a drogue GPS and an outer loop on the orbit.

The designed path (``flighttow.wind_design.compensate``) puts the periodic drogue mean on the
target in the model; in flight the autopilot's tracking, the aircraft's lever arm, the
co-simulation and any error of the model leave a residual offset. The outer loop measures the
drogue with a GPS and, once per orbit, moves the commanded circle against the measured error:

    e_k = mean over orbit k of (p_gps - p_target)                 (ENU, m)
    c_{k+1} = c_k - K e_k,h        h_{k+1} = h_k - K e_k,z           (centre, altitude)

an integral law sampled once per orbit (period T). Horizontally the plant is exactly a unit
gain in steady state (translation invariance in a wind that depends on altitude only) and
vertically nearly so, with the cable's slowest mode as its lag (the drogue spiral mode,
time constant ~60 s ~ 2 T for the baseline cable, Table 3); K = 0.3 per orbit keeps the loop
well inside its stability limit for such a lag and averages the GPS noise over the orbit
(sigma / sqrt(T f)). Steps are capped at ``max_step_m`` per orbit and the altitude at
``altitude_limits_m``. The first correction waits ``settle_orbits`` (the start's transient).

The GPS (``DrogueGPS``): samples the drogue's true position at ``rate_hz`` with independent
Gaussian noise of ``noise_m`` (1 sigma, each axis) from a seeded generator, delivered
``delay_s`` late.

Tests: tests/test_station_keeper.py (the GPS's rate, noise and delay statistics; the loop
against a first-order plant with a known lag converges to the target and is deterministic).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import replace

import numpy as np

from ..specs import check_range


class DrogueGPS:
    """A GPS on the drogue: ``rate_hz`` fixes with Gaussian noise ``noise_m`` (1 sigma per axis), ``delay_s`` late."""

    def __init__(self, rate_hz: float = 2.0, noise_m: float = 2.0, delay_s: float = 0.2, seed: int = 1):
        self.rate_hz = check_range("drogue-gps-rate", rate_hz, 0.1, 50.0, unit="Hz")
        self.noise_m = check_range("drogue-gps-noise", noise_m, 0.0, 100.0, unit="m")
        self.delay_s = check_range("drogue-gps-delay", delay_s, 0.0, 10.0, unit="s")
        self.seed = int(seed)
        self._rng = np.random.default_rng(self.seed)
        self._next_t = 0.0
        self._pending: deque = deque()

    def __call__(self, t_s: float, true_enu_m):
        """Take a fix when one is due; return the fixes delivered by ``t_s`` as [(t_fix, pos (3,))]."""
        if t_s + 1e-9 >= self._next_t:
            noise = self._rng.normal(0.0, self.noise_m, 3) if self.noise_m > 0 else np.zeros(3)
            self._pending.append((float(t_s), np.asarray(true_enu_m, dtype=float) + noise))
            self._next_t += 1.0 / self.rate_hz
            if self._next_t <= t_s:
                self._next_t = t_s + 1.0 / self.rate_hz
        out = []
        while self._pending and self._pending[0][0] + self.delay_s <= t_s + 1e-9:
            out.append(self._pending.popleft())
        return out

    def as_dict(self) -> dict:
        """The sensor's settings (for the JSON)."""
        return {"rate_hz": self.rate_hz, "noise_m": self.noise_m, "delay_s": self.delay_s, "seed": self.seed}


class StationKeeper:
    """The outer loop as a ``cosim.fly`` schedule: ``keeper(t) -> OrbitCommand | None``.

    ``cmd``: the designed orbit command; ``drogue``: a callable returning the drogue's true
    position (e.g. ``lambda: load.drogue_enu_m``); ``target_enu_m``: the target point;
    ``period_s``: the orbit period (one correction per orbit). ``history``: one entry per
    correction (time, mean error, new centre and altitude).
    """

    def __init__(self, cmd, drogue, target_enu_m, period_s: float, *, gain: float = 0.3, gps: DrogueGPS | None = None,
                 settle_orbits: int = 2, max_step_m: float = 50.0, altitude_limits_m=(200.0, 15000.0)):
        self.cmd = cmd
        self.drogue = drogue
        self.target = np.asarray(target_enu_m, dtype=float)
        self.period_s = check_range("period", period_s, 0, 1e5, lo_open=True, unit="s")
        self.gain = check_range("keeper-gain", gain, 0.0, 1.0)
        self.gps = DrogueGPS() if gps is None else gps
        self.settle_orbits = int(settle_orbits)
        self.max_step_m = float(max_step_m)
        self.altitude_limits_m = tuple(float(a) for a in altitude_limits_m)
        self._sum = np.zeros(3)
        self._count = 0
        self._window_end = self.period_s * (1 + self.settle_orbits)
        self._window_start = self._window_end - self.period_s
        self.history: list[dict] = []
        self.fixes = 0

    def __call__(self, t_s: float):
        """Feed the GPS; at the end of each orbit window move the command against the mean error."""
        for t_fix, p in self.gps(t_s, self.drogue()):
            self.fixes += 1
            if t_fix >= self._window_start:
                self._sum += p
                self._count += 1
        if t_s + 1e-9 < self._window_end:
            return None
        new = None
        if self._count > 0 and self.gain > 0:
            err = self._sum / self._count - self.target
            step = -self.gain * err
            norm = math.hypot(step[0], step[1])
            if norm > self.max_step_m:
                step[:2] *= self.max_step_m / norm
            step[2] = float(np.clip(step[2], -self.max_step_m, self.max_step_m))
            c = self.cmd.centre_enu_m
            alt = float(np.clip(self.cmd.altitude_m + step[2], *self.altitude_limits_m))
            new = replace(self.cmd, centre_enu_m=(float(c[0] + step[0]), float(c[1] + step[1])), altitude_m=alt)
            self.history.append({"t_s": float(t_s), "error_enu_m": [float(v) for v in err],
                                 "centre_en_m": list(new.centre_enu_m), "altitude_m": alt, "fixes": self._count})
            self.cmd = new
        self._sum[:] = 0.0
        self._count = 0
        self._window_start = self._window_end
        self._window_end += self.period_s
        return new

    def as_dict(self) -> dict:
        """Settings and the last correction (for the JSON)."""
        last = self.history[-1] if self.history else None
        return {"gain_per_orbit": self.gain, "period_s": self.period_s, "settle_orbits": self.settle_orbits,
                "corrections": len(self.history), "gps": self.gps.as_dict(), "gps_fixes": self.fixes,
                "last_correction": last, "final_centre_en_m": list(self.cmd.centre_enu_m),
                "final_altitude_m": self.cmd.altitude_m}
