"""``harp-nlp plan`` and ``harp-nlp deploy``: a payload-maximising shape to a target, and the
payload along a follow-the-leader deployment.

Options are read as text and checked here (:mod:`.common`), so that every bad one (a target
that is not three numbers, a negative radius, an obstacle containing the base, a negative
required payload) gets the one-line ``harp-nlp plan: error: --OPTION: ...`` and exit status 2.
"""
from __future__ import annotations

import argparse
import sys

from ..errors import ProblemError, printable
from ..model.problem import load_problem
from .common import (CSV_UNBOUNDED, EXIT_FAILED, EXIT_OK, OptionError, add_bare_alias, add_locked, add_tendon_state,
                     checked_output, csv_payload, csv_writer, fmt_list, fmt_payload, nothing_written, one_stdout, option_names, output,
                     parse_number, parse_numbers, plural, print_json, tendon_clause, tendon_keys, with_locked,
                     with_tendon_state)

_PLAN_FILE = output(".yaml", ".yml")
_CSV_FILE = output(".csv", "-")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plan", help="payload-maximising shape that reaches a target", description=(
        "The joint angles (and tensions, with bounds or a requirement) that put the tip at the "
        "target, keep the joint limits and clear the obstacles, and maximise the payload "
        "certified by the closed form (or hold --require-payload with the least total tension)."))
    p.add_argument("file", help="problem file (its robot, tensions, load and gravity)")
    p.add_argument("--target", metavar="X,Y,Z", help="tip position, m (world frame; required)")
    p.add_argument("--tip-axis", metavar="DX,DY,DZ", help="direction of the distal link's axis")
    p.add_argument("--tolerance", default="1e-6", metavar="M", help="tip error allowed, m (1e-6)")
    p.add_argument("--require-payload", metavar="F",
                   help="hold F newtons with the least total tension (default: maximise the payload)")
    p.add_argument("--tension-min", metavar="A", help="N: free the tensions within [A, B]")
    p.add_argument("--tension-max", metavar="B", help="N")
    p.add_argument("--obstacle", action="append", default=[], metavar="X,Y,Z,R",
                   help="a sphere to keep every link out of, m (repeatable)")
    p.add_argument("--max-bend", metavar="DEG", help="joint limit |phi|, deg (default: the robot's, else 15)")
    p.add_argument("--deployable", action="store_true",
                   help="every shallower depth of a follow-the-leader deployment must hold itself too")
    p.add_argument("--out", metavar="PLAN.yaml", help="write the planned problem (joints_deg)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", metavar="FIG.png", help="the planned snake, target and obstacles")
    add_tendon_state(p)
    add_locked(p)
    p.set_defaults(run=_plan)

    d = sub.add_parser("deploy", help="payload at every depth of a follow-the-leader deployment",
                       description="Payload, weakest link and binding constraint at every insertion "
                       "depth (links 1..k of the file's shape), and the weakest depth; with "
                       "--require-payload, the least tensions that hold it at each depth. Deploy is the outer "
                       "snake alone by definition, so --locked does not apply: a whole HARP's "
                       "states, depth by depth, are gait's.")
    d.add_argument("file")
    d.add_argument("--require-payload", metavar="F", help="N")
    d.add_argument("--tension-min", metavar="A", default="0", help="N, with --require-payload (0)")
    d.add_argument("--tension-max", metavar="B", help="N, with --require-payload (default: none)")
    d.add_argument("--json", action="store_true")
    d.add_argument("--csv", metavar="FILE", help="write the table as CSV ('-': stdout)")
    add_bare_alias(d, "--csv", "-", "'deploy --csv' without a file",     # the old stdout switch
                   "'deploy --csv -' (stdout) or 'deploy --csv FILE'")
    d.add_argument("--plot", metavar="FIG.png", help="payload against insertion depth")
    add_tendon_state(d)
    d.set_defaults(run=_deploy)


def _api_error(e: ProblemError, file: str) -> ProblemError:
    """A ProblemError of the planning API, named by its command-line option."""
    option = {"target": "--target", "tip_axis": "--tip-axis", "tolerance": "--tolerance",
              "require_payload": "--require-payload", "tension_min": "--tension-min",
              "tension_max": "--tension-max", "max_bend_deg": "--max-bend"}
    key = e.key or ""
    head = key.split("[")[0].split(".")[0]
    if key == "obstacles":                      # all of them (their count)
        key = "--obstacle"
    elif head == "obstacles":
        key = "--obstacle #" + key[len("obstacles"):].split(".")[0].strip("[]").split("][")[0]
    else:
        key = option.get(head, key)
    if key.startswith("--"):
        return OptionError(option_names(e.message), key)
    return ProblemError(e.message, key=key, file=file)


