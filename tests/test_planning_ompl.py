"""OMPL's RRT-Connect with harp_nlp as its validity checker: every state of the returned path,
densely interpolated, holds the load (checked with solve, the NLP) and clears the obstacle."""
import importlib.util

import numpy as np

import harp_nlp
from harp_nlp.model.kinematics import link_frames
from harp_nlp.planning import blocks
from conftest import ROOT


def _example():
    spec = importlib.util.spec_from_file_location("ompl_planner", ROOT / "examples" / "04_ompl_planner.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_rrt_connect_path_holds_the_load_and_clears_the_obstacle():
    ex = _example()
    problem, plan, obstacles = ex.scenario()
    out = ex.plan_path(problem, plan.problem, obstacles, time_budget=20.0, seed=1)
    assert out["start_valid"] and out["goal_valid"]
    assert out["exact"], out["status"]
    path = out["path"]
    n = problem.robot.links
    assert np.allclose(path[0], 0.0) and np.allclose(path[-1], np.r_[blocks.to_vector(plan.problem.shape.phi,
                                                                                        plan.problem.shape.theta)])
    dense = ex.densify(path, out["resolution"] / 2)
    assert len(dense) > 50
    c, R = np.array(obstacles[0][:3]), obstacles[0][3]
    worst_payload, worst_gap = np.inf, np.inf
    for q in dense:
        phi, theta = blocks.to_angles(q[:n], q[n:])
        assert phi.max() <= np.deg2rad(15) * (1 + 1e-12)
        r = harp_nlp.solve(blocks.with_solution(problem, q[:n], q[n:], chart="vector"))
        assert r.status == harp_nlp.SOLVED and r.bounded
        worst_payload = min(worst_payload, r.payload)
        _, O = link_frames(phi, theta, problem.robot.link_length)
        a, ab = O[:-1], O[1:] - O[:-1]                      # each link's axis, exact closest points
        t = np.clip(((c - a) * ab).sum(1) / (ab * ab).sum(1), 0, 1)
        gap = np.linalg.norm(c - (a + t[:, None] * ab), axis=1) - R - problem.robot.contact_radius
        worst_gap = min(worst_gap, gap.min())
    assert worst_payload >= ex.LOAD
    assert worst_gap >= 0
    # the direct motion from straight to the goal is not valid: the planner had work to do
    checker = harp_nlp.ValidityChecker(problem, require_payload=ex.LOAD, obstacles=obstacles)
    goal = path[-1]
    assert not all(checker.vector(t * goal[:n], t * goal[n:]) for t in np.linspace(0, 1, 41))
