"""Lockstep co-simulation: JSBSim flies, the Python actuator plant moves the surfaces.

Each JSBSim frame (``dt`` from the script):

1. ``fdm.run()`` — the control law writes ``fcs/<id>-cmd-rad``; the aerodynamics, using the
   surface positions ``fcs/<id>-pos-rad`` that Python wrote, publish ``aero/hinge/<id>-Nm``.
2. Python reads the 7 commands and hinge moments through property nodes resolved once,
   converts them to actuator commands and loads through the crank linkage
   (:mod:`hingeline.linkage`), ``x_cmd = x(δ_cmd)`` and ``F = −H / (r cos(δ − δ_n))`` at the
   surface position ``δ`` the hinge moment was computed for,
3. steps the actuator plant over ``dt`` (sub-stepped inside the compiled plant), the supply
   chain and the bay temperature, and
4. writes the surface positions ``δ = δ(x)`` back, so the next frame flies with the real
   actuator lag, rate saturation and stall.

JSBSim's imperial units are converted once, here, at the property boundary. The surfaces
fly on JSBSim's built-in ideal actuators until the plant engages (after the script's
trim at ``t = 0``, or when ``hingeline/plant-engage`` becomes 1 if the script defines it);
the plant starts from the surface positions at that instant.
"""

from __future__ import annotations

import math
import signal
import struct
import threading
import time as _time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from . import plausibility
from .actuators.kernel import (
    NO,
    O_CP1,
    O_CP2,
    O_DC,
    O_F,
    O_FF,
    O_KIN,
    O_P1,
    O_P2,
    O_PIN,
    O_PLOSS,
    O_POUT,
    O_PP1,
    O_PP2,
    O_Q,
    O_Q1,
    O_Q2,
    O_T,
    O_TO,
    O_TW,
    O_TW1,
    O_TW2,
    O_V,
    O_X,
    empty_context,
    step1,
)
from .config import architecture, coefficients_of, failures_of
from .errors import FlightError, HingelineError
from .failures import Schedule, check_failures
from .fdm import late_throw_reason, load_fdm, quiet_stdout, script_end_time
from .linkage import deflection_rad_jit, rod_load_N_jit, rod_position_m, rod_position_m_jit
from .logs import ChunkedLogWriter
from .paths import script_aircraft
from .props import exec_runner, get_double, gil_free_logging, node_table, run_exec, set_double
from .records import (
    SOURCE_FIELDS,
    SOURCE_MAIN,
    STATE,
    STATE_COLUMNS,
    SUPPLY_FIELDS,
    SURFACE_FIELDS,
    SURFACE_STATS,
    Envelope,
    Flight,
    Summary,
    log_columns,
)
from .sources import MANOEUVRE_WINDOW_S, SIZING_SCRIPT, EmergencySystems, FlightEnded, SupplySources
from .surfaces import SURFACE_IDS, surfaces
from .technologies import FMU
from .thermal import bay_step_K
from .units import FT_TO_M, RANKINE_TO_K

__all__ = ["STATE_COLUMNS", "SUPPLY_FIELDS", "SURFACE_FIELDS", "Flight", "fly", "load_fdm",
           "log_columns", "script_end_time"]

N_SURF = len(SURFACE_IDS)
N_STATE = len(STATE_COLUMNS)

# Departure: far outside the flyable envelope (|α|, |p|, |q| beyond these) for longer than
# DEPARTURE_HOLD_S; a manoeuvre of the built-in aircraft stays well inside them.
DEPARTURE_ALPHA_RAD = 1.2
DEPARTURE_P_RAD_S = 7.0
DEPARTURE_Q_RAD_S = 3.0
DEPARTURE_HOLD_S = 2.0
#: Height above ground below which the aircraft has hit it (JSBSim's gear keeps it >= 0).
GROUND_AGL_M = -0.5
#: Frames between state checks (finite values, envelope, departure, ground, bay update).
CHECK_EVERY_FRAMES = 10
#: Simulated time between progress-bar updates.
PROGRESS_EVERY_S = 5.0

# Accumulator layout (energies in J and peaks), kept in one float array for the kernel.
_A_SHAFT, _A_SUPLOSS, _A_SHAFT_PEAK, _A_FLOW_PEAK, _A_CURR_PEAK = range(5)
_A_FLOW1_PEAK, _A_FLOW2_PEAK = 5, 6  # flow drawn from hydraulic system 1, 2
_A_SURF = 7  # then per surface:
_S_EIN, _S_EOUT, _S_ELOSS, _S_FPK, _S_HPK, _S_VPK, _S_PINPK, _S_TMAX = range(8)
_N_PER_SURF = 8
# The per-surface accumulators in the order of records.SURFACE_STATS.
_STATS_ORDER = {"force_peak_N": _S_FPK, "hinge_moment_peak_Nm": _S_HPK, "speed_peak_m_s": _S_VPK,
                "power_in_peak_W": _S_PINPK, "energy_in_J": _S_EIN, "energy_out_J": _S_EOUT,
                "energy_loss_J": _S_ELOSS, "temperature_max_K": _S_TMAX}
_N_ACC = _A_SURF + _N_PER_SURF * N_SURF


_N_SRC = len(SOURCE_FIELDS)
_SRC_MAIN = SOURCE_MAIN  # a tuple: numba freezes it as a constant

# Constant inputs of the frame kernels, one array: supply parameters, state-column unit
# factors, crank radii and crank neutrals. (Each array argument costs ~0.1 µs to pass.)
_C_HYD, _C_ELE, _C_FAC = 0, 3, 6
_C_ARM = _C_FAC + N_STATE
_C_NEU = _C_ARM + N_SURF
# Working array: JSBSim inputs, state, actuator inputs, positions, accumulators.
_W_INP = 0
_W_ST = 2 * N_SURF
_W_X = _W_ST + N_STATE
_W_L = _W_X + N_SURF
_W_TA = _W_L + N_SURF
_W_POS = _W_TA + N_SURF
_W_PREV = _W_POS + N_SURF
_W_ACC = _W_PREV + N_SURF
_N_WRK = _W_ACC + _N_ACC


