"""``flighttow simulate``: closed-loop JSBSim flight of the orbit with the lumped-mass cable.

This module parses the options into a ``flighttow.flight.mission.Mission``, flies it with
``fly_mission`` and prints the table or the JSON; what the flight does is documented there.

Flies the aircraft's default orbit (the baseline optimum with the limit margin, ``orbit_plan.default_orbit``)
or the one given by ``--radius/--omega[/--altitude]``, for ``--duration`` seconds, with the orbit
autopilot (flighttow.flight) and the cable co-simulated (flighttow.flight.cable_load), starting
from the steady state (aircraft trimmed with the cable's pull, cable in its equilibrium shape).
The steady part (mean over the last whole orbits after the first two) is compared with the
predictions at the flown orbit: the cable equilibrium there (tension, drogue radius and
altitude) and the point-mass turn trim with that equilibrium's pull (bank, alpha, thrust).
``--no-cable`` flies the orbit alone and compares with the coordinated turn.

Sensors (flighttow.flight.sensors, estimation): by default the autopilot flies on simulated GPS,
AHRS, air data and a tow load cell through a complementary filter; ``--ideal-sensors`` flies on
the truth. JSON ``sensors`` {mode ("realistic"/"ideal"), ideal, seed, gps, ahrs, air_data,
load_cell: each sensor's rate, noise, bias, latency}.

JSON keys: aircraft, duration_s, wall_s, realtime_factor, commanded {radius_m, omega_rad_s,
altitude_m, airspeed_m_s, diameter_mm, drogue_altitude_m, limit_margin, source}, steady
{quantity: {"flown": x, "predicted": y}} for orbit_radius_m, omega_rad_s, altitude_m,
airspeed_m_s, bank_deg (wind-axis bank mu of the lift vector), roll_deg (Euler roll), alpha_deg,
beta_deg, thrust_n, power_w, tow_tension_n, drogue_radius_m, drogue_altitude_m (null without the
cable); deviations (largest after the first two orbits); files (record .npz, plots); records
(what --rrd/--tlog/--mavlink wrote: the tlog and the MAVLink stream as the flight runs, the rrd
after it; ``mavlink`` says ``sent``, as UDP confirms no delivery); ground (ground_altitude_m 0,
drogue_min_altitude_m, drogue_below_ground_s, cable_min_altitude_m), cable_flown (the settings
written into the tlog: length_m, diameter_m, masses, material, drogue_mass_kg, drogue_cda_m2 and,
for a calm orbit start, the start equilibrium; null without the cable) and warnings (the drogue or
the cable more than 1 m below the ground, flighttow.ground); settling {settled,
orbits_in_window, changes (last minus first whole orbit's mean of each quantity), reasons,
suggested_duration_s}: a window that has not settled is flagged in the table with the run
length that would settle it (flighttow.flight.steady.settling).

Calm air with the cable: ``steady.drogue_radius_m.flown`` is the radius of the drogue's circle
about its own centre (its mean over each revolution, flighttow.flight.orbit_centre), the quantity
the equilibrium predicts; ``drogue`` {target_altitude_m, towpoint_orbit_radius_m,
offset_from_centre_m (mean position from the target), excursion_radius_m, radius_about_target_m,
circle_radius_m, radius_about_flown_centre_m, towpoint_radius_about_flown_centre_m,
flown_centre_offset_mean_m/_max_m (the orbit actually flown: its centre from the target, the GPS's
error), centre_lag_mean_m/_max_m (the drogue circle's centre from the flown centre),
centre_offset_mean_m/_max_m (the drogue circle's centre from the target)}.

Records as the flight runs: the tlog and the MAVLink stream as it goes; ``flight_partial.npz``
(the record so far) and the rrd of it every 30 s of wall time (FLIGHTTOW_CHECKPOINT_S).
Interruption (Ctrl-C, SIGTERM, SIGHUP): the flight stops, both are written once more, the tlog
is closed, one line on stderr says what was kept, exit status 130, 143 or 129. The tlog carries the cable, drogue and start equilibrium flown as
STATUSTEXT ``ft:KEY=VALUE`` messages (flighttow.records.settings), which ``replay`` uses.

Straight start (``--start straight [--transition-after S]``, calm air, no kick): the aircraft
starts in straight, level flight at the orbit's altitude and airspeed on a line (a 100 km
lead-in circle) tangent to the orbit, the cable in its straight-tow steady state
(``flighttow.straight_tow``); the orbit is commanded at S seconds (default 30), when the
aircraft reaches the tangent point. Refused (exit 2) when that steady state's tension exceeds
the cable's breaking strength. The window is the later of the second half after the transition
and the last 600 s (the drogue has to descend from its straight-tow altitude); the JSON gains
``start`` {mode, transition_after_s, straight_tow (the state started from), peak tensions at the
aircraft after the transition and in any segment with their times, breaking_tension_n,
tension_settled_s, drogue_settled_s (time from which the tow tension stays within 3 % and the
drogue radius within 10 %, at least 1 m, of the predictions; None if never)}.

Winch (``--deploy-from``, ``--drogue-altitude-steps``, ``--length-harmonic``, ``--payload-mass``; calm
air): the cable on a winch (``flighttow.flight.winch_mission``, docs/winch_flight.md); the JSON gains
``winch`` {final_length_m, peak_tension_n, breaking_tension_n, deployed_s, peak_pull_n, ...} and, as
flown, ``deployment``, ``altitude_hold``, ``payload`` {mass_kg, lifted, reason, peak_tension_n, ...}.

Wind (``--wind-speed/--wind-from-deg/--wind-shear-exponent/--wind-ref-altitude``, ``--turbulence``;
any of them switches the wind code path on, even at 0 m/s): one steady profile on JSBSim's
atmosphere and on every cable node and the drogue (flighttow.flight.cosim). The orbit is then
not steady, so ``steady`` keeps the flown means but predicts only the commanded radius, omega,
altitude and airspeed (``predicted`` None elsewhere), and the JSON gains ``wind`` (the wind; the
aircraft's largest radius/altitude/airspeed deviations, ground-speed and bank ranges, tension
range over the last whole orbits) and ``drogue`` the excursion: ``offset_from_centre_m`` (mean
position's distance from the orbit centre), ``offset_downwind_m``/``offset_crosswind_m``,
``excursion_radius_m`` (radius of the circle about that mean containing its path), ``drift_m_s``
(its mean velocity over the window: zero once settled). In wind the window is the last whole
orbits of the second half of the flight (the start is the calm-air state, so the first half is
left to the transient).
"""

