#!/usr/bin/env python3
"""Linear modes of the three generated JSBSim models, level and in the orbit's turn, against MIL-F-8785C.

    python scripts/aircraft_modes.py [--json modes.json] [--aircraft light ...]

For each aircraft at its default orbit's altitude h and airspeed V (``default_orbit`` with the
0.05 limit margin, the orbit ``flighttow simulate`` flies):

* level: straight and level at (h, V);
* turn: the coordinated level turn at the orbit's turn rate omega and speed V, to the left as
  the default orbit flies (counter-clockwise seen from above; no cable: the tow's pull is left
  out, so C_L is that of the turn without it; the table prints it);
* turn_right: the mirror turn (the propellers' torque, gyroscopic and P-factor moments make the
  two differ; for the fighter's turbine they agree);

both trimmed by ``flighttow.flight.held_trim`` (JSBSim's equations with the rigid body held and
the engines, governors and actuators running: JSBSim's own ``do_trim`` does not trim the
constant-speed propellers, and its turn trim fails for all three at the orbits' 51-67 deg banks).

The linearisation is ``flighttow.flight.held_linear``: central differences of JSBSim's own
body-axis accelerations (and the Euler kinematics) over the rigid-body states (u, w, q, theta,
v, p, r, phi), controls fixed, the powerplant quasi-steady (engines, governor and actuators
settle 16 s at every perturbed state with the rigid body held). JSBSim's ``FGLinearization`` is
not used: it re-runs a 1000-frame trim-mode engine march for each of its ~1000 perturbations and
did not finish in 50 min on the propeller models (see ``held_linear``). Heading, position and
altitude are left out (neutral, or the slow density coupling). Each eigenvalue is classed by its
eigenvector (velocities over V, so every state is in radians): longitudinal if the (u, w, q,
theta) part dominates, else lateral; the two fastest longitudinal roots are the short period,
the two slowest the phugoid; the lateral complex pair is the Dutch roll, the fastest lateral
real root the roll mode, the slowest the spiral (in the turn, where the axes couple, by the
rule in ``classify``).

MIL-F-8785C levels (Class I light, Class III heavy transport, Class IV fighter; Flight Phase
Category B, the loiter/cruise phases an orbit belongs to):

* short period, Table IV (Cat. B): Level 1 0.30 <= zeta <= 2.0, Level 2 0.20 <= zeta <= 2.0,
  Level 3 zeta >= 0.15 (damping only; the frequency requirement, Fig. 2 n/alpha, is not checked);
* phugoid, 3.2.1.2: Level 1 zeta >= 0.04, Level 2 zeta >= 0, Level 3 time to double >= 55 s;
* Dutch roll, Table VI (Cat. B): Level 1 zeta >= 0.08, zeta w >= 0.15 rad/s, w >= 0.4 rad/s;
  Level 2 zeta >= 0.02, zeta w >= 0.05, w >= 0.4; Level 3 zeta >= 0, w >= 0.4;
* roll mode, Table IX (Cat. B, all classes): time constant T_R <= 1.4 s Level 1, 3.0 s Level 2,
  10 s Level 3;
* spiral, Table X (Cat. B): stable, or time to double >= 20 s Level 1, 12 s Level 2, 4 s Level 3.

Writes the table (stdout) and, with ``--json``, the numbers (no NaN: missing modes are null).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from flighttow.flight.aircraft_gen import ROOT_DIR  # noqa: E402
from flighttow.flight.orbit_plan import default_orbit  # noqa: E402

MIL_CLASS = {"light": "I", "orion": "III", "fighter": "IV"}
CASES = {"level": 0.0, "turn": -1.0, "turn_right": 1.0}
"""Turn rate over the orbit's omega (``held_trim``: positive is a right turn). The default orbit is
flown counter-clockwise seen from above (``OrbitCommand.direction`` +1), a left turn: "turn"."""


def _held_trim(name: str, h_m: float, v_m_s: float, turn_rate_rad_s: float):
    """(probe, HeldTrim): a JSBSim probe left at the held-body trim (straight, or the right turn)."""
    from flighttow.flight.held_trim import held_level_trim
    from flighttow.flight.jsbsim_fdm import JSBSimProbe
    from flighttow.units import G0

    probe = JSBSimProbe(name, ROOT_DIR)
    phi0 = math.atan(v_m_s * turn_rate_rad_s / G0)
    x0 = (0.2 if turn_rate_rad_s else 0.1, phi0, 0.8 if turn_rate_rad_s else 0.6, 0.0, 0.0, 0.0)
    tr = held_level_trim(probe, h_m, v_m_s, x0=x0, turn_rate_rad_s=turn_rate_rad_s)
    if not tr.converged:
        raise RuntimeError(f"{name}: held trim did not converge (residual {tr.residual:.2g})")
    return probe, tr


def _linear_modes(probe) -> list:
    """[(eigenvalue, longitudinal share)] of ``held_linear``'s 8 x 8 at the probe's trim."""
    from flighttow.flight import held_linear

    return held_linear.modes(held_linear.system_matrix(probe, held_linear.trim_state(probe)))


def classify(modes: list) -> dict:
    """Short period, phugoid, Dutch roll, roll and spiral roots from (eigenvalue, longitudinal share).

    Three complex pairs and two real roots (the turn, where bank couples the axes): the slowest
    pair is the phugoid, of the other two the more longitudinal one the short period; the
    fastest real root the roll mode, the slowest the spiral. Otherwise by the share (docstring).
    """
    pairs = sorted([m for m in modes if m[0].imag > 1e-6], key=lambda m: abs(m[0]))
    reals = sorted([m for m in modes if abs(m[0].imag) <= 1e-6], key=lambda m: abs(m[0].real))
    if len(pairs) == 3 and len(reals) == 2:
        sp, dr = sorted(pairs[1:], key=lambda m: -m[1])
        conj = lambda m: [m[0], m[0].conjugate()]  # noqa: E731
        return {"phugoid": conj(pairs[0]), "short_period": conj(sp), "dutch_roll": conj(dr),
                "spiral": [reals[0][0]], "roll": [reals[1][0]]}
    lon = sorted([m for m in modes if m[1] >= 0.5], key=lambda m: abs(m[0]))
    lat = [m for m in modes if m[1] < 0.5]
    out = {}
    if len(lon) == 4:
        out["phugoid"] = [m[0] for m in lon[:2]]
        out["short_period"] = [m[0] for m in lon[2:]]
    cplx = [m for m in lat if abs(m[0].imag) > 1e-6]
    real = sorted([m for m in lat if abs(m[0].imag) <= 1e-6], key=lambda m: abs(m[0].real))
    if len(cplx) == 2:
        out["dutch_roll"] = [m[0] for m in cplx]
    if len(real) == 2:
        out["spiral"], out["roll"] = [real[0][0]], [real[1][0]]
    return out


def _oscillatory(roots) -> dict:
    """zeta, w_n (rad/s) of a pair (complex or two reals: then w_n = sqrt(l1 l2), zeta from their sum)."""
    l1, l2 = roots
    prod, tot = (l1 * l2).real, (l1 + l2).real
    if prod <= 0:
        return {"zeta": None, "wn_rad_s": None, "roots": [[r.real, r.imag] for r in roots]}
    wn = math.sqrt(prod)
    return {"zeta": -tot / (2 * wn), "wn_rad_s": wn, "roots": [[r.real, r.imag] for r in roots]}


def _level_sp(z):
    if z is None:
        return 4
    return 1 if 0.30 <= z <= 2.0 else 2 if 0.20 <= z <= 2.0 else 3 if z >= 0.15 else 4


def _level_ph(z, roots):
    if z is not None:
        if z >= 0.04:
            return 1
        if z >= 0:
            return 2
    grow = max(r.real for r in roots)
    return 3 if grow <= 0 or math.log(2) / grow >= 55.0 else 4


def _level_dr(z, wn):
    if z is None:
        return 4
    if z >= 0.08 and z * wn >= 0.15 and wn >= 0.4:
        return 1
    if z >= 0.02 and z * wn >= 0.05 and wn >= 0.4:
        return 2
    return 3 if z >= 0 and wn >= 0.4 else 4


def rate_modes(modes: dict) -> dict:
    """Each mode's numbers and MIL-F-8785C level (module docstring)."""
    out = {}
    if "short_period" in modes:
        sp = _oscillatory(modes["short_period"])
        out["short_period"] = sp | {"level": _level_sp(sp["zeta"])}
    if "phugoid" in modes:
        ph = _oscillatory(modes["phugoid"])
        out["phugoid"] = ph | {"level": _level_ph(ph["zeta"], modes["phugoid"])}
    if "dutch_roll" in modes:
        dr = _oscillatory(modes["dutch_roll"])
        out["dutch_roll"] = dr | {"level": _level_dr(dr["zeta"], dr["wn_rad_s"])}
    if "roll" in modes:
        lam = modes["roll"][0].real
        tr = -1.0 / lam if lam < 0 else None
        lev = 4 if tr is None else 1 if tr <= 1.4 else 2 if tr <= 3.0 else 3 if tr <= 10.0 else 4
        out["roll"] = {"time_constant_s": tr, "root": lam, "level": lev}
    if "spiral" in modes:
        lam = modes["spiral"][0].real
        t2 = math.log(2) / lam if lam > 0 else None
        lev = 1 if t2 is None or t2 >= 20 else 2 if t2 >= 12 else 3 if t2 >= 4 else 4
        out["spiral"] = {"time_to_double_s": t2, "root": lam, "level": lev}
    return out


