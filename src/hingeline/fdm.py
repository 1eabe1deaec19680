"""Loading a JSBSim script into an FDM: the files checked, the envelope point and property
overrides set, the initial conditions run, each failure one line naming its cause.

The co-simulation (:mod:`hingeline.cosim`) and ``check-aircraft`` (:mod:`hingeline.aircraft`)
load their flights here; JSBSim's C++ output is kept off the terminal by :func:`quiet_stdout`.
"""

from __future__ import annotations

import math
import os
import sys
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from contextlib import contextmanager
from pathlib import Path

from .errors import HingelineError
from .paths import jsbsim_root, resolve_script, script_aircraft
from .units import M_TO_FT


@contextmanager
def quiet_stdout(enabled: bool = True):
    """Silence JSBSim's C++ banner and messages on file descriptor 1."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def script_end_time(path: Path) -> float:
    """The ``<run end=…>`` time of a JSBSim script [s] (``inf`` if absent or unreadable)."""
    try:
        run = ET.parse(path).getroot().find("run")
        return float(run.get("end")) if run is not None and run.get("end") else math.inf
    except (ET.ParseError, ValueError, OSError):
        return math.inf


def check_script_xml(path: Path) -> None:
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise HingelineError(f"script: {path} is not valid XML ({e})") from None
    if root.tag != "runscript":
        raise HingelineError(f"script: {path} is not a JSBSim script (root element <{root.tag}>, expected <runscript>)")


def load_failure_message(path: Path, root: Path) -> str:
    """Why JSBSim could not load a script, naming its aircraft and the root searched."""
    ac = script_aircraft(path)
    if ac and not (root / "aircraft" / ac / f"{ac}.xml").is_file():
        return (f"script: {path.name} flies aircraft {ac!r}, not found in {root / 'aircraft'} "
                "(give the JSBSim root that holds it with --root)")
    what = f"aircraft {ac!r} in {root / 'aircraft'}" if ac else "its aircraft"
    return f"script: JSBSim could not load {path} ({what} or its initialisation file missing or malformed)"


def load_fdm(script, root=None, alt_m=None, mach=None, properties: Mapping | None = None,
             quiet: bool = True):
    """Load a JSBSim script with the given envelope point and property overrides, run its IC.

    Returns ``(fdm, script_path)``. Missing or malformed files, unknown properties and a
    failed initialisation raise :class:`HingelineError` with one line naming the cause.
    """
    import jsbsim

    root = Path(root).resolve() if root is not None else jsbsim_root()
    if not root.is_dir():
        raise HingelineError(f"root: directory not found: {root}")
    path = resolve_script(script, root)
    check_script_xml(path)
    with quiet_stdout(quiet):
        fdm = jsbsim.FGFDMExec(str(root))
        fdm.set_debug_level(0)
        try:
            ok = fdm.load_script(str(path))
        except Exception as e:  # JSBSim raises its own BaseError subclasses
            raise HingelineError(f"script: JSBSim could not load {path}: {str(e).strip().splitlines()[0] if str(e).strip() else e.__class__.__name__}") from None
    if not ok:
        raise HingelineError(load_failure_message(path, root))
    pm = fdm.get_property_manager()
    if alt_m is not None:
        fdm["ic/h-sl-ft"] = float(alt_m) * M_TO_FT
    if mach is not None:
        fdm["ic/mach"] = float(mach)
    for k, v in (properties or {}).items():
        if not pm.hasNode(k):
            raise HingelineError(f"properties: unknown JSBSim property {k!r} in {path.name}")
        fdm[k] = float(v)
    with quiet_stdout(quiet):
        try:
            ok = fdm.run_ic()
        except Exception as e:
            raise HingelineError(f"script: initial conditions of {path.name} failed: {e}") from None
    if not ok:
        raise HingelineError(f"script: initial conditions of {path.name} failed")
    return fdm, path


#: Script properties whose setting runs a JSBSim procedure that throws when it fails
#: (``simulation/do_simple_trim``: ``TrimFailureException``; the linearisation likewise).
_PROCEDURE_PREFIX = "simulation/do_"
_FIRST_FRAME_OPS = ("ge", ">=", "gt", ">")


def _fires_on_first_frame(event) -> bool:
    """An event that fires once, at the first frame (``sim-time-sec ge x``, ``x <= 0``; no
    delay, no ramp, not continuous)."""
    cond = event.find("condition")
    if cond is None or len(cond) or event.get("continuous") == "true":
        return False
    delay = event.find("delay")
    if delay is not None and float(delay.text or 0) > 0:
        return False
    actions = [s.get("action", "").lower() for s in event.findall("set")]
    if any("ramp" in a or "exp" in a for a in actions):  # JSBSim's own matching
        return False
    tokens = (cond.text or "").split()
    try:
        return (len(tokens) == 3 and tokens[0] == "simulation/sim-time-sec"
                and tokens[1] in _FIRST_FRAME_OPS and float(tokens[2]) <= 0.0)
    except ValueError:
        return False


def late_throw_reason(path: Path, pm) -> str | None:
    """Why ``FGFDMExec::Run()`` of this script may throw after its first frame, or ``None``.

    JSBSim throws from ``Run()`` when a trim (or linearisation) an event requests fails,
    and when an event sets or tests a property that does not exist (late binding). A C++
    exception cannot cross compiled (numba) frames, so the co-simulation calls ``Run()``
    from compiled code only when this is ``None``: every ``simulation/do_*`` event fires at
    the first frame (which runs through the binding) and every property the events set or
    test exists once that frame has run (``pm``: the property manager).
    """
    try:
        events = ET.parse(path).getroot().iter("event")
        for ev in events:
            sets = [s.get("name", "").strip() for s in ev.findall("set")]
            if any(s.startswith(_PROCEDURE_PREFIX) for s in sets) and not _fires_on_first_frame(ev):
                return f"event {ev.get('name')!r} runs a JSBSim procedure after the first frame"
            if any(ev.iter("function")):
                return f"event {ev.get('name')!r} sets a function's value"
            tested = []
            for c in [*ev.iter("condition"), *ev.iter("test")]:
                tested += [w.lstrip("-") for w in (c.text or "").split() if "/" in w]
            for name in sets + tested:
                if not pm.hasNode(name):
                    return f"event {ev.get('name')!r}: property {name} does not exist yet"
    except (ET.ParseError, ValueError, OSError) as e:
        return f"script not readable ({e.__class__.__name__})"
    return None
