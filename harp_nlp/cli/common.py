"""What every command shares: exit statuses, argument types, progress, number formatting."""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import os
import re
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..deprecations import HEADER_KEYS, JSON_ALIASES
from ..errors import ProblemError, printable
from ..model._checks import MAX_MAGNITUDE, text_number
from ..model.problem import Problem

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2


#: The figure formats every ``--plot``/``--out`` figure option accepts (matplotlib, headless).
FIGURES = (".png", ".pdf", ".svg")


def count(minimum: int, maximum: int | None = None):
    """An argparse type: a whole number in [minimum, maximum] (the maximum is a documented
    limit, checked before anything of that size is allocated)."""
    def parse(text: str) -> int:
        try:
            n = text_number(text, integer=True)
        except ValueError:
            n = None
        if n is None or n < minimum or (maximum is not None and n > maximum):
            top = f" and <= {maximum}" if maximum is not None else ""
            raise argparse.ArgumentTypeError(f"expected a whole number >= {minimum}{top}, got {text!r}")
        return n
    return parse


def output(*suffixes: str):
    """An argparse type: a file to write, checked before any work is done: not a directory, in
    a directory that exists and is writable, with one of ``suffixes`` (case-insensitive), and
    openable for writing (a file that did not exist is removed again). ``-`` (stdout) is
    accepted where ``"-"`` is among ``suffixes``."""
    def parse(text: str) -> str:
        if text == "-" and "-" in suffixes:
            return text
        path = Path(text)
        shown = printable(repr(text))
        if not text or path.is_dir():
            raise argparse.ArgumentTypeError(f"cannot write {shown}: it is a directory, give a file name")
        if path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(f"cannot write {shown}: expected a file ending in "
                                             f"{' or '.join(x for x in suffixes if x != '-')}")
        parent = path.parent
        if not parent.is_dir():
            raise argparse.ArgumentTypeError(f"cannot write {shown}: no directory {printable(repr(str(parent)))}")
        if not os.access(parent, os.W_OK):
            raise argparse.ArgumentTypeError(f"cannot write {shown}: the directory is not writable")
        existed = path.exists()
        try:                        # the only sure test (root passes os.access, /proc refuses files)
            os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND))
        except OSError as e:
            raise argparse.ArgumentTypeError(f"cannot write {shown}: {e.strerror or e}") from None
        if not existed:
            path.unlink(missing_ok=True)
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


def tendon_clause(problem: Problem) -> str:
    """"; tendons pulled, mu_t = 0.1" in a report's header: where a problem has tendon friction or
    a tendon state other than the default (so frictionless reports read as they always did).
    Every report on a problem has it (docs/guide/tendon-friction.md; :func:`.tendons.header`)."""
    from ..model.tendons import header
    return header(problem.tendon_state, float(problem.robot.tendon_friction))


def tendon_keys(problem: Problem) -> dict:
    """``tendon_state`` and ``tendon_friction`` (mu_t) of ``problem``: every ``--json`` object on
    a problem carries them (docs/guide/tendon-friction.md)."""
    return {"tendon_state": problem.tendon_state, "tendon_friction": float(problem.robot.tendon_friction)}


def with_tendon_state(problem: Problem, args: argparse.Namespace) -> Problem:
    """``problem`` with the ``--tendon-state`` of ``args``, where given."""
    state = getattr(args, "tendon_state", None)
    return problem if state is None else dataclasses.replace(problem, tendon_state=state)


def add_locked(parser: argparse.ArgumentParser, more: str = "") -> None:
    """``--locked``: override the problem file's ``locked`` (docs/model.md §9.2); ``more`` ends
    the help with what the command does in each state."""
    from ..model.inner import LOCKED_STATES
    parser.add_argument("--locked", choices=LOCKED_STATES, default=None,
                        help="which snake is locked: outer (the file's default), inner, or both "
                        "(inner and both need the file's robot.inner block)" + more)


