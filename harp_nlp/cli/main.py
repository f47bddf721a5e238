"""The ``harp-nlp`` command.

    harp-nlp solve FILE [--method nlp|closed-form|bisection|sweep] [--tensions T ...]
                        [--sensitivities] [--json]
    harp-nlp bench [FILES ...] [--repeat N] [--sweep-repeat N] [--batch B] [--memory B] [--json]
    harp-nlp optimize FILE (--tension-max T | --budget B | --require-payload P) [...] [--json]
    harp-nlp tension-sweep FILE [FILE ...] [--levels 5 10 ...] [--offsets 0 5 5] [--csv F] [--json] [--plot F]
    harp-nlp envelope FILE [--plane x-z | --sphere N] [--compare-tensions T ...] [--json] [--plot F]
    harp-nlp plot FILE --out FIG.png
    harp-nlp validate DATA.csv [--method M] [--json] [--plot PNG]
    harp-nlp calibrate DATA.csv [--ring-radius] [--json]

Exit status: 0 done, 1 a solver failed (or could not answer: a fit the data do not determine,
matplotlib missing for a plot), 2 bad input (files and options).
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..studies.bench import METHODS as BENCH_METHODS
from ..errors import HarpError, ProblemError, SolverError
from ..model.problem import Problem, load_problem
from ..solvers.result import FAILED, UNBOUNDED, Result
from ..studies.sensitivity import sensitivities
from ..solvers.solve import METHODS, solve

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
    except SolverError as e:
        print(f"harp-nlp: solver error: {e}", file=sys.stderr)
        return EXIT_FAILED
    except HarpError as e:                   # e.g. matplotlib missing for a plot
        print(f"harp-nlp: error: {e}", file=sys.stderr)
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
    b.add_argument("--repeat", type=_count(1), default=20, help="warm calls per fast method (20)")
    b.add_argument("--sweep-repeat", type=_count(1), default=2, help="warm calls of the sweep (2)")
    b.add_argument("--methods", nargs="+", choices=list(BENCH_METHODS), default=list(BENCH_METHODS))
    b.add_argument("--batch", type=_count(0), default=1000, metavar="B",
                   help="closed-form throughput on B random snakes (1000; 0 skips)")
    b.add_argument("--memory", type=_count(0), default=0, metavar="B",
                   help="peak memory of the closed form on B random snakes (0 skips)")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.set_defaults(run=_bench)

    o = sub.add_parser("optimize", help="optimal tendon tensions (one IPOPT program)", description=(
        "Maximise the payload over tensions within bounds (and a budget), or find the least "
        "total (or largest) tension that holds a required payload, in one or several directions."))
    o.add_argument("file")
    o.add_argument("--tension-min", type=float, default=0.0, help="N (default 0)")
    o.add_argument("--tension-max", type=float, help="N")
    o.add_argument("--budget", type=float, help="sum of tensions at most B (N)")
    o.add_argument("--require-payload", type=float, metavar="P",
                   help="find the least tension that holds P newtons instead")
    o.add_argument("--minimize", choices=["total", "max"], default="total",
                   help="with --require-payload: the total (default) or the largest tension")
    o.add_argument("--direction", type=_vector, action="append", metavar="X,Y,Z",
                   help="load direction (repeatable; default: the file's)")
    o.add_argument("--json", action="store_true")
    o.add_argument("--plot", type=_output, metavar="PNG", help="the snake at the optimal tensions")
    o.set_defaults(run=_optimize)

    t = sub.add_parser("tension-sweep", help="payload against tension (the paper's Figs. 6-7)",
                       description="Payload against tension for each file; one curve per file.")
    t.add_argument("files", nargs="+", metavar="FILE")
    t.add_argument("--levels", type=float, nargs="+", default=[5, 10, 15, 20, 25, 30, 35],
                   help="T1 levels in N (default 5 10 ... 35)")
    t.add_argument("--offsets", type=float, nargs="+", metavar="DT",
                   help="T_k = level + DT_k, e.g. 0 5 5 for T2 = T3 = T1 + 5 N (default: equal)")
    t.add_argument("--method", choices=list(METHODS), default="nlp")
    t.add_argument("--csv", type=_output, metavar="FILE", help="write the table as CSV")
    t.add_argument("--json", action="store_true")
    t.add_argument("--plot", type=_output, metavar="PNG")
    t.set_defaults(run=_tension_sweep)

    e = sub.add_parser("envelope", help="payload against load direction")
    e.add_argument("file")
    g = e.add_mutually_exclusive_group()
    g.add_argument("--plane", choices=["x-z", "y-z", "x-y"], help="directions in a world plane")
    g.add_argument("--sphere", type=_count(2), default=2000, metavar="N", help="N directions (2000)")
    e.add_argument("--points", type=_count(3), default=360, help="directions in the plane (360)")
    e.add_argument("--compare-tensions", type=float, nargs="+", metavar="T",
                   help="also with these tensions (N)")
    e.add_argument("--json", action="store_true")
    e.add_argument("--plot", type=_output, metavar="PNG", help="polar plot (needs --plane)")
    e.set_defaults(run=_envelope)

    f = sub.add_parser("plot", help="the snake, its utilisation and per-link payloads")
    f.add_argument("file")
    f.add_argument("--out", type=_output, required=True, metavar="PNG")
    f.add_argument("--method", choices=list(METHODS), default="nlp")
    f.set_defaults(run=_plot)

    v = sub.add_parser("validate", help="model against measured payloads (the paper's Table I)")
    v.add_argument("data", help="measurement CSV: problem,T1..TK,measured_payload")
    v.add_argument("--method", choices=list(METHODS), default="nlp")
    v.add_argument("--json", action="store_true")
    v.add_argument("--plot", type=_output, metavar="PNG", help="predicted against measured")
    v.set_defaults(run=_validate)

    c = sub.add_parser("calibrate", help="fit the friction coefficient to measured payloads")
    c.add_argument("data", help="measurement CSV: problem,T1..TK,measured_payload")
    c.add_argument("--ring-radius", action="store_true", help="fit r_c too")
    c.add_argument("--json", action="store_true")
    c.set_defaults(run=_calibrate)
    return p


def _validate(args: argparse.Namespace) -> int:
    from ..studies import validation

    ms = validation.read_measurements(args.data)
    tab = validation.table(ms, validation.predict(ms, args.method))
    if args.plot:
        from ..studies import plots
        plots.predicted_measured(tab, args.plot)
    if args.json:
        print(json.dumps({"file": args.data, "method": args.method, **tab}, allow_nan=False))
        return EXIT_OK
    print(f"{args.data}: {tab['overall']['experiments']} experiments, model: {args.method}\n")
    print(f" {'configuration':<34} {'n':>3}  {'mean abs error':>20}  {'max error':>20}")
    for name, s in [*tab["configurations"].items(), ("overall", tab["overall"])]:
        pct = lambda x: "-" if x is None else f"{x:.2f}%"  # noqa: E731
        print(f" {name:<34.34} {s['experiments']:>3}  {s['mean_abs_error']:>9.3f} N ({pct(s['mean_abs_error_pct']):>7})"
              f"  {s['max_error']:>9.3f} N ({pct(s['max_error_pct']):>7})")
    print("\n percentages: of the configuration's largest measured payload (as the paper's Table I)")
    return EXIT_OK


def _calibrate(args: argparse.Namespace) -> int:
    from ..studies import validation

    ms = validation.read_measurements(args.data)
    c = validation.calibrate(ms, ring_radius=args.ring_radius)
    if args.json:
        print(json.dumps({"file": args.data, **c.to_dict()}, allow_nan=False))
        return EXIT_OK
    print(f"{args.data}: {c.experiments} experiments, least squares of predicted - measured payload")
    print(f"  friction     mu_f = {c.friction:.4f} ± {c.friction_std:.4f} (1 sigma)")
    if c.ring_radius is not None:
        print(f"  ring radius  r_c  = {c.ring_radius * 1e3:.3f} ± {c.ring_radius_std * 1e3:.3f} mm")
    res = np.array(c.residuals)
    print(f"  residuals    rms {c.rms:.4f} N, max |.| {np.abs(res).max():.4f} N, mean {res.mean():+.4f} N"
          f" ({c.evaluations} model evaluations)")
    return EXIT_OK


def _count(minimum: int):
    """An argparse type: a whole number >= ``minimum``."""
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            n = None
        if n is None or n < minimum:
            raise argparse.ArgumentTypeError(f"expected a whole number >= {minimum}, got {text!r}")
        return n
    return parse


def _output(text: str) -> str:
    """An argparse type: a file to write, in a directory that exists."""
    parent = Path(text).parent
    if not parent.is_dir():
        raise argparse.ArgumentTypeError(f"cannot write {text!r}: no directory {str(parent)!r}")
    return text


def _with_tensions(problem: Problem, values, file: str, option: str) -> Problem:
    """``problem`` with tensions from a command-line option; bad values name file and option."""
    try:
        return problem.with_tensions(values[0] if len(values) == 1 else list(values))
    except ProblemError as e:
        raise ProblemError(f"{e.key}: {e.message}" if e.key else e.message, key=option, file=file) from None


def _vector(text: str) -> list[float]:
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        v = []
    if len(v) != 3 or not any(v) or not all(np.isfinite(v)):
        raise argparse.ArgumentTypeError(f"expected three numbers X,Y,Z, not all zero: {text!r}")
    return v


def _progress(enabled: bool, label: str):
    """A one-line progress bar on stderr (only on a terminal)."""
    if not enabled:
        return lambda fraction: None

    def show(fraction: float) -> None:
        n = int(30 * fraction)
        end = "\n" if fraction >= 1 else ""
        print(f"\r{label} [{'#' * n}{'.' * (30 - n)}] {fraction:4.0%}", end=end, file=sys.stderr,
              flush=True)
    return show


def _optimize(args: argparse.Namespace) -> int:
    from ..studies.optimize import optimize_tensions

    problem = load_problem(args.file)
    if args.require_payload is None and args.tension_max is None and args.budget is None:
        raise ProblemError("give --tension-max or --budget (or --require-payload)", key="optimize",
                           file=args.file)
    for name in ("tension_min", "tension_max", "budget", "require_payload"):
        v = getattr(args, name)
        if v is not None and not (np.isfinite(v) and v >= 0):
            raise ProblemError(f"must be a finite number >= 0, got {v}", key="--" + name.replace("_", "-"),
                               file=args.file)
    if args.tension_max is not None and args.tension_max < args.tension_min:
        raise ProblemError("must be >= --tension-min", key="--tension-max", file=args.file)
    opt = optimize_tensions(problem, args.tension_min, args.tension_max, args.budget,
                            args.require_payload, args.direction, args.minimize)
    if args.plot and opt.success:
        from ..studies import plots
        best = problem.with_tensions(opt.tensions)
        plots.snake(best, solve(best), args.plot, title=f"{problem.name}: optimal tensions "
                    f"{_list([round(t, 2) for t in opt.tensions])} N")
    if args.json:
        print(json.dumps({"file": args.file, **opt.to_dict()}, allow_nan=False, default=float))
    else:
        if not opt.success:
            print(f"{problem.name}: the tension program failed ({opt.solver_status})")
        else:
            print(f"{problem.name}  ({args.file})\n  objective     {opt.objective}\n"
                  f"  tensions      {_list([round(t, 4) for t in opt.tensions])} N"
                  f" (total {opt.total_tension:.4g} N)\n"
                  f"  payload       {_fmt_payload(opt.payload)} (certified by the closed form)\n"
                  f"  per direction " + "; ".join(
                      f"[{', '.join(f'{x:.3g}' for x in u)}]: {_fmt_payload(q)}, weakest link {k}"
                      for u, q, k in zip(opt.directions, opt.payloads, opt.weakest_links)) +
                  f"\n  active bounds {', '.join(opt.active) or 'none'}\n"
                  f"  solver        IPOPT {opt.solver_status}, {opt.iterations} iterations,"
                  f" {opt.extra['rounds']} round(s)")
    return EXIT_OK if opt.success else EXIT_FAILED


def _fmt_payload(p: float | None) -> str:
    return "unbounded" if p is None else f"{p:.4f} N"


def _tension_sweep(args: argparse.Namespace) -> int:
    from ..studies.tension_sweep import tension_sweep

    problems = [load_problem(f) for f in args.files]
    for f, p in zip(args.files, problems):
        if args.offsets is not None and len(args.offsets) != p.robot.tendons:
            raise ProblemError(f"expected {p.robot.tendons} offsets, got {len(args.offsets)}",
                               key="--offsets", file=f)
    offsets = np.zeros(1) if args.offsets is None else np.asarray(args.offsets)
    for f, p in zip(args.files, problems):
        for level in args.levels:
            _with_tensions(p, list(np.broadcast_to(level + offsets, (p.robot.tendons,))), f,
                           "--levels/--offsets")
    bar = _progress(sys.stderr.isatty() and not args.json, "tension sweep")
    sweeps = []
    for i, p in enumerate(problems):
        sweeps.append(tension_sweep(p, args.levels, args.offsets, args.method,
                                    lambda x, i=i: bar((i + x) / len(problems))))
    if args.csv:
        import csv
        K = max(p.robot.tendons for p in problems)
        with open(args.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["problem", "level"] + [f"T{k + 1}" for k in range(K)] +
                       ["payload", "weakest_link", "binding"])
            for name, rows in zip(args.files, sweeps):
                for r in rows:
                    w.writerow([name, r["level"], *r["tensions"], *[""] * (K - len(r["tensions"])),
                                "" if r["payload"] is None else r["payload"], r["weakest_link"] or "",
                                r["binding"] or ""])
    if args.plot:
        from ..studies import plots
        pattern = "equal tensions" if args.offsets is None else "T = T1 + " + _list(args.offsets) + " N"
        # label by file (a problem's name may describe its own tensions, not the sweep's)
        plots.tension_curves([(Path(f).stem, rows) for f, rows in zip(args.files, sweeps)], args.plot,
                             title=f"payload against tension ({pattern})")
    if args.json:
        print(json.dumps({"sweeps": [{"file": f, "name": p.name, "rows": rows}
                                     for f, p, rows in zip(args.files, problems, sweeps)]}, allow_nan=False))
    else:
        for f, p, rows in zip(args.files, problems, sweeps):
            print(f"{p.name}  ({f})\n {'T1 level':>9}  {'tensions [N]':<22} {'payload [N]':>11}  weakest  binding")
            for r in rows:
                print(f" {r['level']:9.2f}  {_list([round(t, 3) for t in r['tensions']]):<22} "
                      f"{_fmt_payload(r['payload']).replace(' N', ''):>11}  {r['weakest_link'] or '-':>7}"
                      f"  {r['binding'] or '-'}")
    failed = any(r["status"] == FAILED for rows in sweeps for r in rows)
    return EXIT_FAILED if failed else EXIT_OK


def _envelope(args: argparse.Namespace) -> int:
    from ..studies.envelope import envelope, plane_directions, sphere_directions

    problem = load_problem(args.file)
    if args.plot and not args.plane:
        raise ProblemError("the polar plot needs --plane", key="--plot", file=args.file)
    if args.plane:
        angles, U = plane_directions(args.plane, args.points)
    else:
        angles, U = None, sphere_directions(args.sphere)
    cases = [problem]
    if args.compare_tensions:
        cases.append(_with_tensions(problem, args.compare_tensions, args.file, "--compare-tensions"))
    bar = _progress(sys.stderr.isatty() and not args.json, "envelope")
    envs = []
    for i, p in enumerate(cases):
        envs.append(envelope(p, U, angles))
        bar((i + 1) / len(cases))
    if args.plot:
        from ..studies import plots
        plots.polar_envelope([(f"T = {_list(e.tensions)} N", e) for e in envs], args.plane, args.plot)
    if args.json:
        print(json.dumps({"file": args.file, "plane": args.plane, "envelopes": [e.to_dict() for e in envs]},
                         allow_nan=False))
    else:
        where = f"the {args.plane} plane ({args.points} directions)" if args.plane else f"{len(U)} directions"
        print(f"{problem.name}  ({args.file}): payload over {where}")
        for e in envs:
            fin = e.payload[np.isfinite(e.payload)]
            print(f"  T = {_list(e.tensions)} N: weakest direction [{', '.join(f'{x:.4f}' for x in e.weakest_direction)}]"
                  f" holds {e.weakest_payload:.4f} N; strongest sampled "
                  f"{fin.max() if fin.size else float('nan'):.4f} N; unbounded in {int((~np.isfinite(e.payload)).sum())}")
    return EXIT_OK


def _plot(args: argparse.Namespace) -> int:
    from ..studies import plots

    problem = load_problem(args.file)
    result = solve(problem, args.method)
    print(plots.snake(problem, result, args.out))
    return EXIT_FAILED if result.status == FAILED else EXIT_OK


def _solve(args: argparse.Namespace) -> int:
    problem = load_problem(args.file)
    if args.tensions is not None:
        problem = _with_tensions(problem, args.tensions, args.file, "--tensions")
    result = solve(problem, method=args.method)
    sens = None
    if args.sensitivities and result.bounded and result.weakest.status == "solved":
        sens = sensitivities(problem, "closed-form" if args.method == "closed-form" else "nlp",
                             result=result)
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
    from ..studies import bench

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
