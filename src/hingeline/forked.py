"""Independent pieces of work in forked copies of this process, on the machine's cores.

A fork starts in a millisecond with everything this process has loaded (imports, the
numba kernels, a recording's metadata), where a spawned worker would pay the interpreter,
the imports and the kernel cache loads again (≈ 1 s). Forking is safe only while this
process runs no other Python thread (a lock held by one would stay held in the child), so
:func:`can_fork` checks that; callers run serially otherwise.
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
import threading
import warnings
from collections.abc import Callable, Sequence

from .errors import HingelineError


def usable_cpus() -> int:
    """CPUs this process may run on (its affinity mask, else the machine's count)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def can_fork() -> bool:
    """True on Linux while no other Python thread runs in this process."""
    return sys.platform.startswith("linux") and hasattr(os, "fork") and threading.active_count() == 1


def run_forked(fn: Callable, items: Sequence, meanwhile: Callable[[], None] | None = None) -> list:
    """``[fn(item) for item in items]``, each call in its own forked child, all at once.

    ``meanwhile()`` runs in this process while the children work. Results come back
    pickled through a pipe. An exception raised in a child is raised here (the first in
    item order); the warnings a child's filters let through are issued here, each distinct
    one once. A child that ends without a result (killed) is a :class:`HingelineError`.
    On any exception here (e.g. Ctrl-C) the children still running are terminated.
    """
    kids: list[tuple[int, int]] = []
    try:
        for item in items:
            r, w = os.pipe()
            pid = os.fork()
            if pid == 0:  # pragma: no cover - runs in the child (measured by its parent's tests)
                try:
                    os.close(r)
                    for _, other in kids:
                        os.close(other)
                    _child(fn, item, w)
                finally:
                    os._exit(0)  # never back into the parent's code (no atexit, no buffered output)
            os.close(w)
            kids.append((pid, r))
        if meanwhile is not None:
            meanwhile()
        outcomes = []
        while kids:
            pid, r = kids[0]
            with os.fdopen(r, "rb") as f:
                data = f.read()
            kids.pop(0)
            _, status = os.waitpid(pid, 0)
            if not data:
                how = (f"signal {signal.Signals(-os.waitstatus_to_exitcode(status)).name}"
                       if os.WIFSIGNALED(status) else f"exit status {os.waitstatus_to_exitcode(status)}")
                raise HingelineError(f"a worker process ended without its result ({how})")
            outcomes.append(pickle.loads(data))
    finally:
        for pid, r in kids:
            try:
                os.kill(pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            os.close(r)
            os.waitpid(pid, 0)
    seen = set()
    for _, _, caught in outcomes:
        for w in caught:
            key = (str(w[0]), *w[1:])
            if key not in seen:
                seen.add(key)
                warnings.warn_explicit(*w)
    for ok, value, _ in outcomes:
        if not ok:
            raise value
    return [value for _, value, _ in outcomes]


def _child(fn: Callable, item, w: int) -> None:  # pragma: no cover - runs in the child
    caught = []
    try:
        with warnings.catch_warnings(record=True) as log:  # the inherited filters decide
            value = fn(item)
        caught = [(m.message, m.category, m.filename, m.lineno) for m in log]
        out = (True, value, caught)
    except BaseException as e:  # noqa: BLE001 - everything goes back to the parent
        out = (False, e, caught)
    try:
        data = pickle.dumps(out, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception as e:  # noqa: BLE001 - an unpicklable result or exception
        data = pickle.dumps((False, HingelineError(f"a worker's result could not be sent back ({e})"), caught))
    with os.fdopen(w, "wb") as f:
        f.write(data)
