"""plan_shape and `harp-nlp plan`: it beats random shapes pulled onto the target, reaches the
target, keeps the limits and the obstacles, and refuses what it cannot do in one line."""
import json

import numpy as np
import pytest

import harp_nlp
from harp_nlp.cli.main import main
from harp_nlp.model.kinematics import link_frames, rot_x
from conftest import ROOT

STRAIGHT = str(ROOT / "problems" / "straight.yaml")
LIMIT = np.deg2rad(15.0)        # plan_shape's joint limit for a robot without one


def random_pulled_shapes(robot, target, count, rng, iterations=100):
    """The baseline: ``count`` random shapes within the joint limit (per shape a bend scale,
    per joint a bend up to it, bending directions a random walk), each pulled onto the target
    by damped least squares (minimum-norm Gauss-Newton steps on the tip position); only those
    that reach it within 1e-6 m are returned, as (phi, theta)."""
    n = robot.links
    scale = rng.uniform(0, 1, (count, 1)) * LIMIT
    phi = rng.uniform(-1, 1, (count, n)) * scale
    theta = rng.uniform(-np.pi, np.pi, (count, 1)) + np.cumsum(rng.normal(0, 0.3, (count, n)), axis=1)
    for _ in range(iterations):
        R, O = link_frames(phi, theta, robot.link_length)
        res = O[:, -1] - target
        arm = O[:, -1:, :] - O[:, :-1]
        w_phi = np.einsum("bnij,bnj->bni", R[:, :-1], rot_x(theta) @ np.array([0.0, 1.0, 0.0]))
        w_theta = R[:, :-1, :, 0] - R[:, 1:, :, 0]                 # d/dtheta of Rx Ry Rx^T
        J = np.concatenate([np.cross(w_phi, arm), np.cross(w_theta, arm)], axis=1).transpose(0, 2, 1)
        step = -np.einsum("bji,bj->bi", J, np.linalg.solve(J @ J.transpose(0, 2, 1) + 1e-12 * np.eye(3),
                                                             res[..., None])[..., 0])
        step *= np.minimum(1.0, 0.2 / np.maximum(np.abs(step).max(axis=1, keepdims=True), 1e-300))
        phi, theta = np.clip(phi + step[:, :n], -LIMIT, LIMIT), theta + step[:, n:]
    err = np.linalg.norm(link_frames(phi, theta, robot.link_length)[1][:, -1] - target, axis=1)
    return phi[err <= 1e-6], theta[err <= 1e-6]


@pytest.mark.parametrize("target", [(0.15, 0.0, -0.05), (0.16, 0.0, 0.0), (0.14, 0.05, 0.0)])
def test_plan_beats_the_best_of_200_random_shapes_pulled_onto_the_target(target):
    problem = harp_nlp.load_problem(STRAIGHT)
    robot = problem.robot
    phi, theta = random_pulled_shapes(robot, np.array(target), 200, np.random.default_rng(0))
    assert len(phi) >= 50                                   # a real baseline, not a handful
    base = harp_nlp.solve_batch(robot, phi, theta, np.tile(problem.tensions, (len(phi), 1)),
                                  np.tile(problem.load_direction, (len(phi), 1)))["payload"]
    plan = harp_nlp.plan_shape(problem, target)
    assert plan.payload > base.max() * 1.1
    # the reported payload is the closed form's at the planned shape, and the NLP agrees
    planned = plan.problem
    assert plan.payload == harp_nlp.solve(planned, "closed-form").payload
    assert harp_nlp.solve(planned).payload == pytest.approx(plan.payload, rel=1e-8)
    R, O = link_frames(planned.shape.phi, planned.shape.theta, robot.link_length)
    assert np.linalg.norm(O[-1] - target) <= 1e-6 and plan.tip_error <= 1e-6
    assert np.abs(planned.shape.phi).max() <= LIMIT * (1 + 1e-12)
    assert planned.tensions == problem.tensions


def test_tip_axis_obstacle_and_required_payload():
    problem = harp_nlp.load_problem(STRAIGHT)
    robot = problem.robot
    free = harp_nlp.plan_shape(problem, (0.15, 0.0, -0.05))
    _, O = link_frames(free.problem.shape.phi, free.problem.shape.theta, robot.link_length)
    # the unobstructed optimum leaves the x-z plane to one side or the other (two mirror
    # optima): two mirrored obstacles where its joint 12 passes block both
    c = O[12]
    obstacles = [(c[0], c[1], c[2], 0.006), (c[0], -c[1], c[2], 0.006)]
    plan = harp_nlp.plan_shape(problem, (0.15, 0.0, -0.05), obstacles=obstacles)
    _, O = link_frames(plan.problem.shape.phi, plan.problem.shape.theta, robot.link_length)
    a, ab = O[:-1], O[1:] - O[:-1]
    gaps = []
    for ob in obstacles:                                   # exact link-axis-to-centre distances
        c = np.array(ob[:3])
        t = np.clip(((c - a) * ab).sum(1) / (ab * ab).sum(1), 0, 1)
        gaps.append(np.linalg.norm(c - (a + t[:, None] * ab), axis=1) - ob[3] - robot.contact_radius)
    gap = np.min(gaps)
    assert 0 <= gap < 1e-3 and plan.clearance == pytest.approx(gap, abs=1e-12)     # it binds
    assert np.linalg.norm(O[-1] - (0.15, 0, -0.05)) <= 1e-6
    assert plan.payload < free.payload

    axis = harp_nlp.plan_shape(problem, (0.14, 0.05, 0.0), tip_axis=(1, 0, 0))
    R, O = link_frames(axis.problem.shape.phi, axis.problem.shape.theta, robot.link_length)
    assert np.degrees(np.arccos(min(R[-1][:, 0] @ [1, 0, 0], 1.0))) <= 1e-4
    assert np.linalg.norm(O[-1] - (0.14, 0.05, 0)) <= 1e-6

    need = harp_nlp.plan_shape(problem, (0.15, 0.0, -0.05), require_payload=1.5, tension_max=35)
    check = harp_nlp.solve(need.problem, "closed-form")
    assert check.payload >= 1.5 and need.payload == check.payload
    assert sum(need.tensions) < 3 * 35 and max(need.tensions) <= 35 + 1e-9
    # the same shape at equal tensions needs more: the plan uses the tendons it needs
    straight = harp_nlp.optimize_tensions(problem, require_payload=1.5)
    assert sum(need.tensions) < straight.total_tension


