import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# The tests run against the *installed* harp_nlp (`pip install .` leaves no compiled kernel in
# the checkout, docs/guide/c-library.md): `python -m pytest` puts the checkout first on
# sys.path, so it is taken off again before harp_nlp is imported (an editable install still
# maps harp_nlp to the checkout), and child interpreters started in the checkout (cwd=ROOT)
# do not put it back (PYTHONSAFEPATH, Python >= 3.11: as `python -P`).
sys.path[:] = [p for p in sys.path if Path(p or os.curdir).resolve() != ROOT]
os.environ["PYTHONSAFEPATH"] = "1"
try:
    import harp_nlp
except ImportError as e:                                   # pragma: no cover
    raise SystemExit(f"the tests need harp_nlp installed (pip install '.[test]', or -e): {e}") from None
#: The shipped problems of the outer snake alone (docs/model.md §1-8), which the solver tests take
#: with every method and the batch; the whole HARP's example (problems/harp_gait.yaml, with an
#: inner snake, docs/model.md §9) has its own tests (tests/test_harp.py).
HARP_FILES = [ROOT / "problems" / "harp_gait.yaml"]
#: The shipped problems with contacts along the body (docs/model.md §3.2): the whole-snake
#: program's own tests (tests/test_body_contacts.py)
CONTACT_FILES = [ROOT / "problems" / "resting_on_tissue.yaml"]
PROBLEM_FILES = sorted(p for p in (ROOT / "problems").glob("*.yaml") if p not in HARP_FILES + CONTACT_FILES)


@pytest.fixture(autouse=True)
def _every_deprecated_use_warns():
    """The package warns once per process for each old name; each test starts afresh, so that a
    renamed name used by any test warns there, and pyproject's filterwarnings makes it an error."""
    from harp_nlp import errors
    errors._WARNED.clear()
    yield


@pytest.fixture(params=PROBLEM_FILES, ids=[p.stem for p in PROBLEM_FILES])
def shipped(request) -> harp_nlp.Problem:
    """Every shipped problem file, loaded."""
    return harp_nlp.load_problem(request.param)


def run(capsys, *argv):
    """``harp-nlp ARGV`` in this process: (exit status, stdout, stderr)."""
    from harp_nlp.cli.main import main

    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err
