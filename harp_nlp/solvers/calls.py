"""Calls of the built CasADi/IPOPT programs, one at a time.

The solvers build each program once and keep it for the process (``PayloadNLP.shared``,
``BothNLP.shared``, ``SupportedNLP.shared``). A CasADi ``Function`` keeps its work memory and
its statistics in the instance, so two threads calling one program at once corrupt each other
(a segmentation fault seen with the viewer's worker thread and a caller's thread). Every call
goes through :func:`call`, which holds one process-wide lock for the call and its statistics:
solves from several threads are correct and run one after another.
"""
from __future__ import annotations

import threading
from typing import Any

from ..options import Options

_LOCK = threading.RLock()


class SharedProgram:
    """A solver that builds its programs once and keeps them: one instance per :class:`Options`
    for the process (``PayloadNLP.shared()``, ``BothNLP.shared()``, ``SupportedNLP.shared()``)."""

    _instances: dict[Options, Any]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls._instances = {}

    @classmethod
    def shared(cls, options: Options = Options()):
        """The process-wide solver for ``options``."""
        if options not in cls._instances:
            cls._instances[options] = cls(options)
        return cls._instances[options]


def call(solver: Any, **args: Any) -> tuple[dict, dict]:
    """``solver(**args)`` and a copy of ``solver.stats()``, under the process-wide lock."""
    with _LOCK:
        sol = solver(**args)
        return sol, dict(solver.stats())
