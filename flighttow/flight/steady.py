"""What a flight settled to, against what trim and equilibrium predict for it.

Averaging window: the last whole orbits (period 2 pi / omega) after a start time
(``last_whole_orbits``), so a mean over the window carries no part-orbit bias.

Predictions at the *flown* orbit (not the commanded one, so that the comparison tests the
models and not the autopilot's tracking):

* the cable equilibrium (paper Eqs. 33-36) for the tow point's flown mean orbit radius and the
  flown omega, with the drogue altitude the flight started from: tow tension |T^(n)|, drogue
  radius and altitude (shifted by the tow point's flown minus predicted altitude);
* the point-mass turn trim (Eqs. 40-46) at the CG's flown radius, omega and altitude with that
  equilibrium's pull T^(n): wind-axis bank mu, alpha, thrust, power; the Euler roll of that
  level coordinated turn (beta = 0) follows from sin theta = sin a cos mu,
  cos phi = cos a cos mu / cos theta.

The flown drogue radius in calm air is the radius of the drogue's circle about its own centre
(its mean over each revolution, ``orbit_centre.drogue_circle``), not about the commanded centre:
on a GPS the orbit actually flown is centred off the target by the GPS's slowly varying error,
and the drogue's circle moves with it (a 1.75 m circle measured about the target read +18.6 %
on the light aircraft's default GPS). The ``drogue`` summary reports beside it the radius about
the target (``radius_about_target_m``) and about the flown centre, and how far the flown centre
and the drogue circle's centre lie from the target (the GPS's error, as the user sees it).

In wind the orbit has no steady state (``wind_summary``): the flown means are reported without
predictions, with the aircraft's tracking ranges and the drogue's mean offset, excursion radius
(radius of the circle about its mean that contains its path) and drift (least-squares velocity
over the window, zero once settled).

Tests: tests/test_cosim.py and tests/test_flight_nocable.py (the flown state against these
predictions), tests/test_mission.py (the summaries equal the command's pre-refactor output).
"""

from __future__ import annotations

import math

import numpy as np

from ..specs import AircraftSpec
from .orbit_centre import drogue_circle, drogue_circle_radius_series


def coordinated_roll_rad(bank_rad: float, alpha_rad: float) -> float:
    """Euler roll of a level coordinated turn (beta = 0): sin theta = sin a cos mu, cos phi = cos a cos mu / cos theta."""
    theta = math.asin(math.sin(alpha_rad) * math.cos(bank_rad))
    return math.acos(min(1.0, math.cos(alpha_rad) * math.cos(bank_rad) / math.cos(theta)))


def steady_table(ac: AircraftSpec, sv: dict, tension_rot_n=(0.0, 0.0, 0.0)):
    """``({quantity: {flown, predicted}}, TurnTrim)``: flown means against the point-mass turn at the
    flown orbit (with the cable's pull T^(n) from the equilibrium at the flown orbit, when there is
    a cable). ``sv`` is ``cosim.steady_values``."""
    from ..trim import trim_turn

    tt = trim_turn(ac, sv["orbit_radius_m"], sv["omega_rad_s"], sv["altitude_m"], tuple(tension_rot_n))
    rows = {
        "bank_deg": {"flown": math.degrees(sv["bank_wind_rad"]), "predicted": tt.bank_deg},
        "roll_deg": {"flown": math.degrees(sv["roll_rad"]),
                     "predicted": math.degrees(coordinated_roll_rad(tt.bank_rad, tt.alpha_rad))},
        "alpha_deg": {"flown": math.degrees(sv["alpha_rad"]), "predicted": tt.alpha_deg},
        "beta_deg": {"flown": math.degrees(sv["beta_rad"]), "predicted": None},  # no sideslip in the point-mass model
        "thrust_n": {"flown": sv["thrust_n"], "predicted": tt.thrust_n},
        "power_w": {"flown": sv["power_w"], "predicted": tt.power_w},
    }
    return rows, tt


