"""The ``harp-nlp`` command.

    harp-nlp solve FILE [--method nlp|closed-form|bisection|sweep] [--tensions T ...]
                        [--sensitivities] [--json]
    harp-nlp bench [FILES ...] [--repeat N] [--sweep-repeat N] [--batch B] [--memory B] [--json]
    harp-nlp optimize FILE (--tension-max T | --budget B | --require-payload P) [...] [--json]
    harp-nlp tension-sweep FILE [FILE ...] [--levels 5 10 ...] [--offsets 0 5 5] [--csv F] [--json] [--plot F]
    harp-nlp envelope FILE [--plane x-z | --sphere N] [--compare-tensions T ...] [--json] [--plot F]
    harp-nlp plot FILE --out FIG.png
    harp-nlp plan FILE --target X,Y,Z [--tip-axis D] [--obstacle X,Y,Z,R ...] [--require-payload F] [--out PLAN.yaml]
    harp-nlp deploy FILE [--require-payload F] [--json | --csv] [--plot F]
    harp-nlp validate DATA.csv [--method M] [--json] [--plot PNG]
    harp-nlp calibrate DATA.csv [--ring-radius] [--json]

Exit status: 0 done, 1 a solver failed (or could not answer: a fit the data do not determine,
matplotlib missing for a plot), 2 bad input (files and options).
"""
from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from ..errors import HarpError, ProblemError, SolverError
from . import bench, measure, planning, solve, studies
from .common import EXIT_FAILED, EXIT_INPUT, EXIT_OK

#: The command families, in the order ``--help`` lists them.
FAMILIES = (solve, bench, studies, planning, measure)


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
    for family in FAMILIES:
        family.register(sub)
    return p


if __name__ == "__main__":
    sys.exit(main())