def aircraft_modes(name: str) -> dict:
    """Level and turn modes of one aircraft at its default orbit's (h, V)."""
    orb = default_orbit(name, 0.05)
    h, r = orb["altitude_m"], orb["radius_m"]
    v = r * orb["omega_rad_s"]
    res = {"aircraft": name, "mil_class": MIL_CLASS.get(name), "altitude_m": h, "airspeed_m_s": v}
    for case, rate in CASES.items():
        probe, tr = _held_trim(name, h, v, rate * orb["omega_rad_s"])
        f = probe.fdm
        found = _linear_modes(probe)
        res[case] = {"linearised": bool(found), "phi_deg": math.degrees(f["attitude/phi-rad"]),
                     "alpha_deg": math.degrees(f["aero/alpha-rad"]), "cl": tr.cl, "trim_residual": tr.residual,
                     "modes": rate_modes(classify(found))}
    return res


def _fmt_mode(key: str, m: dict | None) -> str:
    """One table cell: the eigenvalue, then omega_n and zeta (pairs) or T_R / time to double, and the level."""
    if m is None:
        return "not found"
    if key in ("short_period", "phugoid", "dutch_roll"):
        (re, im), _ = m["roots"]
        if m["zeta"] is None:
            return f"real pair {m['roots'][0][0]:+.4f}, {m['roots'][1][0]:+.4f} (L{m['level']})"
        grow = f", T_2 {math.log(2) / re:.0f} s" if re > 0 else ""
        return f"{re:+.4f} ± {abs(im):.4f}i; w_n {m['wn_rad_s']:.3f}, zeta {m['zeta']:+.3f}{grow} (L{m['level']})"
    if key == "roll":
        tr = m["time_constant_s"]
        return f"{m['root']:+.3f}; T_R {tr:.2f} s (L{m['level']})" if tr else f"{m['root']:+.3f}; unstable (L{m['level']})"
    t2 = m["time_to_double_s"]
    return f"{m['root']:+.4f}; stable (L1)" if t2 is None else f"{m['root']:+.4f}; T_2 {t2:.1f} s (L{m['level']})"


