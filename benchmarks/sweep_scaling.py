"""Parallel efficiency of envelope sweeps on 2 workers: ``run_sweep``, the CLI and Dask, side by side.

Usage: ``python benchmarks/sweep_scaling.py [--alt 0:10000:1000] [--mach 0.5:1.2:0.1] [--arch all]
[--repeat 3] [--no-dask] [--modes api2,dask,daskw,cli2]``

The same sweep (empty caches; default 11 altitudes × 8 Mach numbers × the 4 architectures =
352 doublets, ≈ 15 s of flying: start-up costs are paid once, as in a real sweep, but do not
swamp the figure) is run, each time in a fresh Python process, after one untimed one-point sweep of every
architecture (a cold numba cache compiles there, not in the first timed run):

* ``run_sweep`` with ``jobs=1`` and ``jobs=2`` (timed inside the process from the call: worker
  start-up, flights, storing results, the table; no figures);
* Dask: ``run_sweep(scheduler=…)`` on a fresh ``LocalCluster`` of 2 single-thread worker
  processes (the cluster's start is excluded; the workers' imports of hingeline and first
  kernel loads are included, as on any new cluster — this script imports nothing heavy at module
  level, which spawned workers would re-import before the sweep —, and the client's import of
  ``distributed`` too, as for any ``run_sweep(scheduler="tcp://…")`` call), and on one whose workers were started
  with ``preload=["hingeline.sweep.execution"]`` (warmed as they start, as a long-lived
  cluster's are: that warm-up falls in the excluded start; the scheduler and the nannies
  load the same hook, which slows Dask's upkeep: ``hingeline.sweep.execution.dask_setup``);
* the whole command line, ``hingeline sweep … -j 1`` and ``-j 2``, as a user runs it
  (interpreter start, imports, planning and the envelope figures included).

Efficiency ``E = T1 / (2 T2)``, ``T1`` the serial wall time, ``T2`` the 2-worker one, each pair
from the same repeat (the modes of one repeat run back to back; median and range), and
best-of: the fastest serial run over the fastest parallel one (other jobs only slow a run
down). CPU time is reported beside the wall time: the process, its workers and, for Dask, the cluster's worker
processes and its scheduler and nannies (threads of this script's process); the
ratio ``CPU(2 workers) / CPU(serial)`` is the work the parallel run adds, independent of the
other jobs on a shared machine, which move the wall times. Each repeat also measures what the
machine gives two busy processes (pure-Python loop, 1 copy vs 2 at once), and every mode's
occupancy: the flights' own wall times summed over (workers × the run's wall time), the share of
the run the workers spent flying (what start-up, batching, the tail and the serial parts leave). All tables must be
identical (checked). Targets: E ≥ 90 % (``run_sweep``), ≥ 85 % (CLI). The last line is one
JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# Nothing heavy at module level: multiprocessing's spawn re-runs the main module's imports in
# every child, so the LocalCluster's "cold" workers would import it during the (excluded)
# cluster start. With pandas here they had pandas and pyarrow (≈ 0.45 s of CPU of a real cold
# worker's ≈ 1.2 s warm-up) loaded before the sweep began.

_BUSY = "import time\nt=time.perf_counter()\ns=0\nfor i in range(8_000_000): s+=i\nprint(time.perf_counter()-t)"

_API = """
import json, sys, time, warnings
warnings.simplefilter("ignore")
from hingeline.sweep import grid, run_sweep
if __name__ == "__main__":
    a = json.loads(sys.argv[1])
    pts = grid(alt_m=a["alt"], mach=a["mach"])
    imp = 0.0
    if a.get("scheduler"):
        # run_sweep imports distributed on its first Dask call: timed apart, so the report can
        # give the efficiency with it (run_sweep(scheduler="tcp://...")) and without (a caller
        # with a Client, as hingeline's own imports are outside every mode's clock)
        t0 = time.perf_counter()
        import distributed  # noqa: F401
        imp = time.perf_counter() - t0
    t0 = time.perf_counter()
    run_sweep(pts, scripts=[a["script"]], architectures=[a["arch"]], out_dir=a["out"], jobs=a["jobs"],
              scheduler=a.get("scheduler"), progress=False, figures=False)
    print(json.dumps({"s": time.perf_counter() - t0, "import_s": imp}))
