"""payload_batch over robots, and the compiled closed-form kernel against the numpy closed form."""
from dataclasses import replace

import numpy as np
import pytest

import harp_nlp
from harp_nlp import Problem, ProblemError, Robot, payload_batch, solve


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
    out = payload_batch(base, phi, theta, T, u, gravity=g, load_point=point, chunk=7, params=params)
    for b in range(B):
        row = {k: (tuple(v[b]) if np.ndim(v) == 2 else float(v[b])) for k, v in params.items()}
        robot = replace(base, **row)
        single = payload_batch(robot, phi[b:b + 1], theta[b:b + 1], T[b], u[b], gravity=g[b],
                               load_point=point[b])
        np.testing.assert_allclose(out["per_link"][b], single["per_link"][0], rtol=1e-12, atol=0)
        assert out["weakest_link"][b] == single["weakest_link"][0]
        assert out["binding"][b] == single["binding"][0]
        if b < 3:       # and the problem-by-problem solve of that robot
            p = Problem(robot=robot, shape=harp_nlp.Shape(phi[b], theta[b], {}), tensions=tuple(T[b]),
                        load_direction=tuple(u[b]), gravity=tuple(g[b]), load_point=tuple(point[b]))
            np.testing.assert_allclose(out["per_link"][b], solve(p, "closed-form").per_link, rtol=1e-12)
    assert (out["payload"] > 0).sum() >= B // 2 and (out["payload"] == 0).any()   # holding and slipping
    shared = payload_batch(base, phi, theta, T, u, gravity=g, load_point=point)     # params matter
    assert not np.allclose(shared["per_link"], out["per_link"], rtol=1e-3)


def test_payload_batch_params_are_checked_as_the_robot_is():
    base, B = Robot(links=3), 4
    phi, theta, T, u = np.zeros((B, 3)), np.zeros((B, 3)), np.full(3, 20.0), (0, 0, -1)
    run = lambda **p: payload_batch(base, phi, theta, T, u, params=p)  # noqa: E731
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
            payload_batch(base, **args)
        assert e.value.key == key and message in e.value.message, (change, str(e.value))
    limited = Robot(links=20, max_bend_deg=5.0)
    with pytest.raises(ProblemError, match="beyond robot.max_bend_deg"):
        payload_batch(limited, np.full((2, 20), np.deg2rad(6)), theta, T, u)
