"""``flighttow paper``: recompute the paper's Tables 2-3 and Figs. 3-6 into a folder.

For every variation of ``flighttow.design.PAPER_VARIATIONS`` (the five rows of the paper copy,
then twelve inferred from the paper's words) x the three aircraft, the optimum (Eqs. 47-48,
strength constraint at 450 MPa: NOTES.md) with its stability; then the Fig. 3 sweep, the Fig. 4
feasibility per aircraft and the optimum cable shapes of Figs. 5 (baseline) and 6 (100 kg drogue).
Writes ``results.csv``, ``tables.md`` (each value with the paper's and the relative difference
where the paper copy gives one), ``sweep.csv`` and the PNGs; prints the comparison. Runs on Dask
(``design.map_parallel`` with ``client.get_executor()``): a local cluster of ``--workers``
processes, or an existing cluster with ``--scheduler ADDR``; ``--workers 1`` runs serially here.
Also available as ``scripts/reproduce_paper.py``.
"""

from __future__ import annotations

import csv
import math
import os
import time

from ..specs import check_int, check_range

AIRCRAFT_NAMES = ("orion", "light", "fighter")
QUANTITIES = (
    ("radius_m", "r, m", "{:.2f}"),
    ("omega_rad_s", "omega, rad/s", "{:.4f}"),
    ("diameter_mm", "d, mm", "{:.3f}"),
    ("drogue_radius_m", "r_d, m", "{:.3f}"),
    ("max_real_eigenvalue_nd", "max Re(lambda)", "{:.4f}"),
    ("cable_extension_m", "extension, m", "{:.3f}"),
)


def _rel(ours, paper):
    if ours is None or paper is None or not math.isfinite(ours):
        return None
    return ours / paper - 1.0


def compare_rows(results: list) -> list:
    """Flat rows (one per case x aircraft) with ours, paper and the relative difference."""
    from ..design import PAPER_COLUMNS, PAPER_SUSPECT_ROWS, PAPER_TABLES

    rows = []
    for res in results:
        paper = PAPER_TABLES.get((res["case"], res["aircraft"]))
        row = {
            "case": res["case"], "aircraft": res["aircraft"], "feasible": res["feasible"],
            "active_constraints": " ".join(res.get("active_constraints", [])),
            "bank_deg": res["bank_deg"], "load_factor": res["load_factor"], "lift_coefficient": res["lift_coefficient"],
            "power_w": res["power_w"], "thrust_n": res["thrust_n"], "towpoint_altitude_m": res["towpoint_altitude_m"],
            "max_tension_n": res["max_tension_n"], "wall_s": res["wall_s"], "reason": res.get("reason", ""),
            "paper_note": PAPER_SUSPECT_ROWS.get((res["case"], res["aircraft"]), ""),
        }
        for key, _, _ in QUANTITIES:
            ours = res.get(key) if res["feasible"] else None
            p = None if paper is None else paper[PAPER_COLUMNS.index(key)]
            row[key] = ours
            row[f"{key}_paper"] = p
            row[f"{key}_rel"] = _rel(ours, p)
        rows.append(row)
    return rows


def _cell(row, key, fmt):
    v = row[key]
    if v is None:
        return "infeasible" if not row["feasible"] else "-"
    s = fmt.format(v)
    if row[f"{key}_paper"] is not None:
        s += f" ({fmt.format(row[f'{key}_paper'])}, {100 * row[f'{key}_rel']:+.2f}%)"
    return s


