"""Co-simulation overhead: bare JSBSim vs the same mission with each technology's plant.

Flies the same script (default: the mission) at the same JSBSim rate:

* ``bare``: JSBSim alone, a plain ``while fdm.run()`` loop (no Python plant, no property I/O);
* ``ideal`` through :func:`hingeline.fly` (property I/O and logging, no plant);
* ``sha``, ``ema``, ``eha`` through :func:`hingeline.fly` with the full plant, supply chain,
  bay temperature and a log written to disk,

each with every frame logged and with ``--log-rate`` (default 10 Hz), interleaved in one
run and repeated ``--repeat`` times; each figure is the best of its repeats (the machine is
shared: the least disturbed run is the closest to the true cost). CPU-time ratios are printed
beside the wall-time ones: on a loaded machine wall time includes the other jobs, CPU time
(which counts the log-writer thread too) does not. ``--compare`` also flies each one frame by
frame (JSBSim's ``Run()`` through the binding between compiled frame calls,
``HINGELINE_COMPILED_RUN=0``), interleaved, and prints its ratios beside.

Prints each wall and CPU time and, per logging rate, the ratio of the worst technology to bare
JSBSim and its real-time factor; the last line is one JSON object with keys ``bare_s``,
``bare_cpu_s``, ``sim_s``, ``full`` and ``decimated`` (each ``cosim_s``, ``ratio``,
``cpu_ratio``, ``realtime_factor``, ``worst``, ``log_rate_hz``, ``per_arch``) and, for the
full rate as before, ``ratio``, ``cpu_ratio``, ``realtime_factor``. Usage:
``python benchmarks/cosim_overhead.py [--script mission] [--log-rate 10] [--repeat 3] [--compare]``.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
import warnings

from hingeline.cosim import fly
from hingeline.fdm import load_fdm, quiet_stdout
from hingeline.technologies import ARCHITECTURES as ARCHS
from hingeline.technologies import TECHNOLOGIES as PLANTS


def bare(script: str) -> tuple[float, float, float]:
    """Wall time, CPU time and simulated time of JSBSim alone."""
    fdm, _ = load_fdm(script)
    t0, c0 = time.perf_counter(), time.process_time()
    with quiet_stdout():
        while fdm.run():
            pass
    return time.perf_counter() - t0, time.process_time() - c0, fdm.get_sim_time()


def cosim(script: str, arch: str, rate: float | None, frame_by_frame: bool = False) -> tuple[float, float, float, str]:
    """Wall time, CPU time (incl. the log-writer thread), simulated time and status;
    ``frame_by_frame``: JSBSim's ``Run()`` through the binding, one compiled call per frame
    (``HINGELINE_COMPILED_RUN=0``, the loop before many frames went into one call)."""
    saved = os.environ.get("HINGELINE_COMPILED_RUN")
    if frame_by_frame:
        os.environ["HINGELINE_COMPILED_RUN"] = "0"
    try:
        with tempfile.TemporaryDirectory() as d:
            t0, c0 = time.perf_counter(), time.process_time()
            f = fly(script, arch, out_dir=d, log_rate_hz=rate)
            # fly() returns once log.parquet is complete: the writer thread is included.
            return time.perf_counter() - t0, time.process_time() - c0, f.summary.duration_s, f.status
    finally:
        if saved is None:
            os.environ.pop("HINGELINE_COMPILED_RUN", None)
        else:
            os.environ["HINGELINE_COMPILED_RUN"] = saved


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--script", default="mission")
    ap.add_argument("--log-rate", type=float, default=10.0, help="decimated logging rate [Hz]")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--compare", action="store_true",
                    help="also fly each frame by frame (Run() through the binding), interleaved")
    args = ap.parse_args()
    warnings.simplefilter("ignore")  # sizing extrapolation warnings of the default designs
    # Warm the compiled kernels (numba cache) so compile time is not billed to a technology.
    for a in ARCHS:
        fly("doublet", a, log_rate_hz=1.0)
    rates = {"full": None, "decimated": args.log_rate}
    best: dict = {}

    def keep(key, wall, cpu):
        w, c = best.get(key, (float("inf"), float("inf")))
        best[key] = (min(w, wall), min(c, cpu))

    sim_s = status = None
    for rep in range(args.repeat):
        w, c, sim_s = bare(args.script)
        keep("bare", w, c)
        line = [f"run {rep + 1}: bare {w:5.2f} s ({c:5.2f} CPU)"]
        for label, rate in rates.items():
            for arch in ARCHS:
                for fbf in (False, True) if args.compare else (False,):
                    w, c, _, status = cosim(args.script, arch, rate, fbf)
                    if status != "ok":
                        raise SystemExit(f"{arch} {label}: flight ended {status}")
                    keep((label, arch, fbf), w, c)
                    line.append(f"{arch}/{label}{'/frame-by-frame' if fbf else ''} {w:5.2f} ({c:5.2f})")
        print("; ".join(line), flush=True)
    bare_s, bare_cpu = best["bare"]
    print(f"bare JSBSim       : {bare_s:7.2f} s wall {bare_cpu:7.2f} s CPU for {sim_s:7.1f} s "
          f"simulated ({sim_s / bare_s:5.0f}x real time)  [best of {args.repeat}]")
    res: dict = {"bare_s": round(bare_s, 3), "bare_cpu_s": round(bare_cpu, 3), "sim_s": round(sim_s, 1),
                 "repeat": args.repeat}
    for label, rate in rates.items():
        what = "every frame logged" if rate is None else f"--log-rate {rate:g}"
        per = {}
        for arch in ARCHS:
            w, c = best[(label, arch, False)]
            per[arch] = {"wall_s": round(w, 3), "cpu_s": round(c, 3), "ratio": round(w / bare_s, 3),
                         "cpu_ratio": round(c / bare_cpu, 3)}
            old = ""
            if args.compare:
                wo, co = best[(label, arch, True)]
                per[arch].update(frame_by_frame_ratio=round(wo / bare_s, 3), frame_by_frame_cpu_ratio=round(co / bare_cpu, 3))
                old = f"  [frame by frame: {wo / bare_s:5.2f} wall, {co / bare_cpu:5.2f} CPU]"
            print(f"{arch:5s} {what:18s}: {w:7.2f} s wall {c:7.2f} s CPU  ratio {w / bare_s:5.2f} wall, "
                  f"{c / bare_cpu:5.2f} CPU  ({sim_s / w:5.0f}x real time){old}")
        worst = max(PLANTS, key=lambda a: best[(label, a, False)][0])
        w = best[(label, worst, False)][0]
        cpu_ratio = max(best[(label, a, False)][1] for a in PLANTS) / bare_cpu
        res[label] = {"log_rate_hz": rate, "cosim_s": round(w, 3), "ratio": round(w / bare_s, 3),
                      "cpu_ratio": round(cpu_ratio, 3), "realtime_factor": round(sim_s / w, 1),
                      "worst": worst, "per_arch": per}
        print(f"worst technology, {what}: {worst} {w / bare_s:.2f}x bare wall, {cpu_ratio:.2f}x CPU, "
              f"{sim_s / w:.0f}x real time  (target <= {1.5 if rate is None else 1.25}x, >= 300x)")
    res.update({k: res["full"][k] for k in ("ratio", "cpu_ratio", "realtime_factor", "worst")})
    print(json.dumps(res))


if __name__ == "__main__":
    main()
