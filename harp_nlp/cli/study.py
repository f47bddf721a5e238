"""``harp-nlp study``: a design study over varied parameters, in chunks, here or on Dask."""
from __future__ import annotations

import argparse
import sys

import numpy as np

from ..errors import printable, ProblemError
from ..limits import MAX_STUDY_SCENARIOS
from ..model._checks import text_number
from ..model.tendons import header
from .common import EXIT_OK, OptionError, count, figure, output, plural, print_json

#: Studies up to this many rows are summarised (payload quantiles) after the run, and may be
#: drawn (--plot): numeric Parquet columns (~0.25 GB at the limit), or CSV read as text (~0.3 GB).
SUMMARY_ROWS = {".parquet": 10_000_000, ".csv": 1_000_000}


def register(sub: argparse._SubParsersAction) -> None:
    s = sub.add_parser("study", help="payload over a grid or random design of parameters (Dask optional)",
                       description=(
                           "Run a study file (a base problem and the keys to vary) and write one row per "
                           "scenario: a column per varied key, then payload, weakest_link, binding. Chunks "
                           "are written as they finish; a rerun skips finished chunks. A whole HARP's scenarios are "
                           "in the base problem's locked state (its locked: key; there is no --locked)."))
    s.add_argument("study", help="study file (YAML)")
    s.add_argument("--out", type=output(".parquet", ".csv"), required=True, metavar="RESULTS",
                   help="results: .parquet (pyarrow) or .csv")
    where = s.add_mutually_exclusive_group()
    where.add_argument("--workers", type=count(1, 1024), metavar="N",
                       help="start a local Dask cluster of N worker processes (needs the cluster extra)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786")
    s.add_argument("--connect-timeout", type=_seconds, default=5.0, metavar="S",
                   help="seconds to reach --scheduler before giving up (5)")
    s.add_argument("--chunk", type=count(1, MAX_STUDY_SCENARIOS), metavar="N",
                   help="scenarios per task (default: timed for about 0.5 s each)")
    s.add_argument("--fresh", action="store_true", help="discard the chunks of an earlier run")
    s.add_argument("--plot", type=figure, metavar="PNG", help="payload map over two varied keys")
    s.add_argument("--map", metavar="X,Y[,FACET]",
                   help="the keys of --plot's axes and panels (default: the first three numeric keys)")
    s.add_argument("--json", action="store_true")
    s.set_defaults(run=_run)


def _seconds(text: str) -> float:
    """An argparse type: seconds in (0, 3600]."""
    try:
        x = text_number(text)
    except ValueError:
        x = float("nan")
    if not 0 < x <= 3600:
        raise argparse.ArgumentTypeError(f"expected seconds in (0, 3600], got {text!r}")
    return x


def _run(args: argparse.Namespace) -> int:
    from ..studies.design import load_study
    from ..studies.study import output_format, read_results, run_study

    study = load_study(args.study)
    if args.map and not args.plot:
        raise OptionError("chooses the axes of --plot's payload map: give --plot FILE too", "--map")
    fmt = output_format(args.out)                                # pyarrow present for .parquet, before work
    small = study.scenarios <= SUMMARY_ROWS[fmt]
    if args.plot and not small:
        raise OptionError(f"a payload map reads every row: at most {SUMMARY_ROWS[fmt]} scenarios in a "
                          f"{fmt} file, this study ({args.study}) has {study.scenarios}", "--plot")
    keys = _map_keys(args, study) if args.plot else None
    run = run_study(study, args.out, workers=args.workers, scheduler=args.scheduler, chunk=args.chunk,
                    fresh=args.fresh, progress=sys.stderr.isatty() and not args.json,
                    connect_timeout=args.connect_timeout)
    summary = None
    if small:
        rows = read_results(args.out, ["payload", "weakest_link", *[k for k in keys or () if k]])
        summary = _summary(rows)
        if args.plot:
            from ..studies import plots
            plots.payload_map(rows, *keys, args.plot, title=f"{study.name}: payload map",
                              others=[a.key for a in study.axes if a.key not in keys])
    varied = {a.key for a in study.axes}          # the base problem's tendons, None where varied
    tendons = {"tendon_state": None if "tendon_state" in varied else study.problem.tendon_state,
               "tendon_friction": None if "robot.tendon_friction" in varied
               else float(study.problem.robot.tendon_friction)}
    if args.json:
        print_json("study", {"columns": list(study.columns), **tendons, **run.to_dict(), "summary": summary},
                   name=study.name, file=args.study)
        return EXIT_OK
    where = ("this process" if run.workers is None else f"{run.workers} Dask workers")
    print(f"{printable(study.name)}  ({printable(args.study)}): {plural(run.scenarios, 'scenario')} in "
          f"{plural(run.chunks, 'chunk')} of {run.chunk} ({run.computed} computed on {where}, {run.skipped} "
          f"already done), {run.time_s:.1f} s{header(tendons['tendon_state'], tendons['tendon_friction'])}")
    print(f"  wrote         {args.out}: {', '.join(study.columns)}")
    if summary is not None:
        q = summary["quantiles"]
        print(f"  payload       min {q['0']:.4g}, 5 % {q['5']:.4g}, median {q['50']:.4g}, 95 % {q['95']:.4g}, "
              f"max {q['100']:.4g} N" if summary["bounded"] else "  payload       unbounded everywhere")
        if summary["unbounded"]:
            print(f"  unbounded     {plural(summary['unbounded'], 'scenario')}")
        print("  weakest link  " + ", ".join(f"{k}: {v}" for k, v in list(summary["weakest_link_counts"].items())[:6]))
    if args.plot:
        print(f"  payload map   {args.plot} ({keys[0]} x {keys[1]}" + (f", panels by {keys[2]})" if keys[2] else ")"))
    return EXIT_OK


def _summary(rows: dict) -> dict:
    p = np.asarray(rows["payload"], dtype=float)
    fin = p[np.isfinite(p)]
    links, counts = np.unique(np.asarray(rows["weakest_link"]), return_counts=True)
    order = np.argsort(-counts, kind="stable")
    return {"bounded": int(fin.size), "unbounded": int(p.size - fin.size),
            "quantiles": ({str(k): float(np.quantile(fin, k / 100)) for k in (0, 5, 50, 95, 100)}
                                  if fin.size else None),
            "weakest_link_counts": {("unbounded" if links[i] == 0 else f"link {links[i]}"): int(counts[i]) for i in order}}


def _map_keys(args: argparse.Namespace, study) -> tuple[str, str, str | None]:
    numeric = [a.key for a in study.axes if a.kind in ("number", "integer") and a.size is not None]
    if args.map:
        keys = args.map.split(",")
        if not 2 <= len(keys) <= 3 or any(k not in numeric for k in keys):
            raise OptionError(f"expected X,Y[,FACET] among the grid's numeric keys ({', '.join(numeric)}), "
                              f"got {args.map!r}", "--map")
    else:
        if len(numeric) < 2:
            raise ProblemError("a payload map needs two numeric keys varied on a grid or list",
                               key="--plot", file=args.study)
        keys = numeric[:3]
    return keys[0], keys[1], keys[2] if len(keys) > 2 else None