def last_whole_orbits(t_s, omega_rad_s: float, t_from_s: float) -> float:
    """Start time of the last whole orbits after ``t_from_s`` (the averaging window)."""
    period = 2.0 * math.pi / omega_rad_s
    span = float(t_s[-1]) - t_from_s
    k = int(span // period)
    return float(t_s[-1]) - k * period if k >= 1 else t_from_s


def cable_steady(rec, sel, centre) -> dict:
    """Flown drogue radius (about ``centre``, the commanded one), altitude and their spread over ``sel``."""
    d = rec.drogue_enu_m[sel]
    rd = np.hypot(d[:, 0] - centre[0], d[:, 1] - centre[1])
    mean_xy = d[:, :2].mean(axis=0) - np.asarray(centre[:2])
    spread = np.hypot(d[:, 0] - d[:, 0].mean(), d[:, 1] - d[:, 1].mean())
    return {
        "drogue_radius_m": float(rd.mean()),
        "drogue_altitude_m": float(d[:, 2].mean()),
        "drogue_offset_m": float(np.hypot(*mean_xy)),
        "drogue_excursion_radius_m": float(spread.max()),
    }


def orbit_rows(sv: dict, cmd) -> dict:
    """The orbit rows of the table: flown radius, omega, altitude, airspeed against the commanded."""
    return {
        "orbit_radius_m": {"flown": sv["orbit_radius_m"], "predicted": cmd.radius_m},
        "omega_rad_s": {"flown": sv["omega_rad_s"], "predicted": cmd.omega_rad_s},
        "altitude_m": {"flown": sv["altitude_m"], "predicted": cmd.altitude_m},
        "airspeed_m_s": {"flown": sv["airspeed_m_s"], "predicted": cmd.airspeed_m_s},
    }


def circle_summary(circle: dict) -> dict:
    """The ``drogue`` summary's keys from ``orbit_centre.drogue_circle``: ``circle_radius_m`` (the table's
    flown drogue radius), ``radius_about_flown_centre_m``, ``towpoint_radius_about_flown_centre_m``,
    ``flown_centre_offset_{mean,max}_m`` (flown centre from the target), ``centre_lag_{mean,max}_m``
    (drogue circle's centre from the flown centre), ``centre_offset_{mean,max}_m`` (from the target)."""
    out = {"circle_radius_m": circle["drogue_radius_m"],
           "radius_about_flown_centre_m": circle["drogue_radius_about_flown_centre_m"],
           "towpoint_radius_about_flown_centre_m": circle["towpoint_radius_m"]}
    for k in ("flown_centre_offset", "drogue_centre_lag", "drogue_centre_offset"):
        for s in ("mean", "max"):
            out[f"{k.removeprefix('drogue_')}_{s}_m"] = circle[f"{k}_{s}_m"]
    return out


def calm_predictions(ac: AircraftSpec, rec, sv: dict, t_from: float, cmd, cable, drogue, eq_start, target_altitude_m):
    """Calm air with the cable: the rows predicted at the flown orbit, and the drogue summary.

    Returns ``(rows, drogue, equilibrium at the flown orbit, TurnTrim at the flown orbit)``.
    """
    from ..equilibrium import solve_equilibrium

    sel = rec.t_s >= t_from
    tp = rec.towpoint_enu_m[sel]
    r_tp = float(np.mean(np.hypot(tp[:, 0] - cmd.centre_enu_m[0], tp[:, 1] - cmd.centre_enu_m[1])))
    eqf = solve_equilibrium(cable, drogue, r_tp, sv["omega_rad_s"], eq_start.drogue_altitude_m)
    shift = float(np.mean(tp[:, 2])) - eqf.towpoint_altitude_m
    rows, tt = steady_table(ac, sv, eqf.tension_rot_n)
    cs = cable_steady(rec, sel, cmd.centre_enu_m)
    circle = drogue_circle(rec.t_s, rec.towpoint_enu_m, rec.drogue_enu_m, cmd.centre_enu_m, sel)
    rows["tow_tension_n"] = {"flown": sv["tow_tension_n"], "predicted": eqf.top_tension_n}
    rows["drogue_radius_m"] = {"flown": cs["drogue_radius_m"] if circle is None else circle["drogue_radius_m"],
                               "predicted": eqf.drogue_radius_m}
    rows["drogue_altitude_m"] = {"flown": cs["drogue_altitude_m"], "predicted": eqf.drogue_altitude_m + shift}
    drogue_summary = {
        "target_altitude_m": target_altitude_m,
        "towpoint_orbit_radius_m": r_tp,
        "offset_from_centre_m": cs["drogue_offset_m"],
        "excursion_radius_m": cs["drogue_excursion_radius_m"],
        "radius_about_target_m": cs["drogue_radius_m"],
    }
    if circle is not None:  # the flown centre, the drogue's circle about its own centre (flight.orbit_centre)
        drogue_summary.update(circle_summary(circle))
    return rows, drogue_summary, eqf, tt


def wind_summary(rec, sv: dict, t_from: float, cmd, setup, with_cable: bool, target_altitude_m: float | None = None,
                 target_en_m=(0.0, 0.0)):
    """In wind the orbit is not steady: flown means without predictions, and the excursions.

    Returns ``(rows, wind, drogue)``: ``rows`` (bank, roll, alpha, beta, thrust, power, tow
    tension, drogue radius and altitude: flown means over the last whole orbits, ``predicted``
    None: no steady state to predict), ``wind`` (the wind; the aircraft's radius, altitude,
    airspeed, ground-speed and bank ranges; the tension range with the cable) and ``drogue``
    (None without the cable): the offset of the drogue's mean position from the orbit centre
    (and its components down- and cross-wind), the radius of the circle about that mean that
    contains its path, its drift, and the offset of the mean from the target ground point
    ``target_en_m`` with the mean altitude and the altitude range.
    """
    sel = rec.t_s >= t_from
    mean = {
        "bank_deg": math.degrees(sv["bank_wind_rad"]), "roll_deg": math.degrees(sv["roll_rad"]),
        "alpha_deg": math.degrees(sv["alpha_rad"]), "beta_deg": math.degrees(sv["beta_rad"]),
        "thrust_n": sv["thrust_n"], "power_w": sv["power_w"], "tow_tension_n": sv["tow_tension_n"],
    }
    rows = {k: {"flown": v, "predicted": None} for k, v in mean.items()}
    p = rec.pos_enu_m[sel]
    c = cmd.centre_enu_m
    r = np.hypot(p[:, 0] - c[0], p[:, 1] - c[1])
    vg = np.hypot(rec.vel_enu_m_s[sel, 0], rec.vel_enu_m_s[sel, 1])
    mu = np.degrees(np.abs(rec.bank_wind_rad[sel]))
    w = np.asarray(setup.wind_enu_m_s, dtype=float)
    ws = float(np.hypot(w[0], w[1]))
    wind = {
        "speed_m_s": ws, "from_deg": float(math.degrees(math.atan2(-w[0], -w[1])) % 360.0) if ws > 0 else 0.0,
        "enu_m_s": [float(x) for x in w], "shear_exponent": setup.wind_shear_exponent,
        "ref_altitude_m": setup.wind_ref_altitude_m, "turbulence": setup.turbulence,
        "wind_at_aircraft_m_s": float(np.hypot(*setup.wind_at_m_s(cmd.altitude_m)[:2])),
        "radius_dev_max_m": float(np.max(np.abs(r - cmd.radius_m))),
        "altitude_dev_max_m": sv["altitude_dev_m"], "airspeed_dev_max_m_s": sv["airspeed_dev_m_s"],
        "groundspeed_min_m_s": float(vg.min()), "groundspeed_max_m_s": float(vg.max()),
        "bank_min_deg": float(mu.min()), "bank_max_deg": float(mu.max()),
    }
    if not with_cable:
        rows["drogue_radius_m"] = {"flown": None, "predicted": None}
        rows["drogue_altitude_m"] = {"flown": None, "predicted": None}
        return rows, wind, None
    tn = np.linalg.norm(rec.tow_force_enu_n[sel], axis=1)
    wind["tension_min_n"], wind["tension_max_n"] = float(tn.min()), float(tn.max())
    cs = cable_steady(rec, sel, c)
    d = rec.drogue_enu_m[sel]
    off = d[:, :2].mean(axis=0) - np.asarray(c[:2], dtype=float)
    u = w[:2] / ws if ws > 0 else np.array([1.0, 0.0])
    tp = rec.towpoint_enu_m[sel]
    rows["drogue_radius_m"] = {"flown": cs["drogue_radius_m"], "predicted": None}
    rows["drogue_altitude_m"] = {"flown": cs["drogue_altitude_m"], "predicted": None}
    drogue = {
        "target_altitude_m": target_altitude_m,
        "towpoint_orbit_radius_m": float(np.mean(np.hypot(tp[:, 0] - c[0], tp[:, 1] - c[1]))),
        "offset_from_centre_m": cs["drogue_offset_m"],
        "offset_downwind_m": float(off @ u),
        "offset_crosswind_m": float(off[0] * -u[1] + off[1] * u[0]),
        "excursion_radius_m": cs["drogue_excursion_radius_m"],
        "altitude_min_m": float(d[:, 2].min()), "altitude_max_m": float(d[:, 2].max()),
        # least-squares velocity of the drogue over the window: is it still drifting?
        "drift_m_s": [float(np.polyfit(rec.t_s[sel], d[:, i], 1)[0]) for i in range(2)],
        # the station-keeping figures: against the target ground point (the origin) and altitude
        "offset_from_target_m": float(np.hypot(*(d[:, :2].mean(axis=0) - np.asarray(target_en_m, dtype=float)))),
        "altitude_mean_m": float(d[:, 2].mean()),
        "altitude_range_m": float(d[:, 2].max() - d[:, 2].min()),
    }
    return rows, wind, drogue


def _settled_from(t_s, ok):
    """First time after which ``ok`` holds to the end (t_s[0] if always, None if not at the end)."""
    bad = np.nonzero(~ok)[0]
    if len(bad) == 0:
        return float(t_s[0])
    if bad[-1] == len(ok) - 1:
        return None
    return float(t_s[bad[-1] + 1])


def straight_start_summary(rec, load, steq, t_tr: float, steady, cmd) -> dict:
    """``--start straight``: the straight-tow state started from, the transition's peak tensions, the settling times.

    Peak tensions: the largest tow tension at the aircraft in the record and the largest segment
    tension the cable met (sampled every control step), each with its time. Settling times
    (None when not reached): the first time after which, up to the end, the tow tension stays
    within 3 % of the predicted steady value at the flown orbit, and the drogue's radius within
    10 % (at least 1 m) of its predicted value (the acceptance tolerances of the steady start).
    """
    out = {"mode": "straight", "transition_after_s": t_tr,
           "straight_tow": None if steq is None else steq.as_dict()}
    if load is None:
        return out
    ten = np.linalg.norm(rec.tow_force_enu_n, axis=1)
    after = rec.t_s >= t_tr
    i = int(np.argmax(np.where(after, ten, -1.0)))
    out.update({
        "peak_tow_tension_after_transition_n": float(ten[i]), "peak_tow_tension_t_s": float(rec.t_s[i]),
        "peak_segment_tension_n": load.peak_tension_n, "peak_segment_tension_t_s": load.peak_tension_t_s,
        "peak_segment": load.peak_tension_segment, "breaking_tension_n": load.breaking_tension_n,
    })
    if steady is not None:
        t_pred = steady["tow_tension_n"]["predicted"]
        d_pred = steady["drogue_radius_m"]["predicted"]
        c = cmd.centre_enu_m
        rd = np.hypot(rec.drogue_enu_m[:, 0] - c[0], rec.drogue_enu_m[:, 1] - c[1])
        out["tension_settled_s"] = _settled_from(rec.t_s, np.abs(ten - t_pred) <= 0.03 * t_pred)
        out["drogue_settled_s"] = _settled_from(rec.t_s, np.abs(rd - d_pred) <= max(0.1 * d_pred, 1.0))
    return out


def periodic_predictions(ac: AircraftSpec, comp, setup) -> dict:
    """What the periodic state of the compensated path predicts for the flight (SI, degrees).

    Drogue: mean offset from the target, mean altitude, altitude range, excursion radius (the
    periodic state's one-period statistics); tow tension range (the magnitude of the pull on the tow
    point, ``PeriodicState.tow_force_enu_n``, as the flight records it); the wind-axis bank range of the
    point-mass trim along the path with the periodic pull (``flighttow.path_trim``).
    """
    from ..path_trim import trim_periodic

    st = comp.state
    tr = trim_periodic(ac, st, setup.wind_at_m_s)
    mean = st.drogue_mean_enu_m
    pull = np.linalg.norm(st.tow_force_enu_n[:-1], axis=1)  # what the aircraft feels (centred: with the half segment)
    return {
        "offset_from_target_m": comp.offset_from_target_m,
        "altitude_mean_m": float(mean[2]),
        "altitude_range_m": float(st.altitude_range_m),
        "excursion_radius_m": float(st.excursion_radius_m),
        "tension_min_n": float(pull.min()),
        "tension_max_n": float(pull.max()),
        "bank_min_deg": float(np.degrees(np.min(np.abs(tr.bank_rad)))),
        "bank_max_deg": float(np.degrees(np.max(np.abs(tr.bank_rad)))),
        "trim": tr.as_dict(),
    }


STATION_ROWS = (
    ("drogue_offset_from_target_m", "drogue", "offset_from_target_m", "offset_from_target_m"),
    ("drogue_altitude_mean_m", "drogue", "altitude_mean_m", "altitude_mean_m"),
    ("drogue_altitude_range_m", "drogue", "altitude_range_m", "altitude_range_m"),
    ("drogue_excursion_radius_m", "drogue", "excursion_radius_m", "excursion_radius_m"),
    ("tension_min_n", "wind", "tension_min_n", "tension_min_n"),
    ("tension_max_n", "wind", "tension_max_n", "tension_max_n"),
    ("bank_min_deg", "wind", "bank_min_deg", "bank_min_deg"),
    ("bank_max_deg", "wind", "bank_max_deg", "bank_max_deg"),
)
"""The flown periodic state against the periodic solution: (row, summary, flown key, predicted key)."""


def station_rows(wind: dict, drogue: dict, predicted: dict) -> dict:
    """{row: {flown, predicted}} of the flown periodic state against the periodic solution."""
    src = {"wind": wind, "drogue": drogue}
    return {row: {"flown": src[s][kf], "predicted": predicted[kp]} for row, s, kf, kp in STATION_ROWS}


SETTLE_TOLERANCES = {
    # quantity: (relative, absolute floor); about a third of the acceptance tolerances the
    # table is read against (radius 1 %, altitude 5 m, tension 3 %, drogue radius 10 %)
    "orbit_radius_m": (0.003, 0.0),
    "altitude_m": (0.0, 1.5),
    "airspeed_m_s": (0.003, 0.0),
    "tow_tension_n": (0.01, 0.0),
    "drogue_radius_m": (0.03, 0.3),
    "drogue_altitude_m": (0.0, 1.5),
}
"""How much an orbit mean may change from the window's first whole orbit to its last before
the window is called unsettled: (fraction of the mean, absolute floor in the quantity's unit)."""

KICK_FIT_TIME_CONSTANTS = 10.0
"""Least span of the kick's fit, in time constants of the least-damped mode (the light aircraft's 20 m kick
fitted over 6.5 of them, a 600 s run, missed the decay rate by +15.9 %; over 10, 900 s, by -5.3 %)."""

KICK_SETTLE_TIME_CONSTANTS = 5.0
"""A kick's response is taken as gone after this many time constants (e^-5: 0.7 % left); the
flight's averaging window starts then when two whole orbits remain (``mission._window_start``)."""


def _orbit_series(rec, centre_enu_m, with_cable: bool, drogue_circle_radius: bool = False) -> dict:
    """The per-sample series whose orbit means the settling check compares (the drogue's radius about
    the centre, or with ``drogue_circle_radius`` about its own revolution mean: ``orbit_centre``)."""
    c = np.asarray(centre_enu_m, dtype=float)
    p = rec.pos_enu_m
    out = {"orbit_radius_m": np.hypot(p[:, 0] - c[0], p[:, 1] - c[1]), "altitude_m": p[:, 2],
           "airspeed_m_s": rec.airspeed_m_s}
    if with_cable:
        d = rec.drogue_enu_m
        out["tow_tension_n"] = np.linalg.norm(rec.tow_force_enu_n, axis=1)
        rd = drogue_circle_radius_series(rec.t_s, rec.towpoint_enu_m, d, c) if drogue_circle_radius else None
        out["drogue_radius_m"] = np.hypot(d[:, 0] - c[0], d[:, 1] - c[1]) if rd is None else rd
        out["drogue_altitude_m"] = d[:, 2]
    return out


def settling(rec, t_from_s: float, omega_rad_s: float, centre_enu_m, with_cable: bool, start: dict | None = None,
             kick: dict | None = None, drogue_circle_radius: bool = False) -> dict:
    """Whether the averaging window has settled, and how long a run would need if not.

    Compares each quantity's mean over the window's first whole orbit with its last
    (``SETTLE_TOLERANCES``; the drogue's radius about ``centre_enu_m``, or with ``drogue_circle_radius``
    about its own revolution mean, as the calm table reports it); fewer than two whole orbits cannot show it. A straight start has
    settled when its tension and drogue settling times (``straight_start_summary``) lie before
    the window; a kick's fit needs at least ``KICK_FIT_TIME_CONSTANTS`` time constants of the
    least-damped mode after its skipped first quarter. ``suggested_duration_s``: a run that
    would settle by these measures (twice the run when nothing better is known).
    """
    period = 2.0 * math.pi / omega_rad_s
    t_end = float(rec.t_s[-1])
    k = int(round((t_end - t_from_s) / period))
    reasons, changes, need = [], {}, []
    if k < 2:
        reasons.append(f"the window holds {k} whole orbit{'s' if k != 1 else ''} (at least 2 are needed to see a trend)")
        need.append(t_from_s + 3.0 * period)
    else:
        first = (rec.t_s >= t_from_s) & (rec.t_s < t_from_s + period)
        last = rec.t_s >= t_end - period
        for q, x in _orbit_series(rec, centre_enu_m, with_cable, drogue_circle_radius).items():
            a, b = float(np.mean(x[first])), float(np.mean(x[last]))
            rel, floor = SETTLE_TOLERANCES[q]
            changes[q] = b - a
            if abs(b - a) > max(rel * abs(b), floor):
                reasons.append(f"{q} moved by {b - a:+.4g} from the window's first orbit to its last")
        if reasons:
            need.append(2.0 * t_end)
    if start is not None:
        for key in ("tension_settled_s", "drogue_settled_s"):
            if key in start and (start[key] is None or start[key] > t_from_s):
                when = "never" if start[key] is None else f"only from {start[key]:.0f} s"
                reasons.append(f"{key[:-10]} settled {when}, the window starts at {t_from_s:.0f} s")
                need.append(max(2.0 * t_end, 1200.0) if start[key] is None else start[key] + max(600.0, 4.0 * period))
    if kick is not None:
        tau = kick["time_constant_s"]
        covered = kick["fit_window_s"][1] - kick["fit_window_s"][0]
        if covered < KICK_FIT_TIME_CONSTANTS * tau:
            reasons.append(f"the kick's fit covers {covered:.0f} s, {covered / tau:.1f} time constants of the least-damped "
                           f"mode ({tau:.0f} s; at least {KICK_FIT_TIME_CONSTANTS:g} are needed)")
            need.append(kick["time_s"] + KICK_FIT_TIME_CONSTANTS * tau / 0.75)
        if t_from_s < kick["time_s"] + KICK_SETTLE_TIME_CONSTANTS * tau - 1e-6:
            # the window holds the kick's response: it starts after the response has gone once
            # two whole orbits fit after that (flight.mission._window_start)
            reasons.append(f"the window starts at {t_from_s:.0f} s, within {KICK_SETTLE_TIME_CONSTANTS:g} time constants "
                           "of the kick: its means hold the kick's response")
            need.append(kick["time_s"] + KICK_SETTLE_TIME_CONSTANTS * tau + 3.0 * period)
    return {"settled": not reasons, "orbits_in_window": k, "changes": changes, "reasons": reasons,
            "suggested_duration_s": float(math.ceil(max(need) / 10.0) * 10.0) if need else None}
