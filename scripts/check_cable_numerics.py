#!/usr/bin/env python
"""Accuracy of the implicit cable integrator against the explicit reference (issue 12).

Runs, each twice (``--integrator explicit`` and ``implicit``, both with the centred lumping):

* ``tow``: the light baseline (L = 3000 m, d = 1.27 mm, n = 200, r = 213.78 m, omega = 0.246
  rad/s) from the equilibrium start for ``--tow-s`` seconds (600);
* ``simulate``: each aircraft's default orbit for ``--flight-s`` seconds (600), and the light
  aircraft with ``--kick 10`` (the kick response's fitted decay rate).

and prints, per pair: the RMS difference of the tow-point force magnitude over the run relative
to the explicit run's mean, the largest distance between the two drogue paths (absolute and
relative to the drogue's mean orbit radius), the real-time factors, and, for the flights, the
steady validation rows that differ in their printed digits. Numbers go to JSON (``--out``).

Usage: python scripts/check_cable_numerics.py [--tow-s 600] [--flight-s 600] [--aircraft light orion fighter]
       [--no-kick] [--out check_cable_numerics.json]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from flighttow.cli import main as cli  # noqa: E402


def _run(argv: list[str]) -> dict:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = cli(argv + ["--json"])
    if code != 0:
        raise SystemExit(f"flighttow {' '.join(argv)} exited {code}")
    return json.loads(buf.getvalue())


def _compare(f_e, d_e, f_i, d_i) -> dict:
    """Pull RMS and drogue-path differences of two runs on the same time grid."""
    m = min(len(f_e), len(f_i))
    pe, pi = np.linalg.norm(f_e[1:m], axis=1), np.linalg.norm(f_i[1:m], axis=1)
    radius = float(np.mean(np.hypot(d_e[:m, 0] - d_e[:m, 0].mean(), d_e[:m, 1] - d_e[:m, 1].mean())))
    dist = np.linalg.norm(d_i[:m] - d_e[:m], axis=1)
    horiz = np.linalg.norm(d_i[:m, :2] - d_e[:m, :2], axis=1)
    return {"tension_rms_rel": float(np.sqrt(np.mean((pi - pe) ** 2)) / np.mean(pe)),
            "tension_mean_explicit_n": float(np.mean(pe)), "tension_mean_implicit_n": float(np.mean(pi)),
            "drogue_path_max_m": float(dist.max()), "drogue_orbit_radius_m": radius,
            "drogue_path_max_rel": float(dist.max() / radius),
            "drogue_horizontal_max_m": float(horiz.max()), "drogue_horizontal_max_rel": float(horiz.max() / radius),
            "drogue_vertical_max_m": float(np.abs(d_i[:m, 2] - d_e[:m, 2]).max())}


def check_tow(duration_s: float) -> dict:
    """The ``tow`` pair (module docstring); compares the recorded drogue and force histories."""
    from flighttow.specs import CableSpec, DrogueSpec
    from flighttow.tow import simulate_tow

    from flighttow.cable import integrate

    runs = {}
    for integ in ("explicit", "implicit"):
        runs[integ] = simulate_tow(CableSpec(diameter_m=1.27e-3), DrogueSpec(), 213.78, 0.246, duration_s,
                                   start="equilibrium", progress=False, lumping="centred", integrator=integ)
    e, i = runs["explicit"], runs["implicit"]
    out = _compare(e.top_force_enu_n, e.drogue_enu_m, i.top_force_enu_n, i.drogue_enu_m)
    # a finer explicit reference (substeps at 0.2 L_s / c instead of 0.9): who is closer to it
    init = integrate.CableIntegrator.__init__
    integrate.CableIntegrator.__init__ = lambda self, *a, **k: init(self, *a, **{**k, "safety": 0.2})
    try:
        fine = simulate_tow(CableSpec(diameter_m=1.27e-3), DrogueSpec(), 213.78, 0.246, duration_s,
                            start="equilibrium", progress=False, lumping="centred", integrator="explicit")
    finally:
        integrate.CableIntegrator.__init__ = init
    out["explicit_vs_fine"] = _compare(fine.top_force_enu_n, fine.drogue_enu_m, e.top_force_enu_n, e.drogue_enu_m)
    out["implicit_vs_fine"] = _compare(fine.top_force_enu_n, fine.drogue_enu_m, i.top_force_enu_n, i.drogue_enu_m)
    out.update(realtime_explicit=e.sim_s / e.wall_s, realtime_implicit=i.sim_s / i.wall_s,
               implicit_reduced_steps=i.as_dict()["reduced_steps"])
    return out


def check_flight(aircraft: str, duration_s: float, extra: list[str]) -> dict:
    """One ``simulate`` pair (module docstring)."""
    res, rec = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for integ in ("explicit", "implicit"):
            out = os.path.join(tmp, integ)
            res[integ] = _run(["simulate", "--aircraft", aircraft, "--duration", str(duration_s), "--out", out,
                               "--integrator", integ, *extra])
            rec[integ] = dict(np.load(os.path.join(out, "flight.npz"), allow_pickle=True))
    e, i = rec["explicit"], rec["implicit"]
    out = _compare(e["tow_force_enu_n"], e["drogue_enu_m"], i["tow_force_enu_n"], i["drogue_enu_m"])
    out["realtime_explicit"] = res["explicit"]["realtime_factor"]
    out["realtime_implicit"] = res["implicit"]["realtime_factor"]
    out["cable_integrator"] = res["implicit"].get("cable_integrator")
    out["nan_in_record"] = bool(any(np.isnan(np.asarray(v, float)).any() for k, v in i.items()
                                    if k in ("tow_force_enu_n", "drogue_enu_m", "nodes_enu_m")))
    rows = {}
    for key, v in res["explicit"]["steady"].items():
        w = res["implicit"]["steady"][key]
        if v["flown"] is not None:
            rows[key] = {"explicit": v["flown"], "implicit": w["flown"],
                         "same_printed": f"{v['flown']:.6g}" == f"{w['flown']:.6g}"}
    out["steady_flown"] = rows
    if "kick" in res["explicit"]:
        out["kick"] = {"explicit": res["explicit"]["kick"], "implicit": res["implicit"]["kick"]}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tow-s", type=float, default=600.0)
    ap.add_argument("--flight-s", type=float, default=600.0)
    ap.add_argument("--aircraft", nargs="*", default=["light", "orion", "fighter"])
    ap.add_argument("--no-kick", action="store_true")
    ap.add_argument("--out", default="check_cable_numerics.json")
    args = ap.parse_args(argv)
    result = {"command": " ".join(["python", "scripts/check_cable_numerics.py", *(argv or sys.argv[1:])])}
    if args.tow_s > 0:
        result["tow"] = check_tow(args.tow_s)
        print("tow light baseline:", json.dumps(result["tow"]), flush=True)
    for ac in args.aircraft:
        result[f"simulate_{ac}"] = r = check_flight(ac, args.flight_s, [])
        print(f"simulate {ac}:", json.dumps({k: v for k, v in r.items() if k != "steady_flown"}), flush=True)
        print("   steady rows differing in print:",
              {k: (v["explicit"], v["implicit"]) for k, v in r["steady_flown"].items() if not v["same_printed"]},
              flush=True)
    if not args.no_kick:
        result["kick_light"] = r = check_flight("light", 120.0, ["--kick", "10"])
        print("kick light:", json.dumps(r.get("kick")), flush=True)
    with open(args.out, "w") as f:
        json.dump(result, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
