"""The towed-cable case written as a MoorDyn v2 input file, and a driver that runs it.

Used by ``scripts/bench.py`` (speed side by side) and ``tests/test_moordyn_crosscheck.py``
(physics cross-check). The ``flighttow`` package never imports this module, so it does not need
``moordyn`` (the optional ``bench`` extra).

Mapping of the flighttow model onto MoorDyn v2 (MoorDyn-C, PyPI ``moordyn``)
---------------------------------------------------------------------------
* One line of ``n`` segments (the flighttow cable's n lumped masses + the towpoint = n
  segments). End A is a *free point* (the drogue: its mass and C_D A), end B a *coupled point*
  (the towpoint), moved by the caller every coupling step.
* MoorDyn applies line drag only where a node is under water (z < 0), so the whole case is
  shifted down: the towpoint sits at ``top_z_m`` (default -10 m), ``WtrDpth`` is far below the
  drogue and the "water" density ``WtrDnsty`` is the air density. Gravity and a uniform density
  make the problem invariant under a vertical shift, so flighttow solves it at its own
  altitude and the positions are compared after the shift.
* Drag law: MoorDyn's transverse drag is 1/2 rho C_dn d l |v_n| v_n (d l frontal area), its
  axial drag 1/2 rho C_dt pi d l |v_t| v_t (surface area pi d l), so ``Cd`` = C_n and
  ``CdAx`` = C_t / pi reproduce flighttow's ``drag_law="constant"``. No added mass (Ca = CaAx
  = 0), no bending stiffness, no VIV lift.
* Buoyancy: MoorDyn subtracts the displaced fluid's weight (here air: 1.2 kg/m^3 against the
  cable's 970 kg/m^3, 0.13 %); flighttow has none. To remove it exactly, gravity is raised to
  g' = g rho_c / (rho_c - rho_air) (the line's net weight per length is then rho_c A g) and the
  drogue point gets the volume V = m_d (1 - g / g') / rho_air whose buoyancy cancels the
  excess drogue weight. Masses (inertia) are unchanged.
* Internal damping ``BA`` (default 0, as in flighttow): it acts on strain rates only, so it
  does not change a steady whirl; it is exposed for stability experiments.
* Coupling: within a coupling step MoorDyn moves a coupled point as r0 + v t. The driver passes
  the chord velocity (p(t + dt) - p(t)) / dt so the point lands on the circle at every coupling
  instant (the chord's sagitta, r (omega dt)^2 / 8, is 0.6 mm at dt = 0.02 s).

What differs and cannot be mapped (the discretisations): MoorDyn lumps half a segment's mass and
drag at each end node (the top half-segment's go to the coupled point, i.e. are lost to the
cable dynamics) and spreads each node's drag over the two adjacent half-segments with the
tangent of the chord through its neighbours, while flighttow puts a full segment's mass on
every node, no cable drag on the drogue node, and the drag of the segment below on each other
node. Both converge to the same continuum cable as n grows (first order in 1 / n); the
cross-check test quantifies the difference.
"""

from __future__ import annotations

import contextlib
import math
import os
import struct
import sys
import tempfile
import time
from dataclasses import dataclass

import numpy as np

from flighttow.specs import CableSpec, DrogueSpec
from flighttow.units import G0


