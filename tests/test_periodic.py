"""Periodic cable states in a steady wind (flighttow.periodic) and the tow-point path (flighttow.tow_path).

Independent truths: the rotating-frame equilibrium and its eigenvalues (calm circle), Galilean
invariance (circle drifting with a uniform wind), a long time integration with CableIntegrator
(ground-fixed circle in wind), central differences and CircularTowpoint (TowPath). Small n (20)
keeps the suite fast: a period costs about 3 ms at the stable substep, 30-60 ms at 0.5 ms.
"""

import math

import numpy as np
import pytest

from flighttow.cable.integrate import CableIntegrator
from flighttow.cable.model import CableModel
from flighttow.equilibrium import solve_equilibrium
from flighttow.periodic import PeriodMap, calm_start, periodic_tow, solve_periodic
from flighttow.specs import CableSpec, DrogueSpec, material
from flighttow.stability import stability_of
from flighttow.tow import CircularTowpoint
from flighttow.tow_path import TowPath

R, W = 229.17, 0.23267  # the light aircraft's default orbit (wind.md)
DROGUE = DrogueSpec(mass_kg=10.0, cda_m2=2.0)


def cable(n=20):
    return CableSpec(length_m=3000.0, diameter_m=1.303e-3, n_masses=n, material=material("spectra"))


@pytest.fixture(scope="module")
def calm20():
    eq = solve_equilibrium(cable(), DROGUE, R, W)
    path = TowPath(R, W, eq.towpoint_altitude_m)
    return eq, path


# ---------------------------------------------------------------------------------------------
# TowPath


FULL = TowPath(
    229.17, 0.23267, 2800.0, centre_east_m=-120.0, centre_north_m=35.0, direction=-1, phase0_rad=0.4,
    ellipse_m=20.0, ellipse_angle_rad=0.3, altitude_cos_m=15.0, altitude_sin_m=-8.0, speed_sin=0.1,
    speed_cos=-0.07, drift_east_m_s=1.5, drift_north_m_s=-0.5,
)


@pytest.mark.parametrize("t", [0.0, 3.7, 11.1, 26.0, 80.3])
def test_towpath_derivatives_match_central_differences(t):
    h = 1e-4
    p, v, a = FULL.state(t)
    pp, vp, _ = FULL.state(t + h)
    pm, vm, _ = FULL.state(t - h)
    np.testing.assert_allclose(v, (pp - pm) / (2 * h), rtol=0, atol=1e-6 * max(1.0, np.abs(v).max()))
    np.testing.assert_allclose(a, (vp - vm) / (2 * h), rtol=0, atol=1e-6 * max(1.0, np.abs(a).max()))
    # the position really is on the shape: rho(phi) about the drifting centre, z(phi)
    phi, _, _ = FULL.phase(t)
    c = FULL.centre_enu_m(t)
    rho = 229.17 + 20.0 * math.cos(2 * (phi - 0.3))
    np.testing.assert_allclose(p[:2] - c[:2], rho * np.array([math.cos(phi), math.sin(phi)]), atol=1e-9)
    assert p[2] == pytest.approx(2800.0 + 15.0 * math.cos(phi) - 8.0 * math.sin(phi), abs=1e-9)


def test_towpath_repeats_after_one_period():
    closed = FULL.with_(drift_east_m_s=0.0, drift_north_m_s=0.0)
    assert closed.closed and not FULL.closed
    T = FULL.period_s
    for t in (0.0, 5.0):
        a0, a1 = closed.state(t), closed.state(t + T)
        for x, y in zip(a0, a1):
            np.testing.assert_allclose(x, y, atol=1e-8)
        p0, p1 = FULL.state(t)[0], FULL.state(t + T)[0]
        np.testing.assert_allclose(p1 - p0, FULL.drift_m_s * T, atol=1e-8)
    # clockwise: the azimuth decreases
    assert FULL.phase(1.0)[1] < 0


