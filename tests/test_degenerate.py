"""Degenerate inputs with defined answers, solver failures, determinism."""
import json

import numpy as np
import pytest

import harp_nlp
from harp_nlp import (FAILED, LIFT_OFF, SLIPS_UNLOADED, SOLVED, UNBOUNDED, Options, Problem,
                      ProblemError, Robot, shapes, solve)
from harp_nlp.cli.main import main
from conftest import ROOT

NO_G = (0.0, 0.0, 0.0)


@pytest.mark.parametrize("method", ["nlp", "closed-form", "bisection"])
def test_zero_tension(method):
    # with gravity nothing holds the shape: every joint slips unloaded, payload 0 at link 1
    r = solve(Problem(tensions=(0.0, 0.0, 0.0)), method)
    assert r.payload == 0.0 and r.weakest_link == 1
    assert {l.status for l in r.links} == {SLIPS_UNLOADED}
    # without gravity the unloaded snake is in equilibrium, but any load makes it slip
    r = solve(Problem(tensions=(0.0, 0.0, 0.0), gravity=NO_G), method)
    assert r.bounded and r.payload == pytest.approx(0.0, abs=1e-9) and r.weakest_link == 1
    assert all(l.payload == pytest.approx(0.0, abs=1e-9) for l in r.links)
    # ... except a load pressing along the axis, which the bare joints hold without limit
    r = solve(Problem(tensions=(0.0, 0.0, 0.0), gravity=NO_G, load_direction=(-1, 0, 0)), method)
    assert not r.bounded and r.status == UNBOUNDED      # the snake's status, in its links' words


@pytest.mark.parametrize("method", ["nlp", "closed-form", "bisection"])
def test_axial_loads_press_unbounded_and_pull_to_lift_off(method):
    press = solve(Problem(tensions=(20.0,) * 3, load_direction=(-1, 0, 0), gravity=NO_G), method)
    assert not press.bounded and press.payload is None and {l.status for l in press.links} == {UNBOUNDED}
    for T in (20.0, 35.0):
        pull = solve(Problem(tensions=(T,) * 3, load_direction=(1, 0, 0), gravity=NO_G), method)
        assert pull.binding == LIFT_OFF
        assert all(abs(l.payload - 3 * T) <= 1e-6 for l in pull.links)   # exactly sum T


def test_joint_slipping_under_its_own_weight_names_the_links():
    heavy = Robot(link_mass=5e-3)
    r = solve(Problem(robot=heavy, tensions=(0.6, 0.6, 0.6)))
    slipping = [l.link for l in r.links if l.status == SLIPS_UNLOADED]
    assert r.payload == 0.0 and r.weakest_link == 1
    # the base joints carry the most weight: the slipping joints are the first ones
    assert slipping == list(range(1, len(slipping) + 1)) and 0 < len(slipping) < 20
    assert all(l.status == SOLVED and l.payload > 0 for l in r.links[len(slipping):])
    assert solve(Problem(robot=heavy, tensions=(0.6,) * 3), "closed-form").per_link == \
        pytest.approx(r.per_link, abs=1e-6)


def test_two_hundred_links():
    robot = Robot(links=200, link_length=1.7e-3, channel_length=1.0e-3)
    p = Problem(robot=robot, shape=shapes.helix(200, 0.5, 9.0), tensions=(30.0, 32.0, 34.0))
    a, c = solve(p), solve(p, "closed-form")
    assert a.status == c.status == SLIPS_UNLOADED and len(a.links) == 200   # link 1 slips under the weight
    np.testing.assert_allclose(a.per_link, c.per_link, rtol=1e-8, atol=1e-6)
    assert a.weakest_link == c.weakest_link


def test_max_bend_joint_limit():
    r = Robot(max_bend_deg=5.0)
    Problem(robot=r, shape=shapes.arc(20, 5.0))                       # at the limit: fine
    with pytest.raises(ProblemError, match=r"joint 1 bends 6 deg, beyond robot.max_bend_deg = 5"):
        Problem(robot=r, shape=shapes.s_curve(20, 6.0, 0, 10))
    with pytest.raises(ProblemError, match="max_bend_deg"):
        Robot(max_bend_deg=0)
    assert "max_bend_deg" not in Robot().to_dict() and Robot(max_bend_deg=5).to_dict()["max_bend_deg"] == 5


def test_max_bend_through_the_cli(tmp_path, capsys):
    f = tmp_path / "bent.yaml"
    f.write_text("robot: {max_bend_deg: 4}\nshape: {arc: {bend_deg: 4.5}}\ntensions: [10, 10, 10]\n")
    assert main(["solve", str(f)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"harp-nlp: error: {f}: shape: joint 1 bends 4.5 deg, beyond robot.max_bend_deg = 4")


def test_a_failed_solve_is_reported_per_link_and_never_as_a_payload():
    p = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml")
    r = solve(p, options=Options(max_iter=3))
    assert r.status == FAILED and r.payload is None and r.weakest_link is None
    assert all(l.status == FAILED and l.payload is None for l in r.links)
    assert {l.solver_status for l in r.links} == {"Maximum_Iterations_Exceeded"}
    assert r.to_dict()["payload"] is None


def test_two_runs_print_identical_output(capsys):
    outs = []
    for _ in range(2):
        assert main(["solve", str(ROOT / "problems" / "nonplanar.yaml"), "--json"]) == 0
        d = json.loads(capsys.readouterr().out)
        d.pop("time_s")
        outs.append(d)
    assert outs[0] == outs[1]
    for _ in range(2):
        assert main(["solve", str(ROOT / "problems" / "nonplanar.yaml"), "--method", "sweep",
                     "--json"]) == 0
    a, b = (json.loads(x) for x in capsys.readouterr().out.strip().splitlines())
    a.pop("time_s"), b.pop("time_s")
    assert a == b
