import dataclasses

import numpy as np
import pytest
import yaml

import harp_nlp
from harp_nlp import Problem, ProblemError, Robot, load_problem, shapes
from conftest import PROBLEM_FILES


def test_ships_the_papers_validation_shapes_and_table2():
    names = {p.stem for p in PROBLEM_FILES}
    assert {"straight", "horizontal_s", "vertical_s", "nonplanar", "straight_table2",
            "vertical_s_table2"} <= names
    for stem in ("straight_table2", "vertical_s_table2"):
        t = load_problem(PROBLEM_FILES[0].parent / f"{stem}.yaml").tensions
        assert t[1] == t[2] == t[0] + 5


def test_round_trip_through_yaml(shipped, tmp_path):
    again = load_problem(shipped.save(tmp_path / "p.yaml"))
    assert again.to_dict() == shipped.to_dict()
    unnamed = Problem(tensions=(5, 6, 7))                    # built in code, name ""
    assert load_problem(unnamed.save(tmp_path / "q.yaml")).to_dict() == unnamed.to_dict()
    np.testing.assert_array_equal(again.shape.phi, shipped.shape.phi)
    assert harp_nlp.solve(again).per_link == harp_nlp.solve(shipped).per_link


def test_empty_robot_section_is_the_papers_prototype():
    p = load_problem(PROBLEM_FILES[0].parent / "straight.yaml")
    assert p.robot == Robot()
    assert (p.robot.links, p.robot.link_length, p.robot.friction) == (20, 8.5e-3, 0.58)
    np.testing.assert_array_equal(p.robot.center_of_mass, [-4.25e-3, 0, 0])


def _write(tmp_path, data):
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(data))
    return f


def test_exponent_without_dot_is_a_number_and_direction_is_normalised(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text("shape: {straight: true}\ntensions: [10, 10, 10]\nrobot: {link_mass: 2e-3}\n"
                 "load: {direction: [0, 3, -4]}\n")
    p = load_problem(f)
    assert p.robot.link_mass == 2e-3
    assert p.load_direction == pytest.approx((0, 0.6, -0.8))
    assert p.name == "p"


@pytest.mark.parametrize("form, expect_phi, expect_theta", [
    ({"arc": {"bend_deg": 2, "direction_deg": 45}}, [2] * 4, [45] * 4),
    ({"s_curve": {"bend_deg": 3, "direction_deg": 90, "split": 1}}, [3, -3, -3, -3], [90] * 4),
    ({"helix": {"bend_deg": 3, "twist_deg": 18}}, [3] * 4, [0, 18, 36, 54]),
    ({"joints_deg": [[1, 2], [3, 4], [5, 6], [7, 8]]}, [1, 3, 5, 7], [2, 4, 6, 8]),
])
def test_shape_forms(tmp_path, form, expect_phi, expect_theta):
    p = load_problem(_write(tmp_path, {"robot": {"links": 4}, "shape": form, "tensions": [5, 5, 5]}))
    np.testing.assert_allclose(np.rad2deg(p.shape.phi), expect_phi)
    np.testing.assert_allclose(np.rad2deg(p.shape.theta), expect_theta)


def test_four_tendons_need_four_tensions():
    r = Robot(tendon_angles_deg=(0, 90, 180, 270))
    assert harp_nlp.solve(Problem(robot=r, tensions=(10, 10, 10, 10))).payload > 0
    with pytest.raises(ProblemError, match="expected 4 tensions"):
        Problem(robot=r, tensions=(10, 10, 10))


def test_code_built_problems_are_checked_like_files():
    with pytest.raises(ProblemError) as e:
        Robot(friction=-1)
    assert e.value.key == "robot.friction"
    with pytest.raises(ProblemError):
        Problem(shape=shapes.straight(5))                # robot has 20 links
    with pytest.raises(ProblemError):
        dataclasses.replace(Problem(), load_direction=(0, 0, 0))
