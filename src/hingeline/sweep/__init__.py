"""Envelope sweeps: many independent flights, in parallel, resumable, fault tolerant.

A sweep flies every *point* (altitude, Mach and optional manoeuvre parameters) × script ×
architecture as an independent co-simulation (:func:`hingeline.cosim.fly`), each with its
own JSBSim instance, and collects one row of peak loads, powers and temperatures per
flight into ``DIR/sweep.parquet``. The package is split by job:

* :mod:`~hingeline.sweep.points` — grids of points, their validation, sweep TOML files;
* :mod:`~hingeline.sweep.cache` — flight keys (inputs and model content);
* :mod:`~hingeline.sweep.execution` — one flight in a worker; local processes or Dask;
* :mod:`~hingeline.sweep.storage` — the stored records and the table;
* :mod:`~hingeline.sweep.maps` — envelope figures;
* here: :func:`plan` (validate, make the tasks) and :func:`run_sweep`.

Cache and resume: each flight has a key, the SHA-256 of its inputs (point, script file
content, architecture spec) and of the model content. A finished flight is stored
atomically; a rerun loads those and flies only the missing ones; an interrupted sweep
(Ctrl-C, kill) keeps every finished point.
"""

from __future__ import annotations

import hashlib
import sys
import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..config import ArchitectureSpec, architecture, architecture_spec, coefficients_of, failures_of
from ..errors import HingelineError, check_choice
from ..failures import check_failures
from ..fdm import script_end_time
from ..paths import jsbsim_root, resolve_script
from ..technologies import ARCHITECTURES, BUILTINS, IDEAL
from .cache import CACHE_VERSION, flight_key, models_sha, package_hash, root_hash
from .execution import execute, fly_point, one_line
from .maps import BackgroundFigures, envelope_figures, failure_summary
from .points import POINT_KEYS, SweepSpec, grid, load_sweep_file, parse_range, validate_point
from .storage import (
    STATUS_OK,
    TABLE_NAME,
    assemble,
    atomic_parquet,
    clear_cache,
    load,
    log_path,
    read_sweep,
    store,
)

# pandas only where a table is made or read (storage, maps): a worker that unpickles
# fly_point imports this package and must not pay for it.
if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "CACHE_VERSION", "EXIT_ALL_FAILED", "POINT_KEYS", "STATUS_OK", "SweepResult", "SweepSpec",
    "assemble", "clear_cache", "envelope_figures", "expand_architectures", "failure_summary",
    "flight_key", "fly_point", "grid", "load_sweep_file", "log_path", "package_hash",
    "parse_range", "plan", "read_sweep", "root_hash", "run_sweep", "validate_point",
]

EXIT_ALL_FAILED = 3


def expand_architectures(names: Iterable) -> list[tuple[str, str | None]]:
    """``all`` → the four built-ins; ``eha:cfg.toml`` → (``eha``, ``cfg.toml``); duplicates
    dropped. An :class:`~hingeline.config.ArchitectureSpec` stays as it is."""
    out: list = []
    for n in names:
        if isinstance(n, ArchitectureSpec):
            specs = [(n, None)]
        elif str(n) == "all":
            specs = [(a, None) for a in ARCHITECTURES]
        elif ":" in str(n) and str(n).split(":", 1)[0] in BUILTINS:
            base, cfg = str(n).split(":", 1)
            specs = [(base, cfg)]
        else:
            specs = [(str(n), None)]
        for s in specs:
            if s not in out:
                out.append(s)
    if not out:
        raise HingelineError("architecture: expected at least one")
    return out


def _spec(name, own_cfg, config) -> ArchitectureSpec:
    """The spec of one ``--arch`` entry: ``config`` applies to every non-ideal one that has
    no configuration of its own."""
    if isinstance(name, ArchitectureSpec):
        return name
    c = own_cfg if own_cfg is not None else (None if name == IDEAL else config)
    if name not in BUILTINS and not (name.endswith(".toml") or Path(name).is_file()):
        check_choice("architecture", name, (*BUILTINS, "all", "a .toml file", "base:config.toml"))
    return architecture_spec(name, c)


@dataclass
class SweepResult:
    """Counters of one :func:`run_sweep` call (also on ``table.attrs['sweep']``)."""

    total: int = 0
    cached: int = 0
    ran: int = 0
    failed: int = 0
    wall_s: float = 0.0


