"""Replay: input validation, resampling, supply chain and energy balance, design comparison.

Synthetic recordings only (cheap); agreement with the closed loop is in
``tests/evals/test_replay_agreement.py``.
"""

from __future__ import annotations

import dataclasses
import json
import pickle
import subprocess
import sys
import textwrap
import threading

import numpy as np
import pandas as pd
import pytest

from hingeline.errors import HingelineError
from hingeline.replay import compare, format_table, read_recording, replay
from hingeline.supply import ElectricSupplyParams, HydraulicSupplyParams
from hingeline.surfaces import SURFACE_IDS, surfaces


def recording(duration_s=6.0, dt=0.01, amp_rad=0.08, load_frac=0.3, freq_hz=0.5, t0=0.0):
    """Doublet-like commands on every surface with a restoring hinge moment ∝ deflection."""
    t = t0 + np.arange(int(round(duration_s / dt))) * dt
    d = {"time_s": t, "alt_m": np.full_like(t, 3000.0), "mach": np.full_like(t, 0.8),
         "T_atm_K": np.full_like(t, 268.65)}
    for s in surfaces():
        cmd = amp_rad * np.sin(2 * np.pi * freq_hz * t)
        d[f"{s.id}.cmd_rad"] = cmd
        d[f"{s.id}.pos_rad"] = cmd
        # restoring: H < 0 for δ > 0 → actuator load F = −H/r > 0 resists the motion
        d[f"{s.id}.hinge_moment_Nm"] = -load_frac * s.stall_load_N * s.arm_m * cmd / amp_rad
    return pd.DataFrame(d)


def write_csv(df, path):
    df.to_csv(path, index=False)
    return path


@pytest.mark.parametrize("mutate, match", [
    (lambda d: d.drop(columns=["mach"]), "missing column 'mach'"),
    (lambda d: d.drop(columns=["rudder.hinge_moment_Nm"]), "missing column 'rudder.hinge_moment_Nm'"),
    (lambda d: d.drop(columns=["canard-left.cmd_rad", "canard-left.pos_rad"]), "canard-left.cmd_rad' or"),
    (lambda d: d.assign(**{"elevon-inner-left.hinge_moment_Nm": d["elevon-inner-left.hinge_moment_Nm"].where(d.index != 5)}),
     "non-finite value at row 7"),
    (lambda d: d.assign(time_s=d["time_s"].where(d.index != 3, 0.0)), "time_s must increase strictly"),
    (lambda d: d.head(1), "at least 2 rows"),
])
def test_bad_csv_is_one_clear_error(tmp_path, mutate, match):
    p = write_csv(mutate(recording(1.0)), tmp_path / "rec.csv")
    with pytest.raises(HingelineError, match=match) as e:
        read_recording(p)
    assert "rec.csv" in str(e.value) and "\n" not in str(e.value)


def test_cli_bad_input_exit_status_2(tmp_path):
    p = subprocess.run([sys.executable, "-m", "hingeline", "replay", str(tmp_path / "none.csv"),
                        "--arch", "eha", "--out", str(tmp_path / "o")], capture_output=True, text=True)
    assert p.returncode == 2 and "recording not found" in p.stderr and "Traceback" not in p.stderr


def test_nonuniform_csv_is_resampled_linearly(tmp_path):
    d = recording(1.0)
    t = d["time_s"].to_numpy().copy()
    t[1:-1] += np.where(np.arange(1, len(t) - 1) % 2, 0.002, -0.002)  # jitter ±2 ms
    d["time_s"] = t
    d["alt_m"] = 100.0 * t  # linear: interpolation must reproduce it exactly
    rec = read_recording(write_csv(d, tmp_path / "j.csv"))
    assert rec.resampled
    assert np.allclose(np.diff(rec.data["time_s"]), rec.dt_s)
    assert np.allclose(rec.data["alt_m"], 100.0 * rec.data["time_s"], atol=1e-9)