from __future__ import annotations

from .common import AIRCRAFT_HELP, add_aircraft_source_options, add_cable_options, add_command, add_numerics_options, format_table
from .. import winch as _WD


def mission_from_args(args):
    """The ``flighttow.flight.mission.Mission`` the options describe (validated there)."""
    from ..flight.mission import Mission
    from ..records import RecordOptions

    return Mission(
        aircraft=args.aircraft, duration_s=args.duration, dt_s=args.dt, cable=not args.no_cable, ground=args.ground,
        node_rate_hz=args.node_rate, kick_m=args.kick or 0.0, kick_time_s=args.kick_time, limit_margin=args.limit_margin,
        radius_m=args.radius, omega_rad_s=args.omega, altitude_m=args.altitude, start=args.start,
        transition_after_s=args.transition_after, wind_speed_m_s=args.wind_speed, wind_from_deg=args.wind_from_deg,
        wind_shear_exponent=args.wind_shear_exponent, wind_ref_altitude_m=args.wind_ref_altitude,
        turbulence=args.turbulence, turbulence_severity=args.turbulence_severity, turbulence_seed=args.turbulence_seed,
        compensation=not args.no_compensation, drogue_gps_rate_hz=args.drogue_gps_rate, drogue_gps_noise_m=args.drogue_gps_noise,
        drogue_gps_delay_s=args.drogue_gps_delay, drogue_gps_seed=args.drogue_gps_seed, keeper_gain=args.keeper_gain,
        length_m=args.length, diameter_mm=args.diameter_mm, masses=args.masses, material=args.material,
        drogue_mass_kg=args.drogue_mass, drogue_cda_m2=args.drogue_cda, drogue_altitude_m=args.drogue_altitude,
        out_dir=args.out, records=RecordOptions.from_args(args), lumping=args.lumping, integrator=args.integrator,
        identify_altitude_m=args.identify_altitude, ideal_sensors=args.ideal_sensors, sensor_seed=args.sensor_seed,
        gps_noise_m=args.gps_noise,
        towpoint_b_m=None if args.towpoint_b_m is None else tuple(args.towpoint_b_m),
        **_winch_args(args),
    )


