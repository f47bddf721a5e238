"""The ``harp-nlp`` command.

    harp-nlp solve FILE [--method nlp|closed-form|bisection|sweep] [--tensions T,T,T]
                        [--sensitivities] [--json]
    harp-nlp bench [FILES ...] [--repeat N] [--sweep-repeat N] [--batch B] [--memory B] [--json]
    harp-nlp optimize FILE (--tension-max T | --budget B | --require-payload F) [...] [--json]
    harp-nlp tension-sweep FILE [FILE ...] [--levels 5,10,...] [--offsets 0,5,5] [--csv F] [--json] [--plot F]
    harp-nlp envelope FILE [--plane x-z | --sphere N] [--compare-tensions T,T,T] [--json] [--plot F]
    harp-nlp plot FILE --plot FIG.png
    harp-nlp plan FILE --target X,Y,Z [--tip-axis D] [--obstacle X,Y,Z,R ...] [--require-payload F] [--out PLAN.yaml]
    harp-nlp deploy FILE [--require-payload F] [--json] [--csv F|-] [--plot F]
    harp-nlp gait FILE [--method closed-form|nlp] [--require-payload F] [--json] [--csv F|-] [--plot F]
    harp-nlp validate DATA.csv [--method M] [--json] [--plot PNG]
    harp-nlp calibrate DATA.csv [--ring-radius] [--fit-tendon-friction] [--json]
    harp-nlp uncertainty FILE [--samples N] [--require-payload F] [...] [--json] [--plot F]
    harp-nlp study STUDY.yaml --out RESULTS [--plot F [--map X,Y]] [--json]
    harp-nlp view FILE [--port 8080] [--host 127.0.0.1] [--open] [--obstacle X,Y,Z,R ...]   (the view extra)
    harp-nlp ros2 FILE [--name N] [--frame-id F] [--require-payload F] [--method M] [--ros-args ...]   (the ros extra)
    harp-nlp schema [COMMAND]

One flag means one thing: --json JSON on stdout, --csv FILE a table, --plot FILE a figure,
--out FILE the command's data product, --require-payload F the load to hold. Vector options
take a,b,c (or a b c). Renamed flags still work and warn once (docs/reference/deprecated.md).
Option errors read "harp-nlp CMD: error: --OPTION: ..." (argparse's own too: an unknown option,
an invalid choice, a missing value), file errors "harp-nlp: error: FILE: KEY: ...".

Exit status: 0 done, 1 a solver failed (or could not answer: a fit the data do not determine,
matplotlib missing for a plot), 2 bad input (files and options).
"""
from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Sequence

from .. import __version__
from ..errors import HarpError, ProblemError, SolverError, printable
from . import bench, gait, measure, planning, ros2, schema, solve, studies, study, uncertainty, view
from .common import (EXIT_FAILED, EXIT_INPUT, EXIT_OK, bare_values, flush_deprecations, is_option_error,
                     refuse_overwriting_inputs, start_clock)

#: The command families, in the order ``--help`` lists them.
FAMILIES = (solve, bench, studies, planning, gait, measure, uncertainty, study, view, ros2, schema)


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; return its exit status (0 done, 1 a solver failed, 2 bad input). An old
    option's warning is printed when the command has finished, not where it was refused."""
    flush_deprecations(show=False)
    code = EXIT_FAILED                       # until _run returns (--help, --version: SystemExit(0))
    try:
        code = _run(argv)
        return code
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else EXIT_FAILED
        raise
    finally:
        flush_deprecations(show=code != EXIT_INPUT)


