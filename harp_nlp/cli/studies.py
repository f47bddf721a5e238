"""``harp-nlp optimize``, ``tension-sweep`` and ``envelope``: the studies a designer runs."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ProblemError, printable
from ..limits import MAX_DIRECTIONS, MAX_LEVELS
from ..model.problem import load_problem
from ..solvers.result import FAILED
from ..solvers.solve import METHODS, solve
from .solve import inner_clause
from .common import (CSV_UNBOUNDED, EXIT_FAILED, EXIT_OK, OptionError, add_locked, add_tendon_state, add_vector,
                     check_sweep_joints, count, csv_payload, csv_writer, file_errors, fmt_list, fmt_payload, fmt_vector, figure,
                     nonnegative, nothing_written, one_stdout, option_names, output, print_json, progress,
                     tendon_clause, tendon_keys, vector, with_locked, with_tendon_state, with_tensions)


def register(sub: argparse._SubParsersAction) -> None:
    o = sub.add_parser("optimize", help="optimal tendon tensions (one IPOPT program)", description=(
        "Maximise the payload over tensions within bounds (and a budget), or find the least "
        "total (or largest) tension that holds a required payload, in one or several directions."))
    o.add_argument("file")
    o.add_argument("--tension-min", type=nonnegative, default=0.0, help="N (default 0)")
    o.add_argument("--tension-max", type=nonnegative, help="N")
    o.add_argument("--budget", type=nonnegative, help="sum of tensions at most B (N)")
    o.add_argument("--require-payload", type=nonnegative, metavar="F",
                   help="find the least tension that holds F newtons instead")
    o.add_argument("--minimize", choices=["total", "max"], default=None,
                   help="with --require-payload: the total (default) or the largest tension")
    o.add_argument("--direction", type=vector, action="append", metavar="X,Y,Z",
                   help="load direction (repeatable; default: the file's)")
    o.add_argument("--contacts", action="store_true",
                   help="co-optimise the tensions with the file's contact forces (docs/model.md §3.2); "
                        "without it a file's contacts are left out (payload_unsupported, conservative)")
    o.add_argument("--json", action="store_true")
    o.add_argument("--plot", type=figure, metavar="PNG", help="the snake at the optimal tensions")
    add_tendon_state(o)
    add_locked(o, "; outer optimises the outer tensions, inner the central cable's inner_tension, both "
               "every cable with each joint's share of the load (certified by solve at --locked both)")
    o.set_defaults(run=_optimize)

    t = sub.add_parser("tension-sweep", help="payload against tension (the paper's Figs. 6-7)",
                       description="Payload against tension for each file; one curve per file.")
    t.add_argument("files", nargs="+", metavar="FILE")
    add_vector(t, "--levels", default=[5, 10, 15, 20, 25, 30, 35], metavar="T,T,...",
               help="T1 levels in N (default 5,10,...,35)")
    add_vector(t, "--offsets", metavar="DT,DT,DT",
               help="T_k = level + DT_k, e.g. 0,5,5 for T2 = T3 = T1 + 5 N (default: equal)")
    t.add_argument("--method", choices=list(METHODS), default="nlp")
    t.add_argument("--csv", type=output(".csv", "-"), metavar="FILE", help="write the table as CSV ('-': stdout)")
    t.add_argument("--json", action="store_true")
    t.add_argument("--plot", type=figure, metavar="PNG")
    add_tendon_state(t)
    add_locked(t)
    t.set_defaults(run=_tension_sweep)

    e = sub.add_parser("envelope", help="payload against load direction")
    e.add_argument("file")
    g = e.add_mutually_exclusive_group()
    g.add_argument("--plane", choices=["x-z", "y-z", "x-y"], help="directions in a world plane")
    g.add_argument("--sphere", type=count(2, MAX_DIRECTIONS), default=2000, metavar="N",
                   help=f"N directions (2000; at most {MAX_DIRECTIONS})")
    e.add_argument("--points", type=count(3, MAX_DIRECTIONS), default=None,
                   help="directions in the plane, with --plane (360)")
    add_vector(e, "--compare-tensions", metavar="T,T,T", help="also with these tensions (N)")
    e.add_argument("--json", action="store_true")
    e.add_argument("--plot", type=figure, metavar="PNG", help="polar plot (needs --plane)")
    add_tendon_state(e)
    add_locked(e)
    e.set_defaults(run=_envelope)


def _optimize(args: argparse.Namespace) -> int:
    from ..studies.optimize import optimize_tensions

    if args.minimize is not None and args.require_payload is None:
        raise OptionError("chooses what to minimise while holding --require-payload: give --require-payload F "
                          "too (without it the payload is maximised)", "--minimize")
    problem = with_locked(with_tendon_state(load_problem(args.file), args), args, args.file)
    if args.contacts and not problem.contacts:
        raise OptionError(f"{args.file} has no contacts: (nothing to co-optimise)", "--contacts")
    try:
        opt = optimize_tensions(problem, args.tension_min, args.tension_max, args.budget,
                                args.require_payload, args.direction, args.minimize or "total",
                                contacts=args.contacts)
    except ProblemError as e:                  # the API's argument names, as options
        if e.key == "locked" and args.locked is None:   # the file's locked: both
            e = e.with_file(args.file)
        if e.file or (e.key and "." in e.key):   # the problem's own (a file's key)
            raise (e if e.file else e.with_file(args.file)) from None
        raise OptionError(option_names(e.message), "--" + (e.key or "optimize").replace("_", "-")) from None
    if args.plot and opt.success:
        from ..studies import plots
        best = opt.problem_at(problem)
        best = best if args.contacts else best.without_contacts()
        plots.snake(best, solve(best), args.plot, title=f"{problem.name}: optimal {_tension_names(opt)} "
                    f"{fmt_list([round(t, 2) for t in opt.tensions])} N")
    if args.json:
        print_json("optimize", {**opt.to_dict(), **tendon_keys(problem)}, name=problem.name, file=args.file)
    else:
        if not opt.success:
            print(f"{printable(problem.name)}{tendon_clause(problem)}{inner_clause(problem, optimised=True)}:"
                  f" {opt.reason}")
        else:
            tensions = (f"  inner_tension {opt.inner_tension:.4f} N (the central cable)" if opt.locked == "inner"
                        else f"  tensions      {fmt_list([round(t, 4) for t in opt.tensions])} N"
                        + (f", inner_tension {opt.inner_tension:.4f} N" if opt.locked == "both" else "")
                        + f" (total {opt.total_tension:.4g} N)")
            by = ("solve with both snakes locked, its shares certified by the closed form" if opt.locked == "both"
                  else "the closed form" + (" with the contact forces" if args.contacts else ""))
            print(f"{printable(problem.name)}  ({printable(args.file)}){tendon_clause(problem)}"
                  f"{inner_clause(problem, optimised=True)}\n"
                  f"  objective     {opt.objective}\n{tensions}\n"
                  f"  payload       {fmt_payload(opt.payload)} (certified by {by})\n"
                  "  per direction " + "; ".join(
                      f"[{', '.join(f'{x:.3g}' for x in u)}]: {fmt_payload(q)}, weakest link {k}"
                      for u, q, k in zip(opt.directions, opt.payloads, opt.weakest_links)) +
                  f"\n  active bounds {', '.join(opt.active) or 'none'}\n"
                  f"  solver        IPOPT {opt.solver_status}, {opt.iterations} iterations,"
                  f" {opt.extra['rounds']} round(s)"
                  + (f"; reported: the {opt.extra['start']}'s tensions" if opt.locked == "both" else ""))
            _print_contacts(opt, problem)
    return EXIT_OK if opt.success else EXIT_FAILED


def _tension_names(opt) -> str:
    """What ``opt`` optimised: the tensions, or in locked inner the central cable's."""
    return "inner_tension" if opt.locked == "inner" else "tensions"


