"""Memory flat with mission length: the mission flown and replayed once and looped four times.

The long script is the built-in mission with its legs from the climb-out on repeated
``--loops`` times (default 4, about 2 h 6 min): at the end of each loop, instead of
terminating, the tanks are refilled and the next loop climbs out from 1 km.
Both scripts are flown closed loop with every frame logged (``hingeline run``) and their logs
replayed through four designs (eha, ema, sha, eha option 2; ``hingeline replay``), each in
its own process; prints the peak resident memory of each (the replay also with its worker
processes, summed PSS) and the long/short ratios
(target: within 20 %). The last line is one JSON object. Usage:
``python benchmarks/long_mission.py [--arch eha] [--loops 4]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

# The script's own folder is on sys.path when run as `python benchmarks/long_mission.py`.
from replay_speed import measured, tree_memory

from hingeline.paths import jsbsim_root

PHASE = "hingeline/mission/phase"


def looped_mission(loops: int, path: Path) -> Path:
    """Write the mission script with its legs from the climb-out on flown ``loops`` times.

    Loop ``k`` is a copy of the legs of phase >= 3 with phase numbers offset by ``100 k``;
    each loop's end, instead of terminating, refills the tanks and enters the next loop's
    climb-out (the aircraft is then at 1 km, M 0.7).
    """
    import copy
    import re

    tree = ET.parse(jsbsim_root() / "scripts" / "mission.xml")
    root = tree.getroot()
    root.set("name", f"hingeline-mission-x{loops}")
    run = root.find("run")
    run.set("end", str(float(run.get("end")) * loops))
    events = run.findall("event")
    fuel = [(s.get("name"), s.get("value")) for s in events[0].findall("set")
            if s.get("name").startswith("propulsion/tank")]
    legs = [ev for ev in events if re.search(rf"{PHASE} == (\d+)", ev.find("condition").text or "")
            and int(re.search(rf"{PHASE} == (\d+)", ev.find("condition").text).group(1)) >= 3]

    def shifted(ev, off):
        ev = copy.deepcopy(ev)
        c = ev.find("condition")
        c.text = re.sub(rf"({PHASE} == )(\d+)", lambda m: f"{m.group(1)}{int(m.group(2)) + off}", c.text)
        for st in ev.findall("set"):
            if st.get("name") == PHASE:
                st.set("value", str(int(float(st.get("value"))) + off))
        return ev

    for ev in legs:
        run.remove(ev)
    for k in range(loops):
        for ev in legs:
            e = shifted(ev, 100 * k)
            sets = e.findall("set")
            if k < loops - 1 and any(st.get("name") == "simulation/terminate" for st in sets):
                for st in sets:
                    if st.get("name") in ("simulation/terminate", PHASE):
                        e.remove(st)
                for name, value in fuel:
                    e.append(ET.Element("set", name=name, value=value))
                e.append(ET.Element("set", name=PHASE, value=str(3 + 100 * (k + 1))))
                e.set("name", f"end of loop {k + 1}: refuel, climb out again")
            run.append(e)
    tree.write(path, xml_declaration=True, encoding="unicode")
    return path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arch", default="eha")
    ap.add_argument("--loops", type=int, default=4)
    args = ap.parse_args()
    hl = [sys.executable, "-m", "hingeline"]
    res = {}
    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        opt2 = tmp / "option2.toml"
        opt2.write_text('[architecture]\nname = "eha-option-2"\n\n[eha]\ndisplacement_factor = 2.0\n')
        scripts = {"mission": "mission", f"mission x{args.loops}": str(looped_mission(args.loops, tmp / "long.xml"))}
        # Load (or compile) the numba cache outside the measured processes: compiling takes
        # more memory than flying.
        measured([*hl, "run", "doublet", "--arch", args.arch, "--out", str(tmp / "warm"), "--no-progress"])
        measured([*hl, "replay", str(tmp / "warm"), "--arch", "eha", "--arch", "sha", "--out", str(tmp / "warm-r")])
        for label, script in scripts.items():
            run_dir = tmp / f"run-{len(res)}"
            r = measured([*hl, "run", script, "--arch", args.arch, "--out", str(run_dir), "--no-progress"])
            s = json.loads((run_dir / "summary.json").read_text())
            if s["status"] != "ok":
                raise SystemExit(f"{label}: flight ended {s['status']}: {s['message']}")
            replay = [*hl, "replay", str(run_dir), "--arch", "eha", "--arch", "ema", "--arch", "sha",
                      "--arch", f"eha:{opt2}", "--out", str(tmp / f"replay-{len(res)}")]
            rp = measured(replay)
            # its worker processes together (summed PSS, one more run: the sampling costs CPU)
            rp["tree_pss_MB"] = tree_memory(replay)["pss_MB"]
            res[label] = {"duration_s": s["duration_s"], "log_MB": (run_dir / "log.parquet").stat().st_size / 1e6,
                          "run": r, "replay": rp}
            print(f"{label:12s}: {s['duration_s']:7.0f} s flown; run {r['wall_s']:6.1f} s wall {r['cpu_s']:6.1f} s CPU "
                  f"peak {r['peak_MB']:5.0f} MB; four-design replay {rp['wall_s']:5.1f} s wall {rp['cpu_s']:5.1f} s CPU "
                  f"peak {rp['peak_MB']:5.0f} MB (with its workers: PSS {rp['tree_pss_MB']:4.0f} MB); "
                  f"log {res[label]['log_MB']:.0f} MB", flush=True)
    short, long_ = res["mission"], res[f"mission x{args.loops}"]
    ratio = {k: long_[k]["peak_MB"] / short[k]["peak_MB"] for k in ("run", "replay")}
    ratio["replay_tree"] = long_["replay"]["tree_pss_MB"] / short["replay"]["tree_pss_MB"]
    print(f"long / short: {long_['duration_s'] / short['duration_s']:.2f}x the flight time; peak memory "
          f"run {ratio['run']:.2f}x, replay {ratio['replay']:.2f}x (with its workers {ratio['replay_tree']:.2f}x; "
          "target <= 1.20x)")
    print(json.dumps({"loops": args.loops, "peak_ratio_run": round(ratio["run"], 3),
                      "peak_ratio_replay": round(ratio["replay"], 3),
                      "peak_ratio_replay_tree": round(ratio["replay_tree"], 3), "figures": res}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
