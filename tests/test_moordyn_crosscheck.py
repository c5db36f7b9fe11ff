"""Cross-check of the whirled cable against MoorDyn v2 (an independent lumped-mass code).

Case both codes can express: the light-aircraft baseline cable (L = 3000 m, d = 1.27 mm, Spectra)
behind a towpoint on the 213.78 m circle at 0.246 rad/s, with the aerodynamics reduced to
constant normal and tangential drag (C_n = 1.2, C_t = 0.038, no lift, no Mach effects) in air of
uniform density 1.225 kg/m^3: flighttow's ``drag_law="constant"``. Two tips: the 10 kg / 2 m^2
drogue (a MoorDyn free point with mass and C_D A) and the bare cable (DrogueSpec(0, 0)). The
MoorDyn input (the case shifted below z = 0, ``WtrDnsty`` = air, ``CdAx`` = C_t / pi, buoyancy
cancelled) is written by ``scripts/moordyn_case.py``; see its docstring for the mapping.

MoorDyn (RK4, 1.9 ms, n = 200 segments, the towpoint moved on the circle every step) starts from
flighttow's equilibrium and runs 100 s; its steady values are means over the last two orbits.
They are compared with flighttow's rotating-frame equilibrium.

The discretisations differ, and the test quantifies it rather than hiding it:

* MoorDyn lumps half a segment at each end node and takes each node's drag over the two adjacent
  half-segments with the chord tangent (a centred, nearly n-independent scheme: its top force is
  137.42 N at n = 200 and 137.27 N at n = 400 with the drogue).
* flighttow follows the paper: every node carries a full segment's mass and the drag of the
  segment below, evaluated at the node's (upper-end) velocity; the drogue node no cable drag.
  That lumping is first order in 1 / n: its top tension is 144.57 N at n = 200, 138.97 N at 800,
  138.08 N at 1600 (Richardson limit 137.18 N), i.e. 5.4 % high at n = 200 for this case (13 %
  for the bare cable, whose tip radius is 11 % high).
* So the 2 % criterion is applied to the converged flighttow values (Richardson extrapolation
  from n = 800 and 1600, first order) against MoorDyn at n = 200 — measured agreement 0.2-0.3 %
  in the force at the towpoint and 1.3 % in the tip's orbit radius (the slowest modes, time
  constants ~1 min, still drift the tip's orbit centre 0.3 m off the axis after 100 s, so the
  radius is taken about the tip's mean position over whole orbits; see docs/bench.md). At equal
  n = 200 the tip radius agrees within 2 % with the drogue, and the top tension differs by the
  flighttow lumping error quoted above (checked to stay below 20 %).

* Issue 12: flighttow's centred lumping (``lumping="centred"``, MoorDyn's own lumping) at the same
  n = 200 is asserted within 1 % of MoorDyn's force at the towpoint (measured 137.17 vs 137.41 N
  with the drogue, 43.89 vs 44.05 N bare) and within 2 m in tip depth.

Also measured (not asserted): the MoorDyn coupled point moves as position + velocity x time
within a coupling step, so coupling every 20 ms (not every internal step) kicks the undamped
axial waves every 20 ms and shifts MoorDyn's mean top tension by +1 % (n = 200) to -4 % (n = 400).
"""

from __future__ import annotations

import importlib.util
import os
import sys

import numpy as np
import pytest

from flighttow.specs import CableSpec, DrogueSpec, material

moordyn = pytest.importorskip("moordyn", reason="moordyn (MoorDyn v2, the optional 'bench' extra) is not installed")

_SCRIPTS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts")
_spec = importlib.util.spec_from_file_location("moordyn_case", os.path.join(_SCRIPTS, "moordyn_case.py"))
moordyn_case = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("moordyn_case", moordyn_case)
_spec.loader.exec_module(moordyn_case)

RADIUS_M = 213.78
OMEGA_RAD_S = 0.246
N_MOORDYN = 200
RUN_S = 100.0
TOL = 0.02


def _case(drogue: DrogueSpec) -> "moordyn_case.MoorDynCase":
    cable = CableSpec(length_m=3000.0, diameter_m=1.27e-3, n_masses=N_MOORDYN, material=material("spectra"))
    return moordyn_case.MoorDynCase(
        cable, drogue, RADIUS_M, OMEGA_RAD_S, cn=1.2, ct=0.038, rho_kg_m3=1.225, dt_s=1.9e-3, scheme="RK4"
    )


