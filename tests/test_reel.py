"""The variable-length cable (``flighttow.cable.reel``) and the winch (``flighttow.winch``), issue 13.

Independent references:

* at constant length the reeling cable is the implicit integrator (``ImplicitCableIntegrator``)
  step for step;
* mass: the node masses plus the towpoint's share equal (length out, integrated here from the
  commanded rates) x mass per length + drogue, to 1e-12, at every step of a deploy-and-retrieve run;
* momentum: at every node insertion and every payout the nodes' momentum changes by exactly the
  mass added to them times the winch's exit velocity (the towpoint's velocity plus the payout
  speed back along the cable: 55 m/s behind a towpoint at 60 m/s paying out at 5 m/s);
* quasi-static truth: paid out slowly behind a straight-flying towpoint, the top tension and the
  drogue's trail match ``straight_tow``'s steady state for the current length (2 %); reeled in
  slowly on the orbit, the drogue radius and top tension match ``equilibrium`` (5 %, 2 %);
* the winch limits against hand calculations.
"""

from __future__ import annotations

import numpy as np
import pytest

from flighttow.cable.implicit import ImplicitCableIntegrator
from flighttow.cable.model import CableModel, hanging_positions
from flighttow.cable.reel import ReelingCable, reel_layout
from flighttow.equilibrium import solve_equilibrium
from flighttow.reel_tow import reel_in_on_orbit
from flighttow.specs import CableSpec, DrogueSpec
from flighttow.tow import CircularTowpoint

V_STRAIGHT = 60.0
H_STRAIGHT = 1000.0


def _straight(t):
    return np.array([V_STRAIGHT * t, 0.0, H_STRAIGHT]), np.array([V_STRAIGHT, 0.0, 0.0])


def _trailing(model, length_m):
    """A straight cable trailing horizontally behind the towpoint at t = 0, moving with it."""
    seg = reel_layout(model, length_m)
    below = np.cumsum(seg[::-1])[::-1]  # unstretched distance from each node up to the towpoint
    pos = _straight(0.0)[0] - np.outer(below, [1.0, 0.0, 0.0])
    return pos, np.tile([V_STRAIGHT, 0.0, 0.0], (seg.size, 1))


@pytest.mark.parametrize("lumping", ["centred", "paper"])
def test_constant_length_is_the_implicit_integrator(lumping):
    model = CableModel.from_specs(CableSpec(length_m=600.0, n_masses=40), DrogueSpec(), lumping=lumping)
    tp = CircularTowpoint(300.0, 0.2, 1000.0, 30.0)
    pos = hanging_positions(model, tp.state(0.0)[0])
    ref, reel = ImplicitCableIntegrator(model, pos), ReelingCable(model, pos)
    p0, v0, _ = tp.state(0.0)
    for k in range(1, 301):
        p1, v1, _ = tp.state(0.02 * k)
        f_ref, f_reel = ref.advance(0.02, p0, v0, p1, v1), reel.advance(0.02, p0, v0, p1, v1)
        p0, v0 = p1, v1
    assert np.array_equal(f_ref, f_reel) and np.array_equal(ref.pos, reel.pos)
    assert reel.n_nodes == model.n and reel.length_out_m == pytest.approx(600.0, rel=1e-14)


