"""The NLP's warm start belongs to the caller: a WarmStart handle per sequence of problems."""
import pytest

import harp_nlp
from harp_nlp import ProblemError, WarmStart, solve

from conftest import ROOT


def _steps(problem, k):
    return problem.with_tensions([t + 0.01 * k for t in problem.tensions])


def test_interleaved_sequences_each_warm_start_from_their_own_solution():
    a = harp_nlp.load_problem(ROOT / "problems/straight.yaml")
    b = harp_nlp.load_problem(ROOT / "problems/vertical_s.yaml")
    own = {"a": WarmStart(), "b": WarmStart()}
    shared = WarmStart()                          # what one global warm start used to do
    for k in range(4):
        for name, problem in (("a", a), ("b", b)):
            p = _steps(problem, k)
            cold = solve(p)
            warm = solve(p, warm_start=own[name])
            solve(p, warm_start=shared)            # starts from the other sequence's solution
            handle = own[name]
            assert handle.solves == k + 1
            cold_iterations = cold.links[0].iterations
            assert cold_iterations >= 8
            if k == 0:
                assert not handle.warm and handle.iterations == cold_iterations
            else:
                assert handle.warm and warm.links[0].iterations == handle.iterations
                assert handle.iterations <= cold_iterations // 2
                assert shared.warm and handle.iterations < shared.iterations
            assert [l.status for l in warm.links] == [l.status for l in cold.links]
            for lw, lc in zip(warm.links, cold.links):
                assert lw.payload == pytest.approx(lc.payload, abs=1e-9)


def test_a_handle_starts_cold_when_other_joints_go_to_ipopt():
    p = harp_nlp.load_problem(ROOT / "problems/straight.yaml")
    ws = WarmStart()
    solve(p, warm_start=ws)
    few = harp_nlp.Problem(robot=harp_nlp.Robot(links=5), tensions=p.tensions)
    r = solve(few, warm_start=ws)
    assert not ws.warm and ws.key[0] == 5
    assert r.payload == pytest.approx(solve(few).payload, abs=1e-9)
    ws.clear()
    solve(few, warm_start=ws)
    assert not ws.warm and ws.solution is not None


@pytest.mark.parametrize("bad", [True, 1, "yes", object()])
def test_anything_but_a_handle_is_refused_in_one_line(bad):
    p = harp_nlp.Problem()
    with pytest.raises(ProblemError) as e:
        solve(p, warm_start=bad)
    assert e.value.key == "warm_start" and "WarmStart()" in str(e.value) and "\n" not in str(e.value)


def test_warm_start_is_for_the_nlp_only():
    with pytest.raises(ProblemError, match="method='nlp' only"):
        solve(harp_nlp.Problem(), method="closed-form", warm_start=WarmStart())
    assert solve(harp_nlp.Problem(), warm_start=False).payload == solve(harp_nlp.Problem()).payload