def test_calm_circle_is_circular_towpoint_bit_for_bit():
    path = TowPath(R, W, 2868.6)
    ref = CircularTowpoint(R, W, 2868.6)
    assert path.is_circle
    for t in np.linspace(0.0, 200.0, 61):
        for x, y in zip(path.state(t), ref.state(t)):
            assert np.array_equal(x, y)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"radius_m": -1.0}, "radius_m"),
        ({"omega_rad_s": 0.0}, "omega_rad_s"),
        ({"altitude_m": math.nan}, "altitude_m"),
        ({"direction": 0}, "direction"),
        ({"ellipse_m": 150.0}, "ellipse_m"),
        ({"speed_sin": 0.95}, "speed_sin"),
        ({"speed_sin": 0.7, "speed_cos": 0.7}, "hypot(speed_sin, speed_cos)"),
        ({"drift_east_m_s": 500.0}, "drift_east_m_s"),
        ({"altitude_cos_m": "high"}, "altitude_cos_m"),
    ],
)
def test_towpath_rejects_bad_input_naming_field_and_range(kwargs, field):
    base = {"radius_m": R, "omega_rad_s": W, "altitude_m": 2000.0}
    base.update(kwargs)
    with pytest.raises(ValueError) as err:
        TowPath(**base)
    msg = str(err.value)
    assert field in msg
    if "not a number" not in msg:
        assert "valid" in msg


# ---------------------------------------------------------------------------------------------
# calm circle: periodic state = quasi-stationary equilibrium; multipliers = exp(lambda T)


def test_calm_periodic_state_is_the_equilibrium_and_converges_with_the_substep(calm20):
    eq, path = calm20
    model = CableModel.from_specs(cable(), DROGUE)
    errs = {}
    for h in (1e-3, 5e-4):
        ps = solve_periodic(model, path, substep_max_s=h, floquet=0)
        assert ps.converged and ps.residual <= 1e-8
        r = ps.drogue_radius_about_centre_m
        errs[h] = (r.mean() / eq.drogue_radius_m - 1.0, ps.top_tension_max_n / eq.top_tension_n - 1.0)
        # steady in the rotating frame: constant radius, altitude and tension over the period
        assert np.ptp(r) < 1e-6 * eq.drogue_radius_m
        assert ps.altitude_range_m < 1e-5
        assert ps.top_tension_max_n - ps.top_tension_min_n < 1e-5 * eq.top_tension_n
    # symplectic Euler is first order in h: the error halves with the substep ...
    assert errs[5e-4][0] == pytest.approx(errs[1e-3][0] / 2, rel=0.05)
    # ... is below 1e-4 at 0.5 ms, and the Richardson extrapolation is far closer
    assert abs(errs[5e-4][0]) < 1e-4 and abs(errs[5e-4][1]) < 1e-4
    assert abs(2 * errs[5e-4][0] - errs[1e-3][0]) < 5e-6
    assert abs(2 * errs[5e-4][1] - errs[1e-3][1]) < 5e-6


def test_calm_floquet_multipliers_are_exp_lambda_T(calm20):
    """Inertial monodromy = exp(A T) of the rotating-frame Jacobian (the frame turns by 2 pi).

    n = 20 with a 0.5 ms substep (h omega_axial = 0.07): the leading (drogue) pair is compared
    as a complex number; the next (axial zig-zag, Im lambda T ~ 4000 rad) only by modulus, since
    its phase is that of 635 turns and shifts with the discrete frequency.
    """
    eq, path = calm20
    model = CableModel.from_specs(cable(), DROGUE)
    ps = solve_periodic(model, path, substep_max_s=5e-4, floquet=6)
    modes = stability_of(eq, n_modes=10, eigs="full").modes
    T = path.period_s
    expect = [np.exp(m.eigenvalue_nd * W * T) for m in modes[:2]]
    mu = ps.floquet.multipliers
    nearest = mu[np.argmin(np.abs(mu - expect[0]))]
    assert abs(nearest - expect[0]) < 0.01 * abs(expect[0])
    assert np.abs(mu).max() == pytest.approx(abs(expect[0]), rel=0.01)
    assert abs(mu[2]) == pytest.approx(abs(expect[1]), rel=0.01)
    # the nondimensional exponent's real part is the eigenvalue's
    assert ps.floquet.exponents_nd[0].real == pytest.approx(modes[0].eigenvalue_nd.real, rel=0.01)
    assert ps.floquet.stable and ps.floquet.max_multiplier_abs < 1.0


