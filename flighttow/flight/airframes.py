"""Class-specific airframe data for the three JSBSim models, beside the point-mass presets.

The point-mass presets (``flighttow.specs.AIRCRAFT``) give mass, span, area, C_D0, e, the lift
slope and the power or thrust limit. A flyable six-degree-of-freedom model also needs what the
paper does not state: length, inertia, stall, stability and control derivatives, control
ranges, a tow point. They are chosen here, per class, each with its reason; the JSBSim XML is
generated from ``AIRCRAFT`` + ``AIRFRAMES`` by ``scripts/gen_aircraft.py`` and nothing is
typed twice.

Aerodynamic model written into the XML (coefficients on q S, q S b, q S c; body-axis moments
about the CG, which coincides with the aerodynamic reference point; rates made
nondimensional with b/(2V) and c/(2V)):

    C_L   = C_L(alpha)                           table: preset C_L_alpha (alpha - alpha_0) up to
                                                 ``cl_linear_end``, a rounded peak at
                                                 ``cl_stall`` and a post-stall drop
    C_D   = C_D0 + K C_L(alpha)^2 + dC_D,stall(alpha) + C_D,beta beta^2
    C_Y   = C_Y,beta beta + C_Y,dr dr
    C_l   = C_l,beta beta + C_l,p p^ + C_l,r r^ + C_l,da da + C_l,dr dr
    C_m   = C_m0 + C_m,alpha alpha + C_m,q q^ + C_m,alphadot alphadot^ + C_m,de de
    C_n   = C_n,beta beta + C_n,p p^ + C_n,r r^ + C_n,da da + C_n,dr dr

No lift from the elevator or pitch rate (the tail's lift is folded into C_L(alpha)), so the
trimmed C_L equals the preset's C_L(alpha) exactly. C_m0 = -C_m,alpha alpha_design puts the
elevator at zero at the design orbit's C_L.

Inertia from nondimensional radii of gyration (Roskam, *Airplane Design* Part V, class
values): I_xx = m (R_x b/2)^2, I_yy = m (R_y L/2)^2, I_zz = m (R_z e/2)^2 with
e = (b + L)/2 (b span, L length); products of inertia zero.

Powerplant (both kinds): JSBSim's turbine engine on a ``direct`` thruster at the CG along the
body x axis, zero idle thrust. Its military thrust T_mil is multiplied by a schedule:
propeller aircraft ``min(1, V_floor / V)`` with T_mil = P_max / V_floor, i.e. thrust power
F_t V = P_max for V >= V_floor at every altitude (the paper's thrust-power limit,
Sec. IV.B.4, available at the orbit by construction); the fighter ``1`` (thrust limit T_max
independent of speed and altitude, as in the point-mass model). See docs/flight.md for why
no propeller is modelled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Airframe:
    """What the JSBSim model needs beyond the point-mass preset (SI, radians, nondimensional).

    Tow point: body axes with x forward, y right, z down, metres from the CG.
    Control ranges: full normalised command (+-1) moves the surface by this many radians.
    """

    name: str
    length_m: float
    radii_of_gyration: tuple  # (R_x, R_y, R_z), Roskam Part V class values
    cl_linear_end: float  # C_L where the lift curve leaves the straight line
    cl_stall: float  # true (model) maximum lift coefficient
    cl_design: float  # C_L at which the elevator trims at zero deflection
    cy_beta: float
    cy_dr: float
    cd_beta: float
    cl_beta: float
    cl_p: float
    cl_r: float
    cl_da: float
    cl_dr: float
    static_margin: float  # C_m,alpha = -static_margin * C_L_alpha
    cm_q: float
    cm_alphadot: float
    cm_de: float
    cn_beta: float
    cn_p: float
    cn_r: float
    cn_da: float
    cn_dr: float
    elevator_max_rad: float
    aileron_max_rad: float
    rudder_max_rad: float
    towpoint_b_m: tuple  # (x fwd, y right, z down) from the CG
    v_floor_m_s: float  # below this the propeller aircraft's thrust stops growing (static thrust)
    notes: str = ""
    # --- issue 17: mass, lift-dependent lateral derivatives, actuators (defaults: none of them)
    ixz_ratio: float = 0.0  # I_xz / I_xx, I_xz = integral of x z dm in body axes (x fwd, z down)
    cl_beta_per_cl: float = 0.0  # dC_l,beta / dC_L (wing sweep's lift-dependent dihedral effect)
    cl_r_per_cl: float = 0.0  # dC_l,r / dC_L (wing: C_L / 4 for a straight wing)
    cn_p_per_cl: float = 0.0  # dC_n,p / dC_L (wing: -C_L / 8 for a straight wing)
    cn_r_per_cl2: float = 0.0  # dC_n,r / d(C_L^2) (wing induced drag)
    surface_tau_s: float = 0.0  # first-order lag of each surface actuator (0: none)
    surface_rate_rad_s: tuple = (0.0, 0.0, 0.0)  # rate limit of (elevator, aileron, rudder); 0: none
    throttle_tau_s: float = 0.0  # first-order lag of the throttle servo (0: none)
    throttle_rate_per_s: float = 0.0  # throttle servo rate limit, full range per second (0: none)
    spool_rate_pct_s: float = 30.0  # turbine N2 spool-up rate in run, % per second (JSBSim: 90 / (BPR + 3))
    # --- issue 17: propeller powerplant (powerplant_gen.py); engine_kind "turbine" keeps the thrust schedule
    engine_kind: str = "turbine"  # turbine | piston | turboprop
    engines_y_m: tuple = (0.0,)  # lateral position of each engine and propeller (right positive)
    prop_x_fwd_m: float = 0.0  # propeller disc ahead of the CG
    prop_diameter_m: float = 0.0
    prop_blades: int = 3
    prop_chord_over_radius: float = 0.12
    prop_rpm: float = 0.0  # governed propeller speed, rev/min
    prop_gear_ratio: float = 1.0  # engine rpm / propeller rpm
    prop_ixx_kg_m2: float = 0.0  # polar moment of one propeller
    prop_sense: int = 1  # JSBSim's sense: +1 clockwise seen from behind
    prop_beta_max_rad: float = 0.0  # coarsest blade angle at 0.75 R (finest: 10 deg)
    design_altitude_m: float = 0.0  # where the powerplant gives P_max (the default orbit)
    design_airspeed_m_s: float = 0.0
    critical_altitude_m: float = 0.0  # piston: turbocharger's rated altitude
    spool_tau_s: float = 1.0  # turboprop: N1 lag (JSBSim n1idle_max_delay), s
    power_calibration: float = 1.0  # engine rating / design shaft power (measured, powerplant_gen)
    throttle_law: tuple = ()  # ((throttle, thrust / full thrust), ...) measured at the design point; () = throttle^2

    def lateral_at(self, cl: float) -> dict:
        """The lift-dependent lateral derivatives at ``cl`` (the fields hold them at ``cl_design``)."""
        dcl = cl - self.cl_design
        return {
            "cl_beta": self.cl_beta + self.cl_beta_per_cl * dcl,
            "cl_r": self.cl_r + self.cl_r_per_cl * dcl,
            "cn_p": self.cn_p + self.cn_p_per_cl * dcl,
            "cn_r": self.cn_r + self.cn_r_per_cl2 * (cl * cl - self.cl_design**2),
        }

    def throttle_for(self, ratio: float) -> float:
        """Throttle giving ``ratio`` of the full thrust: the measured ``throttle_law`` (its rising part),
        else the generated turbine's thrust ~ throttle^2."""
        r = min(max(ratio, 0.0), 1.0)
        if not self.throttle_law:
            return math.sqrt(r)
        pts = self.throttle_law
        if r <= pts[0][1]:
            return pts[0][0]
        for (t0, x0), (t1, x1) in zip(pts, pts[1:]):
            if x1 >= r and x1 > x0:
                return t0 + (t1 - t0) * (r - x0) / (x1 - x0)
        return pts[-1][0]


