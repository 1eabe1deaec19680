"""Where a co-simulation frame's time goes: JSBSim alone (through the binding and through the
compiled ``FGFDMExec::Run`` pointer), and a flight split into its compiled multi-frame calls
and the Python around them.

All times are the main thread's CPU time (``time.thread_time``: the log-writer thread and the
other jobs of a shared machine are left out), per frame of the script (default: the mission),
best of ``--repeat``:

* ``bare binding``: ``while fdm.run(): pass``, what ``benchmarks/cosim_overhead.py`` calls bare;
* ``bare pointer``: the same frames run by one compiled loop calling ``FGFDMExec::Run``
  (:mod:`hingeline.props`), with ``hingeline/external-actuators`` 0 (JSBSim's actuators, as
  bare) and 1 (as in co-simulation: the surfaces wait for the plant);
* per technology and log rate: the flight (:func:`hingeline.fly`, log to disk), the part spent
  inside the compiled batch calls (JSBSim's ``Run``, property I/O, plant, log rows, checks;
  beyond JSBSim alone: external actuators 1 with a plant, 0 for ``ideal``) and the rest
  (start-up, Python between batches, log chunks handed over, summary).

The last line is one JSON object. Usage: ``python benchmarks/frame_loop.py [--script mission]
[--repeat 2] [--archs ideal,sha,ema,eha]``.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
import warnings

from numba import njit

import hingeline.cosim as cosim
from hingeline.fdm import load_fdm, quiet_stdout
from hingeline.props import exec_runner, run_exec


@njit
def _run_all(fn, exe):
    n = 0
    while run_exec(fn, exe):
        n += 1
    return n


def bare(script: str, pointer: bool, external: float = 0.0) -> float:
    """Main-thread CPU time per frame [µs] of JSBSim alone, after the first frame."""
    fdm, _ = load_fdm(script)
    with quiet_stdout():
        fdm.run()
    fdm["hingeline/external-actuators"] = external
    r = exec_runner(fdm) if pointer else None
    if pointer and r is None:
        raise SystemExit("compiled FGFDMExec::Run not verified for this JSBSim build")
    t0 = time.thread_time()
    if pointer:
        n = _run_all(r.fn, r.exe)
    else:
        n = 0
        while fdm.run():
            n += 1
    return (time.thread_time() - t0) / n * 1e6


def flight(script: str, arch: str, rate: float | None) -> tuple[float, float, int]:
    """(total, inside the batch calls) main-thread CPU time [s] and the frames of a flight."""
    inside = [0.0]
    originals = {n: getattr(cosim, n) for n in ("_batch",)}

    def timed(f0):
        def call(*a):
            t0 = time.thread_time()
            try:
                return f0(*a)
            finally:
                inside[0] += time.thread_time() - t0
        return call

    try:
        for n, f0 in originals.items():
            setattr(cosim, n, timed(f0))
        with tempfile.TemporaryDirectory() as d:
            t0 = time.thread_time()
            f = cosim.fly(script, arch, out_dir=d, log_rate_hz=rate)
            total = time.thread_time() - t0
    finally:
        for n, f0 in originals.items():
            setattr(cosim, n, f0)
    if f.status != "ok":
        raise SystemExit(f"{arch}: flight ended {f.status}")
    return total, inside[0], f.summary.frames


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--script", default="mission")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--archs", default="ideal,sha,ema,eha")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    archs = args.archs.split(",")
    for a in archs:  # warm the compiled kernels
        cosim.fly("doublet", a, log_rate_hz=1.0)
    best: dict = {}

    def keep(key, v):
        best[key] = min(best.get(key, v), v)

    for _ in range(args.repeat):
        keep("bare binding", bare(args.script, False))
        keep("bare pointer", bare(args.script, True))
        keep("bare pointer ext", bare(args.script, True, 1.0))
        for a in archs:
            for rate in (None, 10.0):
                tot, ins, n = flight(args.script, a, rate)
                keep((a, rate, "total"), tot / n * 1e6)
                keep((a, rate, "inside"), ins / n * 1e6)
                keep((a, rate, "outside"), (tot - ins) / n * 1e6)
    b = best["bare binding"]
    print(f"bare JSBSim, binding fdm.run()           : {b:6.2f} us/frame (main-thread CPU, best of {args.repeat})")
    print(f"bare JSBSim, compiled Run pointer        : {best['bare pointer']:6.2f} us/frame")
    print(f"  the same, external-actuators = 1       : {best['bare pointer ext']:6.2f} us/frame")
    res = {k if isinstance(k, str) else "/".join(map(str, k)): round(v, 3) for k, v in best.items()}
    for a in archs:
        for rate in (None, 10.0):
            what = "every frame" if rate is None else f"{rate:g} Hz log"
            tot, ins, out = (best[(a, rate, k)] for k in ("total", "inside", "outside"))
            # the plant engages the external actuators; ideal flies on JSBSim's own
            jsb = best["bare pointer" if a == "ideal" else "bare pointer ext"]
            print(f"{a:5s} {what:11s}: {tot:6.2f} us/frame = {tot / b:4.2f}x bare; in the compiled calls "
                  f"{ins:6.2f} (JSBSim + {ins - jsb:5.2f}), around them {out:5.2f}")
    print(json.dumps(res))


if __name__ == "__main__":
    main()
