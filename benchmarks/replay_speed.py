"""Replay speed on the built-in mission: end to end against one closed-loop flight, and the plant.

Usage: ``python benchmarks/replay_speed.py [--record-arch eha] [--repeat 3] [--recording LOG]
[--synthetic]``

1. End to end (the default): ``hingeline run mission --arch eha`` (≈ 32 min, every frame
   logged) and ``hingeline replay`` of its log through four designs (eha, ema, sha, eha
   option 2; a summary per design, the comparison table and figure), each in its own
   process, interleaved and repeated ``--repeat`` times (best of each): wall time, CPU time
   and peak resident memory side by side, and their ratios. Targets: four-design replay
   ≤ 0.6× one flight, ≤ 800 MB. The same with ``--logs``, ``--summary-only`` and ``-j 1``
   (the designs in one process instead of one worker per CPU) is printed too. CPU time
   includes the worker processes; the peak memory of a replay with workers is measured in
   one more run as the summed proportional set size (PSS: shared pages divided among the
   processes that share them) of the command and its workers, sampled every 20 ms.
2. Plant only: the recording replayed in process through every design's full plant with the
   co-simulation's plant sub-step (0.5 ms, "exact") and with ``--fast`` (2.5 ms); best of
   ``--repeat``, the numba cache loaded outside the timing. Figures: plant real-time factor
   (``Plant.simulate`` alone; target ≥ 10 000× exact) and replay real-time factor (plant,
   supply, bay, summary; log not built).
3. Agreement: the replay of the recorded design against its own closed-loop summary
   (maximum temperature difference, relative energy differences).

``--end-to-end-only`` stops after part 1. ``--recording`` or ``--synthetic`` (a 40-minute synthetic manoeuvring recording at 100 Hz)
replace the flown mission (then without the end-to-end figures). The last line is one JSON
object.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from hingeline.replay import FAST_SUBSTEP_S, read_recording, replay
from hingeline.surfaces import SURFACE_IDS, surfaces


def synthetic(minutes: float, path: Path, dt: float = 0.01) -> Path:
    """A manoeuvring flight: bursts of sinusoidal commands on every surface, loads ∝ deflection."""
    n = int(minutes * 60 / dt)
    t = np.arange(n) * dt
    rng = np.random.default_rng(1)
    d = {"time_s": t, "alt_m": 6000 + 3000 * np.sin(2 * np.pi * t / 1800),
         "mach": 0.8 + 0.3 * np.sin(2 * np.pi * t / 1200)}
    d["T_atm_K"] = 288.15 - 0.0065 * d["alt_m"]
    for s in surfaces():
        f = rng.uniform(0.1, 0.5)
        cmd = 0.12 * np.sin(2 * np.pi * f * t) * (np.sin(2 * np.pi * t / 60) > 0)
        d[f"{s.id}.cmd_rad"] = cmd
        d[f"{s.id}.pos_rad"] = cmd
        d[f"{s.id}.hinge_moment_Nm"] = -0.4 * s.stall_load_N * s.arm_m * cmd / 0.3
    pd.DataFrame(d).to_parquet(path, index=False)
    return path


def measured(cmd: list[str]) -> dict:
    """Run a command; its wall time, CPU time and peak resident memory (its own rusage)."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    _, status, ru = os.wait4(p.pid, 0)
    err = p.stderr.read()
    p.stderr.close()
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({code}): {err.strip().splitlines()[-1:]}")
    return {"wall_s": time.perf_counter() - t0, "cpu_s": ru.ru_utime + ru.ru_stime,
            "peak_MB": ru.ru_maxrss / 1024}


def _tree(pid: int) -> list[int]:
    """``pid`` and its descendants (from /proc/*/stat)."""
    parent: dict[int, int] = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    parent[int(d)] = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        todo += [c for c, pp in parent.items() if pp == p]
    return out


def tree_memory(cmd: list[str], every_s: float = 0.02) -> dict:
    """Run a command once; the peak over time of the summed PSS and RSS of it and its
    descendants [MB] (not timed: the sampling costs CPU)."""
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    pss = rss = 0.0
    while p.poll() is None:
        tot = {"Pss:": 0, "Rss:": 0}
        for q in _tree(p.pid):
            try:
                with open(f"/proc/{q}/smaps_rollup") as f:
                    for line in f:
                        k = line.split()[0]
                        if k in tot:
                            tot[k] += int(line.split()[1])
            except OSError:
                pass
        pss, rss = max(pss, tot["Pss:"] / 1024), max(rss, tot["Rss:"] / 1024)
        time.sleep(every_s)
    return {"pss_MB": pss, "rss_sum_MB": rss}


