"""``flighttow identify``: the point-mass parameters of any JSBSim model, identified from JSBSim itself.

``--aircraft`` as everywhere (a preset is identified too, as if it were foreign: its model
was generated from the preset, so the preset is the truth to compare with; the table shows
it). ``--altitude`` (m, default 2000) is where the trims and full-throttle runs are made
(``flighttow.flight.identify``); ``--airspeed`` (m/s, optional) where the power or thrust
available is measured (default: its mean over 1.2-1.8 x the stall speed). JSON keys: aircraft_model {name, source, identified
{parameter: {value, fit_residual, fitted_over, unit}}}, preset (the preset's values, presets only).
"""

from __future__ import annotations

from ..specs import check_range
from .common import AIRCRAFT_HELP, add_command, aircraft_model_rows, format_table


def run(args) -> dict:
    """Resolve ``--aircraft`` and identify it at ``--altitude`` (through the cache)."""
    from dataclasses import replace

    from ..flight.aircraft_source import resolve_aircraft
    from ..flight.identify import identify_cached

    h = check_range("altitude", args.altitude, 0, 20000, unit="m")
    v = None if args.airspeed is None else check_range("airspeed", args.airspeed, 10, 400, unit="m/s")
    model = resolve_aircraft(args.aircraft, h)
    out = {"aircraft": model.name}
    if model.identification is None:  # preset or description: identify its generated model as if foreign
        ident = identify_cached(model.name, model.root, model.aircraft_dir, h, label=args.aircraft,
                                engine_dirs=[model.aircraft_dir / model.name / "Engines"], airspeed_m_s=v)
        ac = model.spec
        out["preset"] = {"cl_alpha_per_rad": ac.cl_alpha, "alpha0_rad": ac.alpha0_rad, "cd0": ac.cd0, "k_induced": ac.k_induced,
                         "cl_max_usable": ac.cl_max, "mass_kg": ac.mass_kg, "area_m2": ac.area_m2,
                         "power_available_w" if ac.power_limited else "thrust_available_n":
                             ac.power_max_w if ac.power_limited else ac.thrust_max_n}
        model = replace(model, identification=ident)
    elif v is not None:  # a foreign model: identified again, its power or thrust measured at --airspeed
        engines = [d for d in (model.aircraft_dir / model.name / "Engines", model.root / "engine") if d.is_dir()]
        ident = identify_cached(model.name, model.root, model.aircraft_dir, h, label=args.aircraft,
                                engine_dirs=engines, airspeed_m_s=v)
        model = replace(model, identification=ident, spec=replace(ident.spec(), name=model.name))
    out["aircraft_model"] = model.as_dict()
    return out


def table(res: dict) -> str:
    """The fits, and beside them the preset's value where there is one."""
    rows = aircraft_model_rows(res["aircraft_model"])
    preset = res.get("preset", {})
    for i, (k, v) in enumerate(rows):
        key = k.strip().removeprefix("identified ")
        if key in preset:
            rows[i] = (k, f"{v}; preset {preset[key]:.6g}")
    return format_table(rows, f"identified point-mass model of {res['aircraft']} at "
                              f"{res['aircraft_model'].get('identified_at_altitude_m', 0):.0f} m")


def register(sub):
    """Add the ``identify`` sub-command."""
    p = add_command(sub, "identify", "point-mass parameters identified from a JSBSim model",
                    "Trims and full-throttle runs of a JSBSim model at one altitude give the point-mass "
                    "parameters the trim and the optimiser use, with the quality of each fit.", run, table)
    p.add_argument("--aircraft", required=True, metavar="NAME", help=AIRCRAFT_HELP)
    p.add_argument("--altitude", type=float, default=2000.0, metavar="M", help="altitude of the trims, m")
    p.add_argument("--airspeed", type=float, default=None, metavar="M/S",
                   help="the orbit's airspeed, m/s (10-400): the power or thrust available is measured there "
                        "(a propeller's thrust power varies with speed); default: the mean over 1.2-1.8 x the stall speed")
    return p
