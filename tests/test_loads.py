"""Loads along the body (docs/model.md §3.1): known point loads on any link and the payload on
any link, against a loop-by-loop derivation written from the docs (tests/reference.py), in every
solver; the limits (loads of zero, a tip load through ``loads:`` against the payload itself); the
problem file's ``loads:`` and ``load.link``."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import yaml

import harp_nlp
from harp_nlp import ProblemError, Robot
from harp_nlp.model.kinematics import link_frames
from harp_nlp.model.loads import BodyLoads, PointLoad, force_map, known_wrench, moment_map
from harp_nlp.model.wrench import JointWrench
from harp_nlp.solvers import closed_form, kernel
from harp_nlp.solvers.bisection import Bisection

import reference

REL = 1e-9


def _random_problem(rng: np.random.Generator, n: int = 8, loads: int = 3, load_link: int | None = None
                    ) -> harp_nlp.Problem:
    """A bent snake, a payload on a middle link, and known loads on random links."""
    robot = Robot(links=n)
    phi = np.radians(rng.uniform(-4, 4, n))
    theta = np.radians(rng.uniform(-180, 180, n))
    shape = harp_nlp.shapes.from_dict({"joints_deg": np.degrees(np.c_[phi, theta]).tolist()}, n)
    entries = [PointLoad(link=int(rng.integers(1, n + 1)), force=tuple(rng.normal(0, 0.15, 3)),
                         point=tuple(rng.normal(0, 3e-3, 3)), moment=tuple(rng.normal(0, 3e-4, 3)))
               for _ in range(loads)]
    return harp_nlp.Problem(robot=robot, shape=shape, tensions=tuple(rng.uniform(25, 45, 3)),
                            load_direction=tuple(rng.normal(size=3)), load_point=tuple(rng.normal(0, 2e-3, 3)),
                            load_link=load_link if load_link is not None else int(rng.integers(2, n)),
                            loads=entries)


def reference_wrench(p: harp_nlp.Problem) -> JointWrench:
    """F0, F1, M0, M1 and frames of every joint from tests/reference.py: F0, M0 at load 0 with
    the known loads; F1 = [i <= k] u, M1 = [i <= k] (P_k - c_i) x u (docs/model.md §3.1)."""
    r = p.robot
    phi, theta = p.shape.phi, p.shape.theta
    rows = reference.wrench_at(r, phi, theta, p.tensions, p.load_direction, p.gravity, p.load_point, 0.0,
                               load_link=p.load_link, loads=p.loads)
    Ts = reference.frames(phi, theta, r.link_length)
    k = p.payload_link
    u = np.asarray(p.load_direction)
    P = reference.point(Ts[k], p.load_point)
    F1 = np.array([u if i <= k else np.zeros(3) for i in range(1, r.links + 1)])
    M1 = np.array([np.cross(P - Ts[i - 1][:3, 3], u) if i <= k else np.zeros(3) for i in range(1, r.links + 1)])
    return JointWrench(np.array([f for f, _ in rows]), F1, np.array([m for _, m in rows]), M1,
                       np.array([T[:3, :3] for T in Ts[:-1]]))


def reference_payload(p: harp_nlp.Problem) -> tuple[float, np.ndarray]:
    """The snake's payload and each joint's (inf: unbounded) by the bisection on the reference
    wrench: the contact state of §4.2 alone, no polynomial."""
    links = Bisection().solve(reference_wrench(p), p.robot)
    per = np.array([math.inf if l.payload is None else l.payload for l in links])
    return float(per.min()), per


def _close(a: float, b: float, rel: float = REL) -> bool:
    return abs(a - b) <= rel * max(abs(b), 1e-300)


PROBLEMS = [_random_problem(np.random.default_rng(seed)) for seed in (1, 2, 3, 4)]


# -- the one statement ------------------------------------------------------------------------
def test_force_map_is_the_docs_equation_and_linear():
    """A_i(k, p) f = [[i <= k] f; [i <= k] (P - c_i) x f], P = O_k + R_k p, for any f; B_i m
    adds m to the moments of joints 1..k."""
    rng = np.random.default_rng(7)
    n = 6
    phi, theta = rng.uniform(-0.1, 0.1, n), rng.uniform(-3, 3, n)
    rot, org = link_frames(phi, theta, 0.01)
    Ts = reference.frames(phi, theta, 0.01)
    for k in range(1, n + 1):
        p, f, m = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
        A, B = force_map(rot, org, k, p), moment_map(n, k)
        P = reference.point(Ts[k], p)
        for i in range(1, n + 1):
            want_F = f if i <= k else np.zeros(3)
            want_M = (np.cross(P - Ts[i - 1][:3, 3], f) + m) if i <= k else np.zeros(3)
            got = A[i - 1] @ f + B[i - 1] @ m
            np.testing.assert_allclose(got[:3], want_F, rtol=1e-13, atol=1e-15)
            np.testing.assert_allclose(got[3:], want_M, rtol=1e-12, atol=1e-15)
    # the batched form over several loads is the sum of the single maps
    loads = BodyLoads(np.array([2, 5, 5]), rng.normal(size=(3, 3)), rng.normal(size=(3, 3)), rng.normal(size=(3, 3)))
    F, M = known_wrench(rot, org, loads)
    want_F = sum(force_map(rot, org, int(k), p) @ f for k, p, f in zip(loads.link, loads.point, loads.force))[..., :3]
    np.testing.assert_allclose(F, want_F, rtol=1e-13, atol=1e-15)
    want_M = sum((force_map(rot, org, int(k), p) @ f + moment_map(n, int(k)) @ m)[..., 3:]
                 for k, p, f, m in zip(loads.link, loads.point, loads.force, loads.moment))
    np.testing.assert_allclose(M, want_M, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("index", range(len(PROBLEMS)))
def test_wrenches_equal_the_loop_by_loop_derivation(index):
    p = PROBLEMS[index]
    w, ref = p.wrenches(), reference_wrench(p)
    for name in ("F0", "F1", "M0", "M1"):
        a, b = getattr(w, name), getattr(ref, name)
        scale = np.abs(b).max()
        assert np.abs(a - b).max() <= 1e-12 * scale, name
    k = p.payload_link
    assert not w.unreached()[:k].any() and w.unreached()[k:].all()


# -- every solver against the derivation --------------------------------------------------------
@pytest.mark.parametrize("index", range(len(PROBLEMS)))
@pytest.mark.parametrize("method", ["closed-form", "nlp", "bisection"])
def test_every_solver_agrees_with_the_derivation(index, method):
    p = PROBLEMS[index]
    want, per = reference_payload(p)
    assert 0 < want < math.inf, "a bounded payload on every test problem"
    res = harp_nlp.solve(p, method=method)
    assert res.payload is not None and _close(res.payload, want), (res.payload, want)
    got = np.array([math.inf if l.payload is None else l.payload for l in res.links])
    k = p.payload_link
    assert np.isinf(got[k:]).all() and np.isinf(per[k:]).all()          # beyond the payload's link
    finite = np.isfinite(per)
    assert np.array_equal(np.isfinite(got), finite)
    assert all(_close(a, b) for a, b in zip(got[finite], per[finite]))


@pytest.mark.parametrize("index", range(2))
def test_the_sweep_agrees_with_the_derivation_to_its_step(index):
    p = PROBLEMS[index]
    want, _ = reference_payload(p)
    got = harp_nlp.solve(p, method="sweep").payload
    assert got <= want * (1 + REL) and want < got + 0.05 + 1e-9


@pytest.mark.parametrize("compiled", [True, False])
def test_solve_batch_agrees_with_the_derivation(compiled, monkeypatch):
    """Problems of one robot with the loads on the same links, their forces per problem (a
    BodyLoads of (B, L, 3)), through the compiled kernel and the numpy code."""
    if compiled and not kernel.available():
        pytest.skip(f"the compiled kernel is not built: {kernel.WHY_NOT}")
    if not compiled:
        monkeypatch.setattr(kernel, "available", lambda: False)
    rng = np.random.default_rng(11)
    base = _random_problem(rng, load_link=5)
    probs = [replace(base, shape=_random_problem(rng).shape,
                     loads=[replace(q, force=tuple(rng.normal(0, 0.15, 3))) for q in base.loads])
             for _ in range(4)]
    body = BodyLoads(np.array([q.link for q in base.loads]),
                     np.array([[q.point for q in p.loads] for p in probs]),
                     np.array([[q.force for q in p.loads] for p in probs]),
                     np.array([[q.moment for q in p.loads] for p in probs]))
    out = harp_nlp.solve_batch(base.robot, np.array([p.shape.phi for p in probs]),
                               np.array([p.shape.theta for p in probs]), base.tensions, base.load_direction,
                               load_point=base.load_point, load_link=5, loads=body)
    for b, p in enumerate(probs):
        want, per = reference_payload(p)
        assert _close(out["payload"][b], want), (b, out["payload"][b], want)
        finite = np.isfinite(per)
        assert np.array_equal(np.isfinite(out["per_link"][b]), finite)
        assert np.allclose(out["per_link"][b][finite], per[finite], rtol=REL, atol=0)


def test_solve_many_agrees_with_solve():
    many = harp_nlp.solve_many(PROBLEMS[:3], method="nlp")
    for p, r in zip(PROBLEMS[:3], many):
        assert _close(r.payload, reference_payload(p)[0])


# -- the limits -------------------------------------------------------------------------------
@pytest.mark.parametrize("method", ["closed-form", "nlp", "bisection"])
def test_loads_of_zero_change_nothing(method):
    p = PROBLEMS[0]
    zero = replace(p, loads=[replace(q, force=(0.0, 0.0, 0.0), moment=(0.0, 0.0, 0.0)) for q in p.loads])
    bare = replace(p, loads=())
    a, b = harp_nlp.solve(zero, method=method), harp_nlp.solve(bare, method=method)
    assert a.payload == b.payload and a.weakest_link == b.weakest_link
    np.testing.assert_array_equal(zero.wrenches().F0, bare.wrenches().F0)
    np.testing.assert_array_equal(zero.wrenches().M0, bare.wrenches().M0)


@pytest.mark.parametrize("method", ["closed-form", "nlp", "bisection"])
def test_a_tip_load_through_loads_is_the_payload_itself(method):
    """A load F' u at load.point of link n, given through ``loads:``, is the payload's own term at
    F = F': the payload with it is the payload without it, less F'."""
    p = harp_nlp.load_problem("problems/straight.yaml")
    bare = harp_nlp.solve(p, method=method).payload
    F = 0.3 * bare
    tip = replace(p, loads=[PointLoad(link=p.robot.links, point=p.load_point,
                                      force=tuple(F * np.asarray(p.load_direction)))])
    got = harp_nlp.solve(tip, method=method).payload
    assert _close(got, bare - F, 1e-9), (got, bare - F)


def test_a_tip_load_in_the_batch_and_the_c_library_path():
    p = harp_nlp.load_problem("problems/straight.yaml")
    r = p.robot
    zero = np.zeros((2, r.links))
    bare = harp_nlp.solve_batch(r, zero, zero, p.tensions, p.load_direction)["payload"][0]
    F = 0.25 * bare
    out = harp_nlp.solve_batch(r, zero, zero, p.tensions, p.load_direction,
                               loads=[{"link": r.links, "force": [0.0, 0.0, -F]}])
    assert np.allclose(out["payload"], bare - F, rtol=1e-9, atol=0)


def test_a_load_on_link_k_is_the_payload_on_link_k():
    """A known load F' u on link k (at load.point) with the payload on link k: payload' = payload - F'."""
    p = replace(PROBLEMS[1], loads=())
    k = p.payload_link
    bare = harp_nlp.solve(p, method="closed-form").payload
    F = 0.4 * bare
    q = replace(p, loads=[PointLoad(link=k, point=p.load_point, force=tuple(F * np.asarray(p.load_direction)))])
    assert _close(harp_nlp.solve(q, method="closed-form").payload, bare - F)