def with_locked(problem: Problem, args: argparse.Namespace, file: str) -> Problem:
    """``problem`` with the ``--locked`` of ``args``, where given; a refusal names the option."""
    locked = getattr(args, "locked", None)
    if locked is None:
        return problem
    try:
        return dataclasses.replace(problem, locked=locked)
    except ProblemError as e:
        raise ProblemError(e.message, key="--locked", file=file) from None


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
            v = [text_number(x) for x in text.split(",")]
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


def plural(n: int, word: str, many: str | None = None) -> str:
    """A count with its noun, singular for one.

    Examples
    --------
    >>> plural(1, "chunk"), plural(3, "depth")
    ('1 chunk', '3 depths')
    """
    return f"{n} {word if n == 1 else (many or word + 's')}"


# -- outputs never overwrite inputs ----------------------------------------------------------
#: The options that name a command's input files and those that name its outputs (``dest``s).
INPUT_OPTIONS = {"file": "FILE", "files": "FILE", "study": "STUDY", "data": "DATA", "friction_from": "--friction-from"}
OUTPUT_OPTIONS = {"plot": "--plot", "out": "--out", "csv": "--csv"}


def _same_file(a: str, b: str) -> bool:
    """``a`` and ``b`` name one file: the same path once resolved (symbolic links, ``./``), or
    the same inode (a hard link)."""
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:                             # one does not exist yet: not the same file
        return False


def refuse_overwriting_inputs(args: argparse.Namespace) -> None:
    """Refuse an output option (``--plot``, ``--out``, ``--csv``) that names one of the
    command's input files: ``plot same.png --plot same.png`` would overwrite its input (exit 2,
    before any work).

    Raises
    ------
    OptionError
        Naming the output option and the input it would overwrite.
    """
    inputs = []
    for dest in INPUT_OPTIONS:
        value = getattr(args, dest, None)
        inputs += [v for v in ([value] if isinstance(value, str) else value or []) if isinstance(v, str)]
    for dest, option in OUTPUT_OPTIONS.items():
        out = getattr(args, dest, None)
        if not isinstance(out, str) or out in ("", "-"):
            continue
        for given in inputs:
            if _same_file(out, given):
                raise OptionError(f"{printable(repr(out))} is the input file {printable(repr(given))}: writing "
                                  "it would overwrite the input; give another file name", option)


@contextlib.contextmanager
def csv_writer(path: str, file_lines: str = "\n"):
    """A ``csv.writer`` on the file ``path``, or on stdout for ``-`` (lines end in ``"\n"``
    there; in a file, in ``file_lines``)."""
    import csv
    with (contextlib.nullcontext(sys.stdout) if path == "-" else open(path, "w", newline="")) as stream:
        yield csv.writer(stream, lineterminator="\n" if path == "-" else file_lines)


#: An unbounded payload in every CSV (``study``, ``tension-sweep``, ``deploy``, ``gait``): ``inf``, with
#: weakest link 0 and an empty binding, as ``solve_batch`` gives it; a payload the solver could
#: not find (``failed``) is an empty cell (docs/guide/json.md, "CSV files").
CSV_UNBOUNDED = "inf"


def csv_payload(row: dict) -> list:
    """The ``payload, weakest_link, binding`` cells of a CSV row from a row of ``--json``
    (``payload`` None where unbounded, ``status``): :data:`CSV_UNBOUNDED` with weakest link 0
    where unbounded, three empty cells where the solver failed.

    Examples
    --------
    >>> csv_payload({"payload": None, "weakest_link": None, "binding": None, "status": "unbounded"})
    ['inf', 0, '']
    >>> csv_payload({"payload": None, "weakest_link": None, "binding": None, "status": "failed"})
    ['', '', '']
    """
    if row.get("status") == "failed":
        return ["", "", ""]
    if row["payload"] is None:
        return [CSV_UNBOUNDED, 0, ""]
    return [row["payload"], row["weakest_link"] if row["weakest_link"] is not None else "", row["binding"] or ""]


