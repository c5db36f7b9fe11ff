"""Every numeric option of every command, at the values a hostile user types (issue 11).

The options are read from the parsers themselves, so an option added later is covered without
editing this file. For each value (zero, negative, NaN, infinity, 1e-308, 1e308; integers 0, -1
and 10^12) the command must either answer (exit 0, strict JSON: no NaN or Infinity), fail in one
line (exit 1), or refuse in one line naming the option the user gave (exit 2); never raise, and
never hang (60 s alarm per case). argparse's own usage errors for non-numbers are left as they
are (exit 2 with its usage line).

Bases are chosen so that an accepted value costs little (20-30 lumped masses, short flights without
the cable where the option does not need it, a one-case paper run); the options themselves are
validated before any of that work in every command.
"""

from __future__ import annotations

import argparse
import json
import signal
from pathlib import Path

import pytest

from flighttow.cli import build_parser, main

FLOATS = ("0", "-1", "nan", "inf", "1e-308", "1e308")
INTS = ("0", "-1", "1000000000000")

BASES = {
    "equilibrium": ["--radius", "213.78", "--omega", "0.246", "--masses", "20"],
    "tow": ["--radius", "213.78", "--omega", "0.246", "--duration", "2", "--masses", "20"],
    "trim": ["--aircraft", "light", "--radius", "214.5", "--omega", "0.2455", "--masses", "20"],
    "optimize": ["--aircraft", "light", "--masses", "20", "--no-stability", "--freedom", "circle", "--design-masses", "8",
                 "--max-evaluations", "2"],
    "paper": ["--cases", "baseline", "--aircraft", "light", "--no-sweeps", "--no-stability", "--workers", "1"],
    "simulate": ["--aircraft", "light", "--radius", "214.5", "--omega", "0.2455", "--altitude", "2900", "--duration", "2",
                 "--no-cable", "--masses", "30"],
    "replay": ["--masses", "30", "--to", "5"],
    "campaign": [str(Path(__file__).resolve().parents[1] / "examples" / "campaign_smoke.toml")],
    "identify": ["--aircraft", "light"],
}
def _numeric_options():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    cases = []
    for cmd, p in sub.choices.items():
        for act in p._actions:
            if act.type not in (float, int) or not act.option_strings:
                continue
            opt = act.option_strings[-1]
            nargs = act.nargs if isinstance(act.nargs, int) else 1
            for v in FLOATS if act.type is float else INTS:
                cases.append((cmd, opt, v, nargs))
    return cases


CASES = _numeric_options()


@pytest.fixture(scope="module")
def tlog(tmp_path_factory):
    """A short flighttow tlog for the replay cases."""
    d = tmp_path_factory.mktemp("bad_input")
    path = d / "a.tlog"
    assert main(["simulate", "--aircraft", "light", "--duration", "20", "--out", str(d / "sim"), "--tlog", str(path),
                 "--masses", "30"]) == 0
    return path


def _argv(cmd, opt, value, nargs, tmp_path, tlog_path):
    base = list(BASES[cmd])
    if opt in base:
        i = base.index(opt)
        del base[i:i + 2]
    if cmd == "replay":
        base = [str(tlog_path)] + base
    if cmd in ("simulate", "paper", "campaign"):
        base += ["--out", str(tmp_path / "out")]
    return [cmd, *base, opt, *([value] * nargs), "--json"]


def _alarm(signum, frame):
    raise TimeoutError("no answer within 60 s")


def _no_nonfinite(text):
    def bad(c):
        raise AssertionError(f"JSON holds {c}")

    return json.loads(text, parse_constant=bad)


@pytest.mark.slow
@pytest.mark.parametrize("cmd,opt,value,nargs", CASES, ids=[f"{c}{o}={v}" for c, o, v, _ in CASES])
def test_numeric_option_extremes(cmd, opt, value, nargs, tmp_path, capsys, request):
    tlog_path = request.getfixturevalue("tlog") if cmd == "replay" else None
    argv = _argv(cmd, opt, value, nargs, tmp_path, tlog_path)
    capsys.readouterr()  # what the fixture's flight printed
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(60)
    try:
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's usage error (e.g. "nan" for an integer)
            code = exc.code
            assert code == 2
            assert "usage:" in capsys.readouterr().err
            return
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    out, err = capsys.readouterr()
    assert code in (0, 1, 2), err
    assert "Traceback" not in err and "np.float64" not in err + out
    if code == 0:
        _no_nonfinite(out)
    else:
        lines = [ln for ln in err.strip().splitlines() if ln.startswith("flighttow ")]
        assert len(lines) == 1, err
        if code == 2:
            assert opt.lstrip("-") in lines[0], lines[0]