@njit(cache=True, inline="always")
def _post(dt, t, t_bay, cst, wrk, row, pb):
    """Supply chain, energy/peak accumulation, surface positions and the log row of a frame.

    Hydraulic supply ``P_shaft = (p_s − p_t) Q / (η_p η_gb)``; electric ``P_shaft = P_el / (η_g η_gb)``;
    energies integrated with the frame-average powers the plant returns. ``row`` receives
    ``[time, state (SI), T_bay, 20 surface fields × n, 11 supply fields]``. Returns True when
    a JSBSim input or the shaft power is not finite.
    """
    n = N_SURF
    acc = wrk[_W_ACC:]
    q = 0.0
    q1 = 0.0
    q2 = 0.0
    pel = 0.0
    for i in range(n):
        q += pb[O_Q, i]
        q1 += pb[O_Q1, i]
        q2 += pb[O_Q2, i]
        pel += pb[O_DC, i]
    # Hydraulic power the pumps give: the plant's pump work (p − p_t) q_pump of each system
    # (its lost pump gives nothing, its accumulator the rest), from the first SHA on them; an
    # FMU's SHA (no system pressure) at the rated pressure rise for the flow it draws.
    p_h = 0.0
    pumps = False
    for i in range(n):
        if np.isfinite(pb[O_P1, i]):
            if not pumps:
                p_h += pb[O_PP1, i] + pb[O_PP2, i]
                pumps = True
        else:
            p_h += cst[_C_HYD] * pb[O_Q, i]
    p_pump = p_h / cst[_C_HYD + 1]
    p_sh_h = p_pump / cst[_C_HYD + 2]
    p_gen = pel / cst[_C_ELE + 1]
    p_sh_e = p_gen / cst[_C_ELE + 2]
    shaft = p_sh_h + p_sh_e
    loss = shaft - p_h - pel
    cur = pel / cst[_C_ELE]
    acc[_A_SHAFT] += shaft * dt
    acc[_A_SUPLOSS] += loss * dt
    acc[_A_SHAFT_PEAK] = max(acc[_A_SHAFT_PEAK], shaft)
    acc[_A_FLOW_PEAK] = max(acc[_A_FLOW_PEAK], q)
    acc[_A_FLOW1_PEAK] = max(acc[_A_FLOW1_PEAK], q1)
    acc[_A_FLOW2_PEAK] = max(acc[_A_FLOW2_PEAK], q2)
    acc[_A_CURR_PEAK] = max(acc[_A_CURR_PEAK], cur)
    row[0] = t
    for j in range(N_STATE):
        row[1 + j] = wrk[_W_ST + j] * cst[_C_FAC + j]
    row[1 + N_STATE] = t_bay
    b0 = 2 + N_STATE
    bad = not np.isfinite(shaft)
    p1 = np.nan
    p2 = np.nan
    for i in range(n):
        cmd = wrk[_W_INP + i]
        hm = wrk[_W_INP + n + i]
        if not (np.isfinite(cmd) and np.isfinite(hm)):
            bad = True
        v = pb[O_V, i]
        f = pb[O_F, i]
        pin = pb[O_PIN, i]
        temp = pb[O_T, i]
        pos = deflection_rad_jit(pb[O_X, i], cst[_C_ARM + i], cst[_C_NEU + i])
        wrk[_W_POS + i] = pos
        b = _A_SURF + _N_PER_SURF * i
        acc[b + _S_EIN] += pin * dt
        acc[b + _S_EOUT] += pb[O_POUT, i] * dt
        acc[b + _S_ELOSS] += pb[O_PLOSS, i] * dt
        acc[b + _S_FPK] = max(acc[b + _S_FPK], abs(f))
        acc[b + _S_HPK] = max(acc[b + _S_HPK], abs(hm))
        acc[b + _S_VPK] = max(acc[b + _S_VPK], abs(v))
        acc[b + _S_PINPK] = max(acc[b + _S_PINPK], pin)
        acc[b + _S_TMAX] = max(acc[b + _S_TMAX], temp)
        row[b0 + i] = cmd
        row[b0 + n + i] = pos
        row[b0 + 2 * n + i] = hm
        row[b0 + 3 * n + i] = f
        row[b0 + 4 * n + i] = v
        row[b0 + 5 * n + i] = pin
        row[b0 + 6 * n + i] = pb[O_POUT, i]
        row[b0 + 7 * n + i] = pb[O_PLOSS, i]
        row[b0 + 8 * n + i] = temp
        row[b0 + 9 * n + i] = pb[O_Q, i]
        row[b0 + 10 * n + i] = pb[O_DC, i]
        row[b0 + 11 * n + i] = pb[O_TW, i]
        row[b0 + 12 * n + i] = pb[O_TO, i]
        # flow from each hydraulic system (NaN where the actuator is not hydraulic: no
        # system pressure) and the systems' pressures, from the first SHA on each
        hyd = np.isfinite(pb[O_P1, i])
        row[b0 + 13 * n + i] = pb[O_Q1, i] if hyd else np.nan
        row[b0 + 14 * n + i] = pb[O_Q2, i] if hyd else np.nan
        if hyd and not np.isfinite(p1):
            p1 = pb[O_P1, i]
        if np.isfinite(pb[O_P2, i]) and not np.isfinite(p2):
            p2 = pb[O_P2, i]
        # dual-channel drives (NaN elsewhere): each channel's DC power and winding, the fight
        row[b0 + 15 * n + i] = pb[O_CP1, i]
        row[b0 + 16 * n + i] = pb[O_CP2, i]
        row[b0 + 17 * n + i] = pb[O_TW1, i]
        row[b0 + 18 * n + i] = pb[O_TW2, i]
        row[b0 + 19 * n + i] = pb[O_FF, i]
    k = b0 + 20 * n
    row[k] = shaft
    row[k + 1] = loss
    row[k + 2] = q
    row[k + 3] = cur
    row[k + 4] = p_h
    row[k + 5] = pel
    row[k + 6] = p_pump - p_h
    row[k + 7] = p_gen - pel
    row[k + 8] = (p_sh_h - p_pump) + (p_sh_e - p_gen)
    row[k + 9] = p1
    row[k + 10] = p2
    # the supply-source columns, last in the row: the main supply (a pto failure's
    # source machine overwrites them after the frame, hingeline.sources)
    e = row.shape[0] - _N_SRC
    for j in range(_N_SRC):
        row[e + j] = _SRC_MAIN[j]
    return bad


@njit(cache=True, inline="always")
def _inputs(cst, wrk, t_bay):
    """Actuator inputs of every surface into the working array: ``x_cmd = x(δ_cmd)``,
    ``F = −H / (r cos(δ − δ_n))`` at the surface position ``δ``, ambient temperature the bay's."""
    n = N_SURF
    for i in range(n):
        arm = cst[_C_ARM + i]
        neu = cst[_C_NEU + i]
        wrk[_W_X + i] = rod_position_m_jit(wrk[_W_INP + i], arm, neu)
        wrk[_W_L + i] = rod_load_N_jit(wrk[_W_INP + n + i], wrk[_W_POS + i], arm, neu)
        wrk[_W_TA + i] = t_bay


@njit(cache=True)
def _frame_plant(dt, t, t_bay, cst, wrk, row, ctx, n_sha, nsub, buf):
    """One co-simulation frame in one compiled call: actuator inputs ``x_cmd = x(δ_cmd)``,
    ``F = −H / (r cos(δ − δ_n))`` at the surface position ``δ`` JSBSim computed ``H`` for,
    the plant step (sub-stepped), then :func:`_post`.

    Returns 0, the plant's input error code (> 0), or −1 for a non-finite JSBSim input.
    """
    n = N_SURF
    _inputs(cst, wrk, t_bay)
    rc = step1(ctx, n_sha, dt, nsub, wrk[_W_X:_W_X + n], wrk[_W_L:_W_L + n],
               wrk[_W_TA:_W_TA + n], buf)
    if rc != 0:
        return rc
    if _post(dt, t, t_bay, cst, wrk, row, buf[:, 0, :]):
        return -1
    return 0


@njit(cache=True)
def _mixed_inputs(cst, wrk, t_bay, fmu, xin):
    """:func:`_inputs`, and those of the FMU surfaces ``fmu`` gathered: ``xin[0]`` rod
    position commands, ``xin[1]`` loads."""
    _inputs(cst, wrk, t_bay)
    for j in range(fmu.shape[0]):
        xin[0, j] = wrk[_W_X + fmu[j]]
        xin[1, j] = wrk[_W_L + fmu[j]]


