"""Type and range checks shared by the dataclasses and the YAML loader.

Every check raises :class:`ProblemError` naming the dotted key, so a bad value gives the
same one-line message whether it came from a file or from code.
"""
from __future__ import annotations

import difflib
import itertools
import math
import reprlib
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from ..errors import ProblemError

#: No input may exceed this magnitude (SI units): nothing a snake robot measures comes near it,
#: and squared and fourth-power quantities of larger values overflow double precision.
MAX_MAGNITUDE = 1e12


def text_number(text: str, integer: bool = False) -> float | int:
    """A number written as text (a CSV cell, a command-line value), as YAML reads numbers:
    ``float(text)`` (``int`` with ``integer``), but an underscore (Python's ``1_9``, which
    YAML 1.1 reads as text) or a non-ASCII digit is refused, so that ``1_9`` is never 19.

    Raises
    ------
    ValueError
        Not a plain number.

    Examples
    --------
    >>> text_number("1.9"), text_number(" 35 ", integer=True)
    (1.9, 35)
    >>> text_number("1_9")
    Traceback (most recent call last):
    ...
    ValueError: not a plain number: '1_9'
    """
    if "_" in text or not text.isascii():
        raise ValueError(f"not a plain number: {text!r}")
    return int(text) if integer else float(text)


def number(value: Any, key: str, *, positive: bool = False, nonnegative: bool = False) -> float:
    """A finite real number (bool and strings are refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ProblemError(f"expected a number, got {_show(value)}", key=key)
    try:
        x = float(value)
    except OverflowError:                        # an integer beyond double precision
        raise ProblemError(f"magnitude beyond {MAX_MAGNITUDE:g} (SI units)", key=key) from None
    if not math.isfinite(x):
        raise ProblemError(f"must be finite, got {value}", key=key)
    if abs(x) > MAX_MAGNITUDE:
        raise ProblemError(f"magnitude beyond {MAX_MAGNITUDE:g} (SI units), got {value}", key=key)
    if positive and x <= 0:
        raise ProblemError(f"must be > 0, got {value}", key=key)
    if nonnegative and x < 0:
        raise ProblemError(f"must be >= 0, got {value}", key=key)
    return x


def integer(value: Any, key: str, *, minimum: int | None = None, maximum: int | None = None,
            bound: str = "the limit") -> int:
    """A whole number (``20`` or ``20.0``, not ``20.5`` or ``true``) in [minimum, maximum];
    ``bound`` names what the maximum is (``"the limit"``, or ``"robot.links"``)."""
    x = number(value, key)
    if not x.is_integer():
        raise ProblemError(f"expected a whole number, got {value}", key=key)
    if minimum is not None and x < minimum:
        raise ProblemError(f"must be >= {minimum}, got {int(x)}", key=key)
    if maximum is not None and x > maximum:
        raise ProblemError(f"must be <= {maximum} ({bound}), got {int(x)}", key=key)
    return int(x)


def numbers(value: Any, key: str, *, length: int | None = None, min_length: int = 0,
            max_length: int | None = None, nonnegative: bool = False) -> tuple[float, ...]:
    """A list of finite numbers, of a fixed ``length`` if given (numpy arrays too)."""
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
        raise ProblemError(f"expected a list of numbers, got {_show(value)}", key=key)
    limit = max_length if length is None else length
    items = list(itertools.islice(value, None if limit is None else limit + 1))
    if length is not None and len(items) != length:
        raise ProblemError(f"expected {length} numbers, got {len(items)}"
                           f"{' or more' if len(items) > length else ''}", key=key)
    if len(items) < min_length:
        raise ProblemError(f"expected at least {min_length} numbers, got {len(items)}", key=key)
    if max_length is not None and len(items) > max_length:
        raise ProblemError(f"expected at most {max_length} numbers (the limit)", key=key)
    return tuple(number(v, f"{key}[{i}]", nonnegative=nonnegative) for i, v in enumerate(items))


def mapping(value: Any, key: str, allowed: Iterable[str]) -> dict[str, Any]:
    """A mapping whose keys are all in ``allowed``; an unknown key names its near miss."""
    if not isinstance(value, Mapping):
        raise ProblemError(f"expected a mapping, got {_show(value)}", key=key or None)
    allowed = list(allowed)
    for k in value:
        if not isinstance(k, str) or k not in allowed:
            near = difflib.get_close_matches(str(k), allowed, n=1, cutoff=0.6)
            hint = f" (did you mean '{near[0]}'?)" if near else f" (allowed: {', '.join(allowed)})"
            raise ProblemError(f"unknown key '{k}'{hint}", key=_join(key, str(k)))
    return dict(value)


def text(value: Any, key: str) -> str:
    if not isinstance(value, str):
        raise ProblemError(f"expected text, got {_show(value)}", key=key)
    return value


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


_SHORT = reprlib.Repr()
_SHORT.maxlevel, _SHORT.maxlist, _SHORT.maxdict, _SHORT.maxstring, _SHORT.maxother = 2, 4, 4, 30, 30


def _show(value: Any) -> str:
    """A short repr, bounded however large or shared ``value`` is (never the full repr)."""
    s = _SHORT.repr(value)
    return s if len(s) <= 40 else s[:37] + "..."


def entries(value: Any, key: str, maximum: int, what: str) -> list[tuple[str, Any]]:
    """A file's list of entries (``loads:``, ``contacts:``): (``key[i]``, entry) pairs, at most
    ``maximum`` of them; None: none."""
    if value is None:
        return []
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
        raise ProblemError(f"expected a list of {what}, got {_show(value)}", key=key)
    out = []
    for i, entry in enumerate(value):
        if i >= maximum:
            raise ProblemError(f"more than {maximum} {what} (the limit)", key=key)
        out.append((f"{key}[{i}]", entry))
    return out
