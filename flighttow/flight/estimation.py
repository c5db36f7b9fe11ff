"""State estimation for the orbit autopilot: from ``sensors.Readings`` to the state the loops fly on.

Plain Python (no JSBSim). ``Estimator.update(readings, throttle, cmd)`` runs once per control step
dt and returns ``(EstimatedState, tow force estimate (N, ENU), wind estimate (m/s, ENU))``; the
state has the fields of ``jsbsim_fdm.FdmState`` the autopilot reads. Equations (ENU; C the AHRS's
body -> ENU rotation; f_b the accelerometer's specific force; g = (0, 0, -g0)):

Position and velocity: a loosely coupled GPS/inertial complementary filter. Between fixes

    a = C f_b + g,      p <- p + v dt + a dt^2 / 2,      v <- v + a dt,

and a fix (p_m, v_m) taken at t_f (delivered ``latency`` later) corrects with the residual
against the estimate stored AT t_f (the delayed-measurement form; the correction is applied to
the current estimate and to the stored ones after t_f):

    p <- p + (T / tau_p) (p_m - p(t_f))  (horizontal),      v <- v + (T / tau_v) (v_m - v(t_f)),

T = 1 / GPS rate, tau_p = 1 s, tau_v = 0.5 s (first-order error dynamics: an accelerometer
error delta_a leaves delta_a tau_v in v; GPS white noise is averaged over ~tau).
Altitude: the barometer, h <- h + v_z dt + (dt / tau_h) (h_baro - h), tau_h = 1 s (the baro is the
height reference of PX4/ArduPilot's estimators; the GPS's vertical error is 1.5x its horizontal).

Airspeed: the pitot's, low-passed (tau 0.1 s). Angle of attack: the vane's (low-passed, 0.05 s)
where the class has one (``sensors.AOA_VANE``), else from the lift with the point-mass model
(``specs`` lift slope and drag polar): body z force balance L cos a + D sin a = F_z,b - m f_z,b
(thrust along body x; F_b = C^T F the tow force estimate) gives

    C_L = (F_z,b - m f_z,b - D sin a) / (q S cos a),    alpha = alpha_0 + C_L / C_L_alpha

(a and D from the previous step; q = rho(h_c) V^2 / 2). Wind: the wind triangle
w = v - V C x_w(alpha, beta) (x_w = (cos a cos b, sin b, sin a cos b) in body axes) sampled at each
fix and averaged over the last orbit period (at most 60 s): over a whole orbit a heading-fixed
error (airspeed scale, alpha bias) averages out. Sideslip: kinematic, v_a = v - w,
beta = asin(y_b . v_a / |v_a|). Wind-axis bank: x_w = C x_w,b, z_w = (x_w x y_b) / |.|,
y_w = z_w x x_w, mu = atan2(-y_w,up, -z_w,up) (the bank of the lift about the air velocity).

Thrust: the point-mass engine model, T = T_avail(V) r(throttle) with r the inverse of the airframe's
throttle law (``Airframe.throttle_for``) at the last command, not JSBSim's thrust. Tow force: the
load cell's tension (low-passed, 0.5 s; without a load cell the equilibrium's) along the direction
the cable model predicts: the start force's components in the orbit's rotating frame (outward
e_r, along-track e_t, up) -- the rotating-frame equilibrium (Eqs. 33-36) for an orbit start, the
straight-tow steady state for a straight one -- evaluated at the estimated azimuth about the
current command's centre.

Tests: tests/test_sensors.py (the wind-axis bank against ``jsbsim_fdm.wind_axis_bank``; the filter's
steady error and noise against their closed forms; a flight's estimate errors against the
sensors' sigmas; determinism).
"""

from __future__ import annotations

import bisect
import math
from collections import deque

import numpy as np

from ..atmosphere import isa
from ..units import G0

TAU_POS_S = 1.0
TAU_VEL_S = 0.5
TAU_BARO_S = 1.0
TAU_AIRSPEED_S = 0.1
TAU_ALPHA_S = 0.05
TAU_TENSION_S = 0.5
WIND_WINDOW_MAX_S = 60.0