@njit(cache=True)
def _frame_mixed(dt, t, t_bay, cst, wrk, row, ctx, n_sha, nsub, buf, nat, gin, pb, fmu, fmu_pb):
    """:func:`_frame_plant` with some surfaces flown by FMUs: the plant steps the surfaces
    ``nat`` (inputs gathered into ``gin``), the FMU rows ``fmu_pb`` (stepped from Python
    just before, on the inputs :func:`_mixed_inputs` computed) fill the surfaces ``fmu``,
    then :func:`_post` as for any frame."""
    m = nat.shape[0]
    if m > 0:
        for j in range(m):
            gin[0, j] = wrk[_W_X + nat[j]]
            gin[1, j] = wrk[_W_L + nat[j]]
            gin[2, j] = t_bay
        rc = step1(ctx, n_sha, dt, nsub, gin[0], gin[1], gin[2], buf)
        if rc != 0:
            return rc
        for j in range(m):
            pb[:, nat[j]] = buf[:, 0, j]
    for j in range(fmu.shape[0]):
        pb[:, fmu[j]] = fmu_pb[:, j]
    if _post(dt, t, t_bay, cst, wrk, row, pb):
        return -1
    return 0


@njit(cache=True)
def _frame_ideal(dt, t, t_bay, cst, wrk, row, pb):
    """One frame on JSBSim's built-in actuators: kinematic rod speed ``Δx(δ)/dt`` and ``F v``,
    no plant power."""
    n = N_SURF
    pb[:, :] = 0.0
    for i in range(n):
        arm = cst[_C_ARM + i]
        neu = cst[_C_NEU + i]
        pos = wrk[_W_POS + i]
        x = rod_position_m_jit(pos, arm, neu)
        v = (x - rod_position_m_jit(wrk[_W_PREV + i], arm, neu)) / dt
        f = rod_load_N_jit(wrk[_W_INP + n + i], pos, arm, neu)
        pb[O_X, i] = x
        pb[O_V, i] = v
        pb[O_F, i] = f
        pb[O_POUT, i] = f * v
        pb[O_T, i] = t_bay
        pb[O_TW, i] = np.nan  # no winding, no oil: JSBSim's own actuators
        pb[O_TO, i] = np.nan
        pb[O_P1, i] = np.nan  # no hydraulic system
        pb[O_P2, i] = np.nan
        for o in (O_CP1, O_CP2, O_TW1, O_TW2, O_FF):  # no channels either
            pb[o, i] = np.nan
        wrk[_W_PREV + i] = pos
    if _post(dt, t, t_bay, cst, wrk, row, pb):
        return -1
    return 0


@njit(cache=True)
def _read_nodes(fns, nodes, wrk, off):
    """``wrk[off + j] = node_j`` for property-node pointers ``nodes`` (see :mod:`.props`)."""
    get = fns[0]
    for j in range(len(nodes)):
        wrk[off + j] = get_double(get, nodes[j])


@njit(cache=True)
def _frame_plant_io(fns, p_in, p_pos, dt, t, t_bay, cst, wrk, row, ctx, n_sha, nsub, buf):
    """:func:`_frame_plant` with its property I/O compiled too: reads the 7 commands and
    7 hinge moments, writes the 7 surface positions (unless the frame failed)."""
    _read_nodes(fns, p_in, wrk, _W_INP)
    rc = _frame_plant(dt, t, t_bay, cst, wrk, row, ctx, n_sha, nsub, buf)
    if rc == 0:
        put = fns[1]
        for i in range(N_SURF):
            set_double(put, p_pos[i], wrk[_W_POS + i])
    return rc


@njit(cache=True)
def _frame_ideal_io(fns, p_in, p_pos, dt, t, t_bay, cst, wrk, row, pb):
    """:func:`_frame_ideal` reading commands, hinge moments and positions itself."""
    _read_nodes(fns, p_in, wrk, _W_INP)
    _read_nodes(fns, p_pos, wrk, _W_POS)
    return _frame_ideal(dt, t, t_bay, cst, wrk, row, pb)


_ALT, _MACH, _QBAR, _T_ATM, _NZ = (STATE[k] for k in ("alt_m", "mach", "qbar_Pa", "T_atm_K", "nz_g"))
_ALPHA, _P, _Q, _AGL = (STATE[k] for k in ("alpha_rad", "p_rad_s", "q_rad_s", "alt_agl_m"))


# -- many frames in one compiled call --------------------------------------------------
# Batch state shared with Python (int64 ``ctl``): the frame counter, the rows in the log
# writer's buffer, the plant's return code.
_K_FRAMES, _K_ROWS, _K_RC = 0, 1, 2
# Float state (``fst``): the simulated time of the last logged or checked frame, that of the
# last progress-bar update, the bay temperature, the time it was updated, the start of the
# current departure (NaN: none), the bay's lag and recovery factor, then the envelope
# (lowest and highest altitude and Mach, highest dynamic pressure, lowest and highest nz).
_F_T, _F_BAR, _F_BAY, _F_BAY_T, _F_DEP, _F_TAU, _F_REC = range(7)
_F_ENV = 7
_N_FST = _F_ENV + 7
_ENV_HIGH = (False, True, False, True, True, False, True)  # which envelope entries are maxima
# Why a batch returned: the next frame is run and read and needs Python before its plant
# step (a failure due, a check that fails: Python raises with the message, or the batch's
# frame limit); a frame is done and Python must finish it (log chunk full, progress bar due);
# the script ended; the plant failed (rc ≠ 0).
_B_PYTHON, _B_FINISH, _B_END, _B_RC = 0, 1, 2, 3
#: Frames per compiled call at most: Python handles Ctrl-C only between calls (≈ 15 ms).
BATCH_MAX_FRAMES = 1000


@njit(cache=True, inline="always")
def _batch_check(cst, wrk, fst):
    """:func:`_check_state` and the bay update of a checked frame, compiled. Returns False,
    changing nothing, when the check fails (Python then repeats it and raises)."""
    t = fst[_F_T]
    for j in range(N_STATE):
        if not np.isfinite(wrk[_W_ST + j]):
            return False
    st = wrk[_W_ST:_W_ST + N_STATE]
    dep = fst[_F_DEP]
    out = (abs(st[_ALPHA]) > DEPARTURE_ALPHA_RAD or abs(st[_P]) > DEPARTURE_P_RAD_S
           or abs(st[_Q]) > DEPARTURE_Q_RAD_S)
    if out:
        if np.isnan(dep):
            dep = t
        if t - dep > DEPARTURE_HOLD_S:
            return False
    if st[_AGL] * cst[_C_FAC + _AGL] < GROUND_AGL_M:
        return False
    # the envelope as _Envelope.update (min/max keep the old value on ties, as Python's)
    e = fst[_F_ENV:]
    alt = st[_ALT] * cst[_C_FAC + _ALT]
    mach = st[_MACH]
    qbar = st[_QBAR] * cst[_C_FAC + _QBAR]
    nz = st[_NZ]
    vals = (alt, alt, mach, mach, qbar, nz, nz)
    for k in range(7):
        v = vals[k]
        if (v > e[k]) if _ENV_HIGH[k] else (v < e[k]):
            e[k] = v
    fst[_F_DEP] = dep if out else np.nan
    fst[_F_BAY] = bay_step_K(fst[_F_BAY], t - fst[_F_BAY_T], st[_T_ATM] * RANKINE_TO_K, mach,
                             fst[_F_TAU], fst[_F_REC])
    fst[_F_BAY_T] = t
    return True


