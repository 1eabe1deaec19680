"""Sweep storage: one JSON record per finished flight (the cache), and the sweep table.

A finished flight — successful or failed in flight — is stored atomically as
``DIR/points/<key>.json`` (and its log as ``DIR/logs/<key>/log.parquet`` when kept). The
table is assembled from the stored records in input order, so serial, process-pool and Dask
runs give identical tables.
"""

from __future__ import annotations

import io
import json
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import HingelineError
from ..logs import LOG_NAME, SUMMARY_NAME, atomic_write_bytes
from ..surfaces import SURFACE_IDS
from .cache import CACHE_VERSION
from .points import POINT_KEYS

# pandas only in the functions that make, write or read the table: a sweep worker imports
# this module (through the package) and never needs it.
if TYPE_CHECKING:
    import pandas as pd

STATUS_OK = "ok"
TABLE_NAME = "sweep.parquet"

#: Summary values flattened into each row (contract E), in column order.
SUMMARY_SCALARS = (
    "duration_s",
    "frames",
    "shaft_power_peak_W",
    "shaft_power_mean_W",
    "shaft_energy_J",
    "supply_loss_energy_J",
    "actuator_in_energy_J",
    "actuator_out_energy_J",
    "actuator_loss_energy_J",
    "flow_peak_m3_s",
    "bus_current_peak_A",
)
SURFACE_SCALARS = (
    "hinge_moment_peak_Nm",
    "force_peak_N",
    "speed_peak_m_s",
    "power_in_peak_W",
    "energy_in_J",
    "temperature_max_K",
)
ENVELOPE_SCALARS = ("alt_min_m", "alt_max_m", "mach_min", "mach_max", "qbar_max_Pa", "nz_min_g", "nz_max_g")


def log_path(out_dir: Path, key: str) -> Path:
    """Where a kept sweep flight's log is."""
    return Path(out_dir) / "logs" / key / LOG_NAME


def store(out_dir: Path, task: Mapping, rec: Mapping) -> dict:
    """Write a finished flight: its log first (if kept), then the point record (the commit).

    Returns the record as :func:`load` would read it back (decoded from the bytes written,
    so a fresh result and a cached one are the same values), without reading the file."""
    key = task["key"]
    if rec.get("log") is not None:
        d = log_path(out_dir, key).parent
        atomic_write_bytes(d / LOG_NAME, rec["log"])
        atomic_write_bytes(d / SUMMARY_NAME, (json.dumps(rec["summary"], indent=2) + "\n").encode())
    doc = {
        "cache_version": CACHE_VERSION,
        "key": key,
        "point": task["point"],
        "script": task["script"],
        "architecture": task["arch_name"],
        "status": rec["status"],
        "message": rec["message"],
        "summary": rec["summary"],
        "log": rec.get("log") is not None,
        "wall_s": rec["wall_s"],
    }
    text = json.dumps(doc, indent=1) + "\n"
    atomic_write_bytes(out_dir / "points" / f"{key}.json", text.encode())
    return json.loads(text)


def load(out_dir: Path, key: str, need_log: bool) -> dict | None:
    p = out_dir / "points" / f"{key}.json"
    try:
        doc = json.loads(p.read_text())
    except (OSError, ValueError):
        return None
    if doc.get("key") != key or doc.get("cache_version") != CACHE_VERSION:
        return None
    if need_log and doc.get("status") == STATUS_OK and not log_path(out_dir, key).is_file():
        return None
    return doc


def _row(task: Mapping, doc: Mapping, input_cols: Sequence[str]) -> dict:
    s = doc.get("summary") or {}
    pt = task["point"]
    row: dict = {}
    for c in input_cols:
        if c.startswith("property."):
            row[c] = float(pt.get("properties", {}).get(c[len("property."):], np.nan))
        else:
            row[c] = float(pt.get(c, np.nan))
    row.update(script=task["script"], architecture=task["arch_name"],
               status=doc["status"], message=doc["message"] or "")
    surf = s.get("surfaces") or {}
    for sid in SURFACE_IDS:
        vals = surf.get(sid) or {}
        for q in SURFACE_SCALARS:
            row[f"{sid}.{q}"] = _num(vals.get(q))
    for q in SUMMARY_SCALARS:
        row[q] = _num(s.get(q))
    env = s.get("envelope") or {}
    for q in ENVELOPE_SCALARS:
        row[f"envelope.{q}"] = _num(env.get(q))
    row["key"] = task["key"]
    return row


def _num(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")

def assemble(tasks: list[dict], docs: Mapping[str, Mapping]) -> pd.DataFrame:
    """The sweep table from the stored records, in task (input) order.

    Tasks without a record (interrupted) are left out.
    """
    import pandas as pd

    input_cols = ["alt_m", "mach"]
    for k in POINT_KEYS:
        if k not in input_cols and any(k in t["point"] for t in tasks):
            input_cols.append(k)
    props = sorted({n for t in tasks for n in t["point"].get("properties", {})})
    input_cols += [f"property.{n}" for n in props]
    rows = [_row(t, docs[t["key"]], input_cols) for t in tasks if t["key"] in docs]
    table = pd.DataFrame(rows)
    if table.empty:
        table = pd.DataFrame(columns=[*input_cols, "script", "architecture", "status", "message", "key"])
    for c in ("script", "architecture", "status", "message", "key"):
        table[c] = table[c].astype(str)
    return table.reset_index(drop=True)


def atomic_parquet(path: Path, df: pd.DataFrame) -> None:
    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    atomic_write_bytes(path, buf.getvalue())


def read_sweep(out_dir) -> pd.DataFrame:
    """Read ``DIR/sweep.parquet``."""
    import pandas as pd

    p = Path(out_dir)
    p = p / TABLE_NAME if p.is_dir() else p
    if not p.is_file():
        raise HingelineError(f"sweep: file not found: {p}")
    return pd.read_parquet(p)


def clear_cache(out_dir) -> None:
    """Remove the stored points and logs of a sweep directory."""
    for sub in ("points", "logs"):
        shutil.rmtree(Path(out_dir) / sub, ignore_errors=True)

