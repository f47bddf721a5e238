"""``harp-nlp solve`` and ``harp-nlp plot``: one problem file, its payload and its figure."""
from __future__ import annotations

import argparse
import sys

import numpy as np

from ..errors import printable
from ..model.problem import Problem, load_problem
from ..solvers.result import FAILED, UNBOUNDED, Result
from ..solvers.solve import METHODS, solve
from ..studies.sensitivity import differentiate_payload
from .common import (EXIT_FAILED, EXIT_OK, OptionError, add_alias, add_locked, add_tendon_state, add_vector,
                     check_sweep_joints, file_errors, figure, fmt_list, fmt_vector, nothing_written, num, print_json,
                     tendon_clause, with_locked, with_tendon_state, with_tensions)


def register(sub: argparse._SubParsersAction) -> None:
    s = sub.add_parser("solve", help="payload of one problem file", description=(
        "Payload of the snake (N), the weakest link and the binding constraint, with a "
        "per-link table."))
    s.add_argument("file", help="problem file (YAML)")
    s.add_argument("--method", choices=list(METHODS), default="nlp",
                   help="nlp: CasADi + IPOPT (default); closed-form: exact roots of the slip "
                   "margins; bisection: reference; sweep: the paper's 0.05 N sweep (slow)")
    add_vector(s, "--tensions", metavar="T,T,T",
               help="override the file's tensions (N): one value for all tendons or one each")
    s.add_argument("--sensitivities", action="store_true",
                   help="also d payload / d (tensions, friction, joint angles) at the weakest link")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--require-payload", type=float, metavar="F", default=None,
                   help="with contacts: also the least total normal force over the contacts that "
                   "holds F newtons (required_support) and its forces")
    s.add_argument("--no-contacts", action="store_true",
                   help="ignore the file's contacts: the unsupported payload")
    add_tendon_state(s)
    add_locked(s)
    s.set_defaults(run=_solve)
    f = sub.add_parser("plot", help="the snake, its utilisation and per-link payloads")
    f.add_argument("file")
    plot = f.add_argument("--plot", type=figure, metavar="PNG", help="the figure (.png, .pdf or .svg; required)")
    add_alias(f, "--out", plot)
    f.add_argument("--method", choices=list(METHODS), default="nlp")
    add_tendon_state(f)
    add_locked(f)
    f.set_defaults(run=_plot)


def _solve(args: argparse.Namespace) -> int:
    problem = with_locked(with_tendon_state(load_problem(args.file), args), args, args.file)
    check_sweep_joints(args.method, problem.robot.links, args.file, "--method")
    if args.tensions is not None:
        problem = with_tensions(problem, args.tensions, args.file, "--tensions")
    if args.no_contacts:
        problem = problem.without_contacts()
    if args.require_payload is not None:
        if not problem.contacts:
            raise OptionError("applies to a file with contacts: (and without --no-contacts)",
                              "--require-payload")
        if not np.isfinite(args.require_payload) or args.require_payload < 0:
            raise OptionError(f"must be a finite load >= 0 N, got {args.require_payload:g}", "--require-payload")
    result = solve(problem, method=args.method, require_payload=args.require_payload)
    sens = None
    if (args.sensitivities and result.locked != "both" and result.bounded and result.weakest.status == "solved"
            and result.weakest.payload > 0):
        with file_errors(args.file):
            sens = differentiate_payload(problem, "closed-form" if args.method == "closed-form" else "nlp",
                                         result=result)
    if args.json:
        out = {**result.to_dict(), "problem": problem.to_dict()}
        if args.sensitivities:
            out["sensitivities"] = None if sens is None else sens.to_dict()
        print_json("solve", out, name=problem.name, file=args.file)
    else:
        print(report(result, problem, args.file))
        if args.sensitivities:
            print(_sensitivity_report(sens, args.method, bool(tendon_clause(problem))))
    return EXIT_FAILED if result.status == FAILED else EXIT_OK


