"""Linear stability of a quasi-stationary cable state (paper Sec. IV.C, Appendix B).

The rotating-frame model dx/dt = f(x) (``flighttow.cable.model.rhs_rotating``, Cartesian
nodes) is linearised at the equilibrium x*: d(dx)/dt = A dx with A = df/dx (Eqs. B1-B3),
by central differences (Eq. B4) with the paper's perturbation rule (Eq. B5):

    A[:, j] = (f(x* + D_j e_j) - f(x* - D_j e_j)) / (2 D_j),   D_j = delta (1 + 1e-3 |x*_j|),
    delta = 1e-6.

Banded evaluation: a node's acceleration depends only on its own state and its neighbours'
positions (tension of the two adjacent segments; the aerodynamic force uses the segment below),
so columns of nodes k, k+3, k+6, ... never touch the same row and can be perturbed at once:
3 node colours x 6 components x 2 signs = 36 evaluations of f for any n. The result equals the
column-by-column Jacobian (tests/test_stability.py checks it to round-off).

Eigenvalues lambda of A are reported in the paper's nondimensional time theta = omega t, i.e.
lambda / omega (Table 3, Figs. 7-8). Classification: stable if every Re(lambda) < 0; a positive
real eigenvalue is a divergence, a positive complex pair a flutter. For each mode: damping ratio
zeta = -Re / |lambda|, frequency |Im| (nondimensional), and the mode shape (node displacements).
The least-damped modes (largest real part) come first. ``eigs="sparse"`` uses ARPACK in
shift-invert mode about several shifts on the slow part of the spectrum; ``"full"`` the dense
LAPACK solver (exact, slower); the tests check the two agree.

Validation as in the paper (Lambert & Nahon): the nonlinear and the linear models integrated
from the same small perturbation stay together (tests/test_stability.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .cable.model import CableModel, rhs_rotating
from .equilibrium import CableEquilibrium

DELTA_BAR = 1e-6


def perturbation_sizes(x: np.ndarray, delta: float = DELTA_BAR) -> np.ndarray:
    """Eq. B5: D_j = delta (1 + 1e-3 |x_j|)."""
    return delta * (1.0 + 1e-3 * np.abs(x))


@dataclass(frozen=True)
class LinearModel:
    """A = df/dx at an equilibrium (dimensional, 1/s), with its state layout."""

    a_matrix: sp.csr_matrix
    x0: np.ndarray
    omega_rad_s: float
    n: int
    axial_top_rad_s: float = 0.0


def _axial_top(model: CableModel) -> float:
    """Highest axial frequency of the chain, 2 c / L_s (rad/s)."""
    c = model.cable
    return 2.0 * c.material.wave_speed_m_s / c.segment_length_m


def linearize(model: CableModel, x0: np.ndarray, omega_rad_s: float, towpoint_rot_m, *, banded: bool = True) -> LinearModel:
    """Central-difference Jacobian of ``rhs_rotating`` at ``x0`` (Eqs. B4-B5).

    ``banded=True`` perturbs every third node at once (36 evaluations); ``banded=False``
    perturbs one state at a time (12 n evaluations, for checking).
    """
    n = model.n
    x0 = np.asarray(x0, dtype=float)
    dx = perturbation_sizes(x0)

    def f(x):
        return rhs_rotating(model, x, omega_rad_s, towpoint_rot_m)

    if not banded:
        cols = np.empty((6 * n, 6 * n))
        for j in range(6 * n):
            e = np.zeros(6 * n)
            e[j] = dx[j]
            cols[:, j] = (f(x0 + e) - f(x0 - e)) / (2.0 * dx[j])
        return LinearModel(sp.csr_matrix(cols), x0, float(omega_rad_s), n, _axial_top(model))

    rows, cols, vals = [], [], []
    node_of_row = np.concatenate([np.repeat(np.arange(n), 3), np.repeat(np.arange(n), 3)])
    for colour in range(3):
        nodes = np.arange(colour, n, 3)
        for comp in range(6):  # 0-2 position x,y,z; 3-5 velocity x,y,z
            base = 0 if comp < 3 else 3 * n
            idx = base + 3 * nodes + comp % 3
            e = np.zeros(6 * n)
            e[idx] = dx[idx]
            df = (f(x0 + e) - f(x0 - e)) / 2.0
            # every row belongs to node i; its only perturbed neighbour in this colour is the
            # node in {i-1, i, i+1} with index = colour (mod 3)
            i = node_of_row
            cand = np.stack([i - 1, i, i + 1])
            pick = cand[np.argmax((cand % 3 == colour) & (cand >= 0) & (cand < n), axis=0), np.arange(6 * n)]
            col = base + 3 * pick + comp % 3
            v = df / dx[col]
            keep = v != 0.0
            rows.append(np.nonzero(keep)[0])
            cols.append(col[keep])
            vals.append(v[keep])
    a = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(6 * n, 6 * n))
    return LinearModel(a, x0, float(omega_rad_s), n, _axial_top(model))


@dataclass(frozen=True)
class Mode:
    """One eigenmode: eigenvalue (nondimensional), damping ratio, frequency, shape (n,3) complex."""

    eigenvalue_nd: complex
    damping_ratio: float
    frequency_nd: float
    shape: np.ndarray

    def as_dict(self) -> dict:
        """JSON-ready summary (contract keys)."""
        return {
            "eigenvalue_nd": [self.eigenvalue_nd.real, self.eigenvalue_nd.imag],
            "damping_ratio": self.damping_ratio,
            "frequency_nd": self.frequency_nd,
        }


@dataclass(frozen=True)
class StabilityResult:
    """Eigen-analysis of an equilibrium; modes sorted least damped (largest real part) first."""

    omega_rad_s: float
    modes: tuple
    full_spectrum: bool
    axial_frequency_rad_s: float | None = None
    """Highest axial frequency of the lumped cable, 2 c / L_s (c = sqrt(E / rho)); modes above half
    of it are the lumping's axial zig-zag modes (``is_axial``). None when not known."""

    def is_axial(self, mode: Mode) -> bool:
        """True for an axial zig-zag mode: |Im lambda| omega above half of ``axial_frequency_rad_s``.

        With the paper's lumping these sit near 2 c / L_s, nearly undamped, and so come high in
        the least-damped list although they are an artefact of the discretisation, not a motion of
        the towed system."""
        w_ax = self.axial_frequency_rad_s
        return w_ax is not None and abs(mode.eigenvalue_nd.imag) * self.omega_rad_s > 0.5 * w_ax

    def least_damped_cable_mode(self) -> Mode:
        """The least-damped mode that is not an axial zig-zag mode (``is_axial``); the least-damped
        of all when every mode held is axial."""
        return next((m for m in self.modes if not self.is_axial(m)), self.modes[0])

    def mode_dict(self, number: int, mode: Mode) -> dict:
        """A mode's JSON entry: the contract keys, its number in the least-damped list (1 first),
        the frequency in rad/s and its period, and its kind (``cable`` or ``axial zig-zag``)."""
        w = abs(mode.eigenvalue_nd.imag) * self.omega_rad_s
        d = mode.as_dict()
        d.update(mode=number, frequency_rad_s=w, period_s=2.0 * np.pi / w if w > 0 else None,
                 decay_rate_1_s=mode.eigenvalue_nd.real * self.omega_rad_s,
                 kind="axial zig-zag" if self.is_axial(mode) else "cable")
        return d

    @property
    def max_real_eigenvalue_nd(self) -> float:
        """Largest real part of the (nondimensional) eigenvalues."""
        return float(self.modes[0].eigenvalue_nd.real)

    @property
    def stable(self) -> bool:
        """True when every eigenvalue has a negative real part."""
        return self.max_real_eigenvalue_nd < 0.0

    @property
    def classification(self) -> str:
        """'stable', 'divergence' (positive real root) or 'flutter' (positive complex pair)."""
        unstable = [m for m in self.modes if m.eigenvalue_nd.real >= 0.0]
        if not unstable:
            return "stable"
        if any(abs(m.eigenvalue_nd.imag) > 1e-9 for m in unstable):
            return "flutter"
        return "divergence"

    def as_dict(self, n_modes: int = 10) -> dict:
        """JSON-ready summary (contract keys)."""
        return {
            "max_real_eigenvalue_nd": self.max_real_eigenvalue_nd,
            "stable": self.stable,
            "classification": self.classification,
            "modes": [self.mode_dict(k, m) for k, m in enumerate(self.modes[:n_modes], 1)],
            "axial_frequency_rad_s": self.axial_frequency_rad_s,
        }