def test_a_joint_beyond_the_payload_link_that_slips_unloaded_has_payload_zero():
    """A strong pull on the distal link opens the joints, those beyond load.link too: they slip
    unloaded (payload 0, not unbounded), in every solver, and the reference agrees."""
    p = replace(harp_nlp.load_problem("problems/straight.yaml"), load_link=5,
                loads=[PointLoad(link=20, force=(0.0, 0.0, -50.0))])
    _, per = reference_payload(p)
    assert (per[5:] == 0).all()
    for method in ("closed-form", "nlp", "bisection"):
        res = harp_nlp.solve(p, method=method)
        assert res.payload == 0.0, method
        assert all(l.status == "slips unloaded" and l.payload == 0.0 for l in res.links[5:]), method


# -- the problem file -------------------------------------------------------------------------
def test_loads_round_trip_through_a_file(tmp_path):
    p = PROBLEMS[2]
    q = harp_nlp.load_problem(p.save(tmp_path / "p.yaml"))
    assert q.loads == p.loads and q.load_link == p.load_link
    assert harp_nlp.solve(q, method="closed-form").payload == harp_nlp.solve(p, method="closed-form").payload
    plain = harp_nlp.load_problem("problems/straight.yaml")
    text = yaml.safe_load(open(plain.save(tmp_path / "s.yaml")))
    assert "loads" not in text and "link" not in text["load"]          # files stay as they were


