"""Flight logs: chunked, atomic Parquet writing and reading.

A log is written as the flight goes, in chunks, so memory does not grow with mission
length. Each chunk is a complete Arrow IPC file ``DIR/log.parts/part-NNNNN.arrow``, written
to a temporary name and renamed (atomic on POSIX), and one row group of ``DIR/log.parquet``,
which is streamed to a temporary name. When the flight ends — normally or with a handled
failure — that file is closed and renamed into place and the parts are removed. A killed
run therefore leaves either a complete ``log.parquet`` or a ``log.parts/`` directory of
complete chunks (clearly partial, readable with :func:`read_log`), never a corrupt file.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import HingelineError

# pandas and pyarrow are imported where a table is built, written or read: a flight whose
# log stays in memory and is never read (a sweep flight without kept logs) needs neither,
# and they are ≈ 0.2 s of CPU in a cold sweep worker's first import.
if TYPE_CHECKING:
    import pandas as pd
    import pyarrow as pa

LOG_NAME = "log.parquet"
PARTS_NAME = "log.parts"
SUMMARY_NAME = "summary.json"


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and ``os.replace``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def atomic_write_json(path: Path, obj) -> None:
    """Write ``obj`` as indented JSON, atomically."""
    atomic_write_bytes(path, (json.dumps(obj, indent=2, sort_keys=False) + "\n").encode())




#: Parquet options of ``log.parquet``. Flight-log columns are slowly varying floats whose
#: values almost never repeat: dictionary encoding (pyarrow's default) costs most of the
#: write time and saves nothing, so it is off; byte-stream-split (each byte plane of the
#: 8-byte floats stored together: exponents and high mantissa bytes of smooth signals
#: compress well) with zstd level 1 halves the file at a quarter of the CPU time of the
#: former default (snappy + dictionary). Measured on the 32-min EHA mission (192 k rows,
#: 104 columns): 171 MB / 2.1 s CPU → 88 MB / 0.3 s CPU. Statistics are not written
#: (nothing filters on them).
PARQUET_OPTIONS = {"compression": "zstd", "compression_level": 1, "use_dictionary": False,
                   "write_statistics": False}


def parquet_options(schema: pa.Schema) -> dict:
    """:data:`PARQUET_OPTIONS` with byte-stream-split on the floating-point columns."""
    import pyarrow as pa

    floats = [f.name for f in schema if pa.types.is_floating(f.type)]
    return {**PARQUET_OPTIONS, "use_byte_stream_split": floats}


def atomic_write_parquet(path: Path, df: pd.DataFrame) -> None:
    """Write a DataFrame of numbers as Parquet with the log encoding, atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    table = pa.Table.from_pandas(df, preserve_index=False)
    pq.write_table(table, tmp, **parquet_options(table.schema))
    os.replace(tmp, path)


def _arrow_array(c: np.ndarray) -> pa.Array:
    """``pyarrow.array(c)`` of a numeric column, without the check for pandas objects that
    imports pandas (a sweep worker keeping logs needs pyarrow, not pandas): the same values,
    no nulls (NaN stays NaN), sharing the column's memory as ``pyarrow.array`` does."""
    import pyarrow as pa

    if c.dtype.kind not in "fiu" or not c.dtype.isnative:
        return pa.array(c)
    c = np.ascontiguousarray(c)
    return pa.Array.from_buffers(pa.from_numpy_dtype(c.dtype), len(c), [None, pa.py_buffer(c)])


