"""``harp-nlp bench``: every method timed against the paper's sweep in the same run."""
from __future__ import annotations

import argparse
import glob
import os
import sys

from ..model.problem import load_problem
from ..studies.bench import METHODS as BENCH_METHODS
from .common import EXIT_OK, OptionError, add_vector, check_sweep_joints, choice, count, nonnegative, print_json

#: --batch and --memory: random 20-link snakes (about 0.7 GB of inputs and results at the limit)
MAX_BENCH_SNAKES = 1_000_000


def register(sub: argparse._SubParsersAction) -> None:
    b = sub.add_parser("bench", help="time every method against the paper's sweep", description=(
        "Cold and warm time per snake of each method, the ratio to the sweep measured in the "
        "same run, the agreement with the closed form, and the solvers' work counts; the batched "
        "NLP per snake against IPOPT's own floor; start-up in fresh processes; the targets. A "
        "file with robot.inner gets the whole HARP's rows instead (both locked against the outer "
        "snake alone, and gait), so --locked does not apply."))
    b.add_argument("files", nargs="*", help="problem files (default: problems/*.yaml)")
    b.add_argument("--repeat", type=count(1, 100_000), default=20,
                   help="warm calls per fast method (20)")
    b.add_argument("--sweep-repeat", type=count(1, 100), default=2, help="warm calls of the sweep (2)")
    add_vector(b, "--methods", item=choice(list(BENCH_METHODS)), default=list(BENCH_METHODS), metavar="M,M",
               help=f"the methods to time ({','.join(BENCH_METHODS)})")
    b.add_argument("--batch", type=count(0, MAX_BENCH_SNAKES), default=1000, metavar="B",
                   help="closed-form throughput on B random snakes (1000; 0 skips)")
    b.add_argument("--memory", type=count(0, MAX_BENCH_SNAKES), default=0, metavar="B",
                   help="peak memory of the closed form on B random snakes (0 skips)")
    b.add_argument("--many", type=count(0, 2000), default=60, metavar="B",
                   help="batched NLP (solve_many) per snake on B snakes: the problems at 0.8-1.2 x their"
                        " tensions (60; 0 skips; at most 2000)")
    add_vector(b, "--stacks", item=count(1, 50), default=[1, 2, 5, 10, 20], metavar="K,K",
               help="snakes per IPOPT call to measure with --many (1,2,5,10,20; each 1..50)")
    b.add_argument("--many-repeat", type=count(1, 100), default=5, metavar="N",
                   help="rounds of the batched NLP (5)")
    b.add_argument("--startup", type=count(0, 100), default=10, metavar="N",
                   help="time `python -c 'import harp_nlp'` and `harp-nlp solve FILE --method closed-form`"
                        " in N fresh processes each (10; 0 skips; at most 100); FILE is straight.yaml"
                        " if given, else the first file")
    b.add_argument("--tendon-friction", type=nonnegative, default=0.1, metavar="MU",
                   help="the cost of tendon friction at mu_t = MU: closed form with mu_t > 0 against"
                        " mu_t = 0, and worst against pulled, as ratios (0.1; 0 skips)")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.set_defaults(run=_bench)


def _bench(args: argparse.Namespace) -> int:
    from ..studies import bench

    files = args.files or sorted(glob.glob("problems/*.yaml"))
    if not files:
        raise OptionError("no problem files given and ./problems has none", "FILES")
    loaded = [load_problem(f) for f in files]
    _check_tendon_friction(args.tendon_friction, loaded)            # before any timing
    if "sweep" in args.methods:                        # each sweep solve as solve --method sweep's
        for f, p in zip(files, loaded):
            check_sweep_joints("sweep", p.robot.links, f, "--methods")
    # the whole HARP's files (robot.inner) get their own rows: both locked against the outer
    # snake, and the gait; the method rows, the batch and the rest take the outer-only files
    harp = [p for p in loaded if p.robot.inner is not None]
    # the files with contacts along the body: the whole-snake program against the outer-only NLP
    supported = [p for p in loaded if p.contacts]
    problems = [p for p in loaded if p.robot.inner is None and not p.contacts]
    if not problems:
        raise OptionError("needs a problem file of the outer snake alone (no robot.inner, no contacts:) "
                          "for the method rows", "FILES")
    tty = sys.stderr.isatty() and not args.json
    progress = (lambda msg: print(f"\r\033[K{msg}", end="", file=sys.stderr, flush=True)) if tty \
        else (lambda msg: None)
    report_ = {"machine": bench.machine(), "problems": [
        bench.bench_problem(p, args.repeat, args.sweep_repeat, args.methods, progress) for p in problems]}
    if args.batch:
        progress(f"closed-form batch of {args.batch}")
        from ..planning.bench import time_checker
        report_["batch"] = bench.bench_batch(args.batch)
        time_checker(report_["batch"]["c_library"])
        progress(f"closed-form batch of {args.batch} with 3 known loads each")
        report_["loads"] = bench.bench_loads(args.batch)
    if args.memory:
        progress(f"closed-form memory on {args.memory}")
        report_["memory"] = bench.bench_memory(args.memory)
    if args.many:
        report_["many"] = bench.bench_many(problems, args.many, args.stacks, args.many_repeat, progress)
    if args.tendon_friction:
        progress(f"tendon friction {args.tendon_friction:g}")
        report_["tendon_friction"] = bench.bench_tendon_friction(problems, args.tendon_friction)
    if harp:
        progress("the whole HARP: both locked, gait")
        from ..planning.bench import bench_harp
        report_["harp"] = [bench_harp(p, args.repeat) for p in harp]
    if supported:
        progress("contacts along the body")
        report_["contacts"] = [bench.bench_contacts(p, args.repeat) for p in supported]
    if args.startup:
        progress(f"start-up, {args.startup} runs")
        straight = [f for f in files if os.path.basename(f) == "straight.yaml"]
        report_["startup"] = bench.bench_startup((straight or files)[0], args.startup)
    report_["targets"] = bench.targets(report_)
    if tty:
        print("\r\033[K", end="", file=sys.stderr)
    if args.json:
        one = len(problems) == 1
        print_json("bench", {"files": list(files), **report_}, name=problems[0].name if one else None,
                   file=files[0] if one else None)
    else:
        from ..planning.bench import harp_table
        print(bench.table(report_) + "".join(harp_table(r) for r in report_.get("harp", []))
              + "".join(bench.contacts_table(r) for r in report_.get("contacts", [])))
    return EXIT_OK


def _check_tendon_friction(mu: float, problems) -> None:
    """``--tendon-friction`` checked as the robots check ``robot.tendon_friction`` (its bound
    included), on the default robot and every file's, before anything is timed (0 skips)."""
    from dataclasses import replace

    from ..errors import ProblemError
    from ..model.robot import Robot

    if not mu:
        return
    for robot in (Robot(), *(p.robot for p in problems)):
        try:
            replace(robot, tendon_friction=mu)
        except ProblemError as e:
            raise OptionError(e.message, "--tendon-friction") from None
