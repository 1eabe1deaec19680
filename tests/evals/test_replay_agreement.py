"""Replay agrees with the closed-loop co-simulation of the same design.

A doublet is flown with the plant in the loop (real JSBSim), its log replayed open loop
through the same design: actuator temperatures within 2 K and energies within 2 % (the
issue's acceptance figures), from a log of every frame and from a decimated log.
"""

from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hingeline.cosim import fly
from hingeline.paths import resolve_script
from hingeline.replay import FAST_SUBSTEP_S, read_recording, replay
from hingeline.surfaces import SURFACE_IDS

END_S = 8.0


def short_script(dst: Path, end_s: float) -> Path:
    """The built-in doublet ending at ``end_s`` (the manoeuvre is over by 5 s)."""
    tree = ET.parse(resolve_script("doublet"))
    run = tree.getroot().find("run")
    run.set("end", f"{min(float(run.get('end')), end_s):g}")
    tree.write(dst)
    return dst


@pytest.fixture(scope="module")
def flights(tmp_path_factory):
    d = tmp_path_factory.mktemp("agree")
    script = short_script(d / "doublet-agree.xml", END_S)
    out = {}
    for arch in ("eha", "sha"):
        out[arch] = fly(script, arch, alt_m=2000.0, mach=0.85, out_dir=d / arch)
    return d, out


def _energies(s):
    return {k: s[k] for k in ("shaft_energy_J", "supply_loss_energy_J", "actuator_in_energy_J",
                              "actuator_loss_energy_J")}


def check_agreement(closed, replayed, temp_tol_K=2.0, energy_rel=0.02, per_surface_rel=0.02):
    """Temperatures within ``temp_tol_K``; total energies within ``energy_rel``; each
    surface's energy within ``per_surface_rel`` of its own plus 0.5 % of all actuators' (a
    floor for small consumers such as the rudder, a few % of the total)."""
    sc, sr = closed.summary.to_dict(), replayed.summary.to_dict()
    floor = 0.005 * sc["actuator_in_energy_J"]
    for sid in SURFACE_IDS:
        a, b = sc["surfaces"][sid], sr["surfaces"][sid]
        assert abs(a["temperature_max_K"] - b["temperature_max_K"]) <= temp_tol_K, sid
        assert abs(b["energy_in_J"] - a["energy_in_J"]) <= per_surface_rel * a["energy_in_J"] + floor, sid
    for k, v in _energies(sc).items():
        assert sr[k] == pytest.approx(v, rel=energy_rel), k
    # output energy changes sign with the air loads: compare it on the scale of the input
    assert abs(sr["actuator_out_energy_J"] - sc["actuator_out_energy_J"]) <= energy_rel * sc["actuator_in_energy_J"]


@pytest.mark.parametrize("arch", ["eha", "sha"])
def test_replay_of_own_log_matches_closed_loop(flights, arch):
    d, fl = flights
    closed = fl[arch]
    assert closed.ok and closed.summary.shaft_energy_J > 0
    rec = read_recording(d / arch / "log.parquet")
    r = replay(rec, arch)
    # output like hingeline run: the same log columns and summary keys (plus "replay")
    assert list(r.log.columns) == list(closed.log.columns)
    assert set(r.summary.to_dict()) == set(closed.summary.to_dict()) | {"replay"}
    assert r.summary.frames == closed.summary.frames
    check_agreement(closed, r)
    # series, not just peaks: temperature traces within 2 K at every sample
    for sid in SURFACE_IDS:
        dT = np.abs(r.log[f"{sid}.temperature_K"].to_numpy() - closed.log[f"{sid}.temperature_K"].to_numpy())
        assert dT.max() <= 2.0, sid
    # the plant's positions reproduce the closed-loop surface positions
    err = max(np.abs(r.log[f"{s}.pos_rad"] - closed.log[f"{s}.pos_rad"]).max() for s in SURFACE_IDS)
    assert err < np.radians(0.5)


