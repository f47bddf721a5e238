"""Exception types of harp_nlp: bad input and solver failure are kept apart."""
from __future__ import annotations


def printable(text: str) -> str:
    """``text`` on one line whatever it holds: control characters (a key or name holding
    "\r" or an escape sequence) are shown escaped, as Python writes them."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class HarpError(Exception):
    """Base class of every error harp_nlp raises on purpose."""


class ProblemError(HarpError, ValueError):
    """A problem (file or object) is malformed.

    ``str(error)`` is one line: ``FILE: KEY: what is wrong``. ``key`` is the dotted path
    of the offending entry (``robot.friction``, ``shape.joints_deg``); ``file`` is set when
    the problem came from a file.
    """

    def __init__(self, message: str, *, key: str | None = None, file: str | None = None):
        super().__init__(message)
        self.message = message
        self.key = key
        self.file = file

    def with_file(self, file: str) -> "ProblemError":
        return ProblemError(self.message, key=self.key, file=file)

    def __str__(self) -> str:
        parts = [p for p in (self.file, self.key) if p]
        return printable(": ".join(parts + [self.message]))


class SolverError(HarpError, RuntimeError):
    """A solver could not produce a trustworthy answer."""


class MissingDependencyError(HarpError, RuntimeError):
    """An optional dependency (matplotlib for plots) is not installed."""


_WARNED: set[str] = set()


def deprecated(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn once per process (:class:`DeprecationWarning`) that ``old`` is replaced by ``new``
    (the list: docs/reference/deprecated.md, ``harp_nlp.deprecations``)."""
    import warnings

    if old in _WARNED:
        return
    _WARNED.add(old)
    warnings.warn(f"{old} is deprecated, use {new} instead", DeprecationWarning, stacklevel=stacklevel)
