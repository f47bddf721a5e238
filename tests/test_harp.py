"""The whole HARP (docs/model.md §9): the inner snake, the locked states and the share.

The reference here is written from docs/model.md alone: the loop-by-loop wrench of
tests/reference.py (eqs. 6-11) for each snake, the other snake's weights added as §9.2 says,
and the contact of §4.2-4.3 from the plain quadratic formula, with a bisection on it.
"""
from __future__ import annotations

import dataclasses
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

import harp_nlp
from harp_nlp import Problem, Robot, shapes, solve
from harp_nlp.errors import ProblemError
from harp_nlp.cli.main import main

import reference

GAIT = "problems/harp_gait.yaml"
#: docs/model.md §9.1's assumed inner snake, as the table states it
DOC_INNER = dict(contact_radius=3.0e-3, ring_radius=2.4e-3, friction=0.58, link_mass=0.25e-3,
                 channel_length=6.0e-3)


def doc_inner_robot(outer: Robot, **inner) -> SimpleNamespace:
    """The inner snake as the reference's robot: one central tendon at radius 0 (§9.1)."""
    d = {**DOC_INNER, **inner}
    return SimpleNamespace(link_length=outer.link_length, tendon_radius=0.0, tendon_angles_deg=[0.0],
                           channel_length=d["channel_length"], link_mass=d["link_mass"],
                           center_of_mass=np.array([-outer.link_length / 2, 0, 0]),
                           contact_radius=d["contact_radius"], ring_radius=d["ring_radius"],
                           friction=d["friction"])


def ref_state_wrench(p: Problem, locked: str, F: float, inner: SimpleNamespace):
    """(F_i, M_i) of each joint in a single-snake state, from the reference (§9.2)."""
    args = (p.shape.phi, p.shape.theta)
    tail = (p.load_direction, p.gravity, p.load_point, F)
    rest = (p.load_direction, p.gravity, p.load_point, 0.0)
    if locked == "outer":
        own = reference.wrench_at(p.robot, *args, p.tensions, *tail)
        other = reference.wrench_at(inner, *args, [0.0], *rest)
    else:
        own = reference.wrench_at(inner, *args, [p.inner_tension], *tail)
        other = reference.wrench_at(p.robot, *args, [0.0] * p.robot.tendons, *rest)
    return [(a[0] + b[0], a[1] + b[1]) for a, b in zip(own, other)]


def ref_holds(F, M, c, axis) -> bool:
    """§4.2-4.3 from the plain quadratic formula: F_N^2 is q's non-negative root."""
    ro, mu, mum = c.contact_radius, c.friction, c.friction * c.ring_radius
    FF, MM, FM = F @ F, M @ M, F @ M
    b = MM - ro**2 * FF
    v = (-b + math.sqrt(b * b + 4 * ro**2 * FM**2)) / (2 * ro**2)
    FN = math.sqrt(max(v, 0.0))
    if FN <= 0:
        return FF == 0 and MM == 0
    Ff = math.sqrt(max(FF - v, 0.0))
    Mt = FM / FN
    n = (-ro * FN * F - np.cross(M, F) - (Mt / ro) * M) / (ro * FF + Mt**2 / ro)
    return Ff <= mu * FN * (1 + 1e-12) and abs(Mt) <= mum * FN * (1 + 1e-12) and n @ axis > 0


def ref_payload(holds_at, hi: float) -> float:
    """The first slip of ``holds_at`` (a grid of 4000 loads on [0, hi], then bisection)."""
    grid = np.linspace(0.0, hi, 4001)
    ok = [holds_at(x) for x in grid]
    if all(ok):
        return math.inf
    k = ok.index(False)
    if k == 0:
        return 0.0
    a, b = grid[k - 1], grid[k]
    for _ in range(80):
        m = 0.5 * (a + b)
        a, b = (m, b) if holds_at(m) else (a, m)
    return a


def random_problem(rng, n: int, locked: str) -> Problem:
    joints = np.c_[rng.uniform(-3, 3, n), rng.uniform(-180, 180, n)]
    u = rng.normal(size=3)
    return Problem.from_dict({
        "robot": {"links": n, "inner": {}}, "shape": {"joints_deg": joints.tolist()},
        "tensions": rng.uniform(10, 40, 3).tolist(), "inner_tension": float(rng.uniform(10, 60)),
        "load": {"direction": (u / np.linalg.norm(u)).tolist()}, "locked": locked})