def plan(points, scripts=("doublet",), architectures=("ideal",), config=None, root=None,
         keep_logs=False, log_rate_hz=None, failures=()) -> list[dict]:
    """Validate everything and return the list of flight tasks, in table order.

    ``failures`` (with the ``[[failures]]`` of ``config``) are flown at every point; they
    are part of each flight's cache key. Bad input (unknown script, bad point, bad
    architecture, config or failure) raises :class:`HingelineError` here, before anything
    flies.
    """
    points = [validate_point(p, f"point {i}") for i, p in enumerate(points)]
    if not points:
        raise HingelineError("sweep: no points")
    root_p = Path(root).resolve() if root is not None else jsbsim_root()
    scripts = [scripts] if isinstance(scripts, str | Path) else list(scripts)
    if not scripts:
        raise HingelineError("sweep: no scripts")
    if isinstance(architectures, str):
        architectures = [architectures]
    models = models_sha(str(root_p))
    expanded = expand_architectures(architectures)
    archs = [_spec(name, own_cfg, config) for name, own_cfg in expanded]
    # an architecture file's own [[failures]] fly with it, besides the sweep's
    own_fails = {spec: failures_of(name, own_cfg) for spec, (name, own_cfg) in zip(archs, expanded, strict=True)}
    names = [a.name for a in archs]
    if len(set(names)) != len(names):
        raise HingelineError(
            f"architecture: two architectures share the name {next(n for n in names if names.count(n) > 1)!r};"
            " set [architecture] name in their config"
        )
    fails = tuple(failures) + failures_of(config)
    script_info = []
    for s in scripts:
        path = resolve_script(s, root_p)
        script_info.append((Path(s).stem, path, hashlib.sha256(path.read_bytes()).hexdigest()))
    stems = [i[0] for i in script_info]
    # the file's stem labels a script (rows, figures); the path only when two stems collide
    script_info = [(str(s) if stems.count(lab) > 1 else lab, path, sha)
                   for s, (lab, path, sha) in zip(scripts, script_info, strict=True)]
    xml_text = {path: path.read_text() for _, path, _ in script_info}
    # The built-in root is each worker's own (same package); a user root is a path.
    root_arg = None if root is None else str(root_p)
    # Architectures travel as content (the spec's JSON), not paths: workers may be elsewhere.
    arch_json = {spec: spec.to_json() for spec in archs}
    fail_dicts, coefs = {}, {}
    for spec in archs:
        flown = fails + own_fails[spec]
        for _, path, _ in script_info:
            check_failures(flown, architecture(spec), script_end_time(path), "--fail")
        fail_dicts[spec] = [f.to_dict() for f in flown]
        # a pto failure's emergency systems are sized with the configuration's coefficients
        c = coefficients_of(config) if any(f.kind == "pto" for f in flown) else None
        coefs[spec] = {k: c[k] for k in sorted(c.overridden)} if c is not None else {}
    tasks = []
    for i, pt in enumerate(points):
        for label, path, sha in script_info:
            for spec in archs:
                key = flight_key(pt, sha, spec.to_dict(), models, log_rate_hz, fail_dicts[spec], coefs[spec])
                tasks.append({"index": len(tasks), "point_index": i, "point": pt, "script": label,
                              "script_path": str(path), "script_name": path.name,
                              "script_xml": xml_text[path], "arch": arch_json[spec], "arch_name": spec.name,
                              "root": root_arg, "keep_logs": bool(keep_logs),
                              "log_rate_hz": log_rate_hz, "key": key, "models_sha": models,
                              "failures": fail_dicts[spec], "coefficients": coefs[spec]})
    keys = [t["key"] for t in tasks]
    if len(set(keys)) != len(keys):
        raise HingelineError("sweep: the same flight appears twice (duplicate points?)")
    return tasks