"""

TARGET_API = 0.90
#: the client's import of distributed in each Dask run [s], by mode
IMPORTS: dict[str, list[float]] = {}
TARGET_CLI = 0.85


def capacity() -> float:
    """Throughput of 2 simultaneous busy loops relative to one (2.0 = two free cores)."""
    one = float(subprocess.run([sys.executable, "-c", _BUSY], capture_output=True, text=True).stdout)
    ps = [subprocess.Popen([sys.executable, "-c", _BUSY], stdout=subprocess.PIPE, text=True) for _ in range(2)]
    two = max(float(p.communicate()[0]) for p in ps)
    return 2.0 * one / two


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _tree_cpu(pids) -> float:
    """CPU seconds of live processes and all their descendants (the Dask workers)."""
    import psutil

    total = 0.0
    for pid in pids:
        try:
            p = psutil.Process(pid)
            for q in [p, *p.children(recursive=True)]:
                t = q.cpu_times()
                total += t.user + t.system
        except psutil.NoSuchProcess:
            pass
    return total


def run(cmd: list[str], what: str) -> tuple[float, float, str]:
    """(wall, CPU of the process and its reaped workers, stdout) of one command."""
    c0 = _children_cpu()
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"{what} failed with status {p.returncode}:\n{p.stderr[-2000:]}")
    return wall, _children_cpu() - c0, p.stdout


def api(script: Path, out: Path, jobs: int, args, scheduler=None, mode: str = "api") -> tuple[float, float]:
    spec = {"alt": args.alt, "mach": args.mach, "script": args.script, "arch": args.arch,
            "out": str(out), "jobs": jobs, "scheduler": scheduler}
    _, cpu, stdout = run([sys.executable, str(script), json.dumps(spec)], f"run_sweep -j {jobs}")
    r = json.loads(stdout.strip().splitlines()[-1])
    # the wall time includes the client's import of distributed (Dask), as a call by address pays it
    IMPORTS.setdefault(mode, []).append(r["import_s"])
    return r["s"] + r["import_s"], cpu


def dask(script: Path, out: Path, args, warm: bool = False) -> tuple[float, float]:
    """(wall, CPU): CPU of the client process, the worker processes and the scheduler with
    the nannies (threads of this process, which otherwise only waits for the client)."""
    from distributed import LocalCluster

    # warm: workers started with hingeline's preload hook (hingeline.sweep.execution.dask_setup),
    # as a long-lived cluster would be; their warm-up is then part of the excluded cluster start
    # (and the scheduler and nannies too, so that every server keeps Dask's upkeep at the
    # hook's pace, as docs/sweep.md starts a cluster)
    hook = ["hingeline.sweep.execution"]
    kw = {"preload": hook, "preload_nanny": hook, "scheduler_kwargs": {"preload": hook}} if warm else {}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, **kw) as cl:
        workers = [n.process.pid for n in cl.workers.values()]
        w0, s0 = _tree_cpu(workers), time.process_time()
        wall, cpu = api(script, out, 2, args, scheduler=cl.scheduler_address, mode="daskw" if warm else "dask")
        return wall, cpu + _tree_cpu(workers) - w0 + time.process_time() - s0


def cli(out: Path, jobs: int, args) -> tuple[float, float]:
    cmd = [sys.executable, "-m", "hingeline", "sweep", "--alt", args.alt, "--mach", args.mach,
           "--arch", args.arch, "--script", args.script, "--out", str(out), "--no-progress",
           "-j", str(jobs)]
    wall, cpu, _ = run(cmd, f"hingeline sweep -j {jobs}")
    return wall, cpu


def _spread(xs) -> str:
    return f"{statistics.median(xs) * 100:5.1f} % (range {min(xs) * 100:.0f}–{max(xs) * 100:.0f} %)"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--alt", default="0:10000:1000")
    ap.add_argument("--mach", default="0.5:1.2:0.1")
    ap.add_argument("--arch", default="all")
    ap.add_argument("--script", default="doublet")
    ap.add_argument("--repeat", type=int, default=3, help="repeats of every mode (default 3)")
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask LocalCluster runs")
    ap.add_argument("--modes", default=None,
                    help="comma list of modes to run (api1 is always run: the serial reference)")
    args = ap.parse_args()
    import pandas as pd

    from hingeline.sweep import expand_architectures, parse_range

    n = len(parse_range(args.alt)) * len(parse_range(args.mach)) * len(expand_architectures([args.arch]))
    modes = ["api1", "api2", *([] if args.no_dask else ["dask", "daskw"]), "cli1", "cli2"]
    if args.modes:
        keep = {"api1", *args.modes.split(",")}
        modes = [m for m in modes if m in keep]
    res: dict[str, list] = {m: [] for m in modes}
    caps = []
    print(f"sweep of {n} flights ({args.script}, {args.arch}) on {os.cpu_count()} cores, {args.repeat} repeats")
    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        script = tmp / "api.py"
        script.write_text(_API)
        # Untimed: a cold numba cache (a fresh install, a changed kernel) compiles here, in a
        # one-point sweep of every architecture, not inside repeat 1's serial run.
        warm = argparse.Namespace(**{**vars(args), "alt": args.alt.split(":")[0], "mach": args.mach.split(":")[0]})
        cli(tmp / "warm-up", 1, warm)
        for r in range(args.repeat):
            caps.append(capacity())
            for m in modes:
                out = tmp / f"{m}-{r}"
                if m.startswith("api"):
                    res[m].append(api(script, out, int(m[-1]), args))
                elif m.startswith("dask"):
                    res[m].append(dask(script, out, args, warm=m == "daskw"))
                else:
                    res[m].append(cli(out, int(m[-1]), args))
            line = "  ".join(f"{m} {w:5.2f} s/{c:5.2f} s CPU" for m, (w, c) in ((m, res[m][r]) for m in modes))
            print(f"repeat {r + 1}: machine capacity {caps[-1]:.2f}/2.00; wall/CPU  {line}")
        ref = pd.read_parquet(tmp / "api1-0" / "sweep.parquet")
        identical = all(ref.equals(pd.read_parquet(tmp / f"{m}-{r}" / "sweep.parquet"))
                        for m in modes for r in range(args.repeat))

        def flying(d: str) -> float:
            return sum(json.loads((tmp / d / "points" / f"{k}.json").read_text())["wall_s"] for k in ref["key"])

        walls = [json.loads((tmp / "api1-0" / "points" / f"{k}.json").read_text())["wall_s"] for k in ref["key"]]
        # Occupancy: the flights' own wall times summed / (workers × the run's wall time) — how
        # much of the run the workers spent flying (start-up, batching, the tail and the serial
        # parts are the rest), whatever share of the cores the other jobs left them.
        occ = {m: [flying(f"{m}-{r}") / ((1 if m.endswith("1") else 2) * res[m][r][0])
                   for r in range(args.repeat)] for m in modes}

    def eff(par: str, ser: str) -> list[float]:
        return [s[0] / (2.0 * p[0]) for s, p in zip(res[ser], res[par], strict=True)]

    def best(par: str, ser: str) -> float:
        # the least disturbed run of each (other jobs only ever slow a run down)
        return min(w for w, _ in res[ser]) / (2.0 * min(w for w, _ in res[par]))

    def cpu_ratio(par: str, ser: str) -> float:
        return statistics.median(p[1] / s[1] for s, p in zip(res[ser], res[par], strict=True))

    med = {m: (statistics.median(w for w, _ in res[m]), statistics.median(c for _, c in res[m])) for m in modes}
    print(f"flights: {sum(walls):.1f} s of flying in the first serial run ({sum(walls) / n * 1e3:.0f} ms each); "
          f"machine capacity {min(caps):.2f}–{max(caps):.2f} (2.00 = two free cores)")
    # (2-worker mode, its serial reference, label, note)
    pairs = [("api2", "api1", "run_sweep -j 2", f"target ≥ {TARGET_API:.0%}"),
             ("dask", "api1", "Dask LocalCluster(2), cold workers", "vs run_sweep -j 1; cluster start excluded"),
             ("daskw", "api1", "Dask, workers preloaded", "hingeline's preload hook on every server: warmed during the excluded start"),
             ("cli2", "cli1", "CLI -j 2", f"target ≥ {TARGET_CLI:.0%}")]
    for par, ser, label, note in pairs:
        if par in res and ser in res:
            print(f"  {label:36s} {med[ser][0]:6.2f} s -> {med[par][0]:6.2f} s   efficiency {_spread(eff(par, ser))}, "
                  f"best-of {best(par, ser):.0%}   CPU / serial {cpu_ratio(par, ser):.2f}   ({note})")
    dask_modes = [m for m in ("dask", "daskw") if m in res]
    if dask_modes:
        # the same runs without the client's import of distributed (timed apart in each run)
        line = ", ".join(
            f"{m} {_spread([s[0] / (2.0 * (p[0] - t)) for s, p, t in zip(res['api1'], res[m], IMPORTS[m], strict=True)])}"
            for m in dask_modes)
        imps = [t for m in dask_modes for t in IMPORTS[m]]
        print(f"  Dask without the client's import of distributed ({min(imps):.2f}–{max(imps):.2f} s, "
              f"as for a caller that holds a Client): efficiency {line}")
    print("  occupancy (flights' wall time / (workers × run wall)): " + ", ".join(
        f"{m} {statistics.median(occ[m]) * 100:.0f} %" for m in modes))
    print(f"tables identical: {identical}")
    out = {"flights": n, "repeats": args.repeat, "flight_wall_sum_s": float(sum(walls)),
           "machine_capacity": caps, "identical": bool(identical),
           "wall_s": {m: [w for w, _ in res[m]] for m in modes},
           "cpu_s": {m: [c for _, c in res[m]] for m in modes},
           "occupancy": {m: occ[m] for m in modes},
           "target": TARGET_API, "cli_target": TARGET_CLI, "dask_client_import_s": {m: IMPORTS.get(m, []) for m in ("dask", "daskw")}}
    names = {"api2": "", "cli2": "cli_", "dask": "dask_", "daskw": "dask_preloaded_"}
    for par, ser, _, _ in pairs:
        if par in res and ser in res:
            e = eff(par, ser)
            out.update({f"{names[par]}efficiency": statistics.median(e), f"{names[par]}efficiency_all": e,
                        f"{names[par]}best_of_efficiency": best(par, ser)})
    print(json.dumps(out))
    return 0 if identical else 1


if __name__ == "__main__":
    sys.exit(main())