@njit(cache=True, inline="always")
def _batch_next(runner, fns, p_st, p_time, cst, wrk, ctl, fst, log_every, stop_frame):
    """``FGFDMExec::Run()``, then the frame counter and, on logged or checked frames, the
    time and flight state read (as the Python loop does), and the check. Returns −1 to go on
    with this frame's plant step, else why the batch stops (:data:`_B_END`, :data:`_B_PYTHON`)."""
    if not run_exec(runner[0], runner[1]):
        return _B_END
    frames = ctl[_K_FRAMES] + 1
    ctl[_K_FRAMES] = frames
    check = frames % CHECK_EVERY_FRAMES == 0
    if frames % log_every == 0 or check:
        fst[_F_T] = get_double(fns[0], p_time[0])
        _read_nodes(fns, p_st, wrk, _W_ST)
    if frames >= stop_frame:
        return _B_PYTHON
    if check and not _batch_check(cst, wrk, fst):
        return _B_PYTHON
    return -1


@njit(cache=True, inline="always")
def _batch_row(ctl, log_every, logbuf, scratch):
    """The row this frame's kernel fills: the log writer's next one when it is logged."""
    if ctl[_K_FRAMES] % log_every == 0:
        return logbuf[ctl[_K_ROWS]]
    return scratch


@njit(cache=True, inline="always")
def _batch_done(ctl, fst, log_every, logbuf, bar):
    """Commit a logged row; −1 to go on, :data:`_B_FINISH` when Python must finish the frame
    (the chunk is full: Python flushes it; the progress bar is due)."""
    if ctl[_K_FRAMES] % log_every == 0:
        ctl[_K_ROWS] += 1
        if ctl[_K_ROWS] == logbuf.shape[0]:
            return _B_FINISH
    if bar and fst[_F_T] - fst[_F_BAR] >= PROGRESS_EVERY_S:
        return _B_FINISH
    return -1


@njit(cache=True, inline="always")
def _batch_frames(runner, fns, p_in, p_st, p_pos, p_time, dt, cst, wrk, plant, ctx, n_sha, nsub, buf, pb,
                  logbuf, scratch, ctl, fst, log_every, stop_frame, bar, run_first):
    """Frames in one compiled call: (``FGFDMExec::Run()``, the reads and the check, unless
    ``run_first`` is false: this frame was run, read and checked before) the frame with the
    plant (:func:`_frame_plant_io`; ``plant`` true) or on JSBSim's built-in actuators
    (:func:`_frame_ideal_io`), the log row straight into the writer's buffer ``logbuf``,
    and on, until Python must act. Returns why (``_B_*``)."""
    if run_first:
        why = _batch_next(runner, fns, p_st, p_time, cst, wrk, ctl, fst, log_every, stop_frame)
        if why >= 0:
            return why
    while True:
        row = _batch_row(ctl, log_every, logbuf, scratch)
        if plant:
            rc = _frame_plant_io(fns, p_in, p_pos, dt, fst[_F_T], fst[_F_BAY], cst, wrk, row, ctx, n_sha,
                                 nsub, buf)
        else:
            rc = _frame_ideal_io(fns, p_in, p_pos, dt, fst[_F_T], fst[_F_BAY], cst, wrk, row, pb)
        if rc != 0:
            ctl[_K_RC] = rc
            return _B_RC
        why = _batch_done(ctl, fst, log_every, logbuf, bar)
        if why >= 0:
            return why
        why = _batch_next(runner, fns, p_st, p_time, cst, wrk, ctl, fst, log_every, stop_frame)
        if why >= 0:
            return why


# Two functions, not one body compiled twice: numba's on-disk cache keys a function by its
# name and signature, not by nogil, so the two variants need names of their own.
@njit(cache=True, nogil=True)
def _batch(runner, fns, p_in, p_st, p_pos, p_time, dt, cst, wrk, plant, ctx, n_sha, nsub, buf, pb,
           logbuf, scratch, ctl, fst, log_every, stop_frame, bar, run_first):
    """:func:`_batch_frames` with the GIL released: the log writer's thread (and any other)
    runs meanwhile. Only while JSBSim's logger is safe without the GIL
    (:class:`hingeline.props.GilFreeLogging`)."""
    return _batch_frames(runner, fns, p_in, p_st, p_pos, p_time, dt, cst, wrk, plant, ctx, n_sha, nsub, buf,
                         pb, logbuf, scratch, ctl, fst, log_every, stop_frame, bar, run_first)


@njit(cache=True)
def _batch_gil(runner, fns, p_in, p_st, p_pos, p_time, dt, cst, wrk, plant, ctx, n_sha, nsub, buf, pb,
               logbuf, scratch, ctl, fst, log_every, stop_frame, bar, run_first):
    """:func:`_batch_frames` holding the GIL (a logger :func:`hingeline.props.gil_free_logging`
    cannot make safe)."""
    return _batch_frames(runner, fns, p_in, p_st, p_pos, p_time, dt, cst, wrk, plant, ctx, n_sha, nsub, buf,
                         pb, logbuf, scratch, ctl, fst, log_every, stop_frame, bar, run_first)


class _Failure(Exception):
    def __init__(self, status, message):
        super().__init__(message)
        self.status = status
        self.message = message


class _Properties:
    """The JSBSim property nodes a flight reads and writes, resolved once."""

    def __init__(self, fdm, path: Path, root=None):
        pm = fdm.get_property_manager()
        self.path = path

        def node(name):
            n = pm.get_node(name, False)
            if n is None:
                ac = script_aircraft(path) or "AIRCRAFT"
                opt = f" --root {root}" if root is not None else ""
                raise HingelineError(f"aircraft {ac!r}: property {name} missing, needed by Hingeline "
                                     f"(list all: hingeline check-aircraft{opt} {ac}; docs/aircraft.md)")
            return n

        cmd = [node(f"fcs/{s}-cmd-rad") for s in SURFACE_IDS]
        hm = [node(f"aero/hinge/{s}-Nm") for s in SURFACE_IDS]
        pos = [node(f"fcs/{s}-pos-rad") for s in SURFACE_IDS]
        self.state = [node(p) for _, p, _ in STATE_COLUMNS]
        self.external = node("hingeline/external-actuators")
        self.engage = pm.get_node("hingeline/plant-engage", False)
        # Per-frame property I/O through bound getters/setters (the cheapest path the
        # binding offers), packed straight into the kernels' working array.
        self.inputs = [n.get_double_value for n in cmd + hm]
        self.states = [n.get_double_value for n in self.state]
        self.positions = [n.get_double_value for n in pos]
        self.set_positions = [n.set_double_value for n in pos]
        clock = node("simulation/sim-time-sec")
        self.time = clock.get_double_value
        # The same nodes for the compiled kernels (None where that is not verified: then
        # the bound calls above do the I/O).
        self.table = node_table({"inputs": cmd + hm, "state": self.state, "positions": pos,
                                 "time": [clock]}, writable="positions")

    def state_si(self, name: str) -> float:
        """One flight-state column now, in SI."""
        i = STATE[name]
        return self.state[i].get_double_value() * STATE_COLUMNS[i][2]


