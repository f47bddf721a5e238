import math

import numpy as np
import pytest

from harp_nlp import FORCE_SLIP, LIFT_OFF, SOLVED, TORSION_SLIP, UNBOUNDED, Robot, solve_contact
from harp_nlp.solvers.bisection import Bisection
from harp_nlp.model.contact import contact_angles, equilibrium_residual
from harp_nlp.model.kinematics import rot_x, rot_y
from harp_nlp.solvers.nlp import PayloadNLP
from harp_nlp.model.wrench import JointWrench

RO = 6.35e-3
SOLVERS = [PayloadNLP.shared(), Bisection()]


def test_closed_form_balances_random_wrenches():
    rng = np.random.default_rng(5)
    F = rng.normal(size=(2000, 3)) * rng.uniform(0.1, 100, (2000, 1))
    M = rng.normal(size=(2000, 3)) * rng.uniform(1e-4, 1.0, (2000, 1))
    s = solve_contact(F, M, RO)
    scale = np.maximum(np.linalg.norm(F, axis=1), np.linalg.norm(M, axis=1) / RO)
    assert np.all(equilibrium_residual(F, M, s, RO) / scale < 1e-12)
    np.testing.assert_allclose(np.linalg.norm(s.normal, axis=1), 1.0, atol=1e-14)
    assert np.all(np.abs(np.einsum("ij,ij->i", s.normal, s.friction)) / scale < 1e-12)
    assert np.all(s.normal_force >= 0)
    np.testing.assert_allclose(np.linalg.norm(s.friction, axis=1), s.friction_force, rtol=1e-9)


def test_closed_form_is_the_compressive_solution_of_norm_identities():
    # F_N^2 + F_f^2 = |F|^2, M_t^2 + r_o^2 F_f^2 = |M|^2, F_N M_t = F.M (docs/model.md §4)
    rng = np.random.default_rng(6)
    F, M = rng.normal(size=(500, 3)) * 50, rng.normal(size=(500, 3)) * 0.2
    s = solve_contact(F, M, RO)
    np.testing.assert_allclose(s.normal_force**2 + s.friction_force**2, np.sum(F * F, 1), rtol=1e-12)
    np.testing.assert_allclose(s.torsion**2 + RO**2 * s.friction_force**2, np.sum(M * M, 1), rtol=1e-10)
    np.testing.assert_allclose(s.normal_force * s.torsion, np.sum(F * M, 1), rtol=1e-10, atol=1e-15)


def test_paper_angles_reconstruct_normal_and_friction():
    rng = np.random.default_rng(7)
    F, M = rng.normal(size=(300, 3)) * 20, rng.normal(size=(300, 3)) * 0.05
    frame = rot_x(rng.uniform(-3, 3, 300)) @ rot_y(rng.uniform(-1, 1, 300))
    s = solve_contact(F, M, RO)
    a, b, g = contact_angles(s, frame)
    n_local = np.stack([np.sin(a), np.cos(a) * np.sin(b), np.cos(a) * np.cos(b)], -1)
    np.testing.assert_allclose(np.einsum("kij,kj->ki", frame, n_local), s.normal, atol=1e-12)
    Rc = rot_x(-b) @ rot_y(a - np.pi / 2)                                  # eq. (12)
    nf = np.einsum("kij,kj->ki", Rc, np.stack([0 * g, -np.cos(g), np.sin(g)], -1))  # eq. (13)
    f_local = s.friction_force[:, None] * nf
    np.testing.assert_allclose(np.einsum("kij,kj->ki", frame, f_local), s.friction, atol=1e-10)


def _joint(F0, F1, M0, M1):
    v = lambda x: np.asarray(x, dtype=float)  # noqa: E731
    return JointWrench(v(F0), v(F1), v(M0), v(M1), np.eye(3))


def _solve_both(w, robot):
    return [s.solve(w.expand(0), robot)[0] for s in SOLVERS]


@pytest.mark.parametrize("mu", [0.2, 0.58, 1.3])
def test_pure_bending_moment_slips_at_closed_form_limit(mu):
    # F = -N x, M = F y: the normal tilts by delta with r_o N sin(delta) = F, slip at tan = mu
    robot, N = Robot(friction=mu), 60.0
    for r in _solve_both(_joint([-N, 0, 0], [0, 0, 0], [0, 0, 0], [0, 1, 0]), robot):
        assert r.status == SOLVED and r.binding == FORCE_SLIP
        assert r.payload == pytest.approx(RO * N * mu / math.sqrt(1 + mu**2), rel=1e-9)
        assert r.F_f == pytest.approx(mu * r.F_N, rel=1e-7)


def test_pure_twist_slips_at_mu_m_times_normal_force():
    robot, N = Robot(), 45.0
    for r in _solve_both(_joint([-N, 0, 0], [0, 0, 0], [0, 0, 0], [1, 0, 0]), robot):
        assert r.status == SOLVED and r.binding == TORSION_SLIP
        assert r.payload == pytest.approx(robot.torsion_friction * N, rel=1e-9)
        assert abs(r.M_t) == pytest.approx(robot.torsion_friction * r.F_N, rel=1e-7)


def test_axial_pull_lifts_off_and_push_is_unbounded():
    robot, N = Robot(), 30.0
    for r in _solve_both(_joint([-N, 0, 0], [1, 0, 0], [0, 0, 0], [0, 0, 0]), robot):
        assert r.status == SOLVED and r.binding == LIFT_OFF
        assert r.payload == pytest.approx(N, rel=1e-7)
    for r in _solve_both(_joint([-N, 0, 0], [-1, 0, 0], [0, 0, 0], [0, 0, 0]), robot):
        assert r.status == UNBOUNDED and r.payload is None