def _run(argv: Sequence[str] | None) -> int:
    parser = _parser()
    command, source = "harp-nlp", None
    try:
        args, extra = parser.parse_known_args(_values_not_options(sys.argv[1:] if argv is None else list(argv)))
        command = f"harp-nlp {args.command}"
        if extra:                            # argparse's own says "harp-nlp: error: unrecognized ..."
            raise _UsageError(f"{extra[0]}: unrecognized argument"
                              + (f" (and {' '.join(extra[1:])})" if extra[1:] else ""), command)
        refuse_overwriting_inputs(args)
        source = getattr(args, "file", None) or getattr(args, "study", None)    # errors found late (a shape)
        start_clock()
        return args.run(args)
    except _UsageError as e:
        print(printable(f"{e.prog}: error: {e}"), file=sys.stderr)
        return EXIT_INPUT
    except BrokenPipeError:                  # e.g. `harp-nlp solve FILE | head`: not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except ProblemError as e:
        if is_option_error(e):               # the option is to blame: harp-nlp CMD: error: --OPT: ...
            where = f" ({e.file})" if e.file else ""
            print(printable(f"{command}: error: {e.key}: {e.message}{where}"), file=sys.stderr)
        else:                                # a file is: harp-nlp: error: FILE: KEY: ...
            if not e.file and isinstance(source, str):       # capstan exponent, say
                e = e.with_file(source)
            print(f"harp-nlp: error: {e}", file=sys.stderr)
        return EXIT_INPUT
    except SolverError as e:
        print(printable(f"harp-nlp: solver error: {e}"), file=sys.stderr)
        return EXIT_FAILED
    except HarpError as e:                   # e.g. matplotlib missing for a plot
        print(printable(f"harp-nlp: error: {e}"), file=sys.stderr)
        return EXIT_FAILED
    except OSError as e:                     # writing an output failed (disk full, permissions)
        print(printable(f"harp-nlp: error: {e.filename or ''}: {e.strerror or e}"), file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("harp-nlp: interrupted", file=sys.stderr)
        return 130


class _UsageError(Exception):
    def __init__(self, message: str, prog: str):
        super().__init__(message)
        self.prog = prog


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors in the format of every option error,
    ``harp-nlp CMD: error: --OPTION: message`` (``--help`` still prints the full usage)."""

    def error(self, message: str):  # noqa: D102 - argparse's hook
        raise _UsageError(usage_message(message), self.prog)

    def parse_known_args(self, args=None, namespace=None):  # noqa: D102 - argparse's hook
        return super().parse_known_args(bare_values(self, list(args or [])), namespace)


_ARGUMENT = re.compile(r"^argument ([^:]+): ")
_REQUIRED = re.compile(r"^the following arguments are required: (.+)$")


def usage_message(message: str) -> str:
    """argparse's message in the option-error format: ``--OPTION: what``.

    Examples
    --------
    >>> usage_message("argument --method: invalid choice: 'magic' (choose from nlp, sweep)")
    "--method: invalid choice: 'magic' (choose from nlp, sweep)"
    >>> usage_message("the following arguments are required: file")
    'file: required'
    >>> usage_message("argument --sphere: not allowed with argument --plane")
    '--sphere: not allowed with --plane'
    """
    required = _REQUIRED.match(message)
    if required:
        return f"{required[1]}: required"
    m = _ARGUMENT.match(message)
    if m:                                    # "--x/-y" for an option with two names: the first
        name = m[1].split("/")[0]
        return f"{name}: " + message[m.end():].replace("argument ", "")
    return message


#: A value such as ``-1,0,0`` (a vector starting with a minus): argparse would take it for an option.
_NEGATIVE_LIST = re.compile(r"^-[0-9.][0-9.eE+-]*(,[-+]?[0-9.][0-9.eE+-]*)+$")


def _values_not_options(argv: list[str]) -> list[str]:
    """``--direction -1,0,0`` becomes ``--direction=-1,0,0``: no option starts with a digit,
    so a comma list after an option is always that option's value."""
    out: list[str] = []
    for arg in argv:
        if out and _NEGATIVE_LIST.match(arg) and out[-1].startswith("--") and "=" not in out[-1]:
            out[-1] = f"{out[-1]}={arg}"
        else:
            out.append(arg)
    return out


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="harp-nlp", description=(
        "Payload capacity of a tendon-stiffened HARP snake (Cai, Orekhov, Choset) before a "
        "joint slips."))
    p.add_argument("--version", action="version", version=f"harp-nlp {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for family in FAMILIES:
        family.register(sub)
    return p


if __name__ == "__main__":
    sys.exit(main())
