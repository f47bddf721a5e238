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

_LOCK = threading.RLock()


def call(solver: Any, **args: Any) -> tuple[dict, dict]:
    """``solver(**args)`` and a copy of ``solver.stats()``, under the process-wide lock."""
    with _LOCK:
        sol = solver(**args)
        return sol, dict(solver.stats())