def run_sweep(points, scripts=("doublet",), architectures=("ideal",), out_dir="hingeline-out/sweep",
              jobs: int = 1, scheduler=None, keep_logs: bool = False, progress: bool = True,
              config=None, root=None, log_rate_hz=None, retry_failed: bool = False,
              figures: bool = True, failures=()) -> pd.DataFrame:
    """Fly every point × script × architecture and return the sweep table.

    Parameters
    ----------
    points : list of dict
        From :func:`grid` or written by hand (keys ``alt_m``, ``mach`` and optionally
        ``nz_g``, ``roll_rate_dps``, ``direction``, ``fuel_frac``, ``properties``).
    scripts : list of str
        Script names or paths (resolved as by ``hingeline run``).
    architectures : list of str
        ``ideal``, ``sha``, ``ema``, ``eha``, ``all``, a TOML path, or ``eha:cfg.toml``.
    out_dir : path
        Where ``sweep.parquet``, ``points/`` (the cache), ``logs/`` and figures go.
    jobs : int
        Local worker processes (ignored with a scheduler).
    scheduler : str or distributed.Client, optional
        Dask scheduler address (``tcp://host:8786``) or a connected client.
    keep_logs : bool
        Also store every flight's full log under ``logs/<key>/``.
    config : path or mapping, optional
        Architecture configuration applied to every non-ideal architecture.
    retry_failed : bool
        Fly again points whose stored result is a failure.
    failures : sequence of Failure
        Failures flown at every point (docs/failures.md).

    Returns
    -------
    pandas.DataFrame
        The content of ``DIR/sweep.parquet`` (one row per flight, input order);
        ``table.attrs["sweep"]`` holds the counters of this call.

    Raises
    ------
    HingelineError
        Bad input (before anything flies).
    KeyboardInterrupt
        Interrupted: finished flights are stored, ``sweep.parquet`` is not rewritten.
    """
    t_start = time.perf_counter()
    jobs = int(jobs)
    if jobs < 1:
        raise HingelineError(f"jobs: expected >= 1, got {jobs}")
    tasks = plan(points, scripts, architectures, config, root, keep_logs, log_rate_hz, failures)
    out = Path(out_dir)
    (out / "points").mkdir(parents=True, exist_ok=True)
    docs: dict[str, dict] = {}
    todo = []
    for t in tasks:
        d = load(out, t["key"], keep_logs)
        if d is not None and not (retry_failed and d["status"] != STATUS_OK):
            docs[t["key"]] = d
        else:
            todo.append(t)
    res = SweepResult(total=len(tasks), cached=len(docs))
    parallel = scheduler is not None or jobs > 1
    groups: dict[tuple, list] = {}
    for t in tasks:
        groups.setdefault((t["script"], t["arch_name"]), []).append(t)
    drawer = None
    if figures and parallel:
        # Workers fly; this process waits for results, so it draws each map as soon as its
        # script × architecture is complete, the groups flown one after the other.
        drawer = BackgroundFigures(out)
        order = {g: i for i, g in enumerate(groups)}
        todo.sort(key=lambda t: order[(t["script"], t["arch_name"])])
        left = {g: sum(1 for t in ts if t["key"] not in docs) for g, ts in groups.items()}
        # groups complete from the cache: drawn once the pool has started (no thread may
        # run while it forks its workers)
        ready = [g for g, n in left.items() if n == 0]
    bar = _progress(progress, len(tasks), len(docs))
    try:
        for task, rec in execute(todo, jobs, scheduler):
            if rec.get("transient"):
                # in the table, not in the cache: the next run flies it again
                doc = {"status": rec["status"], "message": rec["message"], "summary": {}}
            else:
                doc = store(out, task, rec)
            docs[task["key"]] = doc
            res.ran += 1
            if doc["status"] != STATUS_OK:
                res.failed += 1
            if drawer is not None:
                g = (task["script"], task["arch_name"])
                left[g] -= 1
                ready += [g] if left[g] == 0 else []
                for g in ready:
                    drawer.draw(assemble(groups[g], docs), *g)
                ready = []
            if bar is not None:
                bar.set_postfix_str(_postfix(docs, len(tasks)), refresh=False)
                bar.update(1)
    except BaseException:
        if drawer is not None:
            drawer.close(wait=False)
        raise
    finally:
        if bar is not None:
            bar.close()
    table = assemble(tasks, docs)
    atomic_parquet(out / TABLE_NAME, table)
    res.failed = int((table["status"] != STATUS_OK).sum())
    res.wall_s = time.perf_counter() - t_start
    errors = []
    if drawer is not None:
        for g in ready:
            drawer.draw(assemble(groups[g], docs), *g)
        errors = drawer.close()
    elif figures:
        try:
            envelope_figures(table, out)
        except Exception as e:  # a figure must never lose a sweep's results
            errors = [e]
    for e in errors[:1]:
        print(f"hingeline sweep: warning: envelope figures not written ({one_line(e)})", file=sys.stderr)
    table.attrs["sweep"] = res.__dict__.copy()
    return table




def _postfix(docs, total) -> str:
    failed = sum(1 for d in docs.values() if d["status"] != STATUS_OK)
    return f"done={len(docs) - failed} failed={failed} remaining={total - len(docs)}"


def _progress(enabled: bool, total: int, initial: int):
    if not enabled:
        return None
    from tqdm import tqdm

    class _Bar(tqdm):
        # no monitor thread: a thread alive in this process would stop the worker pool
        # from forking (execution.pool_context)
        monitor_interval = 0

    bar = _Bar(total=total, initial=initial, desc="sweep", unit="flight", dynamic_ncols=True,
               file=sys.stderr, smoothing=0.1)
    bar.set_postfix_str(f"done={initial} failed=0 remaining={total - initial}")
    return bar
