"""The ``flighttow`` command line: parse, call, print (a table, or ``--json``), exit status.

Sub-commands live in ``flighttow/commands/<name>.py``; each defines ``register(subparsers)``
which adds its parser and sets ``func`` to a callable ``run(args) -> dict`` (SI units) and
``table`` to a callable ``table(result) -> str``. Exit status: 0 for an answer, 2 for invalid
input (ValueError), 1 for a solver or simulation failure, or a file that could not be written
(OSError: a full disk, a folder removed during the run), 130/143/129 when interrupted by
SIGINT/SIGTERM/SIGHUP.

JSON output never holds NaN or Infinity (not JSON): ``finite_json`` turns any non-finite number
into null and lists where it did, and why, under ``"null_values"``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys

COMMANDS = ("equilibrium", "tow", "trim", "optimize", "paper", "simulate", "replay", "plot", "campaign",
            "identify")


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every available sub-command."""
    parser = argparse.ArgumentParser(
        prog="flighttow",
        description=(
            "Circularly towed cables: cable equilibrium and stability, aircraft turn trim, "
            "optimal orbits, and closed-loop JSBSim flight with the cable. SI units throughout."
        ),
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"flighttow {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"flighttow.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"flighttow.commands.{name}":
                continue
            raise
        module.register(sub)
    return parser


def _json_default(obj):
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"cannot serialise {type(obj).__name__}")


def _raise_interrupted(signum, frame):
    from .errors import Interrupted

    raise Interrupted(signum)


def _catch_signals() -> dict:
    """SIGTERM and SIGHUP raise ``errors.Interrupted`` (like SIGINT's KeyboardInterrupt) so that a
    run ends through the same cleanup, unless the process was started with them ignored (``nohup``;
    SIGINT likewise stays ignored in a background job); returns the previous handlers (main thread only)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return {}
    saved = {}
    for sig in (signal.SIGTERM, signal.SIGHUP):
        if signal.getsignal(sig) is not signal.SIG_IGN:  # an ignored signal stays ignored (nohup)
            saved[sig] = signal.signal(sig, _raise_interrupted)
    saved[signal.SIGINT] = signal.getsignal(signal.SIGINT)
    return saved


def _restore_signals(saved: dict) -> None:
    import signal

    for sig, handler in saved.items():
        if handler is not None:
            signal.signal(sig, handler)


def _interrupted(command: str, exc: BaseException) -> int:
    """One line on what an interrupted run kept; the exit status 128 + signal number."""
    from .errors import interrupt_name, interrupt_status

    written = getattr(exc, "written", None)
    kept = f"; kept {', '.join(written)}" if written else ""
    print(f"flighttow {command}: interrupted by {interrupt_name(exc)}{kept}", file=sys.stderr)
    return interrupt_status(exc)


def finite_json(obj, path: str = "", nulls: dict | None = None):
    """``obj`` with every non-finite float replaced by None; ``nulls`` collects {path: reason}."""
    import math

    import numpy as np

    if isinstance(obj, np.ndarray):
        obj = obj.tolist()
    elif isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        if nulls is not None:
            nulls[path or "."] = f"not a finite number ({obj!r})"
        return None
    if isinstance(obj, dict):
        return {k: finite_json(v, f"{path}.{k}" if path else str(k), nulls) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_json(v, f"{path}[{i}]", nulls) for i, v in enumerate(obj)]
    return obj


def dumps(result: dict) -> str:
    """The JSON text of a command's result: strict JSON (no NaN/Infinity), see ``finite_json``."""
    nulls: dict = {}
    clean = finite_json(result, "", nulls)
    if nulls and isinstance(clean, dict):
        clean.setdefault("null_values", {}).update(nulls)
    return json.dumps(clean, default=_json_default, allow_nan=False)


def main(argv=None) -> int:
    """Entry point of the ``flighttow`` console script; returns the exit status."""
    import os

    # one BLAS thread unless the user chose: the eigen-solves here are small and banded, and
    # OpenBLAS's threads made them 5-15x slower on the 2-core machine (docs/bench.md)
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    from .errors import SimulationError, SolverError

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    saved = _catch_signals()
    try:
        result = args.func(args)
    except ValueError as exc:
        print(f"flighttow {args.command}: invalid input: {exc}", file=sys.stderr)
        return 2
    except SolverError as exc:
        print(f"flighttow {args.command}: solver failed: {exc}", file=sys.stderr)
        return 1
    except SimulationError as exc:
        print(f"flighttow {args.command}: simulation stopped: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:  # SIGINT, or SIGTERM/SIGHUP (errors.Interrupted)
        return _interrupted(args.command, exc)
    except OSError as exc:
        where = f" '{exc.filename}'" if getattr(exc, "filename", None) else ""
        print(f"flighttow {args.command}: could not write{where}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    finally:
        _restore_signals(saved)
    try:
        if getattr(args, "json", False):
            print(dumps(result))
        else:
            print(args.table(result))
        sys.stdout.flush()
    except BrokenPipeError:
        # the reader closed the pipe (e.g. `| head`): not an error of the command
        import os as _os

        _os.dup2(_os.open(_os.devnull, _os.O_WRONLY), sys.stdout.fileno())
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