def _plot(args: argparse.Namespace) -> int:
    from ..studies import plots

    if args.plot is None:
        raise OptionError("required: the figure to write (.png, .pdf or .svg)", "--plot")
    problem = with_locked(with_tendon_state(load_problem(args.file), args), args, args.file)
    check_sweep_joints(args.method, problem.robot.links, args.file, "--method")
    result = solve(problem, args.method)
    if result.status == FAILED:                  # a failing command writes no file
        failed = [l.link for l in result.links if l.status == FAILED]
        print(f"harp-nlp: error: the solver ({args.method}) failed at joint(s) {fmt_list(failed)}"
              + nothing_written(args.plot), file=sys.stderr)
        return EXIT_FAILED
    print(plots.snake(problem, result, args.plot))
    return EXIT_OK


def _sensitivity_report(s, method: str, tendons: bool = False) -> str:
    """The derivatives come from the NLP or the closed form (:mod:`..studies.sensitivity`);
    for a payload from bisection or the sweep, the report says that the NLP's are shown."""
    if s is None:
        return "\nsensitivities: none (the payload is unbounded, zero, or failed)"
    top = np.argsort(-np.abs(np.r_[s.d_phi, s.d_theta]))[:3]
    n = s.d_phi.size
    joints = ", ".join(f"{'phi' if k < n else 'theta'}_{k % n + 1} {np.r_[s.d_phi, s.d_theta][k]:+.3g}"
                       for k in top)
    source = s.method if s.method == method else f"{s.method}; the payload above is from {method}"
    return (f"\nsensitivities of link {s.link}'s payload (from the {source}):\n"
            f"  d/dT_k     {fmt_list([round(x, 5) for x in s.d_tensions])} N/N\n"
            f"  d/dmu_f    {s.d_friction:+.4g} N\n"
            + (f"  d/dmu_t    {s.d_tendon_friction:+.4g} N\n" if tendons and s.d_tendon_friction is not None else "") +
            f"  d/dangles  largest: {joints} N/rad")


def inner_clause(problem: Problem, optimised: bool = False) -> str:
    """The header line of the inner snake and the locked state (docs/model.md §9), or "" where
    the robot has none (so that outer-only reports read as they always did); ``optimised``: the
    report of a tension optimum (in ``inner`` the central cable is the variable)."""
    inner = problem.robot.inner
    if inner is None:
        return ""
    what = {"outer": "the outer snake locked (the inner loose)", "inner": "the inner snake locked (the outer loose)",
            "both": "both snakes locked"}[problem.locked]
    share = "" if inner.load_share is None else f", inner share fixed at {inner.load_share:g}"
    return (f"\n  state: {what}; inner snake r_o = {inner.contact_radius * 1e3:g} mm,"
            f" mu_f = {inner.friction:g}, mu_m = {inner.friction * inner.ring_radius * 1e3:.3g} mm,"
            f" central cable " + (f"optimised (the file's {problem.inner_tension:g} N)" if optimised
                                  and problem.locked in ("inner", "both") else f"{problem.inner_tension:g} N") + share)


def loads_lines(problem: Problem) -> list[str]:
    """The report's lines of the payload's link and the known loads (docs/model.md §3.1)."""
    out = []
    if problem.load_link is not None:
        out.append(f"  payload on link {problem.load_link} (the joints beyond it do not carry it)")
    for k, q in enumerate(problem.loads, 1):
        moment = f", moment [{', '.join(f'{x:g}' for x in q.moment)}] N·m" if any(q.moment) else ""
        out.append(f"  known load {k}: [{', '.join(f'{x:g}' for x in q.force)}] N on link {q.link} at "
                   f"[{', '.join(f'{x * 1e3:g}' for x in q.point)}] mm{moment}")
    return out


