"""Bay (ambient) temperature of the actuators and lumped thermal helpers.

Bay temperature (case study Eq. 23–24): the bay follows the skin recovery temperature
through a first-order lag of 10 min,

``T_rec = T_atm (1 + r (γ−1)/2 M²) = T_atm (1 + 0.2 r M²)``,
``T_bay = T_rec / (600 s · s + 1)``,

with the ISA ``T_atm = 288.15 − 0.0065 h`` below 11 km and 216.65 K up to 20 km. The
recovery factor is ``r = Pr^{1/3} ≈ 0.89`` (turbulent boundary layer of air, Pr ≈ 0.71):
the skin of a fighter at high subsonic/transonic speed is in a turbulent boundary layer
over nearly all of its wetted area (a laminar layer would give ``r = √Pr ≈ 0.84``).

The lag is integrated exactly for an input held over each step (zero-order hold),
``T ← T_rec + (T − T_rec) e^{−Δt/τ}`` (:class:`BayTemperature`, stepped by the
co-simulation; replay filters a whole uniformly sampled series at once with the same model,
:func:`hingeline.replay.bay_temperature_uniform`). Both take ``T_rec`` from
:func:`recovery_temperature_K`, the one place the recovery temperature is written.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .errors import check_finite, check_nonnegative, check_positive

#: Recovery factor of a turbulent boundary layer, Pr^(1/3) with Pr = 0.71.
RECOVERY_FACTOR = 0.71 ** (1.0 / 3.0)
#: Bay time constant [s] (case study: 10 min).
BAY_TAU_S = 600.0
#: Natural-convection film coefficient of an actuator body in a closed bay [W/(m² K)].
BAY_FILM_W_M2K = 10.0


def isa_temperature_K(alt_m):
    """ISA static temperature: ``288.15 − 0.0065 h`` to 11 km, 216.65 K to 20 km, then +1 K/km.

    Works on scalars and arrays (altitude in m, geopotential ≈ geometric here).
    """
    h = np.asarray(alt_m, dtype=float)
    t = np.where(h < 11000.0, 288.15 - 0.0065 * h, 216.65)
    t = np.where(h > 20000.0, 216.65 + 0.001 * (h - 20000.0), t)
    return float(t) if t.ndim == 0 else t


def recovery_temperature_K(T_atm_K, mach, recovery_factor: float = RECOVERY_FACTOR):
    """Skin recovery temperature ``T_rec = T_atm (1 + r (γ−1)/2 M²) = T_atm (1 + 0.2 r M²)``
    (γ = 1.4).

    Parameters
    ----------
    T_atm_K, mach : float or numpy.ndarray
        Static temperature [K] and Mach number (floats in the per-frame loop, arrays in replay).
    recovery_factor : float
        ``r``, default ``Pr^{1/3}`` (see module doc).
    """
    return T_atm_K * (1.0 + 0.2 * recovery_factor * mach * mach)


class BayTemperature:
    """Stepping bay temperature: recovery temperature through a 600 s first-order lag.

    Parameters
    ----------
    T0_K : float
        Initial bay temperature [K].
    tau_s : float
        Lag time constant (default 600 s).
    recovery_factor : float
        Default ``Pr^{1/3}`` (see module doc).
    """

    def __init__(self, T0_K: float, tau_s: float = BAY_TAU_S,
                 recovery_factor: float = RECOVERY_FACTOR):
        self.T_K = check_positive("T0_K", T0_K)
        self.tau_s = check_positive("tau_s", tau_s)
        self.recovery_factor = check_nonnegative("recovery_factor", recovery_factor)

    def step(self, dt_s: float, T_atm_K: float, mach: float) -> float:
        """Advance by ``dt_s`` with the input held; return the new bay temperature [K]."""
        self.T_K = bay_step_K(self.T_K, dt_s, T_atm_K, mach, self.tau_s, self.recovery_factor)
        return self.T_K


@njit(cache=True)
def bay_step_K(T_K, dt_s, T_atm_K, mach, tau_s, recovery_factor):
    """:meth:`BayTemperature.step` as a function, ``T_rec + (T − T_rec) e^{−Δt/τ}``: compiled,
    so the co-simulation's compiled frame loop and the Python one compute the same bits."""
    t_rec = T_atm_K * (1.0 + 0.2 * recovery_factor * mach * mach)  # recovery_temperature_K
    return t_rec + (T_K - t_rec) * math.exp(-dt_s / tau_s)


def body_conductance_W_K(volume_m3: float, film_W_m2K: float = BAY_FILM_W_M2K) -> float:
    """Convective conductance of a compact body to the bay, ``h · 6 V^{2/3}`` [W/K].

    The wetted area of a cube of the same volume (a lower bound for real, elongated
    actuators, so it errs hot).
    """
    check_positive("volume_m3", volume_m3)
    check_finite("film_W_m2K", film_W_m2K)
    return film_W_m2K * 6.0 * volume_m3 ** (2.0 / 3.0)