def markdown(rows: list, cases) -> str:
    """Tables 2 and 3 as Markdown: ours (paper, relative difference) where the paper gives it."""
    labels = {c.name: c.label + ("" if c.in_paper_copy else " *") for c in cases}
    out = [
        "# Tables 2-3 recomputed (flighttow paper)",
        "",
        "Each cell: ours (paper, ours/paper - 1). Cases marked * are inferred from the paper's",
        "words; the paper copy prints no values for them. Strength constraint at 450 MPa.",
        "Rows marked (!) are inconsistent within the paper itself (a misprint is suspected): see the notes below.",
        "",
    ]
    for title, keys in (("Table 2: optimal design parameters", QUANTITIES[:3]), ("Table 3: drogue radius, stability, extension", QUANTITIES[3:])):
        out += [f"## {title}", ""]
        head = ["case", "aircraft"] + [q[1] for q in keys] + ["active", "bank, deg", "n_L"]
        out.append("| " + " | ".join(head) + " |")
        out.append("|" + "---|" * len(head))
        for r in rows:
            flag = " (!)" if r["paper_note"] else ""
            cells = [labels.get(r["case"], r["case"]) + flag, r["aircraft"]] + [_cell(r, k, f) for k, _, f in keys]
            cells += [r["active_constraints"] or ("-" if r["feasible"] else r["reason"]),
                      f"{r['bank_deg']:.1f}" if r["feasible"] else "-", f"{r['load_factor']:.2f}" if r["feasible"] else "-"]
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    notes = [f"- (!) {r['case']} {r['aircraft']}: {r['paper_note']}" for r in rows if r["paper_note"]]
    if notes:
        out += ["## Notes on the paper's rows", ""] + notes + [""]
    return "\n".join(out)


def run(args) -> dict:
    """Run the optima and sweeps on Dask (``--scheduler``, or ``--workers`` local processes; 1: serial)."""
    from ..campaign import dask_executor

    if args.scheduler and args.workers is not None:
        raise ValueError("--workers: sizes the local cluster; with --scheduler the cluster's own workers run the sweeps")
    from ..outputs import check_outputs

    workers = None if args.scheduler else check_int(
        "workers", (os.cpu_count() or 1) if args.workers is None else args.workers, 1, 256)
    strength = check_range("strength-mpa", args.strength_mpa, 1, 10000, unit="MPa") * 1e6
    check_outputs(folders={"--out": args.out})
    with dask_executor(workers, args.scheduler) as executor:
        return _run(args, workers, strength, executor)


def _run(args, workers: int, strength: float, executor) -> dict:
    """Run the optima, the sweeps and write every file; returns a summary."""
    from .. import plots
    from ..design import PAPER_VARIATIONS, case_by_name, run_cases, sweep_drogue_radius
    from ..specs import aircraft

    cases = PAPER_VARIATIONS if not args.cases else tuple(case_by_name(c.strip()) for c in args.cases.split(","))
    names = tuple(aircraft(a).name for a in (args.aircraft.split(",") if args.aircraft else AIRCRAFT_NAMES))
    os.makedirs(args.out, exist_ok=True)
    t0 = time.perf_counter()
    results = run_cases(cases, names, executor=executor, workers=workers, strength_pa=strength, stability=not args.no_stability)
    t_opt = time.perf_counter() - t0
    rows = compare_rows(results)
    files = []
    path = os.path.join(args.out, "results.csv")
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    files.append(path)
    path = os.path.join(args.out, "tables.md")
    with open(path, "w") as fh:
        fh.write(markdown(rows, cases) + "\n")
    files.append(path)
    given = [(f"{r['case']}/{r['aircraft']}", {k: r[f"{k}_rel"] for k, _, _ in QUANTITIES if r[f"{k}_rel"] is not None}) for r in rows if r["radius_m_paper"] is not None]
    if given:
        files.append(plots.plot_paper_comparison(given, os.path.join(args.out, "paper_comparison.png")))
    for case, fig in (("baseline", "fig5_optimum_shapes.png"), ("md100", "fig6_optimum_shapes_md100.png")):
        shapes = [(r["aircraft"], r["positions_rot_m"], r["towpoint_rot_m"]) for r in results if r["case"] == case and "positions_rot_m" in r and r["feasible"]]
        if shapes:
            files.append(plots.plot_cable_shapes(shapes, os.path.join(args.out, fig), title=f"Optimum cable shapes, {case}"))
    t_sweep = 0.0
    if not args.no_sweeps:
        t1 = time.perf_counter()
        sweep = sweep_drogue_radius(aircraft_specs=[aircraft(a) for a in names], executor=executor, workers=workers)
        t_sweep = time.perf_counter() - t1
        files.append(plots.plot_drogue_radius_sweep(sweep, os.path.join(args.out, "fig3_drogue_radius.png")))
        for a in names:
            files.append(plots.plot_drogue_radius_sweep(sweep, os.path.join(args.out, f"fig4_{a}.png"), aircraft=a))
        path = os.path.join(args.out, "sweep.csv")
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["omega_rad_s", "speed_m_s", "drogue_radius_m", "towpoint_altitude_m"] + [f"{a}_feasible" for a in names] + [f"{a}_violated" for a in names])
            for i, om in enumerate(sweep.omegas_rad_s):
                for j, v in enumerate(sweep.speeds_m_s):
                    w.writerow([om, v, sweep.drogue_radius_m[i, j], sweep.towpoint_altitude_m[i, j]]
                               + [bool(sweep.feasible[a][i, j]) for a in names] + [sweep.violated[a][i, j] for a in names])
        files.append(path)
    clean = [{k: v for k, v in r.items() if k not in ("positions_rot_m", "towpoint_rot_m", "margins")} for r in results]
    return {
        "out": args.out, "files": files, "cases": len(cases), "aircraft": list(names), "optimisations": len(results),
        "wall_s": time.perf_counter() - t0, "optimisation_wall_s": t_opt, "sweep_wall_s": t_sweep,
        "workers": workers, "scheduler": args.scheduler, "rows": rows, "results": clean,
    }