def _constants(arch, arm: np.ndarray, neutral: np.ndarray) -> np.ndarray:
    """The kernels' constant array: supply parameters, state unit factors, crank radii and
    crank neutrals."""
    return np.concatenate([
        [arch.hydraulic.pressure_drop_Pa, arch.hydraulic.pump_efficiency_at_oil,
         arch.hydraulic.gearbox_efficiency],
        [arch.electric.bus_voltage_V, arch.electric.generator_efficiency,
         arch.electric.gearbox_efficiency],
        [f for _, _, f in STATE_COLUMNS], arm, neutral])


class _Envelope:
    """Running range of the flight state (updated at the checks)."""

    def __init__(self):
        self.lo = {"alt_m": math.inf, "mach": math.inf, "nz_g": math.inf}
        self.hi = {"alt_m": -math.inf, "mach": -math.inf, "nz_g": -math.inf, "qbar_Pa": 0.0}

    def update(self, alt_m, mach, qbar_Pa, nz_g):
        lo, hi = self.lo, self.hi
        lo["alt_m"] = min(lo["alt_m"], alt_m)
        hi["alt_m"] = max(hi["alt_m"], alt_m)
        lo["mach"] = min(lo["mach"], mach)
        hi["mach"] = max(hi["mach"], mach)
        hi["qbar_Pa"] = max(hi["qbar_Pa"], qbar_Pa)
        lo["nz_g"] = min(lo["nz_g"], nz_g)
        hi["nz_g"] = max(hi["nz_g"], nz_g)

    def to_array(self, a) -> None:
        """Into ``a``: the layout the compiled check keeps (``_F_ENV`` on)."""
        lo, hi = self.lo, self.hi
        a[:] = (lo["alt_m"], hi["alt_m"], lo["mach"], hi["mach"], hi["qbar_Pa"], lo["nz_g"], hi["nz_g"])

    def from_array(self, a) -> None:
        lo, hi = self.lo, self.hi
        lo["alt_m"], hi["alt_m"], lo["mach"], hi["mach"], hi["qbar_Pa"], lo["nz_g"], hi["nz_g"] = a.tolist()

    def record(self) -> Envelope:
        def fin(v):
            return float(v) if math.isfinite(v) else None

        lo, hi = self.lo, self.hi
        return Envelope(fin(lo["alt_m"]), fin(hi["alt_m"]), fin(lo["mach"]), fin(hi["mach"]),
                        fin(hi["qbar_Pa"]), fin(lo["nz_g"]), fin(hi["nz_g"]))




def _check_state(sv, fac, env: _Envelope, t: float, departed_s):
    """The every-few-frames checks: finite state, envelope, departure and ground.

    Returns the time the current departure began (``None`` when inside the envelope).
    """
    if not math.isfinite(math.fsum(sv)):
        raise _Failure("diverged", "the simulation produced NaN or infinite values (diverged)")
    env.update(sv[_ALT] * fac[_ALT], sv[_MACH], sv[_QBAR] * fac[_QBAR], sv[_NZ])
    alpha, p, q = sv[_ALPHA], sv[_P], sv[_Q]
    if abs(alpha) > DEPARTURE_ALPHA_RAD or abs(p) > DEPARTURE_P_RAD_S or abs(q) > DEPARTURE_Q_RAD_S:
        departed_s = t if departed_s is None else departed_s
        if t - departed_s > DEPARTURE_HOLD_S:
            raise _Failure("diverged", f"aircraft departed controlled flight at t = {t:.2f} s "
                           f"(alpha {math.degrees(alpha):.0f} deg, p {math.degrees(p):.0f} deg/s)")
    else:
        departed_s = None
    if sv[_AGL] * fac[_AGL] < GROUND_AGL_M:
        raise _Failure("crashed", f"aircraft hit the ground at t = {t:.2f} s "
                       f"(h = {sv[_ALT] * FT_TO_M:.0f} m, Mach {sv[_MACH]:.2f})")
    return departed_s


def _progress_bar(enabled: bool, path: Path, arch_name: str, t_end: float):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=t_end if math.isfinite(t_end) else None, unit="s sim", desc=f"{path.stem} [{arch_name}]",
                bar_format="{l_bar}{bar}| {n:.0f}/{total_fmt} s sim [{elapsed}<{remaining}, {rate_fmt}]")


@dataclass
class _Run:
    """What the frame loop leaves behind."""

    status: str = "ok"
    message: str = ""
    frames: int = 0
    end_time_s: float = 0.0
    engaged_s: float | None = None
    kinetic_end_J: float = 0.0
    stored_start_J: float = 0.0  # hydraulic energy in the accumulators and lines
    stored_end_J: float = 0.0


