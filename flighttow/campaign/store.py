"""The results of a campaign: one Parquet file per run in a folder, written as the runs finish.

``OUT/results/<run_id>.parquet`` holds one row (the columns of ``ROW_SCHEMA``, then one
``param_<option>`` column per option of the run, typed as the option is). Each file is written
to a temporary name and renamed into place, so a crash or Ctrl-C leaves every earlier result
whole and no half-written row. The folder opens in one line as a table:
``pandas.read_parquet("OUT/results")``, ``pyarrow.parquet.read_table("OUT/results")`` or
``polars.read_parquet("OUT/results/*.parquet")``.

Rows: ``run_id``, ``status`` ("ok", "refused" or "failed"), ``message`` (the refusal or the stop
reason), ``stop_time_s`` (simulated time at which a failed flight stopped), ``wall_s``, ``cpu_s``, ``worker``
(host:pid that ran it), the
envelope metrics (``METRICS``), ``params_json`` (the run's options) and ``result_json`` (the
JSON ``flighttow simulate --json`` prints for it, by the same ``cli.dumps``: non-finite numbers
are null and listed under ``null_values``).

Tested in tests/test_campaign.py (resume, exactly once after a lost worker).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

METRICS = (
    ("drogue_offset_m", "drogue mean offset from its target, m"),
    ("drogue_excursion_m", "drogue excursion radius, m"),
    ("tension_peak_n", "peak tow tension, N"),
    ("breaking_tension_n", "cable breaking load, N"),
    ("tension_peak_ratio", "peak tension / breaking load"),
    ("altitude_dev_max_m", "largest altitude deviation, m"),
    ("airspeed_dev_max_m_s", "largest airspeed deviation, m/s"),
    ("realtime_factor", "simulated s per wall s"),
)
ROW_SCHEMA = [("run_id", pa.string()), ("status", pa.string()), ("message", pa.string()),
              ("stop_time_s", pa.float64()), ("wall_s", pa.float64()), ("cpu_s", pa.float64()),
              ("worker", pa.string())] + \
             [(k, pa.float64()) for k, _ in METRICS] + [("params_json", pa.string()), ("result_json", pa.string())]
STATUSES = ("ok", "refused", "failed")


def finite(obj):
    """``obj`` with every non-finite float (and numpy scalar) made JSON-safe: NaN/inf become None."""
    if isinstance(obj, dict):
        return {str(k): finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    if hasattr(obj, "tolist"):
        return finite(obj.tolist())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def make_folder(path, option: str = "--out") -> Path:
    """Create ``path`` (and its parents); a one-line ValueError naming ``option`` when it cannot be."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{option} {path}: cannot create the folder: {exc.strerror or exc}") from None
    if not os.access(p, os.W_OK):
        raise ValueError(f"{option} {path}: the folder is not writable")
    return p


def _param_type(value):
    """Arrow type of an option value (bool before int: a bool is an int in Python)."""
    if isinstance(value, bool):
        return pa.bool_()
    if isinstance(value, int):
        return pa.int64()
    if isinstance(value, float):
        return pa.float64()
    return pa.string()


class ResultStore:
    """The results folder (see the module docstring)."""

    def __init__(self, folder):
        self.folder = Path(folder)

    def run_ids(self) -> set:
        """Keys of the runs already stored (the file names: nothing is read)."""
        if not self.folder.is_dir():
            return set()
        return {p.stem for p in self.folder.glob("*.parquet")}

    def write(self, row: dict) -> Path:
        """Store one run's row atomically (temporary file, then rename); returns its path."""
        from ..cli import dumps  # simulate --json's own strict JSON (non-finite -> null, listed in null_values)

        self.folder.mkdir(parents=True, exist_ok=True)
        params = row["params"]
        values = {k: row.get(k) for k, _ in ROW_SCHEMA}
        values["params_json"] = json.dumps(params, sort_keys=True)
        values["result_json"] = None if row.get("result") is None else dumps(row["result"])
        for k, _ in METRICS:
            v = values[k]
            values[k] = None if v is None or not math.isfinite(v) else float(v)
        fields = list(ROW_SCHEMA) + [(f"param_{k}", _param_type(v)) for k, v in sorted(params.items())]
        values.update({f"param_{k}": v for k, v in params.items()})
        table = pa.Table.from_pylist([values], schema=pa.schema(fields))
        final = self.folder / f"{row['run_id']}.parquet"
        tmp = self.folder / f".{row['run_id']}.{os.getpid()}.tmp"
        pq.write_table(table, tmp)
        os.replace(tmp, final)
        return final

    def read(self) -> list[dict]:
        """Every stored row as a dict (``params`` and ``result`` decoded from their JSON)."""
        rows = []
        for path in sorted(self.folder.glob("*.parquet")) if self.folder.is_dir() else []:
            for r in pq.read_table(path).to_pylist():
                r["params"] = json.loads(r.pop("params_json"))
                text = r.pop("result_json")
                r["result"] = None if text is None else json.loads(text)
                rows.append(r)
        return rows
