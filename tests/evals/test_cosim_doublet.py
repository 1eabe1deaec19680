"""Lockstep co-simulation of the sizing doublet on the real JSBSim, every technology."""

import json
import warnings

import numpy as np
import pandas as pd
import pytest

from hingeline import cli
from hingeline.cosim import fly, log_columns
from hingeline.errors import FlightError, HingelineError
from hingeline.paths import jsbsim_root

TECHS = ("sha", "ema", "eha")


@pytest.fixture(scope="module")
def flights():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # EHA pumps/motors extrapolate the catalogs (by design)
        return {a: fly("doublet", a) for a in ("ideal",) + TECHS}


@pytest.mark.parametrize("tech", TECHS)
def test_doublet_tracks_the_ideal_actuators(flights, tech):
    ref, log = flights["ideal"].log, flights[tech].log
    assert flights[tech].ok and len(log) == len(ref)
    assert flights[tech].summary.envelope.nz_max_g > 5.0
    # The actuators meet the 50 ms / 50 deg/s spec, so the flight stays close to the ideal one.
    # (At this sizing point the elevon loads reach the stall load; the SHA, whose valve flow
    # falls as sqrt(p_s - p_L), is the slowest there and deviates most, as in the case study.)
    for col, frac in (("nz_g", 0.10), ("p_rad_s", 0.05)):
        rms = np.sqrt(np.mean((log[col].to_numpy() - ref[col].to_numpy()) ** 2))
        assert rms < frac * np.ptp(ref[col].to_numpy()), (col, rms)
    alt_rms = np.sqrt(np.mean((log["alt_m"].to_numpy() - ref["alt_m"].to_numpy()) ** 2))
    assert alt_rms < 30.0
    for sid in ("elevon-inner-left", "canard-left", "rudder"):
        d = log[f"{sid}.pos_rad"].to_numpy() - ref[f"{sid}.pos_rad"].to_numpy()
        assert np.sqrt(np.mean(d**2)) < np.radians(1.0), sid


def _fast_but_idle(log, sid="elevon-inner-left"):
    v = log[f"{sid}.speed_m_s"].abs()
    pout = log[f"{sid}.power_out_W"].abs()
    return (v > 0.5 * v.max()) & (pout < 0.2 * pout.max())


def test_sha_draws_power_when_fast_electric_when_output_high(flights):
    """The case study's Figure 14: SHA power follows speed, EMA/EHA power follows output."""
    sid = "elevon-inner-left"
    share = {}
    for tech in TECHS:
        log = flights[tech].log
        mask = _fast_but_idle(log, sid)
        assert mask.sum() >= 10
        pin = log[f"{sid}.power_in_W"]
        share[tech] = pin[mask].mean() / pin.max()
    assert share["sha"] > 0.5
    assert share["ema"] < 0.3 and share["eha"] < 0.3
    # Correlations: SHA input power with |speed|, EMA input power with positive output power.
    sha, ema = flights["sha"].log, flights["ema"].log
    assert np.corrcoef(sha[f"{sid}.power_in_W"], sha[f"{sid}.speed_m_s"].abs())[0, 1] > 0.9
    assert np.corrcoef(ema[f"{sid}.power_in_W"], ema[f"{sid}.power_out_W"].clip(lower=0))[0, 1] > 0.8
    # The SHA needs more shaft power for the same manoeuvre.
    peaks = {t: flights[t].summary.shaft_power_peak_W for t in TECHS}
    assert peaks["sha"] > peaks["eha"] > peaks["ema"] > 0


@pytest.mark.parametrize("tech", TECHS)
def test_energy_balance_over_the_flight(flights, tech):
    s = flights[tech].summary.to_dict()
    rhs = (s["actuator_out_energy_J"] + s["actuator_loss_energy_J"] + s["supply_loss_energy_J"]
           + s["actuator_kinetic_end_J"] - s["actuator_kinetic_start_J"])
    assert s["shaft_energy_J"] > 0
    assert abs(s["shaft_energy_J"] - rhs) <= 0.01 * s["shaft_energy_J"]
    # Independent check from the log (every frame is logged): ∫P_shaft dt.
    log = flights[tech].log
    e_log = log["supply.shaft_power_W"].sum() * s["dt_s"]
    assert e_log == pytest.approx(s["shaft_energy_J"], rel=1e-9)


def test_two_identical_runs_give_bit_identical_logs(flights):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        again = fly("doublet", "ema")
    pd.testing.assert_frame_equal(again.log, flights["ema"].log, check_exact=True)


def test_run_writes_log_and_summary(tmp_path):
    out = tmp_path / "run"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rc = cli.main(["run", "doublet", "--arch", "ema", "--out", str(out), "--log-rate", "20",
                       "--no-progress", "--set", "hingeline/doublet/nz-g=5"])
    assert rc == 0
    log = pd.read_parquet(out / "log.parquet")
    assert list(log.columns) == log_columns()
    assert len(log) == pytest.approx(12.0 * 20, abs=2)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "ok" and s["architecture"] == "ema"
    for sid in log.columns[log.columns.str.endswith(".force_N")]:
        peak = s["surfaces"][sid.split(".")[0]]["force_peak_N"]
        assert peak >= log[sid].abs().max() - 1e-9  # summary peaks cover every frame
    assert not (out / "log.parts").exists()


