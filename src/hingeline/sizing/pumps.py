"""Bent-axis piston pump: mass, rotating inertia and size as power laws of displacement.

Fitted on the Bosch Rexroth A2FO series 6 data sheet (``data/bent_axis_pumps_rexroth_a2fo.csv``,
sizes 10–250 cm³/rev): ``y = a D^b`` by least squares in log–log, ``D`` in m³/rev. A power
law is used rather than a line because the EHA pumps of the case study (≈ 2–6 cm³/rev) lie
below the smallest catalog size: a line through 10–250 cm³ would give a nonsensical
intercept there, while geometric similarity (mass ∝ D, inertia ∝ D^{5/3}) is what a power
law extrapolates.

The data sheet gives the case (oil) volume, not the envelope; the pump envelope volume is
taken as ``V = m / ρ_app`` with an apparent density ``ρ_app = 3000 kg/m³`` (a steel rotating
group in an aluminium/steel housing with internal passages and voids; an assumption stated
in docs/actuators.md).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from functools import cache

import numpy as np

from ..errors import SizingWarning, check_positive

#: Apparent density of a pump envelope [kg/m³] (assumption, see module doc).
PUMP_APPARENT_DENSITY_KG_M3 = 3000.0


@dataclass(frozen=True)
class PowerLaw:
    """``y = a x^b`` fitted in log–log (``r2`` of the log fit, data range of x)."""

    a: float
    b: float
    r2: float
    x_min: float
    x_max: float

    def __call__(self, x: float) -> float:
        return self.a * x**self.b


def fit_power_law(x, y) -> PowerLaw:
    """Least-squares fit of ``ln y = ln a + b ln x``."""
    lx, ly = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
    b, ln_a = np.polyfit(lx, ly, 1)
    res = ly - (ln_a + b * lx)
    r2 = 1.0 - float(np.sum(res**2) / np.sum((ly - ly.mean()) ** 2))
    return PowerLaw(float(math.exp(ln_a)), float(b), r2, float(np.min(x)), float(np.max(x)))


@cache
def pump_laws() -> dict[str, PowerLaw]:
    """Power laws ``mass_kg``, ``inertia_kgm2``, ``case_volume_m3`` of displacement [m³/rev]."""
    from ..paths import data_table

    cat = data_table("bent_axis_pumps_rexroth_a2fo.csv")
    d = cat["displacement_cm3_per_rev"] * 1e-6
    return {
        "mass_kg": fit_power_law(d, cat["mass_kg"]),
        "inertia_kgm2": fit_power_law(d, cat["inertia_kgm2"]),
        "case_volume_m3": fit_power_law(d, cat["case_volume_L"] * 1e-3),
    }


@dataclass(frozen=True)
class PumpEstimate:
    """A fixed-displacement bent-axis pump of displacement ``displacement_m3_rev``."""

    displacement_m3_rev: float
    mass_kg: float
    inertia_kgm2: float
    volume_m3: float
    extrapolated: bool


def estimate_pump(displacement_m3_rev: float) -> PumpEstimate:
    """Mass ``a_m D^b_m``, inertia ``a_J D^b_J``, envelope volume ``m/ρ_app`` of a pump.

    Warns (``SizingWarning``) when ``D`` is outside the catalog range (10.3–250 cm³/rev).
    """
    d = check_positive("displacement_m3_rev", displacement_m3_rev)
    laws = pump_laws()
    ext = not laws["mass_kg"].x_min <= d <= laws["mass_kg"].x_max
    if ext:
        warnings.warn(
            f"pump: displacement {d * 1e6:.3g} cm3/rev outside the A2FO catalog range "
            f"[{laws['mass_kg'].x_min * 1e6:.3g}, {laws['mass_kg'].x_max * 1e6:.3g}] cm3/rev: "
            "mass and inertia extrapolated by the catalog power laws",
            SizingWarning,
            stacklevel=2,
        )
    m = laws["mass_kg"](d)
    return PumpEstimate(d, m, laws["inertia_kgm2"](d), m / PUMP_APPARENT_DENSITY_KG_M3, ext)
