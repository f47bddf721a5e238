"""solve_many: many problems at once, the same answers as separate solves."""
import numpy as np
import pytest

import harp_nlp
from harp_nlp import FAILED, SLIPS_UNLOADED, SOLVED, UNBOUNDED, Options, Problem, ProblemError, Robot, shapes
from harp_nlp.model.scenarios import random_feasible_problem
from harp_nlp.solvers.closed_form import ClosedForm

from conftest import PROBLEM_FILES


def _problems():
    rng = np.random.default_rng(11)
    out = [harp_nlp.load_problem(f) for f in PROBLEM_FILES]
    out += [random_feasible_problem(rng, links=n) for n in (3, 7, 20, 1, 7)]
    out += [Problem(tensions=(35, 35, 35), load_direction=(-1, 0, 0), name="axial: unbounded"),
            Problem(shape=shapes.arc(20, 8, 0), tensions=(0.2, 0.2, 0.2), name="slack: slips unloaded"),
            Problem(tensions=(0, 0, 0), gravity=(0, 0, 0), name="no unloaded wrench"),
            Problem(robot=Robot(links=6), shape=shapes.arc(6, 6, 90), tensions=(0.5, 3, 3))]
    return out


PROBLEMS = _problems()


def _same(many, separate, tol):
    assert len(many) == len(separate)
    for a, b in zip(many, separate):
        assert a.name == b.name and a.method == b.method and a.status == b.status
        assert [l.link for l in a.links] == [l.link for l in b.links] == list(range(1, len(b.links) + 1))
        assert [l.status for l in a.links] == [l.status for l in b.links]
        assert [l.solver_status for l in a.links] == [l.solver_status for l in b.links]
        assert [l.binding for l in a.links] == [l.binding for l in b.links]
        for la, lb in zip(a.links, b.links):
            if lb.payload is None:
                assert la.payload is None
            else:
                assert la.payload == pytest.approx(lb.payload, abs=tol)
                assert la.F_N == pytest.approx(lb.F_N, abs=tol) and la.M_t == pytest.approx(lb.M_t, abs=tol)
        assert (a.payload is None) == (b.payload is None) and a.weakest_link == b.weakest_link


@pytest.mark.parametrize("stack", [harp_nlp.solvers.nlp.STACK, 7])
def test_nlp_many_is_separate_solves(stack):
    many = harp_nlp.solve_many(PROBLEMS, stack=stack)
    _same(many, [harp_nlp.solve(p) for p in PROBLEMS], 1e-9)
    statuses = {l.status for r in many for l in r.links}
    assert statuses == {SOLVED, UNBOUNDED, SLIPS_UNLOADED}
    assert len({len(r.links) for r in many}) >= 4          # a mix of link counts
    shares = {r.time_s for r in many}
    assert len(shares) == 1 and shares.pop() > 0


@pytest.mark.parametrize("max_iter", [3, 8])
def test_failures_are_reported_at_their_joints(max_iter):
    """A stacked call that fails is solved again joint by joint, as a separate solve does; with
    max_iter 8 some joints of a snake converge alone and others do not."""
    options = Options(max_iter=max_iter)
    many = harp_nlp.solve_many(PROBLEMS, options=options)
    separate = [harp_nlp.solve(p, options=options) for p in PROBLEMS]
    _same(many, separate, 1e-9)
    failed = [l for r in many for l in r.links if l.status == FAILED]
    assert failed and {l.solver_status for l in failed} == {"Maximum_Iterations_Exceeded"}
    assert all(r.payload is None for r in many if r.status == FAILED)
    if max_iter == 8:
        exact = [harp_nlp.solve(p, method="closed-form") for p in PROBLEMS]
        mixed = [r for r in many if {l.status for l in r.links} >= {FAILED, SOLVED}]
        assert mixed
        for r, c in zip(many, exact):
            for l, lc in zip(r.links, c.links):
                if l.status == SOLVED:
                    assert l.payload == pytest.approx(lc.payload, abs=1e-9)


