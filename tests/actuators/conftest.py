"""Shared fixtures of the actuator tests: a case-study design of one surface, and the inputs
the lane tests drive a plant of many actuators with."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from hingeline.actuators import Requirement, size
from hingeline.surfaces import surface


def _design(tech, sid="canard-left", **opt):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # extrapolation notes are in design.assumptions
        return size(tech, Requirement.for_surface(surface(sid)), **opt)


@pytest.fixture(scope="session")
def design():
    """``design(tech, surface_id="canard-left", **options)``: the sized :class:`Design`."""
    return _design


def _lane_inputs(n_frames, stall_N, sine_m, step_m, load_base, dt=0.01):
    """Commands (a sine plus a square step, each actuator its own frequency and phase) and
    loads up to ``load_base + 0.1 (n - 1)`` of each actuator's stall load ``stall_N``."""
    t = np.arange(n_frames)[:, None] * dt
    k = np.arange(len(stall_N))[None, :]
    cmd = sine_m * np.sin(2 * np.pi * (0.5 + 0.3 * k) * t + k) + step_m * ((t * (1 + k)) % 1.0 > 0.5)
    load = stall_N * (load_base + 0.1 * k) * np.sin(2 * np.pi * 0.2 * t + 2 * k)
    return cmd, load


@pytest.fixture(scope="session")
def lane_inputs():
    """``lane_inputs(n_frames, stall_N, sine_m, step_m, load_base)``: ``(cmd, load)`` arrays."""
    return _lane_inputs