def _pairs(name: str, items):
    """``T:Z`` strings -> ((T, Z), ...) floats; ValueError naming the option for anything else."""
    out = []
    for it in items:
        parts = str(it).split(":")
        try:
            if len(parts) != 2:
                raise ValueError
            out.append((float(parts[0]), float(parts[1])))
        except ValueError:
            raise ValueError(f"{name} = {it!r} must be T:Z (time s, drogue altitude m), e.g. 300:100") from None
    return tuple(out)


def _winch_args(args) -> dict:
    """The winch options as ``Mission`` fields (None where not given; checked by ``Mission``)."""
    keys = ("deploy_from_m", "deploy_at_s", "winch_rate_m_s", "winch_max_speed_m_s", "winch_max_accel_m_s2",
            "winch_brake_pull_n", "winch_max_power_w", "winch_min_length_m", "winch_capacity_m", "hold_tau_s",
            "payload_mass_kg", "payload_cda_m2", "payload_at_s", "capture_radius_m", "capture_speed_m_s", "reel_in_to_m")
    out = {k: getattr(args, k, None) for k in keys}
    steps = getattr(args, "drogue_altitude_steps", None)
    out["drogue_altitude_steps"] = None if steps is None else _pairs("drogue-altitude-steps", steps)
    harm = getattr(args, "length_harmonic", None)
    out["length_harmonics"] = None if harm is None else tuple(tuple(h) for h in harm)
    out["payload_deliver"] = bool(getattr(args, "deliver", False))
    return out


def run(args) -> dict:
    """Build the mission from the options, fly it (``flighttow.flight.mission.fly_mission``), return its JSON."""
    from ..flight.mission import fly_mission

    import sys

    def log(line):
        """Pre-flight design progress on stderr."""
        print(f"flighttow simulate: {line}", file=sys.stderr)

    return fly_mission(mission_from_args(args), log=log).as_dict()


def _wind_lines(res: dict) -> list[str]:
    """Table lines of the wind summary (none in calm air)."""
    lines = []
    if "wind" not in res:
        return lines
    w = res["wind"]
    turb = f", turbulence {w['turbulence']}" if w["turbulence"] else ""
    lines.append(f"  wind {w['speed_m_s']:.2f} m/s from {w['from_deg']:.0f} deg (shear exponent {w['shear_exponent']:g}, "
                 f"{w['wind_at_aircraft_m_s']:.2f} m/s at the aircraft{turb}): not a steady orbit, no predictions")
    lines.append(f"  aircraft over the last orbits: radius within {w['radius_dev_max_m']:.2f} m of the commanded, altitude "
                 f"{w['altitude_dev_max_m']:.2f} m, airspeed {w['airspeed_dev_max_m_s']:.3f} m/s; ground speed "
                 f"{w['groundspeed_min_m_s']:.1f}..{w['groundspeed_max_m_s']:.1f} m/s, bank {w['bank_min_deg']:.1f}..{w['bank_max_deg']:.1f} deg")
    if "tension_min_n" in w:
        lines.append(f"  tow tension {w['tension_min_n']:.1f}..{w['tension_max_n']:.1f} N")
    return lines


def _drogue_lines(res: dict) -> list[str]:
    """Table lines of the drogue summary."""
    lines = []
    if "drogue" not in res:
        return lines
    d = res["drogue"]
    tgt = "" if d.get("target_altitude_m") is None else f" (target altitude {d['target_altitude_m']:g} m)"
    extra = ""
    if "offset_downwind_m" in d:
        extra = f" ({d['offset_downwind_m']:+.2f} m downwind, {d['offset_crosswind_m']:+.2f} m crosswind)"
    lines.append(f"  drogue: mean offset from the orbit centre {d['offset_from_centre_m']:.2f} m{extra}, "
                 f"excursion radius {d['excursion_radius_m']:.2f} m{tgt}")
    if "circle_radius_m" in d:
        lines.append(f"  drogue circle {d['circle_radius_m']:.2f} m about its own centre ({d['radius_about_target_m']:.2f} m "
                     f"about the target); flown orbit's centre {d['flown_centre_offset_mean_m']:.2f} m from the target "
                     f"(max {d['flown_centre_offset_max_m']:.2f}), drogue circle's centre {d['centre_offset_mean_m']:.2f} m "
                     f"(max {d['centre_offset_max_m']:.2f})")
    if "station_keeping" in res:
        lines.append(f"  drogue: mean {d['offset_from_target_m']:.2f} m from the target, mean altitude {d['altitude_mean_m']:.2f} m "
                     f"(target {d['target_altitude_m']:g} m), altitude range {d['altitude_range_m']:.1f} m")
    if "drift_m_s" in d:
        lines.append(f"  drogue altitude {d['altitude_min_m']:.1f}..{d['altitude_max_m']:.1f} m; mean drift over the window "
                     f"({d['drift_m_s'][0]:+.3f}, {d['drift_m_s'][1]:+.3f}) m/s east, north (0 when settled)")
    return lines


