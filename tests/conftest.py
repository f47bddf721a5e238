from pathlib import Path

import pytest

import harp_nlp

ROOT = Path(__file__).resolve().parents[1]
PROBLEM_FILES = sorted((ROOT / "problems").glob("*.yaml"))


@pytest.fixture(params=PROBLEM_FILES, ids=[p.stem for p in PROBLEM_FILES])
def shipped(request) -> harp_nlp.Problem:
    """Every shipped problem file, loaded."""
    return harp_nlp.load_problem(request.param)
