"""The drogue GPS and the station-keeping outer loop (flighttow.flight.station_keeper)."""

import math

import numpy as np
import pytest

from flighttow.flight.autopilot import OrbitCommand
from flighttow.flight.station_keeper import DrogueGPS, StationKeeper


def test_gps_rate_noise_and_delay():
    gps = DrogueGPS(rate_hz=2.0, noise_m=3.0, delay_s=0.5, seed=7)
    fixes = []
    dt = 1.0 / 60.0
    for k in range(int(2000 / dt)):
        t = k * dt
        for t_fix, p in gps(t, (10.0, -5.0, 100.0)):
            fixes.append((t, t_fix, p))
    assert len(fixes) == pytest.approx(4000, abs=3)                            # 2 Hz over 2000 s
    lags = np.array([t - tf for t, tf, _ in fixes])
    assert lags.min() >= 0.5 - 1e-9 and lags.max() < 0.5 + dt + 1e-9           # delivered 0.5 s late
    err = np.array([p for _, _, p in fixes]) - (10.0, -5.0, 100.0)
    assert np.allclose(err.mean(axis=0), 0.0, atol=4 * 3.0 / math.sqrt(len(err)))
    assert np.allclose(err.std(axis=0), 3.0, rtol=0.05)
    # the same seed gives the same fixes
    again = DrogueGPS(rate_hz=2.0, noise_m=3.0, delay_s=0.5, seed=7)
    first = [f for k in range(200) for f in again(k * dt, (10.0, -5.0, 100.0))]
    assert np.array_equal(first[0][1], fixes[0][2])


def test_gps_refuses_bad_settings():
    with pytest.raises(ValueError, match="drogue-gps-rate"):
        DrogueGPS(rate_hz=0.0)
    with pytest.raises(ValueError, match="drogue-gps-noise"):
        DrogueGPS(noise_m=float("nan"))


def test_loop_brings_a_lagged_plant_onto_the_target():
    """Plant: the drogue follows (centre + offset, altitude - drop) through a first-order lag of
    60 s (the cable's slowest mode), plus an orbit-periodic excursion; the loop must remove a
    40 m / -30 m initial error to within 1 m in 40 orbits (GPS noise 2 m) and hold it there."""
    period, tau, dt = 27.0, 60.0, 0.1
    offset = np.array([-1600.0, -55.0, -2360.0])   # drogue mean = (centre, altitude) + offset
    cmd = OrbitCommand((1640.0, 55.0), 229.0, 2330.0, 53.3)        # 40 m off east, -30 m low
    state = {"p": np.array([cmd.centre_enu_m[0], cmd.centre_enu_m[1], cmd.altitude_m]) + offset}
    keeper = StationKeeper(cmd, lambda: state["p"] + (20 * math.cos(2 * math.pi * state["t"] / period), 0, 0),
                           (0.0, 0.0, 0.0), period, gain=0.3, gps=DrogueGPS(rate_hz=2.0, noise_m=2.0, seed=3))
    c = cmd
    errs = []
    for k in range(int(60 * period / dt)):
        state["t"] = k * dt
        new = keeper(state["t"])
        if new is not None:
            c = new
        goal = np.array([c.centre_enu_m[0], c.centre_enu_m[1], c.altitude_m]) + offset
        state["p"] = state["p"] + (goal - state["p"]) * dt / tau
        errs.append(state["p"].copy())
    errs = np.array(errs)
    late = errs[int(40 * period / dt):]
    assert np.max(np.linalg.norm(late, axis=1)) < 1.0
    assert len(keeper.history) >= 55
    assert abs(errs[int(2 * period / dt), 0] - 40.0) < 1.0        # nothing moved during the settle orbits
