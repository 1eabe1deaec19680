"""Whole-sweep checks with real JSBSim flights.

* the same sweep serially, with a 2-process pool and on a Dask LocalCluster gives identical
  ``sweep.parquet`` contents;
* a sweep killed half-way resumes: a rerun flies only the missing points and its table equals
  an uninterrupted run;
* a deliberately failing flight (a corrupted script) is marked failed with its reason while
  the others complete; the command exits 0 with a warning.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pandas as pd
import pytest

from hingeline.paths import resolve_script
from hingeline.sweep import grid, run_sweep

# Short flights keep the suite fast; the doublet manoeuvre starts early in the script.
END_S = 4.0
POINTS = grid(alt_m=[1000.0, 6000.0], mach=[0.7, 0.9])
ARCHS = ["ideal", "eha"]


def short_script(dst: Path, end_s: float = END_S, name: str = "doublet") -> Path:
    """A copy of a built-in script that ends at ``end_s`` (same aircraft, same manoeuvre start)."""
    src = resolve_script(name)
    tree = ET.parse(src)
    run = tree.getroot().find("run")
    run.set("end", f"{min(float(run.get('end', end_s)), end_s):g}")
    tree.write(dst)
    return dst


@pytest.fixture(scope="module")
def script(tmp_path_factory):
    return str(short_script(tmp_path_factory.mktemp("scr") / "doublet-short.xml"))


@pytest.fixture(scope="module")
def serial(tmp_path_factory, script):
    out = tmp_path_factory.mktemp("serial")
    table = run_sweep(POINTS, scripts=[script], architectures=ARCHS, out_dir=out, jobs=1,
                      progress=False)
    return out, table


def test_serial_sweep_flies_every_point(serial):
    _, table = serial
    assert len(table) == len(POINTS) * len(ARCHS)
    assert (table["status"] == "ok").all(), table[["alt_m", "mach", "architecture", "message"]]
    eha = table[table["architecture"] == "eha"]
    # the plant is in the loop: energy drawn and actuators above bay temperature
    assert (eha["shaft_energy_J"] > 0).all()
    ideal = table[table["architecture"] == "ideal"]
    assert (ideal["shaft_energy_J"] == 0).all()
    # higher dynamic pressure (low altitude, high Mach) → larger peak hinge moments
    lo = table[(table["alt_m"] == 1000.0) & (table["mach"] == 0.9) & (table["architecture"] == "ideal")]
    hi = table[(table["alt_m"] == 6000.0) & (table["mach"] == 0.7) & (table["architecture"] == "ideal")]
    assert float(lo["envelope.qbar_max_Pa"].iloc[0]) > float(hi["envelope.qbar_max_Pa"].iloc[0])


def test_pool_and_dask_give_identical_tables(serial, script, tmp_path):
    out1, t1 = serial
    t2 = run_sweep(POINTS, scripts=[script], architectures=ARCHS, out_dir=tmp_path / "j2", jobs=2,
                   progress=False, figures=False)
    pd.testing.assert_frame_equal(t1, t2, check_exact=True)
    pd.testing.assert_frame_equal(pd.read_parquet(out1 / "sweep.parquet"),
                                  pd.read_parquet(tmp_path / "j2" / "sweep.parquet"), check_exact=True)
    from distributed import Client, LocalCluster

    # workers warmed as they start by hingeline's preload hook (sweep.execution.dask_setup),
    # which the scheduler and the nannies load too
    hook = ["hingeline.sweep.execution"]
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      preload=hook, preload_nanny=hook, scheduler_kwargs={"preload": hook}) as cl, \
            Client(cl) as client:
        assert all(client.run(lambda: "hingeline.cosim" in __import__("sys").modules).values())
        # with every technology's kernels loaded by a doublet each
        warmed = client.run(lambda: list(__import__("hingeline.sweep.execution", fromlist=["warmed"]).warmed))
        assert all(w == [(a, "ok") for a in ("ideal", "sha", "ema", "eha")] for w in warmed.values()), warmed
        # and their statistical profiler off (its CPU is taken from the flights)
        assert not any(client.run(lambda dask_worker: "profile" in dask_worker.periodic_callbacks).values())
        # and every server's upkeep at the hook's pace: tick 1 s (Dask: 20 ms), memory monitor
        # 0.5 s (100 ms), on workers, nannies and the scheduler
        from hingeline.sweep.execution import UPKEEP_MS

        def paces(server):
            return {k: server.periodic_callbacks[k].callback_time for k in UPKEEP_MS if k in server.periodic_callbacks}

        assert all(p == UPKEEP_MS for p in client.run(lambda dask_worker: paces(dask_worker)).values())
        assert all(paces(n) == UPKEEP_MS for n in cl.workers.values())
        assert paces(cl.scheduler) == {"tick": UPKEEP_MS["tick"]}
        t3 = run_sweep(POINTS, scripts=[script], architectures=ARCHS, out_dir=tmp_path / "dask",
                       scheduler=client, progress=False, figures=False)
    pd.testing.assert_frame_equal(t1, t3, check_exact=True)
    assert sorted(p.name for p in out1.glob("envelope_*.png")) == [
        "envelope_doublet-short_eha.png", "envelope_doublet-short_ideal.png"]


@pytest.mark.parametrize("sig, jobs", [(signal.SIGKILL, "1"), (signal.SIGINT, "2")], ids=["kill-9", "ctrl-c-j2"])
def test_killed_sweep_resumes_only_missing_points(serial, script, tmp_path, sig, jobs, interruptible):
    _, reference = serial
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "hingeline", "sweep", "--alt", "1000,6000", "--mach", "0.7,0.9",
           "--script", script, "--arch", "ideal", "--arch", "eha", "--out", str(out), "--no-progress",
           "--no-figures", "-j", jobs]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
                            preexec_fn=interruptible)
    pts = out / "points"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if pts.is_dir() and len(list(pts.glob("*.json"))) >= 3:
            break
        time.sleep(0.005)
    assert proc.poll() is None, "the sweep finished before it could be killed"
    os.killpg(proc.pid, sig)  # the whole process group, as Ctrl-C in a terminal does
    _, err = proc.communicate(timeout=30)
    if sig == signal.SIGINT:
        assert proc.returncode == 130 and b"finished results are kept" in err
    done = {p.name: p.stat().st_mtime_ns for p in pts.glob("*.json")}
    assert 0 < len(done) < len(reference)
    assert not (out / "sweep.parquet").exists()
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    m = re.search(r"(\d+) flights: (\d+) from cache, (\d+) flown", p.stdout)
    assert m and int(m[2]) == len(done) and int(m[3]) == len(reference) - len(done), p.stdout
    for name, mtime in done.items():  # finished points were not flown again
        assert (pts / name).stat().st_mtime_ns == mtime
    pd.testing.assert_frame_equal(pd.read_parquet(out / "sweep.parquet"), reference, check_exact=True)


def test_failing_flights_are_recorded_and_the_rest_complete(script, tmp_path):
    """A corrupted script and an unreachable envelope point (Mach 2.5 at sea level)."""
    bad = tmp_path / "corrupt.xml"
    bad.write_text(Path(script).read_text()[:300])  # truncated XML
    spec = tmp_path / "sweep.toml"
    spec.write_text(f'[sweep]\nscripts = ["{script}", "{bad}"]\narchitectures = ["ideal"]\n'
                    '[[points]]\nalt_m = 3000.0\nmach = 0.8\n[[points]]\nalt_m = 0.0\nmach = 2.5\n')
    out = tmp_path / "fail"
    cmd = [sys.executable, "-m", "hingeline", "sweep", str(spec), "--out", str(out), "--no-progress"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "warning" in p.stderr and "3 of 4 flights failed" in p.stderr
    t = pd.read_parquet(out / "sweep.parquet")
    assert list(t["status"]) == ["ok", "error", "trim-failed", "error"]
    assert t["message"].iloc[0] == ""
    assert "not valid XML" in t["message"].iloc[1] and "not valid XML" in t["message"].iloc[3]
    assert "trim" in t["message"].iloc[2].lower()
    assert t["canard-left.force_peak_N"].iloc[0] > 0


def test_fuel_fraction_sets_the_aircraft_mass_and_logs_are_kept(script, tmp_path):
    pts = grid(alt_m=[3000.0], mach=[0.8], fuel_frac=[0.1, 1.0])
    t = run_sweep(pts, scripts=[script], architectures=["ideal"], out_dir=tmp_path, keep_logs=True,
                  progress=False, figures=False)
    assert list(t["fuel_frac"]) == [0.1, 1.0]
    m = [pd.read_parquet(tmp_path / "logs" / k / "log.parquet")["mass_kg"].iloc[0] for k in t["key"]]
    # two tanks of 1125 kg (aircraft file): 90 % of 2250 kg more fuel in the second point
    assert m[1] - m[0] == pytest.approx(0.9 * 2250.0, rel=1e-6)