@pytest.mark.parametrize("entry, key", [
    ({"link": 0, "force": [0, 0, 1]}, "loads[0].link"),
    ({"link": 21, "force": [0, 0, 1]}, "loads[0].link"),
    ({"link": 2.5, "force": [0, 0, 1]}, "loads[0].link"),
    ({"force": [0, 0, 1]}, "loads[0].link"),
    ({"link": 3}, "loads[0].force"),
    ({"link": 3, "force": [0, 1]}, "loads[0].force"),
    ({"link": 3, "force": [0, 0, ".nan"]}, "loads[0].force[2]"),
    ({"link": 3, "force": [0, 0, 1], "moment": [0, 0, 1e13]}, "loads[0].moment[2]"),
    ({"link": 3, "force": [0, 0, 1], "pont": [0, 0, 0]}, "loads[0].pont"),
])
def test_a_bad_load_is_one_line_naming_file_and_key(tmp_path, entry, key):
    data = yaml.safe_load(open("problems/straight.yaml"))
    data["loads"] = [entry]
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data).replace("'.nan'", ".nan"))
    with pytest.raises(ProblemError) as e:
        harp_nlp.load_problem(path)
    msg = str(e.value)
    assert "\n" not in msg and "bad.yaml" in msg and key in msg, msg


@pytest.mark.parametrize("value, key", [(0, "load.link"), (21, "load.link"), ("tip", "load.link")])
def test_a_bad_load_link_is_refused(tmp_path, value, key):
    data = yaml.safe_load(open("problems/straight.yaml"))
    data.setdefault("load", {})["link"] = value
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ProblemError, match=key):
        harp_nlp.load_problem(path)


