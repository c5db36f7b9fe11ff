"""Stability in flight: fit the drogue's response to a kick and compare with the linear analysis.

After the kick the drogue's horizontal position, seen in the frame rotating with the aircraft
(azimuth of the aircraft's position about the orbit centre), is
    q(t) = q_ss + sum_k c_k exp(lambda_k t),
dominated after the faster modes die out by the least-damped pair lambda = sigma +- i w_d.
We fit the complex signal z(t) = (x + i y)_rot - mean over the last stretch with
    z(t) = a exp((sigma + i w) (t - t0)) + b exp((sigma + i w') (t - t0))
by nonlinear least squares on [t_kick + T_skip, t_end] (T_skip = 1/4 of the window, letting the
faster modes decay), starting from the least-damped eigenvalue's frequency.

On the sensors the GPS's slowly varying error moves the orbit's centre by metres over minutes and
the drogue follows it through the same slow mode (a drift at the orbit frequency in the rotating
frame: a fit of the drogue's position there found +0.0016 1/s against -0.0160 predicted). The
sensors' noise does not depend on the state (``flight.sensors``: seeded streams), so the flight
is flown twice, with and without the kick (``compare_kick(reference=...)``), and the response
fitted is the drogue's displacement from the unkicked twin's at the same times: what the GPS
drift does to both cancels, to first order in the kick. Compared: sigma
with Re(lambda_1) omega (dimensional, 1/s) and w with Im(lambda_1) omega. lambda_1 is the
least-damped mode below half the top axial frequency, c / L_s: the centred lumping's zig-zag
axial modes near 2 c / L_s (node-to-node alternation, which the segment-mean drag does not damp)
are nearly undamped and would otherwise come first; the drogue's response carries none of them.
"""

from __future__ import annotations


import numpy as np
from scipy.optimize import least_squares


def drogue_rotating(rec, reference=None):
    """(t, z) with z the drogue's horizontal position (complex, x + i y) in the rotating frame; with a
    ``reference`` record (the unkicked twin on the same sensor noise), of the drogue's displacement from
    the twin's drogue at the same times."""
    c = np.asarray(rec.commanded["centre_enu_m"], dtype=float)
    p = rec.pos_enu_m[:, :2] - c
    d = rec.drogue_enu_m[:, :2] - c
    if reference is not None:
        d = rec.drogue_enu_m[:, :2] - np.stack([np.interp(rec.t_s, reference.t_s, reference.drogue_enu_m[:, k])
                                                for k in range(2)], axis=1)
    theta = np.unwrap(np.arctan2(p[:, 1], p[:, 0]))
    z = (d[:, 0] + 1j * d[:, 1]) * np.exp(-1j * theta)
    return rec.t_s, z


def fit_decay(t, z, sigma0: float, w0: float):
    """Least-squares fit of one damped rotating mode (+ a second of the same decay) plus offset."""
    t0 = t[0]
    tt = t - t0

    def model(p):
        s, w, ar, ai, br, bi, cr, ci, w2 = p
        return ((ar + 1j * ai) * np.exp((s + 1j * w) * tt) + (br + 1j * bi) * np.exp((s + 1j * w2) * tt) + (cr + 1j * ci))

    def res(p):
        r = model(p) - z
        return np.concatenate([r.real, r.imag])

    amp = np.abs(z - z.mean()).max()
    best = None
    for wg in (w0, -w0):
        p0 = [sigma0, wg, amp, 0.0, 0.0, 0.0, z.mean().real, z.mean().imag, -wg]
        sol = least_squares(res, p0, x_scale="jac", max_nfev=4000)
        if best is None or sol.cost < best.cost:
            best = sol
    s, w = best.x[0], best.x[1]
    return float(s), float(abs(w)), float(np.sqrt(2 * best.cost / len(t)) / max(amp, 1e-12))


def compare_kick(rec, load, eq, kick_m: float, reference=None) -> dict:
    """Fit the post-kick drogue response in ``rec`` and compare with the stability of ``eq``; with the
    unkicked twin's record ``reference``, the response is the drogue's displacement from the twin's."""
    from ..stability import stability_of

    st = stability_of(eq, n_modes=60)
    w = eq.omega_rad_s
    first = st.least_damped_cable_mode()  # below c / L_s: not the lumping's axial zig-zag modes
    modes = [first] + [m for m in st.modes if m is not first and not st.is_axial(m)]
    lam = first.eigenvalue_nd * w
    t_kick = load.kicked_at_s
    if t_kick is None:
        raise ValueError("kick: the kick time is after the end of the flight")
    t, z = drogue_rotating(rec, reference)
    span = t[-1] - t_kick
    sel = t >= t_kick + 0.25 * span
    sigma, freq, rel_rms = fit_decay(t[sel], z[sel], lam.real, lam.imag)
    return {
        "time_s": t_kick,
        "displacement_m": kick_m,
        "fit_window_s": [float(t[sel][0]), float(t[-1])],
        "fitted_decay_rate_1_s": sigma,
        "fitted_frequency_rad_s": freq,
        "fit_relative_rms": rel_rms,
        "predicted_decay_rate_1_s": float(lam.real),
        "predicted_frequency_rad_s": float(abs(lam.imag)),
        "predicted_eigenvalue_nd": [float(modes[0].eigenvalue_nd.real), float(modes[0].eigenvalue_nd.imag)],
        "decay_rate_rel_error": float(sigma / lam.real - 1.0),
        "time_constant_s": float(-1.0 / lam.real),
        "second_mode_nd": [float(modes[1].eigenvalue_nd.real), float(modes[1].eigenvalue_nd.imag)] if len(modes) > 1 else None,
        "response": "displacement from the unkicked twin flight" if reference is not None else "drogue position",
    }
