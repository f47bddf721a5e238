"""What every command shares: exit statuses, argument types, progress, number formatting."""
from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..errors import ProblemError
from ..model.problem import Problem

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2


def count(minimum: int):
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


def output(text: str) -> str:
    """An argparse type: a file to write, in a directory that exists."""
    parent = Path(text).parent
    if not parent.is_dir():
        raise argparse.ArgumentTypeError(f"cannot write {text!r}: no directory {str(parent)!r}")
    return text


def with_tensions(problem: Problem, values, file: str, option: str) -> Problem:
    """``problem`` with tensions from a command-line option; bad values name file and option."""
    try:
        return problem.with_tensions(values[0] if len(values) == 1 else list(values))
    except ProblemError as e:
        raise ProblemError(f"{e.key}: {e.message}" if e.key else e.message, key=option, file=file) from None


def vector(text: str) -> list[float]:
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        v = []
    if len(v) != 3 or not any(v) or not all(np.isfinite(v)):
        raise argparse.ArgumentTypeError(f"expected three numbers X,Y,Z, not all zero: {text!r}")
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