def _kick_lines(res: dict) -> list[str]:
    """Table line of the kick's fitted decay against the least-damped mode."""
    lines = []
    if "kick" not in res:
        return lines
    k = res["kick"]
    lines.append(f"  kick at {k['time_s']:.0f} s: fitted decay {k['fitted_decay_rate_1_s']:.5f} 1/s, frequency "
                 f"{k['fitted_frequency_rad_s']:.4f} rad/s; least-damped mode {k['predicted_decay_rate_1_s']:.5f} 1/s, "
                 f"{k['predicted_frequency_rad_s']:.4f} rad/s (decay {100 * k['decay_rate_rel_error']:+.1f} %)")
    return lines


def _start_lines(res: dict) -> list[str]:
    """Table lines of a straight start."""
    lines = []
    if "start" not in res:
        return lines
    s = res["start"]
    st = s.get("straight_tow") or {}
    lines.append(f"  straight start: orbit commanded at {s['transition_after_s']:g} s" + (
        f"; straight-tow state: tension {st['top_tension_n']:.1f} N, drogue {st['drogue_trail_m']:.0f} m behind and "
        f"{st['drogue_depth_m']:.1f} m below (altitude {st['drogue_altitude_m']:.1f} m)" if st else ""))
    if "peak_segment_tension_n" in s:
        fmt = lambda t: "not settled" if t is None else f"{t:.0f} s"  # noqa: E731
        lines.append(f"  peak tensions: {s['peak_segment_tension_n']:.1f} N (segment {s['peak_segment']}, at "
                     f"{s['peak_segment_tension_t_s']:.1f} s; breaking {s['breaking_tension_n']:.0f} N), at the aircraft "
                     f"after the transition {s['peak_tow_tension_after_transition_n']:.1f} N at {s['peak_tow_tension_t_s']:.1f} s")
        if "tension_settled_s" in s:
            lines.append(f"  settled: tow tension within 3 % from {fmt(s['tension_settled_s'])}, drogue radius within 10 % "
                         f"from {fmt(s['drogue_settled_s'])}")
    return lines


def _winch_lines(res: dict) -> list[str]:
    """Table lines of a flight on the winch (``flight.winch_mission``)."""
    w = res.get("winch")
    if not w:
        return []
    lines = [f"  winch: {w['final_length_m']:.1f} m out at the end ({w['min_length_m']:.1f}..{w['max_length_m']:.1f} m), "
             f"peak pull {w['peak_pull_n']:.0f} N at {w['peak_pull_at_s']:.1f} s, peak segment tension {w['peak_tension_n']:.0f} N "
             f"(breaking {w['breaking_tension_n']:.0f} N), brake slipping {w['brake_slip_s']:.1f} s"]
    d = res.get("deployment")
    if d:
        fmt = lambda t: "never" if t is None else f"{t:.0f} s"  # noqa: E731
        dv = d["max_deviations"]
        lines.append(f"  deployment {d['from_m']:g} -> {d['to_m']:g} m at {d['rate_m_s']:g} m/s: out at {fmt(d['deployed_s'])}, "
                     f"drogue steady (10 %) from {fmt(d.get('time_to_steady_s'))}; aircraft: altitude within "
                     f"{dv['altitude_m']:.1f} m, airspeed {dv['airspeed_m_s']:.2f} m/s, bank up to {dv['bank_max_deg']:.1f} deg, "
                     f"alpha up to {dv['alpha_max_deg']:.1f} deg")
    for r in (res.get("altitude_hold") or {}).get("steps", []):
        if r.get("max_abs_error_m") is not None:
            lines.append(f"  altitude hold {r['command_m']:g} m from {r['from_s']:g} s: drogue within {r['max_abs_error_m']:.2f} m "
                         f"over the last {r['orbits']} orbits, {r['length_out_m']:.1f} m out")
    p = res.get("payload")
    if p:
        state = "released" if p["released_at_s"] is not None else ("lifted" if p["lifted"] else "not lifted")
        lines.append(f"  payload {p['mass_kg']:g} kg ({p['mode']}): {state}" + (f", {p['reason']}" if p["reason"] else "")
                     + (f"; closest to the aircraft {p['closest_to_aircraft_m']:.1f} m" if p["closest_to_aircraft_m"] else "")
                     + (f"; peak tension {p['peak_tension_n']:.0f} N" if p["peak_tension_n"] else ""))
    return lines


