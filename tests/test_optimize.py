"""Optimal tensions against a brute-force grid evaluated independently by the closed form."""
import itertools

import numpy as np
import pytest

import harp_nlp
from harp_nlp import solve_batch
from harp_nlp.studies.optimize import optimize_tensions
from conftest import ROOT


def _grid_payloads(problem, values, directions=None):
    """Closed-form snake payload (min over directions) at every tension triple of the grid."""
    T = np.array(list(itertools.product(values, repeat=problem.robot.tendons)))
    B = len(T)
    U = np.atleast_2d(problem.load_direction if directions is None else directions)
    out = np.full(B, np.inf)
    for u in U:
        r = solve_batch(problem.robot, np.tile(problem.shape.phi, (B, 1)), np.tile(problem.shape.theta, (B, 1)),
                          T, np.tile(u, (B, 1)), gravity=problem.gravity, load_point=problem.load_point)
        out = np.minimum(out, r["payload"])
    return T, out


@pytest.mark.parametrize("name", ["straight", "vertical_s", "nonplanar"])
def test_max_payload_beats_the_grid(name):
    p = harp_nlp.load_problem(ROOT / "problems" / f"{name}.yaml")
    opt = optimize_tensions(p, tension_min=2, tension_max=35)
    assert opt.success and opt.payload == pytest.approx(opt.nlp_payload, rel=1e-6)
    T, pay = _grid_payloads(p, np.linspace(2, 35, 17))
    assert pay.max() <= opt.payload + 1e-6
    assert opt.payload < pay.max() * 1.03                     # and the grid comes close to it
    assert opt.payload > harp_nlp.solve(p).payload              # beats equal 35 N tensions
    assert all(lo - 1e-9 <= t <= hi + 1e-9 for t, lo, hi in zip(opt.tensions, [2] * 3, [35] * 3))


def test_budget_is_respected_and_binds():
    p = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml")
    opt = optimize_tensions(p, tension_min=2, tension_max=35, budget=60)
    assert sum(opt.tensions) <= 60 + 1e-6 and "budget" in opt.active
    T, pay = _grid_payloads(p, np.linspace(2, 35, 23))
    assert pay[T.sum(axis=1) <= 60].max() <= opt.payload + 1e-6


@pytest.mark.parametrize("minimize", ["total", "max"])
def test_least_tension_for_a_required_payload_beats_the_grid(minimize):
    p = harp_nlp.load_problem(ROOT / "problems" / "vertical_s.yaml")
    dirs = [[0, 0, -1], [0, 1, 0], [0, -1, 0]]
    opt = optimize_tensions(p, require_payload=1.0, directions=dirs, minimize=minimize)
    assert opt.success and opt.payload >= 1.0 - 1e-9
    assert all(q >= 1.0 - 1e-9 for q in opt.payloads)
    T, pay = _grid_payloads(p, np.linspace(0, 35, 21), dirs)
    ok = pay >= 1.0
    cost = T.sum(axis=1) if minimize == "total" else T.max(axis=1)
    mine = sum(opt.tensions) if minimize == "total" else max(opt.tensions)
    assert ok.any() and mine <= cost[ok].min() + 1e-6


def test_certification_catches_what_samples_miss():
    # without the conservative margin and the generated samples, this optimum sat on a
    # constraint at F = 0 and the closed form certified a payload of 0
    p = harp_nlp.load_problem(ROOT / "problems" / "nonplanar.yaml")
    opt = optimize_tensions(p, require_payload=1.5)
    check = harp_nlp.solve(p.with_tensions(opt.tensions), "closed-form")
    assert check.payload == pytest.approx(opt.payload, rel=1e-12) and check.payload >= 1.5 - 1e-9
