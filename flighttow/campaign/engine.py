"""Campaigns on Dask: the only module of flighttow that imports dask.

``run_campaign(spec, client=None, ...)`` runs every point of a spec not yet in its results folder
on a ``dask.distributed`` cluster and returns the study's summary (``runs_total``,
``runs_executed``, ``ok``, ``failed``, ``refused``, ``results``...):

* the cluster: the ``client`` given; else ``scheduler`` (the address of a running ``dask
  scheduler`` with ``dask worker`` processes wherever flighttow is installed); else a
  ``LocalCluster`` of ``workers`` process workers, one thread each, on 127.0.0.1, with
  OPENBLAS/OMP/MKL threads at 1 (JSBSim and the numba kernels keep to their own process);
* each point is one task (``runner.run_point``); its outcome (ok, refused, failed) is a result
  and is stored by this process as it arrives (``store.ResultStore``: one Parquet file per run,
  renamed into place), so results from remote workers land here and a crash loses no finished
  run. A worker lost mid-run is Dask's business: the scheduler re-runs its tasks elsewhere (up
  to ``ALLOWED_FAILURES`` lost workers per task, then ``KilledWorker``); each result is stored
  once under its run's key whatever ran it. A task Dask gives up on is reported as lost, not
  stored, so the next start runs it again;
* resuming: points whose ``run_id`` is already stored are skipped, so a second start of a
  finished study runs nothing and a changed spec runs only its new points;
* progress on stderr: runs done, failed, refused, running, queued, ETA;
* Ctrl-C cancels the queued runs, keeps every stored result and raises ``KeyboardInterrupt``.

``dask_executor(workers, scheduler)`` gives the same clusters as a ``concurrent.futures``
executor (``client.get_executor()``) for ``design.map_parallel`` (``flighttow paper``).

Tested in tests/test_campaign.py: a worker killed mid-study (every run stored exactly once),
interrupt and resume, a scheduler and two workers as separate processes against the local
cluster run for run; ``scripts/bench_campaign.py`` measures the speed-up.
"""

from __future__ import annotations

import json
import logging
import sys
import time
import uuid
from contextlib import contextmanager
from pathlib import Path

from .runner import run_point
from .spec import CampaignSpec, load_spec, parse_spec
from .store import ResultStore, finite, make_folder

ALLOWED_FAILURES = 3
"""Workers a task may lose (die while running it) before Dask gives up on it (KilledWorker)."""
THREAD_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
CONNECT_TIMEOUT_S = 20.0


def as_spec(spec) -> CampaignSpec:
    """A CampaignSpec from itself, a TOML path, or the TOML's dict."""
    if isinstance(spec, CampaignSpec):
        return spec
    if isinstance(spec, dict):
        return parse_spec(spec)
    return load_spec(spec)


@contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None, client=None):
    """A ``distributed.Client``: the one given, one on ``scheduler``, or on a new LocalCluster (closed after)."""
    if client is not None:
        yield client
        return
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            c = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except Exception as exc:  # OSError, TimeoutError, ValueError for a malformed address
            raise ValueError(f"scheduler = {scheduler!r}: cannot connect to it: {exc}") from None
        with c:
            yield c
        return
    with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}):
        cluster = _local_cluster(LocalCluster, workers)
        with cluster, Client(cluster) as c:
            yield c


def _local_cluster(LocalCluster, workers):
    """The LocalCluster; its worker processes start with SIGINT ignored (a terminal's Ctrl-C is this process's to handle)."""
    import signal
    import threading

    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                            dashboard_address=None, silence_logs=logging.ERROR, env=dict(THREAD_ENV),
                            # no dashboard; the scheduler's small HTTP server on any free port, not 8787
                            scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)


@contextmanager
def dask_executor(workers: int | None = None, scheduler: str | None = None):
    """A ``concurrent.futures`` executor on Dask (None when ``workers == 1`` without a scheduler: serial)."""
    if not scheduler and workers is not None and workers <= 1:
        yield None
        return
    with dask_client(workers, scheduler) as c:
        yield c.get_executor(pure=False)


