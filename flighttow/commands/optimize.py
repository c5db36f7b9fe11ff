"""``flighttow optimize``: the paper's optimal orbit (Eqs. 47-48) for any aircraft (``--aircraft``).

A JSBSim model flighttow did not write is identified at the drogue's altitude + 0.8 L first and,
when the optimum's towpoint altitude is more than 100 m away, again there before a second
optimisation (``aircraft_model`` in the JSON says where and how well).

With ``--wind-speed``: the path that holds the drogue stillest over its target in that wind
(``flighttow.wind_optimum``); JSON keys feasible, reason, path {TowPath fields}, drogue
{target_altitude_m, offset_from_target_m, altitude_mean_m, altitude_range_m, excursion_radius_m,
drift_m_s}, tension_min_n, tension_max_n, breaking_tension_n, active_constraints, floquet
{max_multiplier_abs, stable, ...}, stages (each freedom stage's optimum).

Minimises the drogue orbit radius over (r, omega, d) under the strength, bank, C_L, load-factor
and power-or-thrust limits (``flighttow.design.optimize_orbit``). ``--strength-mpa`` sets the
sigma_ut of the strength constraint (the paper's Table 2 needs 450 MPa: ../shared/paper/NOTES.md);
by default the material's own strength is used. JSON keys: feasible, radius_m, omega_rad_s,
diameter_mm, drogue_radius_m, towpoint_altitude_m, cable_extension_m, max_real_eigenvalue_nd,
bank_deg, active_constraints, reason (when infeasible), and the trim and margins.
"""

from __future__ import annotations

import math

from ..specs import check_range
from .common import (add_cable_options, add_command, aircraft_model_from_args, aircraft_model_rows, drogue_altitude_from_args,
                     drogue_from_args, format_table)
from .trim import add_aircraft_options, aircraft_from_args


def cable_template_from_args(args):
    """CableSpec for the optimiser (its diameter is only the first guess)."""
    from ..specs import CableSpec, check_cable_options, material

    length, _, n = check_cable_options(args.length, None, args.masses)
    return CableSpec(length_m=length, diameter_m=1e-3, n_masses=n, material=material(args.material))


def run_in_wind(args) -> dict:
    """``--wind-speed``: the path design in wind (``flighttow.wind_optimum.optimize_in_wind``)."""
    import sys

    from ..flight.cosim import wind_from
    from ..specs import check_wind
    from ..wind_optimum import optimize_in_wind

    model = aircraft_model_from_args(args, first_altitude_guess(args))
    ac = model.spec.with_limits(bank_max_deg=args.bank_max_deg, cl_max=args.cl_max, load_factor_max=args.load_factor_max)
    margin = check_range("limit-margin", args.limit_margin, 0.0, 0.5)
    speed, from_deg, shear, z_ref = check_wind(args.wind_speed, args.wind_from_deg, args.wind_shear_exponent,
                                               args.wind_ref_altitude)
    wind = wind_from(speed, from_deg)
    if args.strength_mpa is not None:
        raise ValueError("strength-mpa: in wind the cable's own strength is used (drop --strength-mpa)")

    def log(line):
        """Progress of the stages on stderr."""
        print(f"flighttow optimize: {line}", file=sys.stderr)

    d = optimize_in_wind(
        ac, cable_template_from_args(args), drogue_from_args(args), wind,
        wind_shear_exponent=shear, wind_ref_altitude_m=z_ref,
        drogue_altitude_m=drogue_altitude_from_args(args), limit_margin=margin, freedom=args.freedom,
        design_masses=args.design_masses, max_evaluations=args.max_evaluations, log=log)
    out = d.as_dict()
    out["aircraft_model"] = model.as_dict()
    out.update({"aircraft": ac.name, "wind_from_deg": args.wind_from_deg, "limit_margin": margin,
                "length_m": args.length, "material": args.material})
    return _ground_warnings(out, args)


def _ground_warnings(out: dict, args) -> dict:
    """Add ``warnings`` when --drogue-altitude puts the designed drogue below the ground (0 m)."""
    from ..ground import stated_altitude_warnings

    out["warnings"] = list(out.get("warnings", [])) + stated_altitude_warnings(drogue_altitude_from_args(args))
    return out


