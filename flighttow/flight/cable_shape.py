"""The cable's predicted shape at the end of a flight, in the flight's ENU frame (for the figures).

A flight record carries the flown cable (``nodes_enu_m`` at ``t_nodes_s``); this module adds
what the models predicted for the same instant, as ``FlightRecord.cable_prediction_enu_m``
((n + 1, 3): drogue = node 0 ... top mass, then the tow point) with
``meta["cable_prediction"]`` = {``kind``, ``label``, ``t_s``}:

* calm air, ``kind = "equilibrium"``: the rotating-frame equilibrium (paper Eqs. 33-36; x from
  the orbit axis towards the tow point, y along its velocity, z up) turned to the azimuth psi of
  the flown tow point about the orbit centre c at the record's last cable frame::

      p_enu = (c_e, c_n, -h0) + Rz(psi) diag(1, s, 1) p_rot,   psi = atan2(t_n - c_n, t_e - c_e)

  with s = +1 for a counter-clockwise orbit (the rotating frame's y is then the +psi direction)
  and -1 for a clockwise one. The rotation keeps every node's distance from the orbit axis
  and its altitude, so the side view (altitude against horizontal distance from the centre)
  of the prediction is the equilibrium's own (x, y) radius and z.
* steady wind, ``kind = "periodic"``: the periodic solution's sample (``PeriodicState``, ground
  frame) whose tow point is nearest the flown tow point at that instant, moved by the shift the
  station keeper gave the orbit (centre and altitude, final minus designed).

tests/test_plots.py checks the figure's lines against an equilibrium's radii and altitudes and
the flown tow point's azimuth.
"""

from __future__ import annotations

import math

import numpy as np


def _last_towpoint(record) -> tuple[float, np.ndarray]:
    """Time and flown tow point (3,) at the record's last cable frame (else its last sample)."""
    t = np.asarray(record.t_s, dtype=float)
    tow = np.asarray(record.towpoint_enu_m, dtype=float)
    t_end = float(record.t_nodes_s[-1]) if len(record.t_nodes_s) else float(t[-1])
    return t_end, np.array([np.interp(t_end, t, tow[:, k]) for k in range(3)])


def equilibrium_enu(eq, centre_en, direction: int, towpoint_enu_m, h0_m: float = 0.0) -> np.ndarray:
    """The equilibrium polyline (n + 1, 3) turned to the tow point's azimuth (module docstring)."""
    p = np.vstack([np.asarray(eq.positions_rot_m, dtype=float), np.asarray(eq.towpoint_rot_m, dtype=float)[None, :]])
    c = np.asarray(centre_en, dtype=float)[:2]
    tp = np.asarray(towpoint_enu_m, dtype=float)
    psi = math.atan2(tp[1] - c[1], tp[0] - c[0])
    s = 1.0 if direction >= 0 else -1.0
    rot = np.array([[math.cos(psi), -math.sin(psi), 0.0], [math.sin(psi), math.cos(psi), 0.0], [0.0, 0.0, 1.0]])
    return (p * np.array([1.0, s, 1.0])) @ rot.T + np.array([c[0], c[1], -h0_m])


def periodic_enu(state, towpoint_enu_m, shift_enu_m=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The periodic solution's polyline (n + 1, 3) nearest the flown tow point (module docstring)."""
    shift = np.asarray(shift_enu_m, dtype=float)
    tow = np.asarray(state.towpoint_enu_m, dtype=float) + shift
    k = int(np.argmin(np.linalg.norm(tow - np.asarray(towpoint_enu_m, dtype=float), axis=1)))
    return np.vstack([np.asarray(state.nodes_enu_m[k], dtype=float) + shift, tow[k][None, :]])


def attach_cable_prediction(record, *, equilibrium=None, periodic=None, shift_enu_m=(0.0, 0.0, 0.0), label=""):
    """Put the predicted shape at the record's last cable frame on ``record`` (module docstring).

    Give ``equilibrium`` (a ``CableEquilibrium``, calm air) or ``periodic`` (a ``PeriodicState``,
    wind); neither leaves the record as it is. Returns the record.
    """
    if equilibrium is None and periodic is None:
        return record
    t_end, tp = _last_towpoint(record)
    cmd = record.commanded or {}
    if periodic is not None:
        pts = periodic_enu(periodic, tp, shift_enu_m)
        kind = "periodic"
    else:
        pts = equilibrium_enu(equilibrium, cmd.get("centre_enu_m", (0.0, 0.0)), int(cmd.get("direction", 1)), tp,
                              record.h0_m)
        kind = "equilibrium"
    record.cable_prediction_enu_m = pts
    record.meta["cable_prediction"] = {"kind": kind, "label": label or kind, "t_s": t_end}
    return record
