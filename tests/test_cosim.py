"""Co-simulation coupling: units at the JSBSim boundary, the linkage and supply columns, the
log rate, the envelope point (short real JSBSim flights; whole scenarios in tests/evals/)."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pandas as pd
import pytest

from hingeline import cosim
from hingeline.cosim import fly, log_columns
from hingeline.errors import HingelineError
from hingeline.records import STATE, STATE_COLUMNS, Envelope
from hingeline.surfaces import SURFACE_IDS, surfaces
from hingeline.units import RANKINE_TO_K

FAC = [f for _, _, f in STATE_COLUMNS]
R_AIR = 287.05287  # J/(kg K), ISA
G0 = 9.80665
R_EARTH_M = 6356766.0  # ISA geopotential radius


@pytest.fixture(scope="module")
def high():
    """The doublet at 6 km, Mach 0.7 with the EMA in the loop."""
    return fly("doublet", "ema", alt_m=6000.0, mach=0.7).log


@pytest.fixture(scope="module")
def sha():
    return fly("doublet", "sha").log


def test_log_has_the_schema(high, sha):
    assert list(high.columns) == log_columns() == list(sha.columns)
    assert np.all(np.diff(high["time_s"]) > 0)


def test_state_is_si_against_the_standard_atmosphere(high):
    """T, Mach and dynamic pressure converted from JSBSim's imperial units agree with the ISA
    troposphere at the logged (geometric) altitude: T = 288.15 - 0.0065 H(h),
    p = 101325 (T/288.15)^(g0/(L R)), a = sqrt(1.4 R T), q = rho V^2 / 2."""
    h = high["alt_m"].to_numpy()
    geopotential = R_EARTH_M * h / (R_EARTH_M + h)
    t = high["T_atm_K"].to_numpy()
    np.testing.assert_allclose(t, 288.15 - 0.0065 * geopotential, atol=2e-3)
    p = 101325.0 * (t / 288.15) ** (G0 / (0.0065 * R_AIR))
    v = high["tas_m_s"].to_numpy()
    np.testing.assert_allclose(high["qbar_Pa"], 0.5 * p / (R_AIR * t) * v**2, rtol=1e-4)
    np.testing.assert_allclose(high["mach"] * np.sqrt(1.4 * R_AIR * t), v, rtol=1e-4)


def test_envelope_point_sets_the_initial_condition(high):
    assert high["alt_m"].iloc[0] == pytest.approx(6000.0, abs=1.0)
    assert high["mach"].iloc[0] == pytest.approx(0.7, abs=1e-3)
    # the bay starts soaked at the recovery temperature T (1 + 0.2 r M^2), r = Pr^(1/3)
    r = 0.71 ** (1.0 / 3.0)
    t_rec = high["T_atm_K"].iloc[0] * (1 + 0.2 * r * high["mach"].iloc[0] ** 2)
    assert high["T_bay_K"].iloc[0] == pytest.approx(t_rec, abs=1e-3)


def test_linkage_maps_hinge_moment_to_actuator_load(sha):
    """Crank linkage, written out: F = -H/(r cos δ) per surface and frame with δ the position
    JSBSim computed H for (the previous frame's; crank neutral 0); output power is F v (frame
    average, load held)."""
    for s in surfaces():
        assert s.crank_neutral_rad == 0.0
        f = sha[f"{s.id}.force_N"].to_numpy()
        h = sha[f"{s.id}.hinge_moment_Nm"].to_numpy()
        pos = sha[f"{s.id}.pos_rad"].to_numpy()
        np.testing.assert_allclose(f[1:], -h[1:] / (s.arm_m * np.cos(pos[:-1])), rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(sha[f"{s.id}.power_out_W"], f * sha[f"{s.id}.speed_m_s"],
                                   rtol=1e-9, atol=1e-6)
    # the positions stay inside the deflection limits (end stops)
    for s in surfaces():
        pos = sha[f"{s.id}.pos_rad"]
        assert pos.min() >= s.defl_min_rad - 1e-12 and pos.max() <= s.defl_max_rad + 1e-12


def test_supply_columns_are_the_sums_through_the_supply_efficiencies(sha, high):
    """Hydraulic: P_shaft = (p_s − p_t) Q / (eta_p eta_gb) with Q the sum of the SHA flows
    (one gearbox model, 0.97); electric: P_shaft = P_dc / 0.90 (generator, rectifier and
    gearbox), I_bus = P_dc / 270 V."""
    from hingeline.fluids import viscosity_m2_s

    q = sum(sha[f"{s}.flow_m3_s"] for s in SURFACE_IDS)
    np.testing.assert_allclose(sha["supply.flow_m3_s"], q, rtol=1e-12)
    np.testing.assert_allclose(sha["supply.shaft_power_W"], (280e5 - 6.5e5) * q / (0.8 * 0.97), rtol=1e-12)
    assert np.all(sha["supply.electric_power_W"] == 0.0)
    # trimmed, valves centred: the leakage alone, 1 L/min per SHA at 40 °C oil, laminar in
    # the viscosity of the oil the plant starts at (the bay temperature)
    nu = viscosity_m2_s("MIL-PRF-83282", 313.15) / viscosity_m2_s("MIL-PRF-83282", sha["T_bay_K"].iloc[0])
    assert q.iloc[0] == pytest.approx(7 * 1e-3 / 60 * nu, rel=1e-3)
    p_dc = sum(high[f"{s}.dc_power_W"] for s in SURFACE_IDS)
    np.testing.assert_allclose(high["supply.electric_power_W"], p_dc, rtol=1e-12)
    np.testing.assert_allclose(high["supply.shaft_power_W"], p_dc / 0.90, rtol=1e-12)
    np.testing.assert_allclose(high["supply.bus_current_A"], p_dc / 270.0, rtol=1e-12)
    assert np.all(high["supply.flow_m3_s"] == 0.0)


def test_log_rate_samples_the_same_flight(sha):
    """Logging at 10 Hz keeps every 10th frame of the 100 Hz flight, bit for bit."""
    slow = fly("doublet", "sha", log_rate_hz=10.0).log
    assert len(slow) == math.ceil(len(sha) / 10)
    fast = sha.set_index(np.round(sha["time_s"], 6)).loc[np.round(slow["time_s"], 6)]
    np.testing.assert_array_equal(fast.to_numpy(), slow.to_numpy())


def test_bad_architecture_and_failure_mode_are_one_line():
    with pytest.raises(HingelineError, match="hydrostatic") as e:
        fly("doublet", "hydrostatic")
    assert "\n" not in str(e.value)
    with pytest.raises(HingelineError, match="on_failure"):
        fly("doublet", "sha", on_failure="ignore")


# The frame loop's helpers, without flying.


def _state(**si) -> list[float]:
    """A state vector in JSBSim units from SI values by name (the rest level flight)."""
    sv = [0.0] * len(STATE_COLUMNS)
    sv[STATE["alt_agl_m"]] = 1000.0 / FAC[STATE["alt_agl_m"]]
    for k, v in si.items():
        sv[STATE[k]] = v / FAC[STATE[k]]
    return sv


def test_departure_needs_the_hold_time_beyond_a_threshold():
    env = cosim._Envelope()
    sv = _state(alpha_rad=cosim.DEPARTURE_ALPHA_RAD + 0.01)
    began = cosim._check_state(sv, FAC, env, 10.0, None)
    assert began == 10.0
    # still out, but not for longer than the hold: no failure, the start is kept
    assert cosim._check_state(sv, FAC, env, 10.0 + cosim.DEPARTURE_HOLD_S, began) == 10.0
    with pytest.raises(cosim._Failure) as e:
        cosim._check_state(sv, FAC, env, 10.0 + cosim.DEPARTURE_HOLD_S + 0.1, began)
    assert e.value.status == "diverged" and "departed" in e.value.message
    # back inside the envelope: the clock resets
    assert cosim._check_state(_state(alpha_rad=0.1), FAC, env, 13.0, began) is None
    for k, lim in (("p_rad_s", cosim.DEPARTURE_P_RAD_S), ("q_rad_s", cosim.DEPARTURE_Q_RAD_S)):
        assert cosim._check_state(_state(**{k: -1.01 * lim}), FAC, env, 1.0, None) == 1.0


def test_ground_contact_and_non_finite_state_fail():
    env = cosim._Envelope()
    with pytest.raises(cosim._Failure) as e:
        cosim._check_state(_state(alt_agl_m=cosim.GROUND_AGL_M - 0.1), FAC, env, 5.0, None)
    assert e.value.status == "crashed"
    assert cosim._check_state(_state(alt_agl_m=cosim.GROUND_AGL_M + 0.1), FAC, env, 5.0, None) is None
    with pytest.raises(cosim._Failure, match="NaN"):
        cosim._check_state(_state(mach=math.nan), FAC, env, 5.0, None)


def test_envelope_is_the_range_seen_in_si():
    env = cosim._Envelope()
    assert env.record() == Envelope(qbar_max_Pa=0.0)  # nothing seen yet
    for alt, mach, qbar, nz in ((1000.0, 0.5, 2e4, 1.0), (3000.0, 0.9, 5e4, 6.0), (2000.0, 0.7, 3e4, -1.0)):
        cosim._check_state(_state(alt_m=alt, mach=mach, qbar_Pa=qbar, nz_g=nz), FAC, env, 1.0, None)
    r = env.record()
    assert r.alt_min_m == pytest.approx(1000.0) and r.alt_max_m == pytest.approx(3000.0)
    assert (r.mach_min, r.mach_max, r.nz_min_g, r.nz_max_g) == (0.5, 0.9, -1.0, 6.0)
    assert r.qbar_max_Pa == pytest.approx(5e4)


def test_kernel_constants_and_state_by_name():
    from hingeline.config import architecture

    a = architecture("sha")
    arm = np.arange(1.0, 8.0)
    neutral = np.linspace(-0.1, 0.1, 7)
    c = cosim._constants(a, arm, neutral)
    # the pumps' pressure rise (p_s - p_t) and their efficiency at the reservoir oil temperature
    assert c[cosim._C_HYD] == a.hydraulic.supply_pressure_Pa - a.hydraulic.tank_pressure_Pa
    assert c[cosim._C_HYD + 1] == a.hydraulic.pump_efficiency_at_oil
    assert c[cosim._C_ELE] == a.electric.bus_voltage_V
    assert list(c[cosim._C_FAC:cosim._C_ARM]) == FAC
    assert list(c[cosim._C_ARM:cosim._C_NEU]) == list(arm) and list(c[cosim._C_NEU:]) == list(neutral)
    cols = log_columns()
    # the kernels' log row: time, state, bay temperature, then surface and supply fields
    assert cols[1 + STATE["alt_agl_m"]] == "alt_agl_m" and cols[1 + len(STATE)] == "T_bay_K"
    # 20 surface fields (the last 5 per channel of dual-channel drives), 11 supply, 6 supply-source
    assert len(cols) == 2 + len(STATE) + 20 * len(SURFACE_IDS) + 11 + 6


def test_frame_kernel_caches_follow_the_files_compiled_into_them(tmp_path):
    """numba would reuse cosim's cached frame kernels after the plant kernel changed; cosim
    keeps a stamp of the files compiled into them and drops the cache when it differs
    (run in a scratch numba cache so the work tree's compiled kernels stay)."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    code = "import hingeline.cosim as c; print(c._compiled_in_stamp())"

    def imported() -> str:
        return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                              check=True).stdout.strip()

    stamp = imported()
    (marker,) = tmp_path.rglob(cosim._CACHE_MARKER)
    assert marker.read_text() == stamp == cosim._compiled_in_stamp()
    marker.write_text("an older kernel.py")
    assert imported() == stamp and marker.read_text() == stamp


