"""The campaign spec: a TOML file of ``simulate`` options, expanded into validated runs.

A spec has up to four tables (every key is a ``flighttow simulate`` long option with ``_`` for
``-``; the values are the option's, in its SI units)::

    [campaign]            # optional: name, out (results folder), records, plots
    [base]                # one value per option, shared by every run
    [grid]                # a list per option, or {start, stop, step} / {start, stop, num}
    [random]              # n, seed, and a distribution per option

The study is the product of the grid's values (in the file's key order) and the ``n`` random
draws (the same draws for every grid point); an option in ``[grid]`` or ``[random]`` overrides
its ``[base]`` value, and may not be in both. Distributions: ``{uniform = [lo, hi]}``,
``{normal = [mean, sd]}``, ``{integers = [lo, hi]}`` (both ends included) and
``{choice = [a, b, ...]}``. Each option draws from its own generator seeded by ``(seed, option
name)``, one value at a time, so raising ``n`` keeps the earlier draws and adding an option
leaves the others' draws alone.

Options are checked twice, both before any flight: the type against ``simulate``'s own parser
(its option names, types and choices: ``simulate_options``), then every grid value and every
draw, each with ``[base]``, through ``flighttow.flight.mission.Mission`` (the command's own
validators and messages). A bad spec raises ``ValueError`` with one line naming the table and
the key. A combination of valid values that ``Mission`` refuses (e.g. ``start = "straight"``
with wind) is not a bad spec: that run is recorded as refused.

Each run is keyed by ``run_id``: the first 16 hex digits of the SHA-256 of its resolved options
(base, grid point and draw merged; values normalised to the option's type) as sorted JSON. The
options left at ``simulate``'s defaults are not part of the key.

Tested in tests/test_campaign_spec.py (the bad specs' messages; the expansion against a hand
product; the draws' stability when ``n`` grows).
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import math
import tempfile
import tomllib
import zlib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

RESERVED = ("json", "out", "rrd", "tlog", "mavlink", "pace", "cable_rate", "telemetry_rate")
"""``simulate`` options a campaign sets itself per run (output folder and records)."""
RECORD_KINDS = ("npz", "tlog", "rrd")
DISTRIBUTIONS = ("uniform", "normal", "integers", "choice")
TABLES = ("campaign", "base", "grid", "random")
CAMPAIGN_KEYS = ("name", "out", "records", "plots")


@lru_cache(maxsize=1)
def simulate_options() -> dict:
    """``{key: argparse action}`` of ``flighttow simulate`` (key: long option, ``_`` for ``-``)."""
    from ..commands import simulate

    sub = argparse.ArgumentParser().add_subparsers()
    parser = simulate.register(sub)
    opts = {}
    for action in parser._actions:
        longs = [s for s in action.option_strings if s.startswith("--")]
        if longs and action.dest != "help":
            opts[longs[0][2:].replace("-", "_")] = action
    return opts


def _simulate_defaults() -> dict:
    """``{dest: default}`` of every ``simulate`` option."""
    return {a.dest: a.default for a in simulate_options().values()}


def coerce(where: str, key: str, value):
    """``value`` as option ``key`` takes it (bool, float, int or str), or a one-line ValueError."""
    opts = simulate_options()
    if key in RESERVED:
        raise ValueError(f"{where} {key}: set by the campaign itself (use [campaign] out/records)")
    if key not in opts:
        raise ValueError(f"{where} {key}: unknown option: not a `flighttow simulate` option")
    action = opts[key]
    if isinstance(action, argparse._StoreTrueAction):
        if not isinstance(value, bool):
            raise ValueError(f"{where} {key} = {value!r}: must be true or false")
        return value
    if action.type is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"{where} {key} = {value!r}: must be a finite number")
        return float(value)
    if action.type is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{where} {key} = {value!r}: must be an integer")
        return value
    if not isinstance(value, str):
        raise ValueError(f"{where} {key} = {value!r}: must be a string")
    if action.choices and value not in action.choices:
        raise ValueError(f"{where} {key} = {value!r}: choose one of {', '.join(action.choices)}")
    return value


def mission_for(params: dict, out_dir: str | None = None, records=(), plots: bool = False):
    """The validated ``Mission`` of one run (``simulate``'s own mapping: ``mission_from_args``)."""
    from ..commands.simulate import mission_from_args

    ns = argparse.Namespace(**_simulate_defaults())
    opts = simulate_options()
    for key, value in params.items():
        setattr(ns, opts[key].dest, value)
    # checking only the options (out_dir None): an output folder that is never written, so the
    # current directory's state cannot refuse a run (the campaign checks its own folder)
    ns.out = out_dir if out_dir is not None else str(Path(tempfile.gettempdir()) / "flighttow-campaign-check")
    if out_dir is not None:
        ns.rrd = str(Path(out_dir) / "flight.rrd") if "rrd" in records else None
        ns.tlog = str(Path(out_dir) / "flight.tlog") if "tlog" in records else None
    from dataclasses import replace

    return replace(mission_from_args(ns), plots=plots)


def run_id(params: dict) -> str:
    """Key of a run: 16 hex digits of the SHA-256 of its resolved options as sorted JSON."""
    text = json.dumps(params, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Run:
    """One point of the study: its key, its resolved options, and a refusal found before flying."""

    run_id: str
    params: dict
    refused: str | None = None


@dataclass(frozen=True)
class CampaignSpec:
    """A parsed, validated spec (see the module docstring); ``runs`` in study order."""

    source: str
    name: str
    out_dir: str
    base: dict
    grid: dict
    random: dict
    n_draws: int
    seed: int
    records: tuple = ()
    plots: bool = False
    runs: tuple = field(default_factory=tuple)

    @property
    def varied(self) -> tuple:
        """The options the study varies (grid first, then random)."""
        return tuple(self.grid) + tuple(k for k in self.random if k not in self.grid)


def _grid_values(key: str, spec) -> list:
    """A grid entry: a list, or {start, stop, step} / {start, stop, num} with both ends included."""
    where = f"[grid] {key}"
    if isinstance(spec, list):
        values = spec
    elif isinstance(spec, dict):
        if set(spec) not in ({"start", "stop", "step"}, {"start", "stop", "num"}):
            raise ValueError(f"{where}: a range is {{start, stop, step}} or {{start, stop, num}}, got keys {sorted(spec)}")
        for k, v in spec.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{where}.{k} = {v!r}: must be a finite number")
        if "num" in spec:
            if not isinstance(spec["num"], int) or spec["num"] < 0:
                raise ValueError(f"{where}.num = {spec['num']!r}: must be an integer >= 1")
            values = list(np.linspace(spec["start"], spec["stop"], spec["num"]))
        else:
            if spec["step"] == 0:
                raise ValueError(f"{where}.step = 0: must not be zero")
            count = math.floor((spec["stop"] - spec["start"]) / spec["step"] + 1e-9) + 1
            values = [spec["start"] + i * spec["step"] for i in range(max(count, 0))]
        if all(isinstance(spec[k], int) for k in spec if k != "num"):
            values = [int(round(v)) for v in values]
        else:
            values = [float(v) for v in values]
    else:
        raise ValueError(f"{where} = {spec!r}: must be a list of values or a range table {{start, stop, step}}")
    if not values:
        raise ValueError(f"{where}: empty grid: give at least one value")
    out = [coerce(where, key, v) for v in values]
    if len(set(map(repr, out))) != len(out):
        raise ValueError(f"{where}: repeated values {values!r}: each grid value once")
    return out


def _draws(key: str, dist, n: int, seed: int) -> list:
    """``n`` draws of one option from its own generator (seeded by seed and the option name)."""
    where = f"[random] {key}"
    if not isinstance(dist, dict) or len(dist) != 1 or next(iter(dist)) not in DISTRIBUTIONS:
        raise ValueError(f"{where} = {dist!r}: give one distribution: {', '.join(f'{{{d} = [...]}}' for d in DISTRIBUTIONS)}")
    kind, args = next(iter(dist.items()))
    if not isinstance(args, list) or not args or (kind != "choice" and len(args) != 2):
        raise ValueError(f"{where}.{kind} = {args!r}: needs " + ("a non-empty list" if kind == "choice" else "two numbers"))
    if kind != "choice":
        for a in args:
            if isinstance(a, bool) or not isinstance(a, (int, float)) or not math.isfinite(a):
                raise ValueError(f"{where}.{kind} = {args!r}: needs two finite numbers")
        if (kind == "normal" and args[1] < 0) or (kind != "normal" and args[1] < args[0]):
            raise ValueError(f"{where}.{kind} = {args!r}: " + ("sd must be >= 0" if kind == "normal" else "needs lo <= hi"))
        if kind == "integers" and not all(isinstance(a, int) for a in args):
            raise ValueError(f"{where}.integers = {args!r}: needs two integers")
    rng = np.random.default_rng([seed, zlib.crc32(key.encode())])
    draw = {"uniform": lambda: float(rng.uniform(args[0], args[1])), "normal": lambda: float(rng.normal(args[0], args[1])),
            "integers": lambda: int(rng.integers(args[0], args[1], endpoint=True)),
            "choice": lambda: args[int(rng.integers(0, len(args)))]}[kind]
    return [coerce(where, key, draw()) for _ in range(n)]


def _check_tables(data: dict, source: str):
    """Refuse unknown tables and [campaign] keys."""
    for t in data:
        if t not in TABLES:
            raise ValueError(f"{source}: [{t}]: unknown table: a spec has {', '.join(f'[{x}]' for x in TABLES)}")
        if not isinstance(data[t], dict):
            raise ValueError(f"{source}: {t} = {data[t]!r}: must be a table [{t}]")
    for k in data.get("campaign", {}):
        if k not in CAMPAIGN_KEYS:
            raise ValueError(f"[campaign] {k}: unknown key: choose from {', '.join(CAMPAIGN_KEYS)}")
    if not data.get("base", {}).get("aircraft") and "aircraft" not in data.get("grid", {}) and "aircraft" not in data.get("random", {}):
        raise ValueError("[base] aircraft: missing: every run needs an aircraft (in [base], [grid] or [random])")


def _campaign_table(c: dict, source: str) -> tuple:
    """name, out folder, records and per-run plots of the [campaign] table."""
    name = c.get("name", Path(source).stem if source else "campaign")
    if not isinstance(name, str) or not name:
        raise ValueError(f"[campaign] name = {name!r}: must be a non-empty string")
    out = c.get("out", f"campaign-{name}")
    if not isinstance(out, str) or not out:
        raise ValueError(f"[campaign] out = {out!r}: must be a folder path")
    records = c.get("records", [])
    if not isinstance(records, list) or any(r not in RECORD_KINDS for r in records):
        raise ValueError(f"[campaign] records = {records!r}: a list of {', '.join(RECORD_KINDS)}")
    plots = c.get("plots", False)
    if not isinstance(plots, bool):
        raise ValueError(f"[campaign] plots = {plots!r}: must be true or false")
    return name, out, tuple(records), plots


def _random_table(r: dict) -> tuple:
    """n, seed and the distributions of the [random] table."""
    if not r:
        return 1, 0, {}
    n, seed = r.get("n"), r.get("seed")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"[random] n = {n!r}: must be an integer >= 1 (the number of draws)")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"[random] seed = {seed!r}: must be an integer >= 0")
    dists = {k: v for k, v in r.items() if k not in ("n", "seed")}
    if not dists:
        raise ValueError("[random]: no option to draw: add e.g. turbulence_seed = {integers = [1, 1000]}")
    return n, seed, {k: _draws(k, v, n, seed) for k, v in dists.items()}


