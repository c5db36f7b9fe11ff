"""Configuration: frozen dataclasses with validation, and the presets of the paper.

Every spec validates itself on construction and raises ``ValueError`` with a message that
names the field, the value and the valid range (the CLI turns that into exit status 2).

Presets
-------
* Materials: Table 1 of Williams & Trivailo (density, Young's modulus, ultimate strength).
* Cable baseline (Sec. V.B): L = 3000 m, d = 1 mm, n = 200 lumped masses, Spectra.
* Drogue baseline: m_d = 10 kg, C_D A_d = 2.0 m^2.
* Aircraft (Sec. V): Orion-like, light, fighter; e = 0.9, C_Lmax = 1.1, phi_max = 70 deg,
  n_max = 4. The drag and lift-curve values the paper leaves unstated are chosen in
  ``AIRCRAFT`` below, each with its reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from .units import DEG, HP

# --------------------------------------------------------------------------------------------
# validation


def shown(value) -> str:
    """A value as the user would have typed it: plain numbers (never ``np.float64(...)``)."""
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return repr(value)
    if isinstance(value, numbers.Integral):
        return str(int(value))
    return repr(float(value))


def check_range(name: str, value, lo=None, hi=None, *, lo_open=False, hi_open=False, unit=""):
    """Return ``float(value)`` or raise ValueError naming ``name``, the value and the range.

    ``lo``/``hi`` are bounds (None for unbounded); ``lo_open``/``hi_open`` exclude them.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is not a number") from None
    u = f" {unit}" if unit else ""
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    rng = f"{'(' if lo_open or lo is None else '['}{lo_s}, {hi_s}{')' if hi_open or hi is None else ']'}{u}"
    bad = not math.isfinite(v)
    if lo is not None and (v < lo or (lo_open and v == lo)):
        bad = True
    if hi is not None and (v > hi or (hi_open and v == hi)):
        bad = True
    if bad:
        raise ValueError(f"{name} = {shown(value)}{u} is out of range: valid range is {rng}")
    return v


WIND_RANGES = (
    ("wind-speed", 0.0, 60.0, False, "m/s"),
    ("wind-from-deg", 0.0, 360.0, False, "deg"),
    ("wind-shear-exponent", 0.0, 1.0, False, ""),
    ("wind-ref-altitude", 0.0, 20000.0, True, "m"),
)
"""The wind options' valid ranges: (name, low, high, low open, unit)."""


def check_wind(speed_m_s=None, from_deg=None, shear_exponent=None, ref_altitude_m=None) -> tuple:
    """The wind options checked against ``WIND_RANGES`` (floats; None stays None, "not given")."""
    return tuple(None if v is None else check_range(name, v, lo, hi, lo_open=lo_open, unit=unit)
                 for v, (name, lo, hi, lo_open, unit) in zip((speed_m_s, from_deg, shear_exponent, ref_altitude_m), WIND_RANGES))


def check_int(name: str, value, lo: int, hi: int | None = None) -> int:
    """Return ``int(value)`` or raise ValueError naming ``name`` and the valid range."""
    if isinstance(value, bool) or not float(value).is_integer():
        raise ValueError(f"{name} = {shown(value)} must be an integer >= {lo}")
    v = int(value)
    if v < lo or (hi is not None and v > hi):
        raise ValueError(f"{name} = {shown(value)} is out of range: valid range is [{lo}, {hi if hi else 'inf'}]")
    return v


# --------------------------------------------------------------------------------------------
# cable and drogue


@dataclass(frozen=True)
class Material:
    """Cable material (paper Table 1): density kg/m^3, Young's modulus Pa, ultimate strength Pa."""

    name: str
    density_kg_m3: float
    youngs_modulus_pa: float
    strength_pa: float

    def __post_init__(self):
        check_range("material density", self.density_kg_m3, 0, None, lo_open=True, unit="kg/m^3")
        check_range("material Young's modulus", self.youngs_modulus_pa, 0, None, lo_open=True, unit="Pa")
        check_range("material strength", self.strength_pa, 0, None, lo_open=True, unit="Pa")

    @property
    def wave_speed_m_s(self) -> float:
        """Axial (longitudinal) wave speed sqrt(E / rho), m/s."""
        return math.sqrt(self.youngs_modulus_pa / self.density_kg_m3)