class EstimatedState:
    """The state the autopilot flies on (the ``FdmState`` fields it reads; SI, ENU, radians)."""

    __slots__ = ("t_s", "pos_enu_m", "vel_enu_m_s", "euler_rad", "rates_b_rad_s", "alpha_rad", "beta_rad",
                 "airspeed_m_s", "bank_wind_rad", "thrust_n", "c_enu_b", "altitude_m")

    def __init__(self, **kw):
        for k, v in kw.items():
            setattr(self, k, v)

    @classmethod
    def of(cls, t_s, pos_enu_m, vel_enu_m_s, euler_rad, rates_b_rad_s, alpha_rad, beta_rad, airspeed_m_s,
           bank_wind_rad, thrust_n, c_enu_b, altitude_m) -> "EstimatedState":
        """The same as the keyword constructor, positional (the per-step path: no keyword dict)."""
        e = cls.__new__(cls)
        e.t_s, e.pos_enu_m, e.vel_enu_m_s, e.euler_rad, e.rates_b_rad_s = t_s, pos_enu_m, vel_enu_m_s, euler_rad, rates_b_rad_s
        e.alpha_rad, e.beta_rad, e.airspeed_m_s, e.bank_wind_rad = alpha_rad, beta_rad, airspeed_m_s, bank_wind_rad
        e.thrust_n, e.c_enu_b, e.altitude_m = thrust_n, c_enu_b, altitude_m
        return e


def wind_axis_bank_enu(c_enu_b, alpha_rad: float, beta_rad: float) -> float:
    """Bank mu of the lift about the air velocity from the body -> ENU rotation and alpha, beta (module docstring), rad."""
    ca, sa, cb, sb = math.cos(alpha_rad), math.sin(alpha_rad), math.cos(beta_rad), math.sin(beta_rad)
    x0, x1, x2 = ca * cb, sb, sa * cb
    (c00, c01, c02), (c10, c11, c12), (c20, c21, c22) = c_enu_b
    xw0, xw1, xw2 = c00 * x0 + c01 * x1 + c02 * x2, c10 * x0 + c11 * x1 + c12 * x2, c20 * x0 + c21 * x1 + c22 * x2
    z0, z1, z2 = xw1 * c21 - xw2 * c11, xw2 * c01 - xw0 * c21, xw0 * c11 - xw1 * c01  # x_w x y_b
    n = math.sqrt(z0 ** 2 + z1 ** 2 + z2 ** 2)
    z0, z1, z2 = z0 / n, z1 / n, z2 / n
    yw_up = z0 * xw1 - z1 * xw0
    return math.atan2(-yw_up, -z2)


def _rot(c, v):
    """C v for a 3 x 3 nested sequence and a 3-vector (floats)."""
    return [c[i][0] * v[0] + c[i][1] * v[1] + c[i][2] * v[2] for i in range(3)]