D = math.pi / 180.0

AIRFRAMES: dict[str, Airframe] = {
    # P-3C: length 35.6 m (public data). Four-engine turboprop radii of gyration
    # R_x 0.25, R_y 0.34, R_z 0.45 (Roskam Part V, transport class). Derivatives of the
    # transport class (Roskam Part VI; Etkin & Reid Appendix B, Boeing 747 / C-130-like
    # magnitudes), static margin 15 %.
    "orion": Airframe(
        name="orion",
        length_m=35.6,
        radii_of_gyration=(0.34, 0.38, 0.50),
        cl_linear_end=1.25,
        cl_stall=1.40,
        cl_design=1.05,
        cy_beta=-0.60,
        cy_dr=0.15,
        cd_beta=0.20,
        cl_beta=-0.10,
        cl_p=-0.45,
        cl_r=0.28,
        cl_da=0.15,
        cl_dr=0.008,
        static_margin=0.15,
        cm_q=-20.0,
        cm_alphadot=-6.0,
        cm_de=-1.40,
        cn_beta=0.12,
        cn_p=-0.13,
        cn_r=-0.22,
        cn_da=-0.005,
        cn_dr=-0.09,
        elevator_max_rad=25 * D,
        aileron_max_rad=20 * D,
        rudder_max_rad=25 * D,
        towpoint_b_m=(-3.0, 0.0, 1.5),
        v_floor_m_s=40.0,
        notes="P-3C-like four-engine turboprop; tow point on the belly 3 m aft of the CG.",
        engine_kind="turboprop",
        engines_y_m=(-8.9, -4.4, 4.4, 8.9),
        prop_x_fwd_m=4.0,
        prop_diameter_m=4.11,
        prop_blades=6,
        prop_chord_over_radius=0.15,
        prop_rpm=1020.0,
        prop_gear_ratio=13.54,
        prop_ixx_kg_m2=350.0,
        prop_beta_max_rad=60 * D,
        design_altitude_m=1921.19,
        design_airspeed_m_s=106.379,
        spool_tau_s=0.2,
        # python scripts/powerplant_check.py (rigid body held at the design point, 15 s per point)
        throttle_law=((0.0, -0.0324), (0.1, 0.0364), (0.2, 0.1053), (0.3, 0.1927), (0.4, 0.2979), (0.5, 0.4031), (0.6, 0.5272), (0.7, 0.6428), (0.8, 0.7673), (0.9, 0.8836), (1.0, 1.0)),
        ixz_ratio=0.04,
        cl_r_per_cl=0.25,
        cn_p_per_cl=-0.125,
        cn_r_per_cl2=-0.02,
        surface_tau_s=0.08,
        surface_rate_rad_s=(30 * D, 40 * D, 40 * D),
        throttle_tau_s=0.1,
        throttle_rate_per_s=1.0,
    ),
    # Light single (Helio Courier / Cessna 180 class used by Nate Saint): length 8.5 m,
    # R_x 0.25, R_y 0.34, R_z 0.39 (Roskam Part V, single-engine propeller). Derivatives are
    # the Cessna 172 set of Roskam Part VI / JSBSim's c172x (C_l,p -0.47, C_m,q -12.4,
    # C_m,de -1.28, C_n,r -0.099 ...), static margin 15 %.
    "light": Airframe(
        name="light",
        length_m=8.5,
        radii_of_gyration=(0.28, 0.36, 0.42),
        cl_linear_end=1.30,
        cl_stall=1.50,
        cl_design=1.05,
        cy_beta=-0.39,
        cy_dr=0.19,
        cd_beta=0.17,
        cl_beta=-0.09,
        cl_p=-0.47,
        cl_r=0.28,
        cl_da=0.18,
        cl_dr=0.015,
        static_margin=0.15,
        cm_q=-12.4,
        cm_alphadot=-5.2,
        cm_de=-1.28,
        cn_beta=0.07,
        cn_p=-0.13,
        cn_r=-0.12,
        cn_da=-0.005,
        cn_dr=-0.065,
        elevator_max_rad=25 * D,
        aileron_max_rad=20 * D,
        rudder_max_rad=20 * D,
        towpoint_b_m=(-0.5, 0.0, 0.5),
        v_floor_m_s=20.0,
        notes="Light single; tow point under the fuselage 0.5 m aft of the CG.",
        engine_kind="piston",
        prop_x_fwd_m=1.8,
        prop_diameter_m=2.4,
        prop_blades=3,
        prop_chord_over_radius=0.12,
        prop_rpm=2000.0,
        prop_gear_ratio=1.35,
        prop_ixx_kg_m2=8.0,
        prop_beta_max_rad=45 * D,
        design_altitude_m=2868.65,
        design_airspeed_m_s=53.322,
        critical_altitude_m=4500.0,
        power_calibration=1.193,
        # python scripts/powerplant_check.py (rigid body held at the design point, 15 s per point)
        throttle_law=((0.0, -0.5679), (0.1, -0.5515), (0.2, -0.5259), (0.3, -0.4008), (0.4, -0.2012), (0.5, 0.0281), (0.6, 0.2994), (0.7, 0.6062), (0.8, 0.9336), (0.9, 0.9933), (1.0, 1.0)),
        ixz_ratio=0.015,
        cl_r_per_cl=0.25,
        cn_p_per_cl=-0.125,
        cn_r_per_cl2=-0.02,
        surface_tau_s=0.1,
        surface_rate_rad_s=(30 * D, 30 * D, 30 * D),
        throttle_tau_s=0.1,
        throttle_rate_per_s=1.0,
    ),
    # F/A-18A-like (span 11.43 m and area 37.2 m^2 are the F/A-18A's): length 17.1 m,
    # R_x 0.27, R_y 0.38, R_z 0.47 (Roskam Part V, fighter class). Derivatives of the
    # fighter class (Nguyen et al., NASA TP-1538 magnitudes at low Mach), a stable 8 %
    # static margin so that no stability augmentation beyond the autopilot is needed.
    "fighter": Airframe(
        name="fighter",
        length_m=17.1,
        radii_of_gyration=(0.27, 0.38, 0.47),
        cl_linear_end=1.20,
        cl_stall=1.35,
        cl_design=1.05,
        cy_beta=-0.70,
        cy_dr=0.12,
        cd_beta=0.25,
        cl_beta=-0.092,
        cl_p=-0.30,
        cl_r=0.24,
        cl_da=0.10,
        cl_dr=0.01,
        static_margin=0.08,
        cm_q=-5.0,
        cm_alphadot=-2.0,
        cm_de=-0.70,
        cn_beta=0.12,
        cn_p=-0.085,
        cn_r=-0.265,
        cn_da=-0.005,
        cn_dr=-0.07,
        elevator_max_rad=25 * D,
        aileron_max_rad=25 * D,
        rudder_max_rad=30 * D,
        towpoint_b_m=(-2.0, 0.0, 1.0),
        v_floor_m_s=40.0,
        notes="Fighter; tow point on the centreline pylon station 2 m aft of the CG.",
        ixz_ratio=0.08,
        cl_beta_per_cl=-0.04,
        cl_r_per_cl=0.20,
        cn_p_per_cl=-0.08,
        cn_r_per_cl2=-0.015,
        surface_tau_s=1 / 20.2,
        surface_rate_rad_s=(60 * D, 80 * D, 120 * D),
        throttle_tau_s=0.1,
        throttle_rate_per_s=1.0,
        spool_rate_pct_s=12.0,
    ),
}