def table_in_wind(res: dict) -> str:
    """Readable summary of the design in wind: the path, the drogue, the stages."""
    w = res["wind"]
    rows = [("aircraft", res["aircraft"]), ("wind", f"{w['speed_m_s']:.2f} m/s from {res['wind_from_deg']:g} deg "
                                                   f"(shear exponent {w['shear_exponent']:g})"),
            ("feasible", res["feasible"])]
    if res["reason"]:
        rows.append(("reason", res["reason"]))
    if res["path"]:
        p, d = res["path"], res["drogue"]
        rows += [
            ("path centre (east, north), m", f"{p['centre_east_m']:.1f}, {p['centre_north_m']:.1f}"),
            ("radius, m / period, s", f"{p['radius_m']:.2f} / {2 * math.pi / p['omega_rad_s']:.2f}"),
            ("tow point altitude, m", p["altitude_m"]),
            ("ellipse, m / tilt (cos, sin), m", f"{p['ellipse_m']:.2f} / {p['altitude_cos_m']:.2f}, {p['altitude_sin_m']:.2f}"),
            ("cable diameter, mm", res["diameter_mm"]),
            ("drogue offset from target, m", d["offset_from_target_m"]),
            ("drogue altitude mean / range, m", f"{d['altitude_mean_m']:.2f} / {d['altitude_range_m']:.2f}"),
            ("drogue excursion radius, m", d["excursion_radius_m"]),
            ("tension min / max / breaking, N", f"{res['tension_min_n']:.1f} / {res['tension_max_n']:.1f} / "
                                                f"{res['breaking_tension_n']:.0f}"),
            ("active limits", ", ".join(res["active_constraints"]) or "-"),
            ("Floquet max |mu|", res["floquet"]["max_multiplier_abs"] if res["floquet"] else math.nan),
        ]
    for s in res["stages"]:
        rows.append((f"stage {s['freedom']}", f"J {s['j_m']:.2f} m: excursion {s['excursion_radius_m']:.2f} m, altitude range "
                                             f"{s['altitude_range_m']:.2f} m ({s['evaluations']} evaluations, {s['wall_s']:.0f} s)"))
    rows += [("warning", w) for w in res.get("warnings", [])]
    return format_table(rows, "path design in wind (periodic cable states)")


def first_altitude_guess(args) -> float:
    """Where to identify a JSBSim model before the orbit is known: the drogue's altitude plus 0.8 L."""
    return drogue_altitude_from_args(args) + 0.8 * check_range("length", args.length, 0, 1e6, lo_open=True, unit="m")


REIDENTIFY_M = 100.0
"""An identified model is identified again at the optimum's towpoint altitude when it is this far off."""


def _optimize_at_orbit_altitude(args, cable, strength):
    """``optimize_orbit`` with the aircraft identified at the optimum's own altitude (one more pass if needed)."""
    from ..design import optimize_orbit

    model = aircraft_model_from_args(args, first_altitude_guess(args))
    for _ in range(2):
        design = optimize_orbit(
            aircraft_from_args(args, model=model), cable, drogue_from_args(args), strength_pa=strength,
            drogue_altitude_m=drogue_altitude_from_args(args), stability=not args.no_stability,
        )
        ident, h = model.identification, design.towpoint_altitude_m
        if ident is None or args.identify_altitude is not None or h is None or not math.isfinite(h) \
                or abs(h - ident.altitude_m) <= REIDENTIFY_M:
            break
        model = aircraft_model_from_args(args, h)
    return model, design


def run(args) -> dict:
    """Validate the options and run ``optimize_orbit`` (or, with ``--wind-speed``, the design in wind)."""
    from ..specs import check_int, check_wind

    # every option is checked, also those only the design in wind uses
    check_wind(args.wind_speed, args.wind_from_deg, args.wind_shear_exponent, args.wind_ref_altitude)
    check_int("design-masses", args.design_masses, 4, 1000)
    check_int("max-evaluations", args.max_evaluations, 1, 100000)
    if args.wind_speed is not None:
        return {**run_in_wind(args), "lumping": "paper"}  # the design's cable: the paper lumping

    strength = None
    if args.strength_mpa is not None:
        strength = check_range("strength-mpa", args.strength_mpa, 1, 10000, unit="MPa") * 1e6
    cable = cable_template_from_args(args)
    model, design = _optimize_at_orbit_altitude(args, cable, strength)
    out = design.as_dict()
    out["aircraft_model"] = model.as_dict()
    out["strength_mpa"] = (cable.material.strength_pa if strength is None else strength) / 1e6
    out["length_m"] = cable.length_m
    out["material"] = cable.material.name
    out["drogue_mass_kg"] = args.drogue_mass
    out["drogue_cda_m2"] = args.drogue_cda
    out["lumping"] = "paper"  # the paper's lumping, so that Tables 2-3 do not move
    return _ground_warnings(out, args)


