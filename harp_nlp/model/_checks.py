"""Type and range checks shared by the dataclasses and the YAML loader.

Every check raises :class:`ProblemError` naming the dotted key, so a bad value gives the
same one-line message whether it came from a file or from code.
"""
from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping
from typing import Any

from ..errors import ProblemError

#: No input may exceed this magnitude (SI units): nothing a snake robot measures comes near it,
#: and squared and fourth-power quantities of larger values overflow double precision.
MAX_MAGNITUDE = 1e12


def number(value: Any, key: str, *, positive: bool = False, nonnegative: bool = False) -> float:
    """A finite real number (bool and strings are refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ProblemError(f"expected a number, got {_show(value)}", key=key)
    x = float(value)
    if not math.isfinite(x):
        raise ProblemError(f"must be finite, got {value}", key=key)
    if abs(x) > MAX_MAGNITUDE:
        raise ProblemError(f"magnitude beyond {MAX_MAGNITUDE:g} (SI units), got {value}", key=key)
    if positive and x <= 0:
        raise ProblemError(f"must be > 0, got {value}", key=key)
    if nonnegative and x < 0:
        raise ProblemError(f"must be >= 0, got {value}", key=key)
    return x


def integer(value: Any, key: str, *, minimum: int | None = None) -> int:
    """A whole number (``20`` or ``20.0``, not ``20.5`` or ``true``)."""
    x = number(value, key)
    if not x.is_integer():
        raise ProblemError(f"expected a whole number, got {value}", key=key)
    if minimum is not None and x < minimum:
        raise ProblemError(f"must be >= {minimum}, got {int(x)}", key=key)
    return int(x)


def numbers(value: Any, key: str, *, length: int | None = None, min_length: int = 0,
            nonnegative: bool = False) -> tuple[float, ...]:
    """A list of finite numbers, of a fixed ``length`` if given."""
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
        raise ProblemError(f"expected a list of numbers, got {_show(value)}", key=key)
    items = list(value)
    if length is not None and len(items) != length:
        raise ProblemError(f"expected {length} numbers, got {len(items)}", key=key)
    if len(items) < min_length:
        raise ProblemError(f"expected at least {min_length} numbers, got {len(items)}", key=key)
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


def read_text(path: Any) -> str:
    """A file's UTF-8 text; an unreadable file raises :class:`ProblemError` naming it."""
    from pathlib import Path

    try:
        return Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        reason = e.strerror if isinstance(e, OSError) and e.strerror else type(e).__name__
        raise ProblemError(f"cannot read the file ({reason})", file=str(path)) from None


def text(value: Any, key: str) -> str:
    if not isinstance(value, str):
        raise ProblemError(f"expected text, got {_show(value)}", key=key)
    return value


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def _show(value: Any) -> str:
    s = repr(value)
    return s if len(s) <= 40 else s[:37] + "..."
