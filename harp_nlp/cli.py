"""The ``harp-nlp`` command.

    harp-nlp solve FILE [--method nlp|bisection] [--tensions T ...] [--json]

Exit status: 0 solved (bounded or not), 1 a solver failed at some joint, 2 bad input.
"""
from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from .errors import HarpError, ProblemError
from .problem import Problem, load_problem
from .result import FAILED, UNBOUNDED, Result
from .solve import METHODS, solve

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2


def main(argv: Sequence[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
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
    s.add_argument("--method", choices=sorted(METHODS), default="nlp",
                   help="nlp: CasADi + IPOPT (default); bisection: closed-form reference")
    s.add_argument("--tensions", type=float, nargs="+", metavar="T",
                   help="override the file's tensions (N): one value for all tendons or one each")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(run=_solve)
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
    if args.json:
        print(json.dumps({"file": args.file, **result.to_dict(), "problem": problem.to_dict()},
                         allow_nan=False))
    else:
        print(report(result, problem, args.file))
    return EXIT_FAILED if result.status == FAILED else EXIT_OK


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
