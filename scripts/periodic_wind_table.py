#!/usr/bin/env python
"""The wind.md baseline table (/work/shared/notes/wind.md) recomputed as periodic states.

Each row of wind.md was measured by a long time integration (1500-1800 s, path changes ramped in
over 300 s, statistics over the last 4 orbits). Here every row is solved directly with
``flighttow.periodic.solve_periodic`` (n = 200, the same cable model and integrator) and printed
next to the wind.md figures. Rows wind.md has that ``TowPath`` cannot express (constant
airspeed) are skipped. Readings of wind.md's path words: "ellipse 20 m (cos 2 theta)" is
``ellipse_m = 20`` (radius r + 20 cos 2 phi), "(sin 2 theta)" the same turned by 45 deg;
"tilt 20 m (z cos theta)" is ``altitude_cos_m = 20``; "speed modulation 0.1" ``speed_sin = 0.1``,
"phase modulation 0.1" ``speed_cos = 0.1``; the 50 kg drogue keeps C_D A = 2 m^2.

Usage:  python scripts/periodic_wind_table.py [--n 200] [--rows 0 1 ...] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from flighttow.cable.model import CableModel  # noqa: E402
from flighttow.equilibrium import solve_equilibrium  # noqa: E402
from flighttow.periodic import solve_periodic  # noqa: E402
from flighttow.specs import CableSpec, DrogueSpec, material  # noqa: E402
from flighttow.tow_path import TowPath  # noqa: E402

BASE = {"radius_m": 229.17, "omega_rad_s": 0.23267, "diameter_m": 1.303e-3, "length_m": 3000.0,
        "drogue_kg": 10.0, "wind_m_s": 5.0}

ROWS = [
    # label, case overrides, TowPath extras, wind.md (mean x, y, z, excursion, altitude range, T min, T max)
    ("circle about the origin, constant ground speed", {}, {}, (1601, 55, 510, 27.9, 112, 45, 623)),
    ("+ ellipse 20 m (cos 2 theta)", {}, {"ellipse_m": 20.0}, (1592, 55, 505, 29.2, 120, 56, 816)),
    ("+ ellipse 20 m (sin 2 theta)", {}, {"ellipse_m": 20.0, "ellipse_angle_rad": math.pi / 4}, (1611, 48, 520, 26.7, 112, 39, 563)),
    ("+ tilt 20 m (z cos theta)", {}, {"altitude_cos_m": 20.0}, (1590, 51, 499, 25.3, 105, 51, 539)),
    ("+ tilt 20 m (z sin theta)", {}, {"altitude_sin_m": 20.0}, (1605, 62, 516, 28.2, 113, 44, 634)),
    ("+ speed modulation 0.1", {}, {"speed_sin": 0.1}, (1580, 51, 498, 25.5, 105, 53, 542)),
    ("+ phase modulation 0.1", {}, {"speed_cos": 0.1}, (1595, 56, 510, 27.0, 109, 46, 569)),
    ("50 kg drogue on its optimum", {"radius_m": 220.93, "omega_rad_s": 0.233, "diameter_m": 2.36e-3, "drogue_kg": 50.0}, {}, (788, 74, 123, 15.5, 166, 228, 1345)),
    ("4 km cable", {"length_m": 4000.0}, {}, (2191, 58, 705, 33.2, 125, 46, 691)),
    ("2 m/s wind, plain circle", {"wind_m_s": 2.0}, {}, (473, 28, 43, 4.7, 62, 95, 223)),
]


def solve_row(i: int, n: int) -> dict:
    """Periodic state of wind.md row ``i`` at n masses; a dict of its figures and wind.md's."""
    label, over, extras, ref = ROWS[i]
    case = {**BASE, **over}
    cable = CableSpec(length_m=case["length_m"], diameter_m=case["diameter_m"], n_masses=n, material=material("spectra"))
    drogue = DrogueSpec(mass_kg=case["drogue_kg"], cda_m2=2.0)
    eq = solve_equilibrium(cable, drogue, case["radius_m"], case["omega_rad_s"])
    path = TowPath(case["radius_m"], case["omega_rad_s"], eq.towpoint_altitude_m, **extras)
    model = CableModel.from_specs(cable, drogue, (case["wind_m_s"], 0.0, 0.0))
    t0 = time.perf_counter()
    ps = solve_periodic(model, path, floquet=4)
    wall = time.perf_counter() - t0
    d = ps.as_dict()
    return {"row": i, "label": label, "n": n, "wall_s": wall, "period_maps": ps.period_maps,
            "mean": d["drogue_mean_enu_m"], "excursion_m": d["excursion_radius_m"],
            "altitude_range_m": d["altitude_range_m"], "tension_n": [d["top_tension_min_n"], d["top_tension_max_n"]],
            "harmonics": d["first_harmonic_cos_sin_m"], "multipliers_abs": d["floquet"]["abs"],
            "wind_md": {"mean": ref[:3], "excursion_m": ref[3], "altitude_range_m": ref[4], "tension_n": ref[5:]}}


def main(argv=None) -> int:
    """Solve the rows and print the comparison table."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=200, help="lumped masses (default 200, as wind.md)")
    ap.add_argument("--rows", type=int, nargs="+", default=list(range(len(ROWS))), help="row indices")
    ap.add_argument("--out", default=None, help="JSON output file")
    args = ap.parse_args(argv)
    out = []
    print("| path | drogue mean (x, y, z) m | excursion m | altitude range m | tension N | max abs(mu) | wall s |")
    print("|---|---|---|---|---|---|---|")
    for i in args.rows:
        r = solve_row(i, args.n)
        w = r["wind_md"]
        m = r["mean"]
        print(f"| {r['label']} | ({m[0]:.1f}, {m[1]:.1f}, {m[2]:.1f}) [{w['mean'][0]}, {w['mean'][1]}, {w['mean'][2]}] "
              f"| {r['excursion_m']:.1f} [{w['excursion_m']}] | {r['altitude_range_m']:.1f} [{w['altitude_range_m']}] "
              f"| {r['tension_n'][0]:.0f}-{r['tension_n'][1]:.0f} [{w['tension_n'][0]}-{w['tension_n'][1]}] "
              f"| {max(r['multipliers_abs']):.3f} | {r['wall_s']:.1f} |", flush=True)
        out.append(r)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(out, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
