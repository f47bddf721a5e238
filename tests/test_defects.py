"""Regression tests of issue 14 part A ("Defects"): each fails on 2e73923 and passes here.

Every certified number is checked again here by the closed form (``solve(..., "closed-form")``)
or by the naive reference statics (tests/reference.py), never by the code under test.
"""
import json
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import harp_nlp
from harp_nlp import Problem, Robot, shapes
from harp_nlp.cli.main import main
from harp_nlp.planning.deploy import depth_problem
from conftest import ROOT

import reference

STRAIGHT = str(ROOT / "problems" / "straight.yaml")
VERTICAL_S = str(ROOT / "problems" / "vertical_s.yaml")


def closed_form(problem: Problem, tensions=None):
    p = problem if tensions is None else problem.with_tensions(list(tensions))
    return harp_nlp.solve(p, "closed-form")


def straight(links: int, tensions=(35.0, 35.0, 35.0)) -> Problem:
    return Problem(robot=Robot(links=links), shape=shapes.straight(links), tensions=tensions)


# -- items 1 and 2: a success is a closed-form payload >= the requirement -------------------------
@pytest.mark.parametrize("links, require", [(1, 0.001), (2, 0.01)])
def test_optimize_require_payload_success_means_certified(tmp_path, capsys, links, require):
    # on 2e73923: exit 0, success, payload 0.00099922 (1 link) and 0.009999947 (2 links)
    f = tmp_path / "s.yaml"
    straight(links).save(f)
    code = main(["optimize", str(f), "--require-payload", str(require), "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["success"]
    T = np.array(d["tensions"])
    held = closed_form(straight(links), T)
    assert held.payload >= require                        # the closed form's, not the optimiser's
    assert (T >= 0).all() and d["payload"] == pytest.approx(held.payload, rel=1e-12)
    # and it is the least total: 1 % less tension, scaled along T, no longer holds it
    assert closed_form(straight(links), 0.99 * T).payload < require


def test_optimize_that_cannot_hold_exits_1_saying_so(tmp_path, capsys):
    f = tmp_path / "s.yaml"
    straight(1).save(f)
    # at most 0.001 N per tendon: the closed form at the largest tensions holds less than 0.001 N
    assert closed_form(straight(1), [0.001] * 3).payload < 0.001
    code = main(["optimize", str(f), "--require-payload", "0.001", "--tension-max", "0.001"])
    out = capsys.readouterr().out
    assert code == 1 and "0.001 N" in out and "certified" not in out.replace("not certified", "")


@pytest.mark.parametrize("require, depths", [(0.1, 20), (0.05, 20), (0.01, 20), (0.01, 100)])
def test_deploy_require_payload_finds_tensions_at_every_depth(require, depths):
    # on 2e73923: "no tensions in [0, inf] N hold 0.1 N at depth(s) [1, 2]" (0.05: 1-4; 0.01: 1-6;
    # and 0.01 N on a 100-link snake)
    problem = harp_nlp.load_problem(STRAIGHT) if depths == 20 else straight(depths)
    dep = harp_nlp.plan_deployment(problem, require_payload=require)
    assert dep.feasible and [d.depth for d in dep.depths] == list(range(1, depths + 1))
    for d in dep.depths:
        T = np.array(d.tensions)
        assert (T >= 0).all()
        assert closed_form(depth_problem(problem, d.depth), T).payload >= require


def test_deploy_depth_1_needs_no_more_than_tensions_known_to_hold():
    problem = harp_nlp.load_problem(STRAIGHT)
    shallow = depth_problem(problem, 1)
    # tensions [0, 0.1, 0.1] hold 0.149 N at depth 1 (the closed form)
    known = closed_form(shallow, [0, 0.1, 0.1])
    assert known.payload == pytest.approx(0.149, abs=5e-4)
    dep = harp_nlp.plan_deployment(problem, require_payload=0.1)
    first = dep.depths[0]
    assert first.tensions is not None and first.total_tension <= 0.2
    assert closed_form(shallow, first.tensions).payload >= 0.1


# -- item 3: nothing uncertain -----------------------------------------------------------------
def test_uncertainty_block_of_nulls_answers_the_deterministic_payload(tmp_path, capsys):
    f = tmp_path / "u.yaml"
    f.write_text(textwrap.dedent("""\
        robot: {links: 2}
        shape: {straight: true}
        tensions: [35, 35, 35]
        uncertainty:
          tensions: [null, null, null]
        """))
    code = main(["uncertainty", str(f), "--samples", "100", "--json"])   # IndexError on 2e73923
    d = json.loads(capsys.readouterr().out)
    exact = closed_form(harp_nlp.load_problem(f)).payload
    assert code == 0 and d["guaranteed"]["payload"] == pytest.approx(exact, rel=1e-12)
    assert d["quantiles"]["5"] == pytest.approx(exact, rel=1e-12)


def test_unbounded_guarantee_says_unbounded(tmp_path, capsys):
    # a weightless straight snake pushed along its own axis into the base holds every load
    f = tmp_path / "push.yaml"
    f.write_text(textwrap.dedent("""\
        robot: {links: 3}
        shape: {straight: true}
        tensions: [10, 10, 10]
        load: {direction: [-1, 0, 0]}
        gravity: [0, 0, 0]
        uncertainty:
          friction: {interval: [0.4, 0.6]}
        """))
    assert not closed_form(harp_nlp.load_problem(f)).bounded
    code = main(["uncertainty", str(f), "--samples", "50"])
    out = capsys.readouterr().out
    line = next(l for l in out.splitlines() if l.strip().startswith("guaranteed"))
    assert code == 0 and "unbounded" in line and "None" not in line


# -- item 4: bounded run time -----------------------------------------------------------------------
def test_plan_obstacle_limit_refused_before_building(capsys):
    from harp_nlp.limits import MAX_PLAN_OBSTACLE_LINKS_SQUARED, MAX_PLAN_OBSTACLES

    far = ["--obstacle", "1,1,1,0.01"]
    code = main(["plan", STRAIGHT, "--target", "0.15,0,-0.05", *far * (MAX_PLAN_OBSTACLES + 1)])
    err = capsys.readouterr().err
    assert code == 2 and f"at most {MAX_PLAN_OBSTACLES} obstacles" in err and ": --obstacle: " in err and len(err.splitlines()) == 1
    with pytest.raises(harp_nlp.ProblemError, match="obstacles x links"):
        harp_nlp.plan_shape(straight(60), [0.4, 0, 0],
                            obstacles=[[1, 1, 1, 0.01]] * (MAX_PLAN_OBSTACLE_LINKS_SQUARED // 60**2 + 1))


def test_deploy_require_payload_length_limit(tmp_path, capsys):
    from harp_nlp.limits import MAX_DEPLOY_TENSION_LINKS

    f = tmp_path / "long.yaml"
    straight(MAX_DEPLOY_TENSION_LINKS + 1).save(f)
    code = main(["deploy", str(f), "--require-payload", "0.01"])
    err = capsys.readouterr().err
    assert code == 2 and f"at most {MAX_DEPLOY_TENSION_LINKS} links" in err and len(err.splitlines()) == 1


def test_payload_bound_is_an_upper_bound():
    from harp_nlp.studies.optimize import payload_bound

    problem = harp_nlp.load_problem(VERTICAL_S)
    rng = np.random.default_rng(3)
    for k in (1, 7, 20):
        pk = depth_problem(problem, k)
        bound = payload_bound(pk, tension_max=35.0)
        best = harp_nlp.optimize_tensions(pk, tension_max=35.0)
        assert best.success and closed_form(pk, best.tensions).payload <= bound
        for T in rng.uniform(0, 35, (20, 3)):
            assert closed_form(pk, T).payload <= bound


def test_hopeless_requirement_refused_before_the_work(capsys):
    # on 2e73923 this took 29 s (20 failed tension programs) before refusing; at 35 N per tendon
    # the closed form holds a few N at every depth, 1000 N is out of reach
    problem = harp_nlp.load_problem(VERTICAL_S)
    assert closed_form(problem, [35, 35, 35]).payload < 10
    dep = harp_nlp.plan_deployment(problem, require_payload=1e3, tension_max=35)
    assert not dep.feasible and all(d.solver_status == "not attempted" for d in dep.depths)
    code = main(["deploy", VERTICAL_S, "--require-payload", "1e3", "--tension-max", "35"])
    err = capsys.readouterr().err
    assert code == 1 and "is the most any can hold" in err and len(err.splitlines()) == 1
    opt = harp_nlp.optimize_tensions(problem, tension_max=35, require_payload=1e3)
    assert not opt.success and opt.iterations == 0 and "most that any can hold" in opt.reason


def test_huge_requirement_without_a_tension_bound_is_held():
    # with unbounded tensions 1e9 N is not hopeless (the statics are homogeneous in the forces):
    # on 2e73923 every depth failed after 29 s (Maximum_Iterations_Exceeded)
    problem = harp_nlp.load_problem(VERTICAL_S)
    for k in (1, 20):
        opt = harp_nlp.optimize_tensions(depth_problem(problem, k), require_payload=1e9)
        assert opt.success and closed_form(depth_problem(problem, k), opt.tensions).payload >= 1e9


# -- item 6: a reachable target is reached; no solver chatter ----------------------------------------
def test_plan_one_link_to_its_own_straight_tip(tmp_path, capfd):
    f = tmp_path / "one.yaml"
    one = straight(1)
    one.save(f)
    L = one.robot.link_length
    code = main(["plan", str(f), "--target", f"{L},0,0", "--json"])
    out, err = capfd.readouterr()                   # file descriptors: CasADi writes to fd 2
    assert code == 0 and err == ""                  # 2e73923: exit 1 and 3 CasADi WARNING lines
    d = json.loads(out)
    phi, theta = np.radians(np.array(d["problem"]["shape"]["joints_deg"])).T
    tip = reference.point(reference.frames(phi, theta, L)[-1], [0, 0, 0])
    assert np.linalg.norm(tip - [L, 0, 0]) <= 1e-6
    code = main(["plan", str(f), "--target", f"{L},0,0", "--tip-axis", "1,0,0", "--json"])
    out, err = capfd.readouterr()
    assert code == 0 and err == ""


# -- item 7: calibrate refuses nonsense fits --------------------------------------------------------
def test_calibrate_refuses_nonsense_and_too_few_rows(tmp_path, capsys):
    (tmp_path / "s.yaml").write_text(open(STRAIGHT).read())
    bad = tmp_path / "bad.csv"
    bad.write_text("problem,T1,T2,T3,measured_payload\ns.yaml,35,35,35,100\ns.yaml,30,30,30,100\n")
    # 100 N is far beyond the model at any physical friction: the closed form at mu_f = 2 holds less
    p = harp_nlp.load_problem(STRAIGHT)
    from dataclasses import replace
    assert closed_form(replace(p, robot=replace(p.robot, friction=2.0))).payload < 100
    code = main(["calibrate", str(bad)])                # 2e73923: mu_f = 1781.18 +- 1.4e11, exit 0
    out, err = capsys.readouterr()
    assert code == 1 and "outside the physical range" in err and "exceeds its value" in err
    one = tmp_path / "one.csv"
    one.write_text("problem,measured_payload\ns.yaml,1.9\n")
    code = main(["calibrate", str(one)])                # 2e73923: "solver error", exit 1
    err = capsys.readouterr().err
    assert code == 2 and err.startswith(f"harp-nlp: error: {one}: ") and "at least 2 rows" in err


# -- item 8: scheduler errors -----------------------------------------------------------------
STUDY = textwrap.dedent("""\
    problem: {problem}
    vary:
      tensions: [10, 20, 30]
    design: grid
    """)


def _study(tmp_path, vary: str | None = None):
    f = tmp_path / "study.yaml"
    text = STUDY.format(problem=STRAIGHT)
    if vary is not None:
        text = text.replace("tensions: [10, 20, 30]", vary)
    f.write_text(text)
    return str(f)


def test_scheduler_malformed_is_bad_input_and_timeout_is_used(tmp_path, capsys, monkeypatch):
    pytest.importorskip("distributed")
    study = _study(tmp_path)
    out = str(tmp_path / "r.csv")
    code = main(["study", study, "--out", out, "--scheduler", "not a url"])
    err = capsys.readouterr().err
    assert code == 2 and "--scheduler" in err and len(err.splitlines()) == 1
    seen = []

    class Refused:
        def __init__(self, address, timeout=None, **kw):
            seen.append(timeout)
            raise OSError(f"Timed out trying to connect to {address} after {timeout}")

    import distributed
    monkeypatch.setattr(distributed, "Client", Refused)
    for argv, timeout in (([], "5.0s"), (["--connect-timeout", "0.5"], "0.5s")):
        code = main(["study", study, "--out", out, "--scheduler", "tcp://127.0.0.1:1", *argv])
        err = capsys.readouterr().err
        assert code == 1 and seen[-1] == timeout and "cannot reach the Dask scheduler" in err
    assert not os.path.exists(out + ".lock")


# -- item 9: one run per --out ------------------------------------------------------------------
def test_second_study_on_one_out_is_refused_and_a_dead_lock_taken_over(tmp_path, capsys):
    study = _study(tmp_path)
    out = tmp_path / "r.csv"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys; from harp_nlp.studies.study import StudyLock\n"
         f"l = StudyLock({str(out)!r}).__enter__(); print('held', flush=True); sys.stdin.read()"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        code = main(["study", study, "--out", str(out), "--fresh"])
        err = capsys.readouterr().err
        assert code == 1 and f"process {holder.pid}" in err and len(err.splitlines()) == 1
        assert not out.exists()                     # refused at once: nothing computed
    finally:
        holder.send_signal(signal.SIGKILL)          # dies holding the lock
        holder.wait()
    assert (tmp_path / "r.csv.lock").exists()
    code = main(["study", study, "--out", str(out)])
    capsys.readouterr()
    assert code == 0 and not (tmp_path / "r.csv.lock").exists()
    rows = out.read_text().splitlines()
    assert len(rows) == 4                            # header + 3 scenarios


# -- item 11 (part A's share) -------------------------------------------------------------------
def test_deploy_marks_depths_that_slip_unloaded(tmp_path, capsys):
    f = tmp_path / "weak.yaml"
    weak = Problem(robot=Robot(links=3), shape=shapes.arc(3, 10, 0), tensions=(0.05, 0.05, 0.05))
    weak.save(f)
    code = main(["deploy", str(f), "--json"])
    d = json.loads(capsys.readouterr().out)
    for depth in d["depths"]:
        r = closed_form(depth_problem(weak, depth["depth"]))
        unloaded = r.weakest.status == harp_nlp.SLIPS_UNLOADED
        assert depth["status"] == ("slips unloaded" if unloaded else "solved")
    assert code == 0 and any(x["status"] == "slips unloaded" for x in d["depths"])
    main(["deploy", str(f)])
    table = capsys.readouterr().out
    assert "slips unloaded" in table


def test_study_range_of_one_step(tmp_path, capsys):
    study = _study(tmp_path, "tensions: {range: [5, 35], steps: 1}")
    code = main(["study", study, "--out", str(tmp_path / "r.csv")])
    err = capsys.readouterr().err
    assert code == 2 and "vary.tensions.steps" in err and "only one end" in err
    study = _study(tmp_path, "tensions: {range: [20, 20], steps: 1}")
    assert main(["study", study, "--out", str(tmp_path / "r.csv"), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["scenarios"] == 1


def test_hold_constraints_example_keeps_the_tension_bound():
    # the README's example (payload-maximising shape, tensions up to 35 N), on 6 links to be quick
    import casadi as ca
    from harp_nlp.planning import blocks

    problem = straight(6)
    robot, n = problem.robot, problem.robot.links
    opti = ca.Opti()
    a, b = opti.variable(n), opti.variable(n)
    T, F = opti.variable(3), opti.variable()
    opti.set_initial(T, problem.tensions)
    opti.set_initial(F, 1.0)
    R, tip = blocks.tip_pose(robot, a, b, chart="vector")
    opti.subject_to(tip == ca.DM([0.048, 0.0, -0.015]))
    opti.subject_to(opti.bounded(0, T, 35))
    opti.subject_to(a**2 + b**2 <= np.deg2rad(15) ** 2)
    harp_nlp.add_hold_constraints(opti, robot, a, b, T, F, problem.load_direction, problem.gravity,
                              chart="vector", force_scale=100.0, conservative=1e-7)
    opti.minimize(-F)
    opti.solver("ipopt", blocks.ipopt_options())
    sol = opti.solve()
    tensions = sol.value(T)
    assert tensions.max() <= 35 and tensions.min() >= 0       # 2e73923: 35.0000003
    assert tensions.max() == 35                               # the optimum pulls a tendon to the bound
    p = blocks.with_solution(problem, sol.value(a), sol.value(b), tensions, chart="vector")
    tip_ref = reference.point(reference.frames(p.shape.phi, p.shape.theta, robot.link_length)[-1], [0, 0, 0])
    assert np.linalg.norm(tip_ref - [0.048, 0, -0.015]) < 1e-9
    assert closed_form(p).payload >= sol.value(F) * (1 - 1e-6)
