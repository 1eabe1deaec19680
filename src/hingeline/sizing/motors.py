"""Permanent-magnet servo-motor estimator: a principal-component (SVD) model of a catalog.

The catalog (``data/pm_servo_motors_parvex_nx.csv``, 19 Parvex NX motors, 2–137 N·m, see
``data/SOURCES.md``) is turned into a matrix of natural logarithms of 11 variables per motor,

``z = ln [T_max, ω_max, P_max, m, V, K_t, R, J, I_cont, I_max, τ_th]``,

centred and scaled column-wise (``ẑ = (z − μ)/σ``) and decomposed ``Ẑ = U S Vᵀ``. A motor is
a point ``ẑ ≈ t V_kᵀ`` on the first ``k`` principal directions. For a query only the three
inputs are known; the scores ``t`` are the minimum-norm least-squares solution of
``ẑ_in = t V_k[in]ᵀ`` and every output follows from ``ẑ_out = t V_k[out]ᵀ`` (power laws in
the original variables, hence the log scaling).

Catalog variables that the data sheet does not give directly:

* ``ω_max`` (the sheet gives only the rated speed): the no-load speed at the catalog
  supply, ``ω_max = U / k_e`` with the back-EMF constant ``k_e`` [V_rms/krpm] and the supply
  ``U`` normalised to 400 V_rms for every motor (so that the whole catalog is one "400 V"
  catalog; the 480 V motors are treated as rewound for 400 V, which changes ``K_t``, ``R`` and
  the currents but not mass, size, inertia or thermal time constant).
  ``K_t``, ``R``, ``I_cont``, ``I_max`` are rescaled to 400 V the same way.
* ``P_max = 0.7 T_max ω_max``, the same rule the estimator uses by default for a query, so
  that a default query lies on the catalog's own manifold.
* volume: the square-flange envelope ``V = a² l`` (flange ``a``, length ``l``).
* ``I_cont``: the stall (continuous, zero-speed) current; ``I_max``: the peak current.

The force-ventilated ``NX860VAG*`` is left out: its continuous rating and thermal time
constant belong to forced cooling, which an actuator motor in a closed bay does not have.

Conventions: ``K_t`` per A_rms of phase current, ``R`` the catalogue's line-line resistance
at 25 °C (the three-phase copper loss is ``1.5 R I²``), currents in A_rms.

Voltage: the estimate is a 400 V motor. :meth:`MotorEstimate.rewound` scales it to another
supply with the winding-turns ratio ``s = U_new/U_400``: ``K_t → s K_t``, ``R → s² R``,
``I → I / s`` (same copper volume and losses), mass, volume, inertia and ``τ_th`` unchanged.
The actuator sizing does not rewind: it asks the estimator at the 400 V speed that gives the
winding it needs (:func:`hingeline.actuators.ema.size_motor`), one transformation only.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace
from functools import cache

import numpy as np

from ..errors import HingelineError, SizingWarning, check_positive
from ..units import S_PER_MIN

#: Reference catalog voltage [V_rms line-line] the whole catalog is normalised to.
CATALOG_VOLTAGE_V = 400.0
#: Default ratio of max power to the torque-speed product (case study).
POWER_FACTOR = 0.7

_INPUTS = ("torque_max_Nm", "speed_max_rad_s", "power_max_W")
_OUTPUTS = (
    "mass_kg",
    "volume_m3",
    "torque_constant_Nm_A",
    "resistance_ohm",
    "inertia_kgm2",
    "current_cont_A",
    "current_max_A",
    "thermal_time_constant_s",
)
VARIABLES = _INPUTS + _OUTPUTS


@dataclass(frozen=True)
class MotorEstimate:
    """Estimated PM servo motor (at the supply voltage ``voltage_V`` [V_rms line-line] at
    which ``speed_max_rad_s`` is its no-load speed).

    ``torque_constant_Nm_A`` is per A_rms of phase current, ``resistance_ohm`` the catalog
    line-line winding resistance at 25 °C (three-phase copper loss ``1.5 R I²``), currents
    in A_rms (``current_cont_A`` at the catalogue's continuous rating).
    """

    torque_max_Nm: float
    speed_max_rad_s: float
    power_max_W: float
    mass_kg: float
    volume_m3: float
    torque_constant_Nm_A: float
    resistance_ohm: float
    inertia_kgm2: float
    current_cont_A: float
    current_max_A: float
    thermal_time_constant_s: float
    voltage_V: float = CATALOG_VOLTAGE_V
    extrapolated: bool = False

    def rewound(self, voltage_V: float) -> MotorEstimate:
        """The same motor with a winding for another supply voltage (turns ratio ``s``).

        ``K_t ∝ s``, ``R ∝ s²``, ``I ∝ 1/s`` with ``s = voltage_V / self.voltage_V``; the
        copper losses ``R I²`` at a given torque, mass, size, inertia, ``τ_th`` are unchanged.
        """
        check_positive("voltage_V", voltage_V)
        s = voltage_V / self.voltage_V
        return replace(
            self,
            torque_constant_Nm_A=self.torque_constant_Nm_A * s,
            resistance_ohm=self.resistance_ohm * s * s,
            current_cont_A=self.current_cont_A / s,
            current_max_A=self.current_max_A / s,
            voltage_V=float(voltage_V),
        )


def catalog_table() -> dict[str, np.ndarray]:
    """The packaged catalog as the 11 estimator variables (SI, normalised to 400 V).

    Returns a dict ``{variable: array}`` plus ``"model"`` (names), for the motors used in
    the fit (the force-ventilated one excluded, see module doc).
    """
    from ..paths import data_table

    t = data_table("pm_servo_motors_parvex_nx.csv")
    fit = ~np.char.endswith(t["model"], "*")
    cat = {k: v[fit] for k, v in t.items()}
    s = CATALOG_VOLTAGE_V / cat["supply_voltage_Vrms"]  # rewinding to 400 V
    ke_krpm = cat["back_emf_Vrms_per_krpm"] * s
    speed = CATALOG_VOLTAGE_V / ke_krpm * 1000.0 * 2.0 * math.pi / S_PER_MIN
    torque = cat["peak_torque_Nm"]
    flange = cat["frame_diameter_or_flange_mm"] * 1e-3
    length = cat["length_mm"] * 1e-3
    return {
        "model": cat["model"],
        "torque_max_Nm": torque,
        "speed_max_rad_s": speed,
        "power_max_W": POWER_FACTOR * torque * speed,
        "mass_kg": cat["mass_kg"],
        "volume_m3": flange**2 * length,
        "torque_constant_Nm_A": cat["torque_constant_Nm_per_Arms"] * s,
        "resistance_ohm": cat["winding_resistance_ohm"] * s * s,
        "inertia_kgm2": cat["rotor_inertia_kgm2"],
        "current_cont_A": cat["stall_current_Arms"] / s,
        "current_max_A": cat["peak_current_Arms"] / s,
        "thermal_time_constant_s": cat["thermal_time_constant_min"] * S_PER_MIN,
    }


class MotorEstimator:
    """Principal-component model of a motor catalog, queried by max torque, speed, power.

    Parameters
    ----------
    table : dict
        ``{variable: 1-D array}`` for all of :data:`VARIABLES` (positive values).
    n_components : int
        Principal directions kept (default 2: with P_max = 0.7 T ω in the catalog the three inputs span only two independent directions; 2 gives the lowest leave-one-out errors, see docs/actuators.md).
    """

    def __init__(self, table: dict[str, np.ndarray], n_components: int = 2):
        for name in VARIABLES:
            if name not in table:
                raise HingelineError(f"motor catalog: missing variable {name!r}")
        z = np.log(np.column_stack([np.asarray(table[v], float) for v in VARIABLES]))
        if not np.all(np.isfinite(z)):
            raise HingelineError("motor catalog: every value must be a positive number")
        if not 1 <= n_components <= len(_INPUTS):
            raise HingelineError(f"n_components: expected 1..{len(_INPUTS)}, got {n_components}")
        self.n_components = int(n_components)
        self._zmin = z.min(axis=0)
        self._zmax = z.max(axis=0)
        self._mu = z.mean(axis=0)
        self._sd = z.std(axis=0)
        zs = (z - self._mu) / self._sd
        _, self.singular_values, vt = np.linalg.svd(zs, full_matrices=False)
        self._v = vt[: self.n_components].T  # (n_var, k) loadings
        self._table = {v: np.asarray(table[v], float) for v in VARIABLES}

    @classmethod
    @cache
    def default(cls) -> MotorEstimator:
        """The estimator fitted on the packaged Parvex NX catalog (cached)."""
        return cls(catalog_table())

    @property
    def catalog_range(self) -> dict[str, tuple[float, float]]:
        """``{input: (min, max)}`` over the fitted catalog."""
        return {
            v: (float(math.exp(self._zmin[i])), float(math.exp(self._zmax[i])))
            for i, v in enumerate(_INPUTS)
        }

    def estimate(
        self,
        torque_max_Nm: float,
        speed_max_rad_s: float,
        power_max_W: float | None = None,
    ) -> MotorEstimate:
        """Estimate a motor (400 V winding) for max torque, max speed and max power.

        Parameters
        ----------
        torque_max_Nm, speed_max_rad_s : float
            Required peak torque [N·m] and max (no-load) speed [rad/s], > 0.
        power_max_W : float, optional
            Required max power [W]; default ``0.7 T_max ω_max``.

        Returns
        -------
        MotorEstimate
            Outputs from ``ẑ_out = V_k[out] V_k[in]⁺ ẑ_in`` (log variables). A query
            outside the catalog range of any input raises a ``SizingWarning`` naming it
            (and sets ``extrapolated``): the power laws still hold approximately but are
            not backed by data there.
        """
        t = check_positive("torque_max_Nm", torque_max_Nm)
        w = check_positive("speed_max_rad_s", speed_max_rad_s)
        p = POWER_FACTOR * t * w if power_max_W is None else check_positive(
            "power_max_W", power_max_W
        )
        zin = np.log([t, w, p])
        outside = []
        for i, name in enumerate(_INPUTS):
            if zin[i] < self._zmin[i] - 1e-9 or zin[i] > self._zmax[i] + 1e-9:
                lo, hi = math.exp(self._zmin[i]), math.exp(self._zmax[i])
                outside.append(f"{name}={math.exp(zin[i]):.4g} outside [{lo:.4g}, {hi:.4g}]")
        if outside:
            warnings.warn(
                "MotorEstimator: extrapolating beyond the motor catalog ("
                + "; ".join(outside)
                + "): the estimate follows the catalog's power laws, not data",
                SizingWarning,
                stacklevel=2,
            )
        zout = self._predict(zin)
        vals = np.exp(zout)
        kw = {name: float(vals[len(_INPUTS) + j]) for j, name in enumerate(_OUTPUTS)}
        return MotorEstimate(
            torque_max_Nm=t, speed_max_rad_s=w, power_max_W=p, extrapolated=bool(outside), **kw
        )

    def _predict(self, zin: np.ndarray) -> np.ndarray:
        """All log variables from the log inputs (min-norm least-squares scores)."""
        n_in = len(_INPUTS)
        zs_in = (zin - self._mu[:n_in]) / self._sd[:n_in]
        a = self._v[:n_in]  # (n_in, k)
        scores, *_ = np.linalg.lstsq(a, zs_in, rcond=1e-6)
        return self._mu + self._sd * (self._v @ scores)


def leave_one_out(n_components: int = 2) -> dict[str, np.ndarray]:
    """Leave-one-out relative errors of the default catalog model, per output.

    Each motor is removed, the model refitted on the others and queried with the removed
    motor's three inputs. Returns ``{output: |estimate/actual − 1|}`` (one value per motor)
    and ``"model"`` (names).
    """
    table = catalog_table()
    n = len(table["model"])
    err = {o: np.empty(n) for o in _OUTPUTS}
    for i in range(n):
        keep = np.arange(n) != i
        est = MotorEstimator({v: table[v][keep] for v in VARIABLES}, n_components)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SizingWarning)
            m = est.estimate(*(table[v][i] for v in _INPUTS))
        for o in _OUTPUTS:
            err[o][i] = abs(getattr(m, o) / table[o][i] - 1.0)
    err["model"] = table["model"]
    return err


def leave_one_out_report(n_components: int = 2) -> str:
    """Median and worst leave-one-out error per output, as printable text."""
    err = leave_one_out(n_components)
    lines = [f"Motor estimator leave-one-out errors ({len(err['model'])} motors, "
             f"{n_components} components)", f"{'output':28s} {'median':>8s} {'worst':>8s}"]
    for o in _OUTPUTS:
        lines.append(f"{o:28s} {100 * np.median(err[o]):7.1f}% {100 * np.max(err[o]):7.1f}%")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover - a printed report, not a test
    for k in (1, 2, 3):
        print(leave_one_out_report(k))
        print()
