"""``harp-nlp gait``: the payload of every step of the follow-the-leader gait of the whole HARP
(the inner and the outer snake taking turns, docs/model.md §9.4)."""
from __future__ import annotations

import argparse
import sys

from ..errors import ProblemError, printable
from ..model.problem import load_problem
from .common import (CSV_UNBOUNDED, EXIT_FAILED, EXIT_OK, OptionError, add_tendon_state, checked_output, csv_payload,
                     csv_writer, fmt_payload, nothing_written, one_stdout, output, parse_number, plural, print_json,
                     tendon_clause, tendon_keys, with_tendon_state)

_CSV_FILE = output(".csv", "-")
COLUMNS = ("outer_links", "inner_links", "step", "action", "locked", "payload", "margin", "weakest_link",
           "binding", "status", "payload_single")


def register(sub: argparse._SubParsersAction) -> None:
    g = sub.add_parser("gait", help="payload of every step of the follow-the-leader gait (inner and outer snake)",
                       description="The six steps of the medsnake cycle (tighten outer, loosen inner, "
                       "advance inner, tighten inner, loosen outer, advance outer) at every depth of the "
                       "file's shape, each with its payload, and the weakest step. Needs robot.inner; "
                       "the file's locked is ignored and there is no --locked (every state is taken in turn).")
    g.add_argument("file")
    g.add_argument("--method", choices=("closed-form", "nlp"), default="closed-form",
                   help="closed-form (default; in both locked, the search over the share) or nlp "
                   "(in both locked, the program with the share as a variable)")
    g.add_argument("--require-payload", metavar="F", default="0",
                   help="N, the load each step must hold (default 0: the robot holding itself)")
    g.add_argument("--json", action="store_true")
    g.add_argument("--csv", metavar="FILE", help="write the table as CSV to FILE ('-': stdout)")
    g.add_argument("--plot", metavar="FIG.png", help="payload against depth, one line per step")
    add_tendon_state(g)
    g.set_defaults(run=_gait)


def _gait(args: argparse.Namespace) -> int:
    from ..planning.gait import walk_gait

    f = args.file
    require = parse_number(args.require_payload, "--require-payload")
    if require < 0:
        raise OptionError("must be >= 0", "--require-payload")
    plot = checked_output(args.plot, "--plot")
    csv_out = one_stdout(checked_output(args.csv, "--csv", _CSV_FILE), args.json)
    problem = with_tendon_state(load_problem(f), args)
    try:
        gait = walk_gait(problem, require_payload=require, method=args.method)
    except ProblemError as e:
        raise e.with_file(f) from None
    if plot and gait.holds:                   # a failing command writes no file (stdout still reports)
        from ..planning import plots
        plots.gait_payloads(gait, plot)
    rows = gait.to_dict()["steps"]
    if csv_out == "-" or (csv_out and gait.holds):
        with csv_writer(csv_out) as w:
            w.writerow(COLUMNS)
            for r in rows:                    # the one CSV convention (inf, weakest link 0; failed: empty)
                pay, link, binding = csv_payload(r)
                cells = dict(r, payload=pay, weakest_link=link, binding=binding,
                             margin=pay if pay in ("", CSV_UNBOUNDED) else r["margin"])
                w.writerow(["" if cells[c] is None else cells[c] for c in COLUMNS])
    if args.json:
        print_json("gait", {**gait.to_dict(), **tendon_keys(problem)}, name=gait.name, file=f)
    elif csv_out != "-":
        print(report(gait, f, tendon_clause(problem)))
    if not gait.holds:
        bad = [s for s in gait.steps if s.status == "failed" or (s.bounded and s.payload < require)]
        first = bad[0]
        print(f"harp-nlp: error: {plural(len(bad), 'step')} of the gait do not "
              f"{'hold ' + format(require, 'g') + ' N' if require else 'hold the robot'}: the first is step "
              f"{first.step} ({first.action}) at {first.outer_links}/{first.inner_links} links" + nothing_written(csv_out, plot),
              file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def report(gait, file: str, tendons: str = "") -> str:
    """The human-readable report: the weakest step, then the weakest of each step over the depths
    (``tendons``: :func:`.common.tendon_clause`)."""
    lines = [f"{printable(gait.name)}  ({printable(file)}): follow-the-leader gait, "
             f"{plural(len(gait.steps), 'step')} (six a depth, medsnake's order), {gait.method}{tendons}"]
    if gait.weakest is None:
        lines.append("  weakest       none (every step unbounded, or a solve failed)")
    else:
        w = gait.steps[gait.weakest]
        lines.append(f"  weakest       step {w.step} ({w.action}, {w.locked} locked) at {w.outer_links} outer / "
                     f"{w.inner_links} inner links: {fmt_payload(w.payload)}, link {w.weakest_link} ({w.binding})")
    if gait.require_payload:
        lines.append(f"  requirement   {gait.require_payload:g} N: {'held by every step' if gait.holds else 'NOT held'}")
    lines.append(f"  time          {gait.time_s:.3f} s")
    lines.append("")
    lines.append(" step  action          locked  least payload[N]  at outer/inner links  full depth[N]")
    for number in range(1, 7):
        rows = [s for s in gait.steps if s.step == number]
        bounded = [s for s in rows if s.bounded]
        least = min(bounded, key=lambda s: s.payload) if bounded else None
        full = [s for s in rows if s.inner_links == s.outer_links == max(r.inner_links for r in gait.steps)]
        lines.append(f" {number:4d}  {rows[0].action:<14}  {rows[0].locked:<6}  "
                     f"{'unbounded' if least is None else format(least.payload, '16.4f'):>16}  "
                     f"{'-' if least is None else f'{least.outer_links}/{least.inner_links}':>20}  "
                     f"{fmt_payload(full[0].payload).replace(' N', '') if full else '-':>13}")
    return "\n".join(lines)
