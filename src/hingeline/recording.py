"""Recorded flights for replay: reading, validation and uniform resampling.

A recording is a ``log.parquet`` of ``hingeline run`` (or its run directory) or a user CSV
with ``time_s``, ``alt_m``, ``mach`` and, per surface id, ``<id>.cmd_rad`` or
``<id>.pos_rad`` and ``<id>.hinge_moment_Nm``. :func:`read_recording` reads it (a long
Parquet log streamed in chunks), validates it (columns present, numeric, finite; time
strictly increasing) and samples it uniformly (a decimated ``--log-rate`` log goes back to
its JSBSim frame interval); :mod:`hingeline.replay` replays it.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import HingelineError
from .logs import LOG_NAME, SUMMARY_NAME
from .surfaces import SURFACE_IDS

if TYPE_CHECKING:  # (pandas is imported where a DataFrame is built: a replay streams arrays)
    import pandas as pd

#: Columns of a recording, besides time: required, and required per surface.
REQUIRED = ("time_s", "alt_m", "mach")
PER_SURFACE_LOAD = "hinge_moment_Nm"
#: Rows per chunk streamed through the plant (and per row group of a replayed log).
CHUNK_ROWS = 20_000


@dataclass(frozen=True)
class Recording:
    """A recorded flight ready to replay (uniformly sampled).

    A uniformly sampled ``log.parquet`` stays on disk: :func:`read_recording` checks it in
    one streamed pass and keeps only its time column; :meth:`chunks` streams the columns a
    replay needs, so memory does not grow with the mission's length. A CSV or a resampled
    recording is held in memory (:attr:`data`).

    Attributes
    ----------
    source : str
        File it was read from.
    script : str
        Script name of the recorded flight (from its ``summary.json``), else the file name.
    dt_s : float
        Sample interval.
    resampled : bool
        True if the input was not uniformly sampled and was interpolated.
    columns : tuple of str
        Its column names.
    time_s : numpy.ndarray
        Sample times.
    engage_row : int
        First row where the recorded flight's plant was active (see :func:`_engage_index`).
    status : str
        Status of the recorded flight.
    """

    source: str
    script: str
    frame: pd.DataFrame | None = field(repr=False)
    dt_s: float
    resampled: bool = False
    columns: tuple[str, ...] = ()
    time_s: np.ndarray = field(default=None, repr=False)
    engage_row: int = 0
    #: Status of the recorded flight (its ``summary.json``): a replay of an interrupted or
    #: failed flight covers only what was flown and keeps that status.
    status: str = "ok"

    @property
    def n_rows(self) -> int:
        return len(self.time_s)

    @property
    def duration_s(self) -> float:
        return float(self.n_rows * self.dt_s)

    @property
    def streamed(self) -> bool:
        """True when the samples are read from the file chunk by chunk."""
        return self.frame is None

    @cached_property
    def data(self) -> pd.DataFrame:
        """All columns in memory (read from the file if streamed: avoid for long missions)."""
        if self.frame is not None:
            return self.frame
        import pyarrow.parquet as pq

        return pq.read_table(self.source).to_pandas()

    def has(self, field_: str) -> bool:
        """True if every surface has the column ``<id>.<field_>``."""
        return all(f"{s}.{field_}" in self.columns for s in SURFACE_IDS)

    def matrix(self, field_: str) -> np.ndarray:
        """``(n, 7)`` array of ``<id>.<field_>`` in ``SURFACE_IDS`` order."""
        return np.column_stack([self.data[f"{s}.{field_}"].to_numpy(dtype=float) for s in SURFACE_IDS])

    def chunks(self, columns: Sequence[str], rows: int | None = None):
        """``(first row, DataFrame of columns)`` for consecutive row ranges of ``rows``
        (default :data:`CHUNK_ROWS`)."""
        import pandas as pd

        for k, a in self.arrays(columns, rows):
            yield k, pd.DataFrame(a, index=pd.RangeIndex(k, k + len(next(iter(a.values()), ()))), copy=False)

    def arrays(self, columns: Sequence[str], rows: int | None = None):
        """As :meth:`chunks`, each chunk a ``{column: numpy array}`` (no DataFrame built:
        what a replay streams)."""
        rows = CHUNK_ROWS if rows is None else int(rows)
        cols = [c for c in columns if c in self.columns]
        if self.frame is not None:
            whole = {c: self.frame[c].to_numpy() for c in cols}
            for k in range(0, len(self.frame), rows):
                yield k, {c: v[k:k + rows] for c, v in whole.items()}
            return
        import pyarrow.parquet as pq

        with pq.ParquetFile(self.source, pre_buffer=False) as f:  # no file-wide read cache
            yield from _batches(f, cols, rows)


def _expected() -> str:
    return ("expected columns time_s, alt_m, mach and, per surface id, <id>.cmd_rad or <id>.pos_rad "
            "and <id>.hinge_moment_Nm")


def read_recording(path, dt_s: float | None = None, columns: Sequence[str] | None = None) -> Recording:
    """Read and validate a recording: ``log.parquet`` (or its run directory) or a CSV.

    Parameters
    ----------
    path : path
        ``DIR/log.parquet``, ``DIR`` (a ``hingeline run`` output) or ``*.csv``.
    dt_s : float, optional
        Resample to this interval by linear interpolation (default: the recording's own
        when uniform, else the median interval; a ``hingeline run`` log decimated with
        ``--log-rate`` goes back to its JSBSim frame interval ``summary.json: dt_s``, the
        rate the plant ran at in the co-simulation).
    columns : sequence of str, optional
        Read only these columns of a Parquet log besides the required ones (speed).

    Raises
    ------
    HingelineError
        Missing file, unreadable file, missing or non-finite required columns,
        non-increasing time.
    """
    p = Path(path)
    if p.is_dir():
        p = p / LOG_NAME
    if not p.is_file():
        raise HingelineError(f"replay: recording not found: {path}")
    csv = p.suffix.lower() == ".csv"
    if not csv:
        streamed = _read_streamed(p, dt_s)
        if streamed is not None:
            return streamed
    df = _read_csv(p) if csv else _read_parquet(p, columns)
    _validate(df, p.name, csv)
    if csv:
        import pandas as pd

        df = df.apply(pd.to_numeric, errors="coerce")
    script, frame_dt, status = (p.name, None, "ok") if csv else _recorded_meta(p)
    df, step, resampled = _resample(df, p.name, dt_s, frame_dt)
    df = df.reset_index(drop=True)
    return Recording(str(p), str(script), df, step, resampled, tuple(df.columns),
                     df["time_s"].to_numpy(dtype=float), _engage_index(df), status)


def replay_columns(have) -> list[str]:
    """The columns a replay reads (inputs, bay temperature, engagement, envelope)."""
    want = set(REQUIRED) | {"T_atm_K", "T_bay_K", "nz_g", "qbar_Pa", "plant_engaged"}
    for s in SURFACE_IDS:
        want |= {f"{s}.cmd_rad", f"{s}.pos_rad", f"{s}.hinge_moment_Nm", f"{s}.power_loss_W",
                 f"{s}.speed_m_s"}
    return [c for c in have if c in want]


def _read_streamed(p: Path, dt_s) -> Recording | None:
    """A uniformly sampled Parquet log as a streamed :class:`Recording` (checked in one
    pass over the replay's columns), or None when it must be resampled in memory."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        with pq.ParquetFile(p, pre_buffer=False) as f:
            have = f.schema_arrow.names
            if "time_s" not in have:
                return None  # the in-memory path names what is missing
            t = _chunked_numpy(f.read(columns=["time_s"]).column(0))
            if len(t) < 2 or not np.issubdtype(t.dtype, np.floating):
                return None
            script, frame_dt, status = _recorded_meta(p)
            step, resampled, _ = _sampling(t, dt_s, frame_dt)
            if resampled:
                return None
            _validate_columns(have, p.name)
            rule = _engage_rule(have)
            # Only what is checked (the required columns) and what says where the plant
            # engaged, as arrays: the replay reads the rest when it streams the recording.
            cols = [c for c in have if c in set(_checked_columns(have)) | set(_engage_columns(rule))]
            engage = None
            for k, batch in _batches(f, cols):
                _validate_values(batch, p.name, False, first_row=k)
                if engage is None and rule != "none":
                    i = _first_engaged(batch, rule)
                    engage = None if i is None else k + i
    except (OSError, ValueError, pa.ArrowException) as e:
        raise HingelineError(f"replay: {p.name}: not a readable Parquet log ({e.__class__.__name__})") from None
    _validate_time(t, p.name)
    if engage is None:
        engage = len(t) if rule == "flag" else 0
    return Recording(str(p), str(script), None, step, False, tuple(have), t, engage, status)


def _batches(f, cols, rows: int = CHUNK_ROWS):
    """``(first row, {column: numpy array})`` of a ParquetFile's columns, ``rows`` at a time."""
    k = 0
    # One thread: a chunk's columns decode in ≈ 10 ms, and a replay's workers already keep
    # the cores busy (Arrow's pool there doubled their system time).
    for batch in f.iter_batches(batch_size=rows, columns=cols, use_threads=False):
        yield k, {c: _numpy(batch.column(i)) for i, c in enumerate(batch.schema.names)}
        k += batch.num_rows


def _numpy(a) -> np.ndarray:
    """A pyarrow array as numpy, as ``a.to_numpy(zero_copy_only=False)`` gives it: a
    fixed-width numeric array without nulls is a read-only view of its data buffer (taken
    here directly: pyarrow's ``to_numpy`` imports pandas on its first call, ≈ 0.15 s that a
    replay, which builds no DataFrame, need not pay)."""
    import pyarrow as pa

    t = a.type
    if a.null_count or not (pa.types.is_floating(t) or pa.types.is_integer(t)):
        return a.to_numpy(zero_copy_only=False)
    dtype = np.dtype(t.to_pandas_dtype())  # (pyarrow's own type map; it imports no pandas)
    out = np.frombuffer(a.buffers()[1], dtype=dtype, count=len(a), offset=a.offset * dtype.itemsize)
    out.flags.writeable = False
    return out


def _chunked_numpy(c) -> np.ndarray:
    """A pyarrow chunked array as one numpy array (:func:`_numpy` of each chunk)."""
    parts = [_numpy(a) for a in c.chunks]
    return parts[0] if len(parts) == 1 else np.concatenate(parts) if parts else np.zeros(0, dtype=float)


def _read_csv(p: Path) -> pd.DataFrame:
    import pandas as pd

    try:
        df = pd.read_csv(p)
    except (OSError, ValueError, pd.errors.ParserError) as e:
        raise HingelineError(f"replay: {p.name}: not a readable CSV ({e.__class__.__name__})") from None
    df.columns = [str(c).strip() for c in df.columns]
    return df


def _read_parquet(p: Path, columns: Sequence[str] | None) -> pd.DataFrame:
    """A log's columns (only those a replay reads, plus ``columns``, when given)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        have = pq.read_schema(p).names
        cols = None if columns is None else list(dict.fromkeys(replay_columns(have) + [c for c in have if c in set(columns)]))
        return pq.read_table(p, columns=cols).to_pandas()
    except (OSError, ValueError, pa.ArrowException) as e:
        raise HingelineError(f"replay: {p.name}: not a readable Parquet log ({e.__class__.__name__})") from None


def _validate(df: pd.DataFrame, name: str, csv: bool) -> None:
    """Required columns present, numeric and finite; at least 2 rows; time increasing."""
    _validate_columns(df.columns, name)
    _validate_values(df, name, csv)
    if len(df) < 2:
        raise HingelineError(f"replay: {name}: expected at least 2 rows, got {len(df)}")
    _validate_time(df["time_s"].to_numpy(dtype=float), name)


def _validate_columns(columns, name: str) -> None:
    have = set(columns)
    for c in REQUIRED:
        if c not in have:
            raise HingelineError(f"replay: {name}: missing column {c!r} ({_expected()})")
    for s in SURFACE_IDS:
        if f"{s}.{PER_SURFACE_LOAD}" not in have:
            raise HingelineError(f"replay: {name}: missing column '{s}.{PER_SURFACE_LOAD}' ({_expected()})")
        if f"{s}.cmd_rad" not in have and f"{s}.pos_rad" not in have:
            raise HingelineError(f"replay: {name}: missing column '{s}.cmd_rad' or '{s}.pos_rad' ({_expected()})")


def _checked_columns(have) -> list[str]:
    """The columns :func:`_validate_values` checks, of those in ``have``."""
    cols = [*REQUIRED]
    for s in SURFACE_IDS:
        cols += [c for c in (f"{s}.cmd_rad", f"{s}.pos_rad", f"{s}.hinge_moment_Nm") if c in have]
    return cols


def _validate_values(df, name: str, csv: bool, first_row: int = 0) -> None:
    """The required columns of ``df`` (a DataFrame or a mapping of arrays) numeric and
    finite (rows numbered from ``first_row``)."""
    for c in _checked_columns(df):
        try:
            v = np.asarray(df[c], dtype=float)
        except (TypeError, ValueError):
            raise HingelineError(f"replay: {name}: column {c!r} must be numeric") from None
        bad = ~np.isfinite(v)
        if bad.any():
            i = first_row + int(np.argmax(bad))
            raise HingelineError(f"replay: {name}: column {c!r} has a missing or non-finite value at row {i + 2 if csv else i}")


def _validate_time(t: np.ndarray, name: str) -> None:
    if len(t) < 2:
        raise HingelineError(f"replay: {name}: expected at least 2 rows, got {len(t)}")
    dts = np.diff(t)
    if (dts <= 0).any():
        i = int(np.argmax(dts <= 0))
        raise HingelineError(f"replay: {name}: time_s must increase strictly (row {i + 1}: {t[i]} → {t[i + 1]})")


def _recorded_meta(p: Path) -> tuple[str, float | None, str]:
    """Script name, JSBSim frame interval and flight status from the log's ``summary.json``
    (if readable)."""
    script, frame_dt, status = p.name, None, "ok"
    summ = p.with_name(SUMMARY_NAME)
    if summ.is_file():
        try:
            meta = json.loads(summ.read_text())
            script = meta.get("script", p.name)
            frame_dt = float(meta["dt_s"]) if meta.get("dt_s") else None
            status = str(meta.get("status") or "ok")
        except (OSError, ValueError, TypeError, KeyError):
            pass
    return script, frame_dt, status


def _sampling(t: np.ndarray, dt_s: float | None, frame_dt: float | None) -> tuple[float, bool, float]:
    """How samples at times ``t`` become uniform: as recorded, at ``dt_s``, or a decimated
    log back at its frame rate ``frame_dt``.

    Returns ``(interval, resampled, first time of the resampled grid)``.
    """
    dts = np.diff(t)
    med = float(np.median(dts))
    uniform = float(np.max(np.abs(dts - med))) <= 1e-6 * max(med, 1e-9) + 1e-9
    t_first = t[0]
    if dt_s is None and uniform and frame_dt and frame_dt > 0:
        ratio = med / frame_dt
        if round(ratio) >= 2 and abs(ratio - round(ratio)) < 1e-6:
            # A decimated `hingeline run --log-rate` log: back to the JSBSim frame rate the
            # plant ran at, inputs interpolated linearly between logged frames and held
            # over the frames before the first logged one (frames 1 … m−1).
            dt_s = frame_dt
            t_first = t[0] - (round(ratio) - 1) * frame_dt
    if dt_s is not None or not uniform:
        step = float(dt_s) if dt_s is not None else med
        if not step > 0:
            raise HingelineError(f"replay: dt: expected > 0, got {dt_s}")
        if not (uniform and abs(step - med) <= 1e-9 * med):
            return step, True, t_first
    return med, False, t_first


def _resample(df: pd.DataFrame, name: str, dt_s: float | None, frame_dt: float | None):
    """Uniform samples (:func:`_sampling`), interpolated linearly when resampled.

    Returns ``(data, interval, resampled)``.
    """
    t = df["time_s"].to_numpy(dtype=float)
    step, resampled, t_first = _sampling(t, dt_s, frame_dt)
    if resampled:
        import pandas as pd

        tn = t_first + step * np.arange(int(math.floor((t[-1] - t_first) / step + 1e-9)) + 1)
        df = pd.DataFrame({c: np.interp(tn, t, df[c].to_numpy(dtype=float)) for c in df.columns})
        df["time_s"] = tn
    return df, step, resampled


def _engage_rule(columns) -> str:
    """How a recording says where its plant engaged: a ``plant_engaged`` flag column,
    the first row with actuator losses, or nothing (replayed from the first row)."""
    if "plant_engaged" in columns:
        return "flag"
    if all(f"{s}.power_loss_W" in columns for s in SURFACE_IDS):
        return "loss"
    return "none"


def _engage_columns(rule: str) -> list[str]:
    """The columns :func:`_first_engaged` reads for ``rule``."""
    return {"flag": ["plant_engaged"], "loss": [f"{s}.power_loss_W" for s in SURFACE_IDS]}.get(rule, [])


def _first_engaged(d, rule: str) -> int | None:
    """First row of ``d`` (a DataFrame or a mapping of arrays) where the plant was active."""
    if rule == "flag":
        on = np.asarray(d["plant_engaged"]) > 0.5
    else:
        on = np.abs(np.column_stack([np.asarray(d[c], dtype=float) for c in _engage_columns(rule)])).sum(axis=1) > 0
    return int(np.argmax(on)) if on.any() else None


def _engage_index(d: pd.DataFrame) -> int:
    """First row where the recorded flight's actuator plant was active.

    ``hingeline run`` flies JSBSim's ideal actuators until the plant engages (after the
    script's trim); those rows have no actuator loss at all. A recording without loss
    columns (ideal flight, user CSV), or without any loss (an ideal flight), is replayed
    through the plant from its first row.
    """
    rule = _engage_rule(d.columns)
    if rule == "none":
        return 0
    i = _first_engaged(d, rule)
    if i is None:
        return len(d) if rule == "flag" else 0
    return i