@dataclass(frozen=True)
class MoorDynCase:
    """The prescribed circular tow of ``cable`` + ``drogue`` as a MoorDyn system.

    ``drogue_start_m`` is the drogue's initial position in MoorDyn's frame (the IC solver
    only uses it as a first guess); ``towpoint_z_m`` the (constant) towpoint depth.
    """

    cable: CableSpec
    drogue: DrogueSpec
    radius_m: float
    omega_rad_s: float
    cn: float = 1.2
    ct: float = 0.0
    rho_kg_m3: float = 1.225
    towpoint_z_m: float = -10.0
    dt_s: float = 1.9e-3
    scheme: str = "RK4"
    internal_damping_ns: float = 0.0
    depth_margin_m: float = 5000.0

    @property
    def gravity_m_s2(self) -> float:
        """g' that cancels the line's buoyancy in air (see the module docstring)."""
        rc = self.cable.material.density_kg_m3
        return G0 * rc / (rc - self.rho_kg_m3)

    @property
    def drogue_volume_m3(self) -> float:
        """Drogue point volume whose buoyancy cancels the excess weight m_d (g' - g)."""
        return self.drogue.mass_kg * (1.0 - G0 / self.gravity_m_s2) / self.rho_kg_m3

    @property
    def water_depth_m(self) -> float:
        """Sea floor well below the hanging drogue."""
        return -self.towpoint_z_m + self.cable.length_m * 1.05 + self.depth_margin_m

    def towpoint(self, t: float, ramp_s: float = 0.0) -> np.ndarray:
        """Towpoint position (3,) in MoorDyn's frame at time t (optional smooth rate ramp)."""
        w, T = self.omega_rad_s, ramp_s
        if T > 0.0 and t < T:
            u = max(t, 0.0) / T
            th = w * T * (u**3 - u**4 / 2.0)
        else:
            th = w * (t - T / 2.0) if T > 0.0 else w * t
        return np.array([self.radius_m * math.cos(th), self.radius_m * math.sin(th), self.towpoint_z_m])

    def input_text(self, drogue_start_m=None) -> str:
        """The MoorDyn v2 input file (text)."""
        c, d = self.cable, self.drogue
        p_top = self.towpoint(0.0)
        if drogue_start_m is None:
            drogue_start_m = (p_top[0], 0.0, p_top[2] - c.length_m)
        x0, y0, z0 = (float(v) for v in drogue_start_m)
        return "\n".join(
            [
                "--------------------- MoorDyn Input File ------------------------------------",
                "flighttow cross-check: a cable whirled behind a towpoint on a circle (air as 'water')",
                "---------------------- LINE TYPES -----------------------------------------------",
                "TypeName  Diam  Mass/m  EA  BA/-zeta  EI  Cd  Ca  CdAx  CaAx",
                "(name)  (m)  (kg/m)  (N)  (N-s/-)  (N-m^2)  (-)  (-)  (-)  (-)",
                f"cable  {c.diameter_m:.10g}  {c.mass_per_length_kg_m:.10g}  {c.ea_n:.10g}  "
                f"{self.internal_damping_ns:.10g}  0.0  {self.cn:.10g}  0.0  {self.ct / math.pi:.10g}  0.0",
                "---------------------- POINTS ---------------------------------------------------",
                "ID  Attachment  X  Y  Z  Mass  Volume  CdA  Ca",
                "(#)  (word)  (m)  (m)  (m)  (kg)  (m^3)  (m^2)  (-)",
                f"1  Free  {x0:.10g}  {y0:.10g}  {z0:.10g}  {d.mass_kg:.10g}  {self.drogue_volume_m3:.10g}  "
                f"{d.cda_m2:.10g}  0.0",
                f"2  Coupled  {p_top[0]:.10g}  {p_top[1]:.10g}  {p_top[2]:.10g}  0.0  0.0  0.0  0.0",
                "---------------------- LINES ----------------------------------------------------",
                "ID  LineType  AttachA  AttachB  UnstrLen  NumSegs  LineOutputs",
                "(#)  (name)  (#)  (#)  (m)  (-)  (-)",
                f"1  cable  1  2  {c.length_m:.10g}  {c.n_masses:d}  -",
                "---------------------- OPTIONS --------------------------------------------------",
                "0  writeLog  no log file",
                f"{self.dt_s:.10g}  dtM  time step (s)",
                f"{self.scheme}  tScheme  time integrator",
                f"{self.gravity_m_s2:.12g}  g  gravity raised to cancel the buoyancy in air (m/s^2)",
                f"{self.rho_kg_m3:.10g}  WtrDnsty  'water' density = air density (kg/m^3)",
                f"{self.water_depth_m:.10g}  WtrDpth  sea floor far below the case (m)",
                "1  disableOutput  no console/file output",
                "1  disableOutTime  no per-step time printing",
                "0  WaveKin  still fluid",
                "---------------------- OUTPUTS --------------------------------------------------",
                "------------------------- need this line ----------------------------------------",
                "",
            ]
        )