def _converged_flighttow(case) -> dict:
    """flighttow's equilibrium at n = 800 and 1600 and the first-order Richardson limit."""
    e1 = moordyn_case.flighttow_equilibrium(case, 800)
    e2 = moordyn_case.flighttow_equilibrium(case, 1600)
    return {
        "top_tension_n": 2.0 * e2.top_tension_n - e1.top_tension_n,
        "drogue_radius_m": 2.0 * e2.drogue_radius_m - e1.drogue_radius_m,
        "drogue_z_m": 2.0 * (e2.positions_rot_m[0, 2] - moordyn_case.shift_z_m(case, e2))
        - (e1.positions_rot_m[0, 2] - moordyn_case.shift_z_m(case, e1)),
    }


@pytest.mark.slow
@pytest.mark.parametrize(
    "drogue",
    [DrogueSpec(mass_kg=10.0, cda_m2=2.0), DrogueSpec(mass_kg=0.0, cda_m2=0.0)],
    ids=["drogue-10kg-2m2", "bare-cable"],
)
def test_whirled_cable_matches_moordyn(drogue):
    case = _case(drogue)
    eq = moordyn_case.flighttow_equilibrium(case)  # flighttow at the same n = 200
    assert eq.residual < 1e-8
    nodes, vel = moordyn_case.flighttow_start(case)
    run = moordyn_case.run_tow(case, RUN_S, initial_nodes_m=nodes, initial_velocities_m_s=vel, coupling_s=case.dt_s)
    md = run.steady(OMEGA_RAD_S, orbits=2.0)
    ref = _converged_flighttow(case)
    print(f"\n{drogue}: MoorDyn n={N_MOORDYN} {md}\n  flighttow n={N_MOORDYN}: radius {eq.drogue_radius_m:.4f} m, "
          f"top tension {eq.top_tension_n:.3f} N; converged (n -> inf): {ref}")

    # steady: the top tension settles within a few seconds of the start
    assert md["top_tension_spread_n"] < 0.005 * md["towpoint_force_n"]

    # MoorDyn (n = 200) against converged flighttow: within 2 %
    assert md["towpoint_force_n"] == pytest.approx(ref["top_tension_n"], rel=TOL)
    assert md["drogue_orbit_radius_m"] == pytest.approx(ref["drogue_radius_m"], rel=TOL)
    # the tip depth below the towpoint (2.7-2.9 km), far tighter than 2 %
    assert md["drogue_z_m"] == pytest.approx(ref["drogue_z_m"], abs=2.0)

    # at equal n the tip radius still agrees where the tip is massive; the top tension differs
    # by flighttow's first-order lumping error (5 % with the drogue, 13 % bare; module docstring)
    if drogue.mass_kg > 0:
        assert md["drogue_orbit_radius_m"] == pytest.approx(eq.drogue_radius_m, rel=TOL)
    assert abs(eq.top_tension_n / md["towpoint_force_n"] - 1.0) < 0.20

    # issue 12: flighttow's centred lumping (MoorDyn's mass and drag lumping) at the same n = 200
    # gives the force at the towpoint within 1 % of MoorDyn's, and the tip's depth within 2 m
    ec = moordyn_case.flighttow_equilibrium(case, lumping="centred")
    print(f"  flighttow centred n={N_MOORDYN}: radius {ec.drogue_radius_m:.4f} m, top tension {ec.top_tension_n:.3f} N")
    assert ec.top_tension_n == pytest.approx(md["towpoint_force_n"], rel=0.01)
    depth_c = ec.positions_rot_m[0, 2] - moordyn_case.shift_z_m(case, ec)
    assert depth_c == pytest.approx(md["drogue_z_m"], abs=2.0)


def test_moordyn_input_maps_the_drag_law():
    """Smoke test of the input writer, paired with the physics test above: the coefficients that
    carry the mapping (Cd = C_n, CdAx = C_t / pi, WtrDnsty = air) appear in the file."""
    case = _case(DrogueSpec(10.0, 2.0))
    text = case.input_text()
    cable_row = next(line for line in text.splitlines() if line.startswith("cable "))
    cols = cable_row.split()
    assert float(cols[6]) == pytest.approx(1.2)
    assert float(cols[8]) == pytest.approx(0.038 / np.pi)
    assert "1.225  WtrDnsty" in text
    # buoyancy cancelled: net line weight per length = rho_c A g
    rc = case.cable.material.density_kg_m3
    assert case.gravity_m_s2 * (rc - case.rho_kg_m3) == pytest.approx(rc * 9.80665)