@pytest.mark.parametrize("locked", ["outer", "inner"])
def test_single_states_agree_with_an_independent_derivation(locked):
    rng = np.random.default_rng(24)
    for _ in range(4):
        p = random_problem(rng, int(rng.integers(2, 6)), locked)
        inner = doc_inner_robot(p.robot)
        w = p.wrenches()
        for F in (0.0, 1.0):
            Fi, Mi = w.at(F)
            for i, (Fr, Mr) in enumerate(ref_state_wrench(p, locked, F, inner)):
                scale = max(np.linalg.norm(Fr), np.linalg.norm(Mr) / p.carrier.contact_radius)
                assert np.abs(Fi[i] - Fr).max() <= 1e-9 * scale
                assert np.abs(Mi[i] - Mr).max() <= 1e-9 * scale * p.carrier.contact_radius
        contact = p.robot if locked == "outer" else inner
        r = solve(p, "closed-form")
        nlp = solve(p, "nlp")
        W0, W1 = ref_state_wrench(p, locked, 0.0, inner), ref_state_wrench(p, locked, 1.0, inner)
        for link, other in zip(r.links, nlp.links):
            i = link.link - 1
            axis = w.frame[i][:, 0]
            (F0, M0), (F1, M1) = W0[i], W1[i]          # affine in the load (§3)
            ref = ref_payload(lambda x: ref_holds(F0 + x * (F1 - F0), M0 + x * (M1 - M0), contact, axis),
                              hi=4 * (link.payload if math.isfinite(link.limit) and link.payload > 0 else 50.0))
            if math.isfinite(ref):
                assert link.payload == pytest.approx(ref, rel=1e-9, abs=1e-12)
                assert other.payload == pytest.approx(ref, rel=1e-8, abs=1e-10)
            else:                                 # holds to 4 x its payload: unbounded, or the search's end
                assert link.status == "unbounded" and other.status == "unbounded"


def test_the_inner_states_solvers_agree():
    p = harp_nlp.load_problem(GAIT).with_locked("inner")
    a, b, c = (solve(p, m) for m in ("closed-form", "nlp", "bisection"))
    assert b.payload == pytest.approx(a.payload, rel=1e-8) and c.payload == pytest.approx(a.payload, rel=1e-9)
    assert a.weakest_link == b.weakest_link == c.weakest_link
    s = solve(p, "sweep")
    assert a.payload - 0.05 <= s.payload <= a.payload + 1e-9


def _both_random(rng, n: int) -> Problem:
    return random_problem(rng, n, "both")


def test_both_answers_are_certified_and_maximal_on_random_problems():
    rng = np.random.default_rng(7)
    from harp_nlp.solvers.both import holds_both
    for _ in range(6):
        p = _both_random(rng, int(rng.integers(2, 6)))
        r = solve(p)
        assert r.locked == "both" and r.status == "solved"
        parts, outer, inner = p.shared_parts(), p.robot, p.robot.inner.robot(p.robot)
        share = np.array([l.extra.get("outer_share", 1.0) for l in r.links])
        loads = np.array([l.payload if l.payload is not None else 0.0 for l in r.links])
        assert holds_both(parts, outer, inner, share, loads)[np.array([l.status == "solved" for l in r.links])].all()
        wo, wi = parts.contacts(share)                      # and by the tests' own closed form
        for l in r.links:
            i = l.link - 1
            axis = parts.rest.frame[i][:, 0]
            if l.status == "solved":
                assert ref_holds(*(x[i] for x in wo.at(l.payload)), outer, axis)
                assert ref_holds(*(x[i] for x in wi.at(l.payload)), inner, axis)
                assert 0.0 <= l.extra["outer_share"] <= 1.0
                assert max(l.extra["outer_utilisation"], l.extra["inner_utilisation"]) <= 1 + 1e-9
        if r.payload_single is not None and r.payload is not None:
            assert r.payload_single <= r.payload * (1 + 1e-12)
        if r.payload:                           # no share holds the weakest joint at 1.001 x payload
            i = r.weakest_link - 1
            dense = np.linspace(0.0, 1.0, 2001)
            wo, wi = parts.contacts(dense[:, None] * np.ones(parts.rest.joints))
            axis = parts.rest.frame[i][:, 0]
            F = 1.001 * r.payload
            held = [ref_holds(*(x[k] for x in wo.joint(i).at(F)), outer, axis)
                    and ref_holds(*(x[k] for x in wi.joint(i).at(F)), inner, axis) for k in range(dense.size)]
            assert not any(held)
            # every joint's own payload is maximal too (the package's vectorised test, the same grid)
            solved = np.array([l.status == "solved" for l in r.links])
            above = np.where(solved, 1.001 * loads, 0.0)
            held_all = holds_both(parts, outer, inner, dense[:, None] * np.ones(parts.rest.joints), above)
            assert not held_all[:, solved].any()


