"""Closed-loop modes from a flown response: the matrix-pencil fit of a sum of damped exponentials.

After a command step the errors e_j(t) (altitude, airspeed, radius; one row each) of a linear
closed loop are a sum of its modes: e_j(t_k) = c_j + sum_i a_ij z_i^k, z_i = exp(lambda_i dt).
The matrix-pencil method (Hua & Sarkar, IEEE Trans. ASSP 38(5), 1990) stacks the Hankel
matrices Y of the signals (rows k .. k + L, pencil parameter L = N/3), keeps the M leading right
singular vectors V of Y (M from the singular values, above ``rel_tol`` of the largest), and
takes z_i as the eigenvalues of pinv(V1) V2 (V1, V2 the first and last L rows of V);
lambda_i = log(z_i) / dt. A constant offset is a root z = 1 (lambda = 0), reported and dropped.
Tested in ``tests/test_linear_modes.py`` on a synthetic sum of two damped modes (exact roots).
"""

from __future__ import annotations

import math

import numpy as np


def matrix_pencil(signals, dt_s: float, max_order: int = 8, rel_tol: float = 1e-3) -> list:
    """Continuous-time roots lambda (complex, 1/s) fitted to the rows of ``signals`` sampled every ``dt_s``."""
    y = np.atleast_2d(np.asarray(signals, dtype=float))
    n = y.shape[1]
    lp = n // 3
    rows = [np.array([row[k:k + lp + 1] for k in range(n - lp)]) for row in y]
    hank = np.vstack(rows)
    _, sv, vt = np.linalg.svd(hank, full_matrices=False)
    m = int(min(max_order, np.sum(sv > rel_tol * sv[0])))
    v = vt[:m].T
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:])
    return [complex(np.log(zi) / dt_s) for zi in z if abs(zi) > 0]


def amplitudes(signals, dt_s: float, roots) -> np.ndarray:
    """Least-squares amplitudes |a_ij| (signals x roots) of the roots in the signals: the modes' weights."""
    y = np.atleast_2d(np.asarray(signals, dtype=float))
    t = np.arange(y.shape[1]) * dt_s
    basis = np.exp(np.outer(t, np.asarray(roots)))
    coef = np.linalg.lstsq(basis, y.T.astype(complex), rcond=None)[0]
    return np.abs(coef).T


def describe(lam: complex) -> dict:
    """omega_n (rad/s) and zeta of a root (zeta 1 for a real stable root: its time constant is 1/omega_n)."""
    wn = abs(lam)
    return {"real": lam.real, "imag": abs(lam.imag), "wn_rad_s": wn,
            "zeta": (-lam.real / wn) if wn > 0 else None,
            "time_to_half_s": (math.log(2) / -lam.real) if lam.real < 0 else None}