def nothing_written(*outputs: str | None) -> str:
    """The end of a failing command's error line: ``"; nothing written to a.csv, b.png"`` for the
    files it was asked for (a command that fails, exit 1, writes no file; ``-``, stdout, is not a
    file), else ``""``."""
    files = [o for o in outputs if isinstance(o, str) and o not in ("", "-")]
    return f"; nothing written to {', '.join(printable(f) for f in files)}" if files else ""


# -- option errors: ``harp-nlp CMD: error: --OPTION: ...``, exit 2 ---------------------------
class OptionError(ProblemError):
    """A bad command-line option. :func:`.main.main` prints it as
    ``harp-nlp CMD: error: --OPTION: message`` (exit 2): the option is to blame, not a file.
    Every :class:`~harp_nlp.errors.ProblemError` whose key is an option (``--...``) is shown so."""

    def __init__(self, message: str, option: str):
        super().__init__(message, key=option)


def fmt_vector(v) -> str:
    """[x, y, z] to 4 digits, components below 1e-12 of the vector's size shown as 0."""
    size = max(abs(x) for x in v)
    return "[" + ", ".join(f"{x if abs(x) > 1e-12 * size else 0.0:.4g}" for x in v) + "]"


@contextlib.contextmanager
def file_errors(file: str):
    """Name ``file`` in a :class:`ProblemError` of the API that does not name one (a refusal of
    the problem's own keys, such as ``contacts``)."""
    try:
        yield
    except ProblemError as e:
        raise (e if e.file else e.with_file(file)) from None


def one_stdout(csv_out: str | None, json_out: bool) -> str | None:
    """``csv_out`` (a ``--csv`` value, ``-``: stdout), refused with ``--json``: both would print
    to stdout."""
    if csv_out == "-" and json_out:
        raise OptionError("both print to stdout: give --csv a FILE, or drop --json", "--csv")
    return csv_out


_API_NAMES = re.compile(r"\b(tension_min|tension_max|budget|require_payload|minimize|directions?|tip_axis|"
                        r"tolerance|max_bend_deg)\b")


def option_names(message: str) -> str:
    """A message of the Python API with its argument names as the command line's options.

    Examples
    --------
    >>> option_names("maximising the payload needs tension_max (or give require_payload)")
    'maximising the payload needs --tension-max (or give --require-payload)'
    """
    return _API_NAMES.sub(lambda m: {"directions": "--direction", "max_bend_deg": "--max-bend"}.get(
        m[1], "--" + m[1].replace("_", "-")), message)


def is_option_error(e: ProblemError) -> bool:
    """An :class:`OptionError`, or a ProblemError whose key is an option (``--...``)."""
    return isinstance(e, OptionError) or (bool(e.key) and e.key.startswith("-"))


def parse_numbers(text: str, option: str, length: int, what: str) -> list[float]:
    """Comma-separated finite numbers from an option's text.

    Parameters
    ----------
    text, option : the option's value and its name (``--target``).
    length : how many numbers; ``what`` names them in the message.

    Raises
    ------
    OptionError
        Not ``length`` finite numbers within the magnitude limit.

    Examples
    --------
    >>> parse_numbers("0.1,0,-0.05", "--target", 3, "X,Y,Z")
    [0.1, 0.0, -0.05]
    """
    try:
        v = [text_number(x) for x in text.split(",")]
    except ValueError:
        v = []
    if len(v) != length or not all(np.isfinite(v)) or max(map(abs, v)) > MAX_MAGNITUDE:
        raise OptionError(f"expected {what}, got {printable(repr(text))}", option)
    return v


