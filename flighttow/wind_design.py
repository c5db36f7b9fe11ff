"""Tow-point paths that hold the drogue over its target in a steady wind.

In a steady wind the cable has no quasi-stationary state in the frame rotating with the
aircraft; behind a closed ground-fixed path of period T it has a periodic one (the paper's
closing section; ``flighttow.periodic``). Two facts make the mean of the drogue's periodic
motion easy to place:

* **horizontal translation invariance**: the wind depends on altitude only (uniform or a power
  law in z), so moving the whole path by (dx, dy) moves the periodic state, and the drogue's
  mean, by exactly (dx, dy). The centre that puts the mean on a target ground point is
  c = c_0 + (target - mean_0), one periodic solve;
* **altitude**: lowering the path by dh lowers the drogue by about dh in a uniform wind (not
  exactly: the air density changes with altitude), so the tow-point altitude that puts the
  drogue's mean altitude on the target is found by a secant iteration on
  f(h) = z_mean(h) - z_target, each step one periodic solve started from the previous state
  moved by the step, safeguarded by bisection once the root is bracketed. In a sheared wind
  f is far from linear: the light baseline in 5 (z / 10 m)^0.14 m/s puts its drogue at 1391,
  658, -174 and -588 m for tow points at 2868, 2200, 2000 and 1800 m (n = 40, measured), as
  the drogue sinks into the slow air near the ground; between tow points at 1898.9 and 1899.7 m
  its mean jumps from -398 to +265 m (two branches of periodic states), so no tow-point
  altitude holds it at 0 m there: ``compensate`` says so (ValueError) instead of iterating on.

The aircraft holds its airspeed V_a while it tracks the ground-fixed circle (the orbit
autopilot), so its ground speed varies round the circle: on a circle of radius r with tangent
t-hat and radial n-hat, V_g t-hat - w = V_a-direction, |V_g t-hat - w| = V_a gives

    V_g(phi) = w . t-hat + sqrt(V_a^2 - (w . n-hat)^2),     phi' = d V_g / r,

period T = int_0^2pi r dphi / V_g(phi) (exact, by quadrature) and the timing along the path
fitted by ``TowPath``'s first harmonic of phase, Theta(t) - omega t = a sin wt + b (cos wt - 1)
(least squares on the exact phi(t); the remainder is O((w / V_a)^2) of the phase).
``airspeed_circle`` builds that path. A wind at or above the airspeed leaves no circle to fly:
ValueError.

Tests (tests/test_wind_design.py): the airspeed circle's ground speed against the closed form
and its period against a direct quadrature, zero wind = the constant-rate circle; the
compensation puts the periodic drogue mean on the target (within its tolerance) and the
translation invariance holds to round-off (two centres, same shape).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .specs import check_range
from .tow_path import TowPath


def ground_speed_on_circle(phi_rad, airspeed_m_s: float, wind_en_m_s, direction: int = 1):
    """Ground speed V_g(phi) on a circle flown at constant airspeed in a horizontal wind (m/s).

    ``phi_rad``: azimuth of the aircraft about the centre (counter-clockwise from east);
    ``wind_en_m_s``: (east, north) air velocity. Raises ValueError when the wind's component
    across the track reaches the airspeed somewhere (no such circle).
    """
    phi = np.asarray(phi_rad, dtype=float)
    we, wn = float(wind_en_m_s[0]), float(wind_en_m_s[1])
    d = 1 if direction >= 0 else -1
    w_t = d * (-we * np.sin(phi) + wn * np.cos(phi))
    w_n = we * np.cos(phi) + wn * np.sin(phi)
    disc = airspeed_m_s**2 - w_n**2
    if np.any(disc <= 0) or np.any(w_t + np.sqrt(np.maximum(disc, 0.0)) <= 0):
        raise ValueError(f"wind-speed: a wind of {math.hypot(we, wn):.1f} m/s is not slower than the airspeed "
                         f"{airspeed_m_s:.1f} m/s: no ground-fixed orbit can be flown")
    return w_t + np.sqrt(disc)


def airspeed_circle(radius_m: float, airspeed_m_s: float, altitude_m: float, wind_en_m_s, *,
                    centre_en_m=(0.0, 0.0), direction: int = 1, samples: int = 2048) -> TowPath:
    """The ground-fixed circle flown at constant airspeed, as a ``TowPath`` (see the module docstring).

    Starts at azimuth 0 (east of the centre), like the flight. Period exact (quadrature over
    ``samples`` azimuths); the timing's first harmonic fitted by least squares.
    """
    r = check_range("radius", radius_m, 0, 1e5, lo_open=True, unit="m")
    va = check_range("airspeed", airspeed_m_s, 0, 1000, lo_open=True, unit="m/s")
    d = 1 if direction >= 0 else -1
    # t(psi) along the path, psi = d (phi - 0) the angle travelled, by the trapezoid rule (periodic: spectral)
    psi = np.linspace(0.0, 2.0 * math.pi, samples + 1)
    vg = ground_speed_on_circle(d * psi, va, wind_en_m_s, d)
    dt = r / vg
    t = np.concatenate([[0.0], np.cumsum(0.5 * (dt[1:] + dt[:-1]) * np.diff(psi))])
    period = float(t[-1])
    w = 2.0 * math.pi / period
    # psi(t) - w t = a sin(w t) + b (cos(w t) - 1), least squares
    wt = w * t[:-1]
    A = np.stack([np.sin(wt), np.cos(wt) - 1.0], axis=1)
    a, b = np.linalg.lstsq(A, psi[:-1] - wt, rcond=None)[0]
    return TowPath(radius_m=r, omega_rad_s=w, altitude_m=altitude_m, centre_east_m=float(centre_en_m[0]),
                   centre_north_m=float(centre_en_m[1]), direction=d, speed_sin=float(a), speed_cos=float(b))


def shifted_state(x0: np.ndarray, dx_m: float = 0.0, dy_m: float = 0.0, dz_m: float = 0.0) -> np.ndarray:
    """A cable state (6n,) translated by (dx, dy, dz) (velocities unchanged)."""
    x = np.array(x0, dtype=float, copy=True)
    n = x.size // 6
    pos = x[: 3 * n].reshape(n, 3)
    pos += (dx_m, dy_m, dz_m)
    return x


@dataclass
class Compensation:
    """A path whose periodic drogue mean sits on the target: the path, its periodic state, the
    target (ENU, m) and the iterations (each: tow-point altitude, drogue mean, solve time)."""

    path: TowPath
    state: object
    target_enu_m: np.ndarray
    history: list = field(default_factory=list)

    @property
    def offset_from_target_m(self) -> float:
        """Horizontal distance of the periodic drogue mean from the target, m."""
        m = self.state.drogue_mean_enu_m
        return float(math.hypot(m[0] - self.target_enu_m[0], m[1] - self.target_enu_m[1]))

    @property
    def altitude_error_m(self) -> float:
        """Periodic drogue mean altitude minus the target's, m."""
        return float(self.state.drogue_mean_enu_m[2] - self.target_enu_m[2])


