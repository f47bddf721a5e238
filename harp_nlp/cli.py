"""The ``harp-nlp`` command.

    harp-nlp solve FILE [--method nlp|closed-form|bisection|sweep] [--tensions T ...]
                        [--sensitivities] [--json]
    harp-nlp bench [FILES ...] [--repeat N] [--sweep-repeat N] [--batch B] [--memory B] [--json]

Exit status: 0 solved (bounded or not), 1 a solver failed at some joint, 2 bad input.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import sys
from collections.abc import Sequence

import numpy as np

from .bench import METHODS as BENCH_METHODS
from .errors import HarpError, ProblemError
from .problem import Problem, load_problem
from .result import FAILED, UNBOUNDED, Result
from .sensitivity import sensitivities
from .solve import METHODS, solve

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2


def main(argv: Sequence[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except BrokenPipeError:                  # e.g. `harp-nlp solve FILE | head`: not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except ProblemError as e:
        print(f"harp-nlp: error: {e}", file=sys.stderr)
        return EXIT_INPUT
    except HarpError as e:
        print(f"harp-nlp: solver error: {e}", file=sys.stderr)
        return EXIT_FAILED


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="harp-nlp", description=(
        "Payload capacity of a tendon-stiffened HARP snake (Cai, Orekhov, Choset) before a "
        "joint slips."))
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("solve", help="payload of one problem file", description=(
        "Payload of the snake (N), the weakest link and the binding constraint, with a "
        "per-link table."))
    s.add_argument("file", help="problem file (YAML)")
    s.add_argument("--method", choices=list(METHODS), default="nlp",
                   help="nlp: CasADi + IPOPT (default); closed-form: exact roots of the slip "
                   "margins; bisection: reference; sweep: the paper's 0.05 N sweep (slow)")
    s.add_argument("--tensions", type=float, nargs="+", metavar="T",
                   help="override the file's tensions (N): one value for all tendons or one each")
    s.add_argument("--sensitivities", action="store_true",
                   help="also d payload / d (tensions, friction, joint angles) at the weakest link")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(run=_solve)
    b = sub.add_parser("bench", help="time every method against the paper's sweep", description=(
        "Cold and warm time per snake of each method, the ratio to the sweep measured in the "
        "same run, the agreement with the closed form, and the solvers' work counts."))
    b.add_argument("files", nargs="*", help="problem files (default: problems/*.yaml)")
    b.add_argument("--repeat", type=int, default=20, help="warm calls per fast method (20)")
    b.add_argument("--sweep-repeat", type=int, default=2, help="warm calls of the sweep (2)")
    b.add_argument("--methods", nargs="+", choices=list(BENCH_METHODS), default=list(BENCH_METHODS))
    b.add_argument("--batch", type=int, default=1000, metavar="B",
                   help="closed-form throughput on B random snakes (1000; 0 skips)")
    b.add_argument("--memory", type=int, default=0, metavar="B",
                   help="peak memory of the closed form on B random snakes (0 skips)")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.set_defaults(run=_bench)
    return p


def _solve(args: argparse.Namespace) -> int:
    problem = load_problem(args.file)
    if args.tensions is not None:
        t = args.tensions[0] if len(args.tensions) == 1 else args.tensions
        try:
            problem = problem.with_tensions(t)
        except ProblemError as e:
            raise ProblemError(e.message, key="--tensions", file=args.file) from None
    result = solve(problem, method=args.method)
    sens = None
    if args.sensitivities and result.bounded and result.weakest.status == "solved":
        sens = sensitivities(problem, "closed-form" if args.method == "closed-form" else "nlp")
    if args.json:
        out = {"file": args.file, **result.to_dict(), "problem": problem.to_dict()}
        if args.sensitivities:
            out["sensitivities"] = None if sens is None else sens.to_dict()
        print(json.dumps(out, allow_nan=False))
    else:
        print(report(result, problem, args.file))
        if args.sensitivities:
            print(_sensitivity_report(sens))
    return EXIT_FAILED if result.status == FAILED else EXIT_OK


def _sensitivity_report(s) -> str:
    if s is None:
        return "\nsensitivities: none (the payload is unbounded, zero, or failed)"
    top = np.argsort(-np.abs(np.r_[s.phi, s.theta]))[:3]
    n = s.phi.size
    joints = ", ".join(f"{'phi' if k < n else 'theta'}_{k % n + 1} {np.r_[s.phi, s.theta][k]:+.3g}"
                       for k in top)
    return (f"\nsensitivities of link {s.link}'s payload ({s.method}):\n"
            f"  d/dT_k     {_list([round(x, 5) for x in s.tensions])} N/N\n"
            f"  d/dmu_f    {s.friction:+.4g} N\n"
            f"  d/dangles  largest: {joints} N/rad")


def _bench(args: argparse.Namespace) -> int:
    from . import bench

    files = args.files or sorted(glob.glob("problems/*.yaml"))
    if not files:
        raise ProblemError("no problem files given and ./problems has none", key="FILES")
    problems = [load_problem(f) for f in files]
    tty = sys.stderr.isatty() and not args.json
    progress = (lambda msg: print(f"\r\033[K{msg}", end="", file=sys.stderr, flush=True)) if tty \
        else (lambda msg: None)
    report_ = {"machine": bench.machine(), "problems": [
        bench.bench_problem(p, args.repeat, args.sweep_repeat, args.methods, progress) for p in problems]}
    if args.batch:
        progress(f"closed-form batch of {args.batch}")
        report_["batch"] = bench.bench_batch(args.batch)
    if args.memory:
        progress(f"closed-form memory on {args.memory}")
        report_["memory"] = bench.bench_memory(args.memory)
    if tty:
        print("\r\033[K", end="", file=sys.stderr)
    print(json.dumps(report_, allow_nan=False) if args.json else bench.table(report_))
    return EXIT_OK


def report(result: Result, problem: Problem, file: str = "") -> str:
    """The human-readable report of a solve."""
    r = problem.robot
    u = ", ".join(f"{x:g}" for x in problem.load_direction)
    lines = [
        f"{problem.name}" + (f"  ({file})" if file else ""),
        f"  robot: {r.links} links, L = {r.link_length * 1e3:g} mm, r_o = {r.contact_radius * 1e3:g} mm,"
        f" mu_f = {r.friction:g}, mu_m = {r.torsion_friction * 1e3:.3g} mm;"
        f" tensions {_list(problem.tensions)} N; load along [{u}]",
    ]
    if result.status == FAILED:
        failed = [l.link for l in result.links if l.status == FAILED]
        lines.append(f"payload       unknown: the solver failed at joint(s) {_list(failed)}")
    elif not result.bounded:
        lines.append("payload       unbounded: no joint slips up to the load cap")
    else:
        lines.append(f"payload       {result.payload:.4f} N")
        lines.append(f"weakest link  {result.weakest_link} ({result.binding})")
    lines.append(f"solved by     {result.method}, {len(result.links)} joints in "
                 f"{result.time_s * 1e3:.1f} ms")
    lines.append("")
    lines.append(" link  payload[N]  binding        F_N[N]   F_f[N]  M_t[mN·m]  alpha[°]  beta[°]"
                 "  gamma[°]  status")
    for l in result.links:
        pay = "unbounded" if l.status == UNBOUNDED else _num(l.payload, "10.4f")
        mark = " <" if l.link == result.weakest_link else ""
        lines.append(
            f" {l.link:4d}  {pay:>10}  {l.binding or '-':<12} {_num(l.F_N, '8.3f')} "
            f"{_num(l.F_f, '8.3f')} {_num(None if l.M_t is None else l.M_t * 1e3, '10.3f')} "
            f"{_num(l.alpha_deg, '9.2f')} {_num(l.beta_deg, '8.2f')} {_num(l.gamma_deg, '9.2f')}"
            f"  {l.status}{'' if l.solver_status is None else ' (' + l.solver_status + ')'}{mark}")
    return "\n".join(lines)


def _num(x: float | None, fmt: str) -> str:
    width = int(fmt.split(".")[0]) if fmt[0].isdigit() else 0
    return f"{'-':>{width}}" if x is None else format(x, fmt)


def _list(xs: Sequence[float]) -> str:
    return "[" + ", ".join(f"{x:g}" for x in xs) + "]"


if __name__ == "__main__":
    sys.exit(main())
