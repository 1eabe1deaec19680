"""The drive lanes (kernel._drive_lanes, _dual_lanes): an actuator's outputs do not depend on
the group it runs in. Each actuator of a 9-drive plant (two groups of lanes, the second padded)
is compared bit for bit with the same actuator alone (one lane, seven padding copies); a spring
on one actuator sends its whole group through the general lane path while each other actuator
alone takes the spring-free one, and a zero load takes the general path in both. (The limited
path, a lane's frame redone by the scalar sub-step, is checked against physics by the stall and
overload tests of test_drive.py, test_ema.py and test_eha.py.)"""

from __future__ import annotations

import numpy as np
import pytest

from hingeline.actuators import Plant
from hingeline.actuators import kernel as K
from hingeline.surfaces import SURFACE_IDS

DT = 0.01
N = 9


@pytest.mark.parametrize("tech,channels", [("ema", 1), ("eha", 1), ("ema", 2), ("eha", 2)])
def test_each_lane_is_the_actuator_alone(design, lane_inputs, tech, channels):
    sids = [SURFACE_IDS[i % len(SURFACE_IDS)] for i in range(N)]
    designs = [design(tech, s, channels=channels) for s in sids]
    # commands and loads up to 1.2 stall; a zero load takes the general path (the sign of F + 0 x)
    cmd, load = lane_inputs(300, np.array([d.requirement.stall_load_N for d in designs]), 0.02, 0.03, 0.2, DT)
    load[:, 1] = 0.0
    spring = np.zeros(N)
    spring[4] = 2e6  # the first group's lanes through the general path
    together = Plant(designs, substep_s=5e-4)
    res = together.simulate(DT, cmd, load, 288.15, spring_N_m=spring)
    # alone: beside a sprung drive of the other channel count (its own group), so that both
    # plants average the force over the sub-steps (a plant with a spring does)
    other = design(tech, "rudder", channels=3 - channels)
    for i, d in enumerate(designs):
        alone = Plant([d, other], substep_s=5e-4)
        c2 = np.column_stack([cmd[:, i], cmd[:, 0]])
        l2 = np.column_stack([load[:, i], load[:, 0]])
        one = alone.simulate(DT, c2, l2, 288.15, spring_N_m=[spring[i], 1e6])
        for f in K.FIELDS:
            np.testing.assert_array_equal(res[f][:, i], one[f][:, 0], err_msg=f"{f} of actuator {i}")
