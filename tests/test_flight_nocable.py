"""Closed-loop JSBSim flights without the cable (issue 4 acceptance).

Truth: the commanded orbit, and the coordinated turn at the flown orbit (tan mu = V^2/(g r),
or with a tow force the point-mass trim's Eq. 43); the bank limit of the preset.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from flighttow.flight.autopilot import OrbitCommand
from flighttow.flight.cosim import ConstantTow, FlightSetup, fly, steady_values
from flighttow.specs import aircraft
from flighttow.trim import trim_turn
from flighttow.units import G0

ORBITS = {"orion": (501.71, 0.2120, 1921.2), "light": (229.17, 0.2327, 2868.6), "fighter": (608.07, 0.1926, 1505.6)}


def _cmd(name, radius_scale=1.0):
    r, w, h = ORBITS[name]
    return OrbitCommand((0.0, 0.0), r * radius_scale, h, w * r, 1)


def _after_two_orbits(rec, t0=0.0, omega=None):
    omega = rec.commanded["omega_rad_s"] if omega is None else omega
    return rec.t_s >= t0 + 2 * 2 * math.pi / omega


@pytest.mark.slow
@pytest.mark.parametrize("name", ["orion", "light", "fighter"])
def test_default_orbit_300s(name):
    """300 s at the default orbit: radius 1 %, altitude 3 m, airspeed 0.5 m/s, mu 0.75 deg."""
    ac = aircraft(name)
    cmd = _cmd(name)
    rec = fly(FlightSetup(ac, cmd, duration_s=300.0), progress=False)
    sel = _after_two_orbits(rec)
    p = rec.pos_enu_m[sel]
    r = np.hypot(p[:, 0], p[:, 1])
    assert np.max(np.abs(r - cmd.radius_m)) < 0.01 * cmd.radius_m
    assert np.max(np.abs(p[:, 2] - cmd.altitude_m)) < 3.0
    assert np.max(np.abs(rec.airspeed_m_s[sel] - cmd.airspeed_m_s)) < 0.5
    sv = steady_values(rec)
    coordinated = math.atan(sv["groundspeed_m_s"] ** 2 / (G0 * sv["orbit_radius_m"]))
    assert math.degrees(abs(sv["bank_wind_rad"] - coordinated)) < 0.75
    # zero-side-force coordination: the lift vector alone turns the aircraft, so much closer
    assert math.degrees(abs(sv["bank_wind_rad"] - coordinated)) < 0.15
    # the Euler roll is larger than mu in a turn at this alpha (reported beside it)
    assert sv["roll_rad"] > sv["bank_wind_rad"]
    # thrust agrees with the point-mass drag at the flown orbit
    tt = trim_turn(ac, sv["orbit_radius_m"], sv["omega_rad_s"], sv["altitude_m"])
    assert sv["thrust_n"] == pytest.approx(tt.thrust_n, rel=0.03)
    assert math.degrees(abs(sv["alpha_rad"] - tt.alpha_rad)) < 0.3


@pytest.mark.slow
@pytest.mark.parametrize("name", ["orion", "light", "fighter"])
def test_radius_step_captured_within_two_orbits(name):
    """+10 % radius step at t = 20 s: within 1 % after two orbits, |mu| never above the bank limit."""
    ac = aircraft(name)
    c0 = _cmd(name)
    c1 = _cmd(name, 1.1)
    t_step = 20.0
    done = []

    def schedule(t):
        if t >= t_step and not done:
            done.append(True)
            return c1
        return None

    w1 = c1.omega_rad_s
    t_end = t_step + 2 * 2 * math.pi / w1 + 10.0
    rec = fly(FlightSetup(ac, c0, duration_s=t_end), schedule=schedule, progress=False)
    sel = rec.t_s >= t_step + 2 * 2 * math.pi / w1
    r = np.hypot(rec.pos_enu_m[sel, 0], rec.pos_enu_m[sel, 1])
    assert np.max(np.abs(r - c1.radius_m)) < 0.01 * c1.radius_m
    assert np.max(np.abs(rec.bank_wind_rad)) <= ac.bank_max_rad
    # it really moved: the new radius is 10 % out
    assert np.mean(r) == pytest.approx(1.1 * c0.radius_m, rel=0.005)


@pytest.mark.slow
def test_constant_downward_tow_force_feedforward():
    """A constant 5 %-of-weight downward pull: mu equals Eq. 43's atan(m V^2/r / (m g + F))."""
    name = "light"
    ac = aircraft(name)
    cmd = _cmd(name)
    f_down = 0.05 * ac.mass_kg * G0
    rec = fly(FlightSetup(ac, cmd, duration_s=150.0), ConstantTow((0.0, 0.0, -f_down)), progress=False)
    sv = steady_values(rec)
    assert abs(sv["orbit_radius_m"] - cmd.radius_m) < 0.01 * cmd.radius_m
    tt = trim_turn(ac, sv["orbit_radius_m"], sv["omega_rad_s"], sv["altitude_m"], (0.0, 0.0, f_down))
    no_tow = math.atan(sv["groundspeed_m_s"] ** 2 / (G0 * sv["orbit_radius_m"]))
    assert math.degrees(abs(sv["bank_wind_rad"] - tt.bank_rad)) < 0.75
    assert tt.bank_rad < no_tow - math.radians(1.0)  # the pull really changes the bank
    assert np.max(np.abs(rec.pos_enu_m[rec.t_s > 60, 2] - cmd.altitude_m)) < 3.0


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "flighttow.cli", "simulate", *args], capture_output=True, text=True)