def compensate(model, path0: TowPath, target_enu_m=(0.0, 0.0, 0.0), *, altitude_tol_m: float = 1.0,
               max_iter: int = 12, fold_m: float = 2.0, solve=None, log=None, **solve_options) -> Compensation:
    """Move ``path0`` (centre and altitude) so that the drogue's periodic mean sits on the target.

    ``model``: the ``CableModel`` in its wind; ``solve(model, path, x0) -> PeriodicState``
    (default ``flighttow.periodic.solve_periodic`` with ``solve_options``). Horizontal: exact by
    translation; altitude: secant iteration to ``altitude_tol_m``, bisection once bracketed.
    Raises ValueError (naming drogue-altitude) when the bracket shrinks below ``fold_m`` with the
    drogue's mean still far above on one side and below on the other (a jump between two
    branches of periodic states: no path reaches that target), SolverError when the iteration
    does not converge in ``max_iter`` solves.
    """
    import time

    from .errors import SolverError

    if solve is None:
        from .periodic import solve_periodic

        def solve(m, p, x0):
            """One periodic solve, from x0 when given; if that fails, from the calm start, and then
            by plain periods (Picard: slow but it converged where the accelerated solvers stalled,
            e.g. with the drogue near the ground in a sheared wind, measured)."""
            tries = ([{"x0": x0}] if x0 is not None else []) + [{}, {"method": "picard", "max_periods": 400}]
            for k, extra in enumerate(tries):
                try:
                    return solve_periodic(m, p, **{**solve_options, **extra})
                except SolverError:
                    if k == len(tries) - 1:
                        raise

    target = np.asarray(target_enu_m, dtype=float)
    path, x0 = path0, None
    hist = []
    h_prev = f_prev = None
    lo = hi = None  # tow-point altitudes known to put the drogue below / above the target
    f_lo = f_hi = None
    good = None     # (path, x0) of the last solve that succeeded, moved onto the target horizontally
    for it in range(max_iter):
        t0 = time.perf_counter()
        try:
            st = solve(model, path, x0)
        except SolverError:
            if good is None:
                raise
            # no periodic state found there (e.g. the drogue far down in a sheared wind's slow
            # air): step back halfway towards the last altitude that had one
            h_bad = path.altitude_m
            hist.append({"altitude_m": h_bad, "failed": True, "solve_s": time.perf_counter() - t0})
            if log:
                log(f"compensation {it}: no periodic state at tow point altitude {h_bad:.1f} m; stepping back")
            g_path, g_x0 = good
            # a bound from a failed solve has no drogue altitude to report in the fold message
            if f_prev > 0 and (lo is None or h_bad > lo):
                lo, f_lo = h_bad, None
            elif f_prev <= 0 and (hi is None or h_bad < hi):
                hi, f_hi = h_bad, None
            h_new = 0.5 * (h_bad + g_path.altitude_m)
            path, x0 = g_path.with_(altitude_m=h_new), shifted_state(g_x0, 0.0, 0.0, h_new - g_path.altitude_m)
            continue
        mean = st.drogue_mean_enu_m
        f = float(mean[2] - target[2])
        # horizontal: exact translation of this state's mean onto the target
        dx, dy = float(target[0] - mean[0]), float(target[1] - mean[1])
        hist.append({"altitude_m": path.altitude_m, "centre_en_m": [path.centre_east_m, path.centre_north_m],
                     "drogue_mean_enu_m": [float(v) for v in mean], "solve_s": time.perf_counter() - t0})
        if log:
            log(f"compensation {it}: tow point altitude {path.altitude_m:.1f} m, drogue mean "
                f"({mean[0]:.1f}, {mean[1]:.1f}, {mean[2]:.1f}) m")
        moved = path.with_(centre_east_m=path.centre_east_m + dx, centre_north_m=path.centre_north_m + dy)
        if abs(f) <= altitude_tol_m:
            # the translated state is the periodic state of the moved path (translation invariance)
            st = _translated(st, moved, dx, dy)
            return Compensation(moved, st, target, hist)
        h = path.altitude_m
        if f > 0:
            if hi is None or h < hi:
                hi, f_hi = h, f
        elif lo is None or h > lo:
            lo, f_lo = h, f
        if lo is not None and hi is not None and f_lo is not None and f_hi is not None and hi - lo < fold_m:
            raise ValueError(
                f"drogue-altitude: no tow-point altitude puts the drogue's mean at {target[2]:g} m in this wind: between tow "
                f"points at {lo:.1f} and {hi:.1f} m its periodic mean altitude jumps from {target[2] + f_lo:.0f} to "
                f"{target[2] + f_hi:.0f} m (two branches of periodic states: the drogue held up by the wind, or sunk "
                "into the slower air near the ground); choose a target outside that gap")
        step = -f if f_prev is None or f == f_prev else -f * (h - h_prev) / (f - f_prev)
        step = float(np.clip(step, -0.5 * max(h, 1.0), 0.5 * max(h, 1.0)))
        if lo is not None and hi is not None and not lo < h + step < hi:
            step = 0.5 * (lo + hi) - h  # the secant left the bracket: bisect
        h_prev, f_prev = h, f
        good = (moved, shifted_state(st.x0, dx, dy))
        path = moved.with_(altitude_m=h + step)
        x0 = shifted_state(st.x0, dx, dy, step)
    raise SolverError(f"compensation: drogue mean altitude still {f:+.1f} m off the target after {max_iter} periodic solves")


def _translated(st, path: TowPath, dx: float, dy: float):
    """The periodic state moved horizontally by (dx, dy) onto ``path`` (exact: see the module docstring)."""
    from dataclasses import replace

    shift = np.array([dx, dy, 0.0])
    return replace(st, path=path, x0=shifted_state(st.x0, dx, dy), towpoint_enu_m=st.towpoint_enu_m + shift,
                   nodes_enu_m=st.nodes_enu_m + shift)