@pytest.mark.parametrize("lumping", ["centred", "paper"])
def test_mass_and_momentum_in_deploy_and_retrieve(lumping):
    """50 m -> 140 m at 5 m/s, then back to 50 m at 3 m/s, behind a straight-flying towpoint."""
    cable, drogue = CableSpec(length_m=600.0, n_masses=40), DrogueSpec()
    model = CableModel.from_specs(cable, drogue, lumping=lumping)
    reel = ReelingCable(model, *_trailing(model, 50.0), length_out_m=50.0)
    mu = cable.mass_per_length_kg_m
    jumps = []

    def watch(name, v_tow_arg):
        original = getattr(reel, name)

        def wrapped(*args):
            m0, p0 = reel.cable_mass_kg - reel.towpoint_mass_kg, reel.momentum_kg_m_s
            out = original(*args)
            dm, dp = reel.cable_mass_kg - reel.towpoint_mass_kg - m0, reel.momentum_kg_m_s - p0
            jumps.append((name, dm, dp, np.asarray(args[v_tow_arg]), out))
            return out
        setattr(reel, name, wrapped)

    watch("_insert", 1)
    watch("_accrete", 1)
    watch("_remove", 1)
    length, dt, worst = 50.0, 0.02, 0.0
    p0, v0 = _straight(0.0)
    rates = [5.0] * 900 + [-3.0] * 1500
    for k, rate in enumerate(rates, start=1):
        p1, v1 = _straight(k * dt)
        reel.advance(dt, p0, v0, p1, v1, rate)
        length += rate * dt
        p0, v0 = p1, v1
        worst = max(worst, abs(reel.cable_mass_kg / (length * mu + drogue.mass_kg) - 1.0))
    assert worst < 1e-12
    assert reel.length_out_m == pytest.approx(50.0, abs=1e-9)
    assert reel.insertions >= 6 and reel.removals >= 6
    inserted = [j for j in jumps if j[0] == "_insert"]
    paid = [j for j in jumps if j[0] == "_accrete" and j[1] > 0]
    assert len(inserted) == reel.insertions and len(paid) == 900
    momentum_scale = reel.cable_mass_kg * V_STRAIGHT  # round-off of the nodes' momentum sum
    for _, dm, dp, v_exit, _ in inserted + paid:
        assert np.abs(dp - dm * v_exit).max() <= 1e-13 * momentum_scale
        # the winch's exit velocity: the towpoint's plus the (stretched) payout speed back along the cable
        rel = v_exit - [V_STRAIGHT, 0.0, 0.0]
        assert 5.0 - 1e-9 <= np.linalg.norm(rel) < 5.0 * 1.1 and rel[0] < -4.9
    if lumping == "centred":
        assert all(j[1] == pytest.approx(0.5 * mu * cable.segment_length_m, rel=1e-9) for j in inserted)
    # a removal: the nodes' momentum lost, less the impulse on the winch, is the mass the towpoint's share
    # gained (-dm) at the towpoint's velocity (the winch's bookkeeping: nothing lost or made)
    removed = [j for j in jumps if j[0] == "_remove"]
    assert len(removed) == reel.removals
    for _, dm, dp, v_tow, impulse in removed:
        assert np.abs(dp + impulse - dm * v_tow).max() <= 1e-13 * momentum_scale


# -- the winch ------------------------------------------------------------------------------------
from flighttow.winch import Winch, WinchLimits  # noqa: E402


def test_winch_speed_and_acceleration():
    """From rest at 1 m/s^2 in 0.5 s steps: 0.5, 1.0, ... up to the 2 m/s limit; length by the trapezoid of rates."""
    w = Winch(WinchLimits(max_speed_m_s=2.0, max_accel_m_s2=1.0, min_length_m=10.0, capacity_m=1000.0), 100.0)
    rates = [w.step(10.0, 100.0, 0.5) for _ in range(6)]
    assert rates == pytest.approx([0.5, 1.0, 1.5, 2.0, 2.0, 2.0])
    assert w.length_m == pytest.approx(100.0 + 0.5 * sum(rates))
    assert w.limit == "speed"


def test_winch_power_limit():
    """Reeling in against 1000 N with 2 kW: at most 2 m/s; against 4000 N, 0.5 m/s."""
    w = Winch(WinchLimits(max_speed_m_s=5.0, max_accel_m_s2=100.0, max_power_w=2000.0), 500.0)
    assert w.step(-5.0, 1000.0, 0.1) == pytest.approx(-2.0)
    assert w.limit == "power"
    assert w.step(-5.0, 4000.0, 0.1) == pytest.approx(-0.5)
    assert w.as_dict()["power_w"] == pytest.approx(2000.0)


