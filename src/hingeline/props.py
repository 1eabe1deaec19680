"""JSBSim property reads and writes from compiled code, for the co-simulation frame.

Each frame the co-simulation reads 14 properties (7 commands, 7 hinge moments), writes 7
(surface positions) and, on logged frames, reads 16 more (flight state). Through the Python
binding each access is a Python call (measured in the flight loop: ≈ 0.1–0.2 µs each, ≈ 4 µs
of a ≈ 12 µs JSBSim frame). The binding's property node objects hold a pointer to the C++
``SGPropertyNode``; the library exports ``SGPropertyNode::getDoubleValue() const`` and
``SGPropertyNode::setDoubleValue(double)``. :class:`NodeTable` takes those addresses once so
that a numba kernel calls the same C++ functions the binding calls (:func:`get_double`,
:func:`set_double`), about 5 ns each, with no Python in between.

The pointer lives inside the binding's object, at an offset that is a property of the
binding's build, not a public API. It is used only where it was verified: a known JSBSim
version, the object size of that build, and at start-up every node read both ways must
agree, and a write through the pointer must be seen by the binding. Anything else (another
JSBSim version, missing symbols, ``HINGELINE_PROPERTY_BINDING=1`` in the environment) gives
``None`` from :func:`node_table`, and the caller uses the binding as before.

``bool JSBSim::FGFDMExec::Run()`` is called the same way (:func:`run_exec`, :func:`exec_runner`),
so that the co-simulation flies many frames in one compiled call. The C++ object is the
binding's ``thisptr`` (offset 24 in its 40-byte ``FGFDMExec`` object, equal to the base
class's ``baseptr`` at 16), used only when its first word is the address of the exported
``FGFDMExec`` vtable + 16 and, after the first call through it, the binding's simulated
time has advanced by exactly ``dt``. Those calls release the GIL (the log writer's thread
runs beside them); JSBSim's messages still reach the binding's Python logger, as before,
through :class:`GilFreeLogging` (callbacks that take the GIL). Hazards, and the rule against
them:

* a C++ exception cannot unwind through numba's frames: thrown inside ``Run()`` it would
  abort the process. ``Run()`` throws when a trim a script event requests fails
  (``simulation/do_simple_trim``: ``TrimFailureException``), when an event sets or tests a
  property that does not exist, when an event's function fails, and on aircraft-definition
  errors found at run time (a late-bound property that never appears, a non-0/1 input of a
  logic function). The co-simulation therefore calls ``Run()`` through the pointer only
  after the first frame (run by the binding: it carries the scripts' trims) and only for
  scripts whose ``simulation/do_*`` events all fire at that first frame and whose event
  properties all exist then (:func:`hingeline.fdm.late_throw_reason`); other scripts fly on
  the binding, frame by frame. An aircraft whose definition throws only later in flight is
  not detected: fly it with ``HINGELINE_PROPERTY_BINDING=1`` to get JSBSim's message;
* Ctrl-C: Python handles a signal only between bytecodes, so a compiled call must return
  often; the co-simulation's calls return at every state check (10 frames).
"""

from __future__ import annotations

import ctypes
import functools
import os

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

#: JSBSim versions whose binding layout was checked (FGPropertyNode: PyObject header,
#: Cython vtable pointer, then the SGSharedPtr<SGPropertyNode> holding the raw pointer).
VERIFIED_VERSIONS = ("1.3.3",)
_NODE_PTR_OFFSET = 24
_NODE_BASICSIZE = 32
_GET = "_ZNK14SGPropertyNode14getDoubleValueEv"   # double SGPropertyNode::getDoubleValue() const
_SET = "_ZN14SGPropertyNode14setDoubleValueEd"    # bool SGPropertyNode::setDoubleValue(double)


@intrinsic
def get_double(typingctx, fn, node):
    """``((double (*)(void *)) fn)(node)``: the value of property node ``node``."""
    sig = types.float64(types.intp, types.intp)

    def codegen(context, builder, signature, args):
        vp = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.DoubleType(), [vp])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(f, [builder.inttoptr(args[1], vp)])

    return sig, codegen


@intrinsic
def set_double(typingctx, fn, node, value):
    """``((bool (*)(void *, double)) fn)(node, value)``; the result is not used."""
    sig = types.void(types.intp, types.intp, types.float64)

    def codegen(context, builder, signature, args):
        vp = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.IntType(8), [vp, ir.DoubleType()])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(f, [builder.inttoptr(args[1], vp), args[2]])
        return context.get_dummy_value()

    return sig, codegen


class NodeTable:
    """Addresses for compiled property access: ``fns = [get, set]`` and one ``intp`` array of
    node pointers per group. Keeps the binding's node objects alive (they own the nodes)."""

    def __init__(self, fns: np.ndarray, groups: dict[str, np.ndarray], keep: list):
        self.fns = fns
        self.groups = groups
        self._keep = keep


