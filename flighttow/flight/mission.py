"""The validated closed-loop flight as one call: describe it with ``Mission``, fly it with ``fly_mission``.

``Mission`` is a frozen description of a flight (aircraft, orbit or the default orbit with a
limit margin, cable and drogue, start, wind, kick, outputs); its fields are SI and its range
checks raise ``ValueError`` naming the option and its valid range, the same messages
``flighttow simulate`` prints. ``fly_mission`` runs the chain the paper's models predict and
JSBSim tests:

1. the commanded orbit: given, or ``orbit_plan.default_orbit`` (the baseline optimum of paper
   Eqs. 47-48 with the margin on every limit); refused by ``orbit_plan.validate_orbit`` when the
   aircraft model cannot fly it;
2. the start: the rotating-frame cable equilibrium for the tow point's orbit (Eqs. 33-36,
   ``orbit_plan.cable_start``) with the aircraft trimmed in the turn with its pull, or
   (``start="straight"``) the straight-tow steady state on a lead-in line;
3. the co-simulated flight (``cosim.fly``: JSBSim <-> cable every control step);
4. the validation (``steady``): the flown means over the last whole orbits against the
   equilibrium and the turn trim (Eqs. 40-46) at the flown orbit; in wind the excursions;
   the kick's fitted decay against the least-damped eigenvalue; the straight start's peaks.

It returns a ``MissionResult``: the ``FlightRecord``, the predictions (``equilibrium``,
``trim``), the table's rows (``steady``), the summaries and the files written.
``MissionResult.as_dict()`` is the JSON that ``flighttow simulate --json`` prints.

Frames: ENU local inertial frame, origin on the ground below the orbit centre (x east, y north,
z up); rotating frame of the equilibrium: x from the centre to the aircraft, y along its velocity.

Tests: tests/test_mission.py (the CLI's output unchanged against the pre-refactor code's for
eight flights; validation messages; the README's Python example), tests/test_cosim.py,
tests/test_flight_nocable.py.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..cable.numerics import RUN_DEFAULTS, cable_numerics, check_integrator, check_lumping
from ..records import RecordOptions
from ..outputs import check_outputs
from ..specs import (
    AIRCRAFT,
    ORBIT_RANGES,
    AircraftSpec,
    CableSpec,
    DrogueSpec,
    aircraft,
    check_cable_options,
    check_drogue_for_time_domain,
    check_int,
    check_orbit,
    check_range,
    check_wind,
    material,
)

START_MODES = ("orbit", "straight")


_FOREIGN_MODELS: dict = {}
"""Foreign aircraft prepared for flight in this process: registered name -> AircraftModel."""


@dataclass(frozen=True)
class Mission:
    """One closed-loop flight of the orbit with the cable, validated on construction (SI units).

    Orbit: ``radius_m``/``omega_rad_s``/``altitude_m`` (None: the default orbit, the optimum
    with ``limit_margin`` on every limit; ``altitude_m`` None: the cable equilibrium's tow-point
    altitude for ``drogue_altitude_m``). Cable: ``length_m``, ``diameter_mm`` (None: the
    optimum's, or 1 mm for a given orbit), ``masses``, ``material`` (Table 1 name); drogue:
    ``drogue_mass_kg``, ``drogue_cda_m2``, ``drogue_altitude_m``. ``cable=False`` flies the
    orbit alone. ``start``: "orbit" (trimmed on the orbit, cable in equilibrium) or "straight"
    (straight tow, orbit commanded at ``transition_after_s``). Wind: any of ``wind_speed_m_s``,
    ``wind_from_deg`` (meteorological, clockwise from north), ``wind_shear_exponent``,
    ``wind_ref_altitude_m`` set, or ``turbulence``, switches the wind summaries on (even at
    0 m/s). ``kick_m``: drogue displacement at ``kick_time_s`` (default two orbits, at most
    30 % of the run). ``out_dir``: where flight.npz and the plots go (default
    ``simulate-<aircraft>``); ``records``: rrd/tlog/MAVLink outputs; ``plots``: write figures.

    Station keeping (a steady wind above 0 m/s with the cable and the orbit start; ``compensation``
    False flies the centred circle instead): the path is moved upwind and in altitude until the
    periodic drogue mean sits over the target (the origin, at ``drogue_altitude_m``), the flight
    starts on that periodic state, and an outer loop on a drogue GPS (``drogue_gps_*``: rate Hz,
    1-sigma noise m, delay s, seed) trims the centre and altitude once per orbit with
    ``keeper_gain``.

    Cable numerics (``flighttow.cable.numerics``): ``lumping`` ("centred" by default; "paper") and
    ``integrator`` ("implicit" by default; "explicit") for everything the flight builds from the
    cable (start state, predictions, periodic state, tow load); the default orbit's design stays
    the paper's (paper lumping), as ``optimize`` computes it.

    Winch (``flighttow.flight.winch_mission``; any of ``deploy_from_m``, ``drogue_altitude_steps``,
    ``length_harmonics``, ``payload_mass_kg`` switches it on): deployment from ``deploy_from_m`` to
    ``length_m`` at ``winch_rate_m_s`` (straight start), the drogue-altitude hold by length out,
    the periodic length command, a payload pickup (``ground``) or delivery; the winch's limits
    ``winch_*``. None takes the defaults in ``winch_mission.DEFAULTS``.
    Sensors (``flighttow.flight.sensors``, ``estimation``): the autopilot flies on simulated GPS,
    AHRS, air data and a tow load cell (seed ``sensor_seed``; ``gps_noise_m`` the GPS position
    error's sigma, default 1.7 m per horizontal axis) unless ``ideal_sensors`` (the truth).
    """

    aircraft: str
    duration_s: float = 600.0
    dt_s: float = 1.0 / 120.0
    cable: bool = True
    ground: bool = False
    node_rate_hz: float = 1.0
    kick_m: float = 0.0
    kick_time_s: float | None = None
    limit_margin: float = 0.05
    radius_m: float | None = None
    omega_rad_s: float | None = None
    altitude_m: float | None = None
    start: str = "orbit"
    transition_after_s: float = 30.0
    wind_speed_m_s: float | None = None
    wind_from_deg: float | None = None
    wind_shear_exponent: float | None = None
    wind_ref_altitude_m: float | None = None
    turbulence: bool = False
    turbulence_severity: str = "light"
    turbulence_seed: int = 1
    compensation: bool = True
    drogue_gps_rate_hz: float = 2.0
    drogue_gps_noise_m: float = 2.0
    drogue_gps_delay_s: float = 0.2
    drogue_gps_seed: int = 1
    keeper_gain: float = 0.3
    length_m: float = 3000.0
    diameter_mm: float | None = None
    masses: int = 200
    material: str = "spectra"
    drogue_mass_kg: float = 10.0
    drogue_cda_m2: float = 2.0
    drogue_altitude_m: float = 0.0
    out_dir: str | None = None
    records: RecordOptions = field(default_factory=RecordOptions)
    plots: bool = True
    lumping: str | None = None
    integrator: str | None = None
    towpoint_b_m: tuple | None = None
    identify_altitude_m: float | None = None
    # the winch (flight.winch_mission: checks, defaults, the law; None = not given)
    deploy_from_m: float | None = None
    deploy_at_s: float | None = None
    winch_rate_m_s: float | None = None
    winch_max_speed_m_s: float | None = None
    winch_max_accel_m_s2: float | None = None
    winch_brake_pull_n: float | None = None
    winch_max_power_w: float | None = None
    winch_min_length_m: float | None = None
    winch_capacity_m: float | None = None
    drogue_altitude_steps: tuple | None = None
    hold_tau_s: float | None = None
    length_harmonics: tuple | None = None
    payload_mass_kg: float | None = None
    payload_cda_m2: float | None = None
    payload_at_s: float | None = None
    capture_radius_m: float | None = None
    capture_speed_m_s: float | None = None
    payload_deliver: bool = False
    reel_in_to_m: float | None = None
    ideal_sensors: bool = False
    sensor_seed: int = 1
    gps_noise_m: float | None = None

    def __post_init__(self):
        from .cosim import TURBULENCE

        if not self._foreign:
            aircraft(self.aircraft)
        length, diameter, masses = check_cable_options(self.length_m, self.diameter_mm, self.masses)
        chk = {
            "limit_margin": check_range("limit-margin", self.limit_margin, 0.0, 0.5),
            "duration_s": check_range("duration", self.duration_s, 1.0, 36000.0, unit="s"),
            "dt_s": check_range("dt", self.dt_s, 1e-3, 0.05, unit="s"),
            "drogue_altitude_m": check_range("drogue-altitude", self.drogue_altitude_m, -500.0, 20000.0, unit="m"),
            "node_rate_hz": check_range("node-rate", self.node_rate_hz, 0.0, 100.0, unit="Hz"),
            "length_m": length, "diameter_mm": diameter, "masses": masses,
            "turbulence_seed": check_int("turbulence-seed", self.turbulence_seed, 0, 2**31 - 1),
            "drogue_gps_seed": check_int("drogue-gps-seed", self.drogue_gps_seed, 0, 2**32 - 1),
            "sensor_seed": check_int("sensor-seed", self.sensor_seed, 0, 2**32 - 1),
        }
        if self.gps_noise_m is not None:
            chk["gps_noise_m"] = check_range("gps-noise", self.gps_noise_m, 0.0, 100.0, unit="m")
        chk.update(self._checked_orbit())
        for k, v in chk.items():
            object.__setattr__(self, k, v)
        self.cable_template  # material
        if self.cable:
            check_drogue_for_time_domain(self.drogue_spec.mass_kg, self.drogue_spec.cda_m2)
        keys = ("wind_speed_m_s", "wind_from_deg", "wind_shear_exponent", "wind_ref_altitude_m")
        for key, v in zip(keys, check_wind(*(getattr(self, k) for k in keys))):
            object.__setattr__(self, key, v)
        if self.turbulence_severity not in TURBULENCE:
            raise ValueError(f"turbulence-severity = {self.turbulence_severity!r} is unknown: choose one of {', '.join(TURBULENCE)}")
        if self.kick_m:
            object.__setattr__(self, "kick_m", check_range("kick", self.kick_m, 0.0, 1000.0, unit="m"))
            if not self.cable:
                raise ValueError("kick: --kick needs the cable (drop --no-cable)")
        # None: the run's defaults (cable.numerics.RUN_DEFAULTS), in station keeping too: its periodic
        # states (flighttow.periodic) use the flight's integrator's map, and the implicit one damps
        # the centred lumping's axial zig-zag modes, which the explicit map leaves undamped
        if self.lumping is None:
            object.__setattr__(self, "lumping", RUN_DEFAULTS["lumping"])
        if self.integrator is None:
            object.__setattr__(self, "integrator", RUN_DEFAULTS["integrator"])
        check_lumping(self.lumping)
        check_integrator(self.integrator)
        if self.start not in START_MODES:
            raise ValueError(f"start = {self.start!r} is unknown: choose one of {', '.join(START_MODES)}")
        if self.start == "straight":
            if self.windy:
                raise ValueError("start: --start straight is calm-air only (drop the --wind-*/--turbulence options)")
            if self.kick_m:
                raise ValueError("start: --kick is not combined with --start straight")
            check_range("transition-after", self.transition_after_s, 0.0, self.duration_s, unit="s")
        if self.cable and self.kick_m and self.kick_time_s is not None:
            object.__setattr__(self, "kick_time_s", check_range("kick-time", self.kick_time_s, 0.0, self.duration_s, unit="s"))
        if self.station_keeping:
            if self.kick_m:
                raise ValueError("kick: --kick in wind needs --no-compensation (the kick is fitted against the calm modes)")
            from .station_keeper import DrogueGPS

            DrogueGPS(self.drogue_gps_rate_hz, self.drogue_gps_noise_m, self.drogue_gps_delay_s, self.drogue_gps_seed)
            check_range("keeper-gain", self.keeper_gain, 0.0, 1.0)
        from .winch_mission import check_winch

        for k, v in check_winch(self).items():
            object.__setattr__(self, k, v)
        if not isinstance(self.records, RecordOptions):
            raise ValueError(f"records = {self.records!r} must be a flighttow.records.RecordOptions")
        self._resolve_aircraft()
        out = self.output_dir
        check_outputs({"--out (flight.npz)": out / "flight.npz", "--rrd": self.records.rrd, "--tlog": self.records.tlog},
                      folders={"--out": out})

    def _checked_orbit(self) -> dict:
        """The given parts of the orbit against their ranges (radius as ``validate_orbit`` takes
        it, omega and the speed as ``specs.check_orbit``, altitude 200..15000 m)."""
        out = {}
        if self.radius_m is not None:
            out["radius_m"] = check_range("radius", self.radius_m, 10.0, 1e5, unit="m")
        if self.omega_rad_s is not None:
            lo, hi, unit = ORBIT_RANGES["omega"]
            out["omega_rad_s"] = check_range("omega", self.omega_rad_s, lo, hi, unit=unit)
        if self.radius_m is not None and self.omega_rad_s is not None:
            check_orbit(self.radius_m, self.omega_rad_s)
        if self.altitude_m is not None:
            out["altitude_m"] = check_range("altitude", self.altitude_m, 200.0, 15000.0, unit="m")
        if self.identify_altitude_m is not None:
            out["identify_altitude_m"] = check_range("identify-altitude", self.identify_altitude_m, 0.0, 20000.0, unit="m")
        if self.towpoint_b_m is not None:
            if len(self.towpoint_b_m) != 3:
                raise ValueError(f"towpoint-b-m = {self.towpoint_b_m!r} must be three numbers X Y Z, m")
            out["towpoint_b_m"] = tuple(check_range("towpoint-b-m", c, -100.0, 100.0, unit="m") for c in self.towpoint_b_m)
        return out

    @property
    def _foreign(self) -> bool:
        """True for an ``aircraft`` that names a JSBSim library model, a folder or a .toml (not yet registered)."""
        name = str(self.aircraft).strip()
        return name.lower() not in AIRCRAFT and (name.lower().startswith("jsbsim:") or name.lower().endswith(".toml")
                                                 or Path(name).exists())

    def _resolve_aircraft(self) -> None:
        """A foreign ``aircraft`` (jsbsim:NAME, a folder, a .toml) is identified and registered under its name
        (``aircraft_source.prepare_flight``, after every other option is checked); ``aircraft`` then holds that name."""
        if not self._foreign:
            return
        name = str(self.aircraft).strip()
        from .aircraft_source import prepare_flight

        model = prepare_flight(
            name, cable=CableSpec(length_m=check_range("length", self.length_m, 0, 1e6, lo_open=True, unit="m"),
                                  diameter_m=1e-3 if self.diameter_mm is None else self.diameter_mm * 1e-3,
                                  n_masses=self.masses, material=material(self.material)),
            drogue=DrogueSpec(self.drogue_mass_kg, self.drogue_cda_m2), limit_margin=self.limit_margin,
            towpoint_b_m=self.towpoint_b_m, identify_altitude_m=self.identify_altitude_m, radius_m=self.radius_m,
            omega_rad_s=self.omega_rad_s, altitude_m=self.altitude_m, drogue_altitude_m=self.drogue_altitude_m)
        object.__setattr__(self, "aircraft", model.name)
        _FOREIGN_MODELS[model.name] = model

    @property
    def aircraft_model(self) -> dict:
        """The JSON ``aircraft_model`` of the aircraft flown (where its point-mass numbers came from)."""
        if self.aircraft in _FOREIGN_MODELS:
            return _FOREIGN_MODELS[self.aircraft].as_dict()
        return {"name": self.aircraft, "source": "preset", "parameters_from": "preset", "identified": {}}

    @property
    def aircraft_spec(self) -> AircraftSpec:
        """The aircraft's point-mass spec (a preset, or a registered foreign aircraft)."""
        return aircraft(self.aircraft)

    @property
    def cable_template(self) -> CableSpec:
        """The cable with the given diameter (1 mm when the orbit design is to choose it)."""
        return CableSpec(length_m=self.length_m, diameter_m=1e-3 if self.diameter_mm is None else self.diameter_mm * 1e-3,
                         n_masses=self.masses, material=material(self.material))

    @property
    def drogue_spec(self) -> DrogueSpec:
        """The drogue."""
        return DrogueSpec(mass_kg=check_range("drogue-mass", self.drogue_mass_kg, 0, 1e5, unit="kg"),
                          cda_m2=check_range("drogue-cda", self.drogue_cda_m2, 0, 1e3, unit="m^2"))

    @property
    def windy(self) -> bool:
        """Any wind option set (even 0 m/s) or turbulence: the flight is summarised as in wind."""
        return self.turbulence or any(v is not None for v in (
            self.wind_speed_m_s, self.wind_from_deg, self.wind_shear_exponent, self.wind_ref_altitude_m))

    @property
    def wind_enu_m_s(self):
        """The steady wind at the reference altitude, ENU m/s (None in calm air)."""
        if not self.windy:
            return None
        from .cosim import wind_from

        return wind_from(self.wind_speed_m_s or 0.0, self.wind_from_deg or 0.0)

    @property
    def station_keeping(self) -> bool:
        """True when the flight holds the drogue over its target in a steady wind (see the class docstring)."""
        return bool(self.compensation and self.cable and self.start == "orbit" and (self.wind_speed_m_s or 0.0) > 0.0)

    @property
    def node_record_rate_hz(self) -> float:
        """Rate at which the cable's nodes are recorded: ``node_rate_hz``, raised to the rrd's
        ``records.cable_rate`` when a recording is asked for (its cable frames come from them)."""
        return max(self.node_rate_hz, self.records.cable_rate if self.records.rrd else 0.0)

    @property
    def output_dir(self) -> Path:
        """Folder of flight.npz and the plots."""
        return Path(self.out_dir) if self.out_dir else Path(f"simulate-{self.aircraft_spec.name}")


@dataclass
class MissionResult:
    """What ``fly_mission`` returns (SI units, ENU frame; see the module docstring).

    ``record``: the FlightRecord; ``commanded``: the orbit flown and its source; ``steady``:
    {quantity: {"flown", "predicted"}} (the validation table's rows); ``steady_from_s``: start
    of the averaging window; ``deviations``: the largest tracking deviations; ``equilibrium``
    and ``trim``: the cable equilibrium and the turn trim predicted at the flown orbit (None in
    wind, ``equilibrium`` None without the cable); ``start_equilibrium``: the state started
    from; ``drogue``, ``wind``, ``kick``, ``start``: the summaries (None when not applicable);
    ``settling``: whether the window had settled (``steady.settling``: settled, reasons,
    suggested_duration_s);
    ``files``, ``records``: what was written; ``wall_s``: wall time of the whole call;
    ``warnings``/``ground``: the drogue or cable more than 1 m below the ground at 0 m
    (``flighttow.ground.ground_report``) and its numbers.
    """

    mission: Mission
    record: object
    commanded: dict
    steady: dict
    steady_from_s: float
    deviations: dict
    equilibrium: object = None
    trim: object = None
    start_equilibrium: object = None
    drogue: dict | None = None
    wind: dict | None = None
    kick: dict | None = None
    start: dict | None = None
    settling: dict | None = None
    station_keeping: dict | None = None
    compensation: object = None
    files: dict = field(default_factory=dict)
    records: dict = field(default_factory=dict)
    wall_s: float = 0.0
    warnings: list = field(default_factory=list)
    ground: dict = field(default_factory=dict)
    cable_integrator: dict | None = None
    winch: dict | None = None

    def flown(self, quantity: str):
        """The flown steady value of a table row, e.g. ``flown("tow_tension_n")``."""
        return self.steady[quantity]["flown"]

    def predicted(self, quantity: str):
        """The predicted steady value of a table row (None where nothing is predicted)."""
        return self.steady[quantity]["predicted"]

    def as_dict(self) -> dict:
        """The JSON object of ``flighttow simulate --json``."""
        out = {}
        for key in ("drogue", "wind", "station_keeping", "start", "kick", "settling"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        duration = self.mission.duration_s
        out.update({
            "aircraft": self.mission.aircraft_spec.name,
            "aircraft_model": self.mission.aircraft_model,
            "predictions_from": predictions_from(self.mission.aircraft_model),
            "cable": self.mission.cable,
            "duration_s": duration,
            "dt_s": self.mission.dt_s,
            "wall_s": self.wall_s,
            "loop_wall_s": self.record.meta.get("wall_s"),
            "realtime_factor": duration / self.wall_s,
            "commanded": self.commanded,
            "steady_from_s": self.steady_from_s,
            "steady": self.steady,
            "deviations": self.deviations,
            "files": self.files,
            "records": self.records,
            "cable_flown": self.record.meta.get("settings") or None,
            "ground": self.ground,
            "warnings": self.warnings,
            "lumping": self.mission.lumping,
            "integrator": self.mission.integrator,
            "sensors": self.record.meta.get("sensors"),
        })
        if self.cable_integrator is not None:
            out["cable_integrator"] = self.cable_integrator
        if self.winch is not None:
            out.update(self.winch)  # winch, deployment, altitude_hold, payload (flight.winch_mission)
        return out


def _orbit(m: Mission, template: CableSpec, drogue: DrogueSpec) -> dict:
    """The commanded orbit: given, or the default orbit with the given values replacing its own."""
    from .orbit_plan import default_orbit

    if m.radius_m is not None and m.omega_rad_s is not None:
        return {"radius_m": m.radius_m, "omega_rad_s": m.omega_rad_s, "altitude_m": m.altitude_m,
                "diameter_mm": m.diameter_mm if m.diameter_mm is not None else 1.0,
                "drogue_altitude_m": m.drogue_altitude_m, "source": "command line"}
    with cable_numerics(lumping="paper"):  # the paper's optimum, as ``optimize`` gives it
        orb = default_orbit(m.aircraft_spec.name, m.limit_margin, template, drogue)
    for key, val in (("radius_m", m.radius_m), ("omega_rad_s", m.omega_rad_s), ("altitude_m", m.altitude_m)):
        if val is not None:
            orb[key] = val
            orb["source"] += f"; {key} from the command line"
    if m.diameter_mm is not None or orb["diameter_mm"] is None:
        orb["diameter_mm"] = m.diameter_mm if m.diameter_mm is not None else 1.0
    orb["drogue_altitude_m"] = m.drogue_altitude_m
    return orb


def _straight_tow(cable: CableSpec, drogue: DrogueSpec, cmd):
    """The straight-tow steady state at the orbit's airspeed; refused beyond the breaking load."""
    from ..straight_tow import solve_straight_tow

    steq = solve_straight_tow(cable, drogue, cmd.airspeed_m_s, cmd.altitude_m)
    if steq.max_tension_n > cable.breaking_tension_n:
        raise ValueError(
            f"start: the straight-tow steady state at {cmd.airspeed_m_s:.1f} m/s pulls {steq.max_tension_n:.0f} N, "
            f"beyond the cable's breaking strength {cable.breaking_tension_n:.0f} N: this cable cannot be towed "
            "straight at the orbit's airspeed (use --start orbit, a shorter --length or a thicker cable)")
    return steq


def _tow_load(m: Mission, setup, eq, steq):
    """The cable as the flight's tow load (or none), with its kick and wind."""
    from .cable_load import CableTow, StraightCableTow
    from .cosim import NoTow, lead_in_command

    cmd = setup.orbit
    if not m.cable:
        return NoTow(), None
    if m.start == "straight":
        lead, theta0, heading = lead_in_command(cmd, setup.transition_after_s, setup.lead_in_radius_m)
        p_start = (lead.centre_enu_m[0] + lead.radius_m * math.cos(theta0),
                   lead.centre_enu_m[1] + lead.radius_m * math.sin(theta0), cmd.altitude_m)
        load = StraightCableTow(steq, heading, cmd.centre_enu_m, cmd.direction, ground=m.ground,
                                node_rate_hz=m.node_record_rate_hz, towpoint_enu_m=p_start)
        return _winch_wrapped(m, load, setup, eq, p_start), None
    kick_time = None
    if m.kick_m:
        kick_time = m.kick_time_s if m.kick_time_s is not None else min(2.0 * 2.0 * math.pi / cmd.omega_rad_s,
                                                                         0.3 * m.duration_s)
    wind = {} if setup.wind_enu_m_s is None else {"wind_enu_m_s": setup.wind_enu_m_s,
                                                   "wind_shear_exponent": setup.wind_shear_exponent,
                                                   "wind_ref_altitude_m": setup.wind_ref_altitude_m}
    load = CableTow(eq, cmd.centre_enu_m, cmd.direction, ground=m.ground, node_rate_hz=m.node_record_rate_hz,
                    kick_time_s=kick_time, kick_m=m.kick_m, **wind)
    return _winch_wrapped(m, load, setup, eq), kick_time


def _winch_wrapped(m: Mission, load, setup, eq, towpoint_enu_m=None):
    """The start load on the winch when a winch option is given (``winch_mission.winch_tow``), else itself."""
    from .winch_mission import winch_active, winch_tow

    if not winch_active(m):
        return load
    cable = eq.model.cable  # the full cable (a deployment's start state is shorter)
    wl, sens = winch_tow(m, load, cable, m.drogue_spec, eq, setup.orbit, towpoint_enu_m)
    wl.sensitivity = sens
    return wl


def _prepare(m: Mission, log=None):
    """Everything before the flight: orbit, start state, setup, load (every refusal happens here)."""
    from .autopilot import OrbitCommand
    from .cosim import FlightSetup
    from .orbit_plan import cable_start, validate_orbit

    ac = m.aircraft_spec
    template, drogue = m.cable_template, m.drogue_spec
    orb = _orbit(m, template, drogue)
    radius = check_range("radius", orb["radius_m"], 10.0, 1e5, unit="m")
    omega = check_range("omega", orb["omega_rad_s"], 0, 10, lo_open=True, unit="rad/s")
    cable = CableSpec(template.length_m, orb["diameter_mm"] * 1e-3, template.n_masses, template.material)
    eq = None
    if m.cable:
        eq, tp_offset = cable_start(ac, cable, drogue, radius, omega, m.drogue_altitude_m, m.altitude_m)
        orb["altitude_m"] = eq.towpoint_altitude_m - tp_offset[2]
        orb["drogue_altitude_m"] = eq.drogue_altitude_m
    elif orb["altitude_m"] is None:
        raise ValueError("altitude: give --altitude with --radius/--omega when flying without the cable")
    validate_orbit(ac, radius, omega, orb["altitude_m"])
    cmd = OrbitCommand((0.0, 0.0), radius, orb["altitude_m"], omega * radius, 1)
    setup = FlightSetup(ac, cmd, duration_s=m.duration_s, dt_s=m.dt_s, wind_enu_m_s=m.wind_enu_m_s,
                        wind_shear_exponent=m.wind_shear_exponent or 0.0,
                        wind_ref_altitude_m=10.0 if m.wind_ref_altitude_m is None else float(m.wind_ref_altitude_m),
                        turbulence=m.turbulence_severity if m.turbulence else None, turbulence_seed=m.turbulence_seed)
    from .sensors import sensor_spec

    setup.sensors = sensor_spec(m.ideal_sensors, m.sensor_seed, m.gps_noise_m)
    steq = None
    if m.start == "straight":
        setup.start = "straight"
        setup.transition_after_s = float(m.transition_after_s)
        if m.cable:
            from .winch_mission import deployed_cable

            steq = _straight_tow(cable if m.deploy_from_m is None else deployed_cable(m, cable, drogue), drogue, cmd)
    if m.station_keeping:
        return _station_keeping_plan(m, ac, cable, drogue, orb, eq, tp_offset, setup, log)
    load, kick_time = _tow_load(m, setup, eq, steq)
    return orb, cable, drogue, eq, steq, setup, load, None, None


def _station_keeping_plan(m: Mission, ac, cable, drogue, orb, eq, tp_offset, setup, log):
    """The compensated orbit, the cable on its periodic state and the outer loop (see ``Mission``)."""
    from .cable_load import PeriodicCableTow
    from .orbit_plan import compensated_orbit, validate_orbit
    from .station_keeper import DrogueGPS, StationKeeper

    target = (0.0, 0.0, float(eq.drogue_altitude_m))
    cmd, comp = compensated_orbit(ac, cable, drogue, setup.orbit, eq, tp_offset, setup, target, log=log)
    validate_orbit(ac, cmd.radius_m, cmd.omega_rad_s, cmd.altitude_m)
    setup.orbit = cmd
    orb["altitude_m"] = cmd.altitude_m
    load = PeriodicCableTow(comp.state, cmd.centre_enu_m, cmd.direction, wind_enu_m_s=setup.wind_enu_m_s,
                            wind_shear_exponent=setup.wind_shear_exponent, wind_ref_altitude_m=setup.wind_ref_altitude_m,
                            ground=m.ground, node_rate_hz=m.node_record_rate_hz)
    gps = DrogueGPS(m.drogue_gps_rate_hz, m.drogue_gps_noise_m, m.drogue_gps_delay_s, m.drogue_gps_seed)
    keeper = StationKeeper(cmd, lambda: load.drogue_enu_m, target, comp.path.period_s, gain=m.keeper_gain, gps=gps)
    return orb, cable, drogue, eq, None, setup, load, comp, keeper


def _attach_nodes(record, load, with_cable: bool):
    """Put the cable's recorded node history (up to the record's last sample) on the record."""
    if with_cable:
        from .winch_mission import attach_winch_channels

        attach_winch_channels(record, load)
        record.t_nodes_s, record.nodes_enu_m = load.node_history()
        keep = record.t_nodes_s <= (record.t_s[-1] if len(record.t_s) else 0.0) + 1e-9
        record.t_nodes_s, record.nodes_enu_m = record.t_nodes_s[keep], record.nodes_enu_m[keep]
    return record


def _run_settings(m: Mission, setup, cable, drogue, eq, comp) -> dict:
    """The settings written into the telemetry (``records.settings``): the cable and drogue flown,
    the cable numerics (lumping, integrator, the control step the cable was advanced by) and, for a
    calm start on the orbit, the equilibrium started from (its orbit centre, tow point
    radius, signed rate and drogue altitude), so that a replay starts where the flight did."""
    from ..geodesy import LocalFrame
    from ..records.settings import cable_settings

    if not m.cable:
        return {}
    out = cable_settings(cable, drogue, lumping=m.lumping, integrator=m.integrator,
                         cable_step_s=float(setup.dt_s * setup.control_every))
    if m.start == "orbit" and comp is None and eq is not None and not m.windy:
        cmd = setup.orbit
        lat, lon, _ = LocalFrame(setup.lat0_deg, setup.lon0_deg, 0.0).to_geodetic(
            (cmd.centre_enu_m[0], cmd.centre_enu_m[1], 0.0))
        out.update(orbit_centre_lat_deg=float(lat), orbit_centre_lon_deg=float(lon), start_radius_m=float(eq.radius_m),
                   start_omega_rad_s=float(eq.omega_rad_s) * cmd.direction, start_drogue_altitude_m=float(eq.drogue_altitude_m))
    return out


def _telemetry_sink(m: Mission, setup, load, settings: dict, start_unix_s: float):
    """The MAVLink written while flying (``records.FlightTelemetry``: --tlog and --mavlink), or None."""
    if not (m.records.mavlink or m.records.tlog):
        return None
    from ..records import FlightTelemetry

    return FlightTelemetry(tlog=m.records.tlog, url=m.records.mavlink, pace=m.records.pace,
                           rate_hz=m.records.telemetry_rate, lat0_deg=setup.lat0_deg, lon0_deg=setup.lon0_deg,
                           load=load, settings=settings, start_unix_s=start_unix_s)


@contextlib.contextmanager
def _shield_signals():
    """Ignore further SIGINT/SIGTERM/SIGHUP while an interrupted run writes what it kept (the
    previous handlers come back afterwards)."""
    import signal
    import threading

    saved = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            saved[sig] = signal.signal(sig, signal.SIG_IGN)
    try:
        yield
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)


CHECKPOINT_WALL_S = float(os.environ.get("FLIGHTTOW_CHECKPOINT_S", "30"))
"""Wall time between checkpoints of a flight's record (``FLIGHTTOW_CHECKPOINT_S`` overrides)."""


def _write_partial(m: Mission, partial, load, settings: dict, start_unix_s: float) -> list:
    """Write the record so far as ``flight_partial.npz`` and the rrd, each to a temporary file then
    renamed (a reader never sees half a file); returns "path (what)" strings."""
    from ..records import write_records

    written = []
    if partial is None or not partial.n_samples:
        return written
    partial.meta.update(settings=settings, start_unix_s=start_unix_s)
    _attach_nodes(partial, load, m.cable)
    m.output_dir.mkdir(parents=True, exist_ok=True)
    path = m.output_dir / "flight_partial.npz"
    tmp = m.output_dir / ".flight_partial.tmp.npz"
    partial.save(tmp)
    os.replace(tmp, path)
    written.append(f"{path} (flight record, {partial.t_s[-1]:.1f} s)")
    if m.records.rrd:
        rrd = Path(m.records.rrd)
        tmp = rrd.with_name(f".{rrd.name}.tmp")
        write_records(replace(m.records, mavlink=None, tlog=None, rrd=str(tmp)), partial)
        os.replace(tmp, rrd)
        written.append(f"{rrd} (rerun recording)")
    return written


class _FlightMonitor:
    """The flight loop's monitor: the telemetry sink (tlog, live stream) and the checkpoints that
    keep ``flight_partial.npz`` and the rrd of the record so far on disk every ``CHECKPOINT_WALL_S``
    of wall time (so even a killed run leaves readable records of most of what it flew)."""

    def __init__(self, m: Mission, load, sink, settings: dict, start_unix_s: float):
        self.m, self.load, self.sink, self.settings, self.start_unix_s = m, load, sink, settings, start_unix_s
        self.next_wall_s = time.monotonic() + CHECKPOINT_WALL_S
        self.checkpoints = 0

    def start(self, fdm, st, force_enu_n) -> None:
        """The state at t = 0."""
        if self.sink is not None:
            self.sink.start(fdm, st, force_enu_n)

    def __call__(self, fdm, st, force_enu_n) -> None:
        if self.sink is not None:
            self.sink(fdm, st, force_enu_n)

    def checkpoint_due(self) -> bool:
        """True when the next checkpoint's wall time has come."""
        return time.monotonic() >= self.next_wall_s

    def checkpoint(self, partial) -> None:
        """Write the record so far (and flush the tlog); the next one waits at least ten times as
        long as this one took, so checkpoints of a long record cost at most ~10 % of the flight."""
        t0 = time.monotonic()
        if self.sink is not None:
            self.sink.flush()
            if self.sink.writer is not None:
                self.sink.writer.f.flush()
        _write_partial(self.m, partial, self.load, self.settings, self.start_unix_s)
        self.checkpoints += 1
        now = time.monotonic()
        self.next_wall_s = now + max(CHECKPOINT_WALL_S, 10.0 * (now - t0))


def _keep_interrupted(m: Mission, exc, load, sink, settings: dict, start_unix_s: float) -> None:
    """An interrupted flight: write its partial record (npz, rrd) and close the streamed tlog; sets ``exc.written``."""
    with _shield_signals():
        written = []
        if sink is not None:
            for kind, info in sink.close().items():
                written.append(f"{info.get('path', info.get('url'))} ({kind}, {info.get('records', info.get('packets'))} records)")
        exc.written = written + _write_partial(m, getattr(exc, "partial", None), load, settings, start_unix_s)


def _fly(m: Mission, setup, load, progress, schedule=None, settings=None):
    """Fly, writing the tlog and streaming MAVLink as it goes; a failed or interrupted flight's
    partial record is written first (``flight_partial.npz``). Returns (record, what the sink wrote)."""
    from ..errors import SimulationError
    from .cosim import fly

    settings = dict(settings or {})
    start_unix_s = time.time()  # t = 0 of the flight in the telemetry and the record
    sink = _telemetry_sink(m, setup, load, settings, start_unix_s)
    monitor = _FlightMonitor(m, load, sink, settings, start_unix_s)
    try:
        rec = fly(setup, load, progress=progress, monitor=monitor, schedule=schedule)
    except SimulationError as exc:
        if sink is not None:
            sink.close()
        if exc.partial is None:
            raise
        m.output_dir.mkdir(parents=True, exist_ok=True)
        path = m.output_dir / "flight_partial.npz"
        exc.partial.meta["settings"] = settings
        _attach_nodes(exc.partial, load, m.cable).save(path)
        msg = load.explain(str(exc)) if hasattr(load, "explain") else str(exc)  # the winch's payload context
        raise SimulationError(f"{msg}; the partial record was written to {path}", partial=exc.partial) from None
    except KeyboardInterrupt as exc:
        _keep_interrupted(m, exc, load, sink, settings, start_unix_s)
        raise
    rec.meta.update(settings=settings, start_unix_s=start_unix_s)
    if monitor.checkpoints:  # the whole record follows: no stale partial beside it
        (m.output_dir / "flight_partial.npz").unlink(missing_ok=True)
    return _attach_nodes(rec, load, m.cable), ({} if sink is None else sink.close())


def _unkicked_twin(m: Mission, setup, eq, steq):
    """On the sensors, the same flight without the kick (same seeds, no records; ``flight.kick``), else None."""
    if m.ideal_sensors:
        return None
    from .cosim import fly

    twin, _ = _tow_load(replace(m, kick_m=0.0), setup, eq, steq)
    return fly(setup, twin, progress=False)


def _window_start(m: Mission, rec, setup, kick_time_s=None, eq=None) -> float:
    """Start of the averaging window: after two orbits (at most half the run), the second half in
    wind (the start is the calm state), the roll-in and descent after a straight start; after a
    kick, once ``KICK_SETTLE_TIME_CONSTANTS`` time constants of the least-damped mode of the
    start state have passed, when at least two whole orbits remain after that."""
    from .steady import KICK_SETTLE_TIME_CONSTANTS, last_whole_orbits

    omega, duration = setup.orbit.omega_rad_s, m.duration_s
    t_from = min(2.0 * 2.0 * math.pi / omega, 0.5 * duration)
    if m.windy:
        t_from = 0.5 * duration
    if m.start == "straight":
        t_from = max(setup.transition_after_s + 0.5 * (duration - setup.transition_after_s), duration - 600.0)
    if m.kick_m and kick_time_s is not None and eq is not None and not m.windy:
        from ..stability import stability_of

        mode = stability_of(eq, n_modes=60).least_damped_cable_mode()
        tau = -1.0 / (mode.eigenvalue_nd.real * eq.omega_rad_s)
        t_settled = kick_time_s + KICK_SETTLE_TIME_CONSTANTS * tau
        if float(rec.t_s[-1]) - t_settled >= 2.0 * 2.0 * math.pi / omega:
            t_from = max(t_from, t_settled)
    return last_whole_orbits(rec.t_s, omega, t_from)


def _station_summary(ac, comp, keeper, setup, res, design_s) -> dict:
    """The station-keeping block of the result: path, predictions, flown-vs-predicted rows, outer loop."""
    from .steady import periodic_predictions, station_rows

    pred = periodic_predictions(ac, comp, setup)
    st = comp.state
    return {
        "compensated": True,
        "target_enu_m": [float(v) for v in comp.target_enu_m],
        "path": comp.path.as_dict(),
        "design_s": design_s,
        "design": comp.history,
        "periodic": {"residual": st.residual, "method": st.method, "wall_s": st.wall_s, "period_s": comp.path.period_s,
                     "floquet": None if st.floquet is None else st.floquet.as_dict()},
        "predicted": pred,
        "rows": station_rows(res.wind, res.drogue, pred),
        "keeper": keeper.as_dict(),
    }


def _predict_and_plot(m: Mission, rec, rec_path, res, cmd, comp, keeper) -> list:
    """Put the predicted cable shape at the end of the run on the record (the equilibrium at the
    flown orbit in calm air, the periodic solution in station keeping; ``flight.cable_shape``),
    save it again and draw the figures; returns the figures' paths."""
    from .cable_shape import attach_cable_prediction

    if m.cable and comp is not None:
        shift = [0.0, 0.0, 0.0]
        if keeper is not None:  # the outer loop moved the designed orbit (cmd) to keeper.cmd
            shift = [keeper.cmd.centre_enu_m[0] - cmd.centre_enu_m[0], keeper.cmd.centre_enu_m[1] - cmd.centre_enu_m[1],
                     keeper.cmd.altitude_m - cmd.altitude_m]
        attach_cable_prediction(rec, periodic=comp.state, shift_enu_m=shift,
                                label="periodic solution (moved as the station keeper moved the orbit)")
    elif m.cable and res.equilibrium is not None:
        attach_cable_prediction(rec, equilibrium=res.equilibrium, label="equilibrium at the flown orbit")
    if "cable_prediction" in rec.meta:
        rec.save(rec_path)
    if not m.plots:
        return []
    from ..plots import plot_flight

    return plot_flight(rec, m.output_dir)


def predictions_from(model: dict) -> dict:
    """Where each predicted quantity's parameters came from: the aircraft's (preset/identified/description) or the cable's."""
    ac = model["parameters_from"]
    cable = "cable equilibrium (flighttow.equilibrium)"
    return {"orbit_radius_m": "commanded", "omega_rad_s": "commanded", "altitude_m": "commanded",
            "airspeed_m_s": "commanded", "bank_deg": f"point-mass trim with {ac} parameters",
            "roll_deg": f"point-mass trim with {ac} parameters", "alpha_deg": f"point-mass trim with {ac} lift curve",
            "thrust_n": f"point-mass trim with {ac} polar", "power_w": f"point-mass trim with {ac} polar",
            "tow_tension_n": cable, "drogue_radius_m": cable, "drogue_altitude_m": cable}


def fly_mission(mission: Mission, *, progress=None, log=None) -> MissionResult:
    """Fly ``mission`` with its cable numerics (``Mission.lumping``/``integrator``); see ``_fly_mission``."""
    with cable_numerics(mission.lumping, mission.integrator):
        return _fly_mission(mission, progress=progress, log=log)


def _fly_mission(mission: Mission, *, progress=None, log=None) -> MissionResult:
    """Fly ``mission`` and validate what it settled to; returns a ``MissionResult``.

    Raises ValueError (naming the option) for an orbit or start the models refuse, before the
    flight; ``flighttow.errors.SimulationError`` when the flight fails (the partial record is
    written to ``out_dir/flight_partial.npz`` first). ``progress``: as ``cosim.fly`` (None: a
    bar on a terminal's stderr); ``log``: optional callable for progress lines of the pre-flight
    design (the station-keeping path's periodic solves).
    """
    from ..records import write_records
    from .cosim import steady_values
    from .steady import calm_predictions, orbit_rows, settling, steady_table, straight_start_summary, wind_summary

    m = mission
    ac = m.aircraft_spec
    t_pre = time.perf_counter()
    orb, cable, drogue, eq, steq, setup, load, comp, keeper = _prepare(m, log)
    design_s = time.perf_counter() - t_pre
    cmd = setup.orbit
    t0 = time.perf_counter()
    settings = _run_settings(m, setup, cable, drogue, eq, comp)
    rec, streamed = _fly(m, setup, load, progress, keeper, settings)
    wall = time.perf_counter() - t0
    integ = getattr(load, "integ", None)
    out_dir = m.output_dir
    out_dir.mkdir(parents=True, exist_ok=True)
    t_from = _window_start(m, rec, setup, getattr(load, "kicked_at_s", None), eq)
    if hasattr(load, "winch"):  # after the winch's last commanded change (flight.winch_mission.settled_from)
        from .steady import last_whole_orbits
        from .winch_mission import settled_from

        t_from = max(t_from, last_whole_orbits(rec.t_s, setup.orbit.omega_rad_s, settled_from(load, m.duration_s)))
    if comp is not None:
        st = comp.state
        rec.meta["station_keeping"] = {"target_enu_m": [float(v) for v in comp.target_enu_m], "window_from_s": t_from,
                                       "period_s": comp.path.period_s,
                                       "predicted_drogue_enu_m": st.drogue_enu_m[:-1].tolist()}
    if m.cable:
        rec.commanded.setdefault("drogue_altitude_m", orb["drogue_altitude_m"])
    rec_path = out_dir / "flight.npz"
    rec.save(rec_path)
    res_records = dict(write_records(replace(m.records, mavlink=None, tlog=None), rec), **streamed)
    sv = steady_values(rec, t_from)
    steady = orbit_rows(sv, cmd)
    res = MissionResult(m, rec, {}, steady, t_from, {}, start_equilibrium=eq if steq is None else steq)
    target = (m.drogue_altitude_m if m.altitude_m is None else eq.drogue_altitude_m) if m.cable else None
    if m.windy:
        final = cmd if keeper is None else keeper.cmd  # the summary's centre: where the outer loop left the orbit
        rows, res.wind, res.drogue = wind_summary(rec, sv, t_from, final, setup, m.cable, target)
        steady.update(rows)
        if comp is not None:
            res.compensation = comp
            res.station_keeping = _station_summary(ac, comp, keeper, setup, res, design_s)
    elif m.cable:
        from .winch_mission import final_cable

        cable_f, drogue_f = final_cable(load, cable, drogue)  # the winch's length (and payload) at the end
        rows, res.drogue, res.equilibrium, res.trim = calm_predictions(ac, rec, sv, t_from, cmd, cable_f, drogue_f, eq, target)
        steady.update(rows)
    else:
        rows, res.trim = steady_table(ac, sv)
        steady.update(rows)
        steady["tow_tension_n"] = {"flown": sv["tow_tension_n"], "predicted": 0.0}
        steady["drogue_radius_m"] = {"flown": None, "predicted": None}
        steady["drogue_altitude_m"] = {"flown": None, "predicted": None}
    if m.start == "straight":
        res.start = straight_start_summary(rec, load if m.cable else None, steq, setup.transition_after_s,
                                           steady if m.cable else None, cmd)
    if m.kick_m:
        from ..equilibrium import solve_equilibrium
        from .kick import compare_kick

        eqk = res.equilibrium if not m.windy else solve_equilibrium(
            cable, drogue, res.drogue["towpoint_orbit_radius_m"], sv["omega_rad_s"], eq.drogue_altitude_m)
        res.kick = compare_kick(rec, load, eqk, m.kick_m, reference=_unkicked_twin(m, setup, eq, steq))
    res.settling = settling(rec, t_from, cmd.omega_rad_s, (cmd if keeper is None else keeper.cmd).centre_enu_m,
                            m.cable, start=res.start, kick=res.kick, drogue_circle_radius=m.cable and not m.windy)
    plots = _predict_and_plot(m, rec, rec_path, res, cmd, comp, keeper)
    res.records = res_records
    res.wall_s = wall
    res.commanded = {
        "radius_m": cmd.radius_m, "omega_rad_s": cmd.omega_rad_s, "altitude_m": cmd.altitude_m,
        "airspeed_m_s": cmd.airspeed_m_s, "diameter_mm": orb["diameter_mm"],
        "drogue_altitude_m": orb["drogue_altitude_m"], "limit_margin": m.limit_margin, "source": orb["source"],
        "length_m": cable.length_m, "masses": cable.n_masses, "drogue_mass_kg": drogue.mass_kg,
        "drogue_cda_m2": drogue.cda_m2,
    }
    res.deviations = {
        "radius_rel": (sv["orbit_radius_m"] - cmd.radius_m) / cmd.radius_m,
        "radius_min_m": sv["radius_min_m"], "radius_max_m": sv["radius_max_m"],
        "altitude_max_m": sv["altitude_dev_m"], "airspeed_max_m_s": sv["airspeed_dev_m_s"],
    }
    res.files = {"record": str(rec_path), "plots": plots}
    if m.cable:
        from ..ground import ground_report

        res.warnings, res.ground = ground_report(
            rec.t_s, rec.drogue_enu_m[:, 2], 0.0, t_nodes_s=rec.t_nodes_s,
            nodes_z_m=rec.nodes_enu_m[..., 2] if rec.nodes_enu_m.size else None,
            where="sea level" + (", the --ground plane" if m.ground else ", no ground contact"))
    res.cable_integrator = integ.report() if integ is not None else None
    if hasattr(load, "winch"):
        from .winch_mission import winch_summaries

        res.winch = winch_summaries(m, rec, load, steady, cmd, load.sensitivity)
    return res