def parse_number(text: str | float | None, option: str, positive: bool = False) -> float | None:
    """A finite number >= 0 (> 0 with ``positive``) from an option's text; None stays None.

    Raises
    ------
    OptionError
        ``nan``, ``inf``, a negative (or zero, with ``positive``) or a magnitude beyond 1e12.
    """
    if text is None:
        return None
    try:
        x = text_number(text) if isinstance(text, str) else float(text)
    except ValueError:
        x = float("nan")
    if not np.isfinite(x) or x < 0 or (positive and x == 0) or x > MAX_MAGNITUDE:
        top = f" and <= {MAX_MAGNITUDE:g}" if np.isfinite(x) and x > MAX_MAGNITUDE else ""
        raise OptionError(f"expected a finite number {'>' if positive else '>='} 0{top}, "
                          f"got {printable(repr(str(text)))}", option)
    return x


def real(text: str) -> float:
    """An argparse type: a number as text (``nan``, ``inf`` and signs pass, for the command's
    own check), but not ``1_0`` (:func:`~harp_nlp.model._checks.text_number`)."""
    try:
        return text_number(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {printable(repr(text))}") from None


def nonnegative(text: str) -> float:
    """An argparse type: a finite number >= 0 (``nan``, ``inf`` and negatives refused)."""
    try:
        return parse_number(text, "")
    except OptionError as e:
        raise argparse.ArgumentTypeError(e.message) from None


def checked_output(text: str | None, option: str, kind=None) -> str | None:
    """An output path checked by :func:`output`'s rules before any work (``kind``: an
    :func:`output` type, default a figure); a bad one is an :class:`OptionError`."""
    if text is None:
        return None
    try:
        return (kind or figure)(text)
    except argparse.ArgumentTypeError as e:
        raise OptionError(str(e), option) from None


# -- vector options: ``--tensions 30,35,35`` (or ``30 35 35``) -------------------------------
class _Vector(argparse.Action):
    """``nargs="+"`` whose tokens may each hold comma-separated values: ``30,35,35``,
    ``30 35 35`` and ``30,35 35`` all give ``[30, 35, 35]``. ``item`` converts one value (an
    argparse type: ``float`` by default, checked finite and within the magnitude limit)."""

    def __init__(self, option_strings, dest, item=None, **kw):
        kw.setdefault("nargs", "+")
        super().__init__(option_strings, dest, **kw)
        self.item = item

    def convert(self, values) -> list:
        tokens = [t for v in ([values] if isinstance(values, str) else values) for t in v.split(",")]
        out = []
        for t in tokens:
            if self.item is None:
                try:
                    x = text_number(t)
                except ValueError:
                    x = float("nan")
                if not np.isfinite(x) or abs(x) > MAX_MAGNITUDE:
                    raise argparse.ArgumentError(self, f"expected finite numbers (a,b,c or a b c), "
                                                       f"got {printable(repr(t))}")
                out.append(x)
            else:
                try:
                    out.append(self.item(t))
                except (argparse.ArgumentTypeError, ValueError) as e:     # the message shows the value
                    raise argparse.ArgumentError(self, str(e)) from None
        return out

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, self.convert(values))


def add_vector(parser: argparse.ArgumentParser, *flags: str, item=None, **kw) -> argparse.Action:
    """Add a vector option: ``--levels 5,10,20`` or ``--levels 5 10 20``.

    Parameters
    ----------
    parser, flags : where and under which names (``add_argument``'s).
    item : an argparse type for one value (default: a finite float).
    **kw : the rest of ``add_argument``'s arguments (``default``, ``metavar``, ``help``).

    Returns
    -------
    argparse.Action
        The option (for :func:`add_alias`).
    """
    return parser.add_argument(*flags, action=_Vector, item=item, **kw)


def choice(options: Sequence[str]):
    """An argparse type: one of ``options`` (for the items of a vector option)."""
    def parse(text: str) -> str:
        if text not in options:
            raise argparse.ArgumentTypeError(f"invalid choice {printable(repr(text))} "
                                             f"(choose from {', '.join(options)})")
        return text
    return parse


