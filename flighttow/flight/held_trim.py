"""Level trims (straight, or a coordinated turn) evaluated in JSBSim with the engines running.

JSBSim's own trim (``do_trim``) fails for the propeller models (and for the shipped
constant-speed ones: c310, p51d, c182, jsbsim 1.3.3): it marches the engines to a steady state
in 0.5 s steps outside the flight-control system, where the propeller's blade angle goes to its
coarse stop and the propeller stalls (``udot doesn't appear to be trimmable``); the turboprop
gives no power at all during a trim (its trim phase). This trim uses JSBSim's equations of
motion instead, with the rigid body held (``JSBSimProbe``'s integrators off) so that engines,
governor, actuators and propellers run to their steady state at each candidate:

    straight: x = (alpha, beta, throttle, elevator, aileron, rudder), phi = 0, no rates
    turn:     x = (alpha, phi, throttle, elevator, aileron, rudder), beta = 0 (coordinated, the
              point-mass model's assumption), turn rate psidot = ``turn_rate_rad_s`` about the
              vertical: p = -psidot sin(theta), q = psidot sin(phi) cos(theta),
              r = psidot cos(phi) cos(theta)
    both:     level (gamma = 0: tan(theta) = cos(phi) tan(alpha) at beta = 0, theta = alpha
              wings level), at (h, V); body velocities u, v, w from (V, alpha, beta)
    residual  r = (udot, vdot, wdot [m/s^2], pdot, qdot, rdot [rad/s^2] x (b/2))

solved by Newton's method with a forward-difference Jacobian (steps ``STEP``) and backtracking
(a step is halved until the residual shrinks, at most 5 times). Each residual is read once the
held run has settled: at least ``SETTLE_S``, then ``CHUNK_S`` chunks until no acceleration changes
by more than ``SETTLED`` between two (at most ``SETTLE_MAX_S``), and the restart at each candidate
keeps the spool speeds (``run_ic_keeping_engines``: JSBSim's ``run_ic`` would put turboprops back
to idle N1). A residual is then a function of x alone: with a fixed 4 s and the idle restart, the
orion's governor had not settled and the same x gave udot = 0.035, -0.139, 0.043 m/s^2 after
different previous candidates, a finite-difference Jacobian entry of 79 against 6.85, and none of
the identification's 47 trims converged. The result is the trim JSBSim's model has (the test:
tests/test_jsbsim_models.py checks its residual and that its thrust power matches the
point-mass drag power D V at that C_L within the stated tolerance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..units import FT, LBF
from .jsbsim_fdm import run_ic_keeping_engines

SETTLE_S = 2.0
SETTLE_MAX_S = 40.0
CHUNK_S = 0.5
SETTLED = 2e-6
STEP = np.array([1e-3, 1e-3, 2e-3, 2e-3, 2e-3, 2e-3])
ACCELS = ("accelerations/udot-ft_sec2", "accelerations/vdot-ft_sec2", "accelerations/wdot-ft_sec2",
          "accelerations/pdot-rad_sec2", "accelerations/qdot-rad_sec2", "accelerations/rdot-rad_sec2")


@dataclass(frozen=True)
class HeldTrim:
    """A held-body level trim: the unknowns, the residual norm and what JSBSim reports there (SI).

    ``lateral_rad`` is beta (straight) or phi (turn), the second unknown.
    """

    alpha_rad: float
    lateral_rad: float
    throttle: float
    elevator: float
    aileron: float
    rudder: float
    residual: float
    aileron_rad: float
    rudder_rad: float
    thrust_n: float
    propulsion_roll_moment_n_m: float
    cl: float
    converged: bool


def _set_state(f, h_m: float, v_m_s: float, alpha: float, beta: float, phi: float, psidot: float) -> None:
    theta = math.atan2(math.cos(phi) * math.sin(alpha), math.cos(alpha)) if beta == 0.0 else alpha
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    for k, val in (("lat-geod-deg", 45.0), ("long-gc-deg", 0.0), ("h-sl-ft", h_m / FT), ("psi-true-deg", 0.0),
                   ("phi-rad", phi), ("theta-rad", theta),
                   ("u-fps", v_m_s * ca * cb / FT), ("v-fps", v_m_s * sb / FT), ("w-fps", v_m_s * sa * cb / FT),
                   ("p-rad_sec", -psidot * math.sin(theta)), ("q-rad_sec", psidot * math.sin(phi) * math.cos(theta)),
                   ("r-rad_sec", psidot * math.cos(phi) * math.cos(theta))):
        f[f"ic/{k}"] = val


def _residual(probe, h_m: float, v_m_s: float, x, half_span_m: float, psidot: float = 0.0) -> np.ndarray:
    f = probe.fdm
    alpha, lat, thr, de, da, dr = (float(c) for c in x)
    beta, phi = (lat, 0.0) if psidot == 0.0 else (0.0, lat)
    _set_state(f, h_m, v_m_s, alpha, beta, phi, psidot)
    run_ic_keeping_engines(f)
    with probe._rigid_body_held():
        f["fcs/elevator-cmd-norm"], f["fcs/aileron-cmd-norm"], f["fcs/rudder-cmd-norm"] = de, da, dr
        f["fcs/pitch-trim-cmd-norm"] = f["fcs/roll-trim-cmd-norm"] = f["fcs/yaw-trim-cmd-norm"] = 0.0
        f["fcs/throttle-cmd-norm"] = thr
        return _settled_accelerations(f, probe.dt_s, half_span_m)


def _settled_accelerations(f, dt_s: float, half_span_m: float) -> np.ndarray:
    """The held run's residual once it has settled (module docstring): chunks of ``CHUNK_S``."""
    prev, t = None, 0.0
    while True:
        for _ in range(int(round(CHUNK_S / dt_s))):
            f.run()
        t += CHUNK_S
        acc = np.array([f[p] for p in ACCELS])
        acc[:3] *= FT
        acc[3:] *= half_span_m
        if t >= SETTLE_S and (t >= SETTLE_MAX_S or np.max(np.abs(acc - prev)) < SETTLED):
            return acc
        prev = acc