def test_both_nlp_agrees_with_the_closed_form_search():
    p = harp_nlp.load_problem(GAIT)
    a, b = solve(p, "nlp"), solve(p, "closed-form")
    assert a.payload == pytest.approx(b.payload, rel=1e-8)
    for x, y in zip(a.links, b.links):
        assert x.payload == pytest.approx(y.payload, rel=1e-8)
        assert x.extra["outer_share"] == pytest.approx(y.extra["outer_share"], abs=1e-6)
    assert b.payload_single == pytest.approx(solve(p.with_locked("outer"), "closed-form").payload, rel=1e-12)


def test_no_inner_tension_and_no_inner_mass_both_equals_outer(shipped):
    p = dataclasses.replace(shipped, robot=dataclasses.replace(shipped.robot, inner={"link_mass": 0.0}),
                            inner_tension=0.0)
    both, outer = solve(p.with_locked("both")), solve(p.with_locked("outer"), "closed-form")
    today = solve(shipped, "closed-form")
    assert outer.payload == pytest.approx(today.payload, rel=1e-12)     # a weightless inner adds nothing
    assert both.payload == pytest.approx(outer.payload, rel=1e-8)
    assert both.payload_single == pytest.approx(outer.payload, rel=1e-12)


def test_a_straight_inner_snake_with_its_cable_holds_itself():
    p = Problem.from_dict({"robot": {"link_mass": 0.0, "inner": {}}, "shape": {"straight": True},
                           "tensions": [0, 0, 0], "locked": "inner"})
    w = p.wrenches()
    inner = doc_inner_robot(p.robot)
    for i in range(p.robot.links):
        F, M = w.at(0.0)
        assert ref_holds(F[i], M[i], inner, w.frame[i][:, 0])
    assert all(l.status == "solved" and l.payload > 0 for l in solve(p, "closed-form").links)
    # and without its cable it does not: its own weight opens the base joint
    slack = dataclasses.replace(p, inner_tension=0.0)
    assert solve(slack, "closed-form").links[0].status == "slips unloaded"


def test_load_share_fixes_the_share():
    p = harp_nlp.load_problem(GAIT)
    fixed = dataclasses.replace(p, robot=dataclasses.replace(p.robot, inner={"load_share": 0.2}))
    r = solve(fixed)
    assert all(l.extra["outer_share"] == pytest.approx(0.8, abs=1e-12) for l in r.links)
    from harp_nlp.solvers.both import share_payloads
    P = share_payloads(fixed.shared_parts(), fixed.robot, fixed.robot.inner.robot(fixed.robot), np.array([0.8]))
    assert r.payload == pytest.approx(P.min(), rel=1e-8)
    assert r.payload <= solve(p).payload * (1 + 1e-9)          # a fixed share is one of the free ones


