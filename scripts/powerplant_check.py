#!/usr/bin/env python3
"""Measure the propeller powerplants in JSBSim: thrust power at the orbit, throttle law, torque, lapse.

    python scripts/powerplant_check.py [--json out.json] [--aircraft light orion]

With the rigid body held (``JSBSimProbe.held_thrust_at_throttle``, 15 s for the governor,
throttle servo and spool to settle) at the design point (h_d, V_d) of ``Airframe``:

* full-throttle thrust power F_t V against the preset's P_max (the sizing's check; the
  piston's ``power_calibration`` is set from it);
* the throttle law: thrust / full thrust at throttle 0, 0.1, ..., 1 (``Airframe.throttle_table``,
  what the autopilot inverts);
* the propellers' torque reaction (body roll moment of the propulsion, N m) at full throttle;
* full-throttle thrust power at other altitudes and speeds (how power varies with them);
* the straight and level trim at the design point (``held_trim``: JSBSim's equations, engines
  running): the aileron that balances the propellers' torque, and the torque.

Prints a table; ``--json`` writes the numbers.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from flighttow.flight.aircraft_gen import ROOT_DIR  # noqa: E402
from flighttow.flight.airframes import AIRFRAMES  # noqa: E402
from flighttow.flight.jsbsim_fdm import JSBSimProbe  # noqa: E402
from flighttow.specs import AIRCRAFT  # noqa: E402
from flighttow.units import FT  # noqa: E402

LBF_FT_N_M = 1.35581795


def held(probe, h, v, throttle):
    """(thrust N, propulsion roll moment N m) with the rigid body held at (h, V), level, alpha 0.1 rad."""
    t = probe.held_thrust_at_throttle(h, v, 0.1, throttle, settle_s=15.0)
    return t, probe.fdm["moments/l-prop-lbsft"] * LBF_FT_N_M


def measure(name: str) -> dict:
    """The measurements of the module docstring for one propeller aircraft."""
    ac, fr = AIRCRAFT[name], AIRFRAMES[name]
    probe = JSBSimProbe(name, ROOT_DIR)
    h, v = fr.design_altitude_m, fr.design_airspeed_m_s
    full, roll = held(probe, h, v, 1.0)
    table = [(float(t), held(probe, h, v, float(t))[0] / full) for t in np.linspace(0.0, 1.0, 11)]
    lapse = []
    for hh in (0.0, h, h + 2000.0):
        for vv in (0.8 * v, v, 1.3 * v):
            lapse.append({"altitude_m": hh, "airspeed_m_s": vv, "thrust_power_w": held(probe, hh, vv, 1.0)[0] * vv})
    from flighttow.flight.held_trim import held_level_trim

    tr = held_level_trim(JSBSimProbe(name, ROOT_DIR), h, v)
    trim = {"converged": tr.converged, "alpha_deg": float(np.degrees(tr.alpha_rad)), "cl": tr.cl, "thrust_n": tr.thrust_n,
            "aileron_deg": float(np.degrees(tr.aileron_rad)), "rudder_deg": float(np.degrees(tr.rudder_rad)),
            "propulsion_roll_moment_n_m": tr.propulsion_roll_moment_n_m, "throttle": tr.throttle}
    return {"aircraft": name, "level_trim": trim, "design_altitude_m": h, "design_airspeed_m_s": v,
            "thrust_power_w": full * v, "power_max_w": ac.power_max_w, "ratio": full * v / ac.power_max_w,
            "roll_moment_n_m": roll, "throttle_table": table, "lapse": lapse,
            "propeller_rpm": probe.fdm["propulsion/engine/propeller-rpm"],
            "blade_angle_deg": probe.fdm["propulsion/engine/blade-angle"], "vt_check_m_s": probe.fdm["velocities/vt-fps"] * FT}


def main(argv=None) -> int:
    """Print (and with --json write) the measurements."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--aircraft", nargs="*", default=[n for n, fr in AIRFRAMES.items() if fr.engine_kind != "turbine"])
    p.add_argument("--json", default=None)
    args = p.parse_args(argv)
    out = [measure(n) for n in args.aircraft]
    for r in out:
        print(f"{r['aircraft']}: at h {r['design_altitude_m']:.0f} m, V {r['design_airspeed_m_s']:.2f} m/s, full throttle: "
              f"F_t V {r['thrust_power_w'] / 1e3:.2f} kW vs P_max {r['power_max_w'] / 1e3:.2f} kW (ratio {r['ratio']:.4f}); "
              f"propeller {r['propeller_rpm']:.0f} rpm, blade {r['blade_angle_deg']:.2f} deg; propulsion roll moment {r['roll_moment_n_m']:.0f} N m")
        print("  throttle law (throttle, thrust / full): " + ", ".join(f"({t:.1f}, {x:.4f})" for t, x in r["throttle_table"]))
        t = r["level_trim"]
        print(f"  level trim at the design point (held, converged {t['converged']}): C_L {t['cl']:.3f}, alpha {t['alpha_deg']:.2f} deg, "
              f"thrust {t['thrust_n']:.0f} N, aileron {t['aileron_deg']:+.3f} deg, rudder {t['rudder_deg']:+.3f} deg, "
              f"propeller roll moment {t['propulsion_roll_moment_n_m']:.0f} N m")
        for e in r["lapse"]:
            print(f"  h {e['altitude_m']:6.0f} m  V {e['airspeed_m_s']:6.1f} m/s  F_t V {e['thrust_power_w'] / 1e3:9.1f} kW"
                  f"  ({e['thrust_power_w'] / r['power_max_w']:.3f} P_max)")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