# -- plan ------------------------------------------------------------------------------------
def _plan(args: argparse.Namespace) -> int:
    from ..planning.plan import plan_shape

    f = args.file
    if args.target is None:
        raise OptionError("required: the tip position X,Y,Z (m)", "--target")
    target = parse_numbers(args.target, "--target", 3, "three numbers X,Y,Z (m)")
    axis = None if args.tip_axis is None else parse_numbers(args.tip_axis, "--tip-axis", 3,
                                                            "three numbers DX,DY,DZ")
    if axis is not None and not any(axis):
        raise OptionError("must not be the zero vector", "--tip-axis")
    tol = parse_number(args.tolerance, "--tolerance", positive=True)
    require = parse_number(args.require_payload, "--require-payload")
    t_lo = parse_number(args.tension_min, "--tension-min")
    t_hi = parse_number(args.tension_max, "--tension-max")
    bend = parse_number(args.max_bend, "--max-bend", positive=True)
    obstacles = []
    for k, text in enumerate(args.obstacle):
        ob = parse_numbers(text, f"--obstacle #{k}", 4, "four numbers X,Y,Z,R (m)")
        if ob[3] <= 0:
            raise OptionError(f"the radius must be > 0, got {ob[3]:g}", f"--obstacle #{k}")
        obstacles.append(ob)
    out, plot = checked_output(args.out, "--out", _PLAN_FILE), checked_output(args.plot, "--plot")
    problem = with_locked(with_tendon_state(load_problem(f), args), args, f)
    try:
        plan = plan_shape(problem, target, tip_axis=axis, tolerance=tol, require_payload=require,
                          tension_min=t_lo, tension_max=t_hi, obstacles=obstacles, max_bend_deg=bend,
                          deployable=args.deployable)
    except ProblemError as e:
        raise _api_error(e, f) from None
    if out:
        plan.problem.save(out)
    if plot:
        from ..planning import plots
        plots.planned_snake(plan, plot, obstacles)
    if args.json:
        print_json("plan", {**plan.to_dict(), **tendon_keys(problem), "problem": plan.problem.to_dict()},
                   name=problem.name, file=f)
    else:
        print(plan_report(plan, printable(problem.name), printable(f)))
    return EXIT_OK


def plan_report(plan, name: str, file: str) -> str:
    """The human-readable report of a plan."""
    axis = "" if plan.axis_error_deg is None else f", tip axis within {plan.axis_error_deg:.2g} deg"
    lines = [f"{name}  ({file}): planned to target {fmt_list([round(x, 6) for x in plan.target])} m"
             + tendon_clause(plan.problem),
             f"  payload       {fmt_payload(plan.payload)} (closed form at the planned shape)"
             + ("" if plan.weakest_link is None else f"; weakest link {plan.weakest_link} ({plan.binding})"),
             f"  tip           {fmt_list([round(x, 6) for x in plan.tip])} m, error {plan.tip_error:.2g} m{axis}",
             f"  tensions      {fmt_list([round(t, 4) for t in plan.tensions])} N (total {sum(plan.tensions):.4g} N)",
             f"  objective     {plan.objective}"
             + (f" (hold {plan.require_payload:g} N)" if plan.require_payload is not None else "")
             + ("; deployable (every depth holds itself)" if plan.deployable else "")
             + f"; {plan.rounds} round(s)",
             "  guesses       " + "; ".join(
                 f"{g['name']}: " + (fmt_payload(g['payload']) if g['status'] == 'solved'
                                     else g['solver_status']) for g in plan.guesses) + f"  (best: {plan.guess})"]
    if plan.gait is not None:
        g = plan.gait
        lines.append(f"  gait          {g['steps']} steps hold; weakest step {g['step']} ({g['action']}, {g['locked']} "
                     f"locked) at {g['outer_links']}/{g['inner_links']} links: {fmt_payload(g['payload'])}")
    if plan.clearance is not None:
        lines.append(f"  clearance     {plan.clearance * 1e3:.3f} mm (closest link surface to an obstacle)")
    lines.append(f"  time          {plan.time_s:.2f} s")
    lines.append("")
    lines.append(" joint   phi[°]   theta[°]")
    for i, (a, b) in enumerate(plan.joints_deg, 1):
        lines.append(f" {i:5d} {a:8.4f} {b:10.4f}")
    return "\n".join(lines)