def test_newton_krylov_and_anderson_agree_in_calm_air(calm20):
    eq, path = calm20
    model = CableModel.from_specs(cable(), DROGUE)
    a = solve_periodic(model, path, method="newton-krylov", floquet=0)
    b = solve_periodic(model, path, method="anderson", floquet=0)
    assert a.residual <= 1e-8 and b.residual <= 1e-8
    np.testing.assert_allclose(a.drogue_enu_m, b.drogue_enu_m, atol=1e-5)


# ---------------------------------------------------------------------------------------------
# uniform wind, circle drifting with the air: the calm equilibrium carried by the wind


def test_circle_drifting_with_uniform_wind_is_the_calm_equilibrium_carried(calm20):
    eq, path = calm20
    wind = np.array([5.0, -2.0, 0.0])
    model = CableModel.from_specs(cable(), DROGUE, wind)
    drifting = path.with_(drift_east_m_s=wind[0], drift_north_m_s=wind[1])
    h = 5e-4
    ps = solve_periodic(model, drifting, substep_max_s=h, floquet=0)
    calm = solve_periodic(CableModel.from_specs(cable(), DROGUE), path, substep_max_s=h, floquet=0)
    r = ps.drogue_radius_about_centre_m
    assert r.mean() == pytest.approx(eq.drogue_radius_m, rel=1e-4)
    assert ps.top_tension_max_n == pytest.approx(eq.top_tension_n, rel=1e-4)
    assert ps.top_tension_min_n == pytest.approx(eq.top_tension_n, rel=1e-4)
    assert ps.drogue_mean_enu_m[2] == pytest.approx(eq.drogue_altitude_m, abs=0.01)
    # the track is the calm one plus w t (the discrete scheme is Galilean invariant too)
    carried = calm.drogue_enu_m + calm.t_s[:, None] * wind[None, :]
    np.testing.assert_allclose(ps.drogue_enu_m, carried, atol=1e-5)
    np.testing.assert_allclose(ps.velocities_enu_m_s[:, 0], calm.velocities_enu_m_s[:, 0] + wind, atol=1e-6)


# ---------------------------------------------------------------------------------------------
# ground-fixed circle in wind: periodic state vs a long time integration


@pytest.fixture(scope="module")
def wind20(calm20):
    _, path = calm20
    model = CableModel.from_specs(cable(), DROGUE, (5.0, 0.0, 0.0))
    return model, path, solve_periodic(model, path, floquet=4)


def long_run(model, path, steps, orbits):
    """CableIntegrator from the calm start for ``orbits`` periods; the last orbit's drogue
    track (steps, 3) and tow-point tension (steps,) at the caller steps."""
    x = calm_start(model, path)
    n = model.n
    integ = CableIntegrator(model, x[: 3 * n].reshape(n, 3), x[3 * n :].reshape(n, 3))
    dt = path.period_s / steps
    drogue = np.empty((steps, 3))
    top = np.empty(steps)
    ls = model.cable.segment_length_m
    p0, v0, _ = path.state(0.0)
    for k in range(orbits * steps):
        p1, v1, _ = path.state((k + 1) * dt)
        integ.advance(dt, p0, v0, p1, v1)
        p0, v0 = p1, v1
        if k >= (orbits - 1) * steps:
            j = (k + 1) % steps
            drogue[j] = integ.pos[0]
            top[j] = max(model.cable.ea_n / ls * (np.linalg.norm(p1 - integ.pos[-1]) - ls), 0.0)
    return drogue, top


def _compare_with_long_run(model, path, ps, orbits=200):
    steps = ps.t_s.size - 1
    assert PeriodMap(model, path, steps=steps).steps == steps
    drogue, top = long_run(model, path, steps, orbits)
    dev = np.linalg.norm(drogue - ps.drogue_enu_m[:-1], axis=1).max()
    assert dev < 0.01 * ps.excursion_radius_m
    assert np.ptp(top) == pytest.approx(ps.top_tension_max_n - ps.top_tension_min_n, rel=0.01)
    assert top.max() == pytest.approx(ps.top_tension_max_n, rel=0.01)


