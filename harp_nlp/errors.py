"""Exception types of harp_nlp: bad input and solver failure are kept apart."""
from __future__ import annotations


def printable(text: str) -> str:
    """``text`` on one line whatever it holds: control characters (a key or name holding
    "\r" or an escape sequence) are shown escaped, as Python writes them."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class HarpError(Exception):
    """Base class of every error harp_nlp raises on purpose.

    Catch it to catch them all: :class:`ProblemError` (bad input), :class:`SolverError` (no
    trustworthy answer) and :class:`MissingDependencyError` (an optional extra is missing).

    Examples
    --------
    >>> import harp_nlp
    >>> issubclass(harp_nlp.ProblemError, harp_nlp.HarpError)
    True
    """


class ProblemError(HarpError, ValueError):
    """A problem (file or object) is malformed; a :class:`ValueError`.

    ``str(error)`` is one line: ``FILE: KEY: what is wrong``. The CLI prints it as
    ``harp-nlp: error: ...`` and exits with status 2.

    Parameters
    ----------
    message : str
        What is wrong.
    key : str, optional
        The dotted path of the offending entry (``robot.friction``, ``shape.joints_deg``).
    file : str, optional
        The file the problem came from.

    Examples
    --------
    >>> import harp_nlp
    >>> try:
    ...     harp_nlp.Robot(friction=-1)
    ... except harp_nlp.ProblemError as e:
    ...     print(e.key, "|", e)
    robot.friction | robot.friction: must be > 0, got -1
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
    """A solver could not produce a trustworthy answer.

    The CLI prints ``harp-nlp: solver error: ...`` and exits with status 1. A joint that IPOPT
    does not solve is not an exception: it has status ``failed`` in the :class:`Result`.

    Examples
    --------
    >>> import harp_nlp
    >>> issubclass(harp_nlp.SolverError, harp_nlp.HarpError)
    True
    """


class MissingDependencyError(HarpError, RuntimeError):
    """An optional dependency is not installed (matplotlib for plots, pyarrow, Dask, OMPL).

    Its message names the extra to install, e.g. ``pip install '.[cluster]'`` (in the clone); the CLI
    prints it on one line and exits with status 1.

    Examples
    --------
    >>> import harp_nlp
    >>> issubclass(harp_nlp.MissingDependencyError, harp_nlp.HarpError)
    True
    """


_WARNED: set[str] = set()


def deprecated(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn once per process (:class:`DeprecationWarning`) that ``old`` is replaced by ``new``
    (the list: docs/reference/deprecated.md, ``harp_nlp.deprecations``)."""
    import warnings

    if old in _WARNED:
        return
    _WARNED.add(old)
    warnings.warn(f"{old} is deprecated, use {new} instead", DeprecationWarning, stacklevel=stacklevel)
