"""What ``--aircraft`` names: a preset, a JSBSim library model, a JSBSim aircraft folder, a TOML description.

``resolve_aircraft(text, altitude_m)`` returns an ``AircraftModel``: the point-mass
``AircraftSpec`` the trim and the optimiser use, where its numbers came from, and where the
JSBSim model lives.

* ``orion``, ``light``, ``fighter``: the presets (``flighttow.specs.AIRCRAFT``); their JSBSim
  models were generated from them (``aircraft_gen``), so nothing is identified.
* ``jsbsim:NAME``: ``NAME/NAME.xml`` in JSBSim's own aircraft folder (``jsbsim`` package);
  point-mass parameters identified from JSBSim (``flighttow.flight.identify``) at
  ``altitude_m``. An unknown name lists the close matches.
* a folder ``.../NAME`` holding ``NAME.xml`` (or the path of that file): a JSBSim aircraft of
  the user's; its engines are looked up the way JSBSim does (``NAME/Engines/``, then the
  ``engine/`` folder of the JSBSim root two levels up if it has one, else JSBSim's own).
  Identified as above.
* ``FILE.toml``: a description (``flighttow.flight.description``); a JSBSim model is generated
  from it into the cache folder and its point-mass parameters are the description's.

Limits a JSBSim model cannot state (bank, load factor) take the paper's defaults, 70 deg and 4
(``AircraftSpec``), changed with ``--bank-max-deg`` and ``--load-factor-max``. The tow point of
a model flighttow did not write defaults to the centre of gravity (``DEFAULT_TOWPOINT_B_M``: the
cable then adds no moment), or ``--towpoint-b-m X Y Z`` (body axes, x forward, y right, z down, m).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, replace
from pathlib import Path

from ..specs import AIRCRAFT, AircraftSpec

DEFAULT_TOWPOINT_B_M = (0.0, 0.0, 0.0)
"""Tow point of a model flighttow did not write: its centre of gravity (body axes, m)."""
SOURCES = ("preset", "jsbsim library", "folder", "description")


@dataclass(frozen=True)
class AircraftModel:
    """A resolved ``--aircraft``: the point-mass spec, its source, the JSBSim model's place."""

    name: str
    source: str
    spec: AircraftSpec
    root: Path | None = None
    aircraft_dir: Path | None = None
    towpoint_b_m: tuple = DEFAULT_TOWPOINT_B_M
    identification: object | None = None

    @property
    def parameters_from(self) -> str:
        """``identified`` when the point-mass numbers were measured from JSBSim, else the source."""
        return "identified" if self.identification is not None else self.source

    def as_dict(self) -> dict:
        """The contract's ``aircraft_model`` {name, source, identified {param: {value, fit_residual}}}."""
        ident = self.identification
        out = {"name": self.name, "source": self.source, "parameters_from": self.parameters_from,
               "identified": {} if ident is None else {k: v.as_dict() for k, v in ident.params.items()},
               "towpoint_b_m": list(self.towpoint_b_m)}
        if ident is not None:
            out["identified_at_altitude_m"] = ident.altitude_m
            out["limit_kind"] = "power" if ident.power_limited else "thrust"
        if self.aircraft_dir is not None:
            out["model_path"] = str(Path(self.aircraft_dir) / self.name / f"{self.name}.xml")
        return out


def library_names() -> list:
    """The models of JSBSim's own aircraft folder (those with ``NAME/NAME.xml``)."""
    from .jsbsim_fdm import default_root

    adir = default_root() / "aircraft"
    return sorted(p.name for p in adir.iterdir() if (p / f"{p.name}.xml").is_file())


def _library(name: str) -> tuple:
    from .jsbsim_fdm import default_root

    names = library_names()
    if name not in names:
        low = {n.lower(): n for n in names}
        if name.lower() in low:
            name = low[name.lower()]
        else:
            close = difflib.get_close_matches(name.lower(), list(low), n=5, cutoff=0.5)
            hint = f"close matches: {', '.join('jsbsim:' + low[c] for c in close)}" if close else \
                f"{len(names)} models, e.g. jsbsim:c172p, jsbsim:f16"
            raise ValueError(f"aircraft = 'jsbsim:{name}' is not in JSBSim's aircraft folder ({hint})")
    root = default_root()
    return name, root, root / "aircraft"


def _folder(path: Path) -> tuple:
    from .jsbsim_fdm import default_root

    folder = path.parent if path.is_file() else path
    name = path.stem if path.is_file() else path.name
    xml = folder / f"{name}.xml"
    if not xml.is_file():
        raise ValueError(f"aircraft = {str(path)!r}: the folder has no {name}.xml (a JSBSim aircraft folder is NAME/NAME.xml)")
    try:
        head = xml.read_text(errors="replace")[:4000]
    except OSError as exc:
        raise ValueError(f"aircraft = {str(path)!r}: cannot read {xml}: {exc.strerror}") from None
    if "<fdm_config" not in head:
        raise ValueError(f"aircraft = {str(path)!r}: {xml.name} is not a JSBSim model (no <fdm_config> element)")
    top = folder.resolve().parent.parent
    root = top if (top / "engine").is_dir() else default_root()
    return name, root, folder.resolve().parent


