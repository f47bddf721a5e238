"""payload_batch over robots, and the compiled closed-form kernel against the numpy closed form."""
from dataclasses import replace

import numpy as np
import pytest

import harp_nlp
from harp_nlp import Problem, ProblemError, Robot, solve_batch, solve


def _random_params(rng, B, K):
    L = rng.uniform(6e-3, 12e-3, B)
    return {"friction": rng.uniform(0.2, 1.0, B), "contact_radius": rng.uniform(4e-3, 8e-3, B),
            "ring_radius": rng.uniform(3e-3, 6e-3, B), "tendon_radius": rng.uniform(3e-3, 6e-3, B),
            "channel_length": L * rng.uniform(0.3, 0.8, B), "link_length": L,
            "link_mass": rng.uniform(0.0, 3e-3, B),
            "tendon_angles_deg": np.arange(K) * 360.0 / K - 90.0 + rng.uniform(-15, 15, (B, K)),
            "com": np.c_[-L * rng.uniform(0.2, 0.8, B), rng.uniform(-1e-3, 1e-3, (B, 2))]}


@pytest.mark.parametrize("drop", [(), ("com",), ("com", "link_length", "friction")])
def test_payload_batch_over_robots_equals_one_robot_at_a_time(drop):
    rng = np.random.default_rng(90)
    base = Robot(links=9, tendon_angles_deg=(-90, 0, 90, 180))
    B, n, K = 30, base.links, base.tendons
    params = {k: v for k, v in _random_params(rng, B, K).items() if k not in drop}
    phi, theta = np.deg2rad(rng.uniform(-8, 8, (B, n))), rng.uniform(-np.pi, np.pi, (B, n))
    T = rng.uniform(5, 40, (B, K))
    u, g = rng.normal(size=(B, 3)), 9.81 * rng.normal(size=(B, 3))
    point = rng.uniform(-5e-3, 5e-3, (B, 3))
    out = solve_batch(base, phi, theta, T, u, gravity=g, load_point=point, chunk=7, params=params)
    for b in range(B):
        row = {k: (tuple(v[b]) if np.ndim(v) == 2 else float(v[b])) for k, v in params.items()}
        robot = replace(base, **row)
        single = solve_batch(robot, phi[b:b + 1], theta[b:b + 1], T[b], u[b], gravity=g[b],
                               load_point=point[b])
        np.testing.assert_allclose(out["per_link"][b], single["per_link"][0], rtol=1e-12, atol=0)
        assert out["weakest_link"][b] == single["weakest_link"][0]
        assert out["binding"][b] == single["binding"][0]
        if b < 3:       # and the problem-by-problem solve of that robot
            p = Problem(robot=robot, shape=harp_nlp.Shape(phi[b], theta[b], {}), tensions=tuple(T[b]),
                        load_direction=tuple(u[b]), gravity=tuple(g[b]), load_point=tuple(point[b]))
            np.testing.assert_allclose(out["per_link"][b], solve(p, "closed-form").per_link, rtol=1e-12)
    assert (out["payload"] > 0).sum() >= B // 2 and (out["payload"] == 0).any()   # holding and slipping
    shared = solve_batch(base, phi, theta, T, u, gravity=g, load_point=point)     # params matter
    assert not np.allclose(shared["per_link"], out["per_link"], rtol=1e-3)