class ChunkedLogWriter:
    """Buffer rows of a fixed column set in a preallocated array; write chunks to disk.

    Each full chunk is handed to a background thread (the buffers are double: the flight
    goes on filling the other one) which writes it twice: as a complete Arrow IPC file
    ``log.parts/part-NNNNN.arrow`` (uncompressed, near a memory copy; renamed into place,
    so a killed run leaves readable chunks) and as one row group of the final Parquet file,
    streamed to a temporary name. :meth:`close` waits for the thread, closes the Parquet
    file, renames it to ``log.parquet`` and removes the parts: the log is encoded once,
    while flying, instead of once per chunk and again in a merge at the end.

    The writer knows nothing of the log schema: any column names, float64 by default.

    Parameters
    ----------
    columns : sequence of str
        Column names, in row order.
    out_dir : path or None
        Where the log goes; ``None`` keeps everything in memory (for the Python API).
    chunk_rows : int
        Rows per chunk (the memory bound while flying: two chunks).
    dtypes : mapping of str to numpy dtype, optional
        Stored type of some columns (e.g. ``float32``); others are float64. Rows are
        always filled as float64.
    background : bool
        Write chunks from a background thread (default); ``False`` writes in the caller.
    """

    def __init__(self, columns, out_dir=None, chunk_rows: int = 20_000, dtypes=None,
                 background: bool = True):
        self.columns = list(columns)
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self.chunk_rows = int(chunk_rows)
        if self.chunk_rows < 1:
            raise HingelineError(f"chunk_rows: expected >= 1, got {chunk_rows}")
        self.buf = np.zeros((self.chunk_rows, len(self.columns)))
        self.n = 0
        self._spare: np.ndarray | None = None
        self._memory: list[np.ndarray] = []
        dtypes = dict(dtypes or {})
        unknown = set(dtypes) - set(self.columns)
        if unknown:
            raise HingelineError(f"dtypes: not log columns: {', '.join(sorted(unknown))}")
        self._types = [np.dtype(dtypes.get(c, np.float64)) for c in self.columns]
        self._background = bool(background)
        self._pool = None
        self._pending = None
        self._n_parts = 0
        self._pq = None
        self._tmp = None
        self._schema = None
        if self.out_dir is not None:
            import pyarrow as pa
            import pyarrow.parquet  # noqa: F401  (here, not first in the writer thread)

            self._schema = pa.schema([(c, pa.from_numpy_dtype(t))
                                      for c, t in zip(self.columns, self._types, strict=True)])
            self.out_dir.mkdir(parents=True, exist_ok=True)
            parts = self.out_dir / PARTS_NAME
            if parts.exists():
                shutil.rmtree(parts)
            final = self.out_dir / LOG_NAME
            if final.exists():
                final.unlink()
            for stale in self.out_dir.glob(f".{LOG_NAME}.tmp*"):  # of a killed run
                stale.unlink(missing_ok=True)
            self._tmp = final.with_name(f".{final.name}.tmp{os.getpid()}")

    def row(self) -> np.ndarray:
        """The next row to fill (a view into the buffer); call :meth:`commit` after."""
        return self.buf[self.n]

    def commit(self) -> None:
        self.n += 1
        if self.n == self.chunk_rows:
            self.flush()

    def append_columns(self, columns) -> None:
        """Append a block of rows given as one array per column (in column order), as one
        chunk (written like a full row buffer: one row group, one part)."""
        cols = [np.asarray(c, dtype=np.float64) for c in columns]
        if len(cols) != len(self.columns) or len({len(c) for c in cols}) > 1:
            raise HingelineError(f"log block: expected {len(self.columns)} columns of equal length")
        if not len(cols[0]):
            return
        self.flush()  # rows buffered before this block go first
        if self.out_dir is None:
            self._memory.append(np.column_stack(cols))
            return
        self._submit(cols)

    def _table(self, block) -> pa.Table:
        import pyarrow as pa

        # one contiguous run per column: a row block is transposed, a column list is as given
        cols = np.ascontiguousarray(block.T) if isinstance(block, np.ndarray) else block
        return pa.Table.from_arrays(
            [_arrow_array(c if t == c.dtype else c.astype(t)) for c, t in zip(cols, self._types, strict=True)],
            schema=self._schema)

    def _write(self, block, index: int) -> None:
        """Write one chunk: its Arrow IPC part, then its row group of the final file."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = self._table(block)
        parts = self.out_dir / PARTS_NAME
        parts.mkdir(exist_ok=True)
        path = parts / f"part-{index:05d}.arrow"
        tmp = path.with_name(f".{path.name}.tmp")
        with pa.OSFile(str(tmp), "wb") as sink, pa.ipc.new_file(sink, self._schema) as w:
            w.write_table(table)
        os.replace(tmp, path)
        if self._pq is None:
            self._pq = pq.ParquetWriter(self._tmp, self._schema, **parquet_options(self._schema))
        self._pq.write_table(table)

    def _wait(self) -> None:
        """Wait for the chunk in flight; re-raise its error (e.g. disk full) here."""
        if self._pending is not None:
            fut, self._pending = self._pending, None
            fut.result()

    def sync(self) -> None:
        """Wait until every chunk flushed so far is on disk."""
        self._wait()

    def flush(self) -> None:
        if self.n == 0:
            return
        if self.out_dir is None:
            self._memory.append(self.buf[: self.n].copy())
            self.n = 0
            return
        self._submit(self.buf[: self.n])
        if self._background:
            # The rows left the buffer for the writer thread, which owns them until written;
            # an interrupt in the flight loop reaches close(), which waits for it.
            self.buf, self._spare = self._spare, self.buf
        self.n = 0  # (without the thread: only now, after the write, are the rows safe)

    def _submit(self, block) -> None:
        """Write a chunk (row block or column list): in the background, or here."""
        self._wait()
        index = self._n_parts
        if not self._background:
            self._write(block, index)
            self._n_parts += 1
            return
        if self._pool is None:
            from concurrent.futures import ThreadPoolExecutor

            self._pool = ThreadPoolExecutor(1, thread_name_prefix="hingeline-log")
            self._spare = np.zeros(self.buf.shape)  # calloc: pages mapped as rows fill (zeros_like writes all)
        self._pending = self._pool.submit(self._write, block, index)
        self._n_parts += 1

    def close(self, lazy: bool = False) -> pd.DataFrame | MemoryLog | None:
        """Flush; in memory return the log, on disk finish ``log.parquet`` atomically (and
        return None: read it with :func:`read_log` when needed).

        ``lazy``: in memory, return the rows as a :class:`MemoryLog`, made a DataFrame only
        if asked (a sweep flight's log is never read, and pandas need not be imported)."""
        try:
            self.flush()
            self._wait()
        finally:
            if self._pool is not None:
                self._pool.shutdown(wait=True)
                self._pool = None
        if self.out_dir is None:
            data = np.concatenate(self._memory) if self._memory else np.zeros((0, len(self.columns)))
            log = MemoryLog(data, self.columns, self._types)
            return log if lazy else log.frame()
        import pyarrow.parquet as pq

        final = self.out_dir / LOG_NAME
        if self._pq is None:
            self._pq = pq.ParquetWriter(self._tmp, self._schema, **parquet_options(self._schema))
            self._pq.write_table(self._schema.empty_table())
        self._pq.close()
        self._pq = None
        os.replace(self._tmp, final)
        shutil.rmtree(self.out_dir / PARTS_NAME, ignore_errors=True)
        return None


class MemoryLog:
    """The rows of a log kept in memory, until :meth:`frame` makes them a DataFrame."""

    __slots__ = ("columns", "data", "types")

    def __init__(self, data: np.ndarray, columns, types):
        self.data, self.columns, self.types = data, list(columns), list(types)

    def frame(self) -> pd.DataFrame:
        import pandas as pd

        df = pd.DataFrame(self.data, columns=self.columns)
        narrow = {c: t for c, t in zip(self.columns, self.types, strict=True) if t != np.float64}
        return df.astype(narrow) if narrow else df


def read_log(path, columns=None) -> pd.DataFrame:
    """Read a flight log: a ``log.parquet`` file, a run directory, or a partial ``log.parts``.

    ``columns`` reads only those columns (Parquet is columnar: the others are not decoded).
    """
    import pandas as pd
    import pyarrow as pa

    p = Path(path)
    if p.is_dir():
        if (p / LOG_NAME).is_file():
            p = p / LOG_NAME
        elif (p / PARTS_NAME).is_dir():
            p = p / PARTS_NAME
        elif p.name != PARTS_NAME:
            raise HingelineError(f"log: no {LOG_NAME} or {PARTS_NAME} in {path}")
    if not p.exists():
        raise HingelineError(f"log: file not found: {path}")
    try:
        if p.is_dir():
            return _read_parts(p, columns)
        return pd.read_parquet(p, columns=None if columns is None else list(columns))
    except (OSError, ValueError, pa.ArrowException) as e:
        raise HingelineError(f"log: {path} is not a readable Parquet log ({e.__class__.__name__})") from None


def _read_parts(parts: Path, columns=None) -> pd.DataFrame:
    """The complete chunks of an unfinished log: Arrow IPC parts (``part-*.arrow``), or the
    Parquet parts (``part-*.parquet``) that earlier versions wrote."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    tables = []
    for f in sorted(parts.glob("part-*")):
        if f.suffix == ".arrow":
            with pa.memory_map(str(f)) as src:
                t = pa.ipc.open_file(src).read_all()
        elif f.suffix == ".parquet":
            t = pq.read_table(f)
        else:
            continue
        tables.append(t.select(list(columns)) if columns is not None else t)
    if not tables:
        raise HingelineError(f"log: {parts} holds no complete chunk yet")
    return pa.concat_tables(tables).to_pandas()
