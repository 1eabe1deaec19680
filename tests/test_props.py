"""Compiled JSBSim property access (hingeline.props) against the binding it bypasses."""

from __future__ import annotations

import threading
import warnings
import xml.etree.ElementTree as ET

import jsbsim
import numpy as np
import pytest
from numba import njit

import hingeline.cosim as cosim
from hingeline.cosim import _read_nodes, fly
from hingeline.fdm import late_throw_reason, load_fdm, quiet_stdout
from hingeline.logs import read_log
from hingeline.paths import resolve_script
from hingeline.props import exec_runner, gil_free_logging, node_table, set_double
from hingeline.sweep import grid, run_sweep


def _nodes(fdm, names):
    pm = fdm.get_property_manager()
    return [pm.get_node(n, False) for n in names]


def test_compiled_reads_and_writes_are_the_bindings():
    fdm, _ = load_fdm("doublet")
    fdm.run()
    ro = _nodes(fdm, ["position/h-sl-ft", "velocities/mach", "aero/qbar-psf", "fcs/canard-left-cmd-rad"])
    rw = _nodes(fdm, ["fcs/canard-left-pos-rad", "fcs/rudder-pos-rad"])
    tab = node_table({"ro": ro, "rw": rw}, writable="rw")
    if tab is None:
        pytest.skip("compiled property access not verified for this JSBSim build (binding used)")
    wrk = np.zeros(4)
    _read_nodes(tab.fns, tab.groups["ro"], wrk, 0)
    assert wrk.tolist() == [n.get_double_value() for n in ro]
    assert wrk[0] > 0 and 0 < wrk[1] < 2

    @njit
    def put(fns, nodes, v):
        for i in range(len(nodes)):
            set_double(fns[1], nodes[i], v[i])

    put(tab.fns, tab.groups["rw"], np.array([0.0123, -0.0456]))
    assert [n.get_double_value() for n in rw] == [0.0123, -0.0456]


def test_binding_fallback_when_asked(monkeypatch):
    fdm, _ = load_fdm("doublet")
    monkeypatch.setenv("HINGELINE_PROPERTY_BINDING", "1")
    assert node_table({"a": _nodes(fdm, ["velocities/mach"])}) is None


def test_run_through_the_pointer_is_the_bindings_run():
    """Two FDMs of the same script, one run by ``fdm.run()``, one by ``FGFDMExec::Run``
    called through the verified pointer: the same state frame after frame."""
    a, _ = load_fdm("doublet")
    b, _ = load_fdm("doublet")
    with quiet_stdout():
        a.run(), b.run()  # the trim (first frame) through the binding
    r = exec_runner(b)
    if r is None:
        pytest.skip("compiled FGFDMExec::Run not verified for this JSBSim build (binding used)")
    assert r.first_run() == (a.run(), True)
    names = ["position/h-sl-ft", "velocities/mach", "attitude/theta-rad", "velocities/q-rad_sec"]
    for _ in range(300):
        assert r.first_run()[0] == a.run()
        assert [b[n] for n in names] == [a[n] for n in names]
    assert b.get_sim_time() == a.get_sim_time() > 3.0


def test_no_compiled_run_when_asked(monkeypatch):
    fdm, _ = load_fdm("doublet")
    monkeypatch.setenv("HINGELINE_PROPERTY_BINDING", "1")
    assert exec_runner(fdm) is None


def _batches(monkeypatch):
    """Count the compiled multi-frame calls of the flights that follow."""
    n = [0]
    for name in ("_batch",):
        f0 = getattr(cosim, name)

        def counted(*a, f0=f0):
            n[0] += 1
            return f0(*a)

        monkeypatch.setattr(cosim, name, counted)
    return n