def test_payload_batch_params_are_checked_as_the_robot_is():
    base, B = Robot(links=3), 4
    phi, theta, T, u = np.zeros((B, 3)), np.zeros((B, 3)), np.full(3, 20.0), (0, 0, -1)
    run = lambda **p: solve_batch(base, phi, theta, T, u, params=p)  # noqa: E731
    cases = [({"friction": [0.5, -0.1, 0.5, 0.5]}, "params.friction[1]", "must be > 0"),
             ({"friction": [0.5, np.nan, 0.5, 0.5]}, "params.friction[1]", "must be finite"),
             ({"friction": [0.5, 0.5]}, "params.friction", "expected shape (4,)"),
             ({"frction": [0.5] * 4}, "params.frction", "did you mean 'friction'"),
             ({"link_mass": [0, 0, -1e-3, 0]}, "params.link_mass[2]", "must be >= 0"),
             ({"ring_radius": [1e-3, 1e-3, 1e-3, 1e-12]}, "params.ring_radius[3]", "at least 1e-09 m"),
             ({"channel_length": [1e-3, 1e-3, 9e-3, 1e-3]}, "params.channel_length[2]", "must be < link_length"),
             ({"link_length": [1e-2, 5e-3, 1e-2, 1e-2]}, "params.link_length[1]", "must be < link_length"),
             ({"tendon_angles_deg": [[0, 120, 240]] * 3 + [[0, 360, 240]]}, "params.tendon_angles_deg[3]",
              "two tendons at the same angle"),
             ({"com": np.zeros((4, 2))}, "params.com", "expected shape (4, 3)"),
             ({"contact_radius": [1e-2, 1e13, 1e-2, 1e-2]}, "params.contact_radius[1]", "magnitude beyond")]
    for params, key, message in cases:
        with pytest.raises(ProblemError) as e:
            run(**params)
        assert e.value.key == key and message in e.value.message, (params, str(e.value))
        assert "\n" not in str(e.value)


def test_payload_batch_inputs_are_checked_as_a_problem_is():
    base = Robot(links=20)
    phi, theta = np.zeros((2, 20)), np.zeros((2, 20))
    T, u = np.full(3, 20.0), (0, 0, -1)
    bad_phi = phi.copy()
    bad_phi[1, 4] = np.nan
    cases = [(dict(phi=bad_phi), "phi[1][4]", "must be finite"),
             (dict(phi=np.zeros((2, 7))), "phi", "robot.links = 20"),
             (dict(theta=np.zeros((2, 7))), "theta", "broadcasts"),
             (dict(directions=np.zeros(3)), "directions[0]", "zero vector"),
             (dict(tensions=[20, -1, 20]), "tensions[0][1]", "must be >= 0"),
             (dict(tensions=[20, 20]), "tensions", "broadcasts"),
             (dict(gravity=[0, np.inf, 0]), "gravity[0][1]", "must be finite"),
             (dict(load_point="x"), "load_point", "expected an array of numbers")]
    for change, key, message in cases:
        args = dict(phi=phi, theta=theta, tensions=T, directions=u) | change
        with pytest.raises(ProblemError) as e:
            solve_batch(base, **args)
        assert e.value.key == key and message in e.value.message, (change, str(e.value))
    limited = Robot(links=20, max_bend_deg=5.0)
    with pytest.raises(ProblemError, match="beyond robot.max_bend_deg"):
        solve_batch(limited, np.full((2, 20), np.deg2rad(6)), theta, T, u)


# -- the compiled kernel against the numpy closed form ----------------------------------------
import os
import shutil
import subprocess
import sys
import sysconfig

from harp_nlp import BINDINGS, SLIPS_UNLOADED, UNBOUNDED
from harp_nlp.model.batch import robot_batch
from harp_nlp.model.wrench import joint_wrenches
from harp_nlp.options import Options
from harp_nlp.solvers import closed_form as cf, kernel
from conftest import ROOT


def _random_batch(rng, B, n=20):
    """B random snakes (robots, shapes, loads) of five kinds: scenario-like; axial loads
    (unbounded, or pulled to lift-off); heavy links on slack tendons (slipping unloaded);
    large bends and far load points (contact near the rim); scaled forces, lengths and levers."""
    base = Robot(links=n)
    kind = np.arange(B) % 5
    p = _random_params(rng, B, 3)
    bend = np.where(kind == 3, 30.0, np.where(kind == 1, 1.0, 8.0))[:, None]
    phi = np.deg2rad(rng.uniform(-1, 1, (B, n)) * bend)
    theta = rng.uniform(-np.pi, np.pi, (B, n))
    T = rng.uniform(5, 40, (B, 3))
    T[kind == 2] = rng.uniform(0.2, 2.0, ((kind == 2).sum(), 3))
    p["link_mass"][kind == 2] = rng.uniform(5e-3, 2e-2, (kind == 2).sum())
    u = rng.normal(size=(B, 3))
    u[kind == 1] = np.c_[rng.choice([-1.0, 1.0], (kind == 1).sum()), rng.normal(0, 1e-3, ((kind == 1).sum(), 2))]
    g = 9.81 * rng.normal(size=(B, 3))
    g[kind == 1] = 0.0
    point = rng.uniform(-5e-3, 5e-3, (B, 3))
    point[kind == 3] *= 10.0
    s = kind == 4                                  # forces x 10^a, lengths x 10^b, levers to 1 km
    force, length = 10.0 ** rng.integers(-6, 7, s.sum()), 10.0 ** rng.integers(-3, 4, s.sum())
    T[s] *= force[:, None]
    p["link_mass"][s] *= force
    for k in ("contact_radius", "ring_radius", "tendon_radius", "channel_length", "link_length"):
        p[k][s] *= length
    p["com"][s] *= length[:, None]
    point[s] = point[s] * length[:, None] + np.c_[rng.choice([0.0, 1e3], s.sum()), np.zeros((s.sum(), 2))]
    return base, p, (phi, theta, T, u, g, point)


