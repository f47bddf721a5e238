"""The CasADi building blocks: kinematics and wrenches against the numpy model, a user's own
Opti program against optimize_tensions, and what "holds at F" does and does not mean."""
import casadi as ca
import numpy as np
import pytest

import harp_nlp
from harp_nlp import Problem, Robot, shapes
from harp_nlp.model.contact import holds
from harp_nlp.model.kinematics import link_frames
from harp_nlp.planning import blocks
from conftest import ROOT

IPOPT = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-10}


def _random_case(rng, n=20):
    phi = rng.uniform(-0.3, 0.3, n)
    theta = rng.uniform(-np.pi, np.pi, n)
    u = rng.normal(size=3)
    return phi, theta, rng.uniform(0, 40, 3), u / np.linalg.norm(u), rng.normal(size=3) * 9.81, rng.normal(size=3) * 5e-3


@pytest.mark.parametrize("sym", [ca.SX, ca.MX], ids=["SX", "MX"])
@pytest.mark.parametrize("chart", blocks.CHARTS)
def test_kinematics_and_wrenches_match_the_numpy_model(sym, chart):
    rng = np.random.default_rng(7)
    robot = Robot(link_mass=2e-3, com=(-4e-3, 1e-3, -5e-4))
    for _ in range(3):
        phi, theta, T, u, g, point = _random_case(rng)
        ref = harp_nlp.compute_joint_wrenches(robot, phi, theta, T, u, g, point)
        R, O = link_frames(phi, theta, robot.link_length)
        x = (phi, theta) if chart == "angles" else blocks.to_vector(phi, theta)
        U, V, Ts, us, gs, ps = (sym.sym(k, m) for k, m in (("u", 20), ("v", 20), ("T", 3), ("d", 3), ("g", 3), ("p", 3)))
        w = blocks.symbolic_wrenches(robot, U, V, Ts, us, gs, ps, chart=chart)
        Rn, tip = blocks.tip_pose(robot, U, V, ps, chart=chart)
        f = ca.Function("f", [U, V, Ts, us, gs, ps], [w.F0, w.F1, w.M0, w.M1, w.axis, Rn, tip])
        got = [np.asarray(a) for a in f(*x, T, u, g, point)]
        for name, want, have in zip(("F0", "F1", "M0", "M1", "axis"), (ref.F0, ref.F1, ref.M0, ref.M1, ref.axis), got):
            scale = max(np.abs(want).max(), 1.0)
            assert np.abs(have.T - want).max() <= 1e-12 * scale, name
        assert np.abs(got[5] - R[-1]).max() <= 1e-12
        assert np.abs(got[6].ravel() - (O[-1] + R[-1] @ point)).max() <= 1e-12


def test_the_validity_checks_single_chain_matches_the_model():
    from harp_nlp.planning.validity import chain_origins

    rng = np.random.default_rng(3)
    for _ in range(5):
        phi, theta = rng.uniform(-0.4, 0.4, 20), rng.uniform(-np.pi, np.pi, 20)
        assert np.abs(chain_origins(phi, theta, 8.5e-3) - link_frames(phi, theta, 8.5e-3)[1]).max() < 1e-15


def test_vector_chart_is_smooth_through_the_straight_joint():
    x = ca.SX.sym("x", 2)
    R = blocks.joint_rotation(x[0], x[1], "vector")
    J = ca.Function("J", [x], [ca.jacobian(ca.vec(R), x)])
    for a, b in [(0.0, 0.0), (3e-4, -2e-4), (1e-2, 0.0)]:
        want = np.empty((9, 2))
        for k, h in enumerate(np.eye(2) * 1e-7):           # central differences of the numpy model
            rp = link_frames(*blocks.to_angles([a + h[0]], [b + h[1]]), 1.0)[0][1]
            rm = link_frames(*blocks.to_angles([a - h[0]], [b - h[1]]), 1.0)[0][1]
            want[:, k] = ((rp - rm) / 2e-7).ravel(order="F")
        assert np.abs(np.asarray(J([a, b])) - want).max() < 1e-7
    # at the straight joint the angles chart has no theta derivative; the vector chart has full rank
    assert np.linalg.matrix_rank(np.asarray(J([0.0, 0.0]))) == 2


