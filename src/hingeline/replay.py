"""Open-loop replay of a recorded flight through another actuation design, without JSBSim.

A recording (a ``log.parquet`` of ``hingeline run``, or a user CSV with time, altitude,
Mach and per surface the command or position and the hinge moment) is replayed through
the actuator plant, supply chain and bay-temperature model of any architecture:

* the plant is driven by the recorded **commands** ``x_cmd = x(δ_cmd)`` (or, if a CSV has
  no commands, by the recorded positions) against the recorded loads
  ``F = −H / (r cos(δ − δ_n))`` (crank linkage, :mod:`hingeline.linkage`),
  over the whole series in one compiled call (``Plant.simulate``);
* the supply chain (:mod:`hingeline.supply`) turns the summed SHA flow and EMA/EHA DC
  power into shaft power and losses, vectorised over the series;
* the bay temperature is the recorded ``T_bay_K`` when present (it depends only on the
  trajectory), otherwise :func:`bay_temperature_uniform` of the recorded
  ``T_atm_K`` (or ISA at the recorded altitude) and Mach.

Why commands, not positions: the control law's commands hardly depend on the actuator
(the aircraft flies nearly the same trajectory with any design that meets the 50 ms /
50 °/s spec), whereas the recorded positions already carry the recording design's lag:
driving the new design with them would apply an actuator lag twice. Replaying a design's
own flight with its commands and loads reproduces the closed-loop plant inputs frame for
frame, so the replay equals the co-simulation (up to the log rate). It stays open loop:
the loads are those the *recorded* surface motion produced; a design whose motion differs
much would have changed the loads and the trajectory (see ``docs/replay.md``).

The output has the schema of ``hingeline run`` (``log.parquet``, ``summary.json``).
Recordings are read by :mod:`hingeline.recording` (re-exported here).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from .errors import HingelineError
from .linkage import deflection_rad, rod_load_N, rod_position_m
from .logs import MemoryLog
from .recording import (
    Recording,
    read_recording,
    replay_columns,
)
from .records import (
    SOURCE_FIELDS,
    SOURCE_MAIN,
    SUPPLY_FIELDS,
    SURFACE_STATS,
    Envelope,
    Flight,
    ReplayInfo,
    Summary,
    log_columns,
)
from .replay_figure import FIGURE_SURFACES as _FIGURE_SURFACES
from .replay_figure import draw_comparison, start_drawing
from .surfaces import SURFACE_IDS, surfaces
from .technologies import BUILTINS, FMU

if TYPE_CHECKING:  # (pandas is imported where a table or a log is built, not to replay)
    import pandas as pd

DRIVES = ("auto", "cmd", "pos")
#: Files of a replay through several designs.
COMPARISON_TABLE_NAME = "comparison.csv"
COMPARISON_FIGURE_NAME = "comparison.png"
#: Plant sub-step of ``--fast`` replays [s]: 4 per 10 ms frame instead of the co-simulation's
#: 20 (``docs/replay.md`` gives its accuracy against the closed loop).
FAST_SUBSTEP_S = 2.5e-3


def _resolve_arch(spec):
    from .config import Architecture, ArchitectureSpec, architecture

    if isinstance(spec, Architecture | ArchitectureSpec):
        return architecture(spec)
    if isinstance(spec, tuple):
        return architecture(spec[0], config=spec[1])
    s = str(spec)
    base, _, cfg = s.partition(":")
    if cfg and base in BUILTINS:
        return architecture(base, config=cfg)
    return architecture(s)


def replay(recording, arch="eha", *, config=None, drive: str = "auto", out_dir=None,
           write_log: bool = True, start: str | float = "auto", dt_s: float | None = None,
           recompute_bay: bool = False, substep_s: float | None = None):
    """Replay a recording through an architecture's plant, supply and thermal models.

    Parameters
    ----------
    recording : Recording or path
        From :func:`read_recording`, or a path to read.
    arch : str, path or Architecture
        ``sha``/``ema``/``eha``/``ideal``, a TOML file, ``eha:option2.toml`` or an
        Architecture.
    config : path or mapping, optional
        Configuration on top of ``arch``.
    drive : {"auto", "cmd", "pos"}
        Plant command: recorded commands (``auto`` when present) or positions.
    out_dir : path, optional
        Write ``log.parquet`` (if ``write_log``) and ``summary.json`` there.
    write_log : bool
        Build the log (``Flight.log``; written with ``out_dir``). ``False`` computes only
        the summary, the fastest way to iterate designs.
    start : "auto" or float
        Time from which the plant runs (before it: ideal actuators on the recorded
        positions, as in ``hingeline run``). ``auto``: where the recorded flight's plant
        engaged (first row with actuator losses), else the first row.
    dt_s : float, optional
        Resample the recording (when given a path).
    recompute_bay : bool
        Compute the bay temperature from T_atm and Mach even if the log has ``T_bay_K``.
    substep_s : float, optional
        Plant sub-step (default: the plant's own, 0.5 ms, as in the co-simulation).
        Coarser is faster but less accurate for EMA/EHA energies (see ``docs/replay.md``).

    Returns
    -------
    hingeline.records.Flight
        ``status`` ``"ok"``, or the recorded flight's own status when that was not ok (an
        interrupted log); ``summary`` with the keys of ``hingeline run`` plus ``replay``.

    Notes
    -----
    Per sample ``k`` (interval ``Δt``): through the crank linkage (:mod:`hingeline.linkage`)
    ``x_cmd,k = x(δ_cmd,k)``, ``F_k = −H_k / (r cos(δ − δ_n))`` at the recorded deflection
    ``H_k`` belongs to (row ``k−1`` once the plant flies, as in the co-simulation),
    plant outputs from ``Plant.simulate``; supply ``P_shaft = p_s ΣQ / (η_p η_gb) +
    ΣP_dc / (η_g η_gb)``; energies ``E = Σ_k P_k Δt``. Before the start row the surfaces
    move on the recorded positions with the ideal kinematics ``v = Δx(δ) / Δt``,
    ``P_out = F v`` and no loss (what the co-simulation logs there).
    """
    rec = recording if isinstance(recording, Recording) else read_recording(
        recording, dt_s=dt_s, columns=None if write_log else ())
    a = _resolve_arch(arch) if config is None else _resolve_arch((arch, config))
    return _replay_all(rec, [(a, out_dir)], drive=drive, write_log=write_log, start=start,
                       recompute_bay=recompute_bay, substep_s=substep_s)[0][0]


#: Points per curve of the comparison figure (the logs keep every sample).
_FIGURE_POINTS = 5000


class _Design:
    """One design's replay in progress: its actuators, totals, log writer and figure curves."""

    def __init__(self, rec: Recording, a, out_dir, drive, start, substep_s, write_log, figure_step):
        self.a, self.out_dir = a, out_dir
        self.k0 = _start_index(rec, rec.time_s, start)  # (checks --start for every design)
        if a.is_ideal:
            self.k0 = rec.n_rows
        self.acts = _Actuators(rec, a, drive, self.k0, substep_s)
        self.acc = _Totals(len(SURFACE_IDS))
        self.writer = None
        if write_log:
            from .logs import ChunkedLogWriter

            # In chunks, one row group each: a replayed mission never has to fit in memory.
            # Columns an FMU actuator does not provide are left out (docs/fmi.md).
            absent = set(self.acts.fmus.absent_columns()) if self.acts.fmus is not None else set()
            self.keep = [i for i, c in enumerate(log_columns()) if c not in absent]
            self.writer = ChunkedLogWriter([log_columns()[i] for i in self.keep], out_dir,
                                           chunk_rows=1)  # blocks go in whole
        self.figure_step = figure_step
        self.curves: list[np.ndarray] = []

    def chunk(self, k, d, alt, t_bay, dt, inp: _Inputs):
        logged = self.writer is not None
        per_surface = self.acts.chunk(k, d, t_bay, inp, logged)
        sup = _supply(per_surface, self.a, logged)
        self.acc.add(d, per_surface, sup, dt)
        if self.writer is not None:
            cols = _log_columns(d, alt, t_bay, per_surface, sup)
            self.writer.append_columns([cols[i] for i in self.keep])
        if self.figure_step:
            rows = np.arange((-k) % self.figure_step, len(alt), self.figure_step)
            temps = per_surface["temperature_K"][rows][:, [SURFACE_IDS.index(s) for s in _FIGURE_SURFACES]]
            self.curves.append(np.column_stack([temps, sup["shaft_power_W"][rows]]))

    def finish(self, rec: Recording, drive: str, substep_s, bay_recomputed: bool) -> _Result:
        """The design's summary (its wall time still 0), log and figure curves."""
        k0, n, t = self.k0, rec.n_rows, rec.time_s
        info = ReplayInfo(
            source=rec.source, drive=drive, start_s=float(t[k0]) if k0 < n else None,
            resampled=bool(rec.resampled), bay_temperature="recomputed" if bay_recomputed else "recorded",
            plant_wall_s=float(self.acts.wall_s), substep_s=float(substep_s) if substep_s is not None else None,
            realtime_factor=float(rec.duration_s / self.acts.wall_s) if self.acts.wall_s > 0 else None)
        summary = self.acc.summary(rec, self.a, self.acts.kinetic_end_J, info, float(t[k0]) if k0 < n else None)
        if self.acts.fmus is not None:
            self.acts.plant.close()
            summary = self.acts.fmus.fix_summary(summary)
        log = self.writer.close() if self.writer is not None else None
        return _Result(summary, log, np.concatenate(self.curves) if self.figure_step else None)


