"""``flighttow trim``: point-mass turn trim of an aircraft towing the cable (Eqs. 40-46).

The towpoint tension T^(n) and the aircraft altitude come from the cable equilibrium at the
same orbit (drogue at ``--drogue-altitude``, 0 m by default, as in the paper's tables).
JSON keys: bank_deg, alpha_deg, lift_coefficient, load_factor, thrust_n, power_w, feasible,
violated (limits exceeded), margins, plus the equilibrium's towpoint_altitude_m and
tension_rot_n.
"""

from __future__ import annotations

from ..specs import check_orbit, check_range
from .common import (AIRCRAFT_HELP, add_aircraft_source_options, add_cable_options, add_command, aircraft_model_from_args,
                     aircraft_model_rows, cable_from_args, drogue_altitude_from_args, drogue_from_args, format_table)


def add_aircraft_options(p):
    """--aircraft and the limit options shared by ``trim`` and ``optimize``."""
    g = p.add_argument_group("aircraft and limits (defaults: the paper's)")
    g.add_argument("--aircraft", required=True, metavar="NAME", help=AIRCRAFT_HELP)
    g.add_argument("--bank-max-deg", type=float, default=None, metavar="DEG", help="bank limit phi_max, deg in [5, 89] (preset: 70)")
    g.add_argument(
        "--cl-max", type=float, default=None, metavar="CL",
        help="C_Lmax (preset: 1.1), at most 5; a change adds Delta C_D0 = 0.1 Delta C_Lmax (paper Sec. V.B), so it must stay above C_Lmax - 10 C_D0 of the preset",
    )
    g.add_argument("--load-factor-max", type=float, default=None, metavar="N", help="load-factor limit n_max in [1.1, 20] (preset: 4)")
    g.add_argument("--limit-margin", type=float, default=0.0, metavar="F", help="shrink every limit by this fraction (0..0.5)")
    add_aircraft_source_options(g)
    return g


def aircraft_from_args(args, altitude_m: float = 2000.0, model=None):
    """AircraftSpec from ``--aircraft`` and the limit options (ValueError names the bad option).

    ``model`` (an already resolved ``AircraftModel``) is used instead of resolving ``--aircraft``
    at ``altitude_m`` (see ``common.aircraft_model_from_args``).
    """
    model = model or aircraft_model_from_args(args, altitude_m)
    ac = model.spec.with_limits(bank_max_deg=args.bank_max_deg, cl_max=args.cl_max, load_factor_max=args.load_factor_max)
    margin = check_range("limit-margin", args.limit_margin, 0.0, 0.5)
    return ac.with_limits(margin=margin) if margin > 0 else ac


def run(args) -> dict:
    """Solve the equilibrium at (r, omega), then trim the aircraft with its top tension."""
    from ..equilibrium import solve_equilibrium
    from ..trim import trim_turn

    from ..specs import AIRCRAFT

    if str(args.aircraft).strip().lower() in AIRCRAFT:
        aircraft_from_args(args)  # a preset's limit options are refused before any work
    r, w = check_orbit(args.radius, args.omega)
    cable, drogue, zd = cable_from_args(args), drogue_from_args(args), drogue_altitude_from_args(args)
    eq = solve_equilibrium(cable, drogue, r, w, zd)
    model = aircraft_model_from_args(args, eq.towpoint_altitude_m)
    ac = aircraft_from_args(args, model=model)
    tr = trim_turn(ac, r, w, eq.towpoint_altitude_m, eq.tension_rot_n)
    out = {"aircraft": ac.name}
    out.update(tr.as_dict())
    out["aircraft_model"] = model.as_dict()
    out["towpoint_altitude_m"] = eq.towpoint_altitude_m
    out["drogue_radius_m"] = eq.drogue_radius_m
    out["diameter_mm"] = cable.diameter_m * 1e3
    return out


def table(res: dict) -> str:
    """Readable summary."""
    rows = [
        ("aircraft", res["aircraft"]),
        ("orbit radius, m", res["radius_m"]),
        ("omega, rad/s", res["omega_rad_s"]),
        ("airspeed, m/s", res["airspeed_m_s"]),
        ("altitude (towpoint), m", res["altitude_m"]),
        ("tow tension T^(n) (rot), N", ", ".join(f"{c:.4g}" for c in res["tension_rot_n"])),
        ("bank, deg", res["bank_deg"]),
        ("alpha, deg", res["alpha_deg"]),
        ("C_L", res["lift_coefficient"]),
        ("load factor", res["load_factor"]),
        ("thrust, N", res["thrust_n"]),
        ("power, kW", res["power_w"] / 1e3),
        ("margins", ", ".join(f"{k} {v:+.4f}" for k, v in res["margins"].items())),
        ("feasible", res["feasible"]),
        ("violated", ", ".join(res["violated"]) or "-"),
    ]
    rows += aircraft_model_rows(res.get("aircraft_model"))
    return format_table(rows, "turn trim (paper Eqs. 40-46)")


def register(sub):
    """Add the ``trim`` sub-command."""
    p = add_command(
        sub, "trim", "point-mass turn trim with the cable's tension",
        "Steady banked turn of the point-mass aircraft (paper Eqs. 40-46) on the orbit (r, omega), "
        "pulled by the cable's top tension from the equilibrium at that orbit.", run, table,
    )
    add_aircraft_options(p)
    p.add_argument("--radius", type=float, required=True, metavar="M", help="aircraft orbit radius r, m, in [1, 100000]")
    p.add_argument("--omega", type=float, required=True, metavar="RAD_S", help="orbit angular velocity, rad/s, in [0.001, 10] (speed r omega at most 700 m/s)")
    add_cable_options(p)
    return p