def test_an_opti_program_written_here_agrees_with_optimize_tensions():
    """Least total tension of the straight snake holding 1.5 N, as a user writes it."""
    problem = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml")
    robot = problem.robot
    opti = ca.Opti()
    T = opti.variable(3)
    opti.subject_to(T >= 0)
    opti.set_initial(T, problem.tensions)
    hold = harp_nlp.add_hold_constraints(opti, robot, np.zeros(20), np.zeros(20), T, 1.5,
                                     problem.load_direction, problem.gravity, conservative=1e-7)
    opti.minimize(ca.sum1(T) / 100)
    opti.solver("ipopt", IPOPT)
    sol = opti.solve()
    mine = sol.value(T)
    ref = harp_nlp.optimize_tensions(problem, require_payload=1.5)
    assert hold.fractions == [0.0, 0.5, 1.0] and len(hold.contacts) == 3
    assert mine.sum() == pytest.approx(ref.total_tension, rel=1e-6)
    assert np.abs(np.clip(mine, 0, None) - ref.tensions).max() < 1e-4
    cert = harp_nlp.certify_hold(problem, 1.5, tensions=mine)
    assert cert.holds and cert.payload >= 1.5 and cert.next_fraction is None
    # the contact states the program found are the closed form's (they are unique)
    F, M = problem.with_tensions(np.clip(mine, 0, None).tolist()).wrenches().at(1.5)
    st = harp_nlp.solve_contact(F, M, robot.contact_radius)
    got = hold.state([sol.value(hold.contacts[2])])[0]
    assert np.abs(got.normal_force - st.normal_force).max() < 1e-5 * st.normal_force.max()


def test_an_nlpsol_program_from_the_builder_maximises_the_load():
    """The same blocks through Program and nlpsol: the largest load the vertical S holds at its
    tensions is its closed-form payload."""
    problem = harp_nlp.load_problem(ROOT / "problems" / "vertical_s.yaml")
    prog = blocks.Program()
    F = prog.variable(1, lb=0.0, ub=100.0, x0=1.0)
    hold = blocks.hold_constraints(prog, problem.robot, problem.shape.phi, problem.shape.theta,
                                   problem.tensions, F, problem.load_direction, problem.gravity)
    solver = ca.nlpsol("s", "ipopt", prog.nlp(-F), IPOPT)
    sol = solver(**prog.bounds())
    assert solver.stats()["success"] and len(hold.constraints) == 3
    load = float(sol["x"][0])
    cf = harp_nlp.solve(problem, "closed-form").payload
    assert load == pytest.approx(cf, rel=1e-6)
    assert harp_nlp.certify_hold(problem, load * (1 - 1e-6)).holds


def test_holding_at_sample_loads_is_not_holding_up_to_them():
    """A short arc pressed at an angle holds at 0, slips between 1.8 and 7.4 N, and holds again
    up to 11 N. A program imposing 0 and 10 N is feasible; the certificate catches the slip,
    and its next sample makes the program infeasible."""
    robot = Robot(links=3)
    problem = Problem(robot=robot, shape=shapes.arc(3, 9.8, 90), tensions=(27, 33, 25),
                      load_direction=(-0.5605, 0.3109, -0.7676), load_point=(-0.0127, -0.0011, 0.0243))
    w = problem.wrenches()
    assert holds(w, robot, 0.0).all() and holds(w, robot, 10.0).all()      # both samples hold
    assert not holds(w, robot, 5.0).all()                                  # but not in between

    def feasible(fractions):
        opti = ca.Opti()
        blocks.hold_constraints(opti, robot, problem.shape.phi, problem.shape.theta, problem.tensions,
                                10.0, problem.load_direction, problem.gravity, problem.load_point,
                                fractions=fractions)
        opti.minimize(0)
        opti.solver("ipopt", IPOPT)
        try:
            opti.solve()
        except RuntimeError:
            pass
        return opti.stats()["return_status"] == "Solve_Succeeded"

    assert feasible((0.0, 1.0))
    cert = blocks.hold_certificate(problem, 10.0)
    first = harp_nlp.solve(problem, "closed-form").payload
    assert not cert.holds and cert.payload == pytest.approx(first, rel=1e-12) and 1.7 < first < 1.9
    lam = cert.next_fraction
    assert first < lam * 10.0 < first + 0.01 and not holds(w, robot, lam * 10.0).all()
    assert not feasible((0.0, lam, 1.0))


def test_the_old_name_of_symbolic_wrenches_warns_once_and_gives_the_same_wrench(monkeypatch):
    """planning.joint_wrenches (its name clashed with the numpy harp_nlp.compute_joint_wrenches) is the
    deprecated alias of planning.symbolic_wrenches: the same numbers, one DeprecationWarning."""
    import warnings

    from harp_nlp import errors, planning

    monkeypatch.setattr(errors, "_WARNED", set())
    robot = Robot(links=3)
    args = (robot, [0.1, -0.05, 0.02], [0.0, 0.3, 1.0], (10.0, 20.0, 30.0))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        old, again = planning.joint_wrenches(*args), planning.joint_wrenches(*args)
    assert [str(w.message) for w in caught if w.category is DeprecationWarning] == [
        "harp_nlp.planning.joint_wrenches is deprecated, use harp_nlp.planning.symbolic_wrenches instead"]
    new = planning.symbolic_wrenches(*args)
    for a, b in zip((old.F0, old.F1, old.M0, old.M1), (new.F0, new.F1, new.M0, new.M1)):
        assert np.array_equal(np.array(a, dtype=float), np.array(b, dtype=float))
