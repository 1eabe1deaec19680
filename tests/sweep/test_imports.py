"""What a cold sweep worker imports: a flight needs neither pandas nor pyarrow unless it
keeps its log (then pyarrow writes it, still without pandas).

Each case runs in a fresh interpreter, as a spawned process-pool or Dask worker does: it
imports the module that unpickles ``fly_point``, flies one real doublet and reports which
of the two were loaded.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import hingeline
from hingeline.logs import read_log
from hingeline.paths import DATA_DIR

SRC = str(Path(hingeline.__file__).resolve().parents[1])

WORKER = """
import json, sys, warnings
import hingeline.sweep.execution as ex
after_import = sorted(m for m in ("pandas", "pyarrow") if m in sys.modules)
from hingeline.sweep import grid, plan
arch, keep, log_out = sys.argv[1], sys.argv[2] == "keep", sys.argv[3]
with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # the sizing warnings of the EHA's small motors
    task, = plan(grid(alt_m=[1000.0], mach=[0.6]), scripts=["doublet"], architectures=[arch],
                 keep_logs=keep)
rec = ex.fly_point(task)
if rec["log"] is not None:
    open(log_out, "wb").write(rec["log"])
print(json.dumps({"status": rec["status"], "message": rec["message"], "after_import": after_import,
                  "loaded": sorted(m for m in ("pandas", "pyarrow") if m in sys.modules),
                  "duration_s": rec["summary"].get("duration_s")}))
"""


def _fly_in_fresh_worker(arch: str, keep: bool, log_out: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([SRC, os.environ.get("PYTHONPATH", "")])}
    p = subprocess.run([sys.executable, "-c", textwrap.dedent(WORKER), arch, "keep" if keep else "-",
                        str(log_out)], env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_a_sweep_flight_without_a_kept_log_loads_neither_pandas_nor_pyarrow(tmp_path):
    got = _fly_in_fresh_worker("ideal", False, tmp_path / "log.parquet")
    assert got["status"] == "ok", got["message"]
    assert got["duration_s"] > 0
    assert got["after_import"] == []
    assert got["loaded"] == []
    assert not (tmp_path / "log.parquet").exists()


def test_a_kept_log_is_written_with_pyarrow_alone(tmp_path):
    """EHA: the motor and pump catalogs are read for its sizing, pyarrow writes the log."""
    log = tmp_path / "log.parquet"
    got = _fly_in_fresh_worker("eha", True, log)
    assert got["status"] == "ok", got["message"]
    assert got["loaded"] == ["pyarrow"]
    df = read_log(log)
    # the doublet's 12 s at JSBSim's 100 Hz, every frame logged
    assert len(df) == 1200
    np.testing.assert_allclose(np.diff(df["time_s"].to_numpy()), 0.01, rtol=1e-9)
    assert np.isfinite(df["canard-left.temperature_K"]).all()


@pytest.mark.parametrize("name", sorted(p.name for p in DATA_DIR.glob("*.csv")))
def test_packaged_tables_read_without_pandas_as_pandas_reads_them(name):
    from hingeline.paths import data_table

    ref = pd.read_csv(DATA_DIR / name)
    got = data_table(name)
    assert list(got) == list(ref.columns)
    for col, values in got.items():
        if ref[col].dtype.kind in "fi":
            assert values.dtype == np.float64
            assert values.tobytes() == ref[col].to_numpy(np.float64).tobytes(), col  # bit for bit
        else:
            assert values.tolist() == ref[col].astype(str).tolist(), col