def _close(a, b, rtol):
    a, b = np.asarray(a), np.asarray(b)
    assert np.array_equal(np.isinf(a), np.isinf(b)) and np.array_equal(a == 0, b == 0)
    m = np.isfinite(a) & (a != 0)
    rel = np.abs(a[m] - b[m]) / np.abs(b[m])
    assert rel.max(initial=0) <= rtol, (rel.max(), np.flatnonzero(m)[np.argmax(rel)])


def test_the_kernel_is_built_wherever_there_is_a_compiler():
    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    assert kernel.available() == (shutil.which(cc) is not None)
    assert kernel.PATH == ("compiled" if kernel.available() else "numpy")


def test_kernel_payloads_equal_the_numpy_closed_form_on_100000_random_joints():
    rng = np.random.default_rng(91)
    base, params, args = _random_batch(rng, 5000)
    robots = robot_batch(base, params, 5000)
    w = joint_wrenches(robots, *args[:3], args[3] / np.linalg.norm(args[3], axis=1, keepdims=True), *args[4:])
    contact = cf.JointContact.of(robots, w.F0.shape[:-1])
    fast, ok_fast = cf.first_slip(w, contact)
    ref, ok_ref = cf.numpy_first_slip(w, contact)
    assert fast.size == 100_000
    _close(fast, ref, 1e-10)
    assert np.array_equal(ok_fast, ok_ref)
    _, flags = kernel.joints(w, contact, Options().load_cap)
    flagged = (flags & kernel.FLAG_NUMPY) != 0
    kind = np.arange(5000) % 5
    # the kernel does nearly every joint itself: all but the quartics with widely spread roots
    # (nearly axial loads, kind 1; levers of 1 km, kind 4), which are the companion matrix's
    assert flagged[np.isin(kind, (0, 2, 3))].mean() < 0.002 and flagged.mean() < 0.1
    done = ~flagged
    assert np.isinf(ref[done]).sum() > 1000 and (ref[done] == 0).sum() > 1000 and (ref[done] > 0).sum() > 50_000


def test_kernel_batch_equals_the_numpy_batch_over_robots(monkeypatch):
    rng = np.random.default_rng(92)
    base, params, args = _random_batch(rng, 1500)
    fast = solve_batch(base, *args[:4], gravity=args[4], load_point=args[5], params=params, chunk=97)
    monkeypatch.setattr(kernel, "_lib", None)
    ref = solve_batch(base, *args[:4], gravity=args[4], load_point=args[5], params=params, chunk=97)
    _close(fast["per_link"], ref["per_link"], 1e-10)
    assert np.array_equal(fast["weakest_link"], ref["weakest_link"])
    assert list(fast["binding"]) == list(ref["binding"]) and set(ref["binding"]) == set(BINDINGS) | {""}