def _station_lines(res: dict) -> list[str]:
    """Table lines of station keeping: the flown periodic state against the periodic solution."""
    sk = res.get("station_keeping")
    if not sk:
        return []
    p = sk["path"]
    lines = [f"  station keeping: path centre ({p['centre_east_m']:.1f}, {p['centre_north_m']:.1f}) m, tow point altitude "
             f"{p['altitude_m']:.1f} m, period {sk['periodic']['period_s']:.2f} s (designed in {sk['design_s']:.1f} s); "
             f"outer loop {sk['keeper']['corrections']} corrections, final centre ({sk['keeper']['final_centre_en_m'][0]:.1f}, "
             f"{sk['keeper']['final_centre_en_m'][1]:.1f}) m, altitude {sk['keeper']['final_altitude_m']:.1f} m",
             f"  {'periodic state':<28} {'flown':>12} {'periodic':>12}"]
    for k, v in sk["rows"].items():
        lines.append(f"  {k:<28} {v['flown']:>12.4g} {v['predicted']:>12.4g}")
    trim = sk["predicted"]["trim"]
    if trim["violated"]:
        over = ", ".join(f"{k} by {-100 * trim['margins'][k]:.1f} %" for k in trim["violated"])
        lines.append(f"  the point-mass trim along the path exceeds the aircraft's limits at its worst phase ({over}): "
                     "the flight trades speed and height there")
    return lines


def _cable_row(res: dict) -> list:
    """The cable and drogue flown (what the tlog's settings carry), as a table row."""
    c = res.get("cable_flown")
    if not c:
        return []
    return [("cable flown", f"{c['length_m']:g} m x {1e3 * c['diameter_m']:.4g} mm {c['material']}, {c['masses']} masses; "
                            f"drogue {c['drogue_mass_kg']:g} kg, CdA {c['drogue_cda_m2']:g} m^2")]
def _settling_lines(res: dict) -> list[str]:
    """The warning that the window had not settled, with the run length that would."""
    st = res.get("settling")
    if not st or st["settled"]:
        return []
    lines = ["  NOT SETTLED: the steady-state rows above are not yet the steady state (" + "; ".join(st["reasons"]) + ")"]
    if st["suggested_duration_s"]:
        lines.append(f"  run at least --duration {st['suggested_duration_s']:.0f}")
    return lines