def _modes_from(eigvals, eigvecs, omega, n, count):
    # one entry per complex-conjugate pair (keep Im >= 0), least damped first
    keep = eigvals.imag >= -1e-12
    lam, vec = eigvals[keep], eigvecs[:, keep]
    order = np.argsort(-lam.real)
    out = []
    for k in order[:count]:
        ln = lam[k] / omega
        mag = abs(ln)
        shape = vec[: 3 * n, k].reshape(n, 3)
        big = np.argmax(np.abs(shape).ravel())
        norm = shape.ravel()[big]
        out.append(
            Mode(
                eigenvalue_nd=complex(ln),
                damping_ratio=float(-ln.real / mag) if mag > 0 else 0.0,
                frequency_nd=float(abs(ln.imag)),
                shape=shape / norm if norm != 0 else shape,
            )
        )
    return tuple(out)


def eigen_analysis(lin: LinearModel, *, n_modes: int = 20, eigs: str = "sparse") -> StabilityResult:
    """Eigenvalues and modes of ``lin`` (see the module docstring for ``eigs``)."""
    n, w = lin.n, lin.omega_rad_s
    if eigs == "full" or 6 * n <= 300:
        vals, vecs = scipy.linalg.eig(lin.a_matrix.toarray())
        return StabilityResult(w, _modes_from(vals, vecs, w, n, max(n_modes, 6 * n)), True)
    if eigs != "sparse":
        raise ValueError(f"eigs = {eigs!r} must be 'sparse' or 'full'")
    # The least-damped modes sit at the two ends of the spectrum: the slow drogue and string
    # modes (|lambda| of order omega) and the top of the axial band (near 2 c / L_s, the
    # zig-zag modes, damped only by the skin friction). Shift-invert about both ends.
    a = lin.a_matrix.tocsc()
    found_vals, found_vecs = [], []
    k = min(max(n_modes, 12), 6 * n - 2)
    top = lin.axial_top_rad_s if lin.axial_top_rad_s else 0.0
    for sigma, kk in ((0.0, k), (1j * top, 8)):
        if kk == 8 and top == 0.0:
            continue
        try:
            vals, vecs = spla.eigs(a, k=kk, sigma=sigma, which="LM", tol=1e-9, maxiter=5000)
        except (spla.ArpackNoConvergence, RuntimeError):
            continue
        found_vals.append(vals)
        found_vecs.append(vecs)
    if not found_vals:
        return eigen_analysis(lin, n_modes=n_modes, eigs="full")
    vals = np.concatenate(found_vals)
    vecs = np.concatenate(found_vecs, axis=1)
    # merge duplicates found from several shifts
    order = np.argsort(-vals.real)
    uniq = []
    for i in order:
        if all(abs(vals[i] - vals[j]) > 1e-8 * max(1.0, abs(vals[i])) for j in uniq):
            uniq.append(i)
    vals, vecs = vals[uniq], vecs[:, uniq]
    return StabilityResult(w, _modes_from(vals, vecs, w, n, n_modes), False)


def stability_of(eq: CableEquilibrium, *, n_modes: int = 20, eigs: str = "sparse") -> StabilityResult:
    """Linearise the rotating-frame model at ``eq`` and return its eigen-analysis."""
    from dataclasses import replace

    lin = linearize(eq.model, eq.state(), eq.omega_rad_s, eq.towpoint_rot_m)
    cable = eq.model.cable
    w_ax = 2.0 * cable.material.wave_speed_m_s / cable.segment_length_m
    return replace(eigen_analysis(lin, n_modes=n_modes, eigs=eigs), axial_frequency_rad_s=w_ax)


def max_real_eigenvalue_nd(eq: CableEquilibrium) -> float:
    """Shortcut: the largest real part of the nondimensional eigenvalues at ``eq`` (full spectrum)."""
    return stability_of(eq, n_modes=1, eigs="full").max_real_eigenvalue_nd


__all__ = [
    "DELTA_BAR",
    "LinearModel",
    "Mode",
    "StabilityResult",
    "eigen_analysis",
    "linearize",
    "max_real_eigenvalue_nd",
    "perturbation_sizes",
    "stability_of",
]