# -- deploy ----------------------------------------------------------------------------------
def _deploy(args: argparse.Namespace) -> int:
    from ..planning.deploy import plan_deployment

    f = args.file
    require = parse_number(args.require_payload, "--require-payload")
    t_lo = parse_number(args.tension_min, "--tension-min")
    t_hi = parse_number(args.tension_max, "--tension-max")
    if require is None and (t_hi is not None or t_lo != 0):
        raise OptionError("tension bounds apply with --require-payload only (the file's tensions "
                          "are used otherwise)", "--tension-max" if t_hi is not None else "--tension-min")
    if t_hi is not None and t_hi < t_lo:
        raise OptionError("must be >= --tension-min", "--tension-max")
    plot = checked_output(args.plot, "--plot")
    csv_out = one_stdout(checked_output(args.csv, "--csv", _CSV_FILE), args.json)
    problem = with_tendon_state(load_problem(f), args)
    try:
        dep = plan_deployment(problem, require_payload=require, tension_min=t_lo, tension_max=t_hi)
    except ProblemError as e:
        raise _api_error(e, f) from None
    rows = dep.to_dict()["depths"]
    if dep.success:                          # a failing command writes no file (stdout still reports)
        if plot:
            from ..planning import plots
            plots.payload_by_depth(dep, plot)
        if csv_out and csv_out != "-":
            _deploy_csv(rows, problem.robot.tendons, require is not None, csv_out)
    if csv_out == "-":
        _deploy_csv(rows, problem.robot.tendons, require is not None, csv_out)
    if args.json:
        print_json("deploy", {**dep.to_dict(), **tendon_keys(problem)}, name=dep.name, file=f)
    elif csv_out != "-":
        print(deploy_report(dep, f, tendon_clause(problem), problem.robot.inner is not None))
    if not dep.success:
        print(f"harp-nlp: error: {dep.reason}" + nothing_written(csv_out, plot), file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _deploy_csv(rows: list[dict], K: int, tensions: bool, path: str) -> None:
    """The deployment table as CSV: a file, or stdout for ``-``."""
    with csv_writer(path) as w:
        w.writerow(["depth", "payload", "weakest_link", "binding"]
                   + ([f"T{k + 1}" for k in range(K)] + ["total_tension", "certified_payload"] if tensions else []))
        for d in rows:
            extra = []
            if tensions and d["tensions"] is None:
                extra = [""] * (K + 2)
            elif tensions:                       # certified by the closed form: None is unbounded
                extra = d["tensions"] + [d["total_tension"], CSV_UNBOUNDED if d["certified_payload"] is None
                                         else d["certified_payload"]]
            w.writerow([d["depth"], *csv_payload(d)] + extra)


def deploy_report(dep, file: str, tendons: str = "", inner: bool = False) -> str:
    """The human-readable report of a deployment (``tendons``: :func:`.common.tendon_clause`;
    ``inner``: the robot has an inner snake, and the report points to ``gait``)."""
    req = dep.require_payload
    lines = [f"{printable(dep.name)}  ({printable(file)}): follow-the-leader deployment, "
             f"{plural(len(dep.depths), 'depth')}{tendons}",
             f"  weakest depth {dep.weakest_depth}"
             + ("" if dep.weakest_depth is None else
                f" ({fmt_payload(dep.depths[dep.weakest_depth - 1].payload)})")]
    if req is not None:
        lines.append(f"  holding {req:g} N: most demanding depth {dep.most_demanding_depth}")
    lines.append(f"  time          {dep.time_s:.3f} s")
    if inner:
        lines.append("  the outer snake locked at every depth (the inner loose in it); every step of the"
                     f" gait, state by state: harp-nlp gait {printable(file)}")
    lines.append("")
    head = " depth  payload[N]  weakest  binding"
    if req is not None:
        head += "       least tensions [N]        total[N]  certified[N]"
    lines.append(head)
    for d in dep.depths:
        pay = "unbounded" if d.payload is None else f"{d.payload:10.4f}"
        binding = "slips unloaded" if d.status == "slips unloaded" else d.binding or "-"
        row = f" {d.depth:5d}  {pay:>10}  {d.weakest_link or '-':>7}  {binding:<12}"
        if req is not None:
            if d.tensions is None:
                row += f"  none ({d.solver_status})"
            else:
                row += (f"  {fmt_list([round(t, 3) for t in d.tensions]):<24} {d.total_tension:9.3f}"
                        f"  {fmt_payload(d.certified_payload).replace(' N', ''):>12}")
        lines.append(row)
    return "\n".join(lines)