def table(res: dict) -> str:
    """Readable validation table: flown vs predicted."""
    c = res["commanded"]
    foreign = res.get("aircraft_model", {}).get("parameters_from", "preset") != "preset"
    head = format_table(
        [
            ("aircraft", res["aircraft"]),
            ("commanded radius, m", c["radius_m"]),
            ("commanded omega, rad/s", c["omega_rad_s"]),
            ("commanded altitude, m", c["altitude_m"]),
            ("commanded airspeed, m/s", c["airspeed_m_s"]),
            ("orbit source", c["source"] + ("" if not foreign else f"; aircraft parameters {res['aircraft_model']['parameters_from']}")),
            *_cable_row(res),
            ("simulated, s", res["duration_s"]),
            ("wall, s", res["wall_s"]),
            ("real-time factor", res["realtime_factor"]),
            ("lumping, integrator", f"{res['lumping']}, {res['integrator']}"),
        ],
        "flighttow simulate" + ("" if res["cable"] else " (no cable)"),
    )
    basis = ("commanded orbit; in wind no steady prediction" if "wind" in res else
             "turn trim with the cable's pull and cable equilibrium at the flown orbit" if res["cable"]
             else "point-mass coordinated turn at the flown orbit")
    lines = [head, f"steady state, mean over the last whole orbits from {res['steady_from_s']:.0f} s (flown vs {basis}):"]
    # where the predictions' parameters came from: a column for identified or described aircraft (a
    # preset's table stays as it was, tests/cli_golden.py; its JSON says "preset" in predictions_from)
    foreign = res.get("aircraft_model", {}).get("parameters_from", "preset") != "preset"
    src = res.get("predictions_from", {}) if foreign else {}
    lines.append(f"  {'quantity':<18} {'flown':>14} {'predicted':>14} {'difference':>12}" + ("  parameters from" if foreign else ""))
    for k, v in res["steady"].items():
        f = "-" if v["flown"] is None else f"{v['flown']:.6g}"
        p = "-" if v["predicted"] is None else f"{v['predicted']:.6g}"
        diff = "-"
        if v["flown"] is not None and v["predicted"] is not None:
            dv = v["flown"] - v["predicted"]
            diff = f"{dv:+.3g}" if k.endswith("_deg") or k.endswith("altitude_m") or v["predicted"] == 0 else f"{100 * dv / v['predicted']:+.2f} %"
        lines.append(f"  {k:<18} {f:>14} {p:>14} {diff:>12}" + (f"  {src.get(k, '-')}" if foreign else ""))
    lines += _wind_lines(res) + _drogue_lines(res) + _station_lines(res) + _kick_lines(res) + _start_lines(res)
    lines += _winch_lines(res)
    lines += _settling_lines(res)
    d = res["deviations"]
    lines.append(f"  largest deviations: radius {d['radius_min_m']:.2f}..{d['radius_max_m']:.2f} m, "
                 f"altitude {d['altitude_max_m']:.2f} m, airspeed {d['airspeed_max_m_s']:.3f} m/s")
    lines.append(f"  written: {res['files']['record']} and {len(res['files']['plots'])} plots")
    for kind, info in res.get("records", {}).items():
        where = info.get("path") or info.get("url")
        if where:
            lines.append(f"  {kind}: {where}")
    lines += [f"  warning: {w}" for w in res.get("warnings", [])]
    return "\n".join(lines)


def _add_sensor_options(p) -> None:
    """The autopilot's sensors (flighttow.flight.sensors)."""
    s = p.add_argument_group("sensors (default: the autopilot flies on simulated GPS, AHRS, air data and a load cell)")
    s.add_argument("--ideal-sensors", action="store_true", help="fly on the true state, tow force and wind (perfect knowledge)")
    s.add_argument("--sensor-seed", type=int, default=1, metavar="N", help="seed of the sensors' noise, in [0, 4294967295]")
    s.add_argument("--gps-noise", type=float, default=None, metavar="M",
                   help="GPS position error, 1 sigma per horizontal axis (slowly varying, 1.5x vertically), m, in [0, 100] "
                        "(default 1.7: a u-blox M8-class receiver with SBAS, 2.0 m CEP)")


def _add_wind_options(p) -> None:
    """The wind, turbulence and station-keeping options."""
    w = p.add_argument_group("wind and turbulence (default: calm air)")
    w.add_argument("--wind-speed", type=float, default=None, metavar="M_S",
                   help="steady wind speed, m/s (at --wind-ref-altitude when sheared), on the aircraft and every cable node; "
                        "unset: calm air%(default).0s")
    w.add_argument("--wind-from-deg", type=float, default=None, metavar="DEG",
                   help="direction the wind blows FROM, degrees clockwise from north (meteorological; unset: 0)%(default).0s")
    w.add_argument("--wind-shear-exponent", type=float, default=None, metavar="A",
                   help="power-law profile w(z) = w_ref (z / z_ref)^A above the ground (unset: 0, uniform)%(default).0s")
    w.add_argument("--wind-ref-altitude", type=float, default=None, metavar="M", help="reference altitude z_ref of the profile, m (unset: 10)%(default).0s")
    w.add_argument("--turbulence", action="store_true", help="JSBSim's MIL-F-8785C (Dryden) turbulence on the aircraft")
    w.add_argument("--turbulence-severity", default="light", metavar="LEVEL", help="light, moderate or severe")
    w.add_argument("--turbulence-seed", type=int, default=1, metavar="N", help="JSBSim's random seed for the turbulence, in [0, 2147483647]")
    k = p.add_argument_group("station keeping in a steady wind (with the cable and --start orbit)")
    k.add_argument("--no-compensation", action="store_true",
                   help="fly the circle centred on the target instead of the path that holds the drogue over it")
    k.add_argument("--drogue-gps-rate", type=float, default=2.0, metavar="HZ", help="drogue GPS fix rate for the outer loop, Hz, in [0.1, 50]")
    k.add_argument("--drogue-gps-noise", type=float, default=2.0, metavar="M", help="drogue GPS noise, 1 sigma per axis, m, in [0, 100]")
    k.add_argument("--drogue-gps-delay", type=float, default=0.2, metavar="S", help="drogue GPS latency, s, in [0, 10]")
    k.add_argument("--drogue-gps-seed", type=int, default=1, metavar="N", help="seed of the drogue GPS noise, in [0, 4294967295]")
    k.add_argument("--keeper-gain", type=float, default=0.3, metavar="K",
                   help="outer-loop gain in [0, 1]: fraction of the orbit's mean drogue error removed per orbit (0 holds the designed path)")


