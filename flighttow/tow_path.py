"""A closed (or uniformly drifting) tow-point path of period T, with exact derivatives.

Local ENU frame (x east, y north, z up). The path is given as a shape in polar form about its
centre c = (c_E, c_N) and a timing along it:

    phase        Theta(t) = omega t + a sin(omega t) + b (cos(omega t) - 1)
    azimuth      phi(t)   = phi_0 + d Theta(t)                 (d = +1 counter-clockwise, -1 clockwise)
    radius       rho(phi) = r + e cos(2 (phi - psi_e))         (ellipse-like: semi-axes r + e along
                                                              psi_e, r - e across, to first order in e)
    position     x = c_E + u_E t + rho cos(phi),  y = c_N + u_N t + rho sin(phi),
                 z = h + z_c cos(phi) + z_s sin(phi)           (first harmonic of altitude: a tilt)

Theta(t + T) = Theta(t) + 2 pi with T = 2 pi / omega, so the path is T-periodic when the drift
(u_E, u_N) is zero and repeats shifted by (u_E, u_N) T otherwise (a circle carried by a uniform
wind, for the air-frame check of ``flighttow.periodic``). ``a`` modulates the speed along the
path (wind.md's "speed modulation"), ``b`` the phase ("phase modulation"); the azimuth rate
d omega (1 + a cos(omega t) - b sin(omega t)) stays positive when sqrt(a^2 + b^2) < 1, which is
enforced.

Derivatives (chain rule, exact): Theta' = omega (1 + a cos wt - b sin wt),
Theta'' = -omega^2 (a sin wt + b cos wt); phi' = d Theta', phi'' = d Theta'';
rho' = rho_phi phi', rho'' = rho_phiphi phi'^2 + rho_phi phi'' with rho_phi = -2 e sin 2(phi - psi_e),
rho_phiphi = -4 e cos 2(phi - psi_e); then

    x'  = u_E + rho' cos phi - rho sin phi phi'
    x'' = rho'' cos phi - 2 rho' sin phi phi' - rho cos phi phi'^2 - rho sin phi phi''
    y'  = u_N + rho' sin phi + rho cos phi phi'
    y'' = rho'' sin phi + 2 rho' cos phi phi' - rho sin phi phi'^2 + rho cos phi phi''
    z'  = (z_s cos phi - z_c sin phi) phi',
    z'' = -(z_c cos phi + z_s sin phi) phi'^2 + (z_s cos phi - z_c sin phi) phi''.

With every extra zero and the centre at the origin the path is ``flighttow.tow.CircularTowpoint``
(no ramp), and ``state`` reproduces it bit for bit.

Tests: tests/test_periodic.py (derivatives against central differences, the calm circle equals
``CircularTowpoint`` exactly, closure after one period, validation messages).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .specs import check_range


@dataclass(frozen=True)
class TowPath:
    """Ground-fixed periodic tow-point path (see the module docstring for the formulas).

    Fields (SI): ``radius_m`` r, ``omega_rad_s`` omega (period 2 pi / omega), ``altitude_m`` h,
    ``centre_east_m`` / ``centre_north_m`` c, ``direction`` d (+1 counter-clockwise, -1
    clockwise), ``phase0_rad`` phi_0 (azimuth at t = 0), ``ellipse_m`` e and ``ellipse_angle_rad``
    psi_e, ``altitude_cos_m`` z_c / ``altitude_sin_m`` z_s, ``speed_sin`` a / ``speed_cos`` b
    (dimensionless phase modulation), ``drift_east_m_s`` / ``drift_north_m_s`` (centre velocity;
    zero for a closed path).
    """

    radius_m: float
    omega_rad_s: float
    altitude_m: float
    centre_east_m: float = 0.0
    centre_north_m: float = 0.0
    direction: int = 1
    phase0_rad: float = 0.0
    ellipse_m: float = 0.0
    ellipse_angle_rad: float = 0.0
    altitude_cos_m: float = 0.0
    altitude_sin_m: float = 0.0
    speed_sin: float = 0.0
    speed_cos: float = 0.0
    drift_east_m_s: float = 0.0
    drift_north_m_s: float = 0.0

    def __post_init__(self):
        r = check_range("radius_m", self.radius_m, 0, 1e5, lo_open=True, unit="m")
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 - frozen dataclass
        set_("radius_m", r)
        set_("omega_rad_s", check_range("omega_rad_s", self.omega_rad_s, 0, 10, lo_open=True, unit="rad/s"))
        set_("altitude_m", check_range("altitude_m", self.altitude_m, -500, 20000, unit="m"))
        for k in ("centre_east_m", "centre_north_m"):
            set_(k, check_range(k, getattr(self, k), -1e6, 1e6, unit="m"))
        if self.direction not in (1, -1) or isinstance(self.direction, bool):
            raise ValueError(f"direction = {self.direction!r} is out of range: valid values are +1 (counter-clockwise) or -1 (clockwise)")
        set_("direction", int(self.direction))
        for k in ("phase0_rad", "ellipse_angle_rad"):
            set_(k, check_range(k, getattr(self, k), -100.0, 100.0, unit="rad"))
        set_("ellipse_m", check_range("ellipse_m", self.ellipse_m, -0.5 * r, 0.5 * r, unit="m"))
        for k in ("altitude_cos_m", "altitude_sin_m"):
            set_(k, check_range(k, getattr(self, k), -1e4, 1e4, unit="m"))
        for k in ("speed_sin", "speed_cos"):
            set_(k, check_range(k, getattr(self, k), -0.9, 0.9))
        check_range("phase modulation amplitude hypot(speed_sin, speed_cos)", math.hypot(self.speed_sin, self.speed_cos), 0, 0.9)
        for k in ("drift_east_m_s", "drift_north_m_s"):
            set_(k, check_range(k, getattr(self, k), -100.0, 100.0, unit="m/s"))

    @property
    def period_s(self) -> float:
        """Period T = 2 pi / omega."""
        return 2.0 * math.pi / self.omega_rad_s

    @property
    def drift_m_s(self) -> np.ndarray:
        """Centre velocity (3,) ENU (zero for a closed path)."""
        return np.array([self.drift_east_m_s, self.drift_north_m_s, 0.0])

    @property
    def closed(self) -> bool:
        """True when the path repeats itself after one period (no drift)."""
        return self.drift_east_m_s == 0.0 and self.drift_north_m_s == 0.0

    @property
    def is_circle(self) -> bool:
        """True for a level circle flown at constant rate (no ellipse, tilt or modulation)."""
        return self.ellipse_m == 0.0 and self.altitude_cos_m == 0.0 and self.altitude_sin_m == 0.0 and self.speed_sin == 0.0 and self.speed_cos == 0.0

    def centre_enu_m(self, t: float = 0.0) -> np.ndarray:
        """Centre of the path (3,) at time t (on the ground, z = 0; it moves only with a drift)."""
        return np.array([self.centre_east_m + self.drift_east_m_s * t, self.centre_north_m + self.drift_north_m_s * t, 0.0])

    def phase(self, t: float) -> tuple[float, float, float]:
        """(phi, phi', phi''): azimuth about the centre (rad, counter-clockwise from east) and its rates."""
        w = self.omega_rad_s
        wt = w * t
        c, s = math.cos(wt), math.sin(wt)
        th = wt + self.speed_sin * s + self.speed_cos * (c - 1.0)
        thd = w * (1.0 + self.speed_sin * c - self.speed_cos * s)
        thdd = -w * w * (self.speed_sin * s + self.speed_cos * c)
        d = self.direction
        return self.phase0_rad + d * th, d * thd, d * thdd

    def state(self, t: float):
        """(position, velocity, acceleration) (3,) each, ENU, at time t (exact derivatives)."""
        phi, phid, phidd = self.phase(t)
        c, s = math.cos(phi), math.sin(phi)
        e = self.ellipse_m
        a2 = 2.0 * (phi - self.ellipse_angle_rad)
        rho = self.radius_m + e * math.cos(a2)
        rho_p = -2.0 * e * math.sin(a2)
        rho_pp = -4.0 * e * math.cos(a2)
        rhod = rho_p * phid
        rhodd = rho_pp * phid * phid + rho_p * phidd
        zc, zs = self.altitude_cos_m, self.altitude_sin_m
        p = np.array([
            self.centre_east_m + self.drift_east_m_s * t + rho * c,
            self.centre_north_m + self.drift_north_m_s * t + rho * s,
            self.altitude_m + zc * c + zs * s,
        ])
        v = np.array([
            self.drift_east_m_s + rhod * c - rho * s * phid,
            self.drift_north_m_s + rhod * s + rho * c * phid,
            (zs * c - zc * s) * phid,
        ])
        acc = np.array([
            -rho * s * phidd - rho * c * phid**2 + rhodd * c - 2.0 * rhod * s * phid,
            rho * c * phidd - rho * s * phid**2 + rhodd * s + 2.0 * rhod * c * phid,
            (zs * c - zc * s) * phidd - (zc * c + zs * s) * phid**2,
        ])
        return p, v, acc

    def sample(self, times_s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions, velocities, accelerations (m,3) each at the given times."""
        out = [self.state(float(t)) for t in np.asarray(times_s, float).ravel()]
        return tuple(np.array([o[i] for o in out]).reshape(-1, 3) for i in range(3))

    def with_(self, **changes) -> "TowPath":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def as_dict(self) -> dict:
        """JSON-ready field values."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


__all__ = ["TowPath"]
