"""Flying a JSBSim model flighttow did not write: its airframe data identified, its model given a tow hook.

The orbit autopilot (``flighttow.flight.autopilot``) designs its gains and feed-forward from an
``Airframe`` (stability and control derivatives, inertia, control ranges, the lift curve's
usable end). For a foreign model these are measured from JSBSim at the commanded orbit
(altitude h, airspeed V, the alpha of the orbit's C_L) with the rigid body held
(``JSBSimProbe.held_coefficients``, aerodynamic plus propulsive moments at the throttle of
the orbit's point-mass trim), by central differences:

    C_m,alpha = dC_m/dalpha,  static margin = -C_m,alpha / C_L_alpha,  C_m0 = C_m - C_m,alpha alpha
    C_m,q = dC_m/d(q c / 2V),  C_m,de = dC_m/d(elevator command)     (elevator range 1: per command)
    C_l,da, C_l,p = dC_l/d(p b / 2V), C_l,r, C_l,beta, C_l,dr
    C_Y,beta, C_Y,dr,  C_n,beta, C_n,p, C_n,r, C_n,da, C_n,dr

with steps of 0.01 rad in alpha, 0.02 rad in beta, 0.05 rad/s in p, q, r and 0.1 in each
command. The control ranges are set to 1 so each "per radian" derivative is per normalised
command, which is how the autopilot uses them (derivative x range). Inertia: JSBSim's as loaded,
written as radii of gyration with the length set to the span. The throttle law: thrust at
throttle 0, 0.1, ..., 1 (held state at the orbit) normalised by full thrust, inverted by linear
interpolation (``throttle_for``) instead of the built-ins' throttle^2 law.

The model is copied into the cache folder (``identify.cache_dir() / "wrapped"``) with two
external forces added at the tow point, ``tow`` (frame LOCAL) and ``tow_body`` (frame BODY),
as the generated models have them, and its ``<output>`` directives removed (they would write
CSV files and slow stepping). Only single-engine models are flown (the bridge commands one
throttle).

Test: tests/test_identify.py flies jsbsim:c172p and checks the flown orbit against the
point-mass trim and the cable equilibrium at the flown orbit (the closed-loop acceptance).
"""

from __future__ import annotations

import hashlib
import math
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..specs import AircraftSpec
from .airframes import Airframe

STEPS = {"alpha": 0.01, "beta": 0.02, "rate": 0.05, "control": 0.1}


@dataclass(frozen=True)
class IdentifiedAirframe(Airframe):
    """An ``Airframe`` measured from a foreign JSBSim model, with its throttle law and mixture."""

    throttle_table: tuple = ((0.0, 0.0), (1.0, 1.0))  # (throttle, thrust / full thrust)
    mixture: float = 1.0
    targets_class: str = "light"

    def throttle_for(self, ratio: float) -> float:
        """Throttle giving ``ratio`` of the full thrust (the identified law, monotone part)."""
        th = np.array([p[0] for p in self.throttle_table])
        ra = np.maximum.accumulate(np.array([p[1] for p in self.throttle_table]))
        return float(np.interp(min(max(ratio, 0.0), 1.0), ra, th))