def _add_winch_options(p) -> None:
    """The winch options (``flighttow.flight.winch_mission``; unset: no winch)."""
    w = p.add_argument_group("winch: deployment, length control, payload (any of --deploy-from, --drogue-altitude-steps, "
                             "--length-harmonic, --payload-mass switches it on; calm air, implicit integrator)")
    w.add_argument("--deploy-from", dest="deploy_from_m", type=float, default=None, metavar="M",
                   help="with --start straight: start with M metres out and pay out to --length, M in [--winch-min-length, --length)")
    w.add_argument("--deploy-at", dest="deploy_at_s", type=float, default=None, metavar="S",
                   help="time the deployment starts, s, in [0, --duration] (default 0: before the turn)")
    w.add_argument("--winch-rate", dest="winch_rate_m_s", type=float, default=None, metavar="M_S",
                   help="deployment and reel-in rate, m/s, in (0, --winch-max-speed] (default 2)")
    w.add_argument("--winch-max-speed", dest="winch_max_speed_m_s", type=float, default=None, metavar="M_S",
                   help=f"winch speed limit, m/s, in (0, 100] (default {_WD.DEFAULT_MAX_SPEED_M_S:g}, as on tow)")
    w.add_argument("--winch-max-accel", dest="winch_max_accel_m_s2", type=float, default=None, metavar="M_S2",
                   help=f"winch acceleration limit, m/s^2, in (0, 100] (default {_WD.DEFAULT_MAX_ACCEL_M_S2:g}, as on tow)")
    w.add_argument("--winch-brake-pull", dest="winch_brake_pull_n", type=float, default=None, metavar="N",
                   help="pull above which the brake slips and pays out, N, in (0, 1e8] (default "
                        f"{100 * _WD.DEFAULT_BRAKE_FRACTION:g} %% of the breaking load, as on tow)")
    w.add_argument("--winch-max-power", dest="winch_max_power_w", type=float, default=None, metavar="W",
                   help=f"winch power limit reeling in, W, in (0, 1e8] (default {_WD.DEFAULT_MAX_POWER_W:g}, as on tow)")
    w.add_argument("--winch-min-length", dest="winch_min_length_m", type=float, default=None, metavar="M",
                   help=f"shortest length out, m, in (0, --length) (default {_WD.DEFAULT_MIN_LENGTH_M:g}, as on tow)")
    w.add_argument("--winch-capacity", dest="winch_capacity_m", type=float, default=None, metavar="M",
                   help="cable the spool holds, m, in [--length, 1e6] (default --length)")
    w.add_argument("--drogue-altitude-steps", nargs="+", default=None, metavar="T:Z",
                   help="hold the drogue at altitude Z m from time T s by the length out (e.g. 0:0 300:100 700:0)")
    w.add_argument("--hold-tau", dest="hold_tau_s", type=float, default=None, metavar="S",
                   help="time constant of the drogue-altitude hold, s, in [1, 3600] (default two orbit periods)")
    w.add_argument("--length-harmonic", nargs=3, type=float, action="append", default=None, metavar=("K", "AMP_M", "PHASE_DEG"),
                   help="add A cos(K omega t + phase) to the length command (repeatable; faded in over the first orbit), "
                        "K in [1, 10], A in [0, 1000] m, phase in [-360, 360] deg")
    w.add_argument("--payload-mass", dest="payload_mass_kg", type=float, default=None, metavar="KG",
                   help="pick up (with --ground) a payload of KG kg, in (0, 100000], from the ground below the orbit centre")
    w.add_argument("--payload-cda", dest="payload_cda_m2", type=float, default=None, metavar="M2",
                   help="payload drag area, m^2, in [0, 1000] (default 0)")
    w.add_argument("--payload-at", dest="payload_at_s", type=float, default=None, metavar="S",
                   help="attach the payload at S s, in [0, --duration] (default: when the drogue is within --capture-radius)")
    w.add_argument("--capture-radius", dest="capture_radius_m", type=float, default=None, metavar="M",
                   help="capture distance drogue-payload, m, in (0, 10000] (default 5)")
    w.add_argument("--capture-speed", dest="capture_speed_m_s", type=float, default=None, metavar="M_S",
                   help="largest drogue speed at capture or release, m/s, in (0, 100] (default 2)")
    w.add_argument("--reel-in-to", dest="reel_in_to_m", type=float, default=None, metavar="M",
                   help="after the pickup reel in to M m at --winch-rate, in [--winch-min-length, --length] (default 50)")
    w.add_argument("--deliver", action="store_true",
                   help="delivery: the payload hangs on the drogue from the start and is released on the ground")


