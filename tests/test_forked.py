"""hingeline.forked: work in forked children, results and errors back in the parent.

Each check runs in a fresh interpreter: forking the test runner itself (pytest-xdist keeps
threads alive) is what :func:`hingeline.forked.can_fork` refuses.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
import threading

from hingeline.forked import can_fork


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=120)


def test_results_in_item_order_from_other_processes():
    p = _python("""
        import os
        from hingeline.forked import run_forked
        parent = os.getpid()
        out = run_forked(lambda x: (x * x, os.getpid()), [3, 1, 2])
        assert [v for v, _ in out] == [9, 1, 4], out
        pids = {pid for _, pid in out}
        assert parent not in pids and len(pids) == 3, (parent, pids)
        print("ok")
    """)
    assert p.returncode == 0 and p.stdout.strip() == "ok", p.stderr


def test_a_helper_prepares_at_once_in_another_process_and_finishes_with_what_it_is_sent(tmp_path):
    p = _python(f"""
        import os, time
        from pathlib import Path
        from hingeline.errors import HingelineError
        from hingeline.forked import helper, run_forked
        flag = Path({str(tmp_path / "prepared")!r})
        def prepare():
            flag.write_text(str(os.getpid()))
            return 10
        h = helper(prepare, lambda state, data: (state + data, os.getpid()))
        for _ in range(500):  # prepared before it was sent anything
            if flag.exists() and flag.read_text():
                break
            time.sleep(0.01)
        assert run_forked(lambda x: x + 1, [1, 2]) == [2, 3]  # workers forked meanwhile
        value, pid = h.result(5)
        assert value == 15 and pid == int(flag.read_text()) != os.getpid(), (value, pid)
        h.cancel()  # nothing left to end
        bad = helper(lambda: None, lambda state, data: 1 / data)
        try:
            bad.result(0)
        except ZeroDivisionError:
            print("raised")
        idle = helper(lambda: time.sleep(30), lambda state, data: data)
        idle.cancel()
        print("ok")
    """)
    assert p.returncode == 0 and p.stdout.split() == ["raised", "ok"], p.stderr


def test_a_helper_sent_its_data_finishes_while_this_process_goes_on(tmp_path):
    p = _python(f"""
        import os, time
        from pathlib import Path
        from hingeline.forked import helper
        done = Path({str(tmp_path / "finished")!r})
        def finish(state, data):
            done.write_text(str(state + data))
            return os.getpid()
        h = helper(lambda: 1, finish)
        h.send(41)
        for _ in range(1000):  # finished before result() was asked for
            if done.exists() and done.read_text():
                break
            time.sleep(0.01)
        assert done.read_text() == "42"
        assert h.result() != os.getpid()
        try:
            h.send(1)
        except RuntimeError:
            print("once")
        print("ok")
    """)
    assert p.returncode == 0 and p.stdout.split() == ["once", "ok"], p.stderr


def test_a_child_error_is_raised_in_the_parent_and_its_warnings_issued_once():
    p = _python("""
        import warnings
        from hingeline.errors import HingelineError
        from hingeline.forked import run_forked
        def work(x):
            warnings.warn("same in every child", UserWarning)
            if x == 2:
                raise HingelineError("design 2: bad")
            return x
        with warnings.catch_warnings(record=True) as log:
            warnings.simplefilter("always")
            try:
                run_forked(work, [1, 2, 3])
            except HingelineError as e:
                print(e)
        print(len([w for w in log if str(w.message) == "same in every child"]))
    """)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split("\n")[:2] == ["design 2: bad", "1"]


def test_a_killed_child_is_one_error_line():
    p = _python("""
        import os, signal
        from hingeline.errors import HingelineError
        from hingeline.forked import run_forked
        try:
            run_forked(lambda x: os.kill(os.getpid(), signal.SIGKILL) if x else 0, [0, 1])
        except HingelineError as e:
            print(e)
    """)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "a worker process ended without its result (signal SIGKILL)"


def test_no_fork_while_another_thread_runs():
    stop = threading.Event()
    t = threading.Thread(target=stop.wait)
    t.start()
    try:
        assert not can_fork()
    finally:
        stop.set()
        t.join()