MATERIALS: dict[str, Material] = {
    # Table 1 of the paper: density kg/m^3, E GPa, ultimate tensile strength MPa.
    "steel": Material("steel", 7850.0, 200e9, 570e6),
    "aluminium": Material("aluminium", 2750.0, 70e9, 200e6),
    "nylon": Material("nylon", 1040.0, 1e9, 30e6),
    "spectra": Material("spectra", 970.0, 120e9, 3200e6),
    "plasma": Material("plasma", 840.0, 37.4e9, 450e6),
}


def material(name: str) -> Material:
    """Look up a Table 1 material by name (case-insensitive); ValueError lists the choices."""
    key = str(name).strip().lower()
    if key == "aluminum":
        key = "aluminium"
    if key not in MATERIALS:
        raise ValueError(f"material = {name!r} is unknown: choose one of {', '.join(MATERIALS)}")
    return MATERIALS[key]


@dataclass(frozen=True)
class CableSpec:
    """A uniform cable discretised into ``n_masses`` lumped masses (paper Sec. III).

    Segment j (j = 1..n) joins mass j to mass j+1; segment n joins mass n to the towpoint.
    Each mass carries the mass of one unstrained segment, rho_c A L_s ("mass of the jth cable
    element", paper nomenclature); the drogue's mass is added to mass 1.
    """

    length_m: float = 3000.0
    diameter_m: float = 1.0e-3
    n_masses: int = 200
    material: Material = field(default_factory=lambda: MATERIALS["spectra"])

    def __post_init__(self):
        check_range("length", self.length_m, 0, 1e6, lo_open=True, unit="m")
        check_range("diameter", self.diameter_m, 0, 0.1, lo_open=True, unit="m")
        object.__setattr__(self, "n_masses", check_int("masses", self.n_masses, 2, 100000))
        if not isinstance(self.material, Material):
            raise ValueError(f"material = {self.material!r} must be a Material")

    @property
    def area_m2(self) -> float:
        """Cross-section area pi d^2 / 4, m^2."""
        return math.pi * self.diameter_m**2 / 4.0

    @property
    def ea_n(self) -> float:
        """Axial stiffness E A, N."""
        return self.material.youngs_modulus_pa * self.area_m2

    @property
    def mass_per_length_kg_m(self) -> float:
        """Linear density rho_c A, kg/m."""
        return self.material.density_kg_m3 * self.area_m2

    @property
    def segment_length_m(self) -> float:
        """Unstrained segment length L_s = L_t / n, m."""
        return self.length_m / self.n_masses

    @property
    def breaking_tension_n(self) -> float:
        """sigma_ut A, N."""
        return self.material.strength_pa * self.area_m2

    def max_stable_step_s(self) -> float:
        """Explicit step limit 2 / omega_max with omega_max = 2 c / L_s (highest axial frequency)."""
        return self.segment_length_m / self.material.wave_speed_m_s


@dataclass(frozen=True)
class DrogueSpec:
    """Towed body at the cable tip: mass kg and spherical-drag area C_D A_d, m^2."""

    mass_kg: float = 10.0
    cda_m2: float = 2.0

    def __post_init__(self):
        check_range("drogue mass", self.mass_kg, 0, 1e5, unit="kg")
        check_range("drogue CdA", self.cda_m2, 0, 1e3, unit="m^2")


CABLE_RANGES = {"length": (1.0, 1.0e5, "m"), "diameter-mm": (0.01, 100.0, "mm"), "masses": (2, 5000)}
"""The cable options' valid ranges as the user types them (length m, diameter mm, mass count)."""

MIN_SEGMENT_M = 0.5
"""Shortest unstrained segment length/masses a command accepts, m (the explicit integrator's
step falls with it: 0.5 m of Spectra is a 42 microsecond substep)."""

MIN_DROGUE_MASS_PER_CDA = 0.1
"""Least drogue mass per m^2 of drag area for the time-domain cable, kg/m^2: a lighter drogue's
drag time constant m / (rho C_D A V) falls below the integrator's substep and it diverges."""