def _fly_frames(fdm, io: _Properties, plant, arm, dt, log_every, writer, bay, cst, wrk,
                env: _Envelope, bar, t_end: float, fmus=None, keep=None, sched=None) -> _Run:
    """Run the script frame by frame with the plant in the loop (the hot loop: named
    offsets, one compiled call per frame doing the property I/O, the plant and the log row;
    the bound property calls where compiled access is not verified). ``fmus``: the FMU
    surfaces, stepped from Python beside the plant (bound property calls); ``keep``: the
    columns of a full log row the writer takes (``None``: all); ``sched``: the failures
    (:class:`hingeline.failures.Schedule`; checked by an integer comparison per frame)."""
    import jsbsim

    run_ = _Run()
    acc_pos = wrk[_W_POS:_W_POS + N_SURF]
    in_get, st_get, pos_get, pos_set, t_get = io.inputs, io.states, io.positions, io.set_positions, io.time
    pack = struct.pack_into
    in_fmt, st_fmt, pos_fmt = f"{2 * N_SURF}d", f"{N_STATE}d", f"{N_SURF}d"
    pos_off, st_off = 8 * _W_POS, 8 * _W_ST
    pack(pos_fmt, wrk, pos_off, *[g() for g in pos_get])
    wrk[_W_PREV:_W_PREV + N_SURF] = acc_pos
    st_view = wrk[_W_ST:_W_ST + N_STATE]
    tab = io.table if fmus is None else None  # FMU surfaces need the inputs in Python
    if tab is not None:  # compiled property I/O (see hingeline.props)
        fns, p_in, p_st, p_pos = tab.fns, tab.groups["inputs"], tab.groups["state"], tab.groups["positions"]
    fac = [f for _, _, f in STATE_COLUMNS]  # Python floats: the checks stay off numpy scalars
    scratch = np.zeros(len(log_columns()))
    pb_ideal = np.zeros((NO, N_SURF))
    bay_K = float(bay.T_K)          # bay temperature, updated at the checks
    bay_updated_s = t_get()         # simulated time of its last update
    engaged = False
    buf = None
    frames = 0
    departed_s = None
    last_bar_t = 0.0
    t = t_get()
    run = fdm.run
    fail_frame = sched.next_frame if sched is not None else 1 << 62
    live = False
    try:
        try:
            with quiet_stdout():  # the first frame runs the script's trim, which prints
                running = run()
        except jsbsim.TrimFailureError:
            raise _Failure("trim-failed", f"JSBSim could not trim at the initial conditions "
                           f"(h = {io.state_si('alt_m'):.0f} m, Mach {io.state_si('mach'):.2f})") from None
        # Many frames per compiled call (JSBSim's Run() called from it, hingeline.props)
        # where verified and where Run() cannot throw after this first frame
        # (fdm.late_throw_reason); else one compiled call per frame, fdm.run() between.
        runner = None
        if tab is not None and keep is None and late_throw_reason(io.path, fdm.get_property_manager()) is None:
            runner = exec_runner(fdm)
        if runner is not None:
            # JSBSim's messages while a batch runs: through a logger safe without the GIL
            # (the batch then releases it), else the batch holds it
            logging = gil_free_logging()
            batch = _batch if logging is not None else _batch_gil
            p_time = tab.groups["time"]
            rptr = np.array([runner.fn, runner.exe], dtype=np.intp)
            ctl = np.zeros(3, dtype=np.int64)
            fst = np.zeros(_N_FST)
            fst[_F_TAU], fst[_F_REC] = bay.tau_s, bay.recovery_factor
            no_plant = (empty_context(0), 0, 1, np.zeros((NO, 1, 0)))  # plant arguments, unused
        ready = False  # a batch ran this frame and read its time and state
        while running:
            if ready:
                ready = False
                logged = frames % log_every == 0
                check = frames % CHECK_EVERY_FRAMES == 0
                if check:
                    sv = st_view.tolist()
            else:
                frames += 1
                logged = frames % log_every == 0
                check = frames % CHECK_EVERY_FRAMES == 0
                if logged or check:
                    t = t_get()  # only the log rows and the checks need the time
                    if tab is not None:
                        _read_nodes(fns, p_st, wrk, _W_ST)
                        if check:
                            sv = st_view.tolist()
                    else:
                        sv = [g() for g in st_get]
                        pack(st_fmt, wrk, st_off, *sv)
            if check:
                departed_s = _check_state(sv, fac, env, t, departed_s)
                # Exact for the input held since the last update (600 s lag, 0.1 s holds).
                bay_K = bay.step(t - bay_updated_s, sv[_T_ATM] * RANKINE_TO_K, sv[_MACH])
                bay_updated_s = t
            if (plant is not None or fmus is not None) and not engaged:
                if io.engage is None or io.engage.get_double_value() >= 1.0:
                    neutral = cst[_C_NEU:_C_NEU + N_SURF]
                    x0 = rod_position_m(np.array([g() for g in pos_get]), arm, neutral)
                    run_.engaged_s = t_get()
                    if fmus is None:
                        plant.reset(x_m=x0, temp_K=np.full(N_SURF, bay_K))
                        ctx, n_sha, dt_k, nsub, buf = plant.kernel_args(dt)
                    else:
                        pack(in_fmt, wrk, 0, *[g() for g in in_get])  # the FMUs start on them
                        (ctx, n_sha, dt_k, nsub, buf), mix = _fmu_engage(fmus, plant, cst, wrk, dt,
                                                                         run_.engaged_s, x0, bay_K)
                    io.external.set_double_value(1.0)
                    engaged = True
                    if plant is not None:
                        run_.stored_start_J = plant.stored_energy_total_J
            if frames >= fail_frame:  # a failure is due (or the supply sources run)
                sched.frame(frames, t_get(), engaged)
                fail_frame, live = sched.next_frame, sched.live
            if runner is not None and runner.verified and not live and (engaged or plant is None):
                # this frame and the next ones in one compiled call, until Python must act
                # (checks and bay updates too; the Python state goes in and comes back out)
                ctl[_K_FRAMES], ctl[_K_ROWS] = frames, writer.n
                fst[_F_T], fst[_F_BAR], fst[_F_BAY], fst[_F_BAY_T] = t, last_bar_t, bay_K, bay_updated_s
                fst[_F_DEP] = math.nan if departed_s is None else departed_s
                env.to_array(fst[_F_ENV:])
                run_first = False
                while True:
                    stop = min(fail_frame, frames + BATCH_MAX_FRAMES)
                    if logging is not None:
                        logging.enter()
                    try:
                        if engaged:
                            why = batch(rptr, fns, p_in, p_st, p_pos, p_time, dt_k, cst, wrk, True, ctx, n_sha,
                                        nsub, buf, pb_ideal, writer.buf, scratch, ctl, fst, log_every, stop,
                                        bar is not None, run_first)
                        else:
                            why = batch(rptr, fns, p_in, p_st, p_pos, p_time, dt, cst, wrk, False, *no_plant,
                                        pb_ideal, writer.buf, scratch, ctl, fst, log_every, stop,
                                        bar is not None, run_first)
                    finally:
                        if logging is not None:
                            logging.exit()
                    frames, writer.n, t = int(ctl[_K_FRAMES]), int(ctl[_K_ROWS]), float(fst[_F_T])
                    if why != _B_FINISH:
                        break
                    if writer.n == writer.chunk_rows:
                        writer.flush()
                    if bar is not None and t - last_bar_t >= PROGRESS_EVERY_S:
                        bar.update(min(t, t_end) - bar.n)
                        last_bar_t = fst[_F_BAR] = t
                    ctl[_K_ROWS] = writer.n
                    run_first = True
                bay_K = bay.T_K = float(fst[_F_BAY])
                bay_updated_s = float(fst[_F_BAY_T])
                departed_s = None if math.isnan(fst[_F_DEP]) else float(fst[_F_DEP])
                env.from_array(fst[_F_ENV:])
                if why == _B_RC:
                    raise _Failure("diverged", f"hinge moments, commands or plant power became NaN or "
                                   f"infinite at t = {t:.2f} s (diverged)")
                running = why != _B_END
                ready = why == _B_PYTHON
                continue
            row = writer.row() if logged and keep is None else scratch
            if tab is not None:
                if engaged:
                    rc = _frame_plant_io(fns, p_in, p_pos, dt_k, t, bay_K, cst, wrk, row, ctx, n_sha, nsub, buf)
                else:
                    rc = _frame_ideal_io(fns, p_in, p_pos, dt, t, bay_K, cst, wrk, row, pb_ideal)
            elif engaged and fmus is not None:
                pack(in_fmt, wrk, 0, *[g() for g in in_get])
                rc = _fmu_frame(fmus, mix, dt_k, t, bay_K, cst, wrk, row, ctx, n_sha, nsub, buf)
                if rc == 0:
                    [setter(v) for setter, v in zip(pos_set, acc_pos.tolist(), strict=True)]  # noqa: B018
            elif engaged:
                pack(in_fmt, wrk, 0, *[g() for g in in_get])
                rc = _frame_plant(dt_k, t, bay_K, cst, wrk, row, ctx, n_sha, nsub, buf)
                if rc == 0:
                    [setter(v) for setter, v in zip(pos_set, acc_pos.tolist(), strict=True)]  # noqa: B018
            else:
                pack(in_fmt, wrk, 0, *[g() for g in in_get])
                pack(pos_fmt, wrk, pos_off, *[g() for g in pos_get])
                rc = _frame_ideal(dt, t, bay_K, cst, wrk, row, pb_ideal)
            if live and not rc:
                sched.after_frame(row, t_get())
            if logged and keep is not None:
                writer.row()[:] = row[keep]
            if rc:
                raise _Failure("diverged", f"hinge moments, commands or plant power became NaN or "
                               f"infinite at t = {t:.2f} s (diverged)")
            if logged:
                writer.commit()
            if bar is not None and t - last_bar_t >= PROGRESS_EVERY_S:
                bar.update(min(t, t_end) - bar.n)  # never past the total (tqdm warns, ETA < 0)
                last_bar_t = t
            if runner is not None and not runner.verified:
                running, ok = runner.first_run()  # through the pointer once, checked
                if not ok:
                    runner = None
            else:
                running = run()
    except (_Failure, FlightEnded) as f:
        run_.status, run_.message = f.status, f.message
    except jsbsim.TrimFailureError as e:  # a trim the script requests later (binding path)
        run_.status = "trim-failed"
        run_.message = f"JSBSim could not trim at t = {t_get():.2f} s ({str(e).strip() or 'trim failed'})"
    except HingelineError as e:  # an FMU that failed in flight (FmuError names it)
        if fmus is None:
            raise
        run_.status, run_.message = "fmu-failed", str(e)
    except KeyboardInterrupt:
        # Keep what was flown: the log and a summary marked interrupted, then stop.
        run_.status, run_.message = "interrupted", "interrupted by the user"
    finally:
        run_.end_time_s = t_get()
        if bar is not None:
            if run_.status == "ok":  # a script may stop (an event) before its <run end>: 100 % anyway
                bar.total = bar.n = run_.end_time_s
                bar.refresh()
            else:
                bar.update(max(0.0, min(run_.end_time_s, t_end) - bar.n))
            bar.close()
    run_.frames = frames
    run_.kinetic_end_J = float(buf[O_KIN].sum()) if engaged else 0.0
    if engaged and plant is not None:
        run_.stored_end_J = plant.stored_energy_total_J
    return run_


