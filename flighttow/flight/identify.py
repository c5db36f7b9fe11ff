"""Point-mass parameters identified from a JSBSim model itself (any model, not only flighttow's).

The point-mass trim (flighttow.trim, paper Eqs. 40-46) needs m, S, b, the lift curve
C_L = C_L_alpha (alpha - alpha_0) with its usable maximum, the polar C_D = C_D0 + K C_L^2 and
the thrust power P = F_t V (propeller aircraft) or thrust T (jet) available. For a JSBSim
model flighttow did not write, they are measured from JSBSim at the orbit's altitude h:

* mass, inertia, S, b, c: as JSBSim loaded them (``JSBSimProbe.facts``);
* trim sweep: JSBSim's full trim in straight and level flight at h, at the speeds of
  C_L = W / (q S) from 0.1 to 2.4 in steps of 0.05 (``TRIM_CL``; stopped after three failures in a
  row once four have converged: past the stall). Each trim gives alpha and
  C_L, C_D from JSBSim's own wind-axis aerodynamic forces over q S (elevator and trim drag
  included, as the aircraft flies);
* lift curve: least squares line C_L = C_L_alpha (alpha - alpha_0) over the linear range,
  grown from the lowest 60 % of the trimmed C_L while every point lies within 2 %
  (``LINEAR_TOL``) of the line and the local slope between neighbouring trims stays above
  93 % of the line's (``SLOPE_BREAK``: a rounded stall stays within 2 % of the line for a while
  past its break); its end is reported as ``cl_linear_end``; the usable C_Lmax
  is the largest trimmed C_L before the local slope between neighbouring trims falls below
  half the linear slope (the stall's onset), the peak C_L the largest trimmed at all;
* polar: least squares C_D = C_D0 + K C_L^2 over the trims up to the usable C_Lmax;
* propulsion: full throttle (mixture at the best of ``MIXTURES`` for piston engines) with the
  rigid body held at (h, V, alpha) level while the engines run 10 s to steady state, at five
  speeds from 1.2 to 1.8 times the 1-g speed of the usable C_Lmax (the orbit speeds, a steep
  turn at C_L <= C_Lmax). Both a constant thrust power P = F_t V and a constant thrust T are
  fitted. An aircraft whose propellers are constant-speed (engine 0's blade angle moves by more
  than ``BLADE_MOVES_DEG`` over the band) is power-limited (its engines deliver their shaft power
  at the governed rpm, T = eta P_shaft / V); otherwise the smaller relative rms residual decides
  (a fixed-pitch propeller, whose rpm and power rise with speed: the c172p's thrust is the more
  constant; a turbine on a propeller-like schedule; a jet). A propeller's thrust power is not constant
  with speed (its efficiency eta(J) falls at low advance ratio, where the blade reaches its
  pitch stop: the orion gives 9.3 MW at 71 m/s, 14.7 MW at 107 m/s), so when the caller knows
  the orbit's airspeed (``airspeed_m_s``) the value is the full-throttle one at that speed and
  the band's spread is its residual.

Every parameter carries ``fit_residual``: the rms deviation of the data from the fit (absolute
for C_L and C_D, relative for thrust or power) and the range it was fitted over. Results are
cached as JSON under the user's cache folder (``$XDG_CACHE_HOME/flighttow`` or
``~/.cache/flighttow``), keyed by the SHA-256 of the model's XML files and the altitude, so a
second run is instant, offline and needs no write access to the model's folder.

Test (tests/test_identify.py): the three built-in models identified as if they were foreign give
back the presets that generated them (lift slope, C_D0, K, power or thrust; see the README).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..atmosphere import isa
from ..specs import AircraftSpec
from ..units import G0
from .jsbsim_fdm import JSBSimProbe

IDENTIFY_VERSION = 4
"""Bumped whenever the method changes, so stale cache entries are not reused."""
TRIM_CL = tuple(np.round(np.arange(0.10, 2.4001, 0.05), 4))
LINEAR_TOL = 0.02
SLOPE_BREAK = 0.93
MIXTURES = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5)
SPEED_BAND = (1.2, 1.8)
BLADE_MOVES_DEG = 0.5
"""A propeller whose blade angle moves more than this over the band is constant-speed (power-limited)."""


@dataclass(frozen=True)
class Fit:
    """One identified parameter: value (SI), rms residual of its fit, the range fitted over."""

    value: float
    fit_residual: float
    fitted_over: str
    unit: str = ""

    def as_dict(self) -> dict:
        """JSON form (the contract's ``value`` and ``fit_residual``, plus range and unit)."""
        return {"value": self.value, "fit_residual": self.fit_residual, "fitted_over": self.fitted_over, "unit": self.unit}


@dataclass(frozen=True)
class Identification:
    """The identified point-mass model of one JSBSim aircraft at one altitude."""

    name: str
    altitude_m: float
    model_hash: str
    power_limited: bool
    params: dict
    facts: dict = field(default_factory=dict)
    trims: list = field(default_factory=list)
    thrust_samples: list = field(default_factory=list)

    def spec(self, **limits) -> AircraftSpec:
        """The AircraftSpec of the identified values (bank and load-factor limits: the defaults)."""
        p = {k: v.value for k, v in self.params.items()}
        power = p["power_available_w"] if self.power_limited else None
        thrust = None if self.power_limited else p["thrust_available_n"]
        ac = AircraftSpec(
            name=self.name, mass_kg=p["mass_kg"], span_m=p["span_m"], area_m2=p["area_m2"], cd0=p["cd0"],
            power_max_w=power, thrust_max_n=thrust, alpha0_rad=p["alpha0_rad"], cl_max=p["cl_max_usable"],
            cl_alpha_per_rad=p["cl_alpha_per_rad"], k_value=p["k_induced"],
            notes=f"identified from JSBSim at {self.altitude_m:.0f} m (flighttow.flight.identify)",
        )
        return replace(ac, **limits) if limits else ac

    def as_dict(self) -> dict:
        """JSON form: ``identified`` {parameter: {value, fit_residual, ...}} and the facts."""
        return {"altitude_m": self.altitude_m, "model_hash": self.model_hash, "power_limited": self.power_limited,
                "identified": {k: v.as_dict() for k, v in self.params.items()}, "facts": dict(self.facts)}


def _line_fit(x, y):
    """Least squares y = a x + b; returns (a, b, rms residual)."""
    a, b = np.polyfit(x, y, 1)
    return float(a), float(b), float(np.sqrt(np.mean((y - (a * x + b)) ** 2)))


def fit_lift_curve(alpha_rad, cl):
    """Linear range and usable maximum of a trimmed lift curve (module docstring); a dict of the fit."""
    order = np.argsort(cl)
    a, c = np.asarray(alpha_rad, float)[order], np.asarray(cl, float)[order]
    if len(c) < 3:
        raise ValueError("fewer than 3 trimmed points: no lift curve")
    n = max(3, int(np.sum(c <= 0.6 * c.max())))
    for _ in range(4):
        slope, icpt, _res = _line_fit(a[:n], c[:n])
        ok = np.abs(c - (slope * a + icpt)) <= LINEAR_TOL * np.maximum(np.abs(c), 0.3)
        k = n
        while k < len(c) and ok[k]:
            k += 1
        if k == n:
            break
        n = k
    slope, icpt, res = _line_fit(a[:n], c[:n])
    # the line also ends where the local slope between neighbouring trims drops (a rounded stall can
    # stay within LINEAR_TOL of the line well past its break)
    n0 = max(3, int(np.sum(c <= 0.6 * c.max())))
    k = next((k for k in range(n0, n) if (c[k] - c[k - 1]) < SLOPE_BREAK * slope * (a[k] - a[k - 1])), n)
    if k < n:
        n = k
        slope, icpt, res = _line_fit(a[:n], c[:n])
    # usable maximum: last trim before the local slope falls below half the linear one (or alpha turns back)
    u = n
    while u < len(c) and (a[u] - a[u - 1]) > 0 and (c[u] - c[u - 1]) / (a[u] - a[u - 1]) >= 0.5 * slope:
        u += 1
    return {"cl_alpha": slope, "alpha0": -icpt / slope, "residual": res, "n": n, "n_usable": u,
            "cl_usable": float(c[u - 1]), "cl_linear_end": float(c[n - 1]),
            "cl_min": float(c[0]), "cl_peak": float(c.max()), "alpha_lo": float(a[:n].min()), "alpha_hi": float(a[:n].max())}


def fit_polar(cl, cd):
    """Least squares C_D = C_D0 + K C_L^2; returns (C_D0, K, rms residual of C_D)."""
    k, cd0, res = _line_fit(np.asarray(cl, float) ** 2, np.asarray(cd, float))
    return cd0, k, res


def _trim_sweep(probe: JSBSimProbe, h: float, weight_n: float, area_m2: float, mixture: float) -> list:
    rho = float(isa(h)[2])
    out, misses = [], 0
    for c in TRIM_CL:
        v = math.sqrt(2.0 * weight_n / (rho * area_m2 * c))
        t = probe.level_trim(h, v, mixture)
        # a converged trim at the speed asked (JSBSim's trim does not change the speed)
        if t is not None and abs(t["airspeed_m_s"] - v) < 0.01 * v and t["cl"] > 0:
            out.append(t)
            misses = 0
        else:
            misses += 1
            if len(out) >= 4 and misses >= 3:  # past the stall: the rest would fail too
                break
    return out


def _best_mixture(probe: JSBSimProbe, h: float, v: float) -> float:
    """The mixture of ``MIXTURES`` that gives the most thrust at full throttle (pistons; 1 otherwise)."""
    best, mix = -math.inf, 1.0
    for m in MIXTURES:
        t = probe.held_full_throttle(h, v, 0.05, settle_s=4.0, mixture=m)
        if t > best * (1 + 1e-6):
            best, mix = t, m
    return mix


def _full_throttle_thrust(probe, h, v, lift, weight_n, area_m2, mixture) -> float:
    cl = weight_n / (0.5 * float(isa(h)[2]) * v * v * area_m2)
    return probe.held_full_throttle(h, float(v), lift["alpha0"] + cl / lift["cl_alpha"], mixture=mixture)


def _blade_deg(probe) -> float:
    """Engine 0's propeller blade angle after a held run (NaN without a propeller)."""
    try:
        return float(probe.fdm["propulsion/engine[0]/blade-angle"])
    except KeyError:
        return math.nan


def _propulsion(probe, h, v_s, lift, weight_n, area_m2, mixture, airspeed_m_s=None):
    speeds = np.linspace(SPEED_BAND[0] * v_s, SPEED_BAND[1] * v_s, 5)
    samples, blades = [], []
    for v in speeds:
        samples.append({"airspeed_m_s": float(v), "thrust_n": _full_throttle_thrust(probe, h, v, lift, weight_n, area_m2, mixture)})
        blades.append(_blade_deg(probe))
        if math.isfinite(blades[-1]):  # the cache's JSON holds no NaN
            samples[-1]["blade_deg"] = blades[-1]
    blades = np.array(blades)
    t = np.array([s["thrust_n"] for s in samples])
    p = t * speeds
    rel_p = float(np.sqrt(np.mean((p / p.mean() - 1.0) ** 2))) if p.mean() > 0 else math.inf
    rel_t = float(np.sqrt(np.mean((t / t.mean() - 1.0) ** 2))) if t.mean() > 0 else math.inf
    over = f"{speeds[0]:.1f}-{speeds[-1]:.1f} m/s at {h:.0f} m, full throttle"
    if t.max() <= 0:
        raise ValueError("no thrust at full throttle at the orbit speeds")
    # a constant-speed propeller (its blade angle moves with speed) takes the engine's shaft power at
    # every speed: power-limited whatever its efficiency does; otherwise the more constant fit decides
    constant_speed = probe.propeller_driven() and bool(np.all(np.isfinite(blades))) and np.ptp(blades) > BLADE_MOVES_DEG
    power_limited = constant_speed or rel_p <= rel_t
    if airspeed_m_s is not None:  # at the orbit's airspeed; the band's spread is the residual
        v = float(airspeed_m_s)
        tv = _full_throttle_thrust(probe, h, v, lift, weight_n, area_m2, mixture)
        samples.append({"airspeed_m_s": v, "thrust_n": float(tv)})
        at = f"at {v:.1f} m/s and {h:.0f} m, full throttle (residual: the spread over {over})"
        return power_limited, (Fit(float(tv * v), rel_p, at, "W") if power_limited else Fit(float(tv), rel_t, at, "N")), samples
    if power_limited:
        return True, Fit(float(p.mean()), rel_p, over, "W"), samples
    return False, Fit(float(t.mean()), rel_t, over, "N"), samples


def identify(name: str, root, aircraft_dir=None, altitude_m: float = 2000.0, label: str | None = None,
             model_hash: str = "", airspeed_m_s: float | None = None) -> Identification:
    """Identify the point-mass model of JSBSim model ``name`` at ``altitude_m`` (module docstring).

    ``airspeed_m_s`` (optional): the orbit's airspeed, when known; the power or thrust available
    is then the full-throttle value at that speed (a propeller's thrust power varies with speed).

    ValueError (one line, naming the model) when the model cannot fly a towed orbit: no engine,
    no wing, no level trim at the altitude, or no thrust.
    """
    label = label or name
    probe = JSBSimProbe(name, root, aircraft_dir)
    facts = probe.facts()
    h = float(altitude_m)
    if facts["engines"] == 0:
        raise ValueError(f"aircraft = {label!r} has no engine (a glider, a balloon or an unpowered entry vehicle): it cannot hold a towed orbit")
    if facts["area_m2"] <= 0 or facts["mass_kg"] <= 0:
        raise ValueError(f"aircraft = {label!r} has no wing area or no mass: not an aeroplane JSBSim can trim")
    w, s = facts["mass_kg"] * G0, facts["area_m2"]
    rho = float(isa(h)[2])
    mixture = _best_mixture(probe, h, math.sqrt(2.0 * w / (rho * s * 0.6)))
    trims = _trim_sweep(probe, h, w, s, mixture)
    if len(trims) < 4:
        raise ValueError(f"aircraft = {label!r} does not trim in straight and level flight at {h:.0f} m "
                         f"({len(trims)} of {len(TRIM_CL)} trims from C_L 0.1 to 2.4 converged): it cannot fly a towed orbit there")
    lift = fit_lift_curve([t["alpha_rad"] for t in trims], [t["cl"] for t in trims])
    lin = sorted(trims, key=lambda t: t["cl"])[: lift["n_usable"]]
    cd0, k, cd_res = fit_polar([t["cl"] for t in lin], [t["cd"] for t in lin])
    v_s = math.sqrt(2.0 * w / (rho * s * lift["cl_usable"]))
    power_limited, prop_fit, samples = _propulsion(probe, h, v_s, lift, w, s, mixture, airspeed_m_s)
    over_cl = f"C_L {lift['cl_min']:.3f}-{lift['cl_linear_end']:.3f} ({lift['n']} level trims at {h:.0f} m)"
    over_cd = f"C_L {lift['cl_min']:.3f}-{lift['cl_usable']:.3f} ({lift['n_usable']} level trims at {h:.0f} m)"
    params = {
        "mass_kg": Fit(facts["mass_kg"], 0.0, "as loaded", "kg"),
        "area_m2": Fit(facts["area_m2"], 0.0, "as loaded", "m^2"),
        "span_m": Fit(facts["span_m"], 0.0, "as loaded", "m"),
        **{k: Fit(facts[k], 0.0, "as loaded (about the CG, body axes)", "kg m^2") for k in ("ixx_kg_m2", "iyy_kg_m2", "izz_kg_m2")},
        "cl_alpha_per_rad": Fit(lift["cl_alpha"], lift["residual"], over_cl, "/rad"),
        "alpha0_rad": Fit(lift["alpha0"], lift["residual"] / lift["cl_alpha"], over_cl, "rad"),
        "cl_max_usable": Fit(lift["cl_usable"], 0.0, "largest trimmed C_L before the lift slope halves"),
        "cl_linear_end": Fit(lift["cl_linear_end"], lift["residual"], f"end of the linear range (within {LINEAR_TOL:.0%})"),
        "cl_peak_trimmed": Fit(lift["cl_peak"], 0.0, f"largest C_L of {len(trims)} level trims"),
        "cd0": Fit(cd0, cd_res, over_cd),
        "k_induced": Fit(k, cd_res, over_cd),
        ("power_available_w" if power_limited else "thrust_available_n"): prop_fit,
    }
    bad = [k for k, f in params.items() if not (math.isfinite(f.value) and math.isfinite(f.fit_residual))]
    if bad or not lift["cl_alpha"] > 0 or not cd0 > 0 or not k > 0:
        raise ValueError(f"aircraft = {label!r}: its level trims at {h:.0f} m give no usable point-mass model "
                         f"(lift slope {lift['cl_alpha']:.3g} /rad, C_D0 {cd0:.3g}, K {k:.3g}{', not finite: ' + ', '.join(bad) if bad else ''})")
    facts["mixture"] = mixture
    return Identification(label, h, model_hash, power_limited, params, facts, trims, samples)


# ---------------------------------------------------------------------------------- cache
def cache_dir() -> Path:
    """``$XDG_CACHE_HOME/flighttow`` or ``~/.cache/flighttow`` (created on first write)."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "flighttow"


def model_hash(model_dir: Path, extra_dirs=()) -> str:
    """SHA-256 over the XML files of a model folder (recursively) and of ``extra_dirs`` (engines)."""
    h = hashlib.sha256(f"identify-v{IDENTIFY_VERSION}".encode())
    for d in (Path(model_dir), *map(Path, extra_dirs)):
        for f in sorted(d.rglob("*.xml")):
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def _from_json(d: dict) -> Identification:
    params = {k: Fit(v["value"], v["fit_residual"], v["fitted_over"], v.get("unit", "")) for k, v in d["identified"].items()}
    return Identification(d["name"], d["altitude_m"], d["model_hash"], d["power_limited"], params, d.get("facts", {}),
                          d.get("trims", []), d.get("thrust_samples", []))


def identify_cached(name: str, root, aircraft_dir=None, altitude_m: float = 2000.0, label: str | None = None,
                    engine_dirs=(), airspeed_m_s: float | None = None) -> Identification:
    """``identify`` through the cache (module docstring); a cache that cannot be written is skipped."""
    adir = Path(aircraft_dir) if aircraft_dir is not None else Path(root) / "aircraft"
    digest = model_hash(adir / name, engine_dirs)
    h = round(float(altitude_m))
    at_v = "" if airspeed_m_s is None else f"-v{float(airspeed_m_s):.2f}"
    path = cache_dir() / f"{name}-{digest[:16]}-h{h}{at_v}.json"
    try:
        d = json.loads(path.read_text())
        if d.get("model_hash") == digest:
            return _from_json(d)
    except (OSError, ValueError, KeyError):
        pass
    ident = identify(name, root, aircraft_dir, h, label, digest, airspeed_m_s)
    d = ident.as_dict() | {"name": ident.name, "trims": ident.trims, "thrust_samples": ident.thrust_samples}
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(d))
        tmp.replace(path)
    except OSError:
        pass
    return ident