# -- deprecated aliases: the old name works for this release and warns once on stderr -------
_WARNED: set[str] = set()
_PENDING: dict[str, str] = {}


def warn_deprecated(old: str, new: str) -> None:
    """Warn once per process on stderr that ``old`` is replaced by ``new``: one line,
    ``harp-nlp: warning: OLD is deprecated, use NEW instead (docs/reference/deprecated.md)``,
    printed when the command has finished (:func:`flush_deprecations`), so that a command
    refused for bad input still says so in one line."""
    if old not in _WARNED:
        _PENDING[old] = printable(f"harp-nlp: warning: {old} is deprecated, use {new} instead "
                                  "(docs/reference/deprecated.md)")


def flush_deprecations(show: bool) -> None:
    """Print the warnings of :func:`warn_deprecated` since the last flush (``show``), or drop
    them (a command refused for bad input: its one line is the error)."""
    for old, line in _PENDING.items():
        if show and old not in _WARNED:
            _WARNED.add(old)
            print(line, file=sys.stderr)
    _PENDING.clear()


class _Deprecated(argparse.Action):
    """An old option name: stores into the new option's ``dest`` (converted as the new option
    converts) and warns once."""

    def __init__(self, option_strings, dest, replacement: str, command: str,
                 target: argparse.Action | None = None, const_message: str | None = None, **kw):
        super().__init__(option_strings, dest, **kw)
        self.replacement, self.command, self.target = replacement, command, target

    def __call__(self, parser, namespace, values, option_string=None):
        warn_deprecated(f"'{self.command} {option_string}'", f"'{self.command} {self.replacement}'")
        if isinstance(self.target, _Vector):
            values = self.target.convert(values)
        elif self.nargs == 0:
            values = self.const
        setattr(namespace, self.dest, values)


def add_bare_alias(parser: argparse.ArgumentParser, flag: str, value: str, old: str, new: str) -> None:
    """Keep the old bare ``flag`` (no value) working as ``flag value``, warning once that ``old`` is
    ``new``; the option itself takes one value, as everywhere else (``--csv FILE``)."""
    vars(parser).setdefault("bare_values", {})[flag] = (value, old, new)


def bare_values(parser: argparse.ArgumentParser, args: list[str]) -> list[str]:
    """``args`` with the value of each bare flag of :func:`add_bare_alias` put in (a flag at the
    end, or followed by another option, has none)."""
    bare = vars(parser).get("bare_values")
    if not bare:
        return args
    out = []
    for i, a in enumerate(args):
        out.append(a)
        nxt = args[i + 1] if i + 1 < len(args) else None
        if a in bare and (nxt is None or (nxt.startswith("-") and nxt != "-")):
            value, old, new = bare[a]
            warn_deprecated(old, new)
            out.append(value)
    return out


def add_alias(parser: argparse.ArgumentParser, old: str, new: argparse.Action) -> argparse.Action:
    """Keep ``old`` as a deprecated alias of an option.

    Parameters
    ----------
    parser : the command's parser.
    old : the old flag (``--load``).
    new : the option that replaces it, as ``add_argument`` (or :func:`add_vector`) returned it:
        the alias takes the same values into the same destination.

    Returns
    -------
    argparse.Action
        The alias: hidden from ``--help``, it warns once (:func:`warn_deprecated`) when used.
    """
    command = parser.prog.split()[-1]
    kw = dict(nargs=new.nargs, type=None if isinstance(new, _Vector) else new.type, metavar=new.metavar,
              default=argparse.SUPPRESS, help=argparse.SUPPRESS)
    if new.nargs == 0:                                   # a flag (store_true)
        kw = dict(nargs=0, const=new.const, default=argparse.SUPPRESS, help=argparse.SUPPRESS)
    return parser.add_argument(old, dest=new.dest, action=_Deprecated, replacement=new.option_strings[0],
                               command=command, target=new, **kw)


