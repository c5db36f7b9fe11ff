"""Which cable numerics a run uses: the lumping and the time integrator, with per-run defaults.

``lumping`` (``flighttow.cable.model``): "paper" (the paper's: full segment masses, the drag of
the segment below at the node's velocity; first order in 1/n, the default of ``equilibrium``,
``optimize``, ``paper`` so that Tables 2-3 do not move) or "centred" (half segments at the ends,
each segment's drag shared by its two nodes: second order, the default of ``simulate``, ``tow``
and ``replay``). ``integrator``: "explicit" (``cable.integrate``, symplectic Euler substeps at
the axial limit, the reference) or "implicit" (``cable.implicit``, one ROS2 step per caller
step).

A flight builds its cable in many places (the start equilibrium, the predictions, the periodic
state in wind, the tow load); ``cable_numerics(lumping=..., integrator=...)`` sets the defaults
that ``CableModel.from_specs`` and ``implicit.make_integrator`` use when they are not given, for
the code run inside the ``with`` block (a ``contextvars`` variable, so threads and nested blocks
keep their own). Outside any block the defaults are "paper" and "explicit".

Test: tests/test_implicit.py (a mission's outputs name the numerics it used).
"""

from __future__ import annotations

from contextlib import contextmanager
from contextvars import ContextVar

LUMPINGS = ("paper", "centred")
INTEGRATORS = ("explicit", "implicit")
RUN_DEFAULTS = {"lumping": "centred", "integrator": "implicit"}
"""Defaults of the time-domain commands (``simulate``, ``tow``, ``replay``)."""

_LUMPING: ContextVar[str] = ContextVar("flighttow_lumping", default="paper")
_INTEGRATOR: ContextVar[str] = ContextVar("flighttow_integrator", default="explicit")


def check_lumping(lumping: str) -> str:
    """``lumping`` if it names a lumping, else a ValueError naming the option and its choices."""
    if lumping not in LUMPINGS:
        raise ValueError(f"lumping = {lumping!r} (--lumping) must be one of {', '.join(LUMPINGS)}")
    return lumping


def check_integrator(integrator: str) -> str:
    """``integrator`` if it names an integrator, else a ValueError naming the option."""
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator = {integrator!r} (--integrator) must be one of {', '.join(INTEGRATORS)}")
    return integrator


def default_lumping() -> str:
    """The lumping in effect (``cable_numerics``), "paper" outside any block."""
    return _LUMPING.get()


def default_integrator() -> str:
    """The integrator in effect (``cable_numerics``), "explicit" outside any block."""
    return _INTEGRATOR.get()


@contextmanager
def cable_numerics(lumping: str | None = None, integrator: str | None = None):
    """Set the default lumping and/or integrator inside the ``with`` block (None keeps the current one)."""
    tokens = []
    if lumping is not None:
        tokens.append((_LUMPING, _LUMPING.set(check_lumping(lumping))))
    if integrator is not None:
        tokens.append((_INTEGRATOR, _INTEGRATOR.set(check_integrator(integrator))))
    try:
        yield
    finally:
        for var, tok in reversed(tokens):
            var.reset(tok)
