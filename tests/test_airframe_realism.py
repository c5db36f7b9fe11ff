"""Issue 17 models: mass properties against JSBSim's shipped models, I_xz as JSBSim reads it, actuators.

Independent sources: the inertias of JSBSim's shipped models of each class (loaded by JSBSim
itself, lengths from public data), JSBSim's own inertia matrix of the generated model, and the
actuator's response in JSBSim to a step (rate limit and lag are the airframe's numbers).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flighttow.flight.aircraft_gen import ROOT_DIR
from flighttow.flight.airframes import AIRFRAMES, inertia_kg_m2, ixz_kg_m2
from flighttow.specs import AIRCRAFT
from flighttow.units import FT

jsbsim = pytest.importorskip("jsbsim")

SLUG_FT2 = 14.5939029 * FT * FT
CLASS_REFERENCES = {  # shipped model: fuselage length, m (public data; JSBSim's files do not state it)
    "orion": {"C130": 29.79, "DHC6": 15.77, "L410": 14.42},
    "light": {"c172p": 8.28, "pa28": 7.25, "c182": 8.84, "J3Cub": 6.83, "p51d": 9.83},
    "fighter": {"f16": 15.06, "f15": 19.43, "f22": 18.92, "T38": 14.14, "A4": 12.22, "F4N": 19.2},
}


def _radii(fdm, length_m: float) -> tuple:
    m = fdm["inertia/mass-slugs"] * 14.5939029
    b = fdm["metrics/bw-ft"] * FT
    ixx, iyy, izz = (fdm[f"inertia/i{a}-slugs_ft2"] * SLUG_FT2 for a in ("xx", "yy", "zz"))
    return 2 * math.sqrt(ixx / m) / b, 2 * math.sqrt(iyy / m) / length_m, 4 * math.sqrt(izz / m) / (b + length_m)


def _loaded(name: str, root) -> "jsbsim.FGFDMExec":
    f = jsbsim.FGFDMExec(str(root))
    f.set_debug_level(0)
    assert f.load_model(name)
    f["ic/h-sl-ft"], f["ic/vt-fps"] = 3000.0, 200.0
    f.run_ic()
    return f


@pytest.mark.parametrize("name", list(AIRFRAMES))
def test_inertia_triangle_and_class_range(name):
    ac, fr = AIRCRAFT[name], AIRFRAMES[name]
    ixx, iyy, izz = inertia_kg_m2(ac.mass_kg, ac.span_m, fr)
    assert ixx <= iyy + izz and iyy <= ixx + izz and izz <= ixx + iyy
    refs = np.array([_radii(_loaded(n, jsbsim.get_default_root_dir()), length)
                     for n, length in CLASS_REFERENCES[name].items()])
    lo, hi = refs.min(axis=0), refs.max(axis=0)
    assert np.all(np.array(fr.radii_of_gyration) >= lo) and np.all(np.array(fr.radii_of_gyration) <= hi), (lo, hi)


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")  # JSBSim's get_J returns numpy.matrix
@pytest.mark.parametrize("name", list(AIRFRAMES))
def test_jsbsim_reads_the_product_of_inertia(name):
    """JSBSim's inertia matrix J has J_13 = -integral(x z dm): the airframe's I_xz with its sign."""
    ac, fr = AIRCRAFT[name], AIRFRAMES[name]
    j = np.array(_loaded(name, ROOT_DIR).get_mass_balance().get_J().tolist()) * SLUG_FT2
    ixx, _, izz = inertia_kg_m2(ac.mass_kg, ac.span_m, fr)
    assert j[0, 0] == pytest.approx(ixx, rel=1e-3) and j[2, 2] == pytest.approx(izz, rel=1e-3)
    assert -j[0, 2] == pytest.approx(ixz_kg_m2(ac.mass_kg, ac.span_m, fr), rel=1e-3)
    assert fr.ixz_ratio > 0


@pytest.mark.parametrize("name", list(AIRFRAMES))
def test_aileron_actuator_rate_limit_and_lag(name):
    """A full aileron step in JSBSim: the surface moves at the rate limit, then settles with the lag."""
    fr = AIRFRAMES[name]
    f = _loaded(name, ROOT_DIR)
    dt = f.get_delta_t()
    f["fcs/aileron-cmd-norm"] = 1.0
    pos = []
    for _ in range(int(round(3.0 / dt))):
        f.run()
        pos.append(f["fcs/left-aileron-pos-rad"])
    pos = np.array(pos)
    rate = np.max(np.diff(pos)) / dt
    assert rate == pytest.approx(fr.surface_rate_rad_s[1], rel=0.02)
    assert pos[-1] == pytest.approx(fr.aileron_max_rad, rel=1e-3)
    # small step: the lag alone (rate limit not reached): 63 % after one time constant
    f["fcs/aileron-cmd-norm"] = 1.0 - 0.01
    start = f["fcs/left-aileron-pos-rad"]
    target = (1.0 - 0.01) * fr.aileron_max_rad
    n_tau = int(round(fr.surface_tau_s / dt))
    for _ in range(n_tau):
        f.run()
    frac = (f["fcs/left-aileron-pos-rad"] - start) / (target - start)
    assert frac == pytest.approx(1.0 - math.exp(-n_tau * dt / fr.surface_tau_s), abs=0.05)