def test_winch_brake_slips_and_pays_out():
    """Reeling in at 3 m/s when the pull passes the brake: stops at once, then pays out at a dt per step."""
    w = Winch(WinchLimits(max_speed_m_s=3.0, max_accel_m_s2=2.0, brake_pull_n=5000.0), 500.0, rate_m_s=-3.0)
    assert w.step(-3.0, 4000.0, 0.1) == pytest.approx(-3.0)
    slip = [w.step(-3.0, 6000.0, 0.1) for _ in range(3)]
    assert slip == pytest.approx([0.2, 0.4, 0.6]) and w.slipping and w.limit == "brake"
    assert w.slip_s == pytest.approx(0.3)
    assert w.step(-3.0, 4000.0, 0.1) == pytest.approx(0.4)  # holding again: back by a dt
    assert w.peak_pull_n == 6000.0


def test_winch_stops_at_min_length():
    """5 m/s from 100 m to 10 m at 1 m/s^2: full speed until 12.5 m from the end, then braking for 5 s:
    (90 - 12.5) / 5 + 5 = 20.5 s, ending exactly at 10 m."""
    w = Winch(WinchLimits(max_speed_m_s=5.0, max_accel_m_s2=1.0, min_length_m=10.0), 100.0, rate_m_s=-5.0)
    dt, t = 0.01, 0.0
    while w.length_m > 10.0 and t < 60:
        w.step(-5.0, 100.0, dt)
        t += dt
    assert w.length_m == 10.0 and t == pytest.approx(20.5, abs=0.05)
    assert w.step(-5.0, 100.0, dt) == 0.0 and w.limit == "min_length"


def test_winch_rate_toward_lands_on_target():
    w = Winch(WinchLimits(max_speed_m_s=5.0, max_accel_m_s2=1.0, capacity_m=3000.0), 50.0)
    for _ in range(100000):
        w.step(w.rate_toward(3000.0, 5.0, 0.02), 100.0, 0.02)
        if w.length_m == 3000.0:
            break
    assert w.length_m == 3000.0 and w.rate_toward(3000.0, 5.0, 0.02) == 0.0


@pytest.mark.parametrize("field, value", [("max_speed_m_s", -1.0), ("max_accel_m_s2", float("nan")),
                                          ("brake_pull_n", 0.0), ("max_power_w", -5.0), ("min_length_m", 0.0),
                                          ("capacity_m", 5.0)])
def test_winch_limits_refused(field, value):
    with pytest.raises(ValueError, match=field):
        WinchLimits(**{field: value})


# -- quasi-static truth ---------------------------------------------------------------------------
from flighttow.cable.reel import resample_shape  # noqa: E402
from flighttow.reel_tow import equilibrium_at_altitude  # noqa: E402
from flighttow.straight_tow import solve_straight_model  # noqa: E402

D_LIGHT = 1.27e-3  # the light aircraft's baseline cable (Table 2)


def _straight_ref(length_m, n, airspeed_m_s, height_m):
    spec = CableSpec(length_m=length_m, diameter_m=D_LIGHT, n_masses=max(n, 2))
    return solve_straight_model(CableModel.from_specs(spec, DrogueSpec(), lumping="paper"), airspeed_m_s, height_m)


def _straight_payout(rate_m_s, ref_airspeed_m_s, v=50.0, h=3000.0, dt=0.05, lengths=(150.0, 200.0, 250.0)):
    """Pay out from 100 m at ``rate_m_s`` behind a towpoint flying at v; at each of ``lengths`` the
    (top tension, drogue trail) relative errors against the straight-tow steady state at ``ref_airspeed_m_s``."""
    model = CableModel.from_specs(CableSpec(length_m=3000.0, diameter_m=D_LIGHT, n_masses=200), DrogueSpec(),
                                  lumping="centred")
    seg = reel_layout(model, 100.0)
    start = _straight_ref(100.0, seg.size, v, h)
    pos = resample_shape(start.placed_at((0.0, 0.0, h))[0], (0.0, 0.0, h), seg)
    reel = ReelingCable(model, pos, np.tile([v, 0.0, 0.0], (seg.size, 1)), length_out_m=100.0)
    errors, k, todo = [], 0, list(lengths)
    while todo:
        k += 1
        p0, p1 = np.array([v * (k - 1) * dt, 0.0, h]), np.array([v * k * dt, 0.0, h])
        force = reel.advance(dt, p0, [v, 0.0, 0.0], p1, [v, 0.0, 0.0], rate_m_s)
        if reel.length_out_m >= todo[0] - 1e-9:
            ref = _straight_ref(reel.length_out_m, reel.n_nodes, ref_airspeed_m_s, h)
            errors.append((np.linalg.norm(force) / ref.top_tension_n - 1.0,
                           (p1[0] - reel.pos[0, 0]) / ref.drogue_trail_m - 1.0))
            todo.pop(0)
    return np.array(errors)


