#!/usr/bin/env python3
"""Generate the JSBSim models in ``aircraft/`` from the presets (specs.AIRCRAFT + flight.airframes).

    python scripts/gen_aircraft.py            # (re)write aircraft/<name>/<name>.xml and Engines/
    python scripts/gen_aircraft.py --check    # exit 1 if a committed file differs from the output

Re-run after any change of a preset (for example a recalibrated C_D0). The generator itself is
``flighttow/flight/aircraft_gen.py`` (the equations it writes are listed in
``flighttow/flight/airframes.py``); each model's engine and thruster are written into
``aircraft/<name>/Engines/``, where stock JSBSim looks for them.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from flighttow.flight.aircraft_gen import outputs  # noqa: E402

AIRCRAFT_DIR = ROOT / "aircraft"


def main(argv=None) -> int:
    """Write (or with --check compare) the generated files; returns the exit status."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="compare instead of writing")
    args = p.parse_args(argv)
    bad = 0
    for path, text in outputs(AIRCRAFT_DIR).items():
        if args.check:
            if not path.exists() or path.read_text() != text:
                print(f"differs: {path.relative_to(ROOT)}")
                bad += 1
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
            print(f"wrote {path.relative_to(ROOT)}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