_REGISTERED: dict = {}
"""Airframes of foreign JSBSim models being flown: name -> (Airframe, JSBSim root, aircraft folder)."""


def register_airframe(fr: Airframe, root, aircraft_dir) -> None:
    """Make ``airframe(fr.name)`` and the JSBSim bridge find a foreign model's identified airframe and files."""
    _REGISTERED[fr.name] = (fr, root, aircraft_dir)


def model_place(name: str):
    """(JSBSim root, aircraft folder) of a registered foreign model, or None for the built-ins."""
    entry = _REGISTERED.get(name)
    return None if entry is None else (entry[1], entry[2])


def airframe(name: str) -> Airframe:
    """Look up the airframe data of a preset (or a registered foreign model); ValueError lists the choices."""
    if name in _REGISTERED:
        return _REGISTERED[name][0]
    key = str(name).strip().lower()
    if key not in AIRFRAMES:
        raise ValueError(f"aircraft = {name!r} is unknown: choose one of {', '.join(AIRFRAMES)}")
    return AIRFRAMES[key]


def ixz_kg_m2(mass_kg: float, span_m: float, fr: Airframe) -> float:
    """I_xz (kg m^2): the integral of x z dm in body axes (x fwd, z down), ``ixz_ratio`` I_xx."""
    return fr.ixz_ratio * inertia_kg_m2(mass_kg, span_m, fr)[0]


