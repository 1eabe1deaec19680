"""Independent pieces of work in forked copies of this process, on the machine's cores.

A fork starts in a millisecond with everything this process has loaded (imports, the
numba kernels, a recording's metadata), where a spawned worker would pay the interpreter,
the imports and the kernel cache loads again (≈ 1 s). Forking is safe only while this
process runs no other Python thread (a lock held by one would stay held in the child), so
:func:`can_fork` checks that; callers run serially otherwise.

:func:`run_forked` runs calls side by side; :func:`helper` starts one piece of work now
(e.g. importing matplotlib and laying out a figure, on a core this process leaves idle)
and finishes it later with data sent to it.
"""

from __future__ import annotations

import os
import pickle
import signal
import struct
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


def run_forked(fn: Callable, items: Sequence) -> list:
    """``[fn(item) for item in items]``, each call in its own forked child, all at once.

    Results come back pickled through a pipe. An exception raised in a child is raised
    here (the first in item order); the warnings a child's filters let through are issued
    here, each distinct one once. A child that ends without a result (killed) is a
    :class:`HingelineError`. On any exception here (e.g. Ctrl-C) the children still
    running are terminated.
    """
    kids: list[tuple[int, int]] = []
    try:
        for item in items:
            r, w = os.pipe()
            pid = os.fork()
            if pid == 0:  # pragma: no cover - runs in the child (tested through its parent)
                try:
                    os.close(r)
                    _send(w, _outcome(fn, item))
                finally:
                    os._exit(0)  # never back into the parent's code (no atexit, no buffered output)
            os.close(w)
            kids.append((pid, r))
        outcomes = []
        while kids:
            pid, r = kids.pop(0)
            outcomes.append(_receive(r, pid))
    finally:
        for pid, r in kids:
            _end(pid, r)
    return _deliver(outcomes)


#: ``result()`` called without data: the data came with ``send``.
_UNSENT = object()


class _Forked:
    """:func:`helper` in a forked child."""

    def __init__(self, prepare: Callable[[], object], finish: Callable):
        to_r, self._to = os.pipe()
        self._back, back_w = os.pipe()
        self._pid = os.fork()
        if self._pid == 0:  # pragma: no cover - runs in the child (tested through its parent)
            try:
                os.close(self._to)
                os.close(self._back)

                def work(_):
                    state = prepare()
                    data = _read(to_r)  # (b"" when the parent ended without sending)
                    return finish(state, pickle.loads(data)) if data else None

                _send(back_w, _outcome(work, None))
            finally:
                os._exit(0)
        os.close(to_r)
        os.close(back_w)
        self._sent = False

    def send(self, data) -> None:
        """Hand ``data`` to ``finish`` in the child, which starts on it; :meth:`result`
        waits for the outcome (this process is free in between)."""
        if self._sent:
            raise RuntimeError("helper: data already sent")
        self._sent = True
        try:
            _write(self._to, pickle.dumps(data, protocol=pickle.HIGHEST_PROTOCOL))
        except BrokenPipeError:
            pass  # the child ended: _receive says how
        except BaseException:
            os.close(self._to)
            pid, self._pid = self._pid, None
            if pid is not None:
                _end(pid, self._back)
            raise
        os.close(self._to)

    def result(self, data=_UNSENT):
        if data is not _UNSENT:
            self.send(data)
        elif not self._sent:
            raise RuntimeError("helper: result() before send()")
        pid, self._pid = self._pid, None
        if pid is None:
            raise RuntimeError("helper: its outcome was already taken or cancelled")
        return _deliver([_receive(self._back, pid)])[0]

    def cancel(self) -> None:
        if self._pid is not None:
            pid, self._pid = self._pid, None
            if not self._sent:
                os.close(self._to)
            _end(pid, self._back)


class _Here:
    """:func:`helper` in this process."""

    def __init__(self, prepare: Callable[[], object], finish: Callable):
        self._state, self._finish = prepare(), finish
        self._data = _UNSENT

    def send(self, data) -> None:
        self._data = data

    def result(self, data=_UNSENT):
        if data is _UNSENT:
            data, self._data = self._data, _UNSENT
            if data is _UNSENT:
                raise RuntimeError("helper: result() before send()")
        return self._finish(self._state, data)

    def cancel(self) -> None:
        pass


def helper(prepare: Callable[[], object], finish: Callable[[object, object], object]):
    """``h.result(data)`` = ``finish(prepare(), data)``, with ``prepare()`` started now.

    ``h.send(data)`` then ``h.result()`` is the same, with this process free to go on while
    ``finish`` runs.

    In a forked child when :func:`can_fork` and more than one CPU is usable (``data`` and
    the result are pickled; errors and warnings come back as with :func:`run_forked`), else
    ``prepare()`` runs here at once. Call ``h.cancel()`` when the result is not wanted (it
    ends the child). Start it before forking workers: they inherit its pipes, which it
    therefore never reads to their end.
    """
    if can_fork() and usable_cpus() > 1:
        return _Forked(prepare, finish)
    return _Here(prepare, finish)


def _outcome(fn: Callable, arg) -> tuple:
    """``(ok, fn(arg) or the exception, warnings)``: what a child sends back."""
    with warnings.catch_warnings(record=True) as log:  # the inherited filters decide
        try:
            out = (True, fn(arg))
        except BaseException as e:  # noqa: BLE001 - everything goes back to the parent
            out = (False, e)
    return (*out, [(m.message, m.category, m.filename, m.lineno) for m in log])


def _send(fd: int, outcome: tuple) -> None:  # pragma: no cover - runs in the child
    try:
        data = pickle.dumps(outcome, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception as e:  # noqa: BLE001 - an unpicklable result or exception
        data = pickle.dumps((False, HingelineError(f"a worker's result could not be sent back ({e})"), outcome[2]))
    _write(fd, data)


def _write(fd: int, data: bytes) -> None:
    """One length-prefixed message (the reader does not wait for the pipe's end, which
    other children may hold open)."""
    view = memoryview(struct.pack("<Q", len(data)) + data)
    while view:
        view = view[os.write(fd, view):]


def _read(fd: int) -> bytes:
    """One message of :func:`_write` (``b""`` if the writer ended first)."""
    head = _read_n(fd, 8)
    return _read_n(fd, struct.unpack("<Q", head)[0]) if len(head) == 8 else b""


def _read_n(fd: int, n: int) -> bytes:
    parts, got = [], 0
    while got < n:
        b = os.read(fd, min(n - got, 1 << 20))
        if not b:
            break
        parts.append(b)
        got += len(b)
    return b"".join(parts)


def _receive(fd: int, pid: int) -> tuple:
    """A child's outcome, then the child reaped (ended if this is interrupted)."""
    try:
        data = _read(fd)
    except BaseException:
        _end(pid, fd)
        raise
    os.close(fd)
    _, status = os.waitpid(pid, 0)
    if not data:
        how = (f"signal {signal.Signals(-os.waitstatus_to_exitcode(status)).name}"
               if os.WIFSIGNALED(status) else f"exit status {os.waitstatus_to_exitcode(status)}")
        raise HingelineError(f"a worker process ended without its result ({how})")
    return pickle.loads(data)


def _end(pid: int, fd: int) -> None:
    """Terminate and reap a child whose result is not wanted."""
    try:
        os.kill(pid, signal.SIGTERM)
    except ProcessLookupError:
        pass
    os.close(fd)
    os.waitpid(pid, 0)


def _deliver(outcomes: list[tuple]) -> list:
    """The children's warnings issued here (each distinct one once), then the first
    exception raised, or the values."""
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