def test_loads_not_a_list_and_too_many(tmp_path):
    with pytest.raises(ProblemError, match="expected a list of loads"):
        replace(PROBLEMS[0], loads={"link": 1, "force": [0, 0, 1]})
    many = [{"link": 1, "force": [0, 0, 0]}] * (harp_nlp.limits.MAX_LOADS + 1)
    with pytest.raises(ProblemError, match="limit"):
        replace(PROBLEMS[0], loads=many)


def test_solve_batch_refuses_bad_loads():
    r = Robot(links=4)
    z = np.zeros((2, 4))
    with pytest.raises(ProblemError, match="load_link"):
        harp_nlp.solve_batch(r, z, z, [20.0] * 3, [0, 0, -1.0], load_link=5)
    with pytest.raises(ProblemError, match=r"loads.link\[0\]"):
        harp_nlp.solve_batch(r, z, z, [20.0] * 3, [0, 0, -1.0],
                             loads=BodyLoads(np.array([9]), np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3))))
    with pytest.raises(ProblemError, match=r"loads.force"):
        harp_nlp.solve_batch(r, z, z, [20.0] * 3, [0, 0, -1.0],
                             loads=BodyLoads(np.array([2]), np.zeros((1, 3)), np.full((3, 1, 3), np.nan), np.zeros((1, 3))))