def fly(script, arch="ideal", *, alt_m=None, mach=None, properties=None, out_dir=None,
        log_rate_hz=None, progress=False, root=None, on_failure="raise", config=None,
        chunk_rows=20_000, failures=(), emergency=None, coefficients=None) -> Flight:
    """Fly a JSBSim script with an actuation architecture in the loop.

    Parameters
    ----------
    script : str or path
        A script path, or a name in the root's ``scripts/`` (``"doublet"``).
    arch : str, path, ArchitectureSpec or Architecture
        ``"sha"``, ``"ema"``, ``"eha"``, ``"ideal"``, a TOML file, a spec or an Architecture.
    alt_m, mach : float, optional
        Envelope point (overrides the script's initial conditions).
    properties : mapping, optional
        JSBSim properties set after loading the script (e.g. ``hingeline/doublet/nz-g``).
    out_dir : path, optional
        Write ``log.parquet`` (in chunks, atomically) and ``summary.json`` there.
    log_rate_hz : float, optional
        Log sampling rate (default: every frame).
    progress : bool
        Show a progress bar (simulated time).
    root : path, optional
        JSBSim root (default: the built-in one).
    on_failure : {"raise", "return"}
        A crash or divergence raises :class:`FlightError` (after writing the log), or returns
        the Flight with its failure status.
    config : mapping or path, optional
        Configuration applied on top of ``arch`` (see :func:`hingeline.config.architecture`).
    failures : sequence of Failure, optional
        Failures flown (docs/failures.md), with the ``[[failures]]`` of ``arch`` (a TOML
        file) and ``config``; checked against the architecture and the script before
        anything flies.
    emergency : EmergencySystems, optional
        The auxiliary and emergency systems a ``pto`` failure flies on (default: the
        case-study laws on the drivers of the architecture's sizing doublet, flown once per
        process, with the ``[coefficients]`` of ``arch``/``config``; the study passes its own).
    coefficients : mapping, optional
        Coefficient overrides (``{name: value}``) applied after those of ``arch``/``config``
        to the emergency systems of a ``pto`` failure (a sweep's ``--config``).

    Returns
    -------
    Flight
    """
    if on_failure not in ("raise", "return"):
        raise HingelineError(f"on_failure: expected 'raise' or 'return', got {on_failure!r}")
    arch_arg = arch
    fails = tuple(failures) + failures_of(arch, config)
    arch = architecture(arch, config=config)
    fdm, path = load_fdm(script, root=root, alt_m=alt_m, mach=mach, properties=properties)
    fails = check_failures(fails, arch, script_end_time(path))
    io = _Properties(fdm, path, root)
    dt = float(fdm.get_delta_t())
    log_every = 1 if not log_rate_hz else max(1, int(round(1.0 / (float(log_rate_hz) * dt))))
    geo = surfaces()
    arm = np.array([s.arm_m for s in geo])
    neutral = np.array([s.crank_neutral_rad for s in geo])
    t_end = script_end_time(path)
    # A short flight (a sweep's doublet) needs no 20 000-row buffer: zeroing it costs more
    # than flying 1 000 frames.
    rows = chunk_rows if not math.isfinite(t_end) else min(chunk_rows, int(t_end / (dt * log_every)) + 2)
    fmus = None
    if FMU in arch.technologies:
        from .fmi.flight import FmuSurfaces

        fmus = FmuSurfaces(arch.designs)  # instantiated now: a bad FMU stops before flying
    from .thermal import BayTemperature, recovery_temperature_K

    bay = BayTemperature(recovery_temperature_K(io.state_si("T_atm_K"), io.state_si("mach")))
    plant = None
    nat = [i for i, t in enumerate(arch.technologies) if t != FMU]
    if not arch.is_ideal and nat:
        from .actuators import Plant

        # End stops at the deflection limits, as the built-in actuators have.
        plant = Plant([arch.designs[i] for i in nat], stops_m=[geo[i].travel_m for i in nat],
                      hydraulic=arch.hydraulic)
    cst = _constants(arch, arm, neutral)
    wrk = np.zeros(_N_WRK)
    env = _Envelope()
    sched = None
    if fails:
        acc_speed = wrk[_W_ACC + _A_SURF + _S_VPK:_W_ACC + _N_ACC:_N_PER_SURF]
        sources = None
        if any(f.kind == "pto" for f in fails) and plant is not None:
            coef = coefficients_of(arch_arg, config, {"coefficients": coefficients or {}})
            sources = SupplySources(plant, arch, emergency or _emergency_systems(arch, coef), log_columns(),
                                    wrk[_W_ACC:], _A_SHAFT, _A_SUPLOSS, _A_SHAFT_PEAK, dt)
        sched = Schedule(fails, plant, nat, acc_speed, dt, sources)
    try:
        if sched is not None:
            sched.check_plant()
        writer, keep = _log_writer(fmus, out_dir, max(1, rows))
    except BaseException:
        if fmus is not None:
            fmus.close()
        raise
    bar = _progress_bar(progress, path, arch.name, t_end)
    wall0 = _time.perf_counter()
    try:
        run = _fly_frames(fdm, io, plant, arm, dt, log_every, writer, bay, cst, wrk, env, bar, t_end,
                          fmus, keep, sched)
    finally:
        if fmus is not None:
            fmus.close()
    wall = _time.perf_counter() - wall0
    with _HeldInterrupt() as late:  # what was flown reaches the disk, Ctrl-C or not
        log = writer.close(lazy=True)
        effects = sched.close(acc_speed) if sched is not None else ()
        src = sched.sources.record() if sched is not None and sched.sources is not None else None
        summary = _summary(path, arch, run, dt, wrk[_W_ACC:], env.record(), wall, effects, src)
        if fmus is not None:
            summary = fmus.fix_summary(summary)
        plausibility.check_summary(summary)
        if out_dir is not None:
            summary.write(out_dir)
    if run.status == "interrupted" or late.hit:
        raise KeyboardInterrupt
    flight = Flight(str(path), arch.name, run.status, run.message, summary, log,
                    Path(out_dir) if out_dir is not None else None)
    if run.status != "ok" and on_failure == "raise":
        raise FlightError(f"{path.name} [{arch.name}]: {run.message}" + (f" (log kept in {out_dir})" if out_dir else ""))
    return flight