def test_kernel_wrenches_and_polynomials_are_the_numpy_ones():
    rng = np.random.default_rng(93)
    base, params, args = _random_batch(rng, 200)
    robots = robot_batch(base, params, 200)
    u = args[3] / np.linalg.norm(args[3], axis=1, keepdims=True)
    w = joint_wrenches(robots, *args[:3], u, *args[4:])
    W = kernel.snakes(kernel.robot_rows(robots), *args[:3], u, *args[4:], 1e3, wrenches=True)[3]
    size = w.reference[..., None]
    for k, a in enumerate((w.F0, w.F1, w.M0 / robots.contact_radius[:, None, None], w.M1)):
        got = W[..., 3 * k:3 * k + 3] / (robots.contact_radius[:, None, None] if k == 2 else 1.0)
        scale = size if k in (0, 2) else np.abs(a).max(axis=-1, keepdims=True)
        np.testing.assert_allclose(got / scale, a / scale, rtol=0, atol=1e-13)
    np.testing.assert_allclose(W[..., 12:21].reshape(w.frame.shape), w.frame, rtol=0, atol=1e-14)
    np.testing.assert_allclose(W[..., 21], w.reference, rtol=1e-13)
    contact = cf.JointContact.of(robots, w.F0.shape[:-1])
    got = kernel.polynomials(w, contact, 1e3)
    poly = cf.Polynomials(w, contact, 1e3)
    parts = [poly.scale[..., None], poly.load[..., None], poly.cap[..., None], poly.FF, poly.MM, poly.FM,
             poly.force, poly.torsion_pos, poly.torsion_neg, poly.Fe, poly.Me, poly.X, poly.near_rim]
    ref = np.concatenate([np.broadcast_to(a, w.F0.shape[:-1] + a.shape[-1:]) for a in parts], -1).reshape(-1, 33)
    np.testing.assert_allclose(got[:, :3], ref[:, :3], rtol=1e-14)
    for lo, hi in ((3, 12), (12, 17), (17, 23), (23, 27), (27, 30), (30, 33)):   # each polynomial
        scale = np.abs(ref[:, lo:hi]).max(axis=1, keepdims=True)
        np.testing.assert_allclose(got[:, lo:hi] / scale, ref[:, lo:hi] / scale, rtol=0, atol=1e-13)


def test_kernel_batch_equals_the_nlp_link_by_link_on_the_shipped_problems(shipped):
    p = shipped
    out = solve_batch(p.robot, p.shape.phi, p.shape.theta, p.tensions, p.load_direction, p.gravity,
                        p.load_point)
    nlp = solve(p, "nlp")
    np.testing.assert_allclose(out["per_link"][0], nlp.per_link, rtol=1e-9)
    assert out["weakest_link"][0] == nlp.weakest_link and out["binding"][0] == nlp.binding
    statuses = [UNBOUNDED if np.isinf(x) else l.status for x, l in zip(out["per_link"][0], nlp.links)]
    assert statuses == [l.status for l in nlp.links] and SLIPS_UNLOADED not in statuses


def test_without_the_kernel_the_numpy_code_answers(tmp_path):
    code = ("import harp_nlp; from harp_nlp.solvers import kernel; "
            "r = harp_nlp.solve(harp_nlp.load_problem('problems/straight.yaml'), 'closed-form'); "
            "print(kernel.PATH, repr(r.payload))")
    env = dict(os.environ, HARP_NLP_KERNEL="0")
    off = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, check=True)
    on = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    (path_off, p_off), (path_on, p_on) = off.stdout.split(), on.stdout.split()
    assert (path_off, path_on) == ("numpy", "compiled")
    assert float(p_on) == pytest.approx(float(p_off), rel=1e-12)


def test_bench_reports_the_path_the_bound_and_one_snake_per_call():
    from harp_nlp.studies import bench

    b = bench.bench_batch(snakes=20, repeat=2)
    assert b["path"] == "compiled" and b["snakes"] == 20
    bound = b["scalar_bound"]
    assert bound["joints_per_s"] > 0 and 0 < b["fraction_of_bound"] < 1   # a bound: never reached
    # the bound is the count of work at the measured rates
    w = bench.JOINT_WORK
    t = max(w["flops"] / bound["flops_per_s"], w["sqrt"] / bound["sqrt_per_s"] + w["div"] / bound["div_per_s"])
    assert bound["joints_per_s"] == pytest.approx(1 / (t + w["sincos"] / bound["sincos_per_s"]))
    one = b["single_snake"]
    assert one["calls"] == 1000 and 0 < one["min_s"] <= one["median_s"]
    assert "of this core's scalar bound" in bench.table({"machine": bench.machine(), "problems": [], "batch": b})
