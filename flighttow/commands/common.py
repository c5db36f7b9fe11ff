"""Options and helpers shared by the sub-commands: cable/drogue options, output formatting."""

from __future__ import annotations

import argparse
import math

from ..specs import CableSpec, DrogueSpec, check_cable_options, check_range, material


class _Formatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Shows defaults, except where the help already says it or there is none to show."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "(default" in text or action.default is None or action.default is False or action.default is argparse.SUPPRESS:
            return text
        return super()._get_help_string(action)


def add_command(sub, name: str, help_text: str, description: str, run, table):
    """Add a sub-command parser with ``--json`` and the run/table callables set."""
    p = sub.add_parser(name, help=help_text, description=description, formatter_class=_Formatter)
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units) instead of a table")
    p.set_defaults(func=run, table=table)
    return p


def add_cable_options(p, *, diameter_default: float | None = 1.0):
    """The common cable and drogue options (defaults: the paper's baseline)."""
    g = p.add_argument_group("cable and drogue (defaults: the paper's baseline)")
    g.add_argument("--length", type=float, default=3000.0, metavar="M", help="unstrained cable length, m, in [1, 100000]")
    g.add_argument(
        "--diameter-mm", type=float, default=diameter_default, metavar="D",
        help="cable diameter, mm, in [0.01, 100]" + (" (default: chosen by the command)" if diameter_default is None else ""),
    )
    g.add_argument("--masses", type=int, default=200, metavar="N", help="number of lumped masses n, in [2, 5000], with segments length/n of at least 0.5 m")
    g.add_argument(
        "--material", default="spectra", metavar="NAME",
        help="cable material from the paper's Table 1: steel, aluminium, nylon, spectra, plasma",
    )
    g.add_argument("--drogue-mass", type=float, default=10.0, metavar="KG", help="drogue mass, kg, in [0, 100000] (time simulations: at least 0.1 kg per m^2 of drag area)")
    g.add_argument("--drogue-cda", type=float, default=2.0, metavar="M2", help="drogue drag area C_D A_d, m^2, in [0, 1000]")
    g.add_argument("--drogue-altitude", type=float, default=0.0, metavar="M", help="drogue altitude above sea level, m, in [-500, 20000]")
    return g


def cable_from_args(args, diameter_mm: float | None = None) -> CableSpec:
    """CableSpec from the common options (``diameter_mm`` overrides ``--diameter-mm``)."""
    d_mm = args.diameter_mm if diameter_mm is None else diameter_mm
    length, d_mm, n = check_cable_options(args.length, d_mm, args.masses)
    return CableSpec(length_m=length, diameter_m=d_mm * 1e-3, n_masses=n, material=material(args.material))


def drogue_from_args(args) -> DrogueSpec:
    """DrogueSpec from the common options."""
    return DrogueSpec(
        mass_kg=check_range("drogue-mass", args.drogue_mass, 0, 1e5, unit="kg"),
        cda_m2=check_range("drogue-cda", args.drogue_cda, 0, 1e3, unit="m^2"),
    )


def drogue_altitude_from_args(args) -> float:
    """Validated ``--drogue-altitude`` (m)."""
    return check_range("drogue-altitude", args.drogue_altitude, -500, 20000, unit="m")


def format_table(rows, title: str = "") -> str:
    """Two-column table of (label, value) rows; floats get 6 significant digits, a value that was
    not computed (None, NaN) or is not finite reads "n/a"."""
    def fmt(v):
        if v is None:
            return "n/a"
        if isinstance(v, float):
            return f"{v:.6g}" if math.isfinite(v) else "n/a"
        return str(v)

    rows = [(str(k), fmt(v)) for k, v in rows]
    w = max((len(k) for k, _ in rows), default=0)
    lines = [title] if title else []
    lines += [f"  {k:<{w}}  {v}" for k, v in rows]
    return "\n".join(lines)


def add_numerics_options(p, *, lumping_default: str | None, integrator_default: str | None = None,
                         auto_note: str = ""):
    """``--lumping`` (and, with ``integrator_default``, ``--integrator``): the cable's numerics
    (``flighttow.cable.numerics``). A default of ``"auto"`` leaves the choice to the command
    (None in ``args``; ``auto_note`` says what it picks)."""
    g = p.add_argument_group("cable numerics")
    auto = lumping_default == "auto"
    g.add_argument("--lumping", choices=("paper", "centred"), default=None if auto else lumping_default,
                   help="mass and drag lumping: the paper's (full segment masses, drag of the segment below) or "
                        "centred (half segments at the ends, each segment's drag shared by its two nodes)"
                        + (f" (default: {auto_note})" if auto else ""))
    if integrator_default is not None:
        g.add_argument("--integrator", choices=("explicit", "implicit"), default=None if auto else integrator_default,
                       help="cable time integrator: explicit substeps at the axial wave limit (the reference) or "
                            "one linearly implicit ROS2 step per caller step" + (f" (default: {auto_note})" if auto else ""))
    return g


def add_aircraft_source_options(g):
    """``--towpoint-b-m`` and ``--identify-altitude``, beside ``--aircraft`` (any aircraft, issue 15)."""
    g.add_argument("--towpoint-b-m", type=float, nargs=3, default=None, metavar=("X", "Y", "Z"),
                   help="tow point from the CG, body axes (x fwd, y right, z down), m, of a JSBSim model flighttow "
                        "did not write (default: its CG; a preset's tow point is fixed in its model)")
    g.add_argument("--identify-altitude", type=float, default=None, metavar="M",
                   help="altitude at which a JSBSim model's point-mass parameters are identified, m "
                        "(default: the orbit's towpoint altitude)")
    return g


AIRCRAFT_HELP = ("orion, light, fighter (presets), jsbsim:NAME (a model of JSBSim's own library, e.g. jsbsim:c172p), "
                 "a JSBSim aircraft folder NAME/ with NAME.xml, or a .toml description")


def aircraft_model_from_args(args, altitude_m: float):
    """The resolved ``--aircraft`` (``flighttow.flight.aircraft_source.AircraftModel``).

    A JSBSim model flighttow did not write is identified at ``--identify-altitude`` or, unset,
    at ``altitude_m`` rounded to 50 m (the cache then serves nearby orbits).
    """
    from ..flight.aircraft_source import resolve_aircraft

    h = getattr(args, "identify_altitude", None)
    h = round(float(altitude_m) / 50.0) * 50.0 if h is None else check_range("identify-altitude", h, 0, 20000, unit="m")
    tow = getattr(args, "towpoint_b_m", None)
    if tow is not None:
        tow = [check_range("towpoint-b-m", c, -100, 100, unit="m") for c in tow]
    return resolve_aircraft(args.aircraft, h, tow)


def aircraft_model_rows(model: dict | None) -> list:
    """Table rows saying where the aircraft's point-mass numbers came from, with each fit's quality."""
    if not model:
        return []
    rows = [("aircraft source", f"{model['source']} (parameters: {model['parameters_from']})")]
    for k, v in model.get("identified", {}).items():
        rows.append((f"  identified {k}", f"{v['value']:.6g} {v.get('unit', '')}  (rms residual {v['fit_residual']:.2g}; "
                                          f"{v['fitted_over']})"))
    return rows
