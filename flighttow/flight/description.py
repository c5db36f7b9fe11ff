"""An aircraft described in TOML, and the JSBSim model generated from it.

A user without a JSBSim model describes the point-mass aircraft (the paper's Sec. IV.B numbers)
and picks the class whose stability and control derivatives, inertia radii and stall shape the
flyable model borrows (``flighttow.flight.airframes``: ``light`` single, ``orion`` transport,
``fighter``)::

    name = "tug"                 # letters, digits, _ and -
    class = "light"              # light | orion | fighter (default light)
    mass_kg = 1500.0
    span_m = 11.0
    area_m2 = 16.0
    cd0 = 0.025
    power_max_w = 150000.0       # thrust power F_t V available (propeller) ... or
    # thrust_max_n = 20000.0     # ... thrust available (jet): exactly one of the two
    oswald_e = 0.85              # optional (0.9): K = 4 / (3 pi e AR), paper Eq. 46
    cl_max = 1.2                 # optional (1.1)
    bank_max_deg = 65.0          # optional (70)
    load_factor_max = 3.5        # optional (4)
    length_m = 8.0               # optional (the class's length scaled by span)
    towpoint_b_m = [-0.5, 0.0, 0.5]   # optional (the class's, scaled by length)

The point-mass parameters are the description's (source ``description``, nothing identified);
the JSBSim model is written by ``aircraft_gen`` into the cache folder
(``identify.cache_dir() / "models"``), so the same equations as the presets' hold
(tests/test_identify.py checks the generated model against the description).
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import replace
from pathlib import Path

from ..specs import AircraftSpec, check_range
from ..units import DEG
from .airframes import AIRFRAMES

REQUIRED = ("name", "mass_kg", "span_m", "area_m2", "cd0")
RANGES = {  # field: (low, high, low open)
    "mass_kg": (0.0, 1e6, True), "span_m": (0.0, 200.0, True), "area_m2": (0.0, 2000.0, True),
    "cd0": (0.0, 0.5, True), "power_max_w": (0.0, 1e9, True), "thrust_max_n": (0.0, 1e7, True),
    "oswald_e": (0.0, 1.0, True), "cl_max": (0.0, 5.0, True), "bank_max_deg": (0.0, 89.9, True),
    "load_factor_max": (1.0, 20.0, True), "length_m": (0.0, 200.0, True),
}


def read_description(path: Path) -> dict:
    """The checked fields of a description (ValueError names the file and the field)."""
    where = f"aircraft description {str(path)!r}"
    try:
        d = tomllib.loads(Path(path).read_text())
    except OSError as exc:
        raise ValueError(f"{where}: cannot read it ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{where}: not valid TOML ({exc})") from None
    for k in REQUIRED:
        if k not in d:
            raise ValueError(f"{where}: missing field {k!r} (required: {', '.join(REQUIRED)}, and power_max_w or thrust_max_n)")
    unknown = set(d) - set(REQUIRED) - set(RANGES) - {"class", "towpoint_b_m"}
    if unknown:
        raise ValueError(f"{where}: unknown field(s) {', '.join(sorted(unknown))}")
    if not re.fullmatch(r"[A-Za-z0-9_-]{1,40}", str(d["name"])):
        raise ValueError(f"{where}: name = {d['name']!r} must be 1-40 letters, digits, _ or -")
    if ("power_max_w" in d) == ("thrust_max_n" in d):
        raise ValueError(f"{where}: give exactly one of power_max_w (propeller) or thrust_max_n (jet)")
    for k, (lo, hi, lo_open) in RANGES.items():
        if k in d:
            try:
                d[k] = check_range(k, d[k], lo, hi, lo_open=lo_open)
            except ValueError as exc:
                raise ValueError(f"{where}: {exc}") from None
    cls = str(d.get("class", "light"))
    if cls not in AIRFRAMES:
        raise ValueError(f"{where}: class = {cls!r} is unknown: choose one of {', '.join(AIRFRAMES)}")
    tow = d.get("towpoint_b_m")
    if tow is not None and (len(tow) != 3 or not all(isinstance(c, (int, float)) and math.isfinite(c) for c in tow)):
        raise ValueError(f"{where}: towpoint_b_m = {tow!r} must be three numbers [x, y, z] in metres")
    d["class"] = cls
    return d


def spec_and_airframe(d: dict, towpoint_b_m=None):
    """(AircraftSpec, Airframe) of a checked description."""
    ac = AircraftSpec(
        name=str(d["name"]), mass_kg=d["mass_kg"], span_m=d["span_m"], area_m2=d["area_m2"], cd0=d["cd0"],
        power_max_w=d.get("power_max_w"), thrust_max_n=d.get("thrust_max_n"), oswald_e=d.get("oswald_e", 0.9),
        cl_max=d.get("cl_max", 1.1), bank_max_rad=d.get("bank_max_deg", 70.0) * DEG,
        load_factor_max=d.get("load_factor_max", 4.0), notes="from a TOML description",
    )
    base = AIRFRAMES[d["class"]]
    base_span = {"orion": 30.37, "light": 9.0, "fighter": 11.43}[d["class"]]
    length = d.get("length_m", base.length_m * ac.span_m / base_span)
    scale = length / base.length_m
    tow = towpoint_b_m or d.get("towpoint_b_m") or tuple(c * scale for c in base.towpoint_b_m)
    if base.cl_linear_end <= ac.cl_max:  # the model's stall stays above the usable C_Lmax
        base = replace(base, cl_linear_end=ac.cl_max + 0.1, cl_stall=ac.cl_max + 0.3)
    fr = replace(base, name=ac.name, length_m=length, towpoint_b_m=tuple(float(c) for c in tow),
                 notes=f"generated from a TOML description ({d['class']} class derivatives)",
                 engine_kind="turbine", engines_y_m=(0.0,))  # the thrust schedule: its P_max holds at any orbit
    return ac, fr


def model_from_description(path: Path, towpoint_b_m=None):
    """The ``AircraftModel`` of a description, its JSBSim model written into the cache folder."""
    from .aircraft_gen import model_files
    from .aircraft_source import AircraftModel
    from .identify import cache_dir

    d = read_description(path)
    ac, fr = spec_and_airframe(d, towpoint_b_m)
    root = cache_dir() / "models"
    for p, text in model_files(ac.name, root / "aircraft", ac, fr).items():
        try:
            if not p.is_file() or p.read_text() != text:
                p.parent.mkdir(parents=True, exist_ok=True)
                p.write_text(text)
        except OSError as exc:
            raise ValueError(f"aircraft description {str(path)!r}: cannot write its JSBSim model to {p.parent} "
                             f"({exc.strerror}); set XDG_CACHE_HOME to a writable folder") from None
    return AircraftModel(ac.name, "description", ac, root, root / "aircraft", fr.towpoint_b_m, None)