def register(sub):
    """Add the ``simulate`` sub-command."""
    p = add_command(
        sub, "simulate", "closed-loop JSBSim flight of the orbit with the cable (the main job)",
        "Fly the aircraft's orbit in JSBSim with the orbit autopilot while the lumped-mass cable is "
        "integrated alongside (tow point state to the cable, top tension back to JSBSim every "
        "control step), and compare the steady flight with the turn trim and the cable equilibrium "
        "at the flown orbit. Default orbit: the baseline optimum with --limit-margin on every "
        "aircraft limit. Writes flight.npz (time histories, decimated cable nodes) and plots into --out.",
        run, table,
    )
    p.add_argument("--aircraft", required=True, metavar="NAME", help=AIRCRAFT_HELP + " (foreign models: single-engine)")
    add_aircraft_source_options(p)
    p.add_argument("--duration", type=float, default=600.0, metavar="S", help="simulated time, s, in [1, 36000]")
    p.add_argument("--dt", type=float, default=1.0 / 120.0, metavar="S", help="JSBSim time step, s, in [0.001, 0.05]")
    p.add_argument("--no-cable", action="store_true", help="fly without the cable")
    p.add_argument("--ground", action="store_true", help="ground contact at 0 m for the drogue and cable nodes")
    p.add_argument("--node-rate", type=float, default=1.0, metavar="HZ", help="rate at which cable node positions are recorded in flight.npz, [0, 100] Hz (with --rrd at least --cable-rate)")
    p.add_argument("--kick", type=float, default=0.0, metavar="M",
                   help="displace the drogue by M metres, in [0, 1000] (lower third of the cable, tapering) once settled and "
                        "fit the decay against the least-damped eigenvalues (on the sensors the flight is flown twice, the second "
                        "without the kick, and the fit is on the drogue's displacement from that twin: the GPS drift cancels)")
    p.add_argument("--kick-time", type=float, default=None, metavar="S", help="time of the kick (default two orbits, at most 30 %% of the run)")
    p.add_argument("--limit-margin", type=float, default=0.05, metavar="F",
                   help="fraction by which every aircraft limit is shrunk for the default orbit (0..0.5)")
    p.add_argument("--radius", type=float, default=None, metavar="M", help="commanded orbit radius, m, in [10, 100000] (default: optimum)")
    p.add_argument("--omega", type=float, default=None, metavar="RAD_S", help="commanded angular velocity, rad/s, in [0.001, 10] (default: optimum)")
    p.add_argument("--altitude", type=float, default=None, metavar="M",
                   help="commanded altitude, m, in [200, 15000] (default: the cable equilibrium's towpoint altitude for --drogue-altitude)")
    p.add_argument("--start", default="orbit", choices=("orbit", "straight"),
                   help="orbit: trimmed on the orbit with the cable in its orbit equilibrium (default); straight: straight, "
                        "level flight with the cable in its straight-tow steady state, the orbit commanded after --transition-after")
    p.add_argument("--transition-after", type=float, default=30.0, metavar="S",
                   help="with --start straight: time at which the orbit is commanded, s, in [0, --duration]")
    p.add_argument("--out", default=None, metavar="DIR", help="output folder (default: ./simulate-<aircraft>)")
    _add_sensor_options(p)
    _add_wind_options(p)
    _add_winch_options(p)
    add_cable_options(p, diameter_default=None)
    add_numerics_options(p, lumping_default="auto", integrator_default="auto",
                         auto_note="centred and implicit, in wind with station keeping too")
    from ..records import add_record_options

    add_record_options(p)
    return p