def test_sha_replay_supply_chain_and_energy_balance(tmp_path):
    rec = read_recording(write_csv(recording(), tmp_path / "r.csv"))
    f = replay(rec, "sha", out_dir=tmp_path / "sha")
    lg, s = f.log, f.summary.to_dict()
    hyd = HydraulicSupplyParams()
    dt = rec.dt_s
    q = lg[[f"{sid}.flow_m3_s" for sid in SURFACE_IDS]].sum(axis=1).to_numpy()
    assert np.all(q > 0)  # leakage at least
    # Independent: P_shaft = (p_s − p_t) Q / (η_pump η_gb)
    shaft = (hyd.supply_pressure_Pa - hyd.tank_pressure_Pa) * q / (hyd.pump_efficiency * hyd.gearbox_efficiency)
    assert np.allclose(lg["supply.shaft_power_W"], shaft, rtol=1e-12)
    assert np.allclose(lg["supply.flow_m3_s"], q, rtol=1e-12)
    assert s["shaft_energy_J"] == pytest.approx(shaft.sum() * dt, rel=1e-9)
    # Whole chain: shaft = actuator output + actuator losses + supply losses + Δkinetic (1 %)
    lhs = s["shaft_energy_J"]
    rhs = (s["actuator_out_energy_J"] + s["actuator_loss_energy_J"] + s["supply_loss_energy_J"]
           + s["actuator_kinetic_end_J"] - s["actuator_kinetic_start_J"])
    assert lhs == pytest.approx(rhs, rel=0.01)
    # Output like hingeline run: both files, same schema
    from hingeline.cosim import log_columns

    assert list(pd.read_parquet(tmp_path / "sha" / "log.parquet").columns) == log_columns()
    on_disk = json.loads((tmp_path / "sha" / "summary.json").read_text())
    assert on_disk["shaft_energy_J"] == s["shaft_energy_J"] and on_disk["status"] == "ok"


def test_ema_replay_electric_supply_and_tracking(tmp_path):
    rec = read_recording(write_csv(recording(load_frac=0.1), tmp_path / "r.csv"))
    f = replay(rec, "ema", write_log=True)
    lg, s = f.log, f.summary.to_dict()
    ele = ElectricSupplyParams()
    pdc = lg[[f"{sid}.dc_power_W" for sid in SURFACE_IDS]].sum(axis=1).to_numpy()
    assert np.all(pdc >= 0)
    assert np.allclose(lg["supply.bus_current_A"], pdc / ele.bus_voltage_V, rtol=1e-12)
    assert np.allclose(lg["supply.shaft_power_W"], pdc / (ele.generator_efficiency * ele.gearbox_efficiency))
    assert lg["supply.flow_m3_s"].abs().max() == 0.0
    # The actuators follow a 0.5 Hz command well inside their 50 °/s / 50 ms capability:
    # position within the first-order lag of the command, |δ − δ_cmd| ≲ ω τ A (+ margin).
    err = (lg["elevon-inner-left.pos_rad"] - lg["elevon-inner-left.cmd_rad"]).abs().iloc[100:].max()
    assert err < 2 * (2 * np.pi * 0.5) * 0.05 * 0.08
    assert s["actuator_kinetic_start_J"] == 0.0
    rhs = (s["actuator_out_energy_J"] + s["actuator_loss_energy_J"] + s["supply_loss_energy_J"]
           + s["actuator_kinetic_end_J"])
    # no recuperation: energy regenerated by aiding loads is dissipated, never returned
    assert s["shaft_energy_J"] >= s["actuator_in_energy_J"] > 0
    assert s["shaft_energy_J"] == pytest.approx(rhs, rel=0.01)


def test_ideal_replay_reproduces_kinematic_power(tmp_path):
    d = recording(2.0)
    rec = read_recording(write_csv(d, tmp_path / "r.csv"))
    f = replay(rec, "ideal")
    lg = f.log
    for s in surfaces():
        # the crank linkage, written out: x = r sin δ, F = −H/(r cos δ) (crank neutral 0)
        assert s.crank_neutral_rad == 0.0
        pos = d[f"{s.id}.pos_rad"].to_numpy()
        x = s.arm_m * np.sin(pos)
        v = np.diff(x) / rec.dt_s
        F = -d[f"{s.id}.hinge_moment_Nm"].to_numpy() / (s.arm_m * np.cos(pos))
        assert np.allclose(lg[f"{s.id}.speed_m_s"].to_numpy()[1:], v)
        assert np.allclose(lg[f"{s.id}.power_out_W"].to_numpy()[1:], F[1:] * v)
    assert f.summary.shaft_energy_J == 0.0
    assert np.allclose(lg["T_bay_K"], lg["canard-left.temperature_K"])