def test_ground_fixed_circle_in_wind_matches_long_integration(wind20):
    model, path, ps = wind20
    assert ps.converged and ps.residual <= 1e-8
    # the wind carries the drogue far downwind and up (wind.md: (1601, 55, 510) m at n = 200)
    assert 1400 < ps.drogue_mean_enu_m[0] < 1800 and ps.drogue_mean_enu_m[2] > 300
    assert ps.excursion_radius_m > 10.0
    _compare_with_long_run(model, path, ps)


def test_sheared_wind_and_a_modulated_elliptic_path_match_long_integration(calm20):
    """Power-law shear (5 m/s at 500 m, exponent 1/7) behind an elliptic, tilted, phase-modulated path."""
    _, circle = calm20
    path = circle.with_(ellipse_m=20.0, ellipse_angle_rad=0.5, altitude_cos_m=20.0, speed_sin=0.1,
                        speed_cos=0.05, centre_east_m=-300.0)
    model = CableModel.from_specs(cable(), DROGUE, (4.0, 3.0, 0.0), wind_shear_exponent=1 / 7,
                                  wind_ref_altitude_m=500.0)
    ps = solve_periodic(model, path, floquet=0)
    assert ps.converged
    # downwind along (4, 3) / 5 from the path centre
    rel = ps.drogue_mean_enu_m[:2] - np.array([-300.0, 0.0])
    along, across = 0.8 * rel[0] + 0.6 * rel[1], 0.8 * rel[1] - 0.6 * rel[0]
    assert along > 1000.0 and abs(across) < 0.2 * along, (along, across)
    _compare_with_long_run(model, path, ps)


def test_coarse_to_fine_equals_the_direct_solve():
    """n = 100 in wind: via the auto level n = 34 and straight from the calm start, same state."""
    model = CableModel.from_specs(cable(100), DROGUE, (5.0, 0.0, 0.0))
    eq = solve_equilibrium(cable(100), DROGUE, R, W)
    path = TowPath(R, W, eq.towpoint_altitude_m)
    a = solve_periodic(model, path, floquet=0)
    b = solve_periodic(model, path, coarse_n=(), floquet=0)
    assert [h["n"] for h in a.history] == [34, 100] and [h["n"] for h in b.history] == [100]
    # the carried state was used: the fine level needed far fewer periods than from calm
    assert a.history[-1]["period_maps"] < b.history[-1]["period_maps"]
    assert a.residual <= 1e-8 and b.residual <= 1e-8
    np.testing.assert_allclose(a.drogue_enu_m, b.drogue_enu_m, atol=1e-4)
    np.testing.assert_allclose(a.tensions_n, b.tensions_n, rtol=1e-6, atol=1e-4)


def test_picard_and_anderson_agree_and_multipliers_explain_picard_rate(wind20):
    model, path, ps = wind20
    slow = solve_periodic(model, path, method="picard", floquet=0, max_periods=600)
    np.testing.assert_allclose(slow.drogue_enu_m, ps.drogue_enu_m, atol=1e-3)
    assert slow.period_maps > 3 * ps.period_maps
    # plain integration contracts by the leading multiplier per period
    trace = [h for h in slow.history[-1]["trace"] if h[1] > 0]
    (k0, r0, *_), (k1, r1, *_) = trace[-3], trace[-2]
    rate = (r1 / r0) ** (1.0 / (k1 - k0))
    assert rate == pytest.approx(ps.floquet.max_multiplier_abs, rel=0.02)
    assert ps.floquet.stable


def test_periodic_tow_from_specs_and_a_given_start(wind20):
    model, path, ps = wind20
    again = periodic_tow(cable(), DROGUE, path, (5.0, 0.0, 0.0), floquet=0)
    np.testing.assert_allclose(again.drogue_enu_m, ps.drogue_enu_m, atol=1e-4)
    # started on the periodic state, the solve takes one period map and no iteration
    same = solve_periodic(model, path, x0=ps.x0, floquet=0)
    assert same.iterations == 0 and same.residual <= 1e-8


