"""``flighttow plot RECORD.npz [--out DIR]``: the figures of a saved flight or replay record.

Reads a ``FlightRecord`` written by ``flighttow simulate`` (``flight.npz`` in its output folder)
or by ``flighttow replay --record FILE.npz`` and draws the figures ``simulate`` draws
(``plots.plot_flight``): ground track with the drogue zoomed, altitude, airspeed, bank, and
with the cable the drogue's radius and altitude, the tow tension and the cable's shape at the
end of the record (side and top views, against the equilibrium or the periodic solution when
the record carries it); a station-keeping flight adds the drogue over its target. The figures
go to ``--out`` (default: the folder holding the record). A missing file, or a file that is
not a flighttow record, is an input error (one line, exit status 2).

JSON keys: ``files`` (the figures written, in order), ``record``, ``out_dir``, ``aircraft``,
``samples``, ``duration_s``, ``cable`` (the record has a drogue track), ``cable_prediction``
(what the cable's shape is compared with, or null).
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

from .common import add_command, format_table


def register(sub):
    """Add the ``plot`` sub-command."""
    p = add_command(sub, "plot", "draw the figures of a saved flight or replay record (.npz)",
                    __doc__.split("\n\n", 1)[1].split("\n\nJSON keys")[0], run, table)
    p.add_argument("record", metavar="RECORD.npz", help="a FlightRecord: simulate's flight.npz or replay --record")
    p.add_argument("--out", default=None, metavar="DIR", help="folder for the figures (default: the record's folder)")
    return p


def load_record(path):
    """The ``FlightRecord`` in ``path``; ValueError (one line naming RECORD) when it is not one."""
    from ..flight.record import FlightRecord

    p = Path(path)
    if not p.exists():
        raise ValueError(f"RECORD: {p} does not exist (give a .npz written by simulate or replay --record)")
    if not p.is_file():
        raise ValueError(f"RECORD: {p} is not a file (give a .npz written by simulate or replay --record)")
    hint = "(give a .npz written by simulate or replay --record)"
    if not zipfile.is_zipfile(p):
        raise ValueError(f"RECORD: {p} is not a flighttow record: not an .npz archive {hint}")
    try:
        rec = FlightRecord.load(p)
    except KeyError:
        raise ValueError(f"RECORD: {p} is not a flighttow record: an .npz without the record's fields {hint}") from None
    except (OSError, ValueError, TypeError, EOFError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
        why = (str(exc).splitlines() or [type(exc).__name__])[0][:100]
        raise ValueError(f"RECORD: {p} is not a flighttow record ({why}) {hint}") from None
    if rec.n_samples < 2:
        raise ValueError(f"RECORD: {p} holds {rec.n_samples} samples: at least 2 are needed to plot")
    return rec


def run(args) -> dict:
    """Load the record and write its figures."""
    import numpy as np

    from ..plots import plot_flight

    rec = load_record(args.record)
    out = Path(args.out) if args.out else Path(args.record).resolve().parent
    if out.exists() and not out.is_dir():
        raise ValueError(f"out: {out} exists and is not a folder")
    try:
        files = plot_flight(rec, out)
    except OSError as exc:
        raise ValueError(f"out: cannot write the figures to {out}: {exc.strerror or exc}") from None
    drogue = np.asarray(rec.drogue_enu_m, dtype=float)
    return {
        "files": files, "record": str(args.record), "out_dir": str(out), "aircraft": rec.aircraft,
        "samples": rec.n_samples, "duration_s": float(rec.t_s[-1] - rec.t_s[0]),
        "cable": bool(drogue.size and np.isfinite(drogue).any()),
        "cable_prediction": (rec.meta or {}).get("cable_prediction"),
    }


def table(res: dict) -> str:
    """Readable summary."""
    rows = [("record", res["record"]), ("aircraft", res["aircraft"]), ("samples", res["samples"]),
            ("duration, s", res["duration_s"]), ("out", res["out_dir"])]
    rows += [("wrote", f) for f in res["files"]]
    return format_table(rows, "flighttow plot")
