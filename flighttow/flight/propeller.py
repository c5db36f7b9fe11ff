"""Propeller thrust and power coefficients by blade-element momentum theory, for JSBSim's propeller tables.

JSBSim's ``<propeller>`` takes C_T(J, beta) and C_P(J, beta), with thrust T = C_T rho n^2 D^4 and
power P = C_P rho n^3 D^5 (n rev/s, D diameter, J = V / (n D), beta the blade angle at 0.75 R).
They are computed here for a blade of constant chord c/R, helical pitch (tan beta(x) =
0.75 tan beta_75 / x at x = r/R) and a thin-section polar, by the classical blade-element
momentum method (Glauert; McCormick, *Aerodynamics, Aeronautics and Flight Mechanics*, Ch. 6):

    phi = atan( V (1 + a) / (Omega r (1 - a')) ),  alpha = beta - phi
    c_l = 2 pi alpha clipped at +-CL_MAX (stalled sections keep CL_MAX),  c_d = CD0 + CD2 alpha^2
    C_n = c_l cos(phi) - c_d sin(phi),  C_t = c_l sin(phi) + c_d cos(phi),  sigma = B c / (2 pi r)
    a / (1 + a)  = sigma C_n / (4 F sin^2 phi),  a' / (1 - a') = sigma C_t / (4 F sin phi cos phi)
    F = (2/pi) acos(exp(-B (1 - x) / (2 x sin phi)))   (Prandtl's tip loss)
    dT = 1/2 rho W^2 B c C_n dr,  dQ = 1/2 rho W^2 B c C_t r dr,  P = Omega Q

solved by damped fixed-point iteration at 40 stations from x = 0.2 to the tip. J below
``J_MIN`` (static) uses J_MIN (the momentum equations have no solution at V = 0 in this form).

Test: tests/test_propeller.py checks the result against momentum theory's ideal efficiency
(no real propeller beats eta_ideal = 2 / (1 + sqrt(1 + 8 C_T / (pi J^2)))) and against the
blade-element limit of a lightly loaded blade.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CL_MAX = 1.2
CD0 = 0.010
CD2 = 0.8
J_MIN = 0.05


@dataclass(frozen=True)
class PropellerGeometry:
    """A propeller: diameter (m), blades, chord over tip radius, the blade-angle range (rad)."""

    diameter_m: float
    blades: int
    chord_over_radius: float
    beta_min_rad: float
    beta_max_rad: float


def _station_loads(x: np.ndarray, j: float, beta75: float, geo: PropellerGeometry):
    """dC_T/dx and dC_P/dx at stations ``x`` (per unit x, nondimensional, n = 1, R = 1)."""
    b, c = geo.blades, geo.chord_over_radius
    omega, v = 2.0 * math.pi, 2.0 * max(j, J_MIN)  # n = 1 rev/s, D = 2 (R = 1): V = J n D
    beta = np.arctan(0.75 * math.tan(beta75) / x)
    sigma = b * c / (2.0 * math.pi * x)
    a, ap = np.zeros_like(x), np.zeros_like(x)
    for _ in range(200):
        phi = np.arctan2(v * (1 + a), omega * x * (1 - ap))
        alpha = beta - phi
        cl = np.clip(2.0 * math.pi * alpha, -CL_MAX, CL_MAX)
        cd = CD0 + CD2 * alpha**2
        cn, ct = cl * np.cos(phi) - cd * np.sin(phi), cl * np.sin(phi) + cd * np.cos(phi)
        s = np.maximum(np.abs(np.sin(phi)), 1e-6)
        f = 2.0 / math.pi * np.arccos(np.clip(np.exp(-b * (1 - x) / (2 * x * s)), 0.0, 1.0))
        f = np.maximum(f, 1e-3)
        k = sigma * cn / (4 * f * s * s)
        kp = sigma * ct / (4 * f * s * np.cos(phi))
        a_new = np.clip(k / np.maximum(1 - k, 0.05), -0.5, 2.0)
        ap_new = np.clip(kp / (1 + kp), -0.5, 0.5)
        if np.max(np.abs(a_new - a)) < 1e-8 and np.max(np.abs(ap_new - ap)) < 1e-8:
            break
        a, ap = a + 0.3 * (a_new - a), ap + 0.3 * (ap_new - ap)
    w2 = (v * (1 + a)) ** 2 + (omega * x * (1 - ap)) ** 2
    dt = 0.5 * w2 * b * c * cn  # per unit r, rho = 1
    dq = 0.5 * w2 * b * c * ct * x
    # C_T = T / (rho n^2 D^4) = T / 16, C_P = P / (rho n^3 D^5) = omega Q / 32
    return dt / 16.0, omega * dq / 32.0


def coefficients(j: float, beta75_rad: float, geo: PropellerGeometry, stations: int = 40) -> tuple:
    """(C_T, C_P) at advance ratio ``j`` and blade angle ``beta75_rad`` (module docstring)."""
    edges = np.linspace(0.2, 1.0, stations + 1)
    x = 0.5 * (edges[1:] + edges[:-1])
    dct, dcp = _station_loads(x, j, beta75_rad, geo)
    dx = np.diff(edges)
    return float(np.sum(dct * dx)), float(np.sum(dcp * dx))


def tables(geo: PropellerGeometry, j_values, beta_values_rad) -> tuple:
    """(C_T, C_P) arrays of shape (len(j), len(beta)) for JSBSim's 2-D propeller tables."""
    ct = np.zeros((len(j_values), len(beta_values_rad)))
    cp = np.zeros_like(ct)
    for i, j in enumerate(j_values):
        for k, beta in enumerate(beta_values_rad):
            ct[i, k], cp[i, k] = coefficients(float(j), float(beta), geo)
    return ct, cp


def ideal_efficiency(ct: float, j: float) -> float:
    """Froude's actuator-disc efficiency at thrust coefficient ``ct`` and advance ratio ``j``."""
    return 2.0 / (1.0 + math.sqrt(1.0 + 8.0 * ct / (math.pi * j * j)))