def inertia_kg_m2(mass_kg: float, span_m: float, fr: Airframe) -> tuple:
    """(I_xx, I_yy, I_zz) in kg m^2 from the radii of gyration (see the module docstring)."""
    rx, ry, rz = fr.radii_of_gyration
    ixx = mass_kg * (rx * span_m / 2.0) ** 2
    iyy = mass_kg * (ry * fr.length_m / 2.0) ** 2
    izz = mass_kg * (rz * (span_m + fr.length_m) / 4.0) ** 2
    return ixx, iyy, izz


def lift_table(cl_alpha: float, alpha0_rad: float, fr: Airframe):
    """Breakpoints (alpha_rad list, C_L list) of the model's lift curve with its stall.

    Linear (the preset's slope) from -10 deg to C_L = ``cl_linear_end``; then a parabolic
    cap reaching ``cl_stall`` with zero slope; then a drop to 0.75 ``cl_stall`` 6 deg later
    and a flat post-stall plateau to 40 deg (mirrored for negative stall at -1.0).
    """
    a_lin = alpha0_rad + fr.cl_linear_end / cl_alpha
    # parabola C_L = cl_stall - c (alpha - a_pk)^2 matching value and slope at a_lin
    da = 2.0 * (fr.cl_stall - fr.cl_linear_end) / cl_alpha
    a_pk = a_lin + da
    c = cl_alpha / (2.0 * da)
    alphas, cls = [], []
    a_neg = alpha0_rad - 1.0 / cl_alpha
    alphas += [-40 * D, a_neg - 6 * D, a_neg]
    cls += [-0.6, -0.75, -1.0]
    for a in (a_neg + 0.5 * (a_lin - a_neg), a_lin):
        alphas.append(a)
        cls.append(cl_alpha * (a - alpha0_rad))
    for f in (0.25, 0.5, 0.75, 1.0):
        a = a_lin + f * da
        alphas.append(a)
        cls.append(fr.cl_stall - c * (a - a_pk) ** 2)
    alphas += [a_pk + 6 * D, 40 * D]
    cls += [0.75 * fr.cl_stall, 0.75 * fr.cl_stall]
    return alphas, cls