def check_cable_options(length_m, diameter_mm, masses) -> tuple[float, float | None, int]:
    """The cable options checked against ``CABLE_RANGES`` and ``MIN_SEGMENT_M`` (diameter None:
    chosen by the command)."""
    lo, hi, unit = CABLE_RANGES["length"]
    length = check_range("length", length_m, lo, hi, unit=unit)
    d = None
    if diameter_mm is not None:
        lo, hi, unit = CABLE_RANGES["diameter-mm"]
        d = check_range("diameter-mm", diameter_mm, lo, hi, unit=unit)
    lo, hi = CABLE_RANGES["masses"]
    n = check_int("masses", masses, lo, hi)
    if length / n < MIN_SEGMENT_M:
        raise ValueError(f"masses = {n} is too many for length = {shown(length_m)} m: segments would be "
                         f"{length / n:.3g} m, at least {MIN_SEGMENT_M} m (at most {int(length // MIN_SEGMENT_M)} masses)")
    return length, d, n


def check_drogue_for_time_domain(mass_kg: float, cda_m2: float) -> None:
    """Refuse a drogue too light for its drag area in a time simulation (``MIN_DROGUE_MASS_PER_CDA``)."""
    if cda_m2 > 0 and mass_kg < MIN_DROGUE_MASS_PER_CDA * cda_m2:
        raise ValueError(f"drogue-mass = {shown(mass_kg)} kg is too light for drogue-cda = {shown(cda_m2)} m^2 in a time "
                         f"simulation: at least {MIN_DROGUE_MASS_PER_CDA * cda_m2:g} kg ({MIN_DROGUE_MASS_PER_CDA} kg per m^2 "
                         "of drag area; 0 kg with 0 m^2 is the bare cable)")


ORBIT_RANGES = {"radius": (1.0, 1.0e5, "m"), "omega": (1.0e-3, 10.0, "rad/s")}
"""A towpoint orbit's valid ranges: radius m, angular rate rad/s (a period of at most 105 min)."""

MAX_ORBIT_SPEED_M_S = 700.0
"""Fastest towpoint speed r omega accepted, m/s (Mach 2 at sea level; the crossflow
coefficients of Eqs. 18-21 are not meant beyond)."""


def check_orbit(radius_m, omega_rad_s) -> tuple[float, float]:
    """``--radius``/``--omega`` checked against ``ORBIT_RANGES`` and ``MAX_ORBIT_SPEED_M_S``."""
    lo, hi, unit = ORBIT_RANGES["radius"]
    r = check_range("radius", radius_m, lo, hi, unit=unit)
    lo, hi, unit = ORBIT_RANGES["omega"]
    w = check_range("omega", omega_rad_s, lo, hi, unit=unit)
    if r * w > MAX_ORBIT_SPEED_M_S:
        raise ValueError(f"radius x omega = {shown(radius_m)} m x {shown(omega_rad_s)} rad/s = {r * w:.4g} m/s: the towpoint "
                         f"speed must be at most {MAX_ORBIT_SPEED_M_S:g} m/s")
    return r, w


# --------------------------------------------------------------------------------------------
# aircraft


