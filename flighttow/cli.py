"""The ``flighttow`` command line: parse, call, print (a table, or ``--json``), exit status.

Sub-commands live in ``flighttow/commands/<name>.py``; each defines ``register(subparsers)``
which adds its parser and sets ``func`` to a callable ``run(args) -> dict`` (SI units) and
``table`` to a callable ``table(result) -> str``. Exit status: 0 for an answer, 2 for invalid
input (ValueError), 1 for a solver or simulation failure.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys

COMMANDS = ("equilibrium", "tow", "trim", "optimize", "paper", "simulate", "replay", "identify")


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every available sub-command."""
    parser = argparse.ArgumentParser(
        prog="flighttow",
        description=(
            "Circularly towed cables: cable equilibrium and stability, aircraft turn trim, "
            "optimal orbits, and closed-loop JSBSim flight with the cable. SI units throughout."
        ),
    )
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
    except KeyboardInterrupt:
        print(f"flighttow {args.command}: interrupted", file=sys.stderr)
        return 130
    try:
        if getattr(args, "json", False):
            print(json.dumps(result, default=_json_default, allow_nan=True))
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
