import numpy as np
import pytest

from harp_nlp import Robot, shapes
from harp_nlp.model.kinematics import joint_rotations, link_frames, rot_y, tendon_points
from reference import frames


def test_straight_tip_at_n_times_L():
    n, L = 20, 8.5e-3
    R, O = link_frames(np.zeros(n), np.zeros(n), L)
    np.testing.assert_allclose(O[-1], [n * L, 0, 0], atol=1e-15)
    np.testing.assert_allclose(R[-1], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(O[:, 0], L * np.arange(n + 1), atol=1e-15)


@pytest.mark.parametrize("theta_deg", [0.0, 37.0, 90.0, -120.0])
def test_planar_arc_turns_tip_by_n_phi(theta_deg):
    n, phi = 17, np.deg2rad(4.0)
    s = shapes.arc(n, 4.0, theta_deg)
    R, _ = link_frames(s.phi, s.theta, 1e-2)
    # about the bending axis Rx(theta) y, the tip turns by n * phi
    expected = joint_rotations(np.array(n * phi), np.array(np.deg2rad(theta_deg)))
    np.testing.assert_allclose(R[-1], expected, atol=1e-13)
    angle = np.arccos(np.clip((np.trace(R[-1]) - 1) / 2, -1, 1))
    assert angle == pytest.approx(n * phi, abs=1e-12)


def test_theta_zero_bends_in_xz_and_ninety_in_xy():
    n, L = 10, 1e-2
    _, O0 = link_frames(np.full(n, 0.1), np.zeros(n), L)
    _, O90 = link_frames(np.full(n, 0.1), np.full(n, np.pi / 2), L)
    assert np.abs(O0[:, 1]).max() < 1e-15 and O0[-1, 2] < -1e-3       # x-z plane, +phi toward -z
    assert np.abs(O90[:, 2]).max() < 1e-15 and O90[-1, 1] > 1e-3      # x-y plane, toward +y


def test_prefix_scan_matches_sequential_product():
    rng = np.random.default_rng(3)
    for n in (1, 2, 3, 7, 20, 33):
        phi, theta = rng.uniform(-0.3, 0.3, n), rng.uniform(-3, 3, n)
        R, O = link_frames(phi, theta, 8.5e-3)
        ref = frames(phi, theta, 8.5e-3)
        np.testing.assert_allclose(R, [T[:3, :3] for T in ref], atol=1e-13)
        np.testing.assert_allclose(O, [T[:3, 3] for T in ref], atol=1e-15)


def test_batched_frames_equal_one_by_one():
    rng = np.random.default_rng(4)
    phi, theta = rng.uniform(-0.2, 0.2, (5, 2, 9)), rng.uniform(-3, 3, (5, 2, 9))
    R, O = link_frames(phi, theta, 1e-2)
    for idx in np.ndindex(5, 2):
        r1, o1 = link_frames(phi[idx], theta[idx], 1e-2)
        np.testing.assert_array_equal(R[idx], r1)
        np.testing.assert_array_equal(O[idx], o1)


def test_tendon_points_eq1():
    entry, exit_ = tendon_points(Robot())
    r = 4.95e-3
    np.testing.assert_allclose(entry, [[0, 0, -r], [0, r * np.sqrt(3) / 2, r / 2],
                                       [0, -r * np.sqrt(3) / 2, r / 2]], atol=1e-18)
    np.testing.assert_allclose(exit_ - entry, np.tile([6e-3, 0, 0], (3, 1)), atol=1e-18)
    # eq. (1): a_k = (4k - 7) pi / 6
    k = np.arange(1, 4)
    np.testing.assert_allclose(Robot().tendon_angles, (4 * k - 7) * np.pi / 6)


def test_rotation_is_orthonormal():
    R = rot_y(np.linspace(-3, 3, 7))
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-15)