def _print_contacts(opt, problem) -> None:
    """The report's contact lines: the co-optimised forces, or the contacts left out."""
    if "contacts_left_out" in opt.extra:
        print(f"  contacts      {opt.extra['contacts_left_out']} in the file, left out: this is "
              "payload_unsupported (conservative); --contacts co-optimises them")
        return
    if getattr(opt, "contact_forces", None) is None:
        return
    print(f"  unsupported   {fmt_payload(opt.payload_unsupported)} at these tensions without the contacts"
          f" (payload_unsupported; conservative)\n  found by      {opt.start}\n"
          "  contacts      (the payload above is a possible equilibrium: optimistic)")
    for u, forces in zip(opt.directions, opt.contact_forces):
        for k, (c, f) in enumerate(zip(problem.contacts, forces), 1):
            print(f"  {k:2d}  link {c.link:3d}  direction {fmt_vector(u)}  force {fmt_vector(f.force)} N, "
                  f"normal {f.normal_force:.4f} N, cone {f.cone_utilisation:.3f}")


def _tension_sweep(args: argparse.Namespace) -> int:
    from ..studies.tension_sweep import sweep_tensions

    if len(args.files) * len(args.levels) > MAX_LEVELS:
        raise ProblemError(f"{len(args.files)} files x {len(args.levels)} levels is more than "
                           f"{MAX_LEVELS} solves, the limit of one sweep", key="--levels")
    csv_out = one_stdout(args.csv, args.json)
    problems = [with_locked(with_tendon_state(load_problem(f), args), args, f) for f in args.files]
    check_sweep_joints(args.method, len(args.levels) * sum(p.robot.links for p in problems),
                       f"{len(args.files)} file(s) x {len(args.levels)} levels", "--levels")
    for f, p in zip(args.files, problems):
        if p.robot.inner is not None and p.locked == "inner":
            raise ProblemError("the outer cables are slack with the inner snake locked: sweeping their "
                               "tensions changes nothing (choose outer or both)", key="locked", file=f)
        if args.offsets is not None and len(args.offsets) != p.robot.tendons:
            raise OptionError(f"expected {p.robot.tendons} offsets (the tendons of {f}), got "
                              f"{len(args.offsets)}", "--offsets")
    offsets = np.zeros(1) if args.offsets is None else np.asarray(args.offsets)
    for f, p in zip(args.files, problems):
        for level in args.levels:
            with_tensions(p, list(np.broadcast_to(level + offsets, (p.robot.tendons,))), f,
                           "--levels/--offsets")
    bar = progress(sys.stderr.isatty() and not args.json, "tension sweep")
    sweeps = []
    for i, p in enumerate(problems):
        sweeps.append(sweep_tensions(p, args.levels, args.offsets, args.method,
                                     lambda x, i=i: bar((i + x) / len(problems))))
    failed = [(f, r["level"]) for f, rows in zip(args.files, sweeps) for r in rows if r["status"] == FAILED]
    if csv_out and (csv_out == "-" or not failed):       # a failing command writes no file
        K = max(p.robot.tendons for p in problems)
        supported = any(p.contacts for p in problems)     # contacts: also the unsupported payload
        with csv_writer(csv_out, "\r\n") as w:
            w.writerow(["problem", "level"] + [f"T{k + 1}" for k in range(K)] +
                       ["payload", "weakest_link", "binding"] + ["payload_unsupported"] * supported)
            for name, rows in zip(args.files, sweeps):
                for r in rows:
                    w.writerow([name, r["level"], *r["tensions"], *[""] * (K - len(r["tensions"])),
                                *csv_payload(r)] + [_unsupported_cell(r)] * supported)
    if args.plot and not failed:
        from ..studies import plots
        pattern = "equal tensions" if args.offsets is None else "T = T1 + " + fmt_list(args.offsets) + " N"
        # label by file (a problem's name may describe its own tensions, not the sweep's)
        plots.tension_curves([(Path(f).stem, rows) for f, rows in zip(args.files, sweeps)], args.plot,
                             title=f"payload against tension ({pattern})")
    if args.json:
        one = len(problems) == 1
        print_json("tension-sweep", {"files": list(args.files), "sweeps": [
            {"file": f, "name": p.name, **tendon_keys(p), "rows": rows}
            for f, p, rows in zip(args.files, problems, sweeps)]},
            name=problems[0].name if one else None, file=args.files[0] if one else None)
    elif csv_out != "-":
        for f, p, rows in zip(args.files, problems, sweeps):
            print(f"{printable(p.name)}  ({printable(f)}){tendon_clause(p)}\n {'T1 level':>9}  {'tensions [N]':<22}"
                  f" {'payload [N]':>11}  weakest  binding" + ("  unsupported [N]" if p.contacts else ""))
            for r in rows:
                pay = "failed" if r["status"] == FAILED else fmt_payload(r["payload"]).replace(" N", "")
                print(f" {r['level']:9.2f}  {fmt_list([round(t, 3) for t in r['tensions']]):<22} "
                      f"{pay:>11}  {r['weakest_link'] or '-':>7}  {r['binding'] or '-'}"
                      + (f"{'':{12 - len(r['binding'] or '-')}}  "
                         f"{fmt_payload(r['payload_unsupported']).replace(' N', '')}" if p.contacts else ""))
            if p.contacts:
                print("  (with the file's contacts: payload is a possible equilibrium, optimistic; "
                      "unsupported is without them)")
    if failed:
        print(f"harp-nlp: error: the solver ({args.method}) failed at "
              + "; ".join(f"{printable(f)} level {level:g} N" for f, level in failed)
              + nothing_written(None if csv_out == "-" else csv_out, args.plot), file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _unsupported_cell(row: dict) -> Any:
    """The ``payload_unsupported`` cell of a tension-sweep row (the CSV convention of
    :func:`.common.csv_payload`): empty where the solve failed or the file has no contacts,
    :data:`.common.CSV_UNBOUNDED` where unbounded."""
    if row.get("status") == FAILED or "payload_unsupported" not in row:
        return ""
    return CSV_UNBOUNDED if row["payload_unsupported"] is None else row["payload_unsupported"]


def _envelope(args: argparse.Namespace) -> int:
    from ..studies.envelope import plane_directions, sphere_directions, sweep_directions

    problem = with_locked(with_tendon_state(load_problem(args.file), args), args, args.file)
    if args.plot and not args.plane:
        raise OptionError("the polar plot needs --plane", "--plot")
    if args.points is not None and not args.plane:
        raise OptionError("counts the directions in --plane's plane: give --plane too (--sphere N counts "
                          "the directions over the sphere)", "--points")
    args.points = 360 if args.points is None else args.points
    if args.plane:
        angles, U = plane_directions(args.plane, args.points)
    else:
        angles, U = None, sphere_directions(args.sphere)
    cases = [problem]
    if args.compare_tensions and problem.robot.inner is not None and problem.locked == "inner":
        raise OptionError("the outer cables are slack with the inner snake locked: comparing their "
                          "tensions changes nothing (choose --locked outer)", "--compare-tensions")
    if args.compare_tensions:
        cases.append(with_tensions(problem, args.compare_tensions, args.file, "--compare-tensions"))
    bar = progress(sys.stderr.isatty() and not args.json, "envelope")
    # the carrier's cables: in the inner state the central cable, the outer ones being slack (§9.2)
    cables = "inner cable T" if problem.robot.inner is not None and problem.locked == "inner" else "T"
    envs = []
    for i, p in enumerate(cases):
        with file_errors(args.file):
            envs.append(sweep_directions(p, U, angles))
        bar((i + 1) / len(cases))
    if args.plot:
        from ..studies import plots
        plots.polar_envelope([(f"{cables} = {fmt_list(e.tensions)} N", e) for e in envs], args.plane, args.plot)
    if args.json:
        print_json("envelope", {"plane": args.plane, **tendon_keys(problem), "envelopes": [e.to_dict() for e in envs]},
                   name=problem.name, file=args.file)
    else:
        where = f"the {args.plane} plane ({args.points} directions)" if args.plane else f"{len(U)} directions"
        print(f"{printable(problem.name)}  ({printable(args.file)}): payload over {where}{tendon_clause(problem)}")
        for e in envs:
            fin = e.payload[np.isfinite(e.payload)]
            print(f"  {cables} = {fmt_list(e.tensions)} N: weakest direction [{', '.join(f'{x:.4f}' for x in e.weakest_direction)}]"
                  f" holds {e.weakest_payload:.4f} N; strongest sampled "
                  f"{fin.max() if fin.size else float('nan'):.4f} N; unbounded in {int((~np.isfinite(e.payload)).sum())}")
    return EXIT_OK