def resolve_aircraft(text: str, altitude_m: float = 2000.0, towpoint_b_m=None) -> AircraftModel:
    """The ``AircraftModel`` named by ``--aircraft`` (module docstring); ValueError in one line."""
    from .aircraft_gen import AIRCRAFT_DIR, ROOT_DIR
    from .airframes import AIRFRAMES

    raw = str(text).strip()
    tow = None if towpoint_b_m is None else tuple(float(c) for c in towpoint_b_m)
    if raw.lower() in AIRCRAFT:
        key = raw.lower()
        return AircraftModel(key, "preset", AIRCRAFT[key], ROOT_DIR, AIRCRAFT_DIR, tow or AIRFRAMES[key].towpoint_b_m)
    if raw.lower().startswith("jsbsim:"):
        name, root, adir = _library(raw.split(":", 1)[1].strip())
        source = "jsbsim library"
    elif raw.lower().endswith(".toml"):
        from .description import model_from_description

        return model_from_description(Path(raw), tow)
    elif Path(raw).exists():
        name, root, adir = _folder(Path(raw))
        source = "folder"
    else:
        raise ValueError(f"aircraft = {raw!r} is unknown: choose one of {', '.join(AIRCRAFT)}, jsbsim:NAME "
                         "(a JSBSim library model), a JSBSim aircraft folder, or a .toml description")
    from .identify import identify_cached

    engines = [d for d in (adir / name / "Engines", root / "engine") if d.is_dir()]
    ident = identify_cached(name, root, adir, altitude_m, label=raw, engine_dirs=engines)
    spec = replace(ident.spec(), name=name)
    return AircraftModel(name, source, spec, root, adir, tow or DEFAULT_TOWPOINT_B_M, ident)


REIDENTIFY_M = 100.0
"""A foreign model is identified again at the default orbit's altitude when it is this far off."""


def prepare_flight(text: str, *, cable, drogue, limit_margin: float = 0.05, towpoint_b_m=None,
                   identify_altitude_m=None, radius_m=None, omega_rad_s=None, altitude_m=None,
                   drogue_altitude_m: float = 0.0) -> AircraftModel:
    """Make a foreign ``--aircraft`` flyable by the flight code, which looks aircraft up by name.

    Identified at the default orbit's altitude (first at the drogue's + 0.8 L, again at the
    orbit's when more than ``REIDENTIFY_M`` away; at ``identify_altitude_m`` when given); its
    spec registered (``specs.register_aircraft``), its airframe identified at the orbit and its
    model wrapped with the tow forces (``identified_airframe``) and registered
    (``airframes.register_airframe``). A preset is returned as it is.
    """
    from ..specs import register_aircraft
    from .airframes import register_airframe
    from .orbit_plan import default_orbit

    h0 = identify_altitude_m or altitude_m or (drogue_altitude_m + 0.8 * cable.length_m)
    model = resolve_aircraft(text, h0, towpoint_b_m)
    if model.source == "preset":
        return model
    register_aircraft(model.spec)
    if radius_m is None or omega_rad_s is None:
        orb = default_orbit(model.name, limit_margin, cable, drogue)
        h = orb["altitude_m"]
        if model.identification is not None and identify_altitude_m is None and abs(h - h0) > REIDENTIFY_M:
            model = resolve_aircraft(text, round(h / 50.0) * 50.0, towpoint_b_m)
            register_aircraft(model.spec)
            orb = default_orbit(model.name, limit_margin, cable, drogue)
        h, r, w = orb["altitude_m"], orb["radius_m"], orb["omega_rad_s"]
    else:
        h, r, w = altitude_m or h0, radius_m, omega_rad_s
    if model.source == "description":
        from .description import read_description, spec_and_airframe

        fr = spec_and_airframe(read_description(Path(text)), towpoint_b_m)[1]
        register_airframe(fr, Path(model.root), Path(model.aircraft_dir))
        return model
    register_airframe(_flight_airframe(model, h, r, w), Path(model.root), _wrapped_dir(model))
    return model


def _flight_airframe(model: AircraftModel, altitude_m: float, radius_m: float, omega_rad_s: float):
    from ..trim import trim_turn
    from .identified_airframe import identify_airframe
    from .jsbsim_fdm import JSBSimProbe

    if model.identification.facts.get("engines") != 1:
        raise ValueError(f"aircraft = {model.name!r} has {model.identification.facts.get('engines')} engines: "
                         "simulate flies single-engine foreign models only so far (trim and optimize take it)")
    probe = JSBSimProbe(model.name, model.root, model.aircraft_dir)
    probe.facts()
    ac, v = model.spec, radius_m * omega_rad_s
    t_full = ac.power_max_w / v if ac.power_limited else ac.thrust_max_n
    ratio = trim_turn(ac, radius_m, omega_rad_s, altitude_m).thrust_n / t_full
    return identify_airframe(probe, ac, model.identification, altitude_m, v, model.towpoint_b_m, ratio)


def _wrapped_dir(model: AircraftModel) -> Path:
    from .identified_airframe import wrap_model
    from .identify import cache_dir

    try:
        return wrap_model(model.name, model.aircraft_dir, model.identification.facts["cg_in"], model.towpoint_b_m,
                          cache_dir() / "wrapped")
    except OSError as exc:
        raise ValueError(f"aircraft = {model.name!r}: cannot write its tow-hooked copy under {cache_dir()} "
                         f"({exc.strerror}); set XDG_CACHE_HOME to a writable folder") from None
