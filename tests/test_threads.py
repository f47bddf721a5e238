"""The built programs called from several threads at once (harp_nlp/solvers/calls.py): the
viewer's worker thread and a caller's thread once crashed the process inside CasADi (a shared
``Function`` called concurrently). Every answer equals the one-thread answer exactly."""
from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import harp_nlp
from conftest import ROOT

FILES = {"nlp": "straight.yaml", "supported": "resting_on_tissue.yaml", "both": "harp_gait.yaml"}


def _payload(name: str) -> float:
    p = harp_nlp.load_problem(ROOT / "problems" / FILES[name])
    if name == "both":
        p = p.with_locked("both")
    return harp_nlp.solve(p, "nlp").payload


def test_solves_from_four_threads_equal_one_threads():
    alone = {name: _payload(name) for name in FILES}
    jobs = [name for name in FILES for _ in range(4)]
    with ThreadPoolExecutor(max_workers=4) as pool:
        got = list(pool.map(_payload, jobs))
    assert got == [alone[name] for name in jobs]
    assert all(v > 0 for v in alone.values())