def test_eha_option_2_runs_cooler_and_comparison_files(tmp_path):
    """Case study: doubling the EHA pump displacement lowers motor torque → less heating."""
    rec = read_recording(write_csv(recording(duration_s=30.0, load_frac=0.6), tmp_path / "r.csv"))
    opt2 = tmp_path / "option2.toml"
    opt2.write_text("[eha]\ndisplacement_factor = 2.0\n")
    table = compare(rec, ["eha", f"eha:{opt2}"], out_dir=tmp_path / "cmp")
    assert list(table["design"]) == ["eha", "eha+option2"]
    one, two = table.iloc[0], table.iloc[1]
    assert two["actuator_mass_kg"] > one["actuator_mass_kg"]
    # the bigger motor's winding runs cooler (its bigger pump leaks more into its oil)
    logs = {k: pd.read_parquet(tmp_path / "cmp" / k / "log.parquet") for k in ("eha", "eha+option2")}
    for sid in SURFACE_IDS:
        w1, w2 = (logs[k][f"{sid}.winding_K"].max() for k in ("eha", "eha+option2"))
        assert w2 < w1, sid
    for name in ("comparison.csv", "comparison.png", "eha/log.parquet", "eha+option2/summary.json"):
        assert (tmp_path / "cmp" / name).is_file()
    assert pd.read_csv(tmp_path / "cmp" / "comparison.csv")["design"].tolist() == ["eha", "eha+option2"]


def test_replay_is_deterministic(tmp_path):
    rec = read_recording(write_csv(recording(2.0), tmp_path / "r.csv"))
    a = replay(rec, "eha").log
    b = replay(rec, "eha").log
    pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_streamed_chunks_equal_one_pass_and_compare_equals_single_replays(tmp_path, monkeypatch):
    """A Parquet log streams through the plant in chunks; the result does not depend on the
    chunk size, and replaying several designs in one pass equals replaying each alone."""
    import hingeline.recording as R

    src = tmp_path / "rec" / "log.parquet"
    src.parent.mkdir()
    recording(duration_s=5.0, load_frac=0.5).to_parquet(src, index=False)
    rec = read_recording(src)
    assert rec.streamed and rec.n_rows == 500
    whole = replay(rec, "ema").log
    monkeypatch.setattr(R, "CHUNK_ROWS", 37)  # 14 chunks, the last one short (the recording's chunks)
    pd.testing.assert_frame_equal(replay(rec, "ema").log, whole, check_exact=True)
    table = compare(rec, ["sha", "ema"], out_dir=tmp_path / "cmp")
    for f in table.attrs["flights"]:
        alone = replay(rec, f.architecture, out_dir=tmp_path / f"alone-{f.architecture}")
        assert f.summary == dataclasses.replace(alone.summary, wall_time_s=f.summary.wall_time_s,
                                                replay=f.summary.replay)
        pd.testing.assert_frame_equal(f.log, alone.log, check_exact=True)  # both read from disk


def test_tables_derived_from_a_comparison_share_its_flights_and_logs(tmp_path):
    """pandas deep-copies ``attrs`` into every derived table: the flights (with their logs
    in memory) are shared instead, and the text table reads the same values."""
    rec = read_recording(write_csv(recording(2.0), tmp_path / "r.csv"))
    table = compare(rec, ["sha", "eha"], write_log=True)
    flights = table.attrs["flights"]
    assert len(flights) == 2 and all(len(f.log) == rec.n_rows for f in flights)
    for derived in (table.head(), table["design"], table.copy(deep=True)):
        assert derived.attrs["flights"] is flights
    lines = format_table(table).splitlines()
    assert len(lines) == 3
    for line, r in zip(lines[1:], table.itertuples(index=False), strict=True):
        assert line.split()[0] == r.design and float(line.split()[1]) == round(r.actuator_mass_kg, 1)