def held_level_trim(probe, altitude_m: float, airspeed_m_s: float, x0=(0.1, 0.0, 0.7, 0.0, 0.0, 0.0),
                    iterations: int = 15, tol: float = 3e-3, turn_rate_rad_s: float = 0.0) -> HeldTrim:
    """The level trim of the module docstring at (h, V), from the guess ``x0``.

    ``turn_rate_rad_s`` 0: straight (x0[1] = beta); otherwise the coordinated turn at that
    rate (x0[1] = phi, positive right wing down: a positive rate is a right turn).
    """
    f = probe.fdm
    half_span = 0.5 * f["metrics/bw-ft"] * FT
    if not all(f[f"propulsion/engine[{i}]/set-running"] for i in range(probe.n_engines)):
        mixtures = [f[f"fcs/mixture-cmd-norm[{i}]"] for i in range(probe.n_engines)]
        probe._set_level_ic(altitude_m, airspeed_m_s, x0[0])  # engines started (once: a restart marches them)
        for i, m in enumerate(mixtures):
            f[f"fcs/mixture-cmd-norm[{i}]"] = m
    x = np.array(x0, dtype=float)
    r = _residual(probe, altitude_m, airspeed_m_s, x, half_span, turn_rate_rad_s)
    for _ in range(iterations):
        if np.linalg.norm(r) < tol:
            break
        jac = np.empty((6, 6))
        for k in range(6):
            xk = x.copy()
            xk[k] += STEP[k]
            jac[:, k] = (_residual(probe, altitude_m, airspeed_m_s, xk, half_span, turn_rate_rad_s) - r) / STEP[k]
        dx = np.linalg.lstsq(jac, -r, rcond=None)[0]
        scale = min(1.0, 0.1 / max(np.max(np.abs(dx)), 1e-12))  # at most 0.1 (rad or command) per step
        for _ in range(5):  # backtracking: accept the step when the residual shrinks
            xn = x + scale * dx
            xn[2] = min(max(xn[2], 0.0), 1.0)
            rn = _residual(probe, altitude_m, airspeed_m_s, xn, half_span, turn_rate_rad_s)
            if np.linalg.norm(rn) < np.linalg.norm(r):
                break
            scale *= 0.5
        x, r = xn, rn
    qs = f["aero/qbar-psf"] * f["metrics/Sw-sqft"]
    if iterations > 0:  # leave the fdm at the solution
        _residual(probe, altitude_m, airspeed_m_s, x, half_span, turn_rate_rad_s)
    return HeldTrim(*(float(c) for c in x), residual=float(np.linalg.norm(r)),
                    aileron_rad=f["fcs/left-aileron-pos-rad"], rudder_rad=f["fcs/rudder-pos-rad"],
                    thrust_n=f["forces/fbx-prop-lbs"] * LBF,
                    propulsion_roll_moment_n_m=f["moments/l-prop-lbsft"] * LBF * FT,
                    cl=f["forces/fwz-aero-lbs"] / qs, converged=bool(np.linalg.norm(r) < tol))
