"""Closed-loop flight: JSBSim bridge, orbit autopilot, cable co-simulation, flight records.

``Mission``/``fly_mission``/``MissionResult`` (``flighttow.flight.mission``) are the one call for
the validated flight; the modules below it: ``orbit_plan`` (the orbit and its start),
``cosim`` (the loop), ``cable_load`` (the cable as a tow load), ``steady`` (the validation).
"""

__all__ = ["Mission", "MissionResult", "fly_mission"]


def __getattr__(name):
    # imported on first use: jsbsim loads only when a flight is asked for
    if name in __all__:
        from . import mission

        return getattr(mission, name)
    raise AttributeError(f"module 'flighttow.flight' has no attribute {name!r}")