def _check_aircraft(where: str, names: list):
    """Each varied aircraft name is a preset (checked before [base], which needs one)."""
    from ..specs import aircraft

    for name in names:
        try:
            aircraft(name)
        except ValueError as exc:
            raise ValueError(f"{where} aircraft = {name!r}: {exc}") from None


def _check_alone(base: dict, where: str, key: str, values: list):
    """Each value of a varied option with [base] alone: the option's own range (simulate's validators)."""
    for v in values:
        try:
            mission_for({**base, key: v})
        except ValueError as exc:
            raise ValueError(f"{where} {key} = {v!r}: {exc}") from None


def parse_spec(data: dict, source: str = "") -> CampaignSpec:
    """Validate a spec given as the TOML's dict and expand its runs (see the module docstring)."""
    _check_tables(data, source)
    name, out, records, plots = _campaign_table(data.get("campaign", {}), source)
    base = {k: coerce("[base]", k, v) for k, v in data.get("base", {}).items()}
    grid = {k: _grid_values(k, v) for k, v in data.get("grid", {}).items()}
    n, seed, draws = _random_table(data.get("random", {}))
    both = set(grid) & set(draws)
    if both:
        raise ValueError(f"[random] {sorted(both)[0]}: also in [grid]: vary an option in one table only")
    if "aircraft" in base and ("aircraft" in grid or "aircraft" in draws):
        base = {k: v for k, v in base.items() if k != "aircraft"}
    varied = {**grid, **draws}
    alone = {**base, **({"aircraft": varied["aircraft"][0]} if "aircraft" in varied else {})}
    _check_aircraft("[grid]" if "aircraft" in grid else "[random]", varied.get("aircraft", []))
    try:
        mission_for(alone)
    except ValueError as exc:
        raise ValueError(f"[base] {exc}") from None
    for table, values in (("[grid]", grid), ("[random]", draws)):
        for key, vals in values.items():
            _check_alone(alone, table, key, vals)
    runs = []
    for combo in itertools.product(*grid.values()):
        for i in range(n):
            params = {**base, **dict(zip(grid, combo)), **{k: v[i] for k, v in draws.items()}}
            runs.append(_run(params))
    return CampaignSpec(source, name, out, base, grid, draws, n, seed, records, plots, tuple(runs))


def _run(params: dict) -> Run:
    """A run with its key; refused here when Mission refuses the combination."""
    try:
        mission_for(params)
        refused = None
    except ValueError as exc:
        refused = str(exc)
    return Run(run_id(params), params, refused)


def load_spec(path) -> CampaignSpec:
    """Read and validate a spec file; a ValueError (one line naming the file or key) when it is bad."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise ValueError(f"SPEC {path}: cannot read it: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ValueError(f"SPEC {path}: not a text file (TOML is UTF-8)") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"SPEC {path}: malformed TOML: {exc}") from None
    return parse_spec(data, str(p))