CRASH_SCRIPT = """<?xml version="1.0"?>
<runscript name="dive-into-the-ground">
  <use aircraft="delta-canard" initialize="ic-doublet"/>
  <run start="0.0" end="60.0" dt="0.01">
    <event name="gear up">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="gear/gear-cmd-norm" value="0"/>
      <set name="gear/gear-pos-norm" value="0"/>
    </event>
  </run>
</runscript>
"""


def test_a_crash_stops_with_a_clear_message_and_keeps_the_log(tmp_path):
    script = tmp_path / "dive.xml"
    script.write_text(CRASH_SCRIPT)
    dive = {"ic/h-agl-ft": 1500.0, "ic/gamma-deg": -45.0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = fly(script, "eha", properties=dive, root=jsbsim_root(), on_failure="return")
        assert f.status == "crashed" and "ground" in f.message
        assert 1.0 < f.log["time_s"].iloc[-1] < 60.0
        # the compiled frame loop's check stops it where the binding's loop does
        with pytest.MonkeyPatch.context() as mp:
            mp.setenv("HINGELINE_PROPERTY_BINDING", "1")
            b = fly(script, "eha", properties=dive, root=jsbsim_root(), on_failure="return")
        assert (b.status, b.message, b.summary.frames) == (f.status, f.message, f.summary.frames)
        pd.testing.assert_frame_equal(b.log, f.log, check_exact=True)
        assert b.summary.envelope == f.summary.envelope
        out = tmp_path / "out"
        with pytest.raises(FlightError, match="hit the ground"):
            fly(script, "eha", properties=dive, root=jsbsim_root(), out_dir=out)
    kept = pd.read_parquet(out / "log.parquet")
    assert len(kept) == len(f.log)
    assert json.loads((out / "summary.json").read_text())["status"] == "crashed"


def test_bad_input_is_one_line_exit_2(tmp_path, capsys):
    assert cli.main(["run", str(tmp_path / "missing.xml"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert "missing.xml" in err and "\n" not in err and "Traceback" not in err
    bad = tmp_path / "bad.xml"
    bad.write_text("<runscript><use aircraft='no-such-plane' initialize='x'/>")
    assert cli.main(["run", str(bad), "--no-progress"]) == 2
    assert "bad.xml" in capsys.readouterr().err
    assert cli.main(["run", "doublet", "--arch", "hydrogen", "--no-progress"]) == 2
    assert "hydrogen" in capsys.readouterr().err
    with pytest.raises(HingelineError, match="unknown JSBSim property"):
        fly("doublet", "ideal", properties={"no/such/prop": 1.0})


def test_sized_with_margin_no_actuator_is_overpowered_at_the_worst_point():
    """300 m, M 0.9: the study's worst sizing point, EMA sized on the case-study loads."""
    from hingeline.surfaces import surfaces

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = fly("doublet", "ema", alt_m=300.0, mach=0.9)
    log = f.log
    assert f.ok and f.summary.envelope.nz_max_g < 9.0
    for s in surfaces():
        pos = log[f"{s.id}.pos_rad"]
        assert s.defl_min_rad + 1e-3 < pos.min() and pos.max() < s.defl_max_rad - 1e-3, s.id
        assert log[f"{s.id}.power_loss_W"].max() < 20e3, s.id


def test_an_overpowered_canard_stops_at_its_end_stop():
    """Sized at 0.7 of its peak load the EMA canard is driven by the air load to its stop."""
    from hingeline.surfaces import surface

    c = surface("canard-left")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = fly("doublet", "ema", alt_m=300.0, mach=0.9, config={"loads": {"canard": 52e3}},
                on_failure="return")
    pos = f.log["canard-left.pos_rad"]
    assert pos.min() >= c.defl_min_rad - 1e-12 and pos.max() <= c.defl_max_rad + 1e-12
    assert np.isclose(pos, c.defl_max_rad).any() or np.isclose(pos, c.defl_min_rad).any()


def test_ctrl_c_keeps_the_log_and_a_summary_marked_interrupted(tmp_path, interruptible):
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-m", "hingeline", "run", "mission", "--arch", "ema",
                          "--out", str(out), "--no-progress"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         preexec_fn=interruptible)
    deadline = time.time() + 120
    # the run writes into a temporary sibling of --out (swapped in at the end)
    while (not list(tmp_path.glob(".run.tmp-*/log.parts/part-*.arrow")) and time.time() < deadline
           and p.poll() is None):
        time.sleep(0.1)  # wait for the first chunk on disk: the mission is under way
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err and str(out) in err
    log = pd.read_parquet(out / "log.parquet")
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "interrupted" and 0 < s["duration_s"] < 1900
    assert len(log) >= 20_000 and log["time_s"].is_monotonic_increasing