def test_slow_payout_in_straight_flight_is_the_straight_tow_steady_state():
    """0.25 m/s at 50 m/s: within 2 % of the steady state at the current length (the drogue, moving
    back at the payout rate, sees 2 r / V = 1 % less dynamic pressure)."""
    err = _straight_payout(0.25, 50.0)
    assert np.abs(err[:, 0]).max() < 0.02 and np.abs(err[:, 1]).max() < 0.02


def test_payout_is_the_steady_state_at_the_material_airspeed():
    """0.5 m/s: the paid-out cable moves through the air at V - r; against that steady state, 0.2 %."""
    err = _straight_payout(0.5, 49.5)
    assert np.abs(err).max() < 0.002


def _orbit_reel_in(final_m, rate_m_s, n_masses=100, dt=0.05, every_m=50.0):
    """Reel in from the light baseline's 3000 m equilibrium (towpoint fixed) at ``rate_m_s``; every
    ``every_m`` the last orbit's mean drogue radius and top tension against the equilibrium at the
    mean length out, relative errors."""
    cable = CableSpec(length_m=3000.0, diameter_m=D_LIGHT, n_masses=n_masses)
    rows, _ = reel_in_on_orbit(cable, DrogueSpec(), 213.78, 0.246, rate_m_s, final_m, step_s=dt, every_m=every_m)
    return np.array([(row["radius_error"], row["tension_error"]) for row in rows])


def test_slow_reel_in_on_the_orbit_is_the_equilibrium_coarse():
    err = _orbit_reel_in(2900.0, 0.25)
    assert np.abs(err[:, 0]).max() < 0.05 and np.abs(err[:, 1]).max() < 0.02


@pytest.mark.slow
def test_slow_reel_in_on_the_orbit_3000_to_2500_m():
    err = _orbit_reel_in(2500.0, 0.25, every_m=100.0)
    assert len(err) == 5
    assert np.abs(err[:, 0]).max() < 0.05 and np.abs(err[:, 1]).max() < 0.02


# -- the tow command with the winch ---------------------------------------------------------------
import json  # noqa: E402

from flighttow.cli import main  # noqa: E402

TOW = ["tow", "--radius", "213.78", "--omega", "0.246", "--diameter-mm", "1.27", "--masses", "20"]