def test_a_replay_loads_pandas_only_to_build_its_table(tmp_path):
    """Reading a Parquet recording and replaying it through designs builds no DataFrame,
    so pandas (≈ 0.15 s to import) is loaded only for the comparison table (fresh
    interpreter: this one has pandas)."""
    src = tmp_path / "rec" / "log.parquet"
    src.parent.mkdir()
    recording(duration_s=2.0, load_frac=0.5).to_parquet(src, index=False)
    code = """
        import json, sys, warnings
        warnings.simplefilter("ignore")
        import hingeline.replay as R
        seen = {"import": "pandas" in sys.modules}
        rec = R.read_recording(sys.argv[1], columns=())
        seen["read"] = "pandas" in sys.modules
        for k, d in rec.arrays(list(rec.columns)):
            pass
        seen["streamed"] = "pandas" in sys.modules
        flights, _ = R._replay_all(rec, [(R._resolve_arch(a), None) for a in ("eha", "sha")], write_log=False)
        seen["replayed"] = "pandas" in sys.modules
        table = R.compare(rec, ["eha", "sha"], write_log=False, jobs=1)
        seen["table"] = "pandas" in sys.modules
        seen["rows"] = len(table)
        seen["same"] = [f.summary.shaft_energy_J for f in flights] == list(table["shaft_energy_J"])
        print(json.dumps(seen))
    """
    p = subprocess.run([sys.executable, "-c", textwrap.dedent(code), str(src)], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    assert json.loads(p.stdout.strip().splitlines()[-1]) == {
        "import": False, "read": False, "streamed": False, "replayed": False, "table": True, "rows": 2, "same": True}


def test_the_command_starts_the_figure_helper_before_its_own_imports(tmp_path):
    """``hingeline replay`` through several designs forks the figure's helper before it
    imports numba or JSBSim (the helper's matplotlib import then overlaps them), and the
    figure is drawn."""
    src = tmp_path / "rec" / "log.parquet"
    src.parent.mkdir()
    recording(duration_s=2.0, load_frac=0.5).to_parquet(src, index=False)
    code = """
        import json, sys
        import hingeline.replay_figure as RF
        seen = {}
        start = RF.start_drawing
        def spy():
            seen.update({m: m in sys.modules for m in ("numba", "jsbsim", "pyarrow", "matplotlib")})
            return start()
        RF.start_drawing = spy
        from hingeline.cli import main
        rc = main(["replay", sys.argv[1], "--arch", "eha", "--arch", "sha", "--out", sys.argv[2]])
        print(json.dumps({"rc": rc, **seen}))
    """
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, "-c", textwrap.dedent(code), str(src), str(out)], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    assert json.loads(p.stdout.strip().splitlines()[-1]) == {
        "rc": 0, "numba": False, "jsbsim": False, "pyarrow": False, "matplotlib": False}
    assert (out / "comparison.png").stat().st_size > 10_000


def test_logs_of_earlier_versions_replay_the_same(tmp_path):
    """A log written with the former encoding (snappy, dictionary pages) replays exactly as
    the current encoding: Parquet files carry their own encoding."""
    new = tmp_path / "new"
    flight = replay(read_recording(write_csv(recording(3.0), tmp_path / "r.csv")), "eha", out_dir=new)
    old = tmp_path / "old"
    old.mkdir()
    flight.log.to_parquet(old / "log.parquet", index=False, compression="snappy")  # pandas' default
    (old / "summary.json").write_text((new / "summary.json").read_text())
    a, b = replay(new, "sha").log, replay(old, "sha").log
    pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_log_has_winding_and_oil_where_they_exist(tmp_path):
    """winding_K (EMA/EHA) and oil_K (SHA, EHA) in the log, NaN where the node does not
    exist; temperature_K is the node nearest its limit (EHA: winding 155 C, oil 135 C)."""
    rec = read_recording(write_csv(recording(duration_s=5.0, load_frac=0.6), tmp_path / "r.csv"))
    for arch in ("eha", "ema", "sha"):
        lg = replay(rec, arch).log
        for sid in SURFACE_IDS:
            w, o, t = (lg[f"{sid}.{c}"].to_numpy() for c in ("winding_K", "oil_K", "temperature_K"))
            eng = ~np.isnan(t - w) if arch != "sha" else np.isfinite(o)  # plant engaged
            assert eng.any()
            if arch == "eha":
                pick = np.where(o[eng] - 408.15 > w[eng] - 428.15, o[eng], w[eng])
                np.testing.assert_array_equal(t[eng], pick)
            elif arch == "ema":
                np.testing.assert_array_equal(t[eng], w[eng])
                assert np.all(np.isnan(o))
            else:
                np.testing.assert_array_equal(t[eng], o[eng])
                assert np.all(np.isnan(w))