@functools.cache
def _binding_library():
    """The binding's C++ library (``jsbsim._jsbsim``) opened with ctypes, or ``None`` for a
    JSBSim version whose layout was not checked (:data:`VERIFIED_VERSIONS`)."""
    import jsbsim

    if getattr(jsbsim, "__version__", None) not in VERIFIED_VERSIONS:
        return None
    path = getattr(getattr(jsbsim, "_jsbsim", None), "__file__", None)
    if path is None:
        return None
    try:
        return ctypes.CDLL(path)
    except OSError:
        return None


def _symbols(*names: str) -> tuple[int, ...] | None:
    """The addresses of exported symbols of the binding's library, or ``None`` where the
    library is not verified or one is missing (or null)."""
    so = _binding_library()
    if so is None:
        return None
    try:
        addr = tuple(ctypes.cast(getattr(so, n), ctypes.c_void_p).value for n in names)
    except AttributeError:
        return None
    return addr if all(addr) else None


def _pointer(node) -> int | None:
    if type(node).__basicsize__ != _NODE_BASICSIZE:
        return None
    return ctypes.c_void_p.from_address(id(node) + _NODE_PTR_OFFSET).value


def node_table(groups: dict[str, list], writable: str | None = None) -> NodeTable | None:
    """A :class:`NodeTable` for ``{group: [FGPropertyNode, ...]}``, or ``None`` where compiled
    access is not verified (then use the binding).

    Every node is read through its pointer and through the binding (values must be equal,
    NaN for NaN); in the ``writable`` group each node is written its own value through the
    pointer and read back through the binding.
    """
    if os.environ.get("HINGELINE_PROPERTY_BINDING") == "1":
        return None
    addr = _symbols(_GET, _SET)
    if addr is None:
        return None
    get = ctypes.CFUNCTYPE(ctypes.c_double, ctypes.c_void_p)(addr[0])
    put = ctypes.CFUNCTYPE(ctypes.c_bool, ctypes.c_void_p, ctypes.c_double)(addr[1])
    out, keep = {}, []
    for name, nodes in groups.items():
        ptrs = []
        for n in nodes:
            p = _pointer(n)
            if not p:
                return None
            a, b = get(p), n.get_double_value()
            if not (a == b or (a != a and b != b)):
                return None
            if name == writable:
                probe = b + 1.0 if b == b else 0.0
                put(p, probe)
                ok = n.get_double_value() == probe
                n.set_double_value(b)
                if not ok:
                    return None
            ptrs.append(p)
            keep.append(n)
        out[name] = np.array(ptrs, dtype=np.intp)
    return NodeTable(np.array(addr, dtype=np.intp), out, keep)


# -- FGFDMExec::Run from compiled code ---------------------------------------------------
#: The binding's FGFDMExec object: PyObject header, FGJSBBase.baseptr, FGFDMExec.thisptr
#: (the same C++ object: single inheritance), the property cache.
_EXEC_BASE_OFFSET = 16
_EXEC_PTR_OFFSET = 24
_EXEC_BASICSIZE = 40
_RUN = "_ZN6JSBSim9FGFDMExec3RunEv"      # bool JSBSim::FGFDMExec::Run()
_VTABLE = "_ZTVN6JSBSim9FGFDMExecE"       # vtable for JSBSim::FGFDMExec
#: Itanium C++ ABI: an object's vtable pointer points past the offset-to-top and RTTI words.
_VPTR_SKIP = 16


@intrinsic
def run_exec(typingctx, fn, exe):
    """``((bool (*)(void *)) fn)(exe)``: one JSBSim frame, ``FGFDMExec::Run()`` (true while
    the script runs). Without the GIL only while :class:`GilFreeLogging` is in effect: JSBSim's
    messages go to the binding's Python logger."""
    sig = types.boolean(types.intp, types.intp)

    def codegen(context, builder, signature, args):
        vp = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.IntType(8), [vp])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        r = builder.call(f, [builder.inttoptr(args[1], vp)])
        return builder.icmp_unsigned("!=", r, ir.Constant(ir.IntType(8), 0))

    return sig, codegen


@njit(cache=True)
def _run_once(fn, exe):
    return run_exec(fn, exe)