class Estimator:
    """The filters of the module docstring for one flight.

    ``ac``/``fr``: the point-mass spec and airframe (lift, polar, throttle law); ``autopilot``:
    its command and available thrust; ``suite``: the ``SensorSuite``; ``st0``/``force0_enu_n``:
    the start (the filter starts converged on the first readings; the force gives the cable
    model's direction); ``throttle0``: the start's throttle.
    """

    def __init__(self, ac, fr, autopilot, suite, st0, force0_enu_n, throttle0: float):
        self.ac, self.fr, self.ap, self.suite = ac, fr, autopilot, suite
        self.dt = suite.dt_s
        # the low-pass gains min(dt / tau, 1) of the module docstring, once
        self._g_baro, self._g_alpha = min(self.dt / TAU_BARO_S, 1.0), min(self.dt / TAU_ALPHA_S, 1.0)
        self._g_air, self._g_tension = min(self.dt / TAU_AIRSPEED_S, 1.0), min(self.dt / TAU_TENSION_S, 1.0)
        g = suite.spec.gps
        self._kp, self._kv = min(1.0 / (g.rate_hz * TAU_POS_S), 1.0), min(1.0 / (g.rate_hz * TAU_VEL_S), 1.0)
        self._gps_rate = g.rate_hz
        self._ratio_grid = np.linspace(0.0, 1.0, 201).tolist()
        self._thr_grid = [fr.throttle_for(r) for r in self._ratio_grid]  # increasing: bisect inverts it
        self._pm = (float(ac.cl_alpha), float(ac.alpha0_rad), float(ac.cd0), float(ac.k_induced), float(ac.area_m2),
                    float(ac.mass_kg))
        self._throttle = float(throttle0)
        # the autopilot's available thrust with its spec's numbers looked up once (a subclass's own law: called)
        from .autopilot import OrbitAutopilot

        self._own_thrust_law = getattr(type(autopilot), "thrust_available_n", None) is not OrbitAutopilot.thrust_available_n
        if not self._own_thrust_law:
            self._power_limited, self._power_max_w = autopilot.ac.power_limited, autopilot.ac.power_max_w
            self._v_floor_m_s, self._thrust_max_n = autopilot.fr.v_floor_m_s, autopilot.ac.thrust_max_n
        self._hist: deque = deque(maxlen=max(4, int(math.ceil((g.latency_s + 2.0 / g.rate_hz) / self.dt)) + 2))
        self._wind_samples: deque = deque()
        self._wind_sum = [0.0, 0.0, 0.0]
        r = suite.read(st0, force0_enu_n)
        p, v = suite.initial_fix(st0)
        self.p, self.v = list(p), list(v)
        self.h = r.baro_altitude_m
        self.v_air = r.airspeed_m_s
        self.alpha = r.alpha_vane_rad if r.alpha_vane_rad is not None else float(ac.alpha0_rad + fr.cl_design / ac.cl_alpha)
        self.beta = 0.0
        self._rho = float(isa(autopilot.cmd.altitude_m)[2])
        f0 = [float(x) for x in force0_enu_n]
        t0 = math.sqrt(sum(x * x for x in f0))
        self.tension = r.tension_n if r.tension_n is not None else t0
        self._t_model = t0
        self._dir_rot = self._to_rot(f0, self.p) if t0 > 0 else (0.0, 0.0, 0.0)
        if t0 > 0:
            self._dir_rot = tuple(x / t0 for x in self._dir_rot)
        self.alpha = self._alpha(r, self._force_enu())
        self.wind = self._triangle(r.c_enu_b)
        self._wind_samples.append(list(self.wind))
        self._wind_sum = list(self.wind)
        self._first = r

    def _frame(self, p):
        """Outward and along-track unit vectors (ENU, horizontal) at position p about the current command."""
        cmd = self.ap.cmd
        dx, dy = p[0] - cmd.centre_enu_m[0], p[1] - cmd.centre_enu_m[1]
        rr = max(math.hypot(dx, dy), 1e-6)
        er = (dx / rr, dy / rr)
        d = cmd.direction
        return er, (-d * er[1], d * er[0])

    def _to_rot(self, f, p):
        """ENU force -> (outward, along-track, up) components at p."""
        er, et = self._frame(p)
        return (f[0] * er[0] + f[1] * er[1], f[0] * et[0] + f[1] * et[1], f[2])

    def _force_enu(self):
        """Tow force estimate: the tension along the model's rotating-frame direction, N (ENU)."""
        if self._t_model <= 0.0:
            return (0.0, 0.0, 0.0)
        cmd = self.ap.cmd  # _frame(self.p), written out
        dx, dy = self.p[0] - cmd.centre_enu_m[0], self.p[1] - cmd.centre_enu_m[1]
        rr = max(math.hypot(dx, dy), 1e-6)
        er0, er1 = dx / rr, dy / rr
        d = cmd.direction
        et0, et1 = -d * er1, d * er0
        dr, dt, dz = self._dir_rot
        t = self.tension
        return (t * (dr * er0 + dt * et0), t * (dr * er1 + dt * et1), t * dz)

    def _alpha(self, r, force):
        """Alpha from the vane, or from the lift (module docstring)."""
        if r.alpha_vane_rad is not None:
            return self.alpha + (r.alpha_vane_rad - self.alpha) * self._g_alpha
        cla, a0, cd0, k, area, mass = self._pm
        qs = 0.5 * self._rho * self.v_air * self.v_air * area
        c = r.c_enu_b
        fz_b = c[0][2] * force[0] + c[1][2] * force[1] + c[2][2] * force[2]
        a = self.alpha
        cl_prev = cla * (a - a0)
        drag = qs * (cd0 + k * cl_prev * cl_prev)
        cl = (fz_b - mass * r.specific_force_b_m_s2[2] - drag * math.sin(a)) / (qs * math.cos(a))
        a_new = a0 + cl / cla
        return a + (a_new - a) * self._g_alpha

    def _triangle(self, c):
        """One wind-triangle sample v - V C x_w(alpha, beta), m/s (ENU)."""
        ca, sa, cb, sb = math.cos(self.alpha), math.sin(self.alpha), math.cos(self.beta), math.sin(self.beta)
        va = _rot(c, (self.v_air * ca * cb, self.v_air * sb, self.v_air * sa * cb))
        return [self.v[i] - va[i] for i in range(3)]

    def _wind_update(self, c):
        """Add a triangle sample to the moving average over the last orbit period (module docstring)."""
        s = self._triangle(c)
        self._wind_samples.append(s)
        for i in range(3):
            self._wind_sum[i] += s[i]
        period = 2.0 * math.pi / max(self.ap.cmd.omega_rad_s, 1e-6)
        n_max = max(1, int(round(min(period, WIND_WINDOW_MAX_S) * self._gps_rate)))
        while len(self._wind_samples) > n_max:
            old = self._wind_samples.popleft()
            for i in range(3):
                self._wind_sum[i] -= old[i]
        n = len(self._wind_samples)
        self.wind = [self._wind_sum[i] / n for i in range(3)]

    def _propagate(self, r):
        """Inertial prediction over one step and the baro's altitude correction."""
        dt = self.dt
        (c00, c01, c02), (c10, c11, c12), (c20, c21, c22) = r.c_enu_b
        f0, f1, f2 = r.specific_force_b_m_s2
        a0, a1, a2 = c00 * f0 + c01 * f1 + c02 * f2, c10 * f0 + c11 * f1 + c12 * f2, c20 * f0 + c21 * f1 + c22 * f2
        a2 -= G0
        p, v = self.p, self.v
        v0, v1, v2 = v
        p[0] += v0 * dt + 0.5 * a0 * dt * dt
        p[1] += v1 * dt + 0.5 * a1 * dt * dt
        p[2] += v2 * dt + 0.5 * a2 * dt * dt
        v[0], v[1], v[2] = v0 + a0 * dt, v1 + a1 * dt, v2 + a2 * dt
        h = self.h + v[2] * dt
        self.h = h + (r.baro_altitude_m - h) * self._g_baro

    def _fuse_gps(self, fixes):
        """Delayed-measurement corrections from the fixes delivered this step (module docstring)."""
        for t_f, pm, vm in fixes:
            h = self._hist
            k = len(h) - 1
            while k > 0 and h[k][0] > t_f + 0.5 * self.dt:  # the stored estimate at (nearest) t_f
                k -= 1
            _, ph, vh = self._hist[k]
            dp = [self._kp * (pm[i] - ph[i]) for i in range(2)] + [0.0]
            dv = [self._kv * (vm[i] - vh[i]) for i in range(3)]
            for j in range(k, len(self._hist)):
                _, ph_j, vh_j = self._hist[j]
                for i in range(3):
                    ph_j[i] += dp[i]
                    vh_j[i] += dv[i]
            for i in range(3):
                self.p[i] += dp[i]
                self.v[i] += dv[i]

    def _thrust_available(self, airspeed_m_s: float) -> float:
        """``OrbitAutopilot.thrust_available_n`` with the spec's numbers looked up once."""
        if self._own_thrust_law:
            return self.ap.thrust_available_n(airspeed_m_s)
        if self._power_limited:
            return self._power_max_w / max(airspeed_m_s, self._v_floor_m_s)
        return self._thrust_max_n

    def _ratio(self, throttle: float) -> float:
        """Thrust fraction of the airframe's throttle law at ``throttle`` (its inverse, linear between 201 points)."""
        tg, rg = self._thr_grid, self._ratio_grid
        j = bisect.bisect_left(tg, throttle)
        if j <= 0:
            return rg[0]
        if j >= len(tg):
            return rg[-1]
        return rg[j - 1] + (rg[j] - rg[j - 1]) * (throttle - tg[j - 1]) / max(tg[j] - tg[j - 1], 1e-12)

    def update(self, st, force_enu_n, throttle: float):
        """One control step: read the sensors at the true state ``st`` (true tow force ``force_enu_n``),
        filter, and return (EstimatedState, tow force estimate N ENU, wind estimate m/s ENU)."""
        if self._first is not None:  # the readings the filter was started on are this step's
            r, self._first = self._first, None
        else:
            r = self.suite.read(st, force_enu_n)
            self._propagate(r)
        p, v = self.p, self.v
        self._hist.append((r.t_s, p[:], v[:]))
        if r.gps_fixes:
            self._fuse_gps(r.gps_fixes)
            self._wind_update(r.c_enu_b)
        self.v_air += (r.airspeed_m_s - self.v_air) * self._g_air
        if r.tension_n is not None:
            self.tension += (r.tension_n - self.tension) * self._g_tension
        force = self._force_enu()
        self.alpha = alpha = self._alpha(r, force)
        w = self.wind
        va0, va1, va2 = v[0] - w[0], v[1] - w[1], v[2] - w[2]
        van = max(math.sqrt(va0 ** 2 + va1 ** 2 + va2 ** 2), 1.0)
        c = r.c_enu_b
        self.beta = beta = math.asin(max(-1.0, min(1.0, (c[0][1] * va0 + c[1][1] * va1 + c[2][1] * va2) / van)))
        self._throttle = float(throttle)
        ratio = self._ratio(self._throttle)
        thrust = ratio * self._thrust_available(self.v_air)
        pe = st.pos_enu_m
        geo = float(st.altitude_m) - float(pe[2])  # geodetic height - local z (earth curvature; geometry)
        est = EstimatedState.of(r.t_s, (p[0], p[1], self.h - geo), (v[0], v[1], v[2]), r.euler_rad, r.rates_b_rad_s,
                                alpha, beta, self.v_air, wind_axis_bank_enu(c, alpha, beta), thrust, c, self.h)
        return est, force, tuple(self.wind)