def test_deployable_plan_holds_itself_at_every_depth():
    """On a 10-link snake the unconstrained optimum slips unloaded at every shallower depth of
    its follow-the-leader deployment; the deployable plan holds at all of them, for 0.01 % less."""
    from dataclasses import replace

    base = harp_nlp.load_problem(STRAIGHT)
    problem = replace(base, robot=replace(base.robot, links=10), shape=None)
    target = (0.08, 0.0, -0.015)
    free = harp_nlp.plan_shape(problem, target)
    plan = harp_nlp.plan_shape(problem, target, deployable=True)
    assert plan.deployable and plan.tip_error <= 1e-6
    shallow = [d.payload for d in harp_nlp.plan_deployment(free.problem).depths[:-1]]
    assert max(shallow) == 0.0                               # every depth slips unloaded
    depths = harp_nlp.plan_deployment(plan.problem).depths
    assert all(d.payload > 0 for d in depths)
    assert depths[-1].payload == plan.payload and free.payload * (1 - 1e-3) < plan.payload <= free.payload


def test_cli_plan_out_file_solves_back_to_the_same_payload(capsys, tmp_path):
    out, fig = tmp_path / "plan.yaml", tmp_path / "plan.png"
    code = main(["plan", STRAIGHT, "--target", "0.16,0,0", "--out", str(out), "--json", "--plot", str(fig)])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and fig.stat().st_size > 10_000
    assert {"joints_deg", "tensions", "payload", "tip", "tip_error"} <= set(d)
    assert len(d["joints_deg"]) == 20 and all(len(p) == 2 for p in d["joints_deg"]) and d["tip_error"] <= 1e-6
    code = main(["solve", str(out), "--json"])
    back = json.loads(capsys.readouterr().out)
    assert code == 0 and back["payload"] == pytest.approx(d["payload"], rel=1e-8)
    assert back["problem"]["shape"]["joints_deg"] == d["joints_deg"]


@pytest.mark.parametrize("argv, words", [
    ([], "--target: required"),
    (["--target", "0.1,0"], "--target: expected three numbers X,Y,Z"),
    (["--target", "a,b,c"], "--target: expected three numbers"),
    (["--target", "0.1,0,nan"], "--target: expected three numbers"),
    (["--target", "0.1,0,0", "--obstacle", "0.05,0,0.03,-0.01"], "--obstacle #0: the radius must be > 0"),
    (["--target", "0.1,0,0", "--obstacle", "0.05,0,0.03"], "--obstacle #0: expected four numbers"),
    (["--target", "0.1,0,0", "--obstacle", "0.01,0,0,0.02"], "--obstacle #0: the sphere at [0.01, 0.0, 0.0] of radius 0.02 m contains the base"),
    (["--target", "0.1,0,0", "--require-payload", "-1"], "--require-payload: expected a finite number >= 0"),
    (["--target", "0.1,0,0", "--tolerance", "0"], "--tolerance: expected a finite number > 0"),
    (["--target", "0.1,0,0", "--tip-axis", "0,0,0"], "--tip-axis: must not be the zero vector"),
    (["--target", "0.1,0,0", "--tension-min", "5"], "--tension-min: maximising the payload over tensions needs tension_max"),
    (["--target", "0.1,0,0", "--tension-min", "5", "--tension-max", "2"], "--tension-max: must be >= tension_min"),
    (["--target", "0.1,0,0", "--out", "{missing}/p.yaml"], "--out: cannot write"),
])
def test_bad_plan_options_one_line_exit_2(capsys, tmp_path, argv, words):
    code = main(["plan", STRAIGHT, *[a.replace("{missing}", str(tmp_path / "missing")) for a in argv]])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert err.startswith("harp-nlp plan: error: ") and words in err, err     # the option's fault, not the file's


def test_argparse_errors_are_one_line_too(capsys):
    for argv in (["plan", STRAIGHT, "--target"], ["deploy", STRAIGHT, "--json", "--csv"]):
        code = main(argv)
        out, err = capsys.readouterr()
        errors = [l for l in err.splitlines() if not l.startswith("harp-nlp: warning: ")]
        assert code == 2 and out == "" and len(errors) == 1 and errors[0].startswith(f"harp-nlp {argv[0]}: error: ")


@pytest.mark.parametrize("argv, words", [
    (["--target", "0.3,0,0"], "beyond the snake's reach (0.17 m)"),
    (["--target", "0.15,0,-0.05", "--obstacle", "0.15,0,-0.05,0.01"], "the target lies within obstacle 1"),
    (["--target", "0.15,0,-0.05", "--require-payload", "5", "--tension-max", "35"], "cannot hold 5 N at the target"),
])
def test_unreachable_or_infeasible_one_line_exit_1(capsys, argv, words):
    code = main(["plan", STRAIGHT, *argv])
    out, err = capsys.readouterr()
    assert code == 1 and out == "" and len(err.strip().splitlines()) == 1
    assert err.startswith("harp-nlp: error: ") and words in err, err