def markdown_table(results: list) -> str:
    """The modes as a markdown table: one row per aircraft and case."""
    keys = ("short_period", "phugoid", "dutch_roll", "roll", "spiral")
    rows = ["| aircraft (class) | case | C_L | " + " | ".join(k.replace("_", " ") for k in keys) + " |", "|---" * (3 + len(keys)) + "|"]
    for r in results:
        for case in CASES:
            c = r[case]
            cells = [_fmt_mode(k, c["modes"].get(k)) if c["linearised"] else "NaN linearisation" for k in keys]
            rows.append(f"| {r['aircraft']} ({r['mil_class']}) | {case} | {c['cl']:.3f} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def main(argv=None) -> int:
    """Print the modes table (and write JSON with --json)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--aircraft", nargs="*", default=["orion", "light", "fighter"], choices=["orion", "light", "fighter"])
    p.add_argument("--json", default=None, help="write the numbers to this file")
    p.add_argument("--markdown", action="store_true", help="also print the table for docs/flight.md")
    args = p.parse_args(argv)
    results = [aircraft_modes(n) for n in args.aircraft]
    if args.markdown:
        print(markdown_table(results))
    for r in results:
        print(f"{r['aircraft']} (MIL-F-8785C Class {r['mil_class']}, Cat. B) at h {r['altitude_m']:.0f} m, V {r['airspeed_m_s']:.1f} m/s")
        for case in CASES:
            c = r[case]
            print(f"  {case}: phi {c['phi_deg']:.1f} deg, alpha {c['alpha_deg']:.2f} deg, C_L {c['cl']:.3f}"
                  + ("" if c["linearised"] else ": JSBSim's linearisation returned NaN here"))
            for key in ("short_period", "phugoid", "dutch_roll", "roll", "spiral"):
                print(f"    {key:13s} {_fmt_mode(key, c['modes'].get(key))}")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1, default=lambda o: [o.real, o.imag], allow_nan=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
