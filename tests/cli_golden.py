"""The ``flighttow simulate`` outputs that must not change when the orchestration moves (issue 9).

``CASES`` are short flights covering each aircraft's default orbit, ``--no-cable``, ``--start
straight``, ``--kick``, wind and turbulence. ``run_case`` runs one in-process through
``flighttow.cli.main`` and returns its JSON (wall-clock keys removed, the output folder replaced
by ``<OUT>``) and its table (wall-clock lines removed).

The reference files in ``tests/data/cli_golden/`` were written by ``python tests/cli_golden.py``
on commit 24b464d, before the move of ``simulate``'s orchestration into
``flighttow.flight.mission``: they are the old code's output, so the test that compares against
them checks the new code against an independent implementation (the old one), not against itself.
The two wind cases carry ``--no-compensation`` (added with station keeping, issue 10: without it
a wind flight now flies the compensated path; with it, what the old code flew). Every case carries
``--ideal-sensors`` (added with the sensors, issue 17: the references flew on the truth, which the
default no longer does).
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
from pathlib import Path

DATA = Path(__file__).parent / "data" / "cli_golden"

CASES = {
    "light": ["--aircraft", "light", "--duration", "40"],
    "orion": ["--aircraft", "orion", "--duration", "40"],
    "fighter": ["--aircraft", "fighter", "--duration", "40"],
    "light_nocable": ["--aircraft", "light", "--duration", "40", "--no-cable"],
    "light_straight": ["--aircraft", "light", "--duration", "40", "--start", "straight", "--transition-after", "10"],
    "light_kick": ["--aircraft", "light", "--duration", "60", "--kick", "10"],
    "light_wind": ["--aircraft", "light", "--duration", "40", "--wind-speed", "5", "--wind-from-deg", "270",
                   "--no-compensation"],
    "orion_turbulence": ["--aircraft", "orion", "--duration", "40", "--turbulence", "--wind-speed", "3",
                         "--wind-shear-exponent", "0.14", "--no-compensation"],
}
for _argv in CASES.values():
    _argv.append("--ideal-sensors")

LOG = Path(__file__).resolve().parents[2] / "shared" / "data" / "ardupilot-sitl-quadplane-loiter.tlog"
"""The ArduPilot SITL log beside the repo (``../shared/data``)."""

REPLAY_CASES = {
    "replay_whole": [str(LOG), "--length", "1000", "--masses", "20"],
    "replay_guided": [str(LOG), "--mode", "GUIDED", "--start", "equilibrium", "--length", "1000", "--masses", "20",
                      "--tlog", "{out}/r.tlog", "--record", "{out}/r.npz"],
    "replay_view": [str(LOG), "--view-only", "--from", "40", "--to", "80", "--tlog", "{out}/v.tlog"],
}
"""``flighttow replay`` cases (file outputs go into the case's folder)."""

WALL_KEYS = ("wall_s", "loop_wall_s", "realtime_factor")
WALL_ROWS = ("wall, s", "real-time factor", "wall time, s")


def _scrub(obj, out: str, tag: str = "<OUT>"):
    if isinstance(obj, dict):
        return {k: _scrub(v, out, tag) for k, v in obj.items() if k not in WALL_KEYS}
    if isinstance(obj, list):
        return [_scrub(v, out, tag) for v in obj]
    if isinstance(obj, str):
        return obj.replace(out, tag)
    return obj


def _main(argv):
    from flighttow.cli import main

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(argv)
    assert code == 0, f"flighttow {' '.join(argv)} exited {code}"
    return buf.getvalue()


def run_case(name: str, out_dir: Path, *, table_run: bool = False) -> tuple[dict, str]:
    """(JSON without wall times, table without wall-time rows) of one case, flown into ``out_dir``.

    The table is the command's table of the JSON result (what the CLI prints without ``--json``,
    from the same result); ``table_run`` flies the case a second time without ``--json`` instead.
    """
    from flighttow.commands.simulate import table

    out = str(out_dir / name)
    args = ["simulate", *CASES[name], "--out", out]
    raw = json.loads(_main(args + ["--json"]))
    js = _scrub(raw, out)
    text = (_main(args) if table_run else table(raw) + "\n").replace(out, "<OUT>")
    text = "\n".join(line for line in text.splitlines() if not line.strip().startswith(WALL_ROWS))
    return js, text


def run_replay_case(name: str, out_dir: Path) -> tuple[dict, str]:
    """(JSON without wall times, table without the wall-time row) of one ``replay`` case."""
    from flighttow.commands.replay import table

    out = str(out_dir / name)
    Path(out).mkdir(parents=True, exist_ok=True)
    args = ["replay", *[a.format(out=out) for a in REPLAY_CASES[name]]]
    raw = json.loads(_main(args + ["--json"]))
    js = _scrub(_scrub(raw, out), str(LOG), "<LOG>")
    text = table(raw).replace(out, "<OUT>").replace(str(LOG), "<LOG>")
    text = "\n".join(line for line in text.splitlines() if not line.strip().startswith(WALL_ROWS))
    return js, text


if __name__ == "__main__":  # write the reference files (only on the commit named in the docstring)
    import tempfile

    names = sys.argv[1:] or list(CASES)
    DATA.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            fn = run_replay_case if name in REPLAY_CASES else lambda n, d: run_case(n, d, table_run=True)
            js, text = fn(name, Path(tmp))
            (DATA / f"{name}.json").write_text(json.dumps(js, indent=1, sort_keys=True) + "\n")
            (DATA / f"{name}.txt").write_text(text + "\n")
            print(name, "written")
