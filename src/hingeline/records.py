"""Flight records: the log schema, the typed flight summary and :class:`Flight`.

Co-simulation (:mod:`hingeline.cosim`) and replay (:mod:`hingeline.replay`) both produce
these; neither imports the other for them. A flight's output directory holds
``log.parquet`` (:data:`LOG_NAME`, columns :func:`log_columns`, see ``docs/logs.md``) and
``summary.json`` (:data:`SUMMARY_NAME`, :meth:`Summary.to_dict`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING

from .logs import LOG_NAME, SUMMARY_NAME, MemoryLog, atomic_write_json
from .surfaces import SURFACE_IDS
from .units import FT_TO_M, LB_TO_KG, PSF_TO_PA, RANKINE_TO_K

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["LOG_NAME", "SOURCE_FIELDS", "STATE", "STATE_COLUMNS", "SUMMARY_NAME", "SUPPLY_FIELDS",
           "SURFACE_FIELDS", "BatterySummary", "Envelope", "FailureEffect", "Flight", "FmuInfo",
           "ReplayInfo", "SourceSummary", "Summary", "SurfaceSummary", "log_columns"]

# Flight-state columns: (log name, JSBSim property, factor to SI).
STATE_COLUMNS: tuple[tuple[str, str, float], ...] = (
    ("alt_m", "position/h-sl-ft", FT_TO_M),
    ("mach", "velocities/mach", 1.0),
    ("qbar_Pa", "aero/qbar-psf", PSF_TO_PA),
    ("T_atm_K", "atmosphere/T-R", RANKINE_TO_K),
    ("nz_g", "accelerations/Nz", 1.0),
    ("alpha_rad", "aero/alpha-rad", 1.0),
    ("beta_rad", "aero/beta-rad", 1.0),
    ("p_rad_s", "velocities/p-rad_sec", 1.0),
    ("q_rad_s", "velocities/q-rad_sec", 1.0),
    ("r_rad_s", "velocities/r-rad_sec", 1.0),
    ("phi_rad", "attitude/phi-rad", 1.0),
    ("theta_rad", "attitude/theta-rad", 1.0),
    ("psi_rad", "attitude/psi-rad", 1.0),
    ("tas_m_s", "velocities/vt-fps", FT_TO_M),
    ("mass_kg", "inertia/weight-lbs", LB_TO_KG),
    ("alt_agl_m", "position/h-agl-ft", FT_TO_M),
)
#: Index of each flight-state column in :data:`STATE_COLUMNS` (``sv[STATE["mach"]]``).
STATE: dict[str, int] = {c[0]: i for i, c in enumerate(STATE_COLUMNS)}
SURFACE_FIELDS: tuple[str, ...] = (
    "cmd_rad", "pos_rad", "hinge_moment_Nm", "force_N", "speed_m_s", "power_in_W",
    "power_out_W", "power_loss_W", "temperature_K", "flow_m3_s", "dc_power_W",
    "winding_K", "oil_K", "sys1_flow_m3_s", "sys2_flow_m3_s",
    # dual-channel EMA/EHA (NaN for one channel or no motor): per-channel DC power and winding,
    # the fight force between the channels
    "ch1_power_W", "ch2_power_W", "ch1_winding_K", "ch2_winding_K", "fight_N",
)
SUPPLY_FIELDS: tuple[str, ...] = (
    "shaft_power_W", "loss_W", "flow_m3_s", "bus_current_A", "hydraulic_power_W",
    "electric_power_W", "pump_loss_W", "generator_loss_W", "gearbox_loss_W",
    "sys1_pressure_Pa", "sys2_pressure_Pa",
)


#: Supply-source columns, the last of the log (docs/failures.md): ``source`` 0 main, 1
#: auxiliary, 2 emergency; the battery in the loop (NaN while none is); the air-turbine shaft
#: power of the auxiliary gearbox and the battery's terminal power (0 on the main supply,
#: where ``shaft_power_W`` is the engine power take-off's).
SOURCE_FIELDS: tuple[str, ...] = (
    "source", "battery_soc", "battery_V", "battery_current_A", "aux_shaft_power_W", "battery_power_W",
)
#: Their values on the main supply (what every intact frame logs).
SOURCE_MAIN = (0.0, float("nan"), float("nan"), float("nan"), 0.0, 0.0)


def log_columns() -> list[str]:
    """The log schema, in column order (see ``docs/logs.md``)."""
    cols = ["time_s"] + [c[0] for c in STATE_COLUMNS] + ["T_bay_K"]
    for f in SURFACE_FIELDS:
        cols += [f"{sid}.{f}" for sid in SURFACE_IDS]
    cols += [f"supply.{f}" for f in SUPPLY_FIELDS]
    cols += [f"supply.{f}" for f in SOURCE_FIELDS]
    return cols


@dataclass(frozen=True)
class SurfaceSummary:
    """One actuator over a flight: peaks (of magnitudes; ``P_in`` of its positive part),
    energies ``E = Σ P Δt`` and the hottest temperature."""

    force_peak_N: float
    hinge_moment_peak_Nm: float
    speed_peak_m_s: float
    power_in_peak_W: float | None  # None: an FMU actuator that does not output it
    energy_in_J: float | None
    energy_out_J: float
    energy_loss_J: float | None
    temperature_max_K: float | None


#: :class:`SurfaceSummary` fields in order: the rows of a producer's statistics array.
SURFACE_STATS = tuple(f.name for f in fields(SurfaceSummary))


@dataclass(frozen=True)
class Envelope:
    """Range of the flight state reached (``None`` where nothing was seen)."""

    alt_min_m: float | None = None
    alt_max_m: float | None = None
    mach_min: float | None = None
    mach_max: float | None = None
    qbar_max_Pa: float | None = None
    nz_min_g: float | None = None
    nz_max_g: float | None = None


@dataclass(frozen=True)
class FmuInfo:
    """The FMU that flew a surface (see docs/fmi.md)."""

    file: str
    sha256: str
    fmi_version: str
    outputs: tuple[str, ...]
    substeps: int


@dataclass(frozen=True)
class ReplayInfo:
    """How a replayed flight was made (only in a replay's summary)."""

    source: str
    drive: str
    start_s: float | None
    resampled: bool
    bay_temperature: str
    plant_wall_s: float
    substep_s: float | None
    realtime_factor: float | None


@dataclass(frozen=True)
class FailureEffect:
    """A failure as flown (docs/failures.md) and what it degraded.

    ``at_s`` is the time asked for, ``applied_s`` the frame boundary it was applied at
    (``None``: the flight ended before it). The rod-speed peaks per surface
    (``SURFACE_IDS`` order) are those of the window before it (since the plant engaged or
    the previous failure) and after it (until the next failure or the end); the minimum
    supply pressure is over the window after it (``None`` without SHA). Battery figures
    are in :attr:`Summary.supply`.
    """

    kind: str
    target: str | None
    at_s: float
    applied_s: float | None
    speed_peak_before_m_s: tuple[float, ...] = ()
    speed_peak_after_m_s: tuple[float, ...] = ()
    supply_pressure_min_Pa: float | None = None

    @property
    def speed_ratio_min(self) -> float | None:
        """Lowest ratio over the surfaces that moved before it of the rod-speed peak after
        it to the one before (0: a surface that stopped; ``None``: not flown)."""
        r = [a / b for a, b in zip(self.speed_peak_after_m_s, self.speed_peak_before_m_s, strict=True) if b > 0]
        return min(r) if r else None


@dataclass(frozen=True)
class BatterySummary:
    """An emergency battery flown in the loop: its cells, where it ended, its energies
    (chemical ``∫U_oc I dt`` = terminal ``∫U I dt`` + internal loss ``∫R I² dt``)."""

    name: str
    n_series: int
    n_parallel: int
    soc_end: float
    voltage_min_V: float
    current_peak_A: float
    chemical_energy_J: float
    terminal_energy_J: float
    loss_J: float


@dataclass(frozen=True)
class SourceSummary:
    """The supply sources of a flight with a ``pto`` failure (docs/failures.md): the source
    at the end (0 main, 1 auxiliary, 2 emergency), when each took over, the energy each gave
    after the power take-off was lost — air turbine (shaft), pumps (hydraulic, the
    auxiliary and emergency pumps), accumulators and lines (hydraulic) — and the batteries."""

    source_end: int
    pto_lost_s: float | None
    auxiliary_on_s: float | None
    emergency_s: float | None
    auxiliary_energy_J: float
    pump_energy_J: float
    accumulator_energy_J: float
    batteries: tuple[BatterySummary, ...] = ()
    basis: str = ""


@dataclass(frozen=True)
class Summary:
    """A flight's figures (``summary.json``): identification, status, supply totals and
    peaks, actuator energies, the envelope reached and each surface's figures."""

    script: str
    architecture: str
    technologies: tuple[str, ...]         # SURFACE_IDS order
    status: str
    message: str
    duration_s: float
    end_time_s: float
    frames: int
    dt_s: float
    wall_time_s: float
    shaft_power_peak_W: float
    shaft_power_mean_W: float
    shaft_energy_J: float
    supply_loss_energy_J: float
    actuator_in_energy_J: float
    actuator_out_energy_J: float
    actuator_loss_energy_J: float
    actuator_kinetic_start_J: float
    actuator_kinetic_end_J: float
    flow_peak_m3_s: float
    bus_current_peak_A: float
    envelope: Envelope
    surfaces: tuple[SurfaceSummary, ...]  # SURFACE_IDS order
    plant_engaged_s: float | None = None
    replay: ReplayInfo | None = None
    fmus: tuple[tuple[str, FmuInfo], ...] = ()  # (surface id, FMU) of the surfaces FMUs flew
    failures: tuple[FailureEffect, ...] = ()  # in the order they happened
    sources: SourceSummary | None = None  # with a pto failure
    flow_systems_peak_m3_s: tuple[float, float] = (0.0, 0.0)  # hydraulic system 1, 2 (every frame)
    # energy in the hydraulic systems' accumulators and lines when the plant engaged / at the end
    hydraulic_stored_start_J: float = 0.0
    hydraulic_stored_end_J: float = 0.0

    @classmethod
    def build(cls, *, script: str, architecture: str, technologies: Sequence[str], status: str,
              message: str, frames: int, dt_s: float, end_time_s: float, wall_time_s: float,
              shaft_energy_J: float, supply_loss_energy_J: float, shaft_power_peak_W: float,
              flow_peak_m3_s: float, bus_current_peak_A: float, surface_stats,
              envelope: Envelope, kinetic_start_J: float = 0.0, kinetic_end_J: float = 0.0,
              plant_engaged_s: float | None = None, replay: ReplayInfo | None = None,
              failures: Sequence[FailureEffect] = (), sources: SourceSummary | None = None,
              flow_systems_peak_m3_s=(0.0, 0.0), hydraulic_stored_start_J: float = 0.0,
              hydraulic_stored_end_J: float = 0.0) -> Summary:
        """The one summary builder: ``surface_stats`` is an ``(8, n)`` array of the
        :data:`SURFACE_STATS` rows per surface; the duration is ``frames · dt``, the mean
        shaft power ``E_shaft / duration`` and the actuator energies sums over surfaces."""
        dur = float(frames * dt_s)
        surf = tuple(SurfaceSummary(*(float(surface_stats[k][i]) for k in range(len(SURFACE_STATS))))
                     for i in range(len(SURFACE_IDS)))
        return cls(
            script=script, architecture=architecture, technologies=tuple(technologies),
            status=status, message=message, duration_s=dur, end_time_s=float(end_time_s),
            frames=int(frames), dt_s=float(dt_s), wall_time_s=float(wall_time_s),
            shaft_power_peak_W=float(shaft_power_peak_W),
            shaft_power_mean_W=float(shaft_energy_J / dur) if dur > 0 else 0.0,
            shaft_energy_J=float(shaft_energy_J), supply_loss_energy_J=float(supply_loss_energy_J),
            actuator_in_energy_J=float(sum(s.energy_in_J for s in surf)),
            actuator_out_energy_J=float(sum(s.energy_out_J for s in surf)),
            actuator_loss_energy_J=float(sum(s.energy_loss_J for s in surf)),
            actuator_kinetic_start_J=float(kinetic_start_J), actuator_kinetic_end_J=float(kinetic_end_J),
            flow_peak_m3_s=float(flow_peak_m3_s), bus_current_peak_A=float(bus_current_peak_A),
            envelope=envelope, surfaces=surf, plant_engaged_s=plant_engaged_s, replay=replay,
            failures=tuple(failures), sources=sources,
            flow_systems_peak_m3_s=tuple(float(q) for q in flow_systems_peak_m3_s),
            hydraulic_stored_start_J=float(hydraulic_stored_start_J),
            hydraulic_stored_end_J=float(hydraulic_stored_end_J))

    def surface(self, sid: str) -> SurfaceSummary:
        """The figures of one surface id."""
        return self.surfaces[SURFACE_IDS.index(sid)]

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_dict(self) -> dict:
        """The ``summary.json`` form (surfaces and technologies keyed by surface id)."""
        d = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "technologies":
                v = dict(zip(SURFACE_IDS, v, strict=True))
            elif f.name == "surfaces":
                v = {sid: _asdict(s) for sid, s in zip(SURFACE_IDS, v, strict=True)}
            elif f.name == "sources":
                if v is None:
                    continue
                v = {**_asdict(v), "batteries": [_asdict(b) for b in v.batteries]}
            elif f.name in ("envelope", "replay"):
                if v is None:
                    continue
                v = _asdict(v)
            elif f.name == "flow_systems_peak_m3_s":
                if not any(v):  # no hydraulic system
                    continue
                v = list(v)
            elif f.name.startswith("hydraulic_stored_") and not self.flow_systems_peak_m3_s[0]:
                continue
            elif f.name == "fmus":
                if not v:
                    continue
                v = {sid: {**_asdict(i), "outputs": list(i.outputs)} for sid, i in v}
            elif f.name == "failures":
                if not v:
                    continue
                v = [{**_asdict(e), "speed_peak_before_m_s": _by_surface(e.speed_peak_before_m_s),
                      "speed_peak_after_m_s": _by_surface(e.speed_peak_after_m_s)} for e in v]
            d[f.name] = v
        return d

    @classmethod
    def from_dict(cls, d: Mapping) -> Summary:
        """The summary of a ``summary.json`` mapping."""
        kw = {f.name: d[f.name] for f in fields(cls) if f.name in d}
        kw["technologies"] = tuple(d["technologies"][sid] for sid in SURFACE_IDS)
        kw["surfaces"] = tuple(SurfaceSummary(**d["surfaces"][sid]) for sid in SURFACE_IDS)
        kw["envelope"] = Envelope(**d["envelope"])
        kw["replay"] = ReplayInfo(**d["replay"]) if d.get("replay") else None
        if "flow_systems_peak_m3_s" in d:
            kw["flow_systems_peak_m3_s"] = tuple(float(q) for q in d["flow_systems_peak_m3_s"])
        kw["fmus"] = tuple((sid, FmuInfo(**{**i, "outputs": tuple(i["outputs"])}))
                           for sid, i in (d.get("fmus") or {}).items())
        kw["failures"] = tuple(
            FailureEffect(**{**e, "speed_peak_before_m_s": _from_surface(e["speed_peak_before_m_s"]),
                             "speed_peak_after_m_s": _from_surface(e["speed_peak_after_m_s"])})
            for e in d.get("failures") or ())
        src = d.get("sources")
        kw["sources"] = (SourceSummary(**{**src, "batteries": tuple(BatterySummary(**b) for b in src["batteries"])})
                         if src else None)
        return cls(**kw)

    def write(self, out_dir) -> Path:
        """Write ``DIR/summary.json`` atomically."""
        p = Path(out_dir) / SUMMARY_NAME
        atomic_write_json(p, self.to_dict())
        return p

    @classmethod
    def read(cls, path) -> Summary:
        """Read a ``summary.json`` (or the one in a run directory)."""
        p = Path(path)
        p = p / SUMMARY_NAME if p.is_dir() else p
        return cls.from_dict(json.loads(p.read_text()))


def _by_surface(values) -> dict | None:
    return dict(zip(SURFACE_IDS, values, strict=True)) if values else None


def _from_surface(d) -> tuple:
    return tuple(d[sid] for sid in SURFACE_IDS) if d else ()


def _asdict(obj) -> dict:
    return {f.name: getattr(obj, f.name) for f in fields(obj)}


@dataclass
class Flight:
    """The result of one flight: its log, summary and status.

    With an output directory the log stays on disk until :attr:`log` is first read, so a
    long mission never has to fit in memory; without, its rows become a DataFrame then.
    """

    script: str
    architecture: str
    status: str
    message: str
    summary: Summary
    _log: pd.DataFrame | MemoryLog | None = field(default=None, repr=False)
    out_dir: Path | None = None

    @property
    def log(self) -> pd.DataFrame:
        if isinstance(self._log, MemoryLog):
            self._log = self._log.frame()
        elif self._log is None and self.out_dir is not None:
            from .logs import read_log

            self._log = read_log(self.out_dir)
        return self._log

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def log_file(out_dir) -> Path:
    """A run directory's log file."""
    return Path(out_dir) / LOG_NAME
