"""Property-based tests (hypothesis): the loader never tracebacks; the solvers always agree.

Bounded for CI: each property runs a fixed number of examples (``max_examples``).
"""
import contextlib
import copy
import io
import tempfile
from pathlib import Path

import numpy as np
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import harp_nlp
from harp_nlp.cli.main import main
from harp_nlp.model.contact import contact_state
from harp_nlp.model.scenarios import random_feasible_problem
from conftest import PROBLEM_FILES

VALID = [yaml.safe_load(p.read_text()) for p in PROBLEM_FILES]
JUNK = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                 st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                 st.lists(st.floats(-1e3, 1e3), max_size=5), st.dictionaries(st.text(max_size=5), st.integers(), max_size=2))
KEYS = ["name", "robot", "shape", "tensions", "load", "gravity", "links", "link_length", "friction",
        "tendon_angles_deg", "straight", "arc", "bend_deg", "split", "direction", "point", "com", "bogus"]


def _paths(d, prefix=()):
    yield prefix
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield from _paths(v, prefix + (i,))


@st.composite
def mutated(draw):
    doc = copy.deepcopy(draw(st.sampled_from(VALID)))
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(doc) if p]
        path = draw(st.sampled_from(paths)) if paths else ()
        parent = doc
        for k in path[:-1]:
            parent = parent[k]
        action = draw(st.sampled_from(["replace", "delete", "add"]))
        if not path:
            doc = draw(JUNK)
            break
        if action == "replace":
            parent[path[-1]] = draw(JUNK)
        elif action == "delete" and isinstance(parent, dict):
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent[draw(st.sampled_from(KEYS))] = draw(JUNK)
    return doc


def _run_cli(text: str) -> tuple[int, str, str]:
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "p.yaml"
        f.write_text(text)
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(["solve", str(f), "--method", "closed-form"])
        return code, out.getvalue(), err.getvalue().replace(str(f), "FILE")


def _check(code, out, err):
    assert code in (0, 1, 2)
    if code == 2:
        assert out == "" and len(err.strip().splitlines()) == 1 and err.startswith("harp-nlp: error: FILE")
    else:
        assert "payload" in out


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_problem_files_load_or_give_one_line_errors(doc):
    _check(*_run_cli(yaml.safe_dump(doc)))


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(PROBLEM_FILES), st.integers(0, 10**6), st.integers(1, 4), st.data())
def test_text_mutations_never_traceback(path, seed, edits, data):
    text = list(path.read_text())
    rng = np.random.default_rng(seed)
    for _ in range(edits):
        i = int(rng.integers(0, len(text)))
        op = data.draw(st.sampled_from(["delete", "insert", "replace"]))
        ch = data.draw(st.sampled_from(list(":[]{},-#'\"\n\t 0123456789.eaz")))
        if op == "delete":
            del text[i]
        elif op == "insert":
            text.insert(i, ch)
        else:
            text[i] = ch
    _check(*_run_cli("".join(text)))


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 20))
def test_random_feasible_scenarios_solve_and_match_the_closed_form(seed, links):
    p = random_feasible_problem(np.random.default_rng(seed), links=links)
    a, c = harp_nlp.solve(p, "nlp"), harp_nlp.solve(p, "closed-form")
    assert a.status == harp_nlp.SOLVED
    np.testing.assert_allclose(a.per_link, c.per_link, rtol=1e-8, atol=1e-6)
    w = p.wrenches()
    for l in a.links:
        if l.status != harp_nlp.SOLVED or l.solver_status.startswith("homogeneous"):
            continue
        assert l.solver_status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        j = w.joint(l.link - 1)
        F, M = j.at(l.payload)
        cf = contact_state(F, M, p.robot.contact_radius, j.axis)
        assert l.F_N == np.float64(cf.normal_force).item() or abs(l.F_N - float(cf.normal_force)) <= 1e-7 * (1 + l.F_N)
        assert l.residual < 1e-7 * (1 + l.F_N)