def table(res: dict) -> str:
    """The comparison, one line per case x aircraft."""
    where = f"on {res['scheduler']}" if res.get("scheduler") else f"with {res['workers']} workers"
    lines = [f"Tables 2-3 recomputed: {res['optimisations']} optimisations in {res['optimisation_wall_s']:.1f} s "
             f"(sweeps {res['sweep_wall_s']:.1f} s) {where}; each value: ours (paper, rel. diff)"]
    for r in res["rows"]:
        cells = [f"{q[1]} {_cell(r, q[0], q[2])}" for q in QUANTITIES]
        extra = f"[{r['active_constraints']}]" if r["feasible"] else f"INFEASIBLE: {r['reason']}"
        if r["paper_note"]:
            extra += f" (!) paper row: {r['paper_note']}"
        lines.append(f"{r['case']:>9s} {r['aircraft']:<8s} " + "; ".join(cells) + " " + extra)
    lines.append("files: " + ", ".join(res["files"]))
    return "\n".join(lines)


def register(sub):
    """Add the ``paper`` sub-command."""
    p = add_command_wrapper(sub)
    return p


def add_command_wrapper(sub):
    """Parser of ``flighttow paper`` (kept separate so scripts/reproduce_paper.py reuses it)."""
    from .common import add_command

    p = add_command(
        sub, "paper", "recompute the paper's Tables 2-3 and Figs. 3-6",
        "Optimise every variation x aircraft (Eqs. 47-48), sweep Figs. 3-4, draw Figs. 5-6, and "
        "write Markdown + CSV + PNG into --out, with the paper's values and the relative "
        "differences where the paper copy gives them.", run, table,
    )
    p.add_argument("--out", default="paper_out", metavar="DIR", help="output folder")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of a local Dask cluster, one thread each, 1 (serial) to 256 (default: one per core)")
    p.add_argument("--scheduler", default=None, metavar="ADDR",
                   help="run on an existing Dask cluster: its scheduler's address, e.g. tcp://10.0.0.5:8786")
    p.add_argument("--cases", default="", metavar="LIST", help="comma-separated case names (default: all 17)")
    p.add_argument("--aircraft", default="", metavar="LIST", help="comma-separated aircraft (default: orion,light,fighter)")
    p.add_argument("--strength-mpa", type=float, default=450.0, metavar="S", help="sigma_ut in the strength constraint, MPa, in [1, 10000]")
    p.add_argument("--no-stability", action="store_true", help="skip the eigenvalue analyses")
    p.add_argument("--no-sweeps", action="store_true", help="skip the Fig. 3-4 sweeps")
    return p