@dataclass(frozen=True)
class AircraftSpec:
    """Point-mass aircraft of the paper's Sec. IV.B with its operating limits.

    Drag polar and lift curve (Eq. 46, read as in ../shared/paper/NOTES.md):
        C_D = C_D0 + K C_L^2,  K = 4 / (3 pi e AR)
        C_L = C_L_alpha (alpha - alpha_0),
        C_L_alpha = C_l_alpha / (C_l_alpha / (pi AR) + sqrt(1 + (C_l_alpha / (pi AR))^2))
    Exactly one of ``power_max_w`` (thrust power F_t V, Sec. IV.B.4) or ``thrust_max_n``.
    ``cl_alpha_per_rad`` and ``k_value`` (optional) give the lift slope and K directly, as
    identified from a JSBSim model (flighttow.flight.identify), instead of from e and C_l_alpha.
    """

    name: str
    mass_kg: float
    span_m: float
    area_m2: float
    cd0: float
    power_max_w: float | None = None
    thrust_max_n: float | None = None
    oswald_e: float = 0.9
    cl_alpha_2d: float = 2.0 * math.pi
    alpha0_rad: float = 0.0
    cl_max: float = 1.1
    bank_max_rad: float = 70.0 * DEG
    load_factor_max: float = 4.0
    notes: str = ""
    cl_alpha_per_rad: float | None = None
    k_value: float | None = None

    def __post_init__(self):
        check_range("aircraft mass", self.mass_kg, 0, None, lo_open=True, unit="kg")
        check_range("wing span", self.span_m, 0, None, lo_open=True, unit="m")
        check_range("wing area", self.area_m2, 0, None, lo_open=True, unit="m^2")
        check_range("cd0", self.cd0, 0, 1, lo_open=True)
        check_range("oswald_e", self.oswald_e, 0, 1, lo_open=True)
        check_range("cl-max", self.cl_max, 0, 5, lo_open=True)
        check_range("bank-max-deg", self.bank_max_rad / DEG, 0, 90, lo_open=True, hi_open=True, unit="deg")
        check_range("load-factor-max", self.load_factor_max, 1, 20, lo_open=True)
        if self.cl_alpha_per_rad is not None:
            check_range("lift slope", self.cl_alpha_per_rad, 0, 20, lo_open=True, unit="/rad")
        if self.k_value is not None:
            check_range("induced-drag factor K", self.k_value, 0, 2, lo_open=True)
        if (self.power_max_w is None) == (self.thrust_max_n is None):
            raise ValueError("aircraft needs exactly one of power_max_w or thrust_max_n")
        if self.power_max_w is not None:
            check_range("power-max", self.power_max_w, 0, None, lo_open=True, unit="W")
        if self.thrust_max_n is not None:
            check_range("thrust-max", self.thrust_max_n, 0, None, lo_open=True, unit="N")

    @property
    def aspect_ratio(self) -> float:
        """b^2 / S."""
        return self.span_m**2 / self.area_m2

    @property
    def k_induced(self) -> float:
        """Induced-drag factor K = 4 / (3 pi e AR) (Eq. 46 as printed; see NOTES), or ``k_value``."""
        if self.k_value is not None:
            return self.k_value
        return 4.0 / (3.0 * math.pi * self.oswald_e * self.aspect_ratio)

    @property
    def cl_alpha(self) -> float:
        """Finite-wing lift slope per rad (Helmbold form of Eq. 46), or ``cl_alpha_per_rad``."""
        if self.cl_alpha_per_rad is not None:
            return self.cl_alpha_per_rad
        x = self.cl_alpha_2d / (math.pi * self.aspect_ratio)
        return self.cl_alpha_2d / (x + math.sqrt(1.0 + x * x))

    @property
    def mean_chord_m(self) -> float:
        """S / b."""
        return self.area_m2 / self.span_m

    def lift_coefficient(self, alpha_rad):
        """C_L at angle of attack alpha (rad), linear lift curve (no stall in the point-mass model)."""
        return self.cl_alpha * (alpha_rad - self.alpha0_rad)

    def drag_coefficient(self, cl):
        """C_D from the parabolic polar."""
        return self.cd0 + self.k_induced * cl * cl

    @property
    def power_limited(self) -> bool:
        """True for propeller aircraft (power limit), False for the thrust-limited jet."""
        return self.power_max_w is not None

    def with_limits(self, *, bank_max_deg=None, cl_max=None, load_factor_max=None, margin=0.0) -> "AircraftSpec":
        """A copy with changed limits.

        Changing C_Lmax adds Delta C_D0 = 0.1 Delta C_Lmax (paper Sec. V.B). ``margin`` (0..0.5)
        shrinks every limit by that fraction: bank, C_Lmax, load factor, power or thrust (the
        drag increment follows the user's C_Lmax only, not the margin).
        """
        margin = check_range("limit-margin", margin, 0.0, 0.5)
        spec = self
        if cl_max is not None:
            # C_D0 falls by 0.1 per unit of C_Lmax removed and must stay positive
            lo = max(0.1, round(self.cl_max - 10.0 * self.cd0, 6))
            cl_max = check_range("cl-max", cl_max, lo, 5, lo_open=True)
            spec = replace(spec, cl_max=cl_max, cd0=spec.cd0 + 0.1 * (cl_max - self.cl_max))
        if bank_max_deg is not None:
            check_range("bank-max-deg", bank_max_deg, 5, 89, unit="deg")
            spec = replace(spec, bank_max_rad=float(bank_max_deg) * DEG)
        if load_factor_max is not None:
            check_range("load-factor-max", load_factor_max, 1.1, 20)
            spec = replace(spec, load_factor_max=float(load_factor_max))
        if margin > 0:
            f = 1.0 - margin
            spec = replace(
                spec,
                bank_max_rad=spec.bank_max_rad * f,
                cl_max=spec.cl_max * f,
                load_factor_max=1.0 + (spec.load_factor_max - 1.0) * f,
                power_max_w=None if spec.power_max_w is None else spec.power_max_w * f,
                thrust_max_n=None if spec.thrust_max_n is None else spec.thrust_max_n * f,
            )
        return spec


