"""``flighttow equilibrium``: the quasi-stationary cable state for a towpoint orbit (+ stability)."""

from __future__ import annotations

from ..outputs import check_outputs, figure_path
from ..specs import check_orbit, check_range
from .common import (
    add_cable_options,
    add_command,
    add_numerics_options,
    cable_from_args,
    drogue_altitude_from_args,
    drogue_from_args,
    format_table,
)


def register(sub):
    """Add the ``equilibrium`` sub-command."""
    p = add_command(
        sub,
        "equilibrium",
        "quasi-stationary cable state for a towpoint orbit (paper Sec. IV.A)",
        "Solve the cable's steady state in the frame rotating with the aircraft by the inverse "
        "march from the drogue plus shooting on the drogue radius (Eqs. 33-36), check it in the "
        "dynamic model, and optionally linearise it (Appendix B) for eigenvalues and modes.",
        run,
        table,
    )
    p.add_argument("--radius", type=float, required=True, metavar="M", help="towpoint (aircraft) orbit radius r, m, in [1, 100000]")
    p.add_argument("--omega", type=float, required=True, metavar="RAD_S", help="orbit angular rate omega, rad/s, in [0.001, 10] (towpoint speed r omega at most 700 m/s)")
    add_cable_options(p)
    add_numerics_options(p, lumping_default="paper")
    p.add_argument("--stability", action="store_true", help="linearise and report eigenvalues (nondimensional time omega t)")
    p.add_argument("--full-spectrum", action="store_true", help="with --stability: dense eigen-solver over all 6n eigenvalues")
    p.add_argument("--modes", type=int, default=10, metavar="K", help="with --stability: number of least-damped modes reported")
    p.add_argument("--plot", metavar="FILE.png", help="write the cable shape (3-D and projections; with --stability the first six modes); .png is added when FILE has no figure suffix (.png, .pdf, .svg, .jpg)")
    p.add_argument("--rrd", metavar="FILE.rrd", help="write the cable shape to a rerun recording")


def run(args) -> dict:
    """Solve, optionally analyse stability, write the optional files; return the JSON dict."""
    from ..equilibrium import solve_equilibrium

    radius, omega = check_orbit(args.radius, args.omega)
    check_range("modes", args.modes, 1, 1000)
    cable = cable_from_args(args)
    drogue = drogue_from_args(args)
    plot = None if args.plot is None else figure_path("--plot", args.plot)
    check_outputs({"--plot": plot, "--rrd": args.rrd})
    eq = solve_equilibrium(cable, drogue, radius, omega, drogue_altitude_from_args(args), lumping=args.lumping)
    out = eq.as_dict()
    out.update(
        diameter_mm=cable.diameter_m * 1e3,
        length_m=cable.length_m,
        masses=cable.n_masses,
        material=cable.material.name,
        drogue_mass_kg=drogue.mass_kg,
        drogue_cda_m2=drogue.cda_m2,
    )
    st = None
    if args.stability:
        from ..stability import stability_of

        st = stability_of(eq, n_modes=max(args.modes, 6), eigs="full" if args.full_spectrum else "sparse")
        out.update(st.as_dict(n_modes=args.modes))
    if args.plot:
        from ..plots import plot_equilibrium

        out["plot"] = plot_equilibrium(eq, plot, stability=st)
    if args.rrd:
        from ..records.rerun_log import write_cable_rrd

        write_cable_rrd(eq, args.rrd)
        out["rrd"] = args.rrd
    return out


def table(out: dict) -> str:
    """Readable summary."""
    rows = [
        ("towpoint orbit radius r [m]", out["radius_m"]),
        ("orbit rate omega [rad/s]", out["omega_rad_s"]),
        ("towpoint speed [m/s]", out["airspeed_m_s"]),
        ("cable length / diameter", f"{out['length_m']:g} m / {out['diameter_mm']:g} mm {out['material']}, n = {out['masses']}"),
        ("drogue orbit radius [m]", out["drogue_radius_m"]),
        ("drogue speed [m/s]", out["drogue_speed_m_s"]),
        ("drogue altitude [m]", out["drogue_altitude_m"]),
        ("towpoint altitude [m]", out["towpoint_altitude_m"]),
        ("cable extension [m]", out["cable_extension_m"]),
        ("top tension [N]", out["top_tension_n"]),
        ("max tension [N]", out["max_tension_n"]),
        ("residual (relative)", f"{out['residual']:.2e}"),
        ("lumping", out["lumping"]),
    ]
    rows += [("wrote", f) for f in out.get("plot", [])]
    if out.get("rrd"):
        rows.append(("wrote", out["rrd"]))
    text = format_table(rows, "Cable equilibrium (rotating frame)")
    for w in out.get("warnings", []):
        text += f"\n  WARNING: {w}"
    if "modes" in out:
        lines = [
            "",
            f"Stability: {out['classification']}, max real eigenvalue {out['max_real_eigenvalue_nd']:.5f} (nondimensional, omega t)",
            "  least damped first; eigenvalue and frequency nondimensional (time omega t), then in rad/s and as a period",
            "  mode  eigenvalue (re, im)        damping  frequency  freq, rad/s   period, s  kind",
        ]
        for m in out["modes"]:
            re, im = m["eigenvalue_nd"]
            period = "-" if m["period_s"] is None else f"{m['period_s']:.4g}"
            lines.append(f"  {m['mode']:4d}  {re:+.5f} {im:+12.5f}i  {m['damping_ratio']:7.4f}  {m['frequency_nd']:9.4f}"
                         f"  {m['frequency_rad_s']:11.5g}  {period:>10}  {m['kind']}")
        if any(m["kind"] != "cable" for m in out["modes"]):
            lines.append(f"  axial zig-zag: modes near the lumped cable's axial limit 2 c / L_s = {out['axial_frequency_rad_s']:.5g} "
                         "rad/s, an artefact of the discretisation (nearly undamped, so high in this list)")
        text += "\n".join(lines)
    return text
