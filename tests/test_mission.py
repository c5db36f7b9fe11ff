"""The flight as a library (issue 9): ``flighttow.flight.mission``.

* ``flighttow simulate`` prints what it printed before its orchestration moved into the library:
  eight short flights (each aircraft's default orbit, ``--no-cable``, ``--start straight``,
  ``--kick``, wind, turbulence with shear) against reference outputs written by the pre-refactor
  code (``tests/cli_golden.py``, commit 24b464d). The table must match line for line (wall-time
  rows removed); the JSON key for key, numbers to 1e-7 relative (the kick's eigen-solve starts
  ARPACK from a random vector: two runs of the same code differ there by ~1e-10).
* ``Mission`` refuses bad input with the command's messages, before any work.
* The README's Python example runs as written.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from cli_golden import CASES, DATA, LOG, REPLAY_CASES, run_case, run_replay_case

REL = 1e-7


ISSUE11_WARNINGS = ("below the ground", "mostly slack", "of the cable's breaking tension")
"""Warnings added by issue 11 (flighttow.ground): a drogue below ground, a slack cable, a snatch."""
ISSUE11_ROWS = re.compile(r"^  (warning:? |cable flown |ground altitude, m )")
"""Table rows added by issue 11 (the ground warnings, the replay's cable and ground rows)."""


def _new_rows(lines: list[str], ref_lines: list[str]) -> list[str]:
    """The table's lines without the rows issue 11 added (those the reference does not have)."""
    return [ln for ln in lines if ln in ref_lines or not ISSUE11_ROWS.match(ln)]


def _close(a, b, path="") -> list[str]:
    """Differences between a new JSON value ``a`` and its reference ``b`` (numbers to REL relative;
    keys added since the reference are allowed: the contract is "add freely"; a reference NaN
    may be null now: the JSON became strict; so are the warnings issue 11 added, and figures
    appended to ``files.plots``)."""
    if a is None and isinstance(b, float) and math.isnan(b):
        return []
    if path == ".records.tlog.records":
        return []  # issue 11: the replay's tlog holds the window's records, no longer the whole log's
    if path.endswith(".warnings") and isinstance(a, list):
        a = [w for w in a if w in b or not any(k in str(w) for k in ISSUE11_WARNINGS)]
    if isinstance(a, dict) and isinstance(b, dict):
        bad = [f"{path}: keys missing {sorted(set(b) - set(a))}"] if set(b) - set(a) else []
        for k in set(a) & set(b):
            bad += _close(a[k], b[k], f"{path}.{k}")
        return bad
    if isinstance(a, list) and isinstance(b, list):
        if path == ".files.plots" and len(a) > len(b):  # figures added since (cable_shape.png): the old ones first
            a = a[:len(b)]
        if len(a) != len(b):
            return [f"{path}: lengths {len(a)} != {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in _close(x, y, f"{path}[{i}]")]
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool) and not isinstance(b, bool):
        if math.isnan(a) and math.isnan(b):
            return []
        return [] if math.isclose(a, b, rel_tol=REL, abs_tol=1e-12) else [f"{path}: {a!r} != {b!r}"]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


def _numbers_close(line_a: str, line_b: str) -> bool:
    """Two table lines equal, or equal but for the last printed digit of numbers (the kick's ~1e-10)."""
    if line_a == line_b:
        return True
    num = r"[-+]?\d+\.?\d*(?:e[-+]?\d+)?"
    if re.sub(num, "#", line_a) != re.sub(num, "#", line_b):
        return False
    xs, ys = re.findall(num, line_a), re.findall(num, line_b)
    return all(math.isclose(float(x), float(y), rel_tol=2e-6, abs_tol=1e-12) for x, y in zip(xs, ys))


@pytest.mark.parametrize("name", list(CASES))
def test_simulate_output_unchanged(name, tmp_path):
    js, text = run_case(name, tmp_path)
    ref_js = json.loads((DATA / f"{name}.json").read_text())
    ref_text = (DATA / f"{name}.txt").read_text().rstrip("\n")
    bad = _close(js, ref_js)
    assert not bad, "\n".join(sorted(bad)[:20])
    # lines added since the references were made: the unsettled-window warning, the ground
    # warnings and the cable flown (issue 11)
    added = ("  NOT SETTLED:", "  run at least --duration")
    ref_lines = [ln for ln in ref_text.splitlines() if not ln.startswith(added)]
    lines = _new_rows([ln for ln in text.splitlines() if not ln.startswith(added)], ref_lines)
    assert len(lines) == len(ref_lines)
    for a, b in zip(lines, ref_lines):
        assert a == b or (name == "light_kick" and _numbers_close(a, b)) or _more_plots(a, b), f"\n{a}\n{b}"


def _more_plots(line_a: str, line_b: str) -> bool:
    """The "written: ... and N plots" line with figures added since the reference (cable_shape.png)."""
    pat = r"(.*written: .* and )(\d+)( plots.*)"
    ma, mb = re.fullmatch(pat, line_a), re.fullmatch(pat, line_b)
    return bool(ma and mb and ma.group(1) == mb.group(1) and ma.group(3) == mb.group(3)
                and int(ma.group(2)) > int(mb.group(2)))


def test_readme_python_example_runs(tmp_path, monkeypatch):
    """The README's Python example, executed as written (in a scratch folder)."""
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    section = readme.split("## Python", 1)[1]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    assert (tmp_path / "light-300s" / "drogue_path.png").stat().st_size > 10_000
    assert (tmp_path / "light-300s" / "flight.npz").exists()


@pytest.mark.parametrize("kwargs, message", [
    ({"aircraft": "glider"}, "aircraft = 'glider' is unknown"),
    ({"aircraft": "light", "duration_s": 0.5}, "duration = 0.5 s is out of range: valid range is [1, 36000] s"),
    ({"aircraft": "light", "limit_margin": 0.7}, "limit-margin = 0.7 is out of range"),
    ({"aircraft": "light", "wind_speed_m_s": float("nan")}, "wind-speed = nan m/s is out of range"),
    ({"aircraft": "light", "kick_m": 5.0, "cable": False}, "kick: --kick needs the cable"),
    ({"aircraft": "light", "start": "straight", "wind_speed_m_s": 3.0}, "start: --start straight is calm-air only"),
    ({"aircraft": "light", "start": "straight", "transition_after_s": 900.0}, "transition-after = 900.0 s is out of range"),
    ({"aircraft": "light", "start": "loop"}, "start = 'loop' is unknown"),
    ({"aircraft": "light", "masses": 1}, "masses"),
    ({"aircraft": "light", "material": "wool"}, "material = 'wool' is unknown"),
    ({"aircraft": "light", "turbulence_severity": "wild"}, "turbulence-severity = 'wild' is unknown"),
])
def test_mission_refuses_bad_input_on_construction(kwargs, message):
    from flighttow import Mission

    with pytest.raises(ValueError) as exc:
        Mission(**kwargs)
    assert message in str(exc.value)


def test_record_options_refuse_bad_rates():
    from flighttow import RecordOptions

    with pytest.raises(ValueError, match=r"telemetry-rate = 0.0 Hz is out of range"):
        RecordOptions(telemetry_rate=0.0)


def test_cli_and_library_share_the_messages(capsys):
    """The command prints the library's message (exit 2) for the same bad value."""
    from flighttow.cli import main

    assert main(["simulate", "--aircraft", "light", "--duration", "0.5"]) == 2
    assert "duration = 0.5 s is out of range: valid range is [1, 36000] s" in capsys.readouterr().err


def test_result_carries_predictions_and_record(tmp_path):
    """A short calm flight: the named result holds the equilibrium and the trim at the flown orbit,
    and they are the table's predictions (tension, bank) and agree with the flown values (on the
    truth, ``ideal_sensors``: the 0.2 deg bound is the ideal case's; the sensors' is tests/test_sensors.py)."""
    from flighttow import Mission, fly_mission

    res = fly_mission(Mission(aircraft="light", duration_s=40.0, out_dir=str(tmp_path / "f"), plots=False,
                              ideal_sensors=True))
    assert res.predicted("tow_tension_n") == res.equilibrium.top_tension_n
    assert res.predicted("bank_deg") == res.trim.bank_deg
    assert abs(res.flown("tow_tension_n") / res.equilibrium.top_tension_n - 1) < 0.01
    assert abs(res.flown("bank_deg") - res.trim.bank_deg) < 0.2
    assert res.files["plots"] == [] and Path(res.files["record"]).exists()
    assert len(res.record.t_s) > 100 and res.as_dict()["steady"] is res.steady


@pytest.mark.parametrize("name", list(REPLAY_CASES))
def test_replay_output_unchanged(name, tmp_path):
    """``flighttow replay`` after its orchestration moved into ``records.replay_run``."""
    if not LOG.is_file():
        pytest.skip(f"ArduPilot SITL log not found at {LOG}")
    js, text = run_replay_case(name, tmp_path)
    bad = _close(js, json.loads((DATA / f"{name}.json").read_text()))
    assert not bad, "\n".join(sorted(bad)[:20])
    ref_lines = (DATA / f"{name}.txt").read_text().rstrip("\n").splitlines()
    assert _new_rows(text.splitlines(), ref_lines) == ref_lines


def test_commands_only_parse_and_print():
    """Issue 9: no function in flighttow/commands/ longer than 60 lines (orchestration lives in the library)."""
    import ast

    root = Path(__file__).parents[1] / "flighttow" / "commands"
    long = []
    for f in sorted(root.glob("*.py")):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.FunctionDef) and node.end_lineno - node.lineno + 1 > 60:
                long.append(f"{f.name}:{node.name} ({node.end_lineno - node.lineno + 1} lines)")
    assert not long, long
