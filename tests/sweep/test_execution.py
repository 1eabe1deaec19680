"""The engines that run sweep tasks: batches, forked workers, a worker that dies.

These check the scheduling machinery with plain task functions (no flight: what a flight
computes is checked by tests/evals/test_sweep_equivalence.py, serial = pool = Dask).
"""

from __future__ import annotations

import os
import time

from hingeline.sweep.execution import BATCH_TARGET_S, PACE_WINDOW, Batches, execute, pool_context


def _echo(task: dict) -> dict:
    if "meet" in task:  # wait (60 s at most) until two workers have each taken a task
        meet = task["meet"]
        open(os.path.join(meet, str(os.getpid())), "w").close()
        deadline = time.monotonic() + 60.0
        while len(os.listdir(meet)) < 2 and time.monotonic() < deadline:
            time.sleep(0.005)
    time.sleep(task.get("sleep_s", 0.0))
    return {"key": task["key"], "status": "ok", "message": "", "summary": {"x": task["x"] * 2},
            "wall_s": task.get("sleep_s", 0.0), "worker_pid": os.getpid()}


def _die_on_7(task: dict) -> dict:
    if task["x"] == 7:
        os._exit(11)  # as a crash inside JSBSim would
    return _echo(task)


def test_batches_grow_to_the_target_and_shrink_at_the_end():
    tasks = [{"key": str(i)} for i in range(200)]
    b = Batches(tasks, workers=2)
    first = b.next()
    assert len(first) == 1  # nothing measured yet
    b.record([{"wall_s": 0.01}])
    sizes = [len(first)]
    while b:
        sizes.append(len(b.next()))
    assert sum(sizes) == 200
    assert max(sizes) == int(BATCH_TARGET_S / 0.01)
    assert sizes[-1] == 1 and sizes[-2] <= 2  # the tail: single tasks
    # every task exactly once, in order
    b = Batches(tasks, workers=2)
    out = []
    while b:
        out += b.next()
    assert out == tasks


def test_batches_follow_recent_flights_not_the_kernel_loading_first_ones():
    tasks = [{"key": str(i)} for i in range(2000)]
    b = Batches(tasks, workers=2)
    # each worker's first flight loads the kernels: 0.5 s against 10 ms flights
    b.record([{"wall_s": 0.5}, {"wall_s": 0.5}] + [{"wall_s": 0.01}] * 10)
    assert b.size() == int(BATCH_TARGET_S / 0.01)  # a mean of all (0.09 s) would give 2
    # flights that get longer (another architecture): the batches shrink within a window
    b.record([{"wall_s": 0.1}] * PACE_WINDOW)
    assert b.size() == int(BATCH_TARGET_S / 0.1)


def test_pool_forks_when_alone_and_keeps_every_record(tmp_path):
    # In a fresh process (alone): fork on Linux. Here, an earlier test may have left a
    # thread behind (Dask keeps its 'Dask-Offload' executor thread after a cluster
    # closes), and then forking is unsafe: spawn.
    import subprocess
    import sys
    import threading

    code = "from hingeline.sweep.execution import pool_context; print(pool_context().get_start_method())"
    alone = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert alone.stdout.strip() == ("fork" if os.uname().sysname == "Linux" else "spawn")
    if threading.active_count() > 1:
        assert pool_context().get_start_method() == "spawn"
    # the tasks meet: a loaded machine may start the second worker after the first has
    # finished short tasks alone, and both must take some
    tasks = [{"key": f"k{i}", "x": i, "sleep_s": 0.002, "meet": str(tmp_path)} for i in range(60)]
    got = dict((t["key"], r) for t, r in execute(tasks, jobs=2, fn=_echo))
    assert sorted(got) == sorted(t["key"] for t in tasks)
    assert all(got[t["key"]]["summary"]["x"] == 2 * t["x"] for t in tasks)
    assert len({r["worker_pid"] for r in got.values()}) == 2


def test_dead_worker_is_named_and_the_others_complete():
    tasks = [{"key": f"k{i}", "x": i} for i in range(12)]
    got = dict((t["key"], r) for t, r in execute(tasks, jobs=2, fn=_die_on_7))
    assert sorted(got) == sorted(t["key"] for t in tasks)
    dead = got.pop("k7")
    assert dead["status"] == "error" and "worker process died" in dead["message"] and dead["transient"]
    assert all(r["status"] == "ok" for r in got.values())