@dataclasses.dataclass(frozen=True)
class _Result:
    """What one design's replay hands back (from a worker process: pickled)."""

    summary: Summary
    log: pd.DataFrame | None
    curves: np.ndarray | None


def _replay_all(rec: Recording, designs, *, drive="auto", write_log=True, start="auto",
                recompute_bay=False, substep_s=None, figure=False, jobs=1):
    """Replay ``rec`` through ``designs`` [(Architecture, out_dir or None)]: a streamed pass
    over the recording (each chunk read once, then through every design's plant) — one
    pass for all designs, or with ``jobs > 1`` one per group of designs, each group in a
    forked worker process (:func:`_jobs`; the results are those of the single pass, bit for
    bit).

    Returns ``(flights, figure curves)``; the curves (``figure=True``) are, decimated to
    about :data:`_FIGURE_POINTS` rows, the time, the bay temperature and per design the
    temperatures of :data:`_FIGURE_SURFACES` and the shaft power.
    """
    t_wall = time.perf_counter()
    drive = _drive(rec, drive)
    t, n = rec.time_s, rec.n_rows
    if substep_s is not None and not 0.0 < float(substep_s) <= rec.dt_s * (1.0 + 1e-9):
        raise HingelineError(f"replay: substep: expected > 0 and at most the recording's interval "
                             f"{rec.dt_s:g} s, got {substep_s:g} s")
    from .plausibility import check_summary

    for _ in designs:
        _start_index(rec, t, start)  # --start checked before any design replays
    bay_recomputed = recompute_bay or "T_bay_K" not in rec.columns
    step = max(1, n // _FIGURE_POINTS) if figure else 0

    def replay_group(group: Sequence[int]):
        runs = [_Design(rec, *designs[i], drive, start, substep_s, write_log, step) for i in group]
        bay_curve = _stream(rec, runs, drive, write_log, bay_recomputed, step)
        return bay_curve, [r.finish(rec, drive, substep_s, bay_recomputed) for r in runs]

    n_jobs = _jobs(jobs, [a for a, _ in designs])
    if n_jobs > 1:
        from .forked import run_forked

        groups = _groups(_load_kernels(rec, designs, substep_s), n_jobs)  # (loaded once here, not per worker)
        parts = run_forked(replay_group, groups)
    else:
        groups = [list(range(len(designs)))]
        parts = [replay_group(groups[0])]
    results: list = [None] * len(designs)
    for g, (_, res) in zip(groups, parts, strict=True):
        for i, r in zip(g, res, strict=True):
            results[i] = r
    flights = []
    # Wall time: the replay's, divided among the designs it served.
    wall = float(time.perf_counter() - t_wall) / len(designs)
    for (a, out_dir), r in zip(designs, results, strict=True):
        summary = dataclasses.replace(r.summary, wall_time_s=wall)
        check_summary(summary)
        if out_dir is not None:
            Path(out_dir).mkdir(parents=True, exist_ok=True)
            summary.write(out_dir)
        on_disk = out_dir is not None and write_log
        flights.append(Flight(rec.script, a.name, summary.status, summary.message, summary,
                              r.log if r.log is not None else (None if on_disk else _NO_LOG),
                              Path(out_dir) if out_dir is not None else None))
    curves = None
    if step:
        curves = {"time_s": t[::step], "T_bay_K": parts[0][0], "designs": [r.curves for r in results]}
    return flights, curves


#: The log of a design replayed without one (an empty DataFrame when read).
_NO_LOG = MemoryLog(np.empty((0, 0)), (), ())


class _Shared(tuple):
    """The flights on a comparison table's ``attrs``: pandas deep-copies ``attrs`` into
    every table derived from it (a column, ``head()``, a format), and with the designs'
    logs in memory that took 0.9 s per operation; derived tables share these instead."""

    def __deepcopy__(self, memo):
        return self


def _stream(rec: Recording, runs: list[_Design], drive: str, write_log: bool, bay_recomputed: bool,
            step: int) -> np.ndarray | None:
    """One pass over the recording through ``runs``; the bay temperature's figure curve."""
    bay = _Bay(rec.dt_s, bay_recomputed)
    # (the recorded losses and engagement flag served read_recording to find the engagement)
    want = set(replay_columns(rec.columns)) - {"plant_engaged", *(f"{s}.power_loss_W" for s in SURFACE_IDS)}
    if write_log:
        want |= {c for c in log_columns() if c in rec.columns}
    bay_curve = []
    inputs = _RecordedInputs(rec, drive)
    for k, d in rec.arrays([c for c in rec.columns if c in want]):
        alt = np.asarray(d["alt_m"], dtype=float)
        t_bay = bay.chunk(d, alt)
        inp = inputs.chunk(k, d)  # what every design reads of the chunk, computed once
        for r in runs:
            r.chunk(k, d, alt, t_bay, rec.dt_s, inp)
        if step:
            bay_curve.append(t_bay[(-k) % step::step].copy())  # (a view would keep the chunk)
    return np.concatenate(bay_curve) if step else None


def _jobs(jobs, archs) -> int:
    """Worker processes for a replay: ``jobs`` (None: one per usable CPU), at most one per
    design; 1 (this process) when forking is unsafe here (:func:`hingeline.forked.can_fork`)
    or a design flies FMUs (their shared libraries stay in the process that loaded them)."""
    from .forked import can_fork, usable_cpus

    want = usable_cpus() if jobs is None else int(jobs)
    if want < 1:
        raise HingelineError(f"replay: jobs: expected >= 1, got {jobs}")
    want = min(want, len(archs))
    if want < 2 or not can_fork() or any(FMU in a.technologies for a in archs):
        return 1
    return want


def _groups(costs: Sequence[float], jobs: int) -> list[list[int]]:
    """The designs (their plants' ``costs``) dealt to ``jobs`` groups: the costliest first,
    each to the group with the least so far, on a tie the one with fewer designs."""
    load = [0.0] * min(jobs, len(costs))
    groups: list[list[int]] = [[] for _ in load]
    for i in sorted(range(len(costs)), key=lambda i: -costs[i]):
        g = min(range(len(load)), key=lambda g: (load[g], len(groups[g])))
        groups[g].append(i)
        load[g] += costs[i]
    return [sorted(g) for g in groups if g]


#: Frames at rest each design's plant flies before the workers are forked: its cost per
#: frame, which deals the designs to the workers (≈ 1 ms for an SHA).
_PROBE_FRAMES = 500


def _load_kernels(rec: Recording, designs, substep_s) -> list[float]:
    """Load the compiled plant and summary kernels (numba's target and cache) in this
    process before forking, so that every worker inherits them instead of loading its own;
    return each design's plant cost (wall time of :data:`_PROBE_FRAMES` frames at rest, best
    of 3)."""
    from .actuators import Plant

    nsurf = len(SURFACE_IDS)
    z = np.zeros((_PROBE_FRAMES, nsurf))
    t_amb = np.full((_PROBE_FRAMES, 1), 288.15)
    costs = []
    for a, _ in designs:
        if a.is_ideal:
            costs.append(0.0)
            continue
        p = Plant(list(a.designs), stops_m=[s.travel_m for s in surfaces()], hydraulic=a.hydraulic)
        p.simulate(rec.dt_s, z[:1], z[:1], t_amb[:1], substep_s=substep_s)  # (the first call loads)
        best = math.inf
        for _ in range(3):  # (the best of 3: a busy machine's noise)
            t0 = time.perf_counter()
            p.simulate(rec.dt_s, z, z, t_amb, substep_s=substep_s)
            best = min(best, time.perf_counter() - t0)
        costs.append(best)
    z = np.zeros((1, nsurf))
    _surface_stats(np.zeros((len(SURFACE_STATS), nsurf)), z, z, z, z, z, z, z)
    _supply_totals(np.zeros(5), *(np.zeros(1),) * 4)
    return costs


def _drive(rec: Recording, drive: str) -> str:
    if drive not in DRIVES:
        raise HingelineError(f"replay: drive: expected one of {', '.join(DRIVES)}, got {drive!r}")
    if drive == "auto":
        drive = "cmd" if rec.has("cmd_rad") else "pos"
    if not rec.has(f"{drive}_rad"):
        raise HingelineError(f"replay: {Path(rec.source).name}: drive {drive!r} needs the column <id>.{drive}_rad for every surface")
    return drive


def _start_index(rec: Recording, t: np.ndarray, start) -> int:
    if start == "auto":
        k0 = rec.engage_row
    else:
        if not t[0] - rec.dt_s <= float(start) <= t[-1]:
            raise HingelineError(f"replay: start: {float(start):g} s is outside the recording "
                                 f"({t[0]:g} … {t[-1]:g} s)")
        k0 = int(np.searchsorted(t, float(start) - 1e-9))
    return min(max(k0, 0), len(t))


class _Inputs:
    """One chunk's recorded inputs as every design reads them (:class:`_RecordedInputs`)."""

    def __init__(self, hm, drv, cmd, pos_rec, pos_prev, x, x_drv, v_ideal):
        self.hm, self.drv, self.cmd, self.pos_rec = hm, drv, cmd, pos_rec
        self.pos_prev, self.x, self.x_drv, self._v_ideal = pos_prev, x, x_drv, v_ideal
        self._loads: dict[int, np.ndarray] = {}

    def load(self, j0: int, arm, neutral) -> np.ndarray:
        """Rod loads at the deflection each recorded hinge moment belongs to: the same row's
        on the built-in actuators (rows < ``j0``), the previous row's once the plant flies
        (the co-simulation computes H before the plant step). Crank linkage
        (:mod:`hingeline.linkage`): ``F = −H / (r cos(δ − δ_n))``."""
        if j0 not in self._loads:
            pos_h = self.pos_rec.copy()
            pos_h[j0:] = self.pos_prev[j0:]
            self._loads[j0] = rod_load_N(self.hm, pos_h, arm, neutral)
        return self._loads[j0]

    def v_ideal(self) -> np.ndarray:
        """The ideal phase's rod speeds (rows before the plant engages)."""
        return self._v_ideal()


class _RecordedInputs:
    """The recording's columns a design's actuators read, chunk by chunk, computed once for
    all designs (they depend on the recording and the surfaces' linkage only)."""

    def __init__(self, rec: Recording, drive: str):
        self.drive, self.dt = drive, rec.dt_s
        self.arm = np.array([s.arm_m for s in surfaces()])
        self.neutral = np.array([s.crank_neutral_rad for s in surfaces()])
        self.has_cmd, self.has_pos, self.has_speed = rec.has("cmd_rad"), rec.has("pos_rad"), rec.has("speed_m_s")
        self.prev_x = None  # last recorded position [m] of the previous chunk
        self.prev_pos = None  # and its deflection [rad]

    def chunk(self, k: int, d: dict) -> _Inputs:
        arm, neu = self.arm, self.neutral

        def mat(f):
            return np.column_stack([np.asarray(d[f"{s}.{f}"], dtype=float) for s in SURFACE_IDS])

        hm = mat("hinge_moment_Nm")
        drv = mat(f"{self.drive}_rad")
        cmd = mat("cmd_rad") if self.has_cmd else drv
        pos_rec = mat("pos_rad") if self.has_pos else cmd
        pos_prev = np.vstack([pos_rec[:1] if self.prev_pos is None else self.prev_pos[None, :],
                              pos_rec[:-1]])
        x = rod_position_m(pos_rec, arm, neu)
        x_drv = rod_position_m(drv, arm, neu)
        prev_x = self.prev_x

        def v_ideal():
            if self.has_speed:
                # The co-simulation's own ideal-phase speeds (exact, also on decimated logs).
                return mat("speed_m_s")
            v = np.zeros_like(x)
            v[1:] = np.diff(x, axis=0) / self.dt
            if prev_x is not None:
                v[0] = (x[0] - prev_x) / self.dt
            return v

        inp = _Inputs(hm, drv, cmd, pos_rec, pos_prev, x, x_drv, v_ideal)
        self.prev_x = x[-1].copy()  # (copies: a view would keep the chunk alive)
        self.prev_pos = pos_rec[-1].copy()
        return inp


class _Actuators:
    """Per-surface log fields, chunk by chunk: the ideal kinematics on the recorded
    positions before row ``k0``, the plant from it (its state carried from chunk to chunk,
    so the series is the one ``Plant.simulate`` of the whole would give)."""

    def __init__(self, rec: Recording, a, drive: str, k0: int, substep_s):
        self.k0, self.dt, self.substep_s = k0, rec.dt_s, substep_s
        self.arm = np.array([s.arm_m for s in surfaces()])
        self.neutral = np.array([s.crank_neutral_rad for s in surfaces()])
        self.plant = None
        self.fmus = None  # the FMU surfaces (fmi.flight.FmuSurfaces), if any
        self.wall_s = 0.0
        self.kinetic_end_J = 0.0
        self.prev_x = None  # last recorded position [m] of the previous chunk
        if k0 < rec.n_rows:
            from .actuators import Plant

            # The same end stops as the co-simulation (the surfaces' deflection limits).
            stops = [s.travel_m for s in surfaces()]
            if FMU in a.technologies:
                from .fmi.flight import FmuPlant

                self.plant = FmuPlant(a.designs, stops, hydraulic=a.hydraulic)
                self.fmus = self.plant.fmus
            else:
                self.plant = Plant(list(a.designs), stops_m=stops, hydraulic=a.hydraulic)

    def _engage(self, x0, load0, xc0, t_bay0, t0):
        """The co-simulation engages the plant at rest on the surface positions of the
        frame before (the ideal actuators' last positions)."""
        n = len(SURFACE_IDS)
        # One sample first, so that loading the compiled kernel is not timed as simulation.
        self.plant.simulate(self.dt, xc0[None, :], load0[None, :], np.array([[t_bay0]]), substep_s=self.substep_s)
        self.plant.reset(x_m=np.ascontiguousarray(x0), temp_K=np.full(n, t_bay0))
        if self.fmus is not None:
            self.plant.start_fmus(t0, x0, t_bay0, xc0, load0)

    def chunk(self, k: int, d: dict, t_bay: np.ndarray, inp: _Inputs, logged: bool = True) -> dict:
        """The chunk's per-surface fields (``pos_rad``, only logged, only when ``logged``)."""
        m, nsurf, arm, neu, k0 = len(t_bay), len(SURFACE_IDS), self.arm, self.neutral, self.k0
        j0 = min(max(k0 - k, 0), m)  # first plant row of this chunk
        load = inp.load(j0, arm, neu)
        x, x_drv = inp.x, inp.x_drv
        res = None
        if self.plant is not None and j0 < m:
            if k + j0 == k0:
                x0 = x[j0 - 1] if j0 > 0 else (self.prev_x if self.prev_x is not None else x[0])
                self._engage(x0, load[j0], x_drv[j0], t_bay[j0], float(d["time_s"][j0]))
            tp = time.perf_counter()
            res = self.plant.simulate(self.dt, np.ascontiguousarray(x_drv[j0:]), np.ascontiguousarray(load[j0:]),
                                      t_bay[j0:, None], substep_s=self.substep_s)
            self.wall_s += time.perf_counter() - tp
            if "kinetic_J" in res:
                self.kinetic_end_J = float(np.asarray(res["kinetic_J"])[-1].sum())
        if j0 == 0 and res is not None:
            fields = res
        else:
            # Ideal phase (rows < k0): kinematic speed from the recorded positions, no plant.
            v = inp.v_ideal()
            fields = {
                "x_m": x, "v_m_s": v, "force_N": load.copy(), "power_in_W": np.zeros_like(x),
                "power_out_W": load * v, "power_loss_W": np.zeros_like(x),
                "temp_K": np.repeat(t_bay[:, None], nsurf, axis=1),
                "flow_m3_s": np.zeros_like(x), "dc_power_W": np.zeros_like(x),
                # no winding, no oil node before the plant engages
                "winding_K": np.full_like(x, np.nan), "oil_K": np.full_like(x, np.nan),
                # nor a hydraulic system
                "flow1_m3_s": np.zeros_like(x), "flow2_m3_s": np.zeros_like(x),
                "pressure1_Pa": np.full_like(x, np.nan), "pressure2_Pa": np.full_like(x, np.nan),
                **{f: np.full_like(x, np.nan) for f in _CHANNEL_FIELDS},
            }
            if res is not None:
                fields = {f: a.copy() for f, a in fields.items()}  # (x, v are shared by the designs)
                for f in fields:
                    fields[f][j0:] = res[f]
        self.prev_x = x[-1].copy()
        return {
            "cmd_rad": inp.cmd, "pos_rad": deflection_rad(fields["x_m"], arm, neu) if logged else None,
            "hinge_moment_Nm": inp.hm,
            "force_N": fields["force_N"], "speed_m_s": fields["v_m_s"],
            "power_in_W": fields["power_in_W"], "power_out_W": fields["power_out_W"],
            "power_loss_W": fields["power_loss_W"], "temperature_K": fields["temp_K"],
            "flow_m3_s": fields["flow_m3_s"], "dc_power_W": fields["dc_power_W"],
            "winding_K": fields["winding_K"], "oil_K": fields["oil_K"],
            # flow from each hydraulic system, NaN where not hydraulic (no system pressure)
            "sys1_flow_m3_s": np.where(np.isfinite(fields["pressure1_Pa"]), fields["flow1_m3_s"], np.nan),
            "sys2_flow_m3_s": np.where(np.isfinite(fields["pressure1_Pa"]), fields["flow2_m3_s"], np.nan),
            "_pressure1_Pa": fields["pressure1_Pa"], "_pressure2_Pa": fields["pressure2_Pa"],
            **{f: fields[f] for f in _CHANNEL_FIELDS},
        }


#: Per-channel plant outputs of dual-channel drives, logged under their own names.
_CHANNEL_FIELDS = ("ch1_power_W", "ch2_power_W", "ch1_winding_K", "ch2_winding_K", "fight_N")


def _supply(per_surface: dict, a, logged: bool = True) -> dict:
    """The supply chain's log fields from the summed SHA flow and EMA/EHA DC power (the
    systems' pressures, only logged, only when ``logged``)."""
    from .supply import electric_supply, hydraulic_supply

    flow_tot = per_surface["flow_m3_s"].sum(axis=1)
    h = hydraulic_supply(flow_tot, a.hydraulic)
    e = electric_supply(per_surface["dc_power_W"].sum(axis=1), a.electric)
    sup = {
        "shaft_power_W": h["shaft_power_W"] + e["shaft_power_W"],
        "loss_W": h["loss_W"] + e["loss_W"],
        "flow_m3_s": flow_tot,
        "bus_current_A": e["bus_current_A"],
        "hydraulic_power_W": h["hydraulic_power_W"],
        "electric_power_W": e["electric_power_W"],
        "pump_loss_W": h["pump_loss_W"],
        "generator_loss_W": e["generator_loss_W"],
        "gearbox_loss_W": h["gearbox_loss_W"] + e["gearbox_loss_W"],
        "sys1_pressure_Pa": _first_finite(per_surface["_pressure1_Pa"]) if logged else None,
        "sys2_pressure_Pa": _first_finite(per_surface["_pressure2_Pa"]) if logged else None,
    }
    assert tuple(sup) == tuple(SUPPLY_FIELDS)
    return sup


_SOURCE_COLUMNS = {f"supply.{f}": v for f, v in zip(SOURCE_FIELDS, SOURCE_MAIN, strict=True)}


def _first_finite(a: np.ndarray) -> np.ndarray:
    """Per row, the first finite value across the surfaces (NaN if none): a system's
    pressure, reported by every SHA on it."""
    ok = np.isfinite(a)
    first = np.argmax(ok, axis=1)
    return np.where(ok.any(axis=1), a[np.arange(len(a)), first], np.nan)


def _log_columns(d: dict, alt, t_bay, per_surface: dict, sup: dict) -> list[np.ndarray]:
    """One chunk of the replayed flight's log, columns in the order of ``hingeline run``."""
    n = len(alt)
    cols = []
    for c in log_columns():
        if c == "T_bay_K":
            cols.append(t_bay)
        elif c in _SOURCE_COLUMNS:  # a replay flies the main supply
            cols.append(np.full(n, _SOURCE_COLUMNS[c]))
        elif c.startswith("supply."):
            cols.append(sup[c[len("supply."):]])
        elif "." in c:
            sid, f = c.split(".", 1)
            cols.append(per_surface[f][:, SURFACE_IDS.index(sid)])
        elif c in d:
            cols.append(np.asarray(d[c], dtype=float))
        elif c == "T_atm_K":
            cols.append(_t_atm(d, alt))
        else:
            cols.append(np.full(n, np.nan))  # not in the recording (user CSV)
    return cols


def _t_atm(d: dict, alt: np.ndarray) -> np.ndarray:
    if "T_atm_K" in d and np.isfinite(np.asarray(d["T_atm_K"], dtype=float)).all():
        return np.asarray(d["T_atm_K"], dtype=float)
    from .thermal import isa_temperature_K

    return np.asarray(isa_temperature_K(alt), dtype=float) * np.ones_like(alt)


class _Bay:
    """Bay temperature chunk by chunk: the recorded ``T_bay_K``, or the recursive filter of
    :func:`bay_temperature_uniform` continued across chunks."""

    def __init__(self, dt_s: float, recompute: bool):
        self.dt, self.recompute, self.last = dt_s, recompute, None

    def chunk(self, d: dict, alt) -> np.ndarray:
        if not self.recompute:
            return np.asarray(d["T_bay_K"], dtype=float)
        out = bay_temperature_uniform(self.dt, _t_atm(d, alt), np.asarray(d["mach"], dtype=float),
                                      prev_K=self.last)
        self.last = float(out[-1])
        return out


def bay_temperature_uniform(dt_s: float, T_atm_K, mach, T0_K=None, prev_K=None) -> np.ndarray:
    """Bay temperature of a uniformly sampled series, as a linear recursive filter.

    The model of :class:`hingeline.thermal.BayTemperature` (recovery temperature
    ``T_rec = T_atm (1 + 0.2 r M²)`` through the 600 s lag, input held over each step),
    written for a constant step as ``T_k = a T_{k−1} + (1 − a) T_rec,k`` with
    ``a = exp(−Δt/τ)`` and run by :func:`scipy.signal.lfilter` (compiled), since a
    40-minute mission has 240 000 samples. ``T_0`` defaults to ``T_rec,0``; with
    ``prev_K`` (the last value of a previous chunk) the series continues that one.
    """
    from scipy.signal import lfilter

    from .thermal import BAY_TAU_S, recovery_temperature_K

    ta = np.asarray(T_atm_K, dtype=float)
    m = np.asarray(mach, dtype=float)
    t_rec = recovery_temperature_K(ta, m)
    a = math.exp(-float(dt_s) / BAY_TAU_S)
    if prev_K is not None:
        return lfilter([1.0 - a], [1.0, -a], t_rec, zi=[a * float(prev_K)])[0]
    out = np.empty_like(t_rec)
    out[0] = t_rec[0] if T0_K is None else float(T0_K)
    if len(t_rec) > 1:
        out[1:] = lfilter([1.0 - a], [1.0, -a], t_rec[1:], zi=[a * out[0]])[0]
    return out


@njit(cache=True)
def _surface_stats(out, force, hm, speed, pin, pout, ploss, temp):  # pragma: no cover - compiled
    """Per-surface peaks and sums of a series, accumulated into ``out`` (8, n) in one pass
    (rows = samples; call chunk after chunk in time order).

    ``max |F|``, ``max |H|``, ``max |v|``, ``max(P_in, 0)``, ``Σ P_in``, ``Σ P_out``,
    ``Σ P_loss`` (the caller multiplies by ``Δt``) and ``max T``, as the co-simulation
    accumulates them frame by frame (peaks start at 0, sums in time order).
    """
    m, n = force.shape
    for k in range(m):
        for j in range(n):
            a = abs(force[k, j])
            if a > out[0, j]:
                out[0, j] = a
            a = abs(hm[k, j])
            if a > out[1, j]:
                out[1, j] = a
            a = abs(speed[k, j])
            if a > out[2, j]:
                out[2, j] = a
            if pin[k, j] > out[3, j]:
                out[3, j] = pin[k, j]
            out[4, j] += pin[k, j]
            out[5, j] += pout[k, j]
            out[6, j] += ploss[k, j]
            if temp[k, j] > out[7, j]:
                out[7, j] = temp[k, j]


@njit(cache=True)
def _supply_totals(acc, shaft, loss, flow, current):  # pragma: no cover - compiled
    """``Σ P_shaft``, ``Σ P_loss`` (in time order) and the peaks of shaft power, flow and
    bus current (from 0), accumulated into ``acc`` over consecutive chunks."""
    for k in range(len(shaft)):
        acc[0] += shaft[k]
        acc[1] += loss[k]
        acc[2] = max(acc[2], shaft[k])
        acc[3] = max(acc[3], flow[k])
        acc[4] = max(acc[4], current[k])


class _Totals:
    """What a replay's summary needs, accumulated chunk by chunk: the surface statistics,
    the supply totals and peaks, and the envelope of the recorded state."""

    _RANGES = ("alt_m", "mach", "nz_g", "qbar_Pa")

    def __init__(self, nsurf: int):
        self.surf = np.zeros((len(SURFACE_STATS), nsurf))
        self.surf[7] = -np.inf
        self.supply = np.zeros(5)
        self.sys_peak = [0.0, 0.0]  # flow drawn from hydraulic system 1, 2
        self.lo = dict.fromkeys(self._RANGES, math.inf)
        self.hi = dict.fromkeys(self._RANGES, -math.inf)

    def add(self, d: dict, ps: dict, sup: dict, dt: float) -> None:
        _surface_stats(self.surf, ps["force_N"], ps["hinge_moment_Nm"], ps["speed_m_s"], ps["power_in_W"],
                       ps["power_out_W"], ps["power_loss_W"], ps["temperature_K"])
        _supply_totals(self.supply, sup["shaft_power_W"], sup["loss_W"], sup["flow_m3_s"], sup["bus_current_A"])
        for k in range(2):
            q = np.nan_to_num(ps[f"sys{k + 1}_flow_m3_s"]).sum(axis=1)
            if len(q):
                self.sys_peak[k] = max(self.sys_peak[k], float(q.max()))
        for c in self._RANGES:
            if c in d:
                v = np.asarray(d[c], dtype=float)
                v = v[np.isfinite(v)]
                if len(v):
                    self.lo[c] = min(self.lo[c], float(v.min()))
                    self.hi[c] = max(self.hi[c], float(v.max()))

    def summary(self, rec: Recording, a, kin1: float, info: ReplayInfo, engaged_s) -> Summary:
        """The summary of ``hingeline run`` (``E = Σ P Δt``)."""
        dt = rec.dt_s
        cols = dict(zip(_STATS_ORDER, self.surf, strict=True))
        for k in ("energy_in_J", "energy_out_J", "energy_loss_J"):
            cols[k] = cols[k] * dt

        def rng(c):
            return (self.lo[c], self.hi[c]) if math.isfinite(self.lo[c]) else (None, None)

        alt_lo, alt_hi = rng("alt_m")
        m_lo, m_hi = rng("mach")
        nz_lo, nz_hi = rng("nz_g")
        _, q_hi = rng("qbar_Pa")
        acc = self.supply
        status, message = "ok", ""
        if rec.status != "ok":
            status = rec.status
            message = f"replay of a recording whose flight ended {rec.status}: it covers only what was flown"
        return Summary.build(
            script=rec.script, architecture=a.name, technologies=a.technologies, status=status,
            message=message, frames=rec.n_rows, dt_s=dt, end_time_s=float(rec.time_s[-1]),
            wall_time_s=0.0, shaft_energy_J=float(acc[0] * dt), supply_loss_energy_J=float(acc[1] * dt),
            shaft_power_peak_W=float(acc[2]), flow_peak_m3_s=float(acc[3]), bus_current_peak_A=float(acc[4]),
            surface_stats=[cols[k] for k in SURFACE_STATS],
            envelope=Envelope(alt_lo, alt_hi, m_lo, m_hi, q_hi, nz_lo, nz_hi),
            kinetic_start_J=0.0, kinetic_end_J=kin1, plant_engaged_s=engaged_s, replay=info,
            flow_systems_peak_m3_s=tuple(self.sys_peak))


#: Rows of the accumulator of :func:`_surface_stats`, by summary name.
_STATS_ORDER = ("force_peak_N", "hinge_moment_peak_Nm", "speed_peak_m_s", "power_in_peak_W",
                "energy_in_J", "energy_out_J", "energy_loss_J", "temperature_max_K")


# --------------------------------------------------------------------------------------
# Several designs
# --------------------------------------------------------------------------------------


def design_label(spec, arch) -> str:
    """A label for a design: the architecture's name, plus the config file's stem if given."""
    s = str(spec)
    base, _, cfg = s.partition(":")
    if cfg and base in BUILTINS and arch.name == base:
        return f"{base}+{Path(cfg).stem}"
    return arch.name


def compare(recording, designs: Sequence, out_dir=None, write_log: bool = True, drive: str = "auto",
            start="auto", figure: bool = True, recompute_bay: bool = False,
            substep_s: float | None = None, jobs: int | None = None, drawing=None) -> pd.DataFrame:
    """Replay one recording through several designs; return the comparison table.

    With ``out_dir``: ``DIR/<label>/log.parquet`` + ``summary.json`` per design,
    ``DIR/comparison.csv`` and ``DIR/comparison.png``.

    ``jobs``: worker processes (default: one per usable CPU, at most one per design;
    Linux, forked while no other thread runs, else this process alone). The designs are
    dealt to the workers; each streams the recording through its designs, so the results
    are those of a single process bit for bit. ``table.attrs["jobs"]`` says how many ran.

    ``drawing``: the figure's helper, already started
    (:func:`hingeline.replay_figure.start_drawing`; ``hingeline replay`` starts it before
    its imports); default: started here when the figure is drawn. It is ended either way.

    Returns
    -------
    pandas.DataFrame
        One row per design: actuator mass, shaft energy / peak / mean power, supply and
        actuator losses, peak flow and current, and per surface the maximum temperature
        and energy drawn.
    """
    rec = recording if isinstance(recording, Recording) else read_recording(recording, columns=None if write_log else ())
    archs, labels = [], []
    for spec in designs:
        a = _resolve_arch(spec)
        label = design_label(spec, a)
        while label in labels:
            label += "'"
        labels.append(label)
        archs.append((a, Path(out_dir) / _safe(label) if out_dir is not None else None))
    draw = out_dir is not None and figure  # its curves come from the pass, logs or not
    n_jobs = _jobs(jobs, [a for a, _ in archs])
    if not draw and drawing is not None:
        drawing.cancel()
        drawing = None
    elif draw and drawing is None:
        drawing = start_drawing()
    try:
        return _compare(rec, archs, labels, out_dir, write_log, drive, start, recompute_bay, substep_s,
                        n_jobs, drawing)
    finally:
        if drawing is not None:
            drawing.cancel()  # (nothing left to end once it drew)


def _compare(rec, archs, labels, out_dir, write_log, drive, start, recompute_bay, substep_s, n_jobs,
             drawing) -> pd.DataFrame:
    flights, curves = _replay_all(rec, archs, drive=drive, write_log=write_log, start=start,
                                  recompute_bay=recompute_bay, substep_s=substep_s, figure=drawing is not None,
                                  jobs=n_jobs)
    out = Path(out_dir) if out_dir is not None else None
    if drawing is not None:
        drawing.send((curves, labels, out / COMPARISON_FIGURE_NAME, [a.name for a, _ in archs]))
    rows = []
    for (a, _), label, f in zip(archs, labels, flights, strict=True):
        s = f.summary
        row = {"design": label, "architecture": a.name, "actuator_mass_kg": a.mass_kg,
               **{k: getattr(s, k) for k in ("shaft_energy_J", "shaft_power_peak_W", "shaft_power_mean_W",
                                             "supply_loss_energy_J", "actuator_loss_energy_J",
                                             "flow_peak_m3_s", "bus_current_peak_A")}}
        for sid in SURFACE_IDS:
            row[f"{sid}.temperature_max_K"] = s.surface(sid).temperature_max_K
        for sid in SURFACE_IDS:
            row[f"{sid}.energy_in_J"] = s.surface(sid).energy_in_J
        rows.append(row)
    # (pandas' import, ≈ 0.15 s, falls here: while the helper draws, this process is idle)
    import pandas as pd

    table = pd.DataFrame(rows)
    if out is not None:
        from .logs import atomic_write_bytes

        atomic_write_bytes(out / COMPARISON_TABLE_NAME, table.to_csv(index=False).encode())
    if drawing is not None:
        drawing.result()
    table.attrs["flights"] = _Shared(flights)
    table.attrs["jobs"] = n_jobs
    return table


def _safe(label: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_.+" else "_" for ch in label)


def comparison_figure(flights, labels, path) -> Path:
    """Actuator temperatures (canard, inner and outer elevon left, rudder) and shaft power vs
    time of replayed (or flown) flights, from their logs (only the drawn columns are read)."""
    cols = ["time_s", "T_bay_K", "supply.shaft_power_W", *(f"{sid}.temperature_K" for sid in _FIGURE_SURFACES)]
    logs = [_figure_columns(f, cols) for f in flights]
    n = len(logs[0]) if logs else 0
    step = max(1, n // _FIGURE_POINTS)
    curves = {"time_s": logs[0]["time_s"].to_numpy()[::step] if logs else np.zeros(0),
              "T_bay_K": logs[0]["T_bay_K"].to_numpy()[::step] if logs else np.zeros(0),
              "designs": [np.column_stack([lg[f"{sid}.temperature_K"].to_numpy()[::step] for sid in _FIGURE_SURFACES]
                                          + [lg["supply.shaft_power_W"].to_numpy()[::step]]) for lg in logs]}
    return draw_comparison(curves, labels, path, [f.architecture for f in flights])


def _figure_columns(f: Flight, cols) -> pd.DataFrame:
    """Only the columns a figure draws: from disk when the log is there (not kept in memory)."""
    if f._log is None and f.out_dir is not None:
        from .logs import read_log

        return read_log(f.out_dir, columns=cols)
    return f.log[cols]


def format_table(table: pd.DataFrame) -> str:
    """A compact text version of the comparison table for the terminal."""
    lines = []
    hdr = f"{'design':<22}{'mass kg':>9}{'E_shaft kJ':>12}{'P_peak kW':>11}{'P_mean kW':>11}{'T_max °C':>10}  hottest"
    lines.append(hdr)
    cols = list(table.columns)
    # (the rows as plain values: to_dict or iterrows would deep-copy table.attrs per column)
    for values in table.to_numpy(dtype=object):
        r = dict(zip(cols, values, strict=True))
        temps = {sid: r[f"{sid}.temperature_max_K"] for sid in SURFACE_IDS}
        hot = max(temps, key=temps.get)
        lines.append(f"{r['design']:<22}{r['actuator_mass_kg']:>9.1f}{r['shaft_energy_J'] / 1e3:>12.1f}"
                     f"{r['shaft_power_peak_W'] / 1e3:>11.2f}{r['shaft_power_mean_W'] / 1e3:>11.3f}"
                     f"{temps[hot] - 273.15:>10.1f}  {hot}")
    return "\n".join(lines)


def summary_line(summary: Summary) -> str:
    """One line: what was replayed, how fast."""
    r = summary.replay
    return (f"{summary.architecture}: {summary.duration_s:.1f} s replayed in {summary.wall_time_s:.3f} s"
            + (f" (plant {r.realtime_factor:.0f}× real time)" if r is not None and r.realtime_factor else ""))