def _derivatives(probe, h, v, alpha, facts, throttle) -> dict:
    """Central differences of the held coefficients at the orbit's throttle (module docstring)."""
    b, c = facts["span_m"], facts["chord_m"]

    def at(**kw):
        return probe.held_coefficients(h, v, kw.pop("alpha", alpha), throttle=throttle, **kw)

    def diff(key, lo, hi, step):
        return (hi[key] - lo[key]) / (2.0 * step)

    da, db, dw, du = STEPS["alpha"], STEPS["beta"], STEPS["rate"], STEPS["control"]
    out = {}
    a_lo, a_hi, base = at(alpha=alpha - da), at(alpha=alpha + da), at()
    out["cm_alpha"] = diff("cm", a_lo, a_hi, da)
    out["cm_at_alpha"] = base["cm"]
    b_lo, b_hi = at(beta_rad=-db), at(beta_rad=db)
    for k, name in (("cy", "cy_beta"), ("cl_roll", "cl_beta"), ("cn", "cn_beta")):
        out[name] = diff(k, b_lo, b_hi, db)
    for axis, ref, names in ((0, b, ("cl_p", "cn_p")), (1, c, ("cm_q",)), (2, b, ("cl_r", "cn_r"))):
        rates_lo, rates_hi = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
        rates_lo[axis], rates_hi[axis] = -dw, dw
        lo, hi = at(rates_b_rad_s=tuple(rates_lo)), at(rates_b_rad_s=tuple(rates_hi))
        hat = dw * ref / (2.0 * v)
        for name in names:
            key = {"cl": "cl_roll", "cm": "cm", "cn": "cn"}[name[:2]]
            out[name] = diff(key, lo, hi, hat)
    for axis, names in ((0, (("cm", "cm_de"),)), (1, (("cl_roll", "cl_da"), ("cn", "cn_da"))),
                        (2, (("cy", "cy_dr"), ("cl_roll", "cl_dr"), ("cn", "cn_dr")))):
        lo_c, hi_c = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
        lo_c[axis], hi_c[axis] = -du, du
        lo, hi = at(controls=tuple(lo_c)), at(controls=tuple(hi_c))
        for key, name in names:
            out[name] = diff(key, lo, hi, du)
    return out


def _throttle_table(probe, h, v, alpha, mixture) -> tuple:
    pts = [(t, probe.held_thrust_at_throttle(h, v, alpha, t, mixture=mixture)) for t in np.linspace(0.0, 1.0, 11)]
    full = pts[-1][1]
    if not full > 0:
        raise ValueError("no thrust at full throttle at the orbit")
    return tuple((float(t), float(f / full)) for t, f in pts)


def identify_airframe(probe, ac: AircraftSpec, ident, altitude_m: float, airspeed_m_s: float, towpoint_b_m,
                      thrust_ratio: float = 0.8) -> IdentifiedAirframe:
    """The ``IdentifiedAirframe`` of a foreign model at the orbit (module docstring).

    ``thrust_ratio``: the orbit's thrust over the full thrust (from the point-mass trim); the
    derivatives are taken at that throttle, so C_m0 holds the thrust line's moment at the orbit.
    """
    from ..atmosphere import isa
    from ..units import G0

    facts = ident.facts
    h, v = float(altitude_m), float(airspeed_m_s)
    q = 0.5 * float(isa(h)[2]) * v * v
    cl_orbit = min(1.5 * ac.mass_kg * G0 / (q * ac.area_m2), ac.cl_max)
    alpha = ac.alpha0_rad + cl_orbit / ac.cl_alpha
    table = _throttle_table(probe, h, v, alpha, facts.get("mixture", 1.0))
    ratios = np.maximum.accumulate([p[1] for p in table])
    throttle = float(np.interp(min(max(thrust_ratio, 0.0), 1.0), ratios, [p[0] for p in table]))
    d = _derivatives(probe, h, v, alpha, facts, throttle)
    cma = d["cm_alpha"]
    if not cma < 0:
        raise ValueError(f"aircraft = {ac.name!r} is statically unstable in pitch at the orbit (C_m,alpha = {cma:.3f} /rad): "
                         "the orbit autopilot needs a stable airframe")
    cm0 = d["cm_at_alpha"] - cma * alpha
    m, b = facts["mass_kg"], facts["span_m"]
    ixx, iyy, izz = (max(facts[k], 1e-6 * m * b * b) for k in ("ixx_kg_m2", "iyy_kg_m2", "izz_kg_m2"))
    length = b
    params = ident.params
    return IdentifiedAirframe(
        name=ac.name, length_m=length,
        radii_of_gyration=(2 * math.sqrt(ixx / m) / b, 2 * math.sqrt(iyy / m) / length, 4 * math.sqrt(izz / m) / (b + length)),
        cl_linear_end=ac.cl_max, cl_stall=max(params["cl_peak_trimmed"].value, ac.cl_max + 0.02),
        cl_design=ac.cl_alpha * (cm0 / -cma - ac.alpha0_rad),
        cy_beta=d["cy_beta"], cy_dr=d["cy_dr"], cd_beta=0.0, cl_beta=d["cl_beta"], cl_p=d["cl_p"], cl_r=d["cl_r"],
        cl_da=d["cl_da"], cl_dr=d["cl_dr"], static_margin=-cma / ac.cl_alpha, cm_q=d["cm_q"], cm_alphadot=0.0,
        cm_de=d["cm_de"], cn_beta=d["cn_beta"], cn_p=d["cn_p"], cn_r=d["cn_r"], cn_da=d["cn_da"], cn_dr=d["cn_dr"],
        elevator_max_rad=1.0, aileron_max_rad=1.0, rudder_max_rad=1.0,
        towpoint_b_m=tuple(float(x) for x in towpoint_b_m), v_floor_m_s=0.5 * v,
        notes=f"identified from JSBSim at h {h:.0f} m, V {v:.1f} m/s, throttle {throttle:.2f}", throttle_table=table,
        mixture=float(facts.get("mixture", 1.0)), targets_class="light" if ac.power_limited or m < 5000 else "fighter",
    )