def test_cli_refuses_bank_above_limit():
    """V^2/(g r) beyond tan 70 deg: exit 2, message names the bank limit."""
    res = _cli("--aircraft", "fighter", "--no-cable", "--radius", "300", "--omega", "0.4", "--altitude", "1500")
    assert res.returncode == 2
    assert "bank limit" in res.stderr


def test_cli_refuses_speed_below_stall():
    res = _cli("--aircraft", "light", "--no-cable", "--radius", "400", "--omega", "0.08", "--altitude", "2000")
    assert res.returncode == 2
    assert "stall" in res.stderr


def test_cli_refuses_bad_wind_options(capsys):
    """Wind options out of range: exit 2, the message names the option (no flight is started)."""
    from flighttow.cli import main

    base = ["simulate", "--aircraft", "light", "--no-cable", "--radius", "229.17", "--omega", "0.2327", "--altitude", "2868.6"]
    assert main(base + ["--wind-speed", "-1"]) == 2
    assert "wind-speed" in capsys.readouterr().err
    assert main(base + ["--wind-from-deg", "400"]) == 2
    assert "wind-from-deg" in capsys.readouterr().err
    assert main(base + ["--turbulence", "--turbulence-severity", "extreme"]) == 2
    assert "turbulence-severity" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_simulate_json(tmp_path):
    """The JSON contract of simulate --no-cable (short flight at an explicit orbit)."""
    r, w, h = ORBITS["light"]
    res = _cli("--aircraft", "light", "--no-cable", "--duration", "80", "--radius", str(r), "--omega", str(w),
               "--altitude", str(h), "--out", str(tmp_path), "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    for k in ("aircraft", "duration_s", "wall_s", "realtime_factor", "commanded", "steady"):
        assert k in out
    for k in ("radius_m", "omega_rad_s", "altitude_m", "airspeed_m_s", "diameter_mm", "drogue_altitude_m"):
        assert k in out["commanded"]
    for k in ("orbit_radius_m", "omega_rad_s", "altitude_m", "airspeed_m_s", "bank_deg", "roll_deg", "alpha_deg",
              "tow_tension_n", "drogue_radius_m", "drogue_altitude_m"):
        assert set(out["steady"][k]) == {"flown", "predicted"}
    s = out["steady"]
    assert abs(s["bank_deg"]["flown"] - s["bank_deg"]["predicted"]) < 0.75
    assert abs(s["orbit_radius_m"]["flown"] - r) < 0.01 * r
    assert (tmp_path / "flight.npz").exists()
    assert len(list(tmp_path.glob("*.png"))) == 4


@pytest.mark.slow
def test_power_limited_speed_priority():
    """The paper's exact light-aircraft optimum (margin 0) plus a 6 %-of-weight downward pull
    needs more thrust power than the 300 hp: full throttle, the speed is held with pitch, and
    the aircraft sinks at the energy balance's rate hdot = (P_max - P_required) / (m g)."""
    ac = aircraft("light")
    r, w, h = 213.92, 0.2459, 2884.9  # flighttow optimize --aircraft light (margin 0)
    f_down = 0.06 * ac.mass_kg * G0
    rec = fly(FlightSetup(ac, OrbitCommand((0.0, 0.0), r, h, w * r, 1), duration_s=150.0),
              ConstantTow((0.0, 0.0, -f_down)), progress=False)
    sel = rec.t_s > 60.0
    # full power: the propeller's thrust power at full throttle is P_max at the design point and within
    # 2 % of it at this orbit's speed (its wastegate makes the top of the throttle law flat, so the
    # autopilot's throttle need not reach 1 for it)
    assert np.min(rec.thrust_n[sel] * rec.airspeed_m_s[sel]) > 0.98 * ac.power_max_w
    assert np.max(np.abs(rec.airspeed_m_s[sel] - w * r)) < 0.5
    sv = steady_values(rec, 60.0)
    tt = trim_turn(ac, sv["orbit_radius_m"], sv["omega_rad_s"], sv["altitude_m"], (0.0, 0.0, f_down))
    # energy balance with the thrust power delivered (the propeller's full-throttle power varies with
    # speed, and the throttle law's flat top leaves the autopilot a percent short of full; the sink is
    # a small difference of large powers)
    p_avail = float(np.mean(rec.thrust_n[sel] * rec.airspeed_m_s[sel]))
    sink_pred = (p_avail - tt.power_w) / (ac.mass_kg * G0)
    assert sink_pred < -0.1
    assert np.mean(rec.vel_enu_m_s[sel, 2]) == pytest.approx(sink_pred, rel=0.15)
    assert abs(sv["orbit_radius_m"] - r) < 0.01 * r


def test_leaving_the_envelope_raises_with_the_partial_record():
    """Commanded below the ground limit: SimulationError names the cause and carries the record."""
    from flighttow.errors import SimulationError

    ac = aircraft("fighter")
    r, w, _ = ORBITS["fighter"]
    low = OrbitCommand((0.0, 0.0), r, 50.0, w * r, 1)
    start = OrbitCommand((0.0, 0.0), r, 300.0, w * r, 1)
    with pytest.raises(SimulationError, match="altitude") as exc:
        fly(FlightSetup(ac, start, duration_s=120.0), schedule=lambda t: low if t > 1.0 else None, progress=False)
    rec = exc.value.partial
    assert rec is not None and rec.n_samples > 10
    assert rec.pos_enu_m[-1, 2] < 120.0
    assert np.all(np.isfinite(rec.pos_enu_m))
