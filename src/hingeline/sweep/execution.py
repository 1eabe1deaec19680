"""Flying sweep tasks: one flight in a worker, and the engines that run many.

* ``jobs == 1`` and no scheduler: in this process, one flight after the other;
* ``jobs > 1``: a :class:`concurrent.futures.ProcessPoolExecutor`, its workers forked from
  this process when that is safe (:func:`pool_context`), spawned otherwise;
* ``scheduler="tcp://host:8786"`` (or a :class:`distributed.Client`): a Dask distributed
  cluster. Results travel back to the client, which alone writes files.

With workers, tasks travel in batches (:class:`Batches`) sized to the measured flight time
and shrinking toward the end of the sweep.

A task is a plain dict (JSON-able: the architecture as its spec's JSON, the script as its
text), so workers need no shared file system; :func:`fly_point` returns a record dict.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
import traceback
from collections import deque
from collections.abc import Callable, Mapping
from pathlib import Path

from ..errors import HingelineError
from ..forked import can_fork
from ..logs import LOG_NAME
from ..paths import jsbsim_root
from ..units import KG_TO_LB
from .cache import models_sha
from .points import POINT_KEYS


def one_line(e: BaseException) -> str:
    msg = " ".join(str(e).split()) or e.__class__.__name__
    return msg if isinstance(e, HingelineError) else f"{e.__class__.__name__}: {msg}"


def _fuel_properties(root: Path, script_path: Path, frac: float) -> dict:
    """``propulsion/tank[i]/contents-lbs`` = ``frac`` × capacity for every tank of the aircraft."""
    import xml.etree.ElementTree as ET

    try:
        tree = ET.parse(script_path)
        ac = tree.getroot().find("use").get("aircraft")
        ac_root = ET.parse(Path(root) / "aircraft" / ac / f"{ac}.xml").getroot()
    except (ET.ParseError, AttributeError, OSError) as e:
        raise HingelineError(f"fuel_frac: cannot read the aircraft's tanks ({one_line(e)})") from None
    props = {}
    for i, tank in enumerate(ac_root.iter("tank")):
        cap = tank.find("capacity")
        if cap is None:
            continue
        unit = (cap.get("unit") or "LBS").upper()
        lbs = float(cap.text) * (KG_TO_LB if unit == "KG" else 1.0)
        props[f"propulsion/tank[{i}]/contents-lbs"] = frac * lbs
    return props


def fly_point(task: Mapping) -> dict:
    """Fly one sweep task and return its stored record (runs in a worker process).

    Never raises for a flight problem: a failed trim, crash, divergence or exception in
    the flight becomes ``status``/``message`` of the record. ``KeyboardInterrupt`` and
    worker death are *not* recorded (the point stays missing and reruns next time).
    """
    import warnings

    from ..config import ArchitectureSpec, architecture
    from ..cosim import fly
    from ..errors import SizingWarning
    from ..failures import Failure

    # The main process already showed each sizing warning once; workers stay quiet.
    warnings.simplefilter("ignore", SizingWarning)
    t0 = time.perf_counter()
    point = task["point"]
    summary: dict = {}
    log_bytes = None
    transient = False
    try:
        root = Path(task["root"]) if task["root"] is not None else jsbsim_root()
        if models_sha(str(root)) != task["models_sha"]:
            # Never store a result under a key that does not describe what flew.
            transient = True
            raise HingelineError(
                "the worker's models differ from the client's (another hingeline version, or the "
                "aircraft/systems/model files changed during the sweep); not stored, rerun to retry")
        arch = architecture(ArchitectureSpec.from_json(task["arch"]))
        with tempfile.TemporaryDirectory(prefix="hingeline-sweep-") as tmp:
            # The script travels with the task (workers need no shared file system) and the
            # flown file is exactly the content hashed into the key.
            script = Path(tmp) / task["script_name"]
            script.write_text(task["script_xml"])
            props = {POINT_KEYS[k]: v for k, v in point.items() if POINT_KEYS.get(k)}
            if "fuel_frac" in point:
                props.update(_fuel_properties(root, script, point["fuel_frac"]))
            props.update(point.get("properties", {}))
            out_dir = Path(tmp) / "out" if task["keep_logs"] else None
            fails = [Failure(**f) for f in task.get("failures", ())]
            flight = fly(script, arch, alt_m=point["alt_m"], mach=point["mach"],
                         properties=props, out_dir=out_dir, log_rate_hz=task["log_rate_hz"],
                         progress=False, root=root, on_failure="return", failures=fails,
                         coefficients=task.get("coefficients"))
            summary = flight.summary.to_dict()
            status, message = flight.status, flight.message
            if out_dir is not None:
                # The file as written (complete once fly returns), not decoded and re-encoded.
                log_bytes = (out_dir / LOG_NAME).read_bytes()
    except HingelineError as e:
        status, message = "error", one_line(e)
    except Exception as e:  # a bug or a JSBSim exception must not stop the other points
        status, message = "error", one_line(e)
        tb = traceback.format_exc(limit=4)
        summary = {"traceback": tb}
    return {
        "key": task["key"],
        "status": status,
        "message": message,
        "summary": summary,
        "log": log_bytes,
        "wall_s": time.perf_counter() - t0,
        "worker_pid": os.getpid(),
        "transient": transient,
    }


def _warm_worker() -> None:
    """Process-pool initializer: import and JIT-load the models once per spawned worker."""
    try:
        import hingeline.cosim  # noqa: F401
    except Exception:  # the first flight will report the problem
        pass


def _warm_parent() -> None:
    """Before forking workers: the imports and numba's compilation target, which the first
    compiled call of a process initialises (≈ 0.35 s of CPU, most of a first flight's
    kernel loading), done once here and inherited by every fork instead of once per worker.
    """
    _warm_worker()
    try:
        from numba.core.registry import cpu_target

        cpu_target.target_context.refresh()
    except Exception:  # another numba: each worker initialises its own, as when spawned
        pass


#: The built-in architectures a warmed Dask worker flies once (every technology's kernels).
WARM_ARCHITECTURES = ("ideal", "sha", "ema", "eha")
#: ``(architecture, status)`` of the warm-up flights this process flew (:func:`_warm_kernels`).
warmed: list[tuple[str, str]] = []


def _warm_kernels() -> None:
    """Load the compiled kernels a sweep flight calls (numba's cache, or a compile) by one
    doublet per technology, ≈ 0.1 s of CPU each: a worker's first flight of each technology
    otherwise pays it inside the sweep. Every architecture of a technology (any sizing, any
    configuration) calls the same kernels with the same argument types."""
    try:
        import warnings

        from ..cosim import fly

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for arch in WARM_ARCHITECTURES:
                warmed.append((arch, fly("doublet", arch, on_failure="return").status))
    except Exception:  # the first sweep flight will report the problem
        pass


#: The periodic callbacks of a Dask worker's statistical profiler (a stack sample every 10 ms).
_PROFILER_CALLBACKS = ("profile", "profile-cycle")
#: Upkeep of the Dask servers that load this hook, stretched [ms] (Dask's defaults: the
#: event-loop tick every 20 ms, the memory monitor every 100 ms). Measured on 2 cores, a
#: LocalCluster of 2 workers at rest took 60 ms of CPU per second in ticks (workers,
#: nannies, scheduler) and 26 ms in memory monitors — 4 % of the two cores, taken from the
#: flights. At 1 s the tick still reports an event loop blocked for longer than Dask's
#: 3 s limit; at 0.5 s the memory monitors still pause or restart a worker within half a
#: second of its limit (a flight holds ≈ 0.3 GB).
UPKEEP_MS = {"tick": 1000.0, "memory_monitor": 500.0}


def _stretch_upkeep(server) -> None:
    for name, ms in UPKEEP_MS.items():
        pc = server.periodic_callbacks.get(name)
        if pc is not None and pc.callback_time < ms:
            pc.callback_time = ms


def dask_setup(server) -> None:
    """Dask preload hook for every process of a cluster that flies hingeline sweeps::

        dask scheduler --preload hingeline.sweep.execution
        dask worker ADDR --nthreads 1 --preload hingeline.sweep.execution \\
            --preload-nanny hingeline.sweep.execution

    (``LocalCluster(preload=[H], preload_nanny=[H], scheduler_kwargs={"preload": [H]})``).

    A worker is warmed as it starts — imports, numba's compilation target and every
    technology's kernels (:func:`_warm_kernels`; 1.1–1.6 s of CPU in all) — instead of on
    its first sweep tasks, and runs without Dask's statistical profiler: a worker flying
    with it spends ≈ 2 % more CPU (measured side by side, two workers flying the same
    flights), taken on a small machine from the other workers' flights, and the profile of a
    sweep task says nothing a flight's own figures do not.

    Every server (scheduler, nanny, worker) keeps its health checks at a slower pace
    (:data:`UPKEEP_MS`). Preloads run before a server starts its periodic callbacks, so
    the changes hold from its first tick.
    """
    from distributed import Worker

    callbacks = getattr(server, "periodic_callbacks", None)
    if callbacks is None:
        return
    if isinstance(server, Worker):
        _warm_parent()
        _warm_kernels()
        for name in _PROFILER_CALLBACKS:
            callbacks.pop(name, None)
    _stretch_upkeep(server)


def run_batch(fn: Callable, tasks: list[dict]) -> list[dict]:
    """``[fn(t) for t in tasks]`` in a worker: one round trip for several short flights."""
    return [fn(t) for t in tasks]


def lost_record(task: Mapping, message: str) -> dict:
    """The record of a task whose worker was lost: in the table, never in the cache."""
    return {"key": task["key"], "status": "error", "message": message, "summary": {}, "log": None,
            "wall_s": 0.0, "transient": True}


#: Flying time a batch of tasks aims at [s]. A batch returns its records together, so an
#: interrupted worker loses at most this much finished flying besides the flight in
#: progress; against it, each batch costs one round trip (pickling, the pool's queues or
#: Dask's scheduler: ≈ 1 ms in a process pool, several ms on Dask), ≤ 1 % at this size.
BATCH_TARGET_S = 0.25
#: Batches kept submitted per worker: one flying, one queued, so no worker waits for the parent.
BATCHES_PER_WORKER = 2
#: Flights whose median wall time sizes the next batch (:class:`Batches`): a few batches'
#: worth, so one worker's first, kernel-loading flight of an architecture is an outlier.
PACE_WINDOW = 16


class Batches:
    """The tasks cut into batches sized as they go (guided self-scheduling).

    Each batch holds ``BATCH_TARGET_S / t̃`` tasks, ``t̃`` the median wall time of the last
    :data:`PACE_WINDOW` flights (1 task until a flight has finished), never more than
    ``remaining / (2 workers)``, so the batches shrink toward the end and the workers finish
    together. The median of recent flights, not the mean of all: each worker's first
    flight of an architecture also loads its kernels (0.1–0.6 s against 40 ms), which
    would keep a running mean — and the batches — low for hundreds of flights, and a recent
    window follows flights that get longer or shorter during the sweep. Batching changes
    only when results come back, never what a flight computes.
    """

    def __init__(self, tasks: list[dict], workers: int, single: bool = False):
        self._todo = list(reversed(tasks))
        self._workers = max(1, int(workers))
        self._single = single
        self._walls: deque[float] = deque(maxlen=PACE_WINDOW)

    def __bool__(self) -> bool:
        return bool(self._todo)

    def record(self, recs: list[dict]) -> None:
        for r in recs:
            w = r.get("wall_s")
            if w:
                self._walls.append(float(w))

    def size(self) -> int:
        if self._single or not self._walls:
            return 1
        per = statistics.median(self._walls)
        n = int(BATCH_TARGET_S / per) if per > 0 else 1
        return max(1, min(n, len(self._todo) // (2 * self._workers)))

    def next(self) -> list[dict]:
        return [self._todo.pop() for _ in range(min(self.size(), len(self._todo)))]


def execute(todo: list[dict], jobs: int = 1, scheduler=None, fn: Callable = None):
    """Yield ``(task, fn(task))`` as tasks finish, with the chosen engine.

    ``fn`` (default :func:`fly_point`) is a module-level function of one task dict (``key``
    names it) returning a record dict (its ``wall_s``, when present, sizes the batches); a
    task whose worker died gets :func:`lost_record`. With workers, tasks travel in
    :class:`Batches`, so a worker killed mid-batch loses that batch's finished flights
    (≤ :data:`BATCH_TARGET_S` of flying) with the one in progress.
    """
    fn = fly_point if fn is None else fn
    if not todo:
        return
    if scheduler is not None:
        yield from _execute_dask(todo, scheduler, fn)
    elif jobs == 1:
        for t in todo:
            yield t, fn(t)
    else:
        yield from _execute_pool(todo, jobs, fn)


def pool_context(isolate: bool = False):
    """The multiprocessing context of a worker pool.

    ``fork`` on Linux while this process runs no other Python thread: workers start as
    copies of this one, imports and loaded plant kernels included, in milliseconds instead of
    ≈ 1 s each (interpreter, imports, kernel cache loads), and inherit no flight (the parent
    flies nothing while a pool runs). With another thread alive a lock it holds would stay
    held in the children, so then — and elsewhere, and for the one-flight-per-process
    isolation, which needs ``max_tasks_per_child`` — ``spawn``.
    """
    import multiprocessing as mp

    if not isolate and can_fork() and "fork" in mp.get_all_start_methods():
        return mp.get_context("fork")
    return mp.get_context("spawn")


def _execute_pool(todo: list[dict], jobs: int, fn: Callable):
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    pending = list(todo)
    isolate = False
    while pending:
        # After a worker died (e.g. a segfault in JSBSim), fly the rest one per process so
        # the culprit is identified and recorded instead of killing its neighbours.
        n = 1 if isolate else min(jobs, len(pending))
        ctx = pool_context(isolate)
        if ctx.get_start_method() == "fork":
            _warm_parent()
        ex = ProcessPoolExecutor(max_workers=n, mp_context=ctx,
                                 initializer=None if ctx.get_start_method() == "fork" else _warm_worker,
                                 max_tasks_per_child=1 if isolate else None)
        batches = Batches(pending, n, single=isolate)
        # isolated: one flight submitted at a time, so a dead worker names its flight
        depth = 1 if isolate else BATCHES_PER_WORKER * n
        live: dict = {}
        done_keys = set()
        stop = False
        try:
            while batches or live:
                while batches and len(live) < depth:
                    b = batches.next()
                    live[ex.submit(run_batch, fn, b)] = b
                finished, _ = wait(live, return_when=FIRST_COMPLETED)
                for f in finished:
                    b = live.pop(f)
                    try:
                        recs = f.result()
                    except BrokenProcessPool:
                        if not isolate:
                            stop = True
                            continue
                        recs = [lost_record(b[0], "worker process died while flying this point")]
                    batches.record(recs)
                    for t, rec in zip(b, recs, strict=True):
                        done_keys.add(t["key"])
                        yield t, rec
                        if isolate and rec["status"] == "error" and "worker process died" in rec["message"]:
                            stop = True
                if stop:
                    break
        except BaseException:
            # Ctrl-C (or any error here): stop the workers now. They must be taken before
            # shutdown(), which forgets them; a worker would otherwise go on flying the
            # calls already queued to it (it reports a KeyboardInterrupt as a result).
            _kill_workers(ex)
            ex.shutdown(wait=False, cancel_futures=True)
            raise
        ex.shutdown(wait=True, cancel_futures=True)
        remaining = [t for t in pending if t["key"] not in done_keys]
        if remaining and len(remaining) == len(pending) and isolate:
            raise HingelineError("sweep: worker processes cannot start")  # pragma: no cover
        if remaining:
            isolate = True
        pending = remaining


def _kill_workers(ex) -> None:
    procs = list((getattr(ex, "_processes", None) or {}).values())
    for p in procs:
        try:
            p.terminate()
        except Exception:  # already gone
            pass
    for p in procs:
        p.join(timeout=5.0)


def _execute_dask(todo: list[dict], scheduler, fn: Callable):
    try:
        from distributed import Client, as_completed
    except ImportError:  # pragma: no cover - dask[distributed] is a dependency
        raise HingelineError("scheduler: dask distributed is not installed") from None
    own = not isinstance(scheduler, Client)
    try:
        client = Client(scheduler, timeout="20s") if own else scheduler
    except (OSError, TimeoutError, ValueError) as e:
        raise HingelineError(f"scheduler: cannot connect to {scheduler} ({one_line(e)})") from None
    try:
        workers = sum((w.get("nthreads") or 1) for w in client.scheduler_info().get("workers", {}).values())
        batches = Batches(todo, max(1, workers))
        live: dict = {}
        queue = as_completed()

        def top_up():
            while batches and len(live) < BATCHES_PER_WORKER * max(1, workers):
                b = batches.next()
                # pure=False: two identical tasks are still two flights; key names (the
                # batch's first flight and its size) make the dashboard readable.
                f = client.submit(run_batch, fn, b, pure=False, retries=0,
                                  key=f"hingeline-{b[0]['key']}-{len(b)}")
                live[f.key] = (f, b)
                queue.add(f)

        try:
            top_up()
            for f in queue:
                _, b = live.pop(f.key)
                try:
                    recs = f.result()
                except Exception as e:  # worker lost or killed: record, do not stop the sweep
                    recs = [lost_record(t, f"dask worker failed: {one_line(e)}") for t in b]
                batches.record(recs)
                # the next batch is on its way before the caller stores these records
                # (an fsync each, ≈ 4.5 ms): a worker's queue never waits for the disk
                top_up()
                yield from zip(b, recs, strict=True)
        except BaseException:
            client.cancel([f for f, _ in live.values()])
            raise
    finally:
        if own:
            client.close()