_OUTPUT = re.compile(r"<output\s+[^>]*?(?:/>|>.*?</output>)", re.S)


def tow_forces_xml(location_in) -> str:
    """The two tow forces (LOCAL and BODY frames) at ``location_in`` (structural frame, inches)."""
    x, y, z = (f"{c:.6g}" for c in location_in)
    return "".join(f"""
  <force name="{n}" frame="{frame}" unit="LBS">
   <location unit="IN"> <x>{x}</x> <y>{y}</y> <z>{z}</z> </location>
   <direction> <x>1</x> <y>0</y> <z>0</z> </direction>
  </force>""" for n, frame in (("tow", "LOCAL"), ("tow_body", "BODY")))


def wrap_model(name: str, aircraft_dir: Path, cg_in, towpoint_b_m, out_root: Path) -> Path:
    """Copy ``aircraft_dir/name`` to ``out_root/<hash>/aircraft/name`` with the tow forces; returns that aircraft folder.

    Tow point: CG + offset, the body offset (x fwd, y right, z down, m) written in JSBSim's
    structural frame (x aft, y right, z up, inches).
    """
    src = Path(aircraft_dir) / name
    xml = (src / f"{name}.xml").read_text()
    tx, ty, tz = (float(c) for c in towpoint_b_m)
    loc = (cg_in[0] - tx / 0.0254, cg_in[1] + ty / 0.0254, cg_in[2] - tz / 0.0254)
    forces = tow_forces_xml(loc)
    body = _OUTPUT.sub("", xml)
    if "<external_reactions>" in body:
        body = body.replace("<external_reactions>", "<external_reactions>" + forces, 1)
    elif "<external_reactions/>" in body:
        body = body.replace("<external_reactions/>", f"<external_reactions>{forces}\n </external_reactions>", 1)
    else:
        body = body.replace("</fdm_config>", f" <external_reactions>{forces}\n </external_reactions>\n</fdm_config>", 1)
    key = hashlib.sha256((body + str(src.resolve())).encode()).hexdigest()[:16]
    dest_adir = Path(out_root) / key / "aircraft"
    dest = dest_adir / name
    if not (dest / f"{name}.xml").is_file():
        tmp = dest_adir / f".{name}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.copytree(src, tmp)
        (tmp / f"{name}.xml").write_text(body)
        shutil.rmtree(dest, ignore_errors=True)
        tmp.rename(dest)
    return dest_adir
