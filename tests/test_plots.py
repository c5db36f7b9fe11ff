"""Figures (``flighttow.plots``): the equilibrium shape and modes (paper Figs. 5, 7-8) and the
flight time histories.

Smoke tests check that valid PNGs of plausible size are written; the others check that what is
drawn is the data: the equilibrium's node positions, the linear modal motion (closed form
``Re(phi exp(lambda tau))``), and a drogue on a known circle.
"""

from __future__ import annotations

import struct

import numpy as np
import pytest

from flighttow import plots
from flighttow.equilibrium import solve_equilibrium
from flighttow.records.synthetic import orbit_record
from flighttow.specs import CableSpec, DrogueSpec
from flighttow.stability import stability_of

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_size(path) -> tuple[int, int]:
    """(width, height) from a PNG's IHDR chunk; asserts the signature."""
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == PNG_SIGNATURE, f"{path} is not a PNG"
    assert head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


@pytest.fixture(scope="module")
def eq_st():
    """A short light-aircraft-like cable (600 m, 20 masses) on a 120 m, 0.3 rad/s orbit, with its modes."""
    eq = solve_equilibrium(CableSpec(length_m=600.0, n_masses=20), DrogueSpec(), 120.0, 0.3)
    return eq, stability_of(eq, n_modes=20, eigs="full")


def test_smoke_plot_equilibrium_writes_shape_and_modes_pngs(eq_st, tmp_path):
    eq, st = eq_st
    only = plots.plot_equilibrium(eq, tmp_path / "shape.png")
    assert only == [str(tmp_path / "shape.png")]
    paths = plots.plot_equilibrium(eq, tmp_path / "cable.png", stability=st)
    assert paths == [str(tmp_path / "cable.png"), str(tmp_path / "cable_modes.png")]
    for p, min_w, min_kb in ((paths[0], 1200, 40), (paths[1], 1200, 100)):
        w, h = png_size(p)
        assert w >= min_w and 300 <= h <= 3000
        assert (tmp_path / p).stat().st_size > min_kb * 1024


def test_equilibrium_figure_draws_the_equilibrium_nodes(eq_st):
    eq, _ = eq_st
    fig = plots.equilibrium_figure(eq)
    try:
        ax3, axh, axv = fig.axes[:3]
        want = np.vstack([eq.positions_rot_m, eq.towpoint_rot_m])
        xs, ys, zs = ax3.lines[0].get_data_3d()
        np.testing.assert_allclose(np.column_stack([xs, ys, zs]), want, rtol=0, atol=1e-9)
        np.testing.assert_allclose(axh.lines[0].get_xydata(), want[:, :2], atol=1e-9)
        np.testing.assert_allclose(axv.lines[0].get_xydata(), want[:, [0, 2]], atol=1e-9)
        # the drawn ends are the drogue (at its orbit radius) and the towpoint at (r, 0, h)
        assert np.hypot(*axh.lines[0].get_xydata()[0]) == pytest.approx(eq.drogue_radius_m, rel=1e-12)
        assert axv.lines[0].get_xydata()[-1] == pytest.approx([eq.radius_m, eq.towpoint_altitude_m], rel=1e-12)
        title = fig._suptitle.get_text()
        assert f"r = {eq.radius_m:.1f} m" in title and f"h = {eq.towpoint_altitude_m:.0f} m" in title
    finally:
        plots.plt.close(fig)


