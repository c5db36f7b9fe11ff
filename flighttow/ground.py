"""Ground awareness: warnings when a run puts the drogue or the cable below the ground.

Pure numpy (no I/O). The ground is a horizontal plane at ``ground_m`` (altitude above sea level,
the local frame's z): 0 m for the commands that fly in flighttow's own frame (simulate, tow,
equilibrium), the log's home altitude for a replay (``records.log_replay``). A point counts
as below ground when it is more than ``GROUND_TOLERANCE_M`` under the plane (a drogue designed
to skim the ground at 0 m dips a few decimetres while it settles; that is not worth a warning).

``ground_report`` returns the warnings (plain sentences for the commands' ``warnings`` lists)
and the numbers behind them (JSON-ready, no NaN). ``load_warnings`` adds the cable's slack
time and snatch load checks used by the replay:

* slack: more than half of the segments slack for more than ``SLACK_WARN_FRACTION`` of the
  window;
* snatch: a peak tension above ``SNATCH_WARN_FRACTION`` of the cable's breaking tension.

Test: tests/test_ground.py (synthetic paths with a known dip; the ArduPilot SITL log, whose
replay hangs the drogue ~2.4 km below its home altitude).
"""

from __future__ import annotations

import numpy as np

GROUND_TOLERANCE_M = 1.0
"""Depth below the ground plane, m, beyond which a point is reported as below ground."""

SLACK_WARN_FRACTION = 0.1
"""Fraction of a window with the cable mostly slack beyond which a replay warns."""

SNATCH_WARN_FRACTION = 0.5
"""Fraction of the breaking tension beyond which a peak tension is reported as a snatch."""


def _below_span(t_s, z_m, limit_m):
    """(first time below, time spent below, s) of a sampled altitude under ``limit_m``."""
    t = np.asarray(t_s, dtype=float)
    below = np.asarray(z_m, dtype=float) < limit_m
    if not below.any():
        return None, 0.0
    dt = np.diff(t, append=t[-1]) if len(t) > 1 else np.zeros(1)
    return float(t[np.argmax(below)]), float(np.sum(dt[below]))


def ground_report(t_s, drogue_z_m, ground_m: float, *, t_nodes_s=None, nodes_z_m=None, where: str = "") -> tuple[list, dict]:
    """Warnings and numbers for a drogue altitude history (and optional node snapshots (K, n)).

    ``where`` names the ground in the sentences (e.g. "the log's home altitude").
    """
    z = np.asarray(drogue_z_m, dtype=float)
    ok = np.isfinite(z)
    out = {"ground_altitude_m": float(ground_m)}
    warnings = []
    if not ok.any():
        return warnings, out
    t, z = np.asarray(t_s, dtype=float)[ok], z[ok]
    limit = ground_m - GROUND_TOLERANCE_M
    out["drogue_min_altitude_m"] = float(np.min(z))
    first, span = _below_span(t, z, limit)
    out["drogue_below_ground_s"] = span
    name = f"the ground at {ground_m:.1f} m" + (f" ({where})" if where else "")
    if first is not None:
        warnings.append(f"the drogue goes {ground_m - float(np.min(z)):.1f} m below {name}, from t = {first:.1f} s, "
                        f"for {span:.1f} s in all")
    if nodes_z_m is not None and np.size(nodes_z_m):
        nz = np.asarray(nodes_z_m, dtype=float)
        lowest = np.nanmin(nz, axis=1)
        out["cable_min_altitude_m"] = float(np.nanmin(lowest))
        k_first, k_span = _below_span(t_nodes_s, lowest, limit)
        if k_first is not None and first is None:
            warnings.append(f"the cable goes {ground_m - float(np.nanmin(lowest)):.1f} m below {name} (lowest node), "
                            f"from t = {k_first:.1f} s")
    return warnings, out


def stated_altitude_warnings(drogue_altitude_m: float, ground_m: float = 0.0) -> list:
    """A design's own drogue altitude below the ground (the commands that place it there on request)."""
    if drogue_altitude_m < ground_m - GROUND_TOLERANCE_M:
        return [f"the drogue is designed {ground_m - drogue_altitude_m:.1f} m below the ground at {ground_m:.1f} m "
                f"(--drogue-altitude {drogue_altitude_m:g} m)"]
    return []


def load_warnings(duration_s: float, slack_time_s: float, max_tension_n: float, breaking_tension_n: float) -> list:
    """Slack-time and snatch-load warnings of a cable run (see the module docstring)."""
    out = []
    if duration_s > 0 and slack_time_s > SLACK_WARN_FRACTION * duration_s:
        out.append(f"the cable is mostly slack (more than half its segments) for {slack_time_s:.1f} s of the "
                   f"{duration_s:.1f} s window: the towpoint falls faster than the drogue, tensions are snatch loads")
    if np.isfinite(max_tension_n) and max_tension_n > SNATCH_WARN_FRACTION * breaking_tension_n:
        out.append(f"peak tension {max_tension_n:.0f} N exceeds {100 * SNATCH_WARN_FRACTION:.0f} % of the cable's "
                   f"breaking tension ({breaking_tension_n:.0f} N)")
    return out