def test_closed_form_many_is_one_call_per_robot(monkeypatch):
    calls = []
    real = ClosedForm.solve
    monkeypatch.setattr(ClosedForm, "solve", lambda self, w, robot: calls.append(w.joints) or real(self, w, robot))
    many = harp_nlp.solve_many(PROBLEMS, method="closed-form")
    robots = {p.robot for p in PROBLEMS}
    assert len(calls) == len(robots) < len(PROBLEMS) and sum(calls) == sum(p.robot.links for p in PROBLEMS)
    monkeypatch.undo()
    _same(many, [harp_nlp.solve(p, method="closed-form") for p in PROBLEMS], 1e-9)
    shipped = [p for p in PROBLEMS[:len(PROBLEM_FILES)]]
    robot = shipped[0].robot
    assert all(p.robot == robot for p in shipped)
    batch = harp_nlp.solve_batch(robot, [p.shape.phi for p in shipped], [p.shape.theta for p in shipped],
                                   [p.tensions for p in shipped], [p.load_direction for p in shipped])
    assert np.allclose(batch["payload"], [r.payload for r in many[:len(shipped)]], rtol=1e-12, atol=0)


def test_other_methods_loop_over_the_problems():
    ps = [PROBLEMS[0], PROBLEMS[len(PROBLEM_FILES)]]
    _same(harp_nlp.solve_many(ps, method="bisection"), [harp_nlp.solve(p, method="bisection") for p in ps], 1e-9)


def test_bad_calls_are_refused_in_one_line():
    assert harp_nlp.solve_many([]) == []
    for kwargs, key in (({"stack": 0}, "stack"), ({"stack": 2.5}, "stack"), ({"method": "newton"}, "method")):
        with pytest.raises(ProblemError) as e:
            harp_nlp.solve_many(PROBLEMS[:2], **kwargs)
        assert e.value.key == key and "\n" not in str(e.value)
    with pytest.raises(ProblemError, match=r"problems\[1\]: expected a Problem"):
        harp_nlp.solve_many([PROBLEMS[0], "straight.yaml"])


def test_bench_many_times_the_batched_nlp_against_separate_solves_and_the_floor(capsys, tmp_path):
    from harp_nlp.cli.main import main

    f = tmp_path / "small.yaml"
    f.write_text("robot: {links: 4}\nshape: {arc: {bend_deg: 2}}\ntensions: [6, 7, 8]\n")
    assert main(["bench", str(f), "--methods", "nlp", "sweep", "--repeat", "1", "--sweep-repeat", "1",
                 "--batch", "0", "--startup", "0", "--many", "6", "--stacks", "2", "--many-repeat", "1",
                 "--json"]) == 0
    import json
    d = json.loads(capsys.readouterr().out)
    many = d["many"]
    assert many["snakes"] == 6 and many["links"] == 4 and many["chosen"] == harp_nlp.solvers.nlp.STACK // 4
    rows = many["rows"]
    assert set(rows) == {"separate", "2", str(many["chosen"])}
    assert rows["separate"]["calls"] == 6 and rows["2"]["calls"] == 3 and rows[str(many["chosen"])]["calls"] == 1
    for row in rows.values():
        assert row["max_dpayload"] < 1e-9 and row["iterations_per_call"] >= 1
        assert 0 < row["floor_per_snake_ms"] < row["per_snake_min_ms"] <= row["per_snake_median_ms"]
        assert row["multiple_of_floor"] > 1
    t = d["targets"]
    assert set(t) == {"nlp_batched_ms", "nlp_vs_sweep"}
    assert t["nlp_vs_sweep"]["value"] == pytest.approx(
        d["problems"][0]["methods"]["sweep"]["warm_median_ms"] / t["nlp_batched_ms"]["value"])
    for bad in (["--stacks", "51"], ["--many", "2001"], ["--startup", "101"], ["--many-repeat", "0"]):
        assert main(["bench", str(f), *bad]) == 2           # one line, exit status 2
