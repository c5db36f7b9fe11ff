"""One run of a campaign, as a worker executes it: build the Mission, fly it, summarise it.

``run_point`` never raises for a physical outcome: a refusal (``ValueError`` from
``Mission``/``fly_mission``, exit 2 of ``simulate``) is status "refused" with the message; a
stopped flight (``SimulationError``: stall, cable break, divergence...) or a solver failure is
"failed" with the reason and the simulated time it stopped at. Those are results, not retries;
only a lost worker process makes Dask run a point again.

The envelope metrics are read off the ``MissionResult``: the drogue's mean offset from its
target (``offset_from_target_m`` under station keeping, else from the orbit centre) and its
excursion radius, the peak of |tow force| over the whole record against the cable's breaking
load (``CableSpec.breaking_tension_n`` at the flown diameter), and the largest altitude and
airspeed deviations after the first two orbits (``MissionResult.deviations``).
"""

from __future__ import annotations

import os
import shutil
import socket
import tempfile
import time

import numpy as np

from .spec import mission_for


def _metrics(res) -> dict:
    """The envelope metrics of a flown mission (see the module docstring)."""
    from ..specs import CableSpec

    m = res.mission
    d = res.drogue or {}
    out = {"drogue_offset_m": d.get("offset_from_target_m", d.get("offset_from_centre_m")),
           "drogue_excursion_m": d.get("excursion_radius_m"),
           "altitude_dev_max_m": res.deviations.get("altitude_max_m"),
           "airspeed_dev_max_m_s": res.deviations.get("airspeed_max_m_s"),
           "realtime_factor": m.duration_s / res.wall_s if res.wall_s > 0 else None,
           "tension_peak_n": float(np.max(np.linalg.norm(res.record.tow_force_enu_n, axis=1))) if m.cable else None,
           "breaking_tension_n": None, "tension_peak_ratio": None}
    if m.cable:
        cable = CableSpec(m.length_m, res.commanded["diameter_mm"] * 1e-3, m.masses, m.cable_template.material)
        out["breaking_tension_n"] = cable.breaking_tension_n
        out["tension_peak_ratio"] = out["tension_peak_n"] / cable.breaking_tension_n
    return out


def _fly(params: dict, out_dir: str, records, plots: bool) -> dict:
    """Fly one run into ``out_dir``; the outcome dict (status, message, metrics, result)."""
    from ..errors import SimulationError, SolverError
    from ..flight.mission import fly_mission

    try:
        mission = mission_for(params, out_dir, records, plots)
        res = fly_mission(mission, progress=False)
    except ValueError as exc:
        return {"status": "refused", "message": str(exc)}
    except SimulationError as exc:
        stop = float(exc.partial.t_s[-1]) if exc.partial is not None and len(exc.partial.t_s) else None
        return {"status": "failed", "message": f"simulation stopped: {exc}", "stop_time_s": stop}
    except SolverError as exc:
        return {"status": "failed", "message": f"solver failed: {exc}"}
    return {"status": "ok", "message": None, "result": res.as_dict(), **_metrics(res)}


def run_point(params: dict, out_dir: str | None = None, records=(), plots: bool = False) -> dict:
    """Run one point (options ``params``); records go to ``out_dir`` (None: a temporary folder, removed).

    Returns the outcome: ``status``, ``message``, ``stop_time_s``, ``wall_s``, ``cpu_s`` (this process's
    CPU time), ``worker``
    (host:pid), the metrics and ``result`` (``simulate --json``'s object; ok runs only).
    """
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    t0, c0 = time.perf_counter(), time.process_time()
    tmp = None
    if out_dir is None:
        tmp = out_dir = tempfile.mkdtemp(prefix="flighttow-run-")
    try:
        out = _fly(params, out_dir, tuple(records), plots)
        if tmp is not None and "result" in out:
            out["result"]["files"] = {"record": None, "plots": []}  # the temporary folder is gone
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    out["wall_s"] = time.perf_counter() - t0
    out["cpu_s"] = time.process_time() - c0
    out["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return out


def _timing(key: str) -> bool:
    """Keys that hold wall-clock times (the flight's, the station-keeping design's, its solves')."""
    return "wall" in key or "realtime" in key or key in ("design_s", "solve_s")


def deterministic_part(result):
    """A run's result without what differs between two executions of one flight (wall times,
    file paths): two runs of one point compare equal on it (flights are deterministic)."""
    if isinstance(result, dict):
        return {k: deterministic_part(v) for k, v in result.items() if not _timing(k) and k != "files"}
    if isinstance(result, list):
        return [deterministic_part(v) for v in result]
    return result