def stall_drag_table(cl_alpha: float, alpha0_rad: float, fr: Airframe):
    """Breakpoints of the extra post-stall drag dC_D(alpha): zero up to the stall, 0.3 by 40 deg."""
    a_lin = alpha0_rad + fr.cl_linear_end / cl_alpha
    a_pk = a_lin + 2.0 * (fr.cl_stall - fr.cl_linear_end) / cl_alpha
    a_neg = alpha0_rad - 1.0 / cl_alpha
    return [-40 * D, a_neg - 6 * D, a_neg, a_pk, a_pk + 6 * D, 40 * D], [0.3, 0.1, 0.0, 0.0, 0.1, 0.3]


def roll_damping_table(cl_alpha: float, alpha0_rad: float, fr: Airframe):
    """Breakpoints of C_l,p(alpha) / C_l,p: the local lift slope dC_L/dalpha of ``lift_table`` over C_L_alpha.

    Strip theory (DATCOM Sec. 7.1.2.2; Etkin & Reid Sec. 5.x): the roll damping of a wing is
    proportional to its sections' lift-curve slope. 1 on the linear part, falling linearly
    to 0 at the stall peak (the parabolic cap's slope), -0.2 past it (the lift drop: a wing
    that autorotates), back to 0.2 on the flat post-stall plateau; mirrored at negative stall.
    """
    a_lin = alpha0_rad + fr.cl_linear_end / cl_alpha
    a_pk = a_lin + 2.0 * (fr.cl_stall - fr.cl_linear_end) / cl_alpha
    a_neg = alpha0_rad - 1.0 / cl_alpha
    alphas = [-40 * D, a_neg - 6 * D, a_neg - 3 * D, a_neg, a_lin, a_pk, a_pk + 3 * D, a_pk + 6 * D, 40 * D]
    return alphas, [0.2, 0.2, -0.2, 1.0, 1.0, 0.0, -0.2, 0.2, 0.2]