def test_mode_traces_are_the_linear_modal_motion(eq_st):
    """Closed forms of Re(phi exp(s tau)): the oscillation (s = i Im lambda) starts at
    p_eq + a Re(phi), is at p_eq - a Im(phi) a quarter period later and back after one period;
    the full response (s = lambda) has shrunk by exp(2 pi Re(lambda) / Im(lambda)) per period."""
    eq, st = eq_st
    modes = plots.fundamental_modes(st, 6)
    assert [abs(m.eigenvalue_nd) for m in modes] == sorted(abs(m.eigenvalue_nd) for m in modes)
    # fundamental = lowest natural frequency: far below the axial band (frequency ~ 2 c / L_s / omega)
    assert max(abs(m.eigenvalue_nd) for m in modes) < 20.0
    osc = next(m for m in modes if abs(m.eigenvalue_nd.imag) > 1e-6)
    lam = osc.eigenvalue_nd
    idx, tr = plots.mode_traces(eq, osc, nodes=6, periods=2.0, samples=401, scale_m=10.0)
    assert idx[0] == 0 and idx[-1] == len(eq.positions_rot_m) - 1 and tr.shape == (len(idx), 401, 3)
    phi = osc.shape[idx] / np.abs(osc.shape).max()
    p_eq = eq.positions_rot_m[idx]
    np.testing.assert_allclose(tr[:, 0] - p_eq, 10.0 * phi.real, atol=1e-9)
    np.testing.assert_allclose(tr[:, 50] - p_eq, -10.0 * phi.imag * np.sign(lam.imag), atol=1e-9)
    np.testing.assert_allclose(tr[:, 200], tr[:, 0], atol=1e-9)
    _, full = plots.mode_traces(eq, osc, nodes=6, periods=2.0, samples=401, scale_m=10.0, decay=True)
    np.testing.assert_allclose(full[:, 200] - p_eq, (full[:, 0] - p_eq) * np.exp(2 * np.pi * lam.real / abs(lam.imag)),
                               atol=1e-8)
    # the modes figure draws exactly these traces, with damping and frequency in the titles
    fig = plots.modes_figure(eq, st)
    try:
        assert len(fig.axes) == 6
        k = modes.index(osc)
        ax = fig.axes[k]
        _, tr_default = plots.mode_traces(eq, osc)
        xs, ys, zs = ax.lines[1].get_data_3d()
        np.testing.assert_allclose(np.column_stack([xs, ys, zs]), tr_default[0], atol=1e-9)
        assert f"damping ratio {osc.damping_ratio:.4f}" in ax.get_title()
        assert f"frequency {osc.frequency_nd:.4f}" in ax.get_title()
    finally:
        plots.plt.close(fig)


def test_smoke_plot_flight_with_and_without_cable(tmp_path):
    with_cable = plots.plot_flight(orbit_record(duration_s=60.0), tmp_path / "c")
    names = [p.rsplit("/", 1)[-1] for p in with_cable]
    assert names == ["ground_track.png", "altitude.png", "airspeed.png", "bank.png", "drogue.png", "tension.png",
                     "cable_shape.png"]
    without = plots.plot_flight(orbit_record(duration_s=60.0, cable=False), tmp_path / "n", prefix="x_")
    assert [p.rsplit("/", 1)[-1] for p in without] == ["x_ground_track.png", "x_altitude.png", "x_airspeed.png", "x_bank.png"]
    for p in with_cable + without:
        w, h = png_size(p)
        assert 500 <= w <= 2000 and 300 <= h <= 2000
        assert 10 * 1024 < (tmp_path / p).stat().st_size < 2_000_000


def test_flight_plots_draw_the_drogue_on_its_circle_at_its_own_scale():
    """A drogue on a 2 m circle under a 600 m orbit: the data and the zoomed panel show it."""
    rec = orbit_record(duration_s=120.0, radius_m=600.0, drogue_radius_m=2.0, drogue_altitude_m=50.0, tension_n=321.0)
    d = plots.flight_plot_data(rec)
    assert d["cable"]
    np.testing.assert_allclose(d["drogue_radius_m"], 2.0, rtol=1e-9)
    np.testing.assert_allclose(d["drogue_altitude_m"], 50.0)
    np.testing.assert_allclose(d["tension_n"], 321.0, rtol=1e-9)
    fig = plots.ground_track_figure(rec)
    try:
        ax, axd = fig.axes[:2]
        np.testing.assert_allclose(axd.lines[0].get_xydata(), rec.drogue_enu_m[:, :2], atol=1e-9)
        np.testing.assert_allclose(ax.lines[0].get_xydata(), rec.pos_enu_m[:, :2], atol=1e-9)
        fig.canvas.draw()
        (x0, x1), (y0, y1) = axd.get_xlim(), axd.get_ylim()
        assert x0 <= -2.0 and x1 >= 2.0 and y0 <= -2.0 and y1 >= 2.0
        assert max(x1 - x0, y1 - y0) < 10.0  # zoomed: metres, not the aircraft's hundreds
        assert ax.get_xlim()[1] - ax.get_xlim()[0] > 1200.0
    finally:
        plots.plt.close(fig)
    rec_nc = orbit_record(duration_s=30.0, cable=False)
    assert not plots.flight_plot_data(rec_nc)["cable"]
    fig = plots.ground_track_figure(rec_nc)
    try:
        assert len(fig.axes) == 1
    finally:
        plots.plt.close(fig)