# -- the rest of the package ------------------------------------------------------------------
def test_validity_checker_takes_the_loads():
    """The C path (one snake, the loads packed in its context) and the batch both give the
    derivation's payload."""
    p = PROBLEMS[3]
    want, _ = reference_payload(p)
    checker = harp_nlp.ValidityChecker(p, require_payload=0.999 * want)
    assert _close(checker.payload(p.shape.phi, p.shape.theta), want)
    assert checker(p.shape.phi, p.shape.theta)
    assert not harp_nlp.ValidityChecker(p, require_payload=1.001 * want)(p.shape.phi, p.shape.theta)
    ok, payload = checker.batch(np.tile(p.shape.phi, (2, 1)), np.tile(p.shape.theta, (2, 1)))
    assert ok.all() and np.allclose(payload, want, rtol=REL, atol=0)


def _depth_by_hand(p: harp_nlp.Problem, k: int) -> harp_nlp.Problem:
    """Depth k written out from docs/model.md §3.1: links 1..k, the loads on them, the payload
    on link min(load.link, k)."""
    shape = harp_nlp.shapes.from_dict({"joints_deg": np.degrees(np.c_[p.shape.phi[:k], p.shape.theta[:k]]).tolist()}, k)
    return replace(p, robot=replace(p.robot, links=k), shape=shape, loads=[q for q in p.loads if q.link <= k],
                   load_link=None if p.load_link >= k else p.load_link)


def test_deploy_takes_the_loads_at_every_depth():
    p = replace(PROBLEMS[0], loads=[PointLoad(link=3, force=(0.0, 0.05, -0.2)), PointLoad(link=6, force=(0.1, 0, 0))],
                load_link=5)
    d = harp_nlp.plan_deployment(p)
    for depth in d.depths:
        want, _ = reference_payload(_depth_by_hand(p, depth.depth))
        assert depth.payload is not None and _close(depth.payload, want), (depth.depth, depth.payload, want)


def test_deploy_least_tensions_hold_with_the_loads():
    p = replace(PROBLEMS[0], loads=[PointLoad(link=6, force=(0.0, 0.0, -0.1))], load_link=5)
    d = harp_nlp.plan_deployment(p, require_payload=0.3, tension_max=60)
    for depth in d.depths:
        assert depth.tensions is not None, depth
        pk = _depth_by_hand(p, depth.depth).with_tensions(depth.tensions)
        assert harp_nlp.solve(pk, method="closed-form").payload >= 0.3 * (1 - 1e-9), depth.depth


def test_plan_with_the_loads_beats_the_plan_without_them():
    """The planner holds the known loads in its program: its shape carries more, with them, than
    the shape planned without them; its payload is the closed form's at that shape."""
    p = harp_nlp.load_problem("problems/straight.yaml")
    target = (0.15, 0.0, -0.05)
    q = replace(p, loads=[PointLoad(link=12, force=(0.0, 0.4, 0.0))])
    seen, blind = harp_nlp.plan_shape(q, target), harp_nlp.plan_shape(p, target)
    blind_with = harp_nlp.solve(replace(blind.problem, loads=q.loads), "closed-form").payload
    assert seen.payload > blind_with * 1.01
    assert seen.problem.loads == q.loads
    assert seen.payload == harp_nlp.solve(seen.problem, "closed-form").payload
    assert _close(harp_nlp.solve(seen.problem).payload, seen.payload, 1e-8)


def test_plan_with_the_payload_on_a_middle_link_reaches_with_the_tip():
    p = replace(harp_nlp.load_problem("problems/straight.yaml"), load_link=12, load_point=(0.0, 0.0, 0.004))
    target = np.array([0.15, 0.0, -0.05])
    plan = harp_nlp.plan_shape(p, target)
    _, O = link_frames(plan.problem.shape.phi, plan.problem.shape.theta, p.robot.link_length)
    assert np.linalg.norm(O[-1] - target) <= 1e-6                    # the distal link's origin
    want, _ = reference_payload(plan.problem)
    assert _close(plan.payload, want)


