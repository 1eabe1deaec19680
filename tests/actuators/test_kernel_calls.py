"""The kernel's call paths give the numbers of the paths they replace, bit for bit:

* ``kernel._exp``/``_log`` (libm called without its error-checking wrapper) against numba's
  ``math.exp``/``math.log``, on arguments spanning the SHA's viscosity and thermal terms,
  the whole float64 range, the overflow/underflow edges and the special values;
* one frame through ``step1`` (1-D inputs, the lane buffers in the context) against the
  same frames in one ``Plant.simulate`` call (2-D inputs), and a context too small for the
  lane buffers (they are then allocated) against one with room.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from hingeline.actuators import Plant, size
from hingeline.actuators import kernel as K
from hingeline.actuators.base import Requirement
from hingeline.surfaces import surfaces


@njit(cache=True)
def _mismatches(x):
    bad = 0
    for v in x:
        a = math.exp(v)
        b = K._exp(v)
        if a != b and not (math.isnan(a) and math.isnan(b)):
            bad += 1
        if v >= 0.0:
            a = math.log(v)
            b = K._log(v)
            if a != b and not (math.isnan(a) and math.isnan(b)):
                bad += 1
    return bad


def test_libm_calls_are_maths():
    rng = np.random.default_rng(3)
    x = np.concatenate([
        rng.uniform(-60.0, 60.0, 400_000),  # Walther's inner terms, decays -dt G/C
        rng.uniform(200.0, 500.0, 200_000),  # oil temperatures [K] (log)
        rng.uniform(-1e-3, 0.0, 200_000),  # a frame's thermal decay exponent
        np.frombuffer(rng.bytes(8 * 400_000), dtype=np.float64),  # any bits
        [0.0, -0.0, np.inf, -np.inf, np.nan, 709.78, 709.79, -745.13, -745.14, 5e-324, 1e-310],
    ])
    assert _mismatches(x) == 0


def _designs(techs):
    return [size(t, Requirement.for_surface(s), **({"channels": 2} if t != "sha" and i % 2 else {}))
            for i, (t, s) in enumerate(zip(techs, surfaces(), strict=True))]


@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize("techs", [["sha"] * 7, ["ema"] * 7, ["sha", "ema", "eha", "sha", "ema", "eha", "sha"]])
def test_step1_frames_are_one_series(techs):
    designs = _designs(techs)
    n, m, dt = len(designs), 120, 0.01
    rng = np.random.default_rng(5)
    t = np.arange(m)[:, None] * dt
    stall = np.array([d.requirement.stall_load_N for d in designs])
    cmd = 0.01 * np.sin(2 * np.pi * 2.0 * t + np.arange(n))
    load = 0.3 * stall * np.sin(2 * np.pi * 0.7 * t + 1.0) + 0.05 * stall * rng.standard_normal((m, n))
    tamb = np.full((m, n), 263.15) + 0.01 * np.arange(m)[:, None]  # a new T_amb every frame
    series = Plant(designs)
    ref = series.simulate(dt, cmd, load, tamb)
    framed = Plant(designs)
    small = Plant(designs)
    small._ctx = small._ctx[:K.NCTX].copy()  # no room for the lanes: run() allocates them
    small.params = small._ctx[:K.NP]
    small._state = small._ctx[K.R_STATE:K.R_STATE + K.NS]
    for k in range(m):
        a = framed.step(dt, cmd[k], load[k], tamb[k]).array.copy()
        b = small.step(dt, cmd[k], load[k], tamb[k]).array
        for i, f in enumerate(K.FIELDS):
            np.testing.assert_array_equal(a[i], ref[f][k], err_msg=f"{f} frame {k}")
            np.testing.assert_array_equal(b[i], ref[f][k], err_msg=f"{f} frame {k} (allocated lanes)")


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_kept_lane_constants_follow_every_change():
    """The lanes' constant rows are kept from call to call; every Plant method that changes
    a parameter (jam, bus voltage and power, pump flow, a lost channel, the spring) has them
    rebuilt: frame by frame the plant gives what a plant rebuilding them every call gives."""
    designs = _designs(["sha", "ema", "eha", "sha", "ema", "eha", "sha"])
    n, m, dt = len(designs), 400, 0.01
    t = np.arange(m)[:, None] * dt
    stall = np.array([d.requirement.stall_load_N for d in designs])
    cmd = 0.012 * np.sin(2 * np.pi * 1.5 * t + np.arange(n))
    load = 0.4 * stall * np.sin(2 * np.pi * 0.5 * t + 0.3)
    kept = Plant(designs)
    ref = Plant(designs)
    ref._ctx = ref._ctx[:K.NCTX].copy()  # no room for the lanes: rebuilt every call
    ref.params = ref._ctx[:K.NP]
    ref._state = ref._ctx[K.R_STATE:K.R_STATE + K.NS]
    ref.reset()
    changes = {50: lambda p: p.jam(1), 100: lambda p: p.set_bus_voltage(180.0),
               150: lambda p: p.set_channel_powered(2, False), 200: lambda p: p.set_pump_flow(1, 0.0),
               250: lambda p: p.lose_channel(5, 1), 300: lambda p: p.step(dt, cmd[0], load[0], 288.15, np.full(n, 1e5)),
               350: lambda p: p.set_pump_flow(1, np.inf)}
    for k in range(m):
        if k in changes:
            changes[k](kept)
            changes[k](ref)
        a = kept.step(dt, cmd[k], load[k], np.full(n, 288.15)).array.copy()
        b = ref.step(dt, cmd[k], load[k], np.full(n, 288.15)).array
        np.testing.assert_array_equal(a, b, err_msg=f"frame {k}")