# --- the cable's shape at the end of a flight (issue 16) -----------------------------------------


@pytest.mark.parametrize("direction", [1, -1])
def test_cable_shape_prediction_is_the_equilibrium_turned_to_the_flown_towpoint(eq_st, direction):
    """The predicted shape is the equilibrium turned about the orbit axis: every node keeps its
    distance from the axis and its altitude (the side view is the equilibrium's own), the tow
    point sits at the flown tow point's azimuth, and the drogue leads or lags the tow point by the
    equilibrium's angle with the orbit's sense (mirrored for a clockwise orbit)."""
    from flighttow.flight.cable_shape import attach_cable_prediction

    eq, _ = eq_st
    rec = orbit_record(duration_s=33.0, radius_m=eq.radius_m, altitude_m=eq.towpoint_altitude_m, n_nodes=20)
    rec.commanded["direction"] = direction
    attach_cable_prediction(rec, equilibrium=eq, label="equilibrium")
    d = plots.cable_shape_data(rec)
    want = np.vstack([eq.positions_rot_m, eq.towpoint_rot_m])
    np.testing.assert_allclose(d["side_predicted"][:, 0], np.hypot(want[:, 0], want[:, 1]), atol=1e-9)
    np.testing.assert_allclose(d["side_predicted"][:, 1], want[:, 2], atol=1e-9)
    tow_flown = rec.towpoint_enu_m[np.searchsorted(rec.t_s, rec.t_nodes_s[-1])]
    az = np.arctan2(d["predicted"][:, 1], d["predicted"][:, 0])
    assert az[-1] == pytest.approx(np.arctan2(tow_flown[1], tow_flown[0]), abs=1e-9)
    lag_rot = np.arctan2(want[0, 1], want[0, 0])  # the drogue's angle from the tow point's, rotating frame
    assert np.angle(np.exp(1j * (az[0] - az[-1]))) == pytest.approx(direction * lag_rot, abs=1e-9)
    # the flown shape drawn is the record's last cable frame, closed at the tow point
    np.testing.assert_allclose(d["flown"][:-1], rec.nodes_enu_m[-1], atol=1e-12)
    fig = plots.cable_shape_figure(rec)
    try:
        axs, axt = fig.axes[:2]
        np.testing.assert_allclose(axs.lines[1].get_xydata(), d["side_predicted"], atol=1e-9)
        np.testing.assert_allclose(axt.lines[1].get_xydata(), d["predicted"][:, :2], atol=1e-9)
    finally:
        plots.plt.close(fig)


def test_old_records_load_without_a_prediction(tmp_path):
    """A record saved before ``cable_prediction_enu_m`` existed loads, and its figure says so."""
    rec = orbit_record(duration_s=10.0)
    rec.save(tmp_path / "new.npz")
    with np.load(tmp_path / "new.npz") as z:
        old = {k: z[k] for k in z.files if k != "cable_prediction_enu_m"}
    np.savez_compressed(tmp_path / "old.npz", **old)
    from flighttow.flight.record import FlightRecord

    back = FlightRecord.load(tmp_path / "old.npz")
    assert back.cable_prediction_enu_m.shape == (0, 3) and plots.cable_shape_data(back)["predicted"] is None
    fig = plots.cable_shape_figure(back)
    try:
        assert "no prediction" in fig._suptitle.get_text()
    finally:
        plots.plt.close(fig)
