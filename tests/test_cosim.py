"""The JSBSim + lumped-mass cable co-simulation (issue 5): applied force, steady start, wind, divergence.

Truth: the cable's own top-segment tension (the force JSBSim applies must equal it in magnitude
and direction), the rotating-frame cable equilibrium and the point-mass turn at the flown orbit
(a flight from the steady start must stay there), the calm-air code path (a zero wind must change
nothing), and physics signs (a wind carries the drogue downwind). Short cable discretisation
(n = 50) and short flights keep the file fast; the 600 s acceptance flights are in docs/flight.md.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from flighttow.cli import main
from flighttow.flight.orbit_plan import cable_start
from flighttow.equilibrium import solve_equilibrium
from flighttow.flight.autopilot import OrbitCommand
from flighttow.flight.cable_load import CableTow
from flighttow.flight.cosim import FlightSetup, fly, steady_values, towpoint_state, wind_from
from flighttow.flight.record import FlightRecord
from flighttow.specs import CableSpec, DrogueSpec, aircraft

# flighttow optimize --aircraft light with the 5 % limit margin (simulate's default orbit)
LIGHT_R, LIGHT_W = 229.107, 0.232558
N = 50


def _light(n=N, duration=60.0, **setup_kw):
    ac = aircraft("light")
    cable = CableSpec(n_masses=n)
    drogue = DrogueSpec()
    eq, off = cable_start(ac, cable, drogue, LIGHT_R, LIGHT_W, 0.0)
    cmd = OrbitCommand((0.0, 0.0), LIGHT_R, eq.towpoint_altitude_m - off[2], LIGHT_W * LIGHT_R, 1)
    return ac, cable, drogue, eq, FlightSetup(ac, cmd, duration_s=duration, **setup_kw)


@pytest.fixture(scope="module")
def steady_flight():
    """60 s of the light aircraft from the steady start, with the applied forces monitored."""
    ac, cable, drogue, eq, setup = _light()
    load = CableTow(eq, setup.orbit.centre_enu_m, 1)
    samples = []
    prev = {}

    def monitor(fdm, st, applied):
        # JSBSim's total external force (body axes) rotated to ENU with the state's attitude
        f_jsb = st.c_enu_b @ fdm.external_force_b_n()
        # the cable's top segment at the end of the previous step (which produced ``applied``)
        if prev:
            top_dir = load.integ.pos[-1] - prev["towpoint"]
            samples.append((applied.copy(), f_jsb, load.integ.tensions_n[-1], top_dir / np.linalg.norm(top_dir)))
        prev["towpoint"] = towpoint_state(st, fdm.towpoint_b_m)[0]

    rec = fly(setup, load, progress=False, monitor=monitor)
    return ac, cable, drogue, eq, setup, load, rec, samples


def test_applied_force_is_the_cable_top_tension(steady_flight):
    """JSBSim's forces/fb{x,y,z}-external-lbs, rotated body -> ENU, equal the cable's pull in
    magnitude and direction: the tension of the top segment along it (towards the top mass)."""
    *_, samples = steady_flight
    assert len(samples) > 3000
    applied = np.array([s[0] for s in samples])
    f_jsb = np.array([s[1] for s in samples])
    t_top = np.array([s[2] for s in samples])
    u_top = np.array([s[3] for s in samples])
    mag = np.linalg.norm(applied, axis=1)
    assert np.all(mag > 100.0)
    # what JSBSim applied = what the loop handed it (measured 2e-7: the LOCAL frame at write time
    # vs the aircraft's position one step later)
    assert np.max(np.linalg.norm(f_jsb - applied, axis=1) / mag) < 1e-5
    # = the cable's top tension along the top segment (mean over the step vs its last substep)
    assert np.max(np.abs(mag - t_top) / t_top) < 0.01
    cosang = np.einsum("ij,ij->i", applied, u_top) / mag
    assert np.degrees(np.arccos(np.clip(cosang.min(), -1, 1))) < 0.5


def test_steady_start_stays_steady(steady_flight):
    """60 s from the steady start: radius 1 %, tension 3 %, drogue radius 10 % of the cable
    equilibrium at the flown tow-point orbit (the simulate validation, shortened)."""
    ac, cable, drogue, eq, setup, load, rec, _ = steady_flight
    cmd = setup.orbit
    t_from = 10.0
    sv = steady_values(rec, t_from)
    sel = rec.t_s >= t_from
    r = np.hypot(rec.pos_enu_m[sel, 0], rec.pos_enu_m[sel, 1])
    assert np.max(np.abs(r - cmd.radius_m)) < 0.01 * cmd.radius_m
    assert np.max(np.abs(rec.airspeed_m_s[sel] - cmd.airspeed_m_s)) < 0.5
    assert np.max(np.abs(rec.pos_enu_m[sel, 2] - cmd.altitude_m)) < 5.0
    tp = rec.towpoint_enu_m[sel]
    r_tp = float(np.mean(np.hypot(tp[:, 0], tp[:, 1])))
    eqf = solve_equilibrium(cable, drogue, r_tp, sv["omega_rad_s"], eq.drogue_altitude_m)
    tension = np.linalg.norm(rec.tow_force_enu_n[sel], axis=1)
    assert np.max(np.abs(tension - eqf.top_tension_n)) < 0.03 * eqf.top_tension_n
    rd = np.hypot(rec.drogue_enu_m[sel, 0], rec.drogue_enu_m[sel, 1])
    assert abs(np.mean(rd) - eqf.drogue_radius_m) < 0.10 * eqf.drogue_radius_m
    assert abs(np.mean(rec.drogue_enu_m[sel, 2]) - eqf.drogue_altitude_m) < 10.0


def test_zero_wind_changes_nothing():
    """The wind code path with a zero wind (JSBSim's wind written every step, the autopilot's
    drift-angle terms, the cable's wind) gives the calm-air record to round-off."""
    recs = []
    for wind in (None, (0.0, 0.0, 0.0)):
        ac, cable, drogue, eq, setup = _light(duration=20.0, wind_enu_m_s=wind)
        kw = {} if wind is None else {"wind_enu_m_s": wind, "wind_shear_exponent": 0.0}
        recs.append(fly(setup, CableTow(eq, setup.orbit.centre_enu_m, 1, **kw), progress=False))
    a, b = recs
    assert a.n_samples == b.n_samples
    assert np.max(np.abs(a.pos_enu_m - b.pos_enu_m)) < 1e-6
    assert np.max(np.abs(a.tow_force_enu_n - b.tow_force_enu_n)) < 1e-5
    assert np.max(np.abs(a.drogue_enu_m - b.drogue_enu_m)) < 1e-6
    assert np.max(np.abs(a.bank_wind_rad - b.bank_wind_rad)) < 1e-9
    assert np.max(np.abs(a.throttle - b.throttle)) < 1e-9


def test_wind_from_is_meteorological():
    """From the west = blowing east; from 0 deg = blowing south."""
    assert np.allclose(wind_from(5.0, 270.0), (5.0, 0.0, 0.0), atol=1e-12)
    assert np.allclose(wind_from(5.0, 0.0), (0.0, -5.0, 0.0), atol=1e-12)


def test_steady_wind_carries_the_drogue_downwind():
    """5 m/s from 200 deg (towards 20 deg): the drogue's mean position moves downwind, everything
    stays finite, the aircraft keeps the ground circle (2 %) and its airspeed (1 m/s)."""
    wind = wind_from(5.0, 200.0)
    ac, cable, drogue, eq, setup = _light(duration=60.0, wind_enu_m_s=wind)
    load = CableTow(eq, setup.orbit.centre_enu_m, 1, wind_enu_m_s=wind)
    rec = fly(setup, load, progress=False)
    for arr in (rec.pos_enu_m, rec.drogue_enu_m, rec.tow_force_enu_n, rec.airspeed_m_s, rec.bank_wind_rad):
        assert np.all(np.isfinite(arr))
    u = np.array(wind[:2]) / 5.0
    sel = rec.t_s >= 30.0
    d = rec.drogue_enu_m[sel, :2].mean(axis=0)
    downwind, crosswind = float(d @ u), float(d[0] * -u[1] + d[1] * u[0])
    assert downwind > 50.0  # calm: 1.8 m from the centre
    assert abs(crosswind) < 0.3 * downwind
    # the drogue moves downwind, so it is still going: later means are further out
    sel2 = rec.t_s >= 50.0
    assert float(rec.drogue_enu_m[sel2, :2].mean(axis=0) @ u) > downwind
    sel = rec.t_s >= 20.0
    r = np.hypot(rec.pos_enu_m[sel, 0], rec.pos_enu_m[sel, 1])
    assert np.max(np.abs(r - setup.orbit.radius_m)) < 0.02 * setup.orbit.radius_m
    assert np.max(np.abs(rec.airspeed_m_s[sel] - setup.orbit.airspeed_m_s)) < 1.0
    # the ground speed really varies around the orbit by about twice the wind
    vg = np.hypot(rec.vel_enu_m_s[sel, 0], rec.vel_enu_m_s[sel, 1])
    assert vg.max() - vg.min() == pytest.approx(10.0, abs=2.0)


def test_cable_beyond_its_strength_stops_with_partial_record(tmp_path, capsys):
    """A 0.15 mm cable on the light aircraft's orbit is far beyond its strength (99 N against 57 N):
    simulate stops at once saying what (the cable broke, tension vs strength) and when, exits 1,
    writes the partial record. (The 0.2 mm cable used before issue 12 pulls 99.8 N against its
    100.5 N: only the paper lumping's 5 % excess at n = 20 had put it over.)"""
    code = main(["simulate", "--aircraft", "light", "--radius", str(LIGHT_R), "--omega", str(LIGHT_W),
                 "--diameter-mm", "0.15", "--masses", "20", "--duration", "30", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 1
    assert "broke" in err and "breaking strength" in err and "t = " in err
    assert "flight_partial.npz" in err
    rec = FlightRecord.load(tmp_path / "flight_partial.npz")
    assert rec.n_samples >= 1
    assert np.all(np.isfinite(rec.pos_enu_m))


def test_simulate_wind_json(tmp_path, capsys):
    """simulate in wind: the table reports the drogue's excursion (offset, downwind part, radius of
    its path) and the aircraft's deviations; the cable/trim quantities have no prediction."""
    code = main(["simulate", "--aircraft", "light", "--radius", str(LIGHT_R), "--omega", str(LIGHT_W),
                 "--masses", "20", "--duration", "40", "--wind-speed", "4", "--wind-from-deg", "90",
                 "--out", str(tmp_path), "--json"])
    out = capsys.readouterr().out
    assert code == 0
    res = json.loads(out)
    w, d = res["wind"], res["drogue"]
    assert w["speed_m_s"] == pytest.approx(4.0) and w["from_deg"] == pytest.approx(90.0)
    for k in ("radius_dev_max_m", "altitude_dev_max_m", "airspeed_dev_max_m_s", "groundspeed_min_m_s", "tension_max_n"):
        assert math.isfinite(w[k])
    assert d["offset_downwind_m"] > 10.0  # from the east: downwind is west
    assert d["offset_from_centre_m"] >= d["offset_downwind_m"] - 1e-9
    assert d["excursion_radius_m"] > 0.0
    assert res["steady"]["drogue_radius_m"]["predicted"] is None
    assert res["steady"]["orbit_radius_m"]["predicted"] == pytest.approx(LIGHT_R)