@pytest.mark.parametrize("arch,rate", [("ideal", None), ("eha", None), ("sha", 10.0), ("ema", None)])
def test_a_flight_is_bit_identical_through_either_path(arch, rate, monkeypatch):
    """Real JSBSim doublets: the compiled loop (JSBSim's Run, property I/O, plant and log row
    in one call for many frames) and the binding, a frame at a time, give the same log."""
    compiled = exec_runner(load_fdm("doublet")[0]) is not None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        batches = _batches(monkeypatch)
        # chunks fill mid-batch; the progress bar moves mid-batch too (ema)
        a = fly("doublet", arch, log_rate_hz=rate, chunk_rows=97, progress=arch == "ema")
        used = batches[0]
        monkeypatch.setenv("HINGELINE_PROPERTY_BINDING", "1")
        b = fly("doublet", arch, log_rate_hz=rate)
    if compiled:  # it flew many frames per call (returning for the 97-row chunks)
        assert 1 <= used < a.summary.frames // 50
    assert batches[0] == used  # the binding flight flew frame by frame
    assert a.ok and b.ok and len(a.log) > (100 if rate else 1000)
    np.testing.assert_array_equal(a.log.to_numpy(), b.log.to_numpy())
    assert a.summary.shaft_energy_J == b.summary.shaft_energy_J
    assert a.summary.frames == b.summary.frames


def test_a_sweep_is_bit_identical_to_binding_flights(tmp_path, monkeypatch):
    """Worker processes fly the compiled loop: each log equals a serial binding flight's."""
    tree = ET.parse(resolve_script("doublet"))
    tree.getroot().find("run").set("end", "3")
    script = tmp_path / "doublet-3s.xml"
    tree.write(script)
    pts = grid(alt_m=[3000.0], mach=[0.6, 0.8])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run_sweep(pts, scripts=[str(script)], architectures=["ideal", "eha"], out_dir=tmp_path / "s",
                  jobs=2, keep_logs=True, progress=False)
        monkeypatch.setenv("HINGELINE_PROPERTY_BINDING", "1")
        ref = {fly(str(script), a, alt_m=p["alt_m"], mach=p["mach"]).log.to_numpy().tobytes()
               for p in pts for a in ("ideal", "eha")}
    got = [read_log(p).to_numpy().tobytes() for p in (tmp_path / "s" / "logs").glob("*/log.parquet")]
    assert len(got) == 4 and len(ref) == 4
    assert set(got) == ref


def test_trims_after_the_first_frame_keep_the_binding(tmp_path):
    """A trim requested after the first frame could throw inside ``FGFDMExec::Run``: such a
    script flies on the binding, and its failing trim ends the flight as trim-failed."""
    fdm, path = load_fdm("doublet")
    with quiet_stdout():
        fdm.run()
    pm = fdm.get_property_manager()
    assert late_throw_reason(path, pm) is None  # the doublet trims at the first frame
    tree = ET.parse(path)
    trim = next(e for e in tree.getroot().iter("event") if e.get("name") == "trim")
    trim.find("condition").text = " simulation/sim-time-sec ge 0.3 "
    late = tmp_path / "late-trim.xml"
    tree.write(late)
    assert "procedure" in late_throw_reason(late, pm)
    trim.find("condition").text = " simulation/sim-time-sec ge 0.0 "
    ET.SubElement(trim, "delay").text = "0.2"
    tree.write(late)
    assert "procedure" in late_throw_reason(late, pm)
    trim.remove(trim.find("delay"))
    ET.SubElement(trim, "set", {"name": "hingeline/no-such-property", "value": "1"})
    tree.write(late)
    assert "does not exist" in late_throw_reason(late, pm)
    # an illegal trim mode at 0.3 s: JSBSim throws from Run(), a Python exception on the binding
    trim.remove(trim.findall("set")[-1])
    trim.find("condition").text = " simulation/sim-time-sec ge 0.3 "
    trim.find("set").set("value", "99")
    tree.write(late)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = fly(str(late), "eha", on_failure="return")
    assert f.status == "trim-failed" and "t = 0.3" in f.message


