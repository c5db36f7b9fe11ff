#!/usr/bin/env python3
"""The autopilot's closed-loop damping of the slow longitudinal (phugoid) motion in the orbit.

    python scripts/closed_loop_modes.py [--aircraft fighter ...] [--json out.json]

Each aircraft flies its default orbit (``default_orbit`` with the 0.05 limit margin, no cable,
or with ``--cable`` the cable from its equilibrium as ``flighttow simulate`` starts it; calm air, ideal sensors: the autopilot on the truth, as ``simulate --ideal-sensors``) for
``--settle`` s; then the altitude command steps by ``--step-altitude`` m (one flight) or the
airspeed command by ``--step-airspeed`` m/s (a second flight). The error of the stepped quantity
(altitude after the altitude step, airspeed after the airspeed step), sampled every 0.2 s for
``--window`` s, minus the same flight without the step (so what the orbit itself forces at its
own frequency, the Earth's rotation seen along the circle, cancels), is fitted by the matrix
pencil (``flighttow.flight.mode_fit``, order from the singular values): the closed loop's roots
that carry it. Reported: every root whose amplitude is at least 5 % of the largest, with
omega_n and zeta, and the least-damped of them rated as a phugoid against MIL-F-8785C 3.2.1.2
(Level 1 zeta >= 0.04, Level 2 zeta >= 0, Level 3 time to double >= 55 s) as if it were the
airframe's. The open-loop roots to compare with: ``scripts/aircraft_modes.py``, row "turn".
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from flighttow.flight.autopilot import OrbitCommand  # noqa: E402
from flighttow.flight.cosim import FlightSetup, fly  # noqa: E402
from flighttow.flight.mode_fit import amplitudes, describe, matrix_pencil  # noqa: E402
from flighttow.flight.orbit_plan import default_orbit  # noqa: E402
from flighttow.specs import aircraft  # noqa: E402

SAMPLE_S = 0.2


def _command(name: str) -> OrbitCommand:
    orb = default_orbit(name, 0.05)
    r = orb["radius_m"]
    return OrbitCommand((0.0, 0.0), r, orb["altitude_m"], orb["omega_rad_s"] * r, 1)


def _flight(name: str, duration_s: float, cable: bool):
    """(setup, load) of the default orbit: no cable, or the cable on its equilibrium (``Mission``'s own start)."""
    if not cable:
        return FlightSetup(aircraft(name), _command(name), duration_s=duration_s), None
    from flighttow.flight.mission import Mission, _prepare

    prep = _prepare(Mission(aircraft=name, duration_s=duration_s, ideal_sensors=True))
    return prep[5], prep[6]


def _errors(name: str, settle_s: float, window_s: float, d_alt_m: float, d_v_m_s: float, cable: bool = False):
    """Errors (altitude, airspeed, radius) against the stepped command, every SAMPLE_S from settle_s + 1 s."""
    setup, load = _flight(name, settle_s + window_s, cable)
    c0 = setup.orbit
    c1 = replace(c0, altitude_m=c0.altitude_m + d_alt_m, airspeed_m_s=c0.airspeed_m_s + d_v_m_s)
    done = []

    def schedule(t):
        if t >= settle_s and not done:
            done.append(t)
            return c1
        return None

    rec = fly(setup, load, schedule=schedule, progress=False)
    t = np.arange(settle_s + 1.0, settle_s + window_s, SAMPLE_S)
    r = np.hypot(rec.pos_enu_m[:, 0], rec.pos_enu_m[:, 1])
    errs = [rec.pos_enu_m[:, 2] - c1.altitude_m, rec.airspeed_m_s - c1.airspeed_m_s, r - c1.radius_m]
    return np.array([np.interp(t, rec.t_s, e) for e in errs])


def step_errors(name: str, settle_s: float, window_s: float, d_alt_m: float, d_v_m_s: float, baseline=None,
                cable: bool = False):
    """(dt, errors 3 x N) of the step at ``settle_s`` minus the same flight without it (``baseline``).

    The difference removes what the orbit itself forces at its own frequency (Earth rotation
    seen along the circle, the start's transient), leaving the response to the step alone.
    """
    if baseline is None:
        baseline = _errors(name, settle_s, window_s, 0.0, 0.0, cable)
    return SAMPLE_S, _errors(name, settle_s, window_s, d_alt_m, d_v_m_s, cable) - baseline


def fit_roots(dt: float, err: np.ndarray) -> list:
    """The roots (module docstring) of one step response ``err`` (1 x N), least damped first."""
    lam = [l for l in matrix_pencil(err, dt) if abs(l) > 1e-3 and l.imag >= -1e-9]
    if not lam:
        return []
    full = lam + [l.conjugate() for l in lam if l.imag > 1e-9] + [0.0]
    amp = amplitudes(err, dt, full)[0, : len(lam)]
    keep = [k for k in range(len(lam)) if amp[k] >= 0.05 * amp.max()]
    out = [describe(lam[k]) | {"share": float(amp[k] / amp.max())} for k in keep]
    return sorted(out, key=lambda d: d["zeta"] if d["zeta"] is not None else 9.0)


def phugoid_level(d: dict) -> int:
    """MIL-F-8785C 3.2.1.2 level of a root rated as a phugoid."""
    z = d["zeta"]
    if z is not None and z >= 0.04:
        return 1
    if z is not None and z >= 0:
        return 2
    return 3 if math.log(2) / d["real"] >= 55.0 else 4


def main(argv=None) -> int:
    """Fly the steps, print the closed-loop roots (and write JSON with --json)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--aircraft", nargs="*", default=["orion", "light", "fighter"], choices=["orion", "light", "fighter"])
    p.add_argument("--settle", type=float, default=40.0, help="s flown before the step")
    p.add_argument("--window", type=float, default=60.0, help="s of response fitted")
    p.add_argument("--step-altitude", type=float, default=5.0, help="m")
    p.add_argument("--step-airspeed", type=float, default=1.0, help="m/s")
    p.add_argument("--cable", action="store_true", help="fly with the cable (simulate's default start) instead of none")
    p.add_argument("--json", default=None)
    a = p.parse_args(argv)
    for opt, val, lo, hi in (("--settle", a.settle, 5.0, 600.0), ("--window", a.window, 20.0, 600.0),
                             ("--step-altitude", abs(a.step_altitude), 0.1, 50.0),
                             ("--step-airspeed", abs(a.step_airspeed), 0.05, 10.0)):
        if not lo <= val <= hi:
            p.error(f"{opt} = {val:g} is out of range: valid range is [{lo:g}, {hi:g}]")
    out = []
    for name in a.aircraft:
        base = _errors(name, a.settle, a.window, 0.0, 0.0, a.cable)
        for case, dh, dv in (("altitude", a.step_altitude, 0.0), ("airspeed", 0.0, a.step_airspeed)):
            dt, err = step_errors(name, a.settle, a.window, dh, dv, base, a.cable)
            roots = fit_roots(dt, err[[0 if case == "altitude" else 1]])
            least = roots[0] if roots else None
            out.append({"aircraft": name, "cable": a.cable, "step": case, "roots": roots,
                        "least_damped": least, "level_as_phugoid": phugoid_level(least) if least else None})
            print(f"{name:8s} {case:8s} step: " + "; ".join(
                f"wn {d['wn_rad_s']:.3f} rad/s zeta {d['zeta']:.3f} (amplitude {d['share']:.2f})"
                for d in roots) + (f"  -> least damped L{out[-1]['level_as_phugoid']}" if least else ""))
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1, allow_nan=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