def report(result: Result, problem: Problem, file: str = "") -> str:
    """The human-readable report of a solve: linear in the joints (the weakest link is found
    once), and one line per row whatever the name holds (control characters escaped)."""
    r = problem.robot
    u = ", ".join(f"{x:g}" for x in problem.load_direction)
    weakest = result.weakest
    lines = [
        printable(problem.name) + (f"  ({printable(file)})" if file else ""),
        f"  robot: {r.links} links, L = {r.link_length * 1e3:g} mm, r_o = {r.contact_radius * 1e3:g} mm,"
        f" mu_f = {r.friction:g}, mu_m = {r.torsion_friction * 1e3:.3g} mm;"
        f" tensions {fmt_list(problem.tensions)} N; load along [{u}]" + tendon_clause(problem)
        + inner_clause(problem),
    ]
    lines += loads_lines(problem)
    if result.status == FAILED:
        failed = [l.link for l in result.links if l.status == FAILED]
        lines.append(f"payload       unknown: the solver failed at joint(s) {fmt_list(failed)}")
    elif not result.bounded:
        lines.append("payload       unbounded: no joint slips up to the load cap")
    else:
        lines.append(f"payload       {weakest.payload:.4f} N")
        lines.append(f"weakest link  {weakest.link} ({weakest.binding})")
    if result.locked == "both":
        single = "unbounded or unknown" if result.payload_single is None else f"{result.payload_single:.4f} N"
        lines.append(f"one snake     {single} (payload_single: the better of one snake carrying everything)")
    if result.contacts:
        lines += contacts_report(result)
    lines.append(f"solved by     {result.method}, {len(result.links)} joints in "
                 f"{result.time_s * 1e3:.1f} ms")
    lines.append("")
    lines.append(" link  payload[N]  binding        F_N[N]   F_f[N]  M_t[mN·m]  alpha[°]  beta[°]"
                 "  gamma[°]  status")
    both = result.locked == "both"
    if both:
        lines[-1] += "  share  use_o  use_i"
    for l in result.links:
        pay = "unbounded" if l.status == UNBOUNDED else num(l.payload, "10.4f")
        mark = " <" if l is weakest else ""
        lines.append(
            f" {l.link:4d}  {pay:>10}  {l.binding or '-':<12} {num(l.F_N, '8.3f')} "
            f"{num(l.F_f, '8.3f')} {num(None if l.M_t is None else l.M_t * 1e3, '10.3f')} "
            f"{num(l.alpha_deg, '9.2f')} {num(l.beta_deg, '8.2f')} {num(l.gamma_deg, '9.2f')}"
            f"  {l.status}{'' if l.solver_status is None else ' (' + l.solver_status + ')'}{mark}"
            + (f"  {num(l.extra.get('outer_share'), '5.3f')}  {num(l.extra.get('outer_utilisation'), '5.3f')}"
               f"  {num(l.extra.get('inner_utilisation'), '5.3f')}" if both else ""))
    return "\n".join(lines)


def contacts_report(result: Result) -> list[str]:
    """The report's lines on the contacts along the body (docs/model.md §3.2)."""
    unsupported = "unbounded or unknown" if result.payload_unsupported is None else f"{result.payload_unsupported:.4f} N"
    lines = [f"unsupported   {unsupported} (payload_unsupported: without the contacts; conservative)",
             "contacts      (the payload above is a possible equilibrium: optimistic)"]
    forces = result.contact_forces or [None] * len(result.contacts)
    for k, (c, f) in enumerate(zip(result.contacts, forces)):
        what = ("no certified force" if f is None else
                f"force {fmt_vector(f.force)} N, normal {f.normal_force:.4f} N,"
                f" cone {f.cone_utilisation:.3f}")
        lines.append(f"  {k + 1:2d}  link {c.link:3d}  mu_e {c.friction:g}  max {c.max_force:g} N  {what}")
    if result.support_note:
        lines.append(f"  note: {result.support_note}")
    req = result.required
    if req is not None:
        if req.total is None:
            lines.append(f"required support for {req.load:g} N: {req.status}: {req.message}")
        else:
            lines.append(f"required support for {req.load:g} N: {req.total:.4f} N in all (least total "
                         f"normal force){'; ' + req.message if req.message else ''}")
            for k, f in enumerate(req.forces):
                lines.append(f"  {k + 1:2d}  normal {f.normal_force:.4f} N, force {fmt_vector(f.force)} N,"
                             f" cone {f.cone_utilisation:.3f}")
    return lines
