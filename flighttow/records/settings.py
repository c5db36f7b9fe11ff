"""Run settings carried inside a record: the cable, drogue and lumped-mass model that was flown.

A flight's settings are a flat, generic key/value set (``str -> float | int | str``) so that new
model options (e.g. a lumping scheme or an integrator) are one more key. ``cable_settings``
builds the set from the specs; ``specs_from_settings`` rebuilds the specs, with any value the
user gave explicitly taking precedence.

In a tlog each pair is one STATUSTEXT message (severity DEBUG, text ``ft:KEY=VALUE``, at most 50
characters; floats written with ``repr``, so they round-trip exactly), sent once at the start of
the telemetry. A standard reader shows or ignores them; ``records.mavlink.extract_track`` collects
them into ``GeoTrack.settings`` and ``flighttow replay`` uses them unless the cable options are
given. STATUSTEXT was chosen over PARAM_VALUE because a ground station merges unsolicited
PARAM_VALUEs into the autopilot's parameter list.

Test: tests/test_record_settings.py (the text round trip, and ``simulate --tlog`` then ``replay``
reproducing the flown tension and drogue path without cable options).
"""

from __future__ import annotations

import math

PREFIX = "ft:"
"""Start of a STATUSTEXT that carries a flighttow setting."""

MAX_TEXT = 50
"""STATUSTEXT text length in MAVLink (characters)."""


def cable_settings(cable, drogue, **extra) -> dict:
    """The settings of a flight with ``cable`` (``CableSpec``) and ``drogue`` (``DrogueSpec``).

    ``extra`` adds further keys (e.g. ``lumping="uniform"``); None values are left out.
    """
    out = {
        "length_m": float(cable.length_m),
        "diameter_m": float(cable.diameter_m),
        "masses": int(cable.n_masses),
        "material": str(cable.material.name),
        "drogue_mass_kg": float(drogue.mass_kg),
        "drogue_cda_m2": float(drogue.cda_m2),
    }
    out.update({k: v for k, v in extra.items() if v is not None})
    return out


def encode_texts(settings: dict) -> list[str]:
    """One ``ft:KEY=VALUE`` text per setting (ValueError if one is longer than STATUSTEXT allows)."""
    texts = []
    for key, value in settings.items():
        if isinstance(value, float):
            if not math.isfinite(value):
                continue
            value = repr(value)
        text = f"{PREFIX}{key}={value}"
        if len(text) > MAX_TEXT or "=" in str(key):
            raise ValueError(f"setting {key!r} = {value!r} does not fit a STATUSTEXT ({MAX_TEXT} characters)")
        texts.append(text)
    return texts


def _value(text: str):
    """int, then float, else the string itself."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def decode_text(text) -> tuple[str, object] | None:
    """(key, value) of a settings text, None for any other STATUSTEXT."""
    if isinstance(text, bytes):
        text = text.decode("utf-8", errors="replace")
    text = str(text).rstrip("\x00")
    if not text.startswith(PREFIX) or "=" not in text:
        return None
    key, value = text[len(PREFIX):].split("=", 1)
    return key, _value(value)


CABLE_OPTIONS = {"length": "length_m", "diameter_mm": "diameter_m", "masses": "masses", "material": "material",
                 "drogue_mass": "drogue_mass_kg", "drogue_cda": "drogue_cda_m2"}
"""Command option (argparse dest) -> settings key."""

BASELINE = {"length": 3000.0, "diameter_mm": 1.0, "masses": 200, "material": "spectra",
            "drogue_mass": 10.0, "drogue_cda": 2.0}
"""The paper's baseline, for options neither given nor in the record."""


def cable_option_values(args, settings: dict) -> tuple[dict, list[str]]:
    """The cable options' values: given ones as typed, else the record's settings, else the baseline.

    ``args`` holds None for an option not given. Returns (values by option dest, the dests taken
    from the record).
    """
    values, used = {}, []
    for dest, key in CABLE_OPTIONS.items():
        given = getattr(args, dest, None)
        if given is not None:
            values[dest] = given
        elif key in settings:
            v = settings[key]
            values[dest] = v * 1e3 if dest == "diameter_mm" else v
            used.append(dest)
        else:
            values[dest] = BASELINE[dest]
    return values, used


def specs_from_values(values: dict):
    """(CableSpec, DrogueSpec) of option values (``cable_option_values``), range-checked by option
    name with the commands' own checks (``specs.check_cable_options``)."""
    from ..specs import CableSpec, DrogueSpec, check_cable_options, check_range, material

    length, d_mm, n = check_cable_options(values["length"], values["diameter_mm"], values["masses"])
    cable = CableSpec(length_m=length, diameter_m=d_mm * 1e-3, n_masses=n, material=material(values["material"]))
    drogue = DrogueSpec(mass_kg=check_range("drogue-mass", values["drogue_mass"], 0, 1e5, unit="kg"),
                        cda_m2=check_range("drogue-cda", values["drogue_cda"], 0, 1e3, unit="m^2"))
    return cable, drogue


def describe(cable, drogue) -> str:
    """One line naming the cable and drogue (for tables)."""
    return (f"{cable.length_m:g} m x {cable.diameter_m * 1e3:.4g} mm {cable.material.name}, {cable.n_masses} masses; "
            f"drogue {drogue.mass_kg:g} kg, CdA {drogue.cda_m2:g} m^2")