def test_fast_replay_totals_match_closed_loop(flights):
    """``--fast`` (2.5 ms plant sub-steps): totals within 2 %, temperatures within 2 K; per
    surface, the EHA canards' energy on this violent doublet is up to ≈ 10 % low (their
    speed loop is the stiffest; docs/replay.md), so only 15 % is asserted there."""
    d, fl = flights
    for arch in ("eha", "sha"):
        closed = fl[arch]
        r = replay(read_recording(d / arch / "log.parquet"), arch, substep_s=FAST_SUBSTEP_S)
        check_agreement(closed, r, per_surface_rel=0.15)


def test_replay_of_decimated_log_matches_closed_loop(flights, tmp_path):
    """A log written at 50 Hz (every 2nd frame) is replayed at the 100 Hz frame rate."""
    d, fl = flights
    script = short_script(tmp_path / "doublet-dec.xml", END_S)
    closed = fly(script, "eha", alt_m=2000.0, mach=0.85, out_dir=tmp_path / "dec", log_rate_hz=50.0)
    rec = read_recording(tmp_path / "dec" / "log.parquet")
    assert rec.resampled and rec.dt_s == pytest.approx(closed.summary.dt_s)
    r = replay(rec, "eha")
    assert r.summary.frames == closed.summary.frames
    check_agreement(closed, r)


def test_replay_through_another_design_differs_as_expected(flights):
    """Same recorded duty, other design: SHA draws hydraulic flow, EHA electric power."""
    d, fl = flights
    rec = read_recording(d / "eha" / "log.parquet")
    sha = replay(rec, "sha").summary.to_dict()
    eha = replay(rec, "eha").summary.to_dict()
    assert sha["flow_peak_m3_s"] > 0 and sha["bus_current_peak_A"] == 0
    assert eha["flow_peak_m3_s"] == 0 and eha["bus_current_peak_A"] > 0
    # SHA replay of the EHA's log is near the SHA's own closed-loop flight: same manoeuvre,
    # but the control law moved the surfaces differently with the other actuators in the
    # loop (open loop cannot see that), so only the order of magnitude must hold
    own = fl["sha"].summary.to_dict()
    assert sha["shaft_energy_J"] == pytest.approx(own["shaft_energy_J"], rel=0.25)


def test_four_designs_in_two_processes_equal_one_process(flights, tmp_path):
    """``hingeline replay`` of the flown EHA doublet through eha, ema, sha and EHA option 2
    with its logs: the designs dealt to two forked workers (``-j 2``) give the logs,
    summaries, table and figure of one process (``-j 1``), bit for bit."""
    d, _ = flights
    opt2 = tmp_path / "option2.toml"
    opt2.write_text('[architecture]\nname = "eha-option-2"\n\n[eha]\ndisplacement_factor = 2.0\n')
    designs = ["--arch", "eha", "--arch", "ema", "--arch", "sha", "--arch", f"eha:{opt2}"]
    out = {}
    for jobs in (1, 2):
        out[jobs] = tmp_path / f"j{jobs}"
        p = subprocess.run([sys.executable, "-m", "hingeline", "replay", str(d / "eha"), *designs, "--logs",
                            "-j", str(jobs), "--out", str(out[jobs])], capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        assert f"4 designs on {jobs} process" in p.stdout
    wall = {"wall_time_s", "plant_wall_s", "realtime_factor"}
    for design in ("eha", "ema", "sha", "eha-option-2"):
        one, two = (json.loads((out[j] / design / "summary.json").read_text()) for j in (1, 2))
        for s in (one, two):
            for k in wall:
                s.pop(k, None)
                s["replay"].pop(k, None)
        assert one == two, design
        a, b = (pd.read_parquet(out[j] / design / "log.parquet") for j in (1, 2))
        pd.testing.assert_frame_equal(a, b, check_exact=True)
        assert np.isfinite(a["supply.shaft_power_W"]).all()
    for name in ("comparison.csv", "comparison.png"):
        assert (out[1] / name).read_bytes() == (out[2] / name).read_bytes(), name