def test_without_an_inner_block_nothing_changes(capsys):
    assert main(["solve", "problems/vertical_s.yaml", "--json", "--method", "closed-form"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "locked" not in out and "payload_single" not in out
    assert not {"inner_tension", "locked"} & set(out["problem"]) and "inner" not in out["problem"]["robot"]
    assert all("outer_share" not in l for l in out["links"])
    p = harp_nlp.load_problem("problems/vertical_s.yaml")
    assert p.to_dict() == harp_nlp.load_problem("problems/vertical_s.yaml").to_dict()
    assert p.inner_tension is None and p.locked == "outer"


@pytest.mark.parametrize("extra, key", [
    ({"locked": "inner"}, "locked"), ({"locked": "both"}, "locked"), ({"locked": "up"}, "locked"),
    ({"inner_tension": 5}, "inner_tension"),
    ({"robot": {"inner": {"friction": -1}}}, "robot.inner.friction"),
    ({"robot": {"inner": {"frictoin": 1}}}, "robot.inner.frictoin"),
    ({"robot": {"inner": {"load_share": 1.5}}}, "robot.inner.load_share"),
    ({"robot": {"inner": {"channel_length": 0.01}}}, "robot.inner.channel_length"),
    ({"robot": {"inner": {}}, "inner_tension": -1}, "inner_tension"),
    ({"robot": {"tendon_radius": 0}}, "robot.tendon_radius"),
    ({"robot": {"tendon_angles_deg": [0]}, "tensions": [1]}, "robot.tendon_angles_deg"),
    ({"robot": {"inner": {}}, "locked": "both", "tendon_state": "worst"}, "tendon_state"),
])
def test_bad_values_name_their_key(extra, key, tmp_path, capsys):
    data = {"shape": {"straight": True}, "tensions": [10, 10, 10], **extra}
    with pytest.raises(ProblemError) as e:
        Problem.from_dict(data)
    assert e.value.key == key
    f = tmp_path / "bad.yaml"
    f.write_text(json.dumps(data))
    assert main(["solve", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and key in err[0]


def test_a_central_tendon_is_a_robot(tmp_path):
    robot = Robot(links=3, tendon_radius=0.0, tendon_angles_deg=[0.0], link_mass=0.0)
    p = Problem(robot=robot, shape=shapes.straight(3), tensions=(20.0,))
    w = p.wrenches()
    assert np.allclose(w.F0, [-20.0, 0, 0], rtol=0, atol=1e-12) and np.abs(w.M0).max() <= 1e-15   # along the axis
    assert solve(p, "closed-form").payload == pytest.approx(solve(p, "bisection").payload, rel=1e-9)
    assert harp_nlp.load_problem(p.save(tmp_path / "central.yaml")).robot == robot


@pytest.mark.parametrize("locked", ["outer", "inner", "both"])
def test_solve_json_of_each_state_validates_and_the_report_names_it(locked, capsys):
    import jsonschema
    from harp_nlp.cli.schema import load_schema

    assert main(["solve", GAIT, "--json", "--locked", locked]) == 0
    out = json.loads(capsys.readouterr().out)
    jsonschema.validate(out, load_schema("solve"))
    assert out["locked"] == locked and out["problem"].get("locked", "outer") == locked
    assert ("payload_single" in out) == (locked == "both")
    if locked == "both":
        assert out["payload_single"] <= out["payload"]
        assert all({"outer_share", "outer_utilisation", "inner_utilisation"} <= set(l) for l in out["links"])
    assert main(["solve", GAIT, "--locked", locked]) == 0
    header = capsys.readouterr().out.splitlines()[2]
    assert header.startswith("  state: ") and {"outer": "outer snake locked", "inner": "inner snake locked",
                                                 "both": "both snakes locked"}[locked] in header


# -- the gait -----------------------------------------------------------------------------------
@pytest.mark.parametrize("method", ["closed-form", "nlp"])
def test_the_gaits_full_depth_entries_equal_solve(method):
    from harp_nlp.planning.gait import walk_gait

    p = Problem.from_dict({"robot": {"links": 6, "inner": {}}, "shape": {"arc": {"bend_deg": 2.0}},
                           "tensions": [20, 20, 20], "inner_tension": 40.0})
    g = walk_gait(p, method=method)
    assert len(g.steps) == 6 * 6 - 4
    assert [s.step for s in g.steps[:6]] == [1, 2, 3, 4, 5, 6]
    full = [s for s in g.steps if s.outer_links == s.inner_links == 6]
    assert sorted(s.locked for s in full) == ["both", "inner", "outer"]
    for s in full:
        r = solve(p.with_locked(s.locked), method)
        assert s.payload == r.payload and s.weakest_link == r.weakest_link and s.binding == r.binding
        assert s.payload_single == (r.payload_single if s.locked == "both" else None)
    # a state of the gait with the snakes level is the file's problem cut to that depth
    from harp_nlp.planning.deploy import depth_problem
    for s in g.steps:
        if s.outer_links == s.inner_links and s.locked != "both":
            cut = depth_problem(p, s.outer_links).with_locked(s.locked)
            assert s.payload == pytest.approx(solve(cut, method).payload, rel=1e-12)
    assert g.steps[g.weakest].payload == min(s.payload for s in g.steps)


def test_the_advanced_inner_link_is_the_inner_snakes_alone():
    """At step 4 (both locked, the inner one link ahead) the inner's joint beyond the outer
    carries its load alone: its payload is the inner state's joint there."""
    from harp_nlp.planning.gait import step_result

    p = harp_nlp.load_problem(GAIT)
    both = step_result(p, "both", 5, 6)
    inner = step_result(p, "inner", 5, 6)
    assert len(both.links) == 6 and "outer_share" not in both.links[5].extra
    assert both.links[5].payload == inner.links[5].payload
    assert all(l.payload >= inner.links[l.link - 1].payload * (1 - 1e-9) for l in both.links)


def test_gait_cli_json_csv_plot_and_requirement(tmp_path, capsys):
    import csv
    import jsonschema
    from harp_nlp.cli.schema import load_schema

    f = tmp_path / "g.yaml"
    f.write_text(json.dumps({"robot": {"links": 4, "inner": {}}, "shape": {"arc": {"bend_deg": 2.0}},
                             "tensions": [20, 20, 20]}))
    assert main(["gait", str(f), "--json", "--csv", str(tmp_path / "g.csv"), "--plot", str(tmp_path / "g.png")]) == 0
    out = json.loads(capsys.readouterr().out)
    jsonschema.validate(out, load_schema("gait"))
    rows = list(csv.DictReader(open(tmp_path / "g.csv")))
    assert len(rows) == len(out["steps"]) == 20 and (tmp_path / "g.png").stat().st_size > 0
    assert float(rows[3]["payload"]) == out["steps"][3]["payload"]
    least = out["steps"][out["weakest"]]["payload"]
    assert main(["gait", str(f), "--require-payload", str(least * 1.01)]) == 1
    assert "do not hold" in capsys.readouterr().err
    assert main(["gait", str(f), "--require-payload", str(least * 0.99)]) == 0
    assert main(["gait", "problems/straight.yaml"]) == 2          # no inner snake
    assert "robot.inner" in capsys.readouterr().err


# -- the inner cable's tendon friction, the single-snake states as one snake, the other commands --
def _turn(u, v) -> float:
    return math.atan2(np.linalg.norm(np.cross(u, v)), u @ v)


def ref_central_segment_tensions(p: Problem, T: float, mu_t: float, d: float, sign: float = -1.0) -> list[float]:
    """docs/model.md §8.1-8.3 for a central cable (p = 0, p' = [d, 0, 0]), from the reference's frames:
    the turns at each exit and entry, their sum up to joint i, and T exp(sign mu_t W_i)."""
    Ts = reference.frames(p.shape.phi, p.shape.theta, p.robot.link_length)
    out, wrap = [], 0.0
    for i in range(1, p.robot.links + 1):
        a, b = reference.point(Ts[i], [0, 0, 0]), reference.point(Ts[i - 1], [d, 0, 0])
        s = a - b
        wrap += _turn(Ts[i - 1][:3, 0], s)                        # the exit turn of link i-1
        out.append(T * math.exp(sign * mu_t * wrap))
        wrap += _turn(s, Ts[i][:3, 0])                            # the entry turn of link i
    return out


@pytest.mark.parametrize("state, sign", [("pulled", -1.0), ("released", 1.0)])
def test_the_inner_cables_tendon_friction_is_section_8_with_its_own_turns(state, sign):
    rng = np.random.default_rng(8)
    for _ in range(3):
        n = int(rng.integers(3, 8))
        joints = np.c_[rng.uniform(-4, 4, n), rng.uniform(-180, 180, n)]
        p = Problem.from_dict({"robot": {"links": n, "inner": {"tendon_friction": 0.15}},
                               "shape": {"joints_deg": joints.tolist()}, "tensions": [20, 20, 20],
                               "inner_tension": 45.0, "locked": "inner", "tendon_state": state})
        inner = doc_inner_robot(p.robot)
        Ti = ref_central_segment_tensions(p, 45.0, 0.15, 6.0e-3, sign)
        assert min(Ti) < 45.0 * 0.99 if sign < 0 else max(Ti) > 45.0 * 1.01       # the friction acts
        w = p.wrenches()
        for F in (0.0, 1.0):
            Fi, Mi = w.at(F)
            for i in range(n):
                own = reference.wrench_at(inner, p.shape.phi, p.shape.theta, [Ti[i]], p.load_direction,
                                          p.gravity, p.load_point, F)[i]
                other = reference.wrench_at(p.robot, p.shape.phi, p.shape.theta, [0.0] * 3, p.load_direction,
                                            p.gravity, p.load_point, 0.0)[i]
                Fr, Mr = own[0] + other[0], own[1] + other[1]
                scale = max(np.linalg.norm(Fr), np.linalg.norm(Mr) / inner.contact_radius)
                assert np.abs(Fi[i] - Fr).max() <= 1e-9 * scale
                assert np.abs(Mi[i] - Mr).max() <= 1e-9 * scale * inner.contact_radius
        # the outer state: the inner cable is slack, so its friction changes nothing
        outer = p.with_locked("outer")
        plain = dataclasses.replace(outer, robot=dataclasses.replace(outer.robot, inner={}))
        assert solve(outer, "closed-form").payload == pytest.approx(solve(plain, "closed-form").payload, rel=1e-12)


@pytest.mark.parametrize("locked", ["outer", "inner"])
def test_the_single_snake_states_as_one_snake_for_every_one_snake_solver(locked):
    from harp_nlp.model.states import state_robot
    from harp_nlp.model.wrench import joint_wrenches

    rng = np.random.default_rng(25)
    for _ in range(3):
        p = random_problem(rng, int(rng.integers(3, 9)), locked)
        one = p.single_snake()
        assert one.robot == state_robot(p.robot, locked) and one.robot.inner is None
        a = p.wrenches()
        b = joint_wrenches(one.robot, p.shape.phi, p.shape.theta, one.tensions, p.load_direction,
                           p.gravity, p.load_point)
        scale = max(np.abs(a.F0).max(), np.abs(a.M0).max() / p.carrier.contact_radius)
        assert np.abs(a.F0 - b.F0).max() <= 1e-12 * scale and np.abs(a.F1 - b.F1).max() <= 1e-12
        assert np.abs(a.M0 - b.M0).max() <= 1e-12 * scale * p.carrier.contact_radius
        assert np.abs(a.M1 - b.M1).max() <= 1e-12 * p.carrier.contact_radius
        ref = solve(p, "closed-form")
        phi, theta = p.shape.phi[None], p.shape.theta[None]
        T = np.asarray(one.tensions)
        c = harp_nlp.solve_batch(one.robot, phi, theta, T, p.load_direction)             # the C library if built
        numpy = harp_nlp.solve_batch(one.robot, phi, theta, T, p.load_direction, chunk=7)   # the general path
        checker = harp_nlp.ValidityChecker(p, require_payload=0.0)
        env = harp_nlp.sweep_directions(p, np.asarray(p.load_direction)[None], refine=False)
        for got in (c["payload"][0], numpy["payload"][0], checker.payload(p.shape.phi, p.shape.theta),
                    env.payload[0]):
            assert got == pytest.approx(ref.payload, rel=1e-9)
        assert c["weakest_link"][0] == ref.weakest_link
        if locked == "outer":                     # a robot with robot.inner: the outer state
            direct = harp_nlp.solve_batch(p.robot, phi, theta, np.asarray(p.tensions), p.load_direction)
            assert direct["payload"][0] == pytest.approx(ref.payload, rel=1e-9)
    with pytest.raises(ProblemError) as e:
        random_problem(rng, 3, "both").single_snake()
    assert e.value.key == "locked"


@pytest.mark.parametrize("args", [["uncertainty", GAIT, "--friction-normal", "0.58,0.03"],
                                  ["plan", GAIT, "--target", "0.02,0,0.08"],
                                  ["envelope", GAIT], ["deploy", GAIT, "--require-payload", "0.1"]])
def test_what_the_other_commands_do_with_a_whole_harp(args, capsys):
    """One line and exit 2 (optimize with both locked is built: tests/test_optimize_harp.py): uncertainty
    with both locked and a robot parameter per sample is beyond MAX_BOTH_ROBOTS at the default
    samples; plan refuses locked: both
    without --deployable; envelope refuses both (two contacts); deploy's --require-payload."""
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ("robot.inner" in err[0] or "locked" in err[0] or "--require-payload" in err[0])


def test_deploy_is_the_outer_state_and_points_to_gait(capsys):
    from harp_nlp.planning.deploy import depth_problem

    p = harp_nlp.load_problem(GAIT)                       # locked: both in the file
    assert main(["deploy", GAIT, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for d in (out["depths"][0], out["depths"][-1]):
        cut = depth_problem(p, d["depth"]).with_locked("outer")
        assert d["payload"] == pytest.approx(solve(cut, "closed-form").payload, rel=1e-12)
    assert main(["deploy", GAIT]) == 0
    assert f"harp-nlp gait {GAIT}" in capsys.readouterr().out
    assert main(["deploy", "problems/vertical_s.yaml"]) == 0
    assert "gait" not in capsys.readouterr().out


def test_tension_sweep_and_envelope_take_locked(capsys):
    import jsonschema
    from harp_nlp.cli.schema import load_schema

    p = harp_nlp.load_problem(GAIT)
    for locked in ("outer", "both"):
        assert main(["tension-sweep", GAIT, "--levels", "15", "--method", "closed-form", "--json",
                     "--locked", locked]) == 0
        out = json.loads(capsys.readouterr().out)
        jsonschema.validate(out, load_schema("tension-sweep"))
        want = solve(p.with_locked(locked).with_tensions(15.0), "closed-form").payload
        assert out["sweeps"][0]["rows"][0]["payload"] == pytest.approx(want, rel=1e-12)
    assert main(["tension-sweep", GAIT, "--locked", "inner"]) == 2      # its outer cables are slack
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert main(["envelope", GAIT, "--locked", "inner", "--sphere", "50", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    jsonschema.validate(out, load_schema("envelope"))
    inner = p.with_locked("inner")
    env = out["envelopes"][0]
    u, got = np.asarray(env["directions"][7]), env["payloads"][7]
    want = solve(dataclasses.replace(inner, load_direction=tuple(u)), "closed-form").payload
    assert got == pytest.approx(want, rel=1e-9)


def test_the_bench_rows_of_the_whole_harp_validate():
    import jsonschema
    from harp_nlp.planning.bench import bench_harp, harp_table
    from harp_nlp.cli.schema import load_schema

    p = Problem.from_dict({"robot": {"links": 4, "inner": {}}, "shape": {"arc": {"bend_deg": 2.0}},
                           "tensions": [20, 20, 20]})
    r = bench_harp(p, repeat=4)
    jsonschema.validate(r, load_schema("bench")["properties"]["harp"]["items"])
    assert r["both_vs_outer"] == pytest.approx(r["both_nlp_ms"] / r["outer_nlp_ms"], rel=1e-12)
    assert r["gait_steps"] == 6 * 4 - 4
    for key in ("outer_nlp", "both_nlp", "gait_closed_form", "gait_nlp"):
        unit = "_ms" if key.endswith("nlp") and not key.startswith("gait") else "_s"
        assert 0 < r[key + unit] <= r[key + "_median" + unit]
    assert f"{r['both_vs_outer']:.2f} x" in harp_table(r)


@pytest.mark.parametrize("links, method", [(201, "closed-form"), (51, "nlp")])
def test_the_gait_is_bounded(links, method, tmp_path, capsys):
    f = tmp_path / "long.yaml"
    f.write_text(json.dumps({"robot": {"links": links, "inner": {}}, "shape": {"straight": True},
                             "tensions": [20, 20, 20]}))
    assert main(["gait", str(f), "--method", method]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "robot.links" in err[0] and str(links) in err[0]


def test_locked_without_an_inner_block_on_the_command_line(capsys):
    """docs/guide/harp.md's sample: the option named, the file named, one line, exit status 2."""
    assert main(["solve", "problems/straight.yaml", "--locked", "both"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["harp-nlp solve: error: --locked: 'both' needs a robot.inner block (the inner snake; "
                   "every key of it is optional) (problems/straight.yaml)"]