def table(res: dict) -> str:
    """Readable summary."""
    if "stages" in res:
        return table_in_wind(res)

    def f(x, scale=1.0):
        return math.nan if x is None else x * scale

    rows = [("aircraft", res["aircraft"]), ("feasible", res["feasible"])]
    if not res["feasible"]:
        rows.append(("reason", res.get("reason", "")))
    rows += [
        ("orbit radius r, m", res["radius_m"]),
        ("omega, rad/s", res["omega_rad_s"]),
        ("airspeed, m/s", res["airspeed_m_s"]),
        ("cable diameter d, mm", res["diameter_mm"]),
        ("drogue radius r_d, m", res["drogue_radius_m"]),
        ("towpoint altitude, m", res["towpoint_altitude_m"]),
        ("cable extension, m", res["cable_extension_m"]),
        ("max tension, N", res["max_tension_n"]),
        ("max Re(lambda) (theta = omega t)", f(res["max_real_eigenvalue_nd"])),
        ("bank, deg", res["bank_deg"]),
        ("C_L", res["lift_coefficient"]),
        ("load factor", res["load_factor"]),
        ("power, kW", res["power_w"] / 1e3),
        ("thrust, N", res["thrust_n"]),
        ("active constraints", ", ".join(res["active_constraints"]) or "-"),
        ("strength used, MPa", res["strength_mpa"]),
        ("solver", f"{res['iterations']} SLSQP iterations, {res['evaluations']} evaluations, {res['wall_s']:.2f} s"),
    ]
    rows += [("warning", w) for w in res.get("warnings", [])]
    rows += aircraft_model_rows(res.get("aircraft_model"))
    return format_table(rows, "optimal orbit (paper Eqs. 47-48)")


def register(sub):
    """Add the ``optimize`` sub-command."""
    p = add_command(
        sub, "optimize", "the paper's optimal orbit (min drogue radius)",
        "Find the orbit radius, angular velocity and cable diameter that minimise the drogue's "
        "orbit radius under the aircraft's limits and the cable strength (paper Eqs. 47-48).",
        run, table,
    )
    add_aircraft_options(p)
    p.add_argument(
        "--strength-mpa", type=float, default=None, metavar="S",
        help="ultimate strength sigma_ut in the strength constraint, MPa, in [1, 10000] (default: the material's; the paper's Table 2 used 450)",
    )
    p.add_argument("--no-stability", action="store_true", help="skip the eigenvalue analysis of the optimum")
    w = p.add_argument_group("design in a steady wind (any --wind-speed switches it on)")
    w.add_argument("--wind-speed", type=float, default=None, metavar="M_S",
                   help="steady wind speed, m/s (at --wind-ref-altitude when sheared); unset: the paper's calm optimum")
    w.add_argument("--wind-from-deg", type=float, default=270.0, metavar="DEG",
                   help="direction the wind blows FROM, degrees clockwise from north")
    w.add_argument("--wind-shear-exponent", type=float, default=0.0, metavar="A",
                   help="power-law profile w(z) = w_ref (z / z_ref)^A (0: uniform)")
    w.add_argument("--wind-ref-altitude", type=float, default=10.0, metavar="M", help="reference altitude z_ref, m")
    w.add_argument("--freedom", default="speed", choices=("circle", "ellipse", "altitude", "speed"),
                   help="last freedom stage: circle (r, airspeed, d), + ellipse, + altitude harmonic, + speed harmonic")
    w.add_argument("--design-masses", type=int, default=40, metavar="N",
                   help="lumped masses of the cable the optimiser evaluates (the optimum is re-solved with --masses)")
    w.add_argument("--max-evaluations", type=int, default=80, metavar="N", help="COBYLA evaluations per stage")
    add_cable_options(p, diameter_default=None)
    return p