def _best(a: dict | None, b: dict) -> dict:
    return b if a is None else {k: min(a[k], b[k]) for k in b}


def end_to_end(args, tmp: Path) -> dict:
    """Closed-loop flight vs four-design replay through the CLI, interleaved, best of repeats."""
    hl = [sys.executable, "-m", "hingeline"]
    opt2 = tmp / "option2.toml"
    opt2.write_text('[architecture]\nname = "eha-option-2"\n\n[eha]\ndisplacement_factor = 2.0\n')
    designs = ["--arch", "eha", "--arch", "ema", "--arch", "sha", "--arch", f"eha:{opt2}"]
    mission = tmp / "mission"
    best: dict = {}
    for _ in range(args.repeat):
        for key, cmd in (
                ("flight", [*hl, "run", "mission", "--arch", args.record_arch, "--out", str(mission), "--no-progress"]),
                ("replay", [*hl, "replay", str(mission), *designs, "--out", str(tmp / "replay")]),
                ("replay_serial", [*hl, "replay", str(mission), *designs, "-j", "1", "--out", str(tmp / "replay-1")]),
                ("replay_logs", [*hl, "replay", str(mission), *designs, "--logs", "--out", str(tmp / "replay-l")]),
                ("replay_summary_only", [*hl, "replay", str(mission), *designs, "--summary-only",
                                         "--out", str(tmp / "replay-s")])):
            best[key] = _best(best.get(key), measured(cmd))
    best["replay_tree"] = tree_memory([*hl, "replay", str(mission), *designs, "--out", str(tmp / "replay-m")])
    return best


def record(args, tmp: Path):
    """(path, description, closed-loop summary or None, recorded architecture or None)."""
    if args.recording:
        p = Path(args.recording)
        s = p.parent / "summary.json" if p.is_file() else p / "summary.json"
        summ = json.loads(s.read_text()) if s.is_file() else None
        return p, f"given: {args.recording}", summ, (summ or {}).get("architecture")
    if not args.synthetic:
        # the flight of the end-to-end measurement
        summ = json.loads((tmp / "mission" / "summary.json").read_text())
        return (tmp / "mission" / "log.parquet", f"mission flown closed loop with {args.record_arch}",
                summ, args.record_arch)
    return synthetic(40.0, tmp / "synthetic.parquet"), "synthetic 40 min at 100 Hz", None, None


