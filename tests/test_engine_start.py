"""A flight starts with its engines settled at the trim throttle: no thrust spike, no spool-up.

JSBSim's engine start (``propulsion/set-running``) marches the engines to a steady state at full
throttle, and its ``run_ic`` puts turbines and turboprops back to idle N1 at their next step;
``JSBSimAircraft.set_initial_state`` settles engines, governors and propellers with the rigid
body held and restarts without that reset (flighttow/flight/jsbsim_fdm.py, ``_settle_engines``,
``run_ic_keeping_engines``). Before, the first 3 s of the default orbits' flights went from
-1.3 kN to 91 kN of thrust on the orion (trim 62 kN) and from 160 kN down to 36 kN on the
fighter (trim 46 kN).

Truths: the point-mass trim's thrust at the orbit (``trim_turn``, the autopilot's own aim);
the governor's set point (the airframe's governed propeller speed); a held body's engines in a
steady state do not change their thrust.
"""

from __future__ import annotations

import numpy as np
import pytest

from flighttow.flight.airframes import airframe
from flighttow.flight.autopilot import OrbitCommand
from flighttow.flight.cosim import FlightSetup, fly, start_on_orbit
from flighttow.flight.jsbsim_fdm import _FREEZE, JSBSimAircraft
from flighttow.geodesy import LocalFrame
from flighttow.specs import aircraft
from flighttow.units import LBF

ORBITS = {"orion": (501.71, 0.2120, 1921.2), "light": (229.17, 0.2327, 2868.6), "fighter": (608.07, 0.1926, 1505.6)}
THRUST_BAND = 0.05
"""Thrust within 5 % of the point-mass trim's over a flight's first 3 s (the autopilot trims the rest)."""
THRUST_STEP = 0.01
"""No change of thrust larger than 1 % of the trim's between two records (1/30 s)."""


def _cmd(name):
    r, w, h = ORBITS[name]
    return OrbitCommand((0.0, 0.0), r, h, w * r, 1)


@pytest.mark.parametrize("name", tuple(ORBITS))
def test_engines_are_settled_before_the_first_step(name):
    """Held at the initial state after the start, the engines keep their thrust and speed for 2 s."""
    a = JSBSimAircraft(name, LocalFrame(45.0, 0.0, 0.0))
    start_on_orbit(a, aircraft(name), _cmd(name))
    f, fr = a.fdm, airframe(name)
    assert a.time_s == 0.0
    t0 = f["forces/fbx-prop-lbs"] * LBF
    for p in _FREEZE:
        f[p] = 0
    thrust, rpm = [], []
    for _ in range(240):
        a.step()
        thrust.append(f["forces/fbx-prop-lbs"] * LBF)
        if fr.engine_kind != "turbine":
            rpm.append(f["propulsion/engine[0]/propeller-rpm"])
    assert np.max(np.abs(np.array(thrust) - t0)) < 1e-3 * t0
    if rpm:  # the governor holds the propeller at its set point from the first step
        assert np.max(np.abs(np.array(rpm) - fr.prop_rpm)) < 1e-3 * fr.prop_rpm


@pytest.mark.parametrize("name", tuple(ORBITS))
def test_first_seconds_of_a_flight_have_no_thrust_transient(name):
    from flighttow.trim import trim_turn

    ac, cmd = aircraft(name), _cmd(name)
    t_trim = trim_turn(ac, cmd.radius_m, cmd.omega_rad_s, cmd.altitude_m).thrust_n
    rec = fly(FlightSetup(ac, cmd, duration_s=3.0), progress=False)
    t = rec.thrust_n
    assert np.max(np.abs(t / t_trim - 1.0)) < THRUST_BAND
    assert np.max(np.abs(np.diff(t))) < THRUST_STEP * t_trim