class ExecRunner:
    """``FGFDMExec::Run`` for compiled code: the function address ``fn`` and the C++ object
    ``exe`` of one binding FGFDMExec (kept alive here). :meth:`first_run` must succeed
    before either is used in a loop."""

    def __init__(self, fdm, fn: int, exe: int):
        self.fn = fn
        self.exe = exe
        self._fdm = fdm
        self.verified = False

    def first_run(self) -> tuple[bool, bool]:
        """Run one frame through the pointer: ``(running, verified)``; verified when the
        binding's simulated time advanced by exactly its ``dt`` (else use the binding)."""
        fdm = self._fdm
        t0, dt = fdm.get_sim_time(), fdm.get_delta_t()
        running = bool(_run_once(self.fn, self.exe))
        self.verified = fdm.get_sim_time() == t0 + dt
        return running, self.verified


def exec_runner(fdm) -> ExecRunner | None:
    """An :class:`ExecRunner` for the binding's ``fdm``, or ``None`` where calling its
    ``Run()`` from compiled code is not verified (then call ``fdm.run()``): a known JSBSim
    version and object size, the exported symbols found, and the C++ object's vtable
    pointer that of ``FGFDMExec``. ``HINGELINE_PROPERTY_BINDING=1`` gives ``None`` too, and
    ``HINGELINE_COMPILED_RUN=0`` (``Run()`` through the binding, the property I/O still compiled:
    the frame-by-frame loop, for comparison)."""
    if os.environ.get("HINGELINE_PROPERTY_BINDING") == "1" or os.environ.get("HINGELINE_COMPILED_RUN") == "0":
        return None
    if type(fdm).__basicsize__ != _EXEC_BASICSIZE:
        return None
    addr = _symbols(_RUN, _VTABLE)
    if addr is None:
        return None
    fn, vtable = addr
    word = ctypes.c_void_p.from_address
    exe = word(id(fdm) + _EXEC_PTR_OFFSET).value
    if not exe or word(id(fdm) + _EXEC_BASE_OFFSET).value != exe:
        return None
    if word(exe).value != vtable + _VPTR_SKIP:
        return None
    return ExecRunner(fdm, fn, exe)


# -- JSBSim's logger while a compiled call runs without the GIL ---------------------------
#: ``std::shared_ptr<FGLogger> JSBSim::GetLogger()``: the calling thread's logger (JSBSim keeps
#: one per thread; the binding installs a ``PyLogger`` in the thread that imports it, other
#: threads keep the C++ ``FGLogConsole``).
_GET_LOGGER = "_ZN6JSBSim9GetLoggerEv"
#: The destructor of the ``shared_ptr`` copy :data:`_GET_LOGGER` returns (type-erased: it only
#: releases the control block, so the ``PyLogger`` instantiation serves any logger).
_SHARED_PTR_DTOR = "_ZNSt10shared_ptrIN6JSBSim8PyLoggerEED1Ev"
_PYLOGGER_VTABLE = "_ZTVN6JSBSim8PyLoggerE"
_CONSOLE_VTABLE = "_ZTVN6JSBSim12FGLogConsoleE"
#: ``PyLogger``'s vtable: offset-to-top, RTTI, then the virtual functions in declaration order
#: (FGLog.h: ~FGLogger twice (complete, deleting), SetLevel, FileLocation, Message, Format, Flush).
_VT_WORDS = 9
_VT_SET_LEVEL, _VT_FILE_LOCATION, _VT_MESSAGE, _VT_FORMAT, _VT_FLUSH = range(4, 9)
_PYLOGGER_METHODS = {
    _VT_SET_LEVEL: ("_ZN6JSBSim8PyLogger8SetLevelENS_8LogLevelE", (ctypes.c_int,)),
    _VT_FILE_LOCATION: ("_ZN6JSBSim8PyLogger12FileLocationERKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEEi",
                        (ctypes.c_void_p, ctypes.c_int)),
    _VT_MESSAGE: ("_ZN6JSBSim8PyLogger7MessageERKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEE",
                  (ctypes.c_void_p,)),
    _VT_FORMAT: ("_ZN6JSBSim8PyLogger6FormatENS_9LogFormatE", (ctypes.c_int,)),
    _VT_FLUSH: ("_ZN6JSBSim8PyLogger5FlushEv", ()),
}