# -- the --json envelope -------------------------------------------------------------------
#: Every ``--json`` object's first keys (docs/guide/json.md).
HEADER = HEADER_KEYS

#: The schema version of each command's JSON (harp_nlp/schemas/CMD.json). A number goes up when
#: a key changes meaning or disappears; adding an optional key does not change it.
SCHEMA_VERSIONS = {c: 1 for c in ("solve", "bench", "optimize", "tension-sweep", "envelope", "plan",
                                  "deploy", "validate", "calibrate", "uncertainty", "study", "gait")}

_STARTED = [time.perf_counter()]


def start_clock() -> None:
    """Mark the start of a command's work (``time_s`` of its JSON when the work has no time)."""
    _STARTED[0] = time.perf_counter()


def wrap_json(command: str, body: dict, *, name: str | None, file: str | None,
              time_s: float | None = None) -> dict:
    """A command's JSON object: the header every ``--json`` object carries, then ``body``.

    Parameters
    ----------
    command : the command (``solve``): ``schema`` is ``harp-nlp/COMMAND/N`` (:data:`SCHEMA_VERSIONS`).
    body : the command's own keys (header keys in it are replaced).
    name : the problem's or study's name; None for several problems or none.
    file : the input file; None for several (the body lists them in ``files``).
    time_s : seconds of the work; default ``body["time_s"]``, else the wall time since
        :func:`start_clock`.

    Returns
    -------
    dict
        ``schema``, ``name``, ``file``, ``time_s``, ``harp_nlp_version``, then ``body``
        (docs/guide/json.md).
    """
    from .. import __version__

    if time_s is None:
        time_s = body.get("time_s")
    if time_s is None:
        time_s = time.perf_counter() - _STARTED[0]
    head = {"schema": f"harp-nlp/{command}/{SCHEMA_VERSIONS[command]}", "name": name,
            "file": None if file is None else str(file), "time_s": float(time_s),
            "harp_nlp_version": __version__}
    out = {**head, **{k: v for k, v in body.items() if k not in head}}
    for cmd, old, new, _ in JSON_ALIASES:
        if cmd == command:
            _alias(out, old.split("."), new.split("."))
    return out


def _alias(doc: dict, old: list[str], new: list[str]) -> None:
    """Copy the value at the dotted path ``new`` to ``old`` (``x[]``: every item of list ``x``),
    where ``new`` is present: a renamed key printed under its old name too, for one release."""
    head, tail = new[0], new[1:]
    items = head.endswith("[]")
    key = head[:-2] if items else head
    if not isinstance(doc, dict) or key not in doc:
        return
    if not tail:
        doc[old[0]] = doc[key]
    elif items:
        for item in doc[key] or []:
            _alias(item, old[1:], tail)
    else:
        _alias(doc[key], old[1:], tail)


def print_json(command: str, body: dict, *, name: str | None, file: str | None,
               time_s: float | None = None) -> None:
    """Print ``body`` under :func:`wrap_json` as one line of JSON (no NaN: None stands for it)."""
    print(json.dumps(wrap_json(command, body, name=name, file=file, time_s=time_s), allow_nan=False,
                     default=float))


def check_sweep_joints(method: str, joints: int, what: str, key: str) -> None:
    """Refuse ``--method sweep`` beyond :data:`~harp_nlp.limits.MAX_SWEEP_JOINTS` joints
    (solves x links) before any solve: one sweep solve of 20 links takes about 6 s."""
    from ..errors import ProblemError
    from ..limits import MAX_SWEEP_JOINTS

    if method == "sweep" and joints > MAX_SWEEP_JOINTS:
        raise ProblemError(f"{what} is {joints} joints for the sweep method, more than {MAX_SWEEP_JOINTS}"
                           " (about 0.3 s each, docs/reference/limits.md): use closed-form, nlp or bisection,"
                           " or fewer", key=key)
