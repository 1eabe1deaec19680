"""``hingeline replay``: replay a recorded flight through other actuation designs, no JSBSim."""

from __future__ import annotations

import json
import sys
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser(
        "replay",
        help="replay a recorded flight (log.parquet or CSV) through actuation designs, open loop",
        description="Replay a recorded flight through the actuator, supply and thermal models of "
        "one or several designs, without JSBSim (open loop on the recorded commands and hinge "
        "moments). One design: DIR/log.parquet + DIR/summary.json as hingeline run; several: "
        "DIR/<design>/summary.json (and log.parquet with --logs), DIR/comparison.csv and "
        "DIR/comparison.png.",
    )
    p.add_argument("recording", help="log.parquet (or a hingeline run directory) or a CSV file")
    p.add_argument("--arch", action="append", metavar="DESIGN",
                   help="sha|ema|eha|ideal, a TOML file, or eha:config.toml (repeatable; default eha)")
    p.add_argument("--config", metavar="FILE", help="configuration applied on top of a single --arch")
    p.add_argument("--drive", choices=("auto", "cmd", "pos"), default="auto",
                   help="plant command: recorded commands (auto, when present) or positions")
    p.add_argument("--start", default="auto", metavar="TIME",
                   help="time [s] from which the plant runs (auto: where the recorded plant engaged)")
    p.add_argument("--dt", type=float, default=None, metavar="S", help="resample the recording to this interval")
    p.add_argument("--recompute-bay", action="store_true",
                   help="compute the bay temperature from T_atm and Mach even if the log has T_bay_K")
    p.add_argument("--fast", action="store_true",
                   help="plant sub-step 2.5 ms instead of the co-simulation's 0.5 ms (≈3× faster; "
                   "total energies within ≈1.5 %%, but EHA canards up to ≈10 %% low on violent "
                   "manoeuvres; see docs/replay.md)")
    p.add_argument("--substep", type=float, default=None, metavar="S", help="plant sub-step [s] (overrides --fast)")
    p.add_argument("--summary-only", action="store_true",
                   help="do not write log.parquet (several designs: nor the figure; fastest)")
    p.add_argument("--logs", action="store_true",
                   help="with several designs, write each design's log.parquet too (one design: "
                   "always, unless --summary-only); the comparison needs only the summaries")
    p.add_argument("-j", "--jobs", type=int, default=None, metavar="N",
                   help="with several designs, worker processes (default: one per CPU, at most one "
                   "per design; results identical to -j 1)")
    p.add_argument("--out", default="hingeline-out/replay", metavar="DIR",
                   help="output directory, replaced only when every design replayed (default: %(default)s)")
    p.set_defaults(func=main)


def main(args) -> int:
    designs = args.arch or ["eha"]
    drawing = None
    if len(designs) > 1 and not args.summary_only:
        from ..replay_figure import start_drawing

        # first thing: the figure's helper imports matplotlib while this process imports the
        # replay, and is done before the replay's workers take both cores
        drawing = start_drawing()
    try:
        return _main(args, designs, drawing)
    finally:
        if drawing is not None:
            drawing.cancel()  # (nothing left to end once it drew)


def _main(args, designs, drawing) -> int:
    from ..errors import HingelineError, check_finite
    from ..logs import LOG_NAME, SUMMARY_NAME
    from ..replay import (
        COMPARISON_FIGURE_NAME,
        COMPARISON_TABLE_NAME,
        FAST_SUBSTEP_S,
        compare,
        format_table,
        read_recording,
        replay,
        summary_line,
    )
    from ._common import check_flag, output_folder

    start = args.start if args.start == "auto" else check_finite("--start", args.start)
    check_flag("--dt", args.dt, lo=1e-6)
    check_flag("--substep", args.substep, lo=1e-6)
    if args.jobs is not None and args.jobs < 1:
        raise HingelineError(f"--jobs: expected a positive integer, got {args.jobs}")
    sub = args.substep if args.substep is not None else (FAST_SUBSTEP_S if args.fast else None)
    if len(designs) > 1 and args.config:
        raise HingelineError("replay: --config applies to one --arch; with several, write arch:config.toml")
    write_logs = not args.summary_only and (len(designs) == 1 or args.logs)
    rec = read_recording(args.recording, dt_s=args.dt, columns=None if write_logs else ())
    out = Path(args.out)
    if len(designs) == 1:
        with output_folder(out) as tmp:
            f = replay(rec, designs[0], config=args.config, drive=args.drive, out_dir=tmp.tmp,
                       write_log=not args.summary_only, start=start, recompute_bay=args.recompute_bay,
                       substep_s=sub)
        s = f.summary
        print(json.dumps({k: getattr(s, k) for k in ("script", "architecture", "status", "duration_s",
                                                     "shaft_power_peak_W", "shaft_energy_J", "wall_time_s")}))
        print(summary_line(s))
        if s.status != "ok":
            print(f"hingeline replay: warning: {s.message}", file=sys.stderr)
        print(f"wrote {out / SUMMARY_NAME}" + ("" if args.summary_only else f" and {out / LOG_NAME}"))
        return 0
    with output_folder(out) as tmp:
        table = compare(rec, designs, out_dir=tmp.tmp, write_log=write_logs, drive=args.drive,
                        start=start, recompute_bay=args.recompute_bay, substep_s=sub,
                        figure=not args.summary_only, jobs=args.jobs, drawing=drawing)
    print(format_table(table))
    for f in table.attrs["flights"]:
        print(summary_line(f.summary))
    print(f"wrote {out / COMPARISON_TABLE_NAME}" + ("" if args.summary_only else f", {out / COMPARISON_FIGURE_NAME}")
          + " and one summary" + (" and log" if write_logs else "") + " per design"
          + f" ({len(designs)} designs on {table.attrs['jobs']} process{'es' if table.attrs['jobs'] > 1 else ''})")
    return 0
