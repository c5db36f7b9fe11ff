"""Exceptions of flighttow, mapped to the CLI's exit statuses (DESIGN.md).

* ``ValueError`` (and ``InputError``): invalid input, exit 2, message names the parameter.
* ``SolverError``: a solver did not converge or found no solution, exit 1.
* ``SimulationError``: a time simulation diverged or left its envelope, exit 1.
* ``KeyboardInterrupt`` (SIGINT) and ``Interrupted`` (SIGTERM, SIGHUP; a KeyboardInterrupt, so the
  same cleanup paths see all three): exit 128 + signal number (130, 143, 129). A run that keeps
  what it recorded sets ``written`` (a list of "path (what)" strings) on the exception.
"""

import signal as _signal


class InputError(ValueError):
    """Invalid user input (exit status 2)."""


class SolverError(RuntimeError):
    """A solver failed: no bracket, no convergence, slack cable... (exit status 1)."""


class SimulationError(RuntimeError):
    """A time simulation stopped early (NaN, divergence, stall, ground...) (exit status 1).

    ``partial`` may carry whatever was recorded up to the failure.
    """

    def __init__(self, message: str, partial=None):
        super().__init__(message)
        self.partial = partial


class Interrupted(KeyboardInterrupt):
    """A run ended by a signal other than SIGINT (``flighttow.cli`` raises it for SIGTERM and SIGHUP)."""

    def __init__(self, signum: int):
        super().__init__(_signal.Signals(signum).name)
        self.signum = int(signum)


def interrupt_name(exc: BaseException) -> str:
    """The signal's name of an interruption (SIGINT for a plain KeyboardInterrupt)."""
    return _signal.Signals(getattr(exc, "signum", _signal.SIGINT)).name


def interrupt_status(exc: BaseException) -> int:
    """The exit status of an interruption: 128 + the signal number."""
    return 128 + int(getattr(exc, "signum", _signal.SIGINT))