def agreement(closed: dict, rep: dict) -> dict:
    dT = max(abs(closed["surfaces"][s]["temperature_max_K"] - rep["surfaces"][s]["temperature_max_K"])
             for s in SURFACE_IDS)
    tot = {k: (rep[k] - closed[k]) / closed[k] for k in
           ("shaft_energy_J", "supply_loss_energy_J", "actuator_in_energy_J", "actuator_loss_energy_J")}
    surf = max(abs(rep["surfaces"][s]["energy_in_J"] / closed["surfaces"][s]["energy_in_J"] - 1)
               for s in SURFACE_IDS if closed["surfaces"][s]["energy_in_J"] > 0)
    return {"temperature_max_abs_K": dT, "energy_total_max_rel": max(abs(v) for v in tot.values()),
            "energy_surface_max_rel": surf}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--record-arch", default="eha")
    ap.add_argument("--recording")
    ap.add_argument("--synthetic", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--end-to-end-only", action="store_true", help="skip the plant-only figures (parts 2, 3)")
    args = ap.parse_args()
    warnings.simplefilter("ignore")  # sizing extrapolation warnings of the default designs
    from hingeline.config import architecture

    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        e2e = None
        if not (args.recording or args.synthetic):
            e2e = end_to_end(args, tmp)
            fl = e2e["flight"]
            print(f"closed-loop flight ({args.record_arch}, hingeline run mission): {fl['wall_s']:6.2f} s wall "
                  f"{fl['cpu_s']:6.2f} s CPU, peak {fl['peak_MB']:5.0f} MB  [best of {args.repeat}]")
            for lab, r in (("four-design replay (summaries, table, figure)", e2e["replay"]),
                           ("  the same in one process (-j 1)", e2e["replay_serial"]),
                           ("  the same with --logs (4 x 90 MB written)", e2e["replay_logs"]),
                           ("  the same with --summary-only (no figure)", e2e["replay_summary_only"])):
                print(f"{lab:46s}: {r['wall_s']:6.2f} s wall {r['cpu_s']:6.2f} s CPU, peak {r['peak_MB']:5.0f} MB"
                      f" = {r['wall_s'] / fl['wall_s']:.2f}x the flight wall, {r['cpu_s'] / fl['cpu_s']:.2f}x CPU")
            m = e2e["replay_tree"]
            print(f"four-design replay, all its processes together: peak PSS {m['pss_MB']:.0f} MB "
                  f"(summed RSS {m['rss_sum_MB']:.0f} MB, shared pages counted in every process)")
            print("targets: four-design replay <= 0.6x one closed-loop flight, peak <= 800 MB")
        if args.end_to_end_only and e2e is not None:
            print(json.dumps({"end_to_end": e2e}))
            return 0
        path, what, closed, rec_arch = record(args, tmp)
        t0 = time.perf_counter()
        rec = read_recording(path, columns=())
        t_read = time.perf_counter() - t0
        dur = rec.duration_s
        print(f"recording: {what}; {dur:.0f} s simulated, {rec.n_rows} samples at {rec.dt_s:g} s, "
              f"read in {t_read:.3f} s (replay columns only)")
        designs = {"sha": architecture("sha"), "ema": architecture("ema"), "eha": architecture("eha"),
                   "eha-option-2": architecture("eha", config={"architecture": {"name": "eha-option-2"},
                                                                "eha": {"displacement_factor": 2.0}})}
        res: dict = {}
        agree: dict = {}
        for label, arch in designs.items():
            for mode, sub in (("exact", None), ("fast", FAST_SUBSTEP_S)):
                replay(rec, arch, write_log=False, substep_s=sub)  # numba cache load, not timed
                plant = total = np.inf
                for _ in range(args.repeat):
                    t0 = time.perf_counter()
                    f = replay(rec, arch, write_log=False, substep_s=sub)
                    total = min(total, time.perf_counter() - t0)
                    plant = min(plant, f.summary.replay.plant_wall_s)
                res[(label, mode)] = {"plant_s": plant, "replay_s": total, "plant_rtf": dur / plant,
                                      "replay_rtf": dur / total, "with_read_rtf": dur / (total + t_read)}
                if closed is not None and label == rec_arch:
                    agree[mode] = agreement(closed, f.summary.to_dict())
            e, fa = res[(label, "exact")], res[(label, "fast")]
            print(f"{label:>13}: plant {e['plant_s'] * 1e3:6.0f} ms = {e['plant_rtf']:6.0f}× (exact) | "
                  f"{fa['plant_s'] * 1e3:5.0f} ms = {fa['plant_rtf']:6.0f}× (fast) ; replay {e['replay_rtf']:6.0f}× / "
                  f"{fa['replay_rtf']:6.0f}×, with reading {e['with_read_rtf']:5.0f}× / {fa['with_read_rtf']:5.0f}×")
        for mode, a in agree.items():
            print(f"replay vs closed loop ({rec_arch}, {mode}): max temperature difference "
                  f"{a['temperature_max_abs_K']:.3f} K, energies {a['energy_total_max_rel'] * 100:.3f} % (totals), "
                  f"{a['energy_surface_max_rel'] * 100:.2f} % (worst surface)")
    worst = {m: min((r["plant_rtf"], k[0]) for k, r in res.items() if k[1] == m) for m in ("exact", "fast")}
    print(f"worst plant real-time factor: {worst['fast'][0]:.0f}× fast ({worst['fast'][1]}), "
          f"{worst['exact'][0]:.0f}× exact ({worst['exact'][1]}); target ≥ 10000×")
    out = {"recording_s": dur, "samples": rec.n_rows, "plant_realtime_factor": worst["fast"][0],
           "plant_realtime_factor_exact": worst["exact"][0],
           "replay_realtime_factor": min(r["replay_rtf"] for k, r in res.items() if k[1] == "fast"),
           "replay_realtime_factor_exact": min(r["replay_rtf"] for k, r in res.items() if k[1] == "exact"),
           "read_s": t_read, "target": 10000.0, "agreement": agree, "end_to_end": e2e,
           "per_design": {f"{k[0]}/{k[1]}": {q: round(v, 4) for q, v in r.items()} for k, r in res.items()}}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