def test_the_compiled_check_is_the_python_one():
    """The batch loop's compiled check and bay update (:func:`cosim._batch_check`) against
    :func:`cosim._check_state` and :class:`BayTemperature`: the same pass/fail, departure
    clock, envelope and bay temperature, over a departure, a recovery, ground contact, NaN."""
    from hingeline.thermal import BayTemperature

    cst = np.zeros(cosim._C_NEU + cosim.N_SURF)
    cst[cosim._C_FAC:cosim._C_FAC + len(FAC)] = FAC
    a = cosim.DEPARTURE_ALPHA_RAD
    seq = [(0.1, _state(alt_m=1000.0, mach=0.5, qbar_Pa=2e4, nz_g=1.0, T_atm_K=280.0)),
           (0.2, _state(alt_m=3000.0, mach=0.9, qbar_Pa=5e4, nz_g=-0.0, alpha_rad=a + 0.1, T_atm_K=250.0)),
           (1.0, _state(alt_m=2000.0, mach=0.7, qbar_Pa=3e4, nz_g=6.0, alpha_rad=a + 0.1, T_atm_K=260.0)),
           (1.5, _state(alt_m=2500.0, mach=0.8, qbar_Pa=3e4, nz_g=0.0, T_atm_K=255.0)),
           (1.7, _state(alt_m=2500.0, mach=1.2, p_rad_s=-8.0, T_atm_K=230.0)),
           (3.8, _state(alt_m=2400.0, mach=1.1, p_rad_s=-8.0, T_atm_K=230.0)),   # departed > hold
           (4.0, _state(alt_agl_m=cosim.GROUND_AGL_M - 0.1)),                  # on the ground
           (4.1, _state(mach=math.nan))]
    env, bay, dep, bay_t = cosim._Envelope(), BayTemperature(300.0), None, 0.0
    wrk = np.zeros(cosim._N_WRK)
    fst = np.zeros(cosim._N_FST)
    fst[cosim._F_BAY], fst[cosim._F_TAU], fst[cosim._F_REC] = 300.0, bay.tau_s, bay.recovery_factor
    fst[cosim._F_DEP] = math.nan
    env.to_array(fst[cosim._F_ENV:])
    outcomes = []
    for t, sv in seq:
        wrk[cosim._W_ST:cosim._W_ST + len(sv)] = sv
        fst[cosim._F_T] = t
        before = fst.copy()
        ok = cosim._batch_check(cst, wrk, fst)
        try:
            dep = cosim._check_state(sv, FAC, env, t, dep)
            bay.step(t - bay_t, sv[STATE["T_atm_K"]] * RANKINE_TO_K, sv[STATE["mach"]])
            bay_t = t
        except cosim._Failure as e:
            outcomes.append(e.status)
            assert not ok
            np.testing.assert_array_equal(fst, before)  # a failed check changes nothing
            continue
        outcomes.append("ok")
        assert ok
        assert (None if math.isnan(fst[cosim._F_DEP]) else fst[cosim._F_DEP]) == dep
        assert fst[cosim._F_BAY] == bay.T_K and fst[cosim._F_BAY_T] == bay_t
        got = cosim._Envelope()
        got.from_array(fst[cosim._F_ENV:])
        assert got.record() == env.record()
        assert [math.copysign(1, v) for v in got.lo.values()] == [math.copysign(1, v) for v in env.lo.values()]
    assert outcomes == ["ok"] * 5 + ["diverged", "crashed", "diverged"]


def test_ctrl_c_while_the_log_is_closed_keeps_the_log_and_the_summary(tmp_path, monkeypatch):
    """A Ctrl-C that arrives as the flown flight's log is being finished waits until the log
    and its summary are on disk, then stops the caller."""
    import os
    import signal

    from hingeline.logs import ChunkedLogWriter

    close = ChunkedLogWriter.close

    def interrupted_close(self, **kw):
        os.kill(os.getpid(), signal.SIGINT)  # Python acts on it at its next instruction
        return close(self, **kw)

    monkeypatch.setattr(ChunkedLogWriter, "close", interrupted_close)
    # Ctrl-C as in a terminal: a suite started in the background (`cmd &` in a shell without job
    # control) inherits SIGINT ignored, and fly() rightly leaves an ignored SIGINT ignored
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with warnings.catch_warnings(), pytest.raises(KeyboardInterrupt):
            warnings.simplefilter("ignore")
            fly("doublet", "eha", out_dir=tmp_path, progress=False)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, old)
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == "ok"
    assert len(pd.read_parquet(tmp_path / "log.parquet")) == 1200
    assert not list(tmp_path.glob(".log.parquet.tmp*")) and not (tmp_path / "log.parts").exists()
