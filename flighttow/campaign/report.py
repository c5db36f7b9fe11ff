"""The envelope of a campaign: a table and plots of the metrics against each varied option.

For every varied option (an option with more than one value among the rows), the runs are
grouped by its value (up to ``MAX_GROUPS`` distinct values, else ``BINS`` equal bins of a
numeric option) and each group shows its runs ok/failed/refused and, over the ok runs, the
largest drogue offset and excursion, peak tension against the breaking load, and the largest
altitude and airspeed deviations (``store.METRICS``). Failures are listed with their reasons.
``flighttow.plots.plot_campaign_envelope`` draws every run's metrics against each option with
the failed and refused runs marked by reason.

``report(results)`` remakes all of it from a results folder alone (``flighttow campaign
--report RESULTS``). Tested in tests/test_campaign.py (the table's group maxima against the
rows).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from .store import METRICS, ResultStore, finite, make_folder

MAX_GROUPS = 12
BINS = 5
SUMMARY_METRICS = ("drogue_offset_m", "drogue_excursion_m", "tension_peak_ratio", "altitude_dev_max_m", "airspeed_dev_max_m_s")


def varied_options(rows: list) -> list:
    """Options with more than one distinct value among ``rows``, in first-seen order."""
    seen = {}
    for r in rows:
        for k, v in r["params"].items():
            seen.setdefault(k, set()).add(json.dumps(v))
    keys = {k for r in rows for k in r["params"]}
    missing = {k for k in keys if any(k not in r["params"] for r in rows)}
    return [k for k in seen if len(seen[k]) > 1 or k in missing]


def _group_of(rows: list, key: str) -> list:
    """``(label, rows)`` groups of ``rows`` by the value of option ``key``."""
    values = [r["params"].get(key) for r in rows]
    distinct = sorted({json.dumps(v) for v in values})
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
    if len(distinct) <= MAX_GROUPS or not numeric:
        order = sorted({json.dumps(v) for v in values}, key=lambda s: (json.loads(s) is None, json.loads(s)) if numeric else s)
        return [(json.loads(s), [r for r, v in zip(rows, values) if json.dumps(v) == s]) for s in order]
    lo, hi = min(values), max(values)
    width = (hi - lo) / BINS
    groups = []
    for i in range(BINS):
        a, b = lo + i * width, lo + (i + 1) * width
        sel = [r for r, v in zip(rows, values) if a <= v < b or (i == BINS - 1 and v == hi)]
        groups.append((f"[{a:.4g}, {b:.4g}{']' if i == BINS - 1 else ')'}", sel))
    return groups


def _max(rows: list, key: str):
    vals = [r[key] for r in rows if r["status"] == "ok" and r.get(key) is not None and math.isfinite(r[key])]
    return max(vals) if vals else None


def _group_row(label, rows: list) -> dict:
    """Counts and metric maxima of one group."""
    out = {"value": label, "runs": len(rows)}
    for s in ("ok", "failed", "refused"):
        out[s] = sum(r["status"] == s for r in rows)
    out.update({f"{k}_max": _max(rows, k) for k in SUMMARY_METRICS})
    return out


def summarise(rows: list, varied=None, out_dir=None, *, plots: bool = True) -> dict:
    """Counts, per-option groups, failures, and (with ``plots`` and ``out_dir``) the envelope figure."""
    varied = [k for k in (varied or varied_options(rows)) if any(k in r["params"] for r in rows)]
    varied = [k for k in varied if len({json.dumps(r["params"].get(k)) for r in rows}) > 1] or varied
    res = {s: sum(r["status"] == s for r in rows) for s in ("ok", "failed", "refused")}
    res["varied"] = varied
    res["groups"] = {k: [_group_row(label, g) for label, g in _group_of(rows, k)] for k in varied}
    res["failures"] = [{"run_id": r["run_id"], "status": r["status"], "message": r["message"],
                        "stop_time_s": r["stop_time_s"], "params": r["params"]} for r in rows if r["status"] != "ok"]
    res["files"] = []
    if plots and out_dir is not None and rows and varied:
        from ..plots import plot_campaign_envelope

        labels = dict(METRICS)
        res["files"].append(plot_campaign_envelope(rows, varied, [(k, labels[k]) for k in SUMMARY_METRICS],
                                                   str(Path(out_dir) / "envelope.png")))
    return res


def report(results, out_dir=None, *, plots: bool = True) -> dict:
    """The summary of a results folder alone; figures into ``out_dir`` (default: beside the folder)."""
    store = ResultStore(results)
    if not store.folder.is_dir():
        raise ValueError(f"--report {results}: not a results folder (OUT/results of a campaign)")
    rows = store.read()
    if not rows:
        raise ValueError(f"--report {results}: holds no results (no .parquet file)")
    out = make_folder(out_dir) if out_dir and plots else Path(out_dir) if out_dir else store.folder.parent
    res = summarise(rows, None, out, plots=plots)
    res.update({"name": store.folder.parent.name, "results": str(store.folder), "runs_total": len(rows), "runs_executed": 0})
    return finite(res)


def _fmt(v) -> str:
    return "-" if v is None else f"{v:.3g}"


def table(res: dict) -> str:
    """The readable summary: counts, one block per varied option, the failures."""
    head = f"campaign {res.get('name', '')}: {res['runs_total']} runs ({res['runs_executed']} run now"
    head += f", {res.get('runs_skipped', 0)} already stored)" if "runs_skipped" in res else ")"
    lines = [head + f": ok {res['ok']}, failed {res['failed']}, refused {res['refused']}"
             + (f", lost {len(res['lost'])} (run again to retry)" if res.get("lost") else ""),
             f"results: {res['results']}"]
    cols = ["runs", "ok", "fail", "ref", "offset_m", "excurs_m", "T/T_break", "alt_dev_m", "V_dev_m_s"]
    for key, groups in res["groups"].items():
        lines.append(f"\n{key:<16}" + "".join(f"{c:>10}" for c in cols))
        for g in groups:
            cells = [g["runs"], g["ok"], g["failed"], g["refused"]] + [_fmt(g[f"{k}_max"]) for k in SUMMARY_METRICS]
            lines.append(f"{str(g['value']):<16}" + "".join(f"{str(c):>10}" for c in cells))
    if res["groups"]:
        lines.append("(metrics: the largest over the group's ok runs)")
    for f in res["failures"][:20]:
        lines.append(f"{f['status']} {f['run_id']} {json.dumps(f['params'])}: {f['message']}"
                     + (f" (at {f['stop_time_s']:.1f} s)" if f.get("stop_time_s") is not None else ""))
    if len(res["failures"]) > 20:
        lines.append(f"... and {len(res['failures']) - 20} more not ok (see the results)")
    if res["files"]:
        lines.append("plots: " + ", ".join(res["files"]))
    return "\n".join(lines)
