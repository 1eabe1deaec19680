"""The SHA lanes (kernel._sha_frames): an actuator's outputs do not depend on the path it runs
through. Ten SHA with a mass on the piston (two groups of lanes, the second padded) take the
lanes; beside a massless SHA, which sends the whole plant through run()'s per-sub-step SHA
loop (the general path, also that of finite pumps), the same ten must give the same numbers
bit for bit: steps that saturate the valve, loads up to 1.2 stall (beyond stall the flow
reverses), cold oil (laminar edges) and warm, simplex and tandem."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hingeline.actuators import Plant, size
from hingeline.actuators import kernel as K
from hingeline.surfaces import SURFACE_IDS

DT = 0.01
N = 10


@pytest.mark.parametrize("temp_K", [233.15, 313.15])
@pytest.mark.parametrize("channels", [1, 2])
def test_each_lane_is_the_scalar_sub_step(design, lane_inputs, channels, temp_K):
    sids = [SURFACE_IDS[i % len(SURFACE_IDS)] for i in range(N)]
    designs = [design("sha", s, channels=channels) for s in sids]
    assert all(d.requirement.load_mass_kg > 0.0 for d in designs)
    # commands and loads up to 1.2 stall (beyond stall the flow reverses)
    cmd, load = lane_inputs(300, np.array([d.requirement.stall_load_N for d in designs]), 0.01, 0.02, 0.3, DT)
    lanes = Plant(designs, substep_s=5e-4)
    lanes.reset(temp_K=np.full(N, temp_K))
    res = lanes.simulate(DT, cmd, load, temp_K)
    # a massless SHA with both chambers active has no implicit-speed coefficient: not a lane
    massless = dataclasses.replace(designs[0].requirement, load_mass_kg=0.0)
    free = size("sha", massless, channels=channels)
    scalar = Plant([*designs, free], substep_s=5e-4)
    scalar.reset(temp_K=np.full(N + 1, temp_K))
    ref = scalar.simulate(DT, np.column_stack([cmd, cmd[:, 0]]), np.column_stack([load, 0.0 * load[:, 0]]),
                          temp_K)
    # the paths taken: every SHA of the first plant is a lane, the massless one is not
    wl = lanes._ctx[K.R_WORK:K.R_WORK + K.NW]
    ws = scalar._ctx[K.R_WORK:K.R_WORK + K.NW]
    assert np.all(wl[K.W_SB] != 0.0) and np.any(ws[K.W_SB] == 0.0)
    for f in K.FIELDS:
        if f not in ("pump1_power_W", "pump2_power_W"):  # (plant-wide: the extra SHA's flow too)
            np.testing.assert_array_equal(res[f], ref[f][:, :N], err_msg=f)
    # the inputs reach the rated speed (aiding loads beyond it) and, the valve open against
    # more than stall, frames with no flow drawn at all (the flow reverses)
    vmax = np.array([d.requirement.speed_max_m_s for d in designs])
    assert np.all(np.abs(res["v_m_s"]).max(axis=0) > vmax)
    assert (res["flow_m3_s"] == 0.0).sum() > 50


def test_lanes_at_end_stops_with_a_spring_and_signed_zero_loads(design, lane_inputs):
    """The lanes' frame end (end stops as selects) and their force, with and without a spring
    and with -0.0 loads (F + k x, as run() adds it), against run()'s per-SHA loops, bit for bit."""
    sids = [SURFACE_IDS[i % len(SURFACE_IDS)] for i in range(N)]
    designs = [design("sha", s, channels=2) for s in sids]
    cmd, load = lane_inputs(300, np.array([d.requirement.stall_load_N for d in designs]), 0.02, 0.03, 0.3, DT)
    load[::7] = -0.0  # whole frames of signed zeros (-0 + 0 x is +0 where x > 0)
    stops = [(-0.008, 0.015)] * N  # inside the commanded travel: the rods reach both stops
    massless = dataclasses.replace(designs[0].requirement, load_mass_kg=0.0)
    free = size("sha", massless, channels=2)
    runs = []
    for spring in (None, np.linspace(0.0, 2e6, N)):
        lanes = Plant(designs, substep_s=5e-4, stops_m=stops)
        res = lanes.simulate(DT, cmd, load, 288.15, spring_N_m=spring)
        scalar = Plant([*designs, free], substep_s=5e-4, stops_m=[*stops, (-0.1, 0.1)])
        ref = scalar.simulate(DT, np.column_stack([cmd, cmd[:, 0]]), np.column_stack([load, 0.0 * load[:, 0]]),
                              288.15, spring_N_m=None if spring is None else np.append(spring, 0.0))
        for f in K.FIELDS:
            if f not in ("pump1_power_W", "pump2_power_W"):
                np.testing.assert_array_equal(res[f], ref[f][:, :N], err_msg=f"{f}, spring {spring is not None}")
        x = res["x_m"]
        assert (x == 0.015).sum() > 100 and (x == -0.008).sum() > 20  # both stops held, many frames
        runs.append(x)
    assert not np.array_equal(runs[0], runs[1])  # the spring moved the rods