def _notify_script(tmp_path):
    """The doublet with a script event whose notify JSBSim prints at 0.5 s, mid-batch."""
    tree = ET.parse(resolve_script("doublet"))
    ev = ET.SubElement(tree.getroot().find("run"), "event", {"name": "halfway"})
    ET.SubElement(ev, "condition").text = " simulation/sim-time-sec ge 0.5 "
    ET.SubElement(ET.SubElement(ev, "notify"), "property").text = "velocities/mach"
    script = tmp_path / "notify.xml"
    tree.write(script)
    return script


def test_jsbsim_messages_print_the_same_from_the_compiled_loop(tmp_path, capfd, monkeypatch):
    """A script event's notify after the first frame, printed by JSBSim through the
    binding's logger while the compiled loop runs (the GIL released), reaches stdout as on
    the binding."""
    script = _notify_script(tmp_path)
    out = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for binding in ("0", "1"):
            monkeypatch.setenv("HINGELINE_PROPERTY_BINDING", binding)
            assert fly(str(script), "eha").ok
            out.append(capfd.readouterr().out)
    # (the first FDM of a process may print JSBSim's banner before: not the loop's)
    msg = [o[o.index("halfway"):] for o in out]
    assert "velocities/mach = 0.8" in msg[0]
    assert msg[0] == msg[1]


class _Recorder(jsbsim.FGLogger):
    """A Python logger that keeps every call, as a user's logger would."""

    def __init__(self):
        self.calls = []

    def set_level(self, level):
        super().set_level(level)
        self.calls.append(("level", int(level)))

    def file_location(self, filename, line):
        self.calls.append(("file", filename, line))

    def message(self, message):
        self.calls.append(("message", message))

    def format(self, format):
        self.calls.append(("format", int(format)))

    def flush(self):
        self.calls.append(("flush",))


def test_a_python_logger_gets_the_same_calls_from_the_gil_free_batches(tmp_path, monkeypatch):
    """The batches release the GIL; JSBSim's logging calls reach a Python logger through
    :class:`GilFreeLogging`'s callbacks, which take it: the logger sees the same calls, in
    the same order, as on the binding, and the callbacks did carry them."""
    if exec_runner(load_fdm("doublet")[0]) is None or gil_free_logging() is None:
        pytest.skip("compiled Run() or the GIL-free logger not verified for this JSBSim build")
    assert cosim._batch.targetoptions.get("nogil") is True
    script = _notify_script(tmp_path)
    seen, forwarded = [], []
    try:
        for binding in ("0", "1"):
            monkeypatch.setenv("HINGELINE_PROPERTY_BINDING", binding)
            rec = _Recorder()
            jsbsim.set_logger(rec)
            shim = gil_free_logging()
            before = shim.calls
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                assert fly(str(script), "eha").ok
            seen.append(rec.calls)
            forwarded.append(shim.calls - before)
    finally:
        jsbsim.set_logger(jsbsim.DefaultLogger())
    first = [next(i for i, c in enumerate(calls) if c[0] == "message" and "halfway" in c[1]) for calls in seen]
    assert seen[0][first[0]:] == seen[1][first[1]:]
    assert any("velocities/mach" in c[1] for c in seen[0][first[0]:] if c[0] == "message")
    assert forwarded[0] > 0 and forwarded[1] == 0  # compiled: through the callbacks; binding: not


def test_a_flight_in_another_thread_logs_through_jsbsims_console(tmp_path, capfd):
    """A thread other than the binding's keeps JSBSim's C++ console logger (no Python): the
    GIL-free batches need no callbacks there, and the notify reaches file descriptor 1."""
    script = _notify_script(tmp_path)
    box = []

    def flight():
        box.append(gil_free_logging())
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            box.append(fly(str(script), "eha").ok)

    t = threading.Thread(target=flight)
    t.start()
    t.join()
    if box[0] is not None:
        assert box[0].obj is None  # FGLogConsole: nothing to patch
    assert box[1] is True
    out = capfd.readouterr().out
    assert "velocities/mach = 0.8" in out[out.index("halfway"):]