def test_designs_in_worker_processes_equal_one_process_bit_for_bit(tmp_path):
    """compare(jobs=2) deals the designs to forked workers: summaries, logs, table and figure
    are those of one process (a fresh interpreter: the test runner's threads forbid forking)."""
    src = tmp_path / "rec" / "log.parquet"
    src.parent.mkdir()
    recording(duration_s=5.0, load_frac=0.5).to_parquet(src, index=False)
    code = textwrap.dedent(f"""
        import dataclasses, pickle, sys
        from hingeline.replay import compare, read_recording
        rec = read_recording({str(src)!r})
        out = {{}}
        for jobs in (1, 2):
            t = compare(rec, ["eha", "sha", "ema"], out_dir={str(tmp_path)!r} + f"/j{{jobs}}", write_log=False, jobs=jobs)
            mem = compare(rec, ["eha", "sha", "ema"], write_log=True, jobs=jobs)  # logs back through the pipe
            out[jobs] = (t.attrs["jobs"], mem.attrs["jobs"],
                         [dataclasses.replace(f.summary, wall_time_s=0.0, replay=None) for f in t.attrs["flights"]],
                         [f.log for f in mem.attrs["flights"]])
        sys.stdout.buffer.write(pickle.dumps(out))
    """)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=300)
    assert p.returncode == 0, p.stderr.decode()
    out = pickle.loads(p.stdout)
    assert out[1][:2] == (1, 1) and out[2][:2] == (2, 2)
    assert out[1][2] == out[2][2]
    for a, b in zip(out[1][3], out[2][3], strict=True):
        pd.testing.assert_frame_equal(a, b, check_exact=True)
    for name in ("comparison.csv", "comparison.png", "sha/summary.json"):
        one, two = (tmp_path / j / name for j in ("j1", "j2"))
        if name.endswith(".json"):
            one, two = (json.loads(p.read_text()) for p in (one, two))
            for d in (one, two):
                d.pop("wall_time_s")
                d["replay"] = {k: v for k, v in d["replay"].items() if k not in ("plant_wall_s", "realtime_factor")}
            assert one == two
        else:
            assert one.read_bytes() == two.read_bytes(), name


def test_designs_replay_in_this_process_while_another_thread_runs(tmp_path):
    rec = read_recording(write_csv(recording(1.0), tmp_path / "r.csv"))
    stop = threading.Event()
    t = threading.Thread(target=stop.wait)
    t.start()
    try:
        assert compare(rec, ["eha", "ema"], write_log=False, jobs=2).attrs["jobs"] == 1
    finally:
        stop.set()
        t.join()


def test_streamed_log_checked_for_finite_values_and_where_the_plant_engaged(tmp_path, monkeypatch):
    """A Parquet log is checked chunk by chunk (the error names the row of the whole log) and
    its engagement row found from the loss columns of an old log without plant_engaged."""
    import hingeline.recording as R

    monkeypatch.setattr(R, "CHUNK_ROWS", 64)
    df = recording(duration_s=3.0)
    for sid in SURFACE_IDS:
        df[f"{sid}.power_loss_W"] = np.where(df.index >= 150, 1.0, 0.0)
    src = tmp_path / "ok" / "log.parquet"
    src.parent.mkdir()
    df.to_parquet(src, index=False)
    assert read_recording(src).engage_row == 150
    bad = df.copy()
    bad.loc[200, "rudder.cmd_rad"] = np.nan
    src = tmp_path / "bad" / "log.parquet"
    src.parent.mkdir()
    bad.to_parquet(src, index=False)
    with pytest.raises(HingelineError, match=r"'rudder.cmd_rad' has a missing or non-finite value at row 200$"):
        read_recording(src)


def test_designs_dealt_to_workers_by_plant_cost():
    """Costliest first, each to the least loaded worker (ties: fewer designs)."""
    from hingeline.replay import _groups

    assert _groups([0.6, 0.6, 1.2, 0.6], 2) == [[2, 3], [0, 1]]
    assert _groups([0.6, 0.5, 1.3, 0.6], 2) == [[2], [0, 1, 3]]
    assert _groups([1.0, 0.9, 0.8, 0.7], 2) == [[0, 3], [1, 2]]
    assert _groups([0.0, 0.0, 0.0], 2) == [[0, 2], [1]]
    assert _groups([1.0], 2) == [[0]]