def test_tow_deploys_to_the_equilibrium_of_the_final_length(capsys):
    """100 -> 400 m at 5 m/s, 1 m/s^2: 5 s up to speed, 275 m at 5 m/s, 5 s braking: there at 65 s
    (hand calculation); then the orbit's equilibrium for 400 m (drogue radius 5 %, tension 2 %)."""
    assert main([*TOW, "--length", "100", "--reel-to", "400", "--reel-rate", "5", "--duration", "150",
                 "--start", "equilibrium", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    w = out["winch"]
    assert w["length_out_m"] == 400.0 and w["rate_m_s"] == 0.0 and w["reached_s"] == pytest.approx(65.0, abs=0.1)
    assert out["length_out_m"] == pytest.approx(400.0, abs=1e-6) and w["n_nodes"] == 20
    assert out["drogue_radius_m"] == pytest.approx(out["equilibrium_drogue_radius_m"], rel=0.05)
    assert out["top_tension_n"] == pytest.approx(out["equilibrium_top_tension_n"], rel=0.02)
    assert 0 < w["peak_tension_n"] < w["breaking_tension_n"] and w["peak_pull_n"] >= w["pull_n"]
    # tow's winch defaults are simulate's (docs/winch.md): brake at 80 % of the breaking load, 20 kW, 5 m/s, 1 m/s^2
    lim = w["limits"]
    assert lim["brake_pull_n"] == pytest.approx(0.8 * w["breaking_tension_n"], rel=1e-12)
    assert (lim["max_power_w"], lim["max_speed_m_s"], lim["max_accel_m_s2"], lim["min_length_m"]) == (20000.0, 5.0, 1.0,
                                                                                                       10.0)


@pytest.mark.parametrize("extra, named", [
    (["--reel-rate", "-1"], "reel-rate"), (["--reel-rate", "nan"], "reel-rate"), (["--reel-rate", "inf"], "reel-rate"),
    (["--reel-to", "5"], "reel-to"), (["--reel-to", "5000", "--winch-capacity", "4000"], "reel-to"),
    (["--reel-to", "20", "--winch-min-length", "50"], "reel-to"), (["--winch-max-speed", "-2"], "winch-max-speed"),
    (["--winch-capacity", "5"], "winch-capacity"), (["--reel-to", "400", "--integrator", "explicit"], "integrator"),
])
def test_tow_winch_bad_input(extra, named, capsys):
    code = main([*TOW, "--length", "100", "--duration", "1", *extra, "--json"])
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("flighttow ")]
    assert code == 2 and len(err) == 1 and named in err[0]


def test_payload_pickup_conserves_momentum_and_hangs_its_weight():
    """A 20 kg payload picked up at rest by a hanging cable: the drogue node's momentum is kept
    (inelastic pickup), and once settled the top tension has grown by the payload's weight."""
    from flighttow.units import G0

    cable, drogue = CableSpec(length_m=100.0, n_masses=10), DrogueSpec()
    model = CableModel.from_specs(cable, drogue, aero=False, lumping="centred")
    top = np.array([0.0, 0.0, 500.0])
    reel = ReelingCable(model, hanging_positions(model, top))
    still = np.zeros(3)
    for _ in range(50):
        reel.advance(0.02, top, still, top, still)
    before, p_before = float(np.linalg.norm(reel.top_force_n)), reel.momentum_kg_m_s
    reel.attach_payload(20.0, 0.5)
    assert np.allclose(reel.momentum_kg_m_s, p_before, rtol=0, atol=1e-12)
    assert reel.cable_mass_kg == pytest.approx(cable.mass_per_length_kg_m * 100.0 + drogue.mass_kg + 20.0, rel=1e-12)
    # The undamped drop rings (aero off: no damping but the integrator's), so the pull's mean over a
    # window also carries the ringing's momentum change: by the momentum balance of the whole
    # cable, dp/dt = -pull - M g z, mean(pull) = -M g z - (p(T) - p(0)) / T exactly.
    for _ in range(1500):
        reel.advance(0.02, top, still, top, still)
    p0, pulls = reel.momentum_kg_m_s.copy(), []
    for _ in range(500):
        pulls.append(reel.advance(0.02, top, still, top, still))
    hung = np.mean(pulls, axis=0) + (reel.momentum_kg_m_s - p0) / (500 * 0.02)
    assert np.allclose(hung, [0.0, 0.0, -reel.cable_mass_kg * G0], rtol=0, atol=1e-9 * reel.cable_mass_kg * G0)
    assert np.linalg.norm(hung) == pytest.approx(before + 20.0 * G0, rel=1e-3)
    assert reel.release_payload() == (20.0, 0.5) and reel.payload_mass_kg == 0.0
    with pytest.raises(ValueError, match="payload mass"):
        reel.attach_payload(0.0)


def test_tow_brake_slips_and_pays_out(capsys):
    """Reel-in commanded with the brake at 100 N under a ~137 N pull: the drum pays out instead,
    accelerating at 1 m/s^2 to 5 m/s: 12.5 m + 10 s x 5 m/s = 62.5 m out in 15 s (hand calculation)."""
    assert main([*TOW, "--length", "3000", "--reel-to", "2900", "--winch-brake-pull", "100", "--winch-capacity", "3100",
                 "--start", "equilibrium", "--duration", "15", "--json"]) == 0
    w = json.loads(capsys.readouterr().out)["winch"]
    # the brake slips from the first step: the winch sees the start state's pull, not 0 N (issue 13 follow-up)
    assert w["slipping"] and w["limit"] == "brake" and w["slip_s"] == pytest.approx(15.0, abs=1e-9)
    assert w["length_out_m"] == pytest.approx(3062.5, abs=0.1) and w["reached_s"] is None
    assert w["pull_n"] > 100.0


# -- node exchanges: the pull on the towpoint stays continuous (issue 13 follow-up) -----------------
def _exchange_jumps(rate_m_s, steps):
    """Light orbit (L_n = 30 m, 0.02 s steps), the towpoint at the 3000 m equilibrium's altitude: reel-in from the
    3000 m equilibrium or payout from the 2940 m one; (largest step-to-step change of the tow-point tension
    within 0.5 s of the first exchange, largest one in the 4 s before it (the steady ripple), mean tension)."""
    r, w, dt, d = 213.78, 0.246, 0.02, 1.27e-3
    eq0 = solve_equilibrium(CableSpec(length_m=3000.0, diameter_m=d, n_masses=100), DrogueSpec(), r, w, 0.0,
                            lumping="centred")
    tp = CircularTowpoint(r, w, eq0.towpoint_altitude_m)
    if rate_m_s < 0:
        reel = ReelingCable(eq0.model, *eq0.inertial_state(0.0))
    else:
        seg = reel_layout(eq0.model, 2940.0)
        eq = equilibrium_at_altitude(CableSpec(length_m=2940.0, diameter_m=d, n_masses=seg.size), DrogueSpec(), r, w,
                                     eq0.towpoint_altitude_m, "centred")
        pos = resample_shape(eq.inertial_state(0.0)[0], tp.state(0.0)[0], seg)
        vel = w * np.column_stack([-pos[:, 1], pos[:, 0], np.zeros(len(pos))])
        reel = ReelingCable(eq0.model, pos, vel, length_out_m=2940.0)
    ten, first = [], None
    for k in range(steps):
        p0, v0, _ = tp.state(k * dt)
        p1, v1, _ = tp.state((k + 1) * dt)
        ten.append(np.linalg.norm(reel.advance(dt, p0, v0, p1, v1, rate_m_s)))
        if first is None and reel.insertions + reel.removals:
            first = k
            break_at = k + 25
        if first is not None and k >= break_at:
            break
    assert first is not None and first > 250, "no exchange after the 5 s settling"
    jump = np.abs(np.diff(ten))
    return jump[first - 2:].max(), jump[first - 200:first - 2].max(), float(np.mean(ten[first - 200:]))


def test_removal_keeps_the_tow_tension_continuous():
    """Reel-in at 1 m/s: the first removal (2988 m) is not visible above the steady step-to-step ripple by more
    than 1 % of the mean tension (138 N). Before the fix the merged chord cut the corner at the removed
    node: 69 N in one step (50 %); the kink-sharing placement and the velocity kept: 0.53 N."""
    exchange, steady, mean = _exchange_jumps(-1.0, 1500)
    assert steady < 0.005 * mean  # the steady ripple, for scale (0.03 N)
    assert exchange - steady < 0.01 * mean


def test_insertion_keeps_the_tow_tension_continuous():
    """Payout at 1 m/s from 2940 m: the first insertion, same criterion (135 N). Before the fix the new node on
    the straight chord swung off it: +-10 N over 0.5 s (7.7 %); bowed off the chord: 0.95 N."""
    exchange, steady, mean = _exchange_jumps(1.0, 2500)
    assert steady < 0.005 * mean
    assert exchange - steady < 0.01 * mean
