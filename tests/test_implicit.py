"""The linearly implicit (ROS2) cable integrator, ``flighttow.cable.implicit`` (issue 12).

Independent references:

* the forces equal ``cable.model.cable_forces`` (a separate kernel) for both lumpings and both
  drag laws, and the analytic Jacobian blocks equal central differences of those forces (the
  springs and the velocity derivatives; the coefficients' Mach dependence is left out by design,
  so the paper law's C is checked to 1e-4);
* the block-tridiagonal factorisation solves the assembled dense system (numpy.linalg.solve);
* the drogue's motion converges at second order to a tight Radau solution (scipy) of the same
  equations (``rhs_inertial``) behind a circular towpoint;
* behind the light baseline's towpoint (n = 50, 120 s) the pull and the drogue path agree with the
  explicit reference integrator (1 % RMS, 0.1 m);
* a cable dropped slack and a cable lying on the ground run without NaN, and the implicit run
  stays with the explicit one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flighttow.cable.implicit import ImplicitCableIntegrator, factor, forces_jacobian, make_integrator, solve
from flighttow.cable.integrate import CableIntegrator
from flighttow.cable.model import CableModel, cable_forces, hanging_positions, pack_state, rhs_inertial
from flighttow.cable.numerics import cable_numerics, default_integrator, default_lumping
from flighttow.equilibrium import solve_equilibrium
from flighttow.specs import CableSpec, DrogueSpec, material
from flighttow.tow import CircularTowpoint, simulate_tow


def _state(lumping, law):
    eq = solve_equilibrium(CableSpec(length_m=90.0, diameter_m=1.27e-3, n_masses=6), DrogueSpec(), 20.0, 0.8,
                           lumping=lumping, drag_law=law)
    rng = np.random.default_rng(1)
    pos, vel = eq.inertial_state(0.3)
    return eq.model, pos + rng.normal(0, 0.01, pos.shape), vel + rng.normal(0, 1.0, vel.shape)


def _forces(model, pos, vel, tow, tow_v, jac=False):
    n = model.n
    p = model.params()
    out = [np.zeros((n, 3)), np.zeros(n), np.zeros(3), np.zeros((n, 3, 3)), np.zeros((n, 3, 3)),
           np.zeros((n, 3, 3)), np.zeros(n)]
    forces_jacobian(pos, vel, tow, tow_v, p[0], np.full(n, model.cable.segment_length_m), *p[2:], *out, jac)
    return out


def _assemble(ks, cd, co, n):
    k_mat, c_mat = np.zeros((3 * n, 3 * n)), np.zeros((3 * n, 3 * n))
    for k in range(n):
        s = slice(3 * k, 3 * k + 3)
        c_mat[s, s] = cd[k]
        k_mat[s, s] -= ks[k] + (ks[k - 1] if k > 0 else 0.0)
        if k + 1 < n:
            t = slice(3 * k + 3, 3 * k + 6)
            c_mat[s, t], c_mat[t, s] = co[k], co[k].T
            k_mat[s, t], k_mat[t, s] = ks[k], ks[k].T
    return k_mat, c_mat


@pytest.mark.parametrize("lumping", ["paper", "centred"])
@pytest.mark.parametrize("law", ["paper", "constant"])
def test_forces_and_jacobian(lumping, law):
    model, pos, vel = _state(lumping, law)
    n = model.n
    tow, tow_v = np.array([20.0, 0.0, 90.0]), np.array([0.1, 16.0, 0.2])
    f, ten, tow_aero, ks, cd, co, _ = _forces(model, pos, vel, tow, tow_v, jac=True)
    ref, ref_t, ref_aero = np.empty((n, 3)), np.empty(n), np.empty(3)
    cable_forces(pos, vel, tow, tow_v, *model.params(), ref, ref_t, ref_aero)
    assert np.max(np.abs(f - ref)) <= 1e-12 * np.max(np.abs(ref))
    assert np.allclose(tow_aero, ref_aero, rtol=1e-12, atol=1e-14)
    k_mat, c_mat = _assemble(ks, cd, co, n)
    k_fd, c_fd = np.zeros_like(k_mat), np.zeros_like(c_mat)
    for j in range(3 * n):
        e = np.zeros(3 * n)
        e[j] = 1e-6
        e = e.reshape(n, 3)
        c_fd[:, j] = ((_forces(model, pos, vel + e, tow, tow_v)[0] - _forces(model, pos, vel - e, tow, tow_v)[0]) / 2e-6).ravel()
        k_fd[:, j] = ((_forces(model, pos + e, vel, tow, tow_v)[0] - _forces(model, pos - e, vel, tow, tow_v)[0]) / 2e-6).ravel()
    assert np.max(np.abs(c_mat - c_fd)) <= (1e-4 if law == "paper" else 1e-6) * np.max(np.abs(c_fd))
    # K holds the springs; the drag's dependence on the segment orientation is left out (< 1e-4 here)
    assert np.max(np.abs(k_mat - k_fd)) <= 1e-4 * np.max(np.abs(k_fd))


def test_block_solver_matches_dense():
    model, pos, vel = _state("centred", "paper")
    n = model.n
    _, _, _, ks, cd, co, kg = _forces(model, pos, vel, np.array([20.0, 0.0, 90.0]), np.zeros(3), jac=True)
    gh = 0.05
    dinv, off = np.empty((n, 3, 3)), np.empty((n, 3, 3))
    factor(model.mass_kg, ks, cd, co, kg, gh, dinv, off)
    k_mat, c_mat = _assemble(ks, cd, co, n)
    a = np.diag(np.repeat(model.mass_kg, 3)) - gh * c_mat - gh**2 * k_mat
    b = np.random.default_rng(2).normal(size=(n, 3))
    x = np.empty((n, 3))
    solve(dinv, off, b, x)
    assert np.allclose(x.ravel(), np.linalg.solve(a, b.ravel()), rtol=1e-10, atol=1e-14)


def _small_tow():
    cable = CableSpec(length_m=60.0, diameter_m=2e-3, n_masses=6, material=material("nylon"))
    model = CableModel.from_specs(cable, DrogueSpec(1.0, 0.2), lumping="centred")
    tp = CircularTowpoint(15.0, 0.8, 70.0, ramp_s=3.0)
    return model, tp, hanging_positions(model, tp.state(0.0)[0])


def test_second_order_against_radau():
    model, tp, pos0 = _small_tow()
    n, t_end = model.n, 4.0

    def f(t, x):
        p, v, _ = tp.state(t)
        return rhs_inertial(model, x, p, v)

    ref = solve_ivp(f, (0.0, t_end), pack_state(pos0, np.zeros_like(pos0)), method="Radau", rtol=1e-10, atol=1e-10)
    drogue_ref = ref.y[:3, -1]
    errors = []
    for h in (0.04, 0.02, 0.01, 0.005):
        integ = ImplicitCableIntegrator(model, pos0, tol_position=1e9, tol_velocity_m_s=1e9)
        for k in range(int(round(t_end / h))):
            integ.advance(h, *tp.state(k * h)[:2], *tp.state((k + 1) * h)[:2])
        errors.append(np.linalg.norm(integ.pos[0] - drogue_ref))
    assert n == 6 and errors[-2] < 0.01
    # second order once asymptotic (the Jacobian reused over steps makes the coarsest step's error
    # smaller, not larger: 0.0123 against 0.0178 m with a fresh one each step, ratio 2.5 to the next)
    assert errors[0] > errors[1] and errors[1] / errors[2] > 3.0 and errors[2] / errors[3] > 3.0, errors


def _run(integ, tp, t_end, h):
    pull, drogue = [], []
    for k in range(int(round(t_end / h))):
        pull.append(np.linalg.norm(integ.advance(h, *tp.state(k * h)[:2], *tp.state((k + 1) * h)[:2])))
        drogue.append(integ.pos[0].copy())
    return np.array(pull), np.array(drogue)


@pytest.mark.slow
def test_tow_agrees_with_explicit():
    eq = solve_equilibrium(CableSpec(diameter_m=1.27e-3, n_masses=50), DrogueSpec(), 213.78, 0.246, lumping="centred")
    tp = CircularTowpoint(213.78, 0.246, eq.towpoint_altitude_m)
    pos, vel = eq.inertial_state(0.0)
    # the reference at a quarter of the usual explicit substep: at 0.9 L_s / c the explicit drogue
    # sinks 6 cm in 120 s (1.5 cm at 0.2 L_s / c, 0.2 cm implicit at 0.02 s, 0 implicit at 5 ms)
    pe, de = _run(CableIntegrator(eq.model, pos, vel, safety=0.2), tp, 120.0, 0.02)
    imp = ImplicitCableIntegrator(eq.model, pos, vel)
    pi, di = _run(imp, tp, 120.0, 0.02)
    assert imp.reduced_steps == 0 and imp.report()["step_s"] == pytest.approx(0.02)
    assert np.sqrt(np.mean((pi - pe) ** 2)) < 0.01 * np.mean(pe)
    assert np.max(np.linalg.norm(di[:, :2] - de[:, :2], axis=1)) < 0.01 * eq.drogue_radius_m
    assert np.max(np.linalg.norm(di - de, axis=1)) < 0.1


def test_reused_jacobian_matches_fresh():
    """The Jacobian reused over steps (turned with the towpoint's heading) against a fresh one
    every step, on an orbit; unturned, the pull jitters by ~1.9 % RMS here at 8 steps."""
    eq = solve_equilibrium(CableSpec(diameter_m=1.27e-3, n_masses=50), DrogueSpec(), 213.78, 0.246, lumping="centred")
    tp = CircularTowpoint(213.78, 0.246, eq.towpoint_altitude_m)
    pos, vel = eq.inertial_state(0.0)
    fresh = ImplicitCableIntegrator(eq.model, pos, vel)
    fresh._work[4][5] = 1.0  # a fresh Jacobian and factorisation every step
    pf, df = _run(fresh, tp, 20.0, 0.02)
    reused = ImplicitCableIntegrator(eq.model, pos, vel)
    assert reused._work[4][5] > 1
    pr, dr = _run(reused, tp, 20.0, 0.02)
    assert np.sqrt(np.mean((pr - pf) ** 2)) < 1e-4 * np.mean(pf)
    assert np.max(np.linalg.norm(dr - df, axis=1)) < 1e-3


@pytest.mark.parametrize("case", ["slack", "ground"])
def test_slack_and_ground_run_without_nan(case):
    cable = CableSpec(length_m=300.0, diameter_m=1.27e-3, n_masses=20)
    ground = 0.0 if case == "ground" else None
    model = CableModel.from_specs(cable, DrogueSpec(), ground_z_m=ground, lumping="centred")
    top = np.array([0.0, 0.0, 310.0 if case == "ground" else 2000.0])
    pos0 = hanging_positions(model, top)

    def tow(t):  # slack: the towpoint falls at 2 g for 2 s, then stops; ground: from the drogue 10 m
        if case == "slack":  # up, it sinks at 4 m/s while moving east at 5 m/s (touch-down after ~2.5 s)
            s = min(t, 2.0)
            return top + np.array([0.0, 0.0, -G2 * s * s / 2.0]), np.array([0.0, 0.0, -G2 * s if t < 2 else 0.0])
        f, fd = (t * t / 2.0, t) if t < 1.0 else (t - 0.5, 1.0)  # speeding up over the first second
        return top + np.array([5.0, 0.0, -4.0]) * f, np.array([5.0, 0.0, -4.0]) * fd

    res, at_2s = {}, {}
    for name in ("explicit", "implicit"):
        integ = make_integrator(model, pos0, integrator=name, check_slack=False)
        for k in range(300):
            integ.advance(0.02, *tow(0.02 * k), *tow(0.02 * (k + 1)))
            assert np.all(np.isfinite(integ.pos)) and np.all(np.isfinite(integ.top_force_n))
            if k == 99:
                at_2s[name] = integ.pos[0].copy()
        res[name] = integ
    # until the snatch the two agree (the drogue falls 12 m in 2 s, near its 10 m/s terminal
    # speed); after it they part, as the L-stable implicit step damps the axial waves the snatch
    # launches (the explicit one keeps them)
    assert np.linalg.norm(at_2s["implicit"] - at_2s["explicit"]) < 0.05
    if case == "slack":
        assert pos0[0, 2] - at_2s["implicit"][2] > 10.0
        assert res["implicit"].reduced_steps > 0  # the snatch at the end of the fall asks for a split
    else:  # on the ground at the end, and there within 0.25 m of each other
        assert abs(res["implicit"].pos[0, 2]) < 0.5 and abs(res["explicit"].pos[0, 2]) < 0.5
        assert np.linalg.norm(res["implicit"].pos[0] - res["explicit"].pos[0]) < 0.25


G2 = 2.0 * 9.80665


def test_numerics_context_sets_the_defaults():
    assert (default_lumping(), default_integrator()) == ("paper", "explicit")
    with cable_numerics(lumping="centred", integrator="implicit"):
        model = CableModel.from_specs(CableSpec(n_masses=4), DrogueSpec())
        assert model.lumping == "centred"
        assert isinstance(make_integrator(model, hanging_positions(model, (0, 0, 4000.0))), ImplicitCableIntegrator)
    assert CableModel.from_specs(CableSpec(n_masses=4), DrogueSpec()).lumping == "paper"
    with pytest.raises(ValueError, match="--integrator"):
        make_integrator(model, hanging_positions(model, (0, 0, 4000.0)), integrator="rk4")
    assert not math.isnan(model.towpoint_mass_kg)


def test_steady_orbit_at_the_control_step():
    """The time-stepping error alone: started on the rotating-frame equilibrium (a separate
    solver, the exact steady state of the same n-node equations), the cable behind Orion's
    circular towpoint (r = 503.65 m, omega = 0.212 rad/s, L = 3000 m, d = 1.47 mm) stepped at
    the flight's 1/60 s must stay on it: the drogue within 1 cm vertically and 0.3 cm in radius
    over 300 s. ROS2's gamma sets this error (module docstring of ``cable.implicit``): 0.41 cm
    with gamma = 1 - 1/sqrt 2, 13.0 cm with 1 + 1/sqrt 2."""
    r = simulate_tow(CableSpec(diameter_m=1.4705e-3, n_masses=50), DrogueSpec(), 503.648, 0.212034, 300.0,
                     start="equilibrium", step_s=1.0 / 60.0, progress=False, lumping="centred", integrator="implicit")
    d = r.drogue_enu_m
    assert np.max(np.abs(d[:, 2])) < 0.01  # the equilibrium's drogue is at 0 m
    assert np.max(np.abs(np.hypot(d[:, 0], d[:, 1]) - r.equilibrium.drogue_radius_m)) < 0.003