class _Progress:
    """One status line per finished run on stderr (rewritten in place on a terminal)."""

    def __init__(self, total: int, client, show: bool | None = None):
        self.total, self.client, self.t0 = total, client, time.perf_counter()
        self.counts = {"ok": 0, "failed": 0, "refused": 0, "lost": 0}
        self.tty = sys.stderr.isatty()
        self.show = True if show is None else show

    def update(self, status: str):
        """Count one finished run and print the line."""
        self.counts[status] += 1
        done = sum(self.counts.values())
        try:
            busy = sum(min(len(keys), self.client.nthreads().get(w, 1)) for w, keys in self.client.processing().items())
            running = min(busy, self.total - done)
        except Exception:  # the scheduler went away: the line is only information
            running = 0
        el = time.perf_counter() - self.t0
        eta = el / done * (self.total - done)
        c = self.counts
        line = (f"campaign: {done}/{self.total} done (ok {c['ok']}, failed {c['failed']}, refused {c['refused']}"
                + (f", lost {c['lost']}" if c["lost"] else "") + f"), {running} running, "
                f"{self.total - done - running} queued, {el:.0f} s elapsed, ETA {eta:.0f} s")
        if self.show:
            print(("\r" + line) if self.tty else line, end="" if self.tty and done < self.total else "\n",
                  file=sys.stderr, flush=True)


def _submit(client, runs, spec: CampaignSpec, out: Path) -> dict:
    """One task per run, in study order; ``{future: run}``."""
    token = uuid.uuid4().hex[:8]
    futures = {}
    for r in runs:
        run_out = str((out / "runs" / r.run_id).resolve()) if spec.records else None
        fut = client.submit(run_point, r.params, run_out, spec.records, spec.plots,
                            key=f"flighttow-run-{r.run_id}-{token}", pure=False)
        futures[fut] = r
    return futures


def _collect(client, futures: dict, store: ResultStore, progress: _Progress, on_result=None) -> list:
    """Store each outcome as it arrives; the runs Dask gave up on (lost) with their messages."""
    from distributed import as_completed

    lost = []
    for fut in as_completed(list(futures)):
        r = futures[fut]
        try:
            outcome = fut.result()
        except Exception as exc:  # KilledWorker, or the task could not run at all there
            lost.append({"run_id": r.run_id, "params": r.params, "message": f"{type(exc).__name__}: {exc}"})
            progress.update("lost")
            continue
        finally:
            fut.release()
        store.write({**outcome, "run_id": r.run_id, "params": r.params})
        progress.update(outcome["status"])
        if on_result is not None:
            on_result(dict(progress.counts))
    return lost


def _execute(spec: CampaignSpec, todo, out: Path, store, client, workers, scheduler, show, on_result) -> list:
    """Run ``todo`` on the cluster; Ctrl-C cancels what is queued and keeps what is stored."""
    with dask_client(workers, scheduler, client) as c:
        progress = _Progress(len(todo), c, show)
        futures = _submit(c, todo, spec, out)
        try:
            return _collect(c, futures, store, progress, on_result)
        except KeyboardInterrupt:
            c.cancel(list(futures))
            print(f"\ncampaign: interrupted; {len(store.run_ids())} runs are stored in {store.folder} "
                  "(start the same study again to run the rest)", file=sys.stderr)
            raise


def run_campaign(spec, client=None, *, out_dir=None, workers: int | None = None, scheduler: str | None = None,
                 plots: bool = True, show_progress: bool | None = None, on_result=None) -> dict:
    """Run the study ``spec`` (a CampaignSpec, TOML path or dict) and summarise it (see the module docstring).

    ``out_dir`` (default: the spec's ``[campaign] out``) receives ``results/`` (one Parquet file
    per run), ``runs/<run_id>/`` (the records asked for in ``[campaign] records``),
    ``campaign.json`` and, with ``plots``, ``envelope.png``. ``workers``: local cluster size
    (default: one per core); ``on_result``: called with the counts after each stored run.
    """
    from .report import summarise

    spec = as_spec(spec)
    out = Path(out_dir or spec.out_dir)
    store = ResultStore(make_folder(out / "results"))
    t0 = time.perf_counter()
    stored = store.run_ids()
    todo = [r for r in spec.runs if r.run_id not in stored and r.refused is None]
    executed = 0
    for r in spec.runs:
        if r.run_id not in stored and r.refused is not None:
            store.write({"run_id": r.run_id, "params": r.params, "status": "refused", "message": r.refused})
            executed += 1
    lost = []
    if todo:
        lost = _execute(spec, todo, out, store, client, workers, scheduler, show_progress, on_result)
        executed += len(todo) - len(lost)
    ids = {r.run_id for r in spec.runs}
    rows = [row for row in store.read() if row["run_id"] in ids]
    res = summarise(rows, spec.varied, out, plots=plots)
    res.update({"spec": spec.source, "name": spec.name, "runs_total": len(spec.runs), "runs_executed": executed,
                "runs_skipped": len(ids & stored), "lost": lost, "results": str(store.folder),
                "wall_s": time.perf_counter() - t0, "scheduler": scheduler if client is None else "given client",
                "workers": workers})
    res = finite(res)
    (out / "campaign.json").write_text(json.dumps(res, indent=1, allow_nan=False))
    return res
