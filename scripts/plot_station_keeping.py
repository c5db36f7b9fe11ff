"""Compensated beside uncompensated: the drogue over the last orbits of several flights.

    python scripts/plot_station_keeping.py LABEL=RUN/flight.npz [LABEL=RUN/flight.npz ...] --out FIG.png

Each argument is a label and a ``flight.npz`` written by ``flighttow simulate``; the figure has
one column per flight (``flighttow.plots.station_keeping_figure``).
"""

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from flighttow.flight.record import FlightRecord  # noqa: E402
from flighttow.plots import plot_station_keeping  # noqa: E402


def main(argv=None) -> int:
    """Parse LABEL=PATH pairs and write the figure."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("records", nargs="+", metavar="LABEL=FLIGHT.npz")
    p.add_argument("--out", default="station_keeping.png", metavar="FIG.png", help="figure to write")
    a = p.parse_args(argv)
    out = Path(a.out)
    if not out.parent.is_dir():
        p.error(f"--out {a.out}: folder {out.parent} does not exist")
    recs = {}
    for item in a.records:
        label, _, path = item.partition("=")
        if not path:
            p.error(f"{item!r}: give LABEL=PATH")
        try:
            recs[label] = FlightRecord.load(path)
        except (OSError, ValueError, KeyError) as exc:
            p.error(f"{path}: not a readable flight record ({exc})")
    try:
        print(plot_station_keeping(recs, out))
    except OSError as exc:
        p.error(f"--out {a.out}: cannot write the figure ({exc.strerror or exc})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