# Drag values: Eq. 46 estimates C_D0 = (S_wet / S) C_fe. C_fe is an equivalent skin-friction
# coefficient (Raymer, Aircraft Design, Table 12.3: light single 0.0055, turboprop/transport
# 0.0030-0.0035, fighter 0.0035) and S_wet / S is about 4-6 for these classes. The Orion and the
# fighter optima sit on the bank and C_L limits, so their C_D0 only has to leave thrust/power
# unsaturated (they enter only through the thrust's share F_t sin(alpha) of the normal force,
# ~1 % of the lift) and are class estimates, not fitted; the light aircraft's optimum is
# power-limited, so its C_D0 decides its orbit and is the one value fitted (to the light
# baseline row of Table 2; see its notes and docs/design.md).
AIRCRAFT: dict[str, AircraftSpec] = {
    "orion": AircraftSpec(
        name="orion",
        mass_kg=30000.0,
        span_m=30.37,
        area_m2=120.77,
        power_max_w=19640.0 * HP,
        cd0=0.0200,
        notes="P-3C-like (paper Sec. V). C_D0 0.020 = S_wet/S 5.7 x C_fe 0.0035 (turboprop class).",
    ),
    "light": AircraftSpec(
        name="light",
        mass_kg=1800.0,
        span_m=9.0,
        area_m2=20.0,
        power_max_w=300.0 * HP,
        cd0=0.0150,
        notes=(
            "Light single (paper Sec. V). The paper states m = 2000 kg, but its Table 2 optima are "
            "consistent only with about 1800 kg (C_L at the optimum would exceed C_Lmax by ~12 % at "
            "2000 kg, at every altitude; ../shared/paper/NOTES.md), so 1800 kg is used to reproduce "
            "the tables. C_D0 0.015 is CALIBRATED (the one fitted drag value of the presets): the "
            "paper's light baseline optimum is power-limited (Sec. V.B), and C_D0 = 0.0150 puts its "
            "Table 2 point (r 213.78 m, omega 0.246 rad/s, d 1.27 mm, drogue at 0 m, equilibrium "
            "tension, h 2885 m) exactly on P = F_t V = 300 hp (fit 0.01501; +-0.0006 for the "
            "+-0.0005 rad/s rounding of the printed omega). It equals S_wet/S ~3 x C_fe 0.005, a "
            "clean light single; the earlier class estimate 0.025 needed 5.8 % more than 300 hp "
            "there (docs/design.md)."
        ),
    ),
    "fighter": AircraftSpec(
        name="fighter",
        mass_kg=12000.0,
        span_m=11.43,
        area_m2=37.2,
        thrust_max_n=160e3,
        cd0=0.0180,
        notes="Fighter (paper Sec. V). C_D0 0.018 = S_wet/S 5 x C_fe 0.0035 (fighter class).",
    ),
}


_REGISTERED: dict = {}
"""Point-mass specs of foreign aircraft being flown (flighttow.flight.aircraft_source.prepare_flight)."""


def register_aircraft(spec: AircraftSpec) -> None:
    """Make ``aircraft(spec.name)`` return ``spec`` (an identified or described aircraft); presets stay."""
    if spec.name in AIRCRAFT:
        raise ValueError(f"aircraft = {spec.name!r}: a model of that name would hide the preset; rename its folder or description")
    _REGISTERED[spec.name] = spec


def aircraft(name: str) -> AircraftSpec:
    """Look up an aircraft preset (or a registered foreign aircraft) by name; ValueError lists the choices."""
    if name in _REGISTERED:
        return _REGISTERED[name]
    key = str(name).strip().lower()
    if key not in AIRCRAFT:
        raise ValueError(f"aircraft = {name!r} is unknown: choose one of {', '.join(AIRCRAFT)}")
    return AIRCRAFT[key]