@dataclass
class MoorDynRun:
    """Time histories of a MoorDyn tow run (MoorDyn's frame) and its wall time."""

    t_s: np.ndarray
    drogue_m: np.ndarray
    top_tension_n: np.ndarray
    towpoint_force_n: np.ndarray
    wall_s: float
    sim_s: float
    dt_s: float
    n_segments: int

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second (stepping only, not setup)."""
        return self.sim_s / self.wall_s

    def last_orbits(self, omega_rad_s: float, orbits: float = 1.0) -> np.ndarray:
        """Mask of the samples in the last ``orbits`` orbits."""
        return self.t_s >= self.t_s[-1] - orbits * 2.0 * math.pi / omega_rad_s

    def steady(self, omega_rad_s: float, orbits: float = 1.0) -> dict:
        """Means over the last orbits: drogue radius (about the axis, and about the orbit's centre),
        drogue depth, top segment tension, force on the towpoint (and spreads)."""
        m = self.last_orbits(omega_rad_s, orbits)
        rad = np.hypot(self.drogue_m[m, 0], self.drogue_m[m, 1])
        # the slowest modes drift the tip's orbit centre off the axis (nearly fixed in the
        # inertial frame, decaying over a minute or more); the orbit radius about the mean
        # position over whole orbits removes that drift to first order
        centre = self.drogue_m[m, :2].mean(axis=0)
        orbit = np.hypot(self.drogue_m[m, 0] - centre[0], self.drogue_m[m, 1] - centre[1])
        return {
            "drogue_radius_m": float(rad.mean()),
            "drogue_orbit_radius_m": float(orbit.mean()),
            "drogue_orbit_centre_offset_m": float(np.hypot(*centre)),
            "drogue_radius_spread_m": float(rad.max() - rad.min()),
            "drogue_z_m": float(self.drogue_m[m, 2].mean()),
            "top_tension_n": float(self.top_tension_n[m].mean()),
            "top_tension_spread_n": float(self.top_tension_n[m].max() - self.top_tension_n[m].min()),
            "towpoint_force_n": float(np.linalg.norm(self.towpoint_force_n[m], axis=1).mean()),
        }


def flighttow_equilibrium(case: MoorDynCase, n_masses: int | None = None, lumping: str = "paper"):
    """flighttow's rotating-frame equilibrium under the case's drag law (drogue at 0 m).

    ``n_masses`` overrides the cable's discretisation (for convergence studies); ``lumping``
    chooses flighttow's lumping ("paper" or "centred").
    """
    from dataclasses import replace

    from flighttow.equilibrium import solve_equilibrium

    cable = case.cable if n_masses is None else replace(case.cable, n_masses=int(n_masses))
    return solve_equilibrium(
        cable, case.drogue, case.radius_m, case.omega_rad_s, 0.0,
        drag_law="constant", cn_const=case.cn, ct_const=case.ct, rho_const_kg_m3=case.rho_kg_m3, lumping=lumping,
    )


def shift_z_m(case: MoorDynCase, eq) -> float:
    """Vertical offset flighttow frame -> MoorDyn frame (subtract it from flighttow z)."""
    return eq.towpoint_altitude_m - case.towpoint_z_m


def flighttow_start(case: MoorDynCase):
    """(nodes (N+1,3), velocities (N+1,3)) of flighttow's equilibrium in MoorDyn's frame at t = 0.

    The towpoint is the last node; velocities are the inertial omega z x p.
    """
    eq = flighttow_equilibrium(case)
    p, v = eq.inertial_state(0.0)
    tow = eq.towpoint_rot_m
    nodes = np.vstack([p, tow])
    nodes[:, 2] -= shift_z_m(case, eq)
    vel = np.vstack([v, [0.0, case.omega_rad_s * tow[0], 0.0]])
    return nodes, vel


@contextlib.contextmanager
def _quiet_stdout():
    """Silence C-level stdout (MoorDyn prints its input echo at creation regardless of options)."""
    sys.stdout.flush()
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(null)


def write_state(path: str, nodes_m: np.ndarray, velocities_m_s: np.ndarray, template: bytes) -> None:
    """Write a MoorDyn state file that puts the line's nodes at ``nodes_m`` (N+1, 3).

    The layout is the one ``moordyn.SaveState`` writes (and ``moordyn.moorpy_export``
    documents): b"MoorDyn", major, minor (one byte each), the number of 8-byte words that
    follow minus one, the number of state blocks, then per block (rows, cols) and rows x cols
    doubles. ``template`` is a state saved from the same system; its first block (the drogue
    point: position, velocity) and its line block (the N-1 internal nodes) are replaced,
    anything else is kept.
    """
    head, body = template[:9], template[9:]
    words = np.frombuffer(body, dtype="<u8").copy()
    n_blocks = int(words[1])
    blocks, off = [], 2
    for _ in range(n_blocks):
        rows, cols = int(words[off]), int(words[off + 1])
        data = words[off + 2 : off + 2 + rows * cols].view("<f8").reshape(rows, cols).copy()
        blocks.append(data)
        off += 2 + rows * cols
    n_int = nodes_m.shape[0] - 2
    line_blocks = [i for i, b in enumerate(blocks) if b.shape == (n_int, 6)]
    if blocks[0].shape != (1, 6) or len(line_blocks) != 1:
        raise RuntimeError("unexpected MoorDyn state layout (expected one free point and one line)")
    blocks[0][0, :3], blocks[0][0, 3:] = nodes_m[0], velocities_m_s[0]
    blocks[line_blocks[0]][:, :3] = nodes_m[1:-1]
    blocks[line_blocks[0]][:, 3:] = velocities_m_s[1:-1]
    out = [struct.pack("<QQ", len(words) - 1, n_blocks)]
    for b in blocks:
        out.append(struct.pack("<QQ", *b.shape) + np.ascontiguousarray(b, dtype="<f8").tobytes())
    with open(path, "wb") as f:
        f.write(head + b"".join(out))


def run_tow(
    case: MoorDynCase,
    duration_s: float,
    *,
    coupling_s: float = 0.02,
    ramp_s: float = 0.0,
    initial_nodes_m: np.ndarray | None = None,
    initial_velocities_m_s: np.ndarray | None = None,
    workdir: str | None = None,
) -> MoorDynRun:
    """Run MoorDyn on ``case`` for ``duration_s`` with the towpoint moved every ``coupling_s``.

    Start: with ``initial_nodes_m`` (N+1, 3: drogue first, towpoint last, MoorDyn's frame) and
    ``initial_velocities_m_s`` the line starts in that state (written as a MoorDyn state file
    and loaded, MoorDyn's IC solver skipped); otherwise MoorDyn's IC solver hangs the cable at
    rest below the towpoint and the orbit rate ramps up over ``ramp_s``. The input file goes to
    a temporary directory (or ``workdir``). Wall time counts the stepping loop only.
    """
    import moordyn  # optional dependency (the ``bench`` extra)

    own_dir = workdir is None
    tmp = tempfile.TemporaryDirectory(prefix="flighttow-moordyn-") if own_dir else None
    root = tmp.name if own_dir else workdir
    path = os.path.join(root, "tow.txt")
    n = case.cable.n_masses
    start = None if initial_nodes_m is None else np.asarray(initial_nodes_m, float)
    if start is not None and start.shape != (n + 1, 3):
        raise ValueError(f"initial_nodes_m must have shape ({n + 1}, 3)")
    with open(path, "w") as f:
        f.write(case.input_text(None if start is None else start[0]))
    cwd = os.getcwd()
    os.chdir(root)  # MoorDyn writes any output files relative to the working directory
    system = None
    try:
        p0 = case.towpoint(0.0, ramp_s)
        p1 = case.towpoint(coupling_s, ramp_s)
        v0 = (p1 - p0) / coupling_s
        with _quiet_stdout():
            system = moordyn.Create(path)
            if start is None:
                err = moordyn.Init(system, p0.tolist(), v0.tolist())
            else:
                err = moordyn.Init_NoIC(system, p0.tolist(), v0.tolist())
        if err:
            raise RuntimeError(f"MoorDyn Init failed with code {err}")
        drogue = moordyn.GetPoint(system, 1)
        line = moordyn.GetLine(system, 1)
        if start is not None:
            vel = np.zeros_like(start) if initial_velocities_m_s is None else np.asarray(initial_velocities_m_s, float)
            tpl = os.path.join(root, "template.state")
            moordyn.SaveState(system, tpl)
            with open(tpl, "rb") as f:
                template = f.read()
            st = os.path.join(root, "start.state")
            write_state(st, start, vel, template)
            with _quiet_stdout():
                moordyn.LoadState(system, st)
        k_ax = case.cable.ea_n / case.cable.segment_length_m

        def top_tension() -> float:
            # tension of the top segment from its end nodes (flighttow reports the same)
            dl = np.subtract(moordyn.GetLineNodePos(line, n), moordyn.GetLineNodePos(line, n - 1))
            return max(k_ax * (float(np.linalg.norm(dl)) - case.cable.segment_length_m), 0.0)

        n_steps = int(round(duration_s / coupling_s))
        t_s = np.empty(n_steps + 1)
        drg = np.empty((n_steps + 1, 3))
        ten = np.empty(n_steps + 1)
        frc = np.empty((n_steps + 1, 3))
        t_s[0], drg[0], ten[0] = 0.0, moordyn.GetPointPos(drogue), top_tension()
        wall0 = time.perf_counter()
        p_now = p0
        for k in range(n_steps):
            t = k * coupling_s
            p_next = case.towpoint(t + coupling_s, ramp_s)
            v = (p_next - p_now) / coupling_s
            frc[k + 1] = moordyn.Step(system, p_now.tolist(), v.tolist(), t, coupling_s)
            t_s[k + 1] = t + coupling_s
            drg[k + 1] = moordyn.GetPointPos(drogue)
            ten[k + 1] = top_tension()
            p_now = p_next
            if k == 0 and start is not None:
                # the loaded state shows in the node positions after the first step
                moved = np.abs(np.array(moordyn.GetLineNodePos(line, n // 2)) - start[n // 2]).max()
                if moved > 0.5 + 2.0 * np.abs(vel).max() * coupling_s:
                    raise RuntimeError("MoorDyn did not take the initial state")
        wall = time.perf_counter() - wall0
        if not np.all(np.isfinite(drg)):
            raise RuntimeError("MoorDyn run diverged (non-finite drogue position)")
        frc[0] = frc[1]
        return MoorDynRun(t_s, drg, ten, frc, wall, n_steps * coupling_s, case.dt_s, n)
    finally:
        if system is not None:
            with _quiet_stdout():
                moordyn.Close(system)
        os.chdir(cwd)
        if tmp is not None:
            tmp.cleanup()