@pytest.mark.parametrize(
    "kwargs, text",
    [({"method": "newton"}, "method"), ({"x0": np.zeros(7)}, "x0"), ({"tol": 0.0}, "tol"), ({"samples": 2}, "samples")],
)
def test_solve_periodic_rejects_bad_options(calm20, kwargs, text):
    _, path = calm20
    with pytest.raises(ValueError, match=text):
        solve_periodic(CableModel.from_specs(cable(), DROGUE), path, **kwargs)


def test_mirror_symmetry_clockwise_path_in_a_north_wind(wind20):
    """Reflecting y -> -y and turning by -90 deg maps (counter-clockwise, wind toward +x) onto
    (clockwise, wind toward -y): drogue mean (x, y, z) -> (-y, -x, z), same excursion and tensions."""
    model, path, ps = wind20
    mirrored = solve_periodic(CableModel.from_specs(cable(), DROGUE, (0.0, -5.0, 0.0)), path.with_(direction=-1), floquet=0)
    x, y, z = ps.drogue_mean_enu_m
    np.testing.assert_allclose(mirrored.drogue_mean_enu_m, [-y, -x, z], atol=1e-4)
    assert mirrored.excursion_radius_m == pytest.approx(ps.excursion_radius_m, rel=1e-6)
    assert mirrored.top_tension_max_n == pytest.approx(ps.top_tension_max_n, rel=1e-6)
    assert mirrored.top_tension_min_n == pytest.approx(ps.top_tension_min_n, rel=1e-6)


def test_drifting_path_sees_only_the_relative_wind(calm20):
    """Wind 5 m/s behind a circle drifting at 3 m/s = wind 2 m/s behind the fixed circle (path frame)."""
    _, path = calm20
    a = solve_periodic(CableModel.from_specs(cable(), DROGUE, (5.0, 0.0, 0.0)), path.with_(drift_east_m_s=3.0), floquet=0)
    b = solve_periodic(CableModel.from_specs(cable(), DROGUE, (2.0, 0.0, 0.0)), path, floquet=0)
    np.testing.assert_allclose(a.drogue_mean_enu_m, b.drogue_mean_enu_m, atol=1e-4)
    assert a.excursion_radius_m == pytest.approx(b.excursion_radius_m, rel=1e-5)
    assert a.altitude_range_m == pytest.approx(b.altitude_range_m, rel=1e-5)
    np.testing.assert_allclose(a.tensions_n, b.tensions_n, rtol=1e-5, atol=1e-3)


def test_restrain_keeps_reference_lengths_and_new_directions(calm20):
    from flighttow.periodic import restrain

    eq, path = calm20
    model = CableModel.from_specs(cable(), DROGUE)
    ref = calm_start(model, path)
    n = model.n
    rng = np.random.default_rng(3)
    new = ref + np.concatenate([rng.normal(0.0, 0.5, 3 * n), rng.normal(0.0, 0.1, 3 * n)])
    out = restrain(new, ref, path.state(0.0)[0])
    tow = path.state(0.0)[0][None, :]
    chain = lambda x: np.vstack([x[: 3 * n].reshape(n, 3), tow])  # noqa: E731
    d_out, d_new, d_ref = (np.diff(chain(x), axis=0) for x in (out, new, ref))
    np.testing.assert_allclose(np.linalg.norm(d_out, axis=1), np.linalg.norm(d_ref, axis=1), rtol=1e-12)
    u_out = d_out / np.linalg.norm(d_out, axis=1)[:, None]
    u_new = d_new / np.linalg.norm(d_new, axis=1)[:, None]
    np.testing.assert_allclose(u_out, u_new, atol=1e-12)
    np.testing.assert_array_equal(out[3 * n :], new[3 * n :])
    # the stretch, hence the tension profile, is the reference's although the shape moved
    assert np.abs(out[: 3 * n] - new[: 3 * n]).max() > 0.1
