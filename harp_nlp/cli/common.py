"""What every command shares: exit statuses, argument types, progress, number formatting."""
from __future__ import annotations

import argparse
import dataclasses
import os
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..errors import ProblemError, printable
from ..model._checks import MAX_MAGNITUDE
from ..model.problem import Problem

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2


#: The figure formats every ``--plot``/``--out`` figure option accepts (matplotlib, headless).
FIGURES = (".png", ".pdf", ".svg")


def count(minimum: int, maximum: int | None = None):
    """An argparse type: a whole number in [minimum, maximum] (the maximum is a documented
    limit, checked before anything of that size is allocated)."""
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            n = None
        if n is None or n < minimum or (maximum is not None and n > maximum):
            top = f" and <= {maximum}" if maximum is not None else ""
            raise argparse.ArgumentTypeError(f"expected a whole number >= {minimum}{top}, got {text!r}")
        return n
    return parse


def output(*suffixes: str):
    """An argparse type: a file to write, checked before any work is done: not a directory, in
    a directory that exists and is writable, with one of ``suffixes`` (case-insensitive)."""
    def parse(text: str) -> str:
        path = Path(text)
        shown = printable(repr(text))
        if not text or path.is_dir():
            raise argparse.ArgumentTypeError(f"cannot write {shown}: it is a directory, give a file name")
        if path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(f"cannot write {shown}: expected a file ending in "
                                             f"{' or '.join(suffixes)}")
        parent = path.parent
        if not parent.is_dir():
            raise argparse.ArgumentTypeError(f"cannot write {shown}: no directory {printable(repr(str(parent)))}")
        if not os.access(parent, os.W_OK):
            raise argparse.ArgumentTypeError(f"cannot write {shown}: the directory is not writable")
        return text
    return parse


figure = output(*FIGURES)


def add_tendon_state(parser: argparse.ArgumentParser) -> None:
    """``--tendon-state``: override the problem file's ``tendon_state`` (docs/model.md §8)."""
    from ..model.tendons import TENDON_STATES
    parser.add_argument("--tendon-state", choices=TENDON_STATES, default=None,
                        help="tendon friction state: pulled (last tightened, the file's default), "
                        "released, or worst (the smallest payload while the tendons stick); "
                        "matters where robot.tendon_friction > 0")


def with_tendon_state(problem: Problem, args: argparse.Namespace) -> Problem:
    """``problem`` with the ``--tendon-state`` of ``args``, where given."""
    state = getattr(args, "tendon_state", None)
    return problem if state is None else dataclasses.replace(problem, tendon_state=state)


def with_tensions(problem: Problem, values, file: str, option: str) -> Problem:
    """``problem`` with tensions from a command-line option; bad values name file and option."""
    try:
        return problem.with_tensions(values[0] if len(values) == 1 else list(values))
    except ProblemError as e:
        raise ProblemError(f"{e.key}: {e.message}" if e.key else e.message, key=option, file=file) from None


def numbers(length: int, what: str):
    """An argparse type: ``length`` comma-separated finite numbers (``what`` names them)."""
    def parse(text: str) -> list[float]:
        try:
            v = [float(x) for x in text.split(",")]
        except ValueError:
            v = []
        if len(v) != length or not all(np.isfinite(v)) or max(map(abs, v)) > MAX_MAGNITUDE:
            raise argparse.ArgumentTypeError(f"expected {length} finite numbers {what}, got "
                                             f"{printable(repr(text))}")
        return v
    return parse


_three = numbers(3, "X,Y,Z")


def vector(text: str) -> list[float]:
    """An argparse type: a direction X,Y,Z, not the zero vector."""
    v = _three(text)
    if not any(v):
        raise argparse.ArgumentTypeError(f"expected a direction X,Y,Z, not the zero vector: {text!r}")
    return v


def progress(enabled: bool, label: str):
    """A one-line progress bar on stderr (only on a terminal)."""
    if not enabled:
        return lambda fraction: None

    def show(fraction: float) -> None:
        n = int(30 * fraction)
        end = "\n" if fraction >= 1 else ""
        print(f"\r{label} [{'#' * n}{'.' * (30 - n)}] {fraction:4.0%}", end=end, file=sys.stderr,
              flush=True)
    return show


def fmt_payload(p: float | None) -> str:
    return "unbounded" if p is None else f"{p:.4f} N"


def num(x: float | None, fmt: str) -> str:
    width = int(fmt.split(".")[0]) if fmt[0].isdigit() else 0
    return f"{'-':>{width}}" if x is None else format(x, fmt)


def fmt_list(xs: Sequence[float]) -> str:
    return "[" + ", ".join(f"{x:g}" for x in xs) + "]"