class GilFreeLogging:
    """Makes the calling thread's JSBSim logger safe to call while the GIL is released.

    The binding's ``PyLogger`` calls the Python logger (``jsbsim.DefaultLogger``, or one set
    with ``jsbsim.set_logger``) from C++ without taking the GIL: reached from a compiled call
    that released it (a script's notify in the middle of a batch of frames), that crashes the
    process. While :meth:`enter` … :meth:`exit` are in effect, the logger object's vtable
    pointer points at a copy of ``PyLogger``'s vtable whose five logging slots are ctypes
    callbacks: each takes the GIL (ctypes does) and calls the original ``PyLogger`` method,
    which calls the same Python logger as before, so the output is the same, in the same
    order. An exception the Python logger raises is kept and raised by :meth:`exit`. A
    thread whose logger is JSBSim's C++ ``FGLogConsole`` needs nothing (it never calls
    Python). Use :func:`gil_free_logging` to get one, or ``None`` where this is not verified.
    """

    def __init__(self, obj: int | None, vptr: int | None, shim_vptr: int | None):
        self.obj = obj            # the PyLogger C++ object (None: FGLogConsole, nothing to do)
        self._vptr = vptr
        self._shim_vptr = shim_vptr
        self.pending: BaseException | None = None
        self.calls = 0            # logging calls that came through the callbacks

    def enter(self) -> None:
        if self.obj is not None:
            ctypes.c_void_p.from_address(self.obj).value = self._shim_vptr

    def exit(self) -> None:
        """Restore the vtable pointer; raise what the Python logger raised meanwhile."""
        if self.obj is not None:
            ctypes.c_void_p.from_address(self.obj).value = self._vptr
        if self.pending is not None:
            exc, self.pending = self.pending, None
            raise exc


class _Shim:
    """The vtable copy and its callbacks (one per process: they must outlive every use)."""

    def __init__(self, so, vtable: int):
        word = ctypes.c_void_p.from_address
        self.vtable = vtable
        self.words = (ctypes.c_void_p * _VT_WORDS)(*[word(vtable + 8 * i).value for i in range(_VT_WORDS)])
        self.owners: dict[int, GilFreeLogging] = {}  # by C++ object: one logger per thread
        self._keep = []
        for slot, (name, args) in _PYLOGGER_METHODS.items():
            addr = ctypes.cast(getattr(so, name), ctypes.c_void_p).value
            if not addr or self.words[slot] != addr:
                raise LookupError(name)
            # PYFUNCTYPE: called with the GIL held, and it is not released around the call
            original = ctypes.PYFUNCTYPE(None, ctypes.c_void_p, *args)(addr)
            callback = ctypes.CFUNCTYPE(None, ctypes.c_void_p, *args)(self._forward(original))
            self._keep += [original, callback]
            self.words[slot] = ctypes.cast(callback, ctypes.c_void_p).value
        self.vptr = ctypes.addressof(self.words) + _VPTR_SKIP

    def _forward(self, original):
        def call(this, *args):
            owner = self.owners.get(this)
            try:
                original(this, *args)
            except BaseException as e:  # noqa: BLE001 (kept for GilFreeLogging.exit to raise)
                if owner is not None and owner.pending is None:
                    owner.pending = e
            if owner is not None:
                owner.calls += 1
        return call


@functools.cache
def _logger_lib():
    """``(get_logger, release, shim, console_vptr)`` for this JSBSim build: ctypes calls of
    ``GetLogger`` and of the ``shared_ptr`` destructor, the :class:`_Shim`, and the vtable
    pointer of an ``FGLogConsole``; or ``None``."""
    import platform

    # x86-64 System V only: GetLogger returns its shared_ptr through a hidden pointer passed
    # as the first argument, which a ctypes call can pass (on AArch64 it goes in x8).
    if platform.machine() not in ("x86_64", "AMD64"):
        return None
    addr = _symbols(_GET_LOGGER, _SHARED_PTR_DTOR, _PYLOGGER_VTABLE, _CONSOLE_VTABLE)
    if addr is None:
        return None
    get_logger, dtor, pylogger_vtable, console_vtable = addr
    try:
        shim = _Shim(_binding_library(), pylogger_vtable)
    except (AttributeError, LookupError):
        return None
    return (ctypes.CFUNCTYPE(None, ctypes.c_void_p)(get_logger), ctypes.CFUNCTYPE(None, ctypes.c_void_p)(dtor),
            shim, console_vtable + _VPTR_SKIP)


def gil_free_logging() -> GilFreeLogging | None:
    """A :class:`GilFreeLogging` for the calling thread's JSBSim logger, or ``None`` where it
    is not verified (another JSBSim build or platform, or a logger that is neither the
    binding's ``PyLogger`` nor ``FGLogConsole``): then compiled calls keep the GIL."""
    lib = _logger_lib()
    if lib is None:
        return None
    get_logger, release, shim, console_vptr = lib
    sp = (ctypes.c_void_p * 2)()
    get_logger(sp)  # a copy of the thread's shared_ptr: the object stays alive until released
    try:
        obj = sp[0]
        vptr = ctypes.c_void_p.from_address(obj).value if obj else None
    finally:
        release(sp)
    if vptr == console_vptr:
        return GilFreeLogging(None, None, None)
    if vptr != shim.vtable + _VPTR_SKIP:
        return None
    g = shim.owners.get(obj)
    if g is None:  # one per logger object: its calls counted across flights
        g = shim.owners[obj] = GilFreeLogging(obj, vptr, shim.vptr)
    return g