class _HeldInterrupt:
    """Ctrl-C while a flown flight's log and summary are written is held until they are on
    disk, then raised by the caller (``hit``): a second Ctrl-C, or one just as the script
    ended, must not leave the log half-renamed and no summary. In the main thread only, and
    only where Ctrl-C raises KeyboardInterrupt (an ignored SIGINT stays ignored)."""

    def __init__(self):
        self.hit = False
        self._old = None

    def _hold(self, signum, frame):
        self.hit = True

    def __enter__(self):
        if (threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler):
            self._old = signal.signal(signal.SIGINT, self._hold)
        return self

    def __exit__(self, *exc):
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
        return False


def _log_writer(fmus, out_dir, chunk_rows):
    """The log writer, and the indices of the columns kept when FMUs leave some out
    (``None``: every column, the frame kernels write straight into the writer's rows)."""
    columns = log_columns()
    absent = set(fmus.absent_columns()) if fmus is not None else set()
    if not absent:
        return ChunkedLogWriter(columns, out_dir, chunk_rows=chunk_rows), None
    keep = np.array([i for i, c in enumerate(columns) if c not in absent], dtype=np.int64)
    return ChunkedLogWriter([columns[i] for i in keep], out_dir, chunk_rows=chunk_rows), keep


def _fmu_engage(fmus, plant, cst, wrk, dt, t0, x0, bay_K):
    """Engage a plant with FMU surfaces at the rod positions ``x0``: the built-in part
    reset (kernel arguments; an empty plant when FMUs fly every surface), the FMUs
    initialised on this frame's inputs, and the arrays :func:`_fmu_frame` reuses."""
    fi = fmus.index
    nat = np.array([i for i in range(N_SURF) if i not in set(fi.tolist())], dtype=np.int64)
    if plant is not None:
        plant.reset(x_m=x0[nat], temp_K=np.full(len(nat), bay_K))
        kargs = plant.kernel_args(dt)
    else:
        kargs = (empty_context(0), 0, float(dt), 1, np.zeros((NO, 1, 0)))
    xin = np.zeros((2, len(fi)))
    _mixed_inputs(cst, wrk, bay_K, fi, xin)
    fmus.start(t0, x0[fi], bay_K, xin[0], xin[1])
    mix = (nat, np.zeros((3, len(nat))), np.zeros((NO, N_SURF)), xin)
    return kargs, mix


def _fmu_frame(fmus, mix, dt, t, t_bay, cst, wrk, row, ctx, n_sha, nsub, buf):
    """A frame with FMU surfaces: the inputs (the kernel's linkage arithmetic), the FMUs
    step (Python), then the plant and the rest (:func:`_frame_mixed`)."""
    nat, gin, pb, xin = mix
    _mixed_inputs(cst, wrk, t_bay, fmus.index, xin)
    fmu_pb = fmus.frame(dt, xin[0], xin[1], t_bay)
    return _frame_mixed(dt, t, t_bay, cst, wrk, row, ctx, n_sha, nsub, buf, nat, gin, pb,
                        fmus.index, fmu_pb)


_DRIVERS: dict = {}


def _emergency_systems(arch, coef) -> EmergencySystems:
    """The auxiliary and emergency systems of ``arch`` sized by the case-study laws on the
    drivers of its sizing doublet flown at the script's own point (once per process and
    architecture); the study sizes them on its whole envelope and passes its own."""
    from .sizing.architecture import drivers_from_logs

    d = _DRIVERS.get(arch.spec)
    if d is None:
        f = fly(SIZING_SCRIPT, arch)
        d = _DRIVERS[arch.spec] = drivers_from_logs(
            [f.log], note=f"the {SIZING_SCRIPT} flown with {arch.name}", window_s=MANOEUVRE_WINDOW_S)
    return EmergencySystems.size(arch, d, coef, basis=d.note)


def _summary(path, arch, run: _Run, dt, acc, envelope: Envelope, wall, failures=(), sources=None) -> Summary:
    per_surface = acc[_A_SURF:_A_SURF + _N_PER_SURF * N_SURF].reshape(N_SURF, _N_PER_SURF)
    stats = [per_surface[:, _STATS_ORDER[k]] for k in SURFACE_STATS]
    return Summary.build(
        script=path.name, architecture=arch.name, technologies=arch.technologies,
        status=run.status, message=run.message, frames=run.frames, dt_s=dt,
        end_time_s=run.end_time_s, wall_time_s=wall, shaft_energy_J=acc[_A_SHAFT],
        supply_loss_energy_J=acc[_A_SUPLOSS], shaft_power_peak_W=acc[_A_SHAFT_PEAK],
        flow_peak_m3_s=acc[_A_FLOW_PEAK], bus_current_peak_A=acc[_A_CURR_PEAK],
        flow_systems_peak_m3_s=(acc[_A_FLOW1_PEAK], acc[_A_FLOW2_PEAK]),
        surface_stats=stats, envelope=envelope,
        kinetic_start_J=0.0,  # the plant engages at rest
        kinetic_end_J=run.kinetic_end_J, plant_engaged_s=run.engaged_s, failures=failures,
        hydraulic_stored_start_J=run.stored_start_J, hydraulic_stored_end_J=run.stored_end_J,
        sources=sources)


# numba reuses a cached compiled function while its *own* file is unchanged, even when a
# function compiled into it changed: the frame kernels here inline the plant kernel and the
# property intrinsics, so their cached code is dropped whenever one of those files changes
# (else an edited kernel.py would fly with the old plant in a work tree that compiled it).
_COMPILED_IN = ("actuators/kernel.py", "props.py", "linkage.py", "thermal.py")
_CACHE_MARKER = "cosim.compiled-in.sha256"


def _compiled_in_stamp() -> str:
    import hashlib

    pkg = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for rel in _COMPILED_IN:
        p = pkg / rel
        if p.is_file():
            h.update(rel.encode() + b"\0" + p.read_bytes())
    return h.hexdigest()


def _drop_stale_frame_caches() -> None:
    stamp = _compiled_in_stamp()
    kernels = (_post, _frame_plant, _frame_ideal, _read_nodes, _frame_plant_io, _frame_ideal_io,
               _batch)
    try:
        marker = Path(_frame_plant._cache._cache_path) / _CACHE_MARKER
        if marker.is_file() and marker.read_text() == stamp:
            return
        for k in kernels:
            k._cache.flush()
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text(stamp)
    except (AttributeError, OSError):  # other numba internals, or a read-only cache: as before
        pass


_drop_stale_frame_caches()