def test_uncertain_load_forces():
    from harp_nlp.model.uncertainty import Spec, Uncertainty

    p = replace(harp_nlp.load_problem("problems/straight.yaml"),
                loads=[PointLoad(link=10, force=(0.0, 0.0, -0.3))], load_link=15)
    g = harp_nlp.guarantee_payload(p, Uncertainty((("loads", Spec("interval", -0.1, 0.1)),)))
    worst = replace(p, loads=[PointLoad(link=10, force=tuple(g.parameters[f"loads[1].force_{a}"] for a in "xyz"))])
    assert _close(g.payload, reference_payload(worst)[0])
    corners = [reference_payload(replace(p, loads=[PointLoad(link=10, force=(x, y, -0.3 + z))]))[0]
               for x in (-0.1, 0.1) for y in (-0.1, 0.1) for z in (-0.1, 0.1)]
    assert g.payload <= min(corners) * (1 + 1e-9)
    rel = harp_nlp.guarantee_payload(p, Uncertainty((("loads", (Spec("uniform", -0.5, 0.5, True),)),)))
    assert rel.parameters == {"loads[1].factor": 1.5}
    heavier = replace(p, loads=[PointLoad(link=10, force=(0.0, 0.0, -0.45))])
    assert _close(rel.payload, reference_payload(heavier)[0])
    s = harp_nlp.sample_payload(p, samples=500, uncertainty=Uncertainty((("loads", Spec("normal", 0, 0.05)),)))
    assert s.most_important == "loads" and s.std > 0
    with pytest.raises(ProblemError, match="uncertainty.loads"):
        harp_nlp.guarantee_payload(replace(p, loads=()), Uncertainty((("loads", Spec("interval", -0.1, 0.1)),)))


def test_a_study_varies_a_load_force():
    from harp_nlp.studies.design import study_from_dict

    d = PROBLEMS[1].to_dict()
    st = study_from_dict({"problem": d, "vary": {"loads[1].force_z": {"range": [-0.3, 0.1], "steps": 3},
                                                 "loads[2].force": [[0, 0, 0], [0, 0.2, 0]]}})
    rows = st.compute(0, st.scenarios)
    for i, p in enumerate(st.problems(0, st.scenarios)):
        assert p.loads[0].force[2] == rows["loads[1].force_z"][i]
        assert _close(rows["payload"][i], reference_payload(p)[0])
    with pytest.raises(ProblemError, match=r"vary.loads\[4\].force_z"):
        study_from_dict({"problem": d, "vary": {"loads[4].force_z": [0.0]}})


@pytest.mark.parametrize("locked", ["outer", "inner", "both"])
def test_the_whole_harp_takes_the_loads(locked):
    """With the inner snake: loads of zero change nothing, a tip load through ``loads:`` is the
    payload less that load, and the NLP agrees with the closed form with loads on a middle link."""
    p = harp_nlp.load_problem("problems/harp_gait.yaml").with_locked(locked)
    bare = harp_nlp.solve(p, method="closed-form").payload
    zero = replace(p, loads=[PointLoad(link=7, force=(0.0, 0.0, 0.0))])
    assert harp_nlp.solve(zero, method="closed-form").payload == bare
    F = 0.3 * bare
    tip = replace(p, loads=[PointLoad(link=p.robot.links, point=p.load_point,
                                      force=tuple(F * np.asarray(p.load_direction)))])
    assert _close(harp_nlp.solve(tip, method="closed-form").payload, bare - F, 1e-6 if locked == "both" else REL)
    mid = replace(p, loads=[PointLoad(link=6, force=(0.05, 0.0, -0.2))], load_link=9)
    cf, nlp = (harp_nlp.solve(mid, method=m).payload for m in ("closed-form", "nlp"))
    assert _close(nlp, cf, 1e-6 if locked == "both" else REL), (cf, nlp)


def test_the_gait_takes_the_loads():
    p = replace(harp_nlp.load_problem("problems/harp_gait.yaml"),
                loads=[PointLoad(link=6, force=(0.0, 0.0, -0.1))], load_link=9)
    g = harp_nlp.walk_gait(p)
    n = p.robot.links
    full = [s for s in g.steps if s.outer_links == n and s.inner_links == n]
    assert full
    for s in full:
        want = harp_nlp.solve(p.with_locked(s.locked), method="closed-form").payload
        assert s.payload is not None and _close(s.payload, want), (s, want)
    bare = harp_nlp.walk_gait(replace(p, loads=[PointLoad(link=6, force=(0.0, 0.0, 0.0))]))
    plain = harp_nlp.walk_gait(replace(p, loads=()))
    assert [s.payload for s in bare.steps] == [s.payload for s in plain.steps]
