"""The shot's BVH file (core.bvh_write) read back by core's own reader (core.bvh)."""

import numpy as np
import pytest

from core.body import JOINTS, view_angle, view_rotation, yaw_matrices
from core.bvh import forward_kinematics, parse_bvh
from core.bvh_write import _matrices, _quaternions, bvh_text, fill_missing, zxy_degrees
from core.skeleton import Skeleton, bone_lengths
from tests.postures import random_postures


def rotations(n, seed=0):
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return _matrices(q / np.linalg.norm(q, axis=1, keepdims=True))


def read_back(text):
    motion = parse_bvh(text, "shot.bvh")
    return motion, forward_kinematics(motion)[:, [motion.names.index(n) for n in JOINTS]]


def shot(frames=10, seed=2):
    """Postures of one skeleton, in the camera frames of several views."""
    postures = random_postures(frames, seed=seed)
    postures = np.array([p @ view_rotation(view_angle(1 + t % 8) + 0.1 * t).T for t, p in enumerate(postures)])
    skeleton = Skeleton.fit(postures, np.median(bone_lengths(postures), axis=0))
    return skeleton, skeleton.rebuild(skeleton.pose(postures))


def test_zxy_angles_compose_back_to_the_rotation():
    r = rotations(200)
    r[0] = np.array([[0, -1, 0], [0, 0, -1], [1, 0, 0]], dtype=float)     # x at 90 degrees: gimbal lock
    z, x, y = np.radians(zxy_degrees(r)).T

    def turn(axis, a):
        return np.array([_matrices(np.array([[np.cos(t / 2), *(np.sin(t / 2) * np.eye(3)[axis])]]))[0] for t in a])
    np.testing.assert_allclose(turn(2, z) @ turn(0, x) @ turn(1, y), r, atol=1e-9)


def test_quaternions_round_trip():
    r = rotations(100, seed=1)
    np.testing.assert_allclose(_matrices(_quaternions(r)), r, atol=1e-12)


def test_the_joints_read_back_exactly_with_the_shots_lengths():
    skeleton, joints = shot()
    motion, got = read_back(bvh_text(skeleton, joints, np.ones(len(joints), bool), fps=30.0))
    np.testing.assert_allclose(got, joints, atol=1e-7)
    assert motion.names[0] == "pelvis" and len(motion.channels[0]) == 6
    assert all(c == ("Zrotation", "Xrotation", "Yrotation") for c in motion.channels[1:] if c)
    assert np.isclose(motion.frame_time, 1 / 30.0)
    np.testing.assert_allclose(got[:, 0], 0.0, atol=1e-12)                # the pelvis at the origin


def test_a_missing_frame_is_slerped_between_its_neighbours_and_the_ends_copy_theirs():
    skeleton, joints = shot(frames=1)
    # the posture turning about the vertical: a missing frame halfway between two is the halfway turn
    turns = np.array([0.0, 0.2, 0.4, 0.6, 1.0, 1.2])
    frames = np.einsum("fab,jb->fja", yaw_matrices(turns), joints[0])
    have = np.array([False, True, False, True, True, False])
    _, got = read_back(bvh_text(skeleton, frames, have, fps=25.0))
    np.testing.assert_allclose(got[have], frames[have], atol=1e-7)
    np.testing.assert_allclose(got[2], frames[2], atol=1e-7)             # 0.4 between 0.2 and 0.6
    np.testing.assert_allclose(got[0], frames[1], atol=1e-7)             # the first copies the next
    np.testing.assert_allclose(got[5], frames[4], atol=1e-7)             # the last copies the previous
    lengths = bone_lengths(got)
    np.testing.assert_allclose(lengths, np.broadcast_to(skeleton.lengths, lengths.shape), rtol=1e-7)


def test_fill_missing_keeps_what_it_has():
    r = rotations(5, seed=4)
    have = np.array([True, False, False, True, True])
    out = fill_missing(r, have)
    np.testing.assert_array_equal(out[have], r[have])
    np.testing.assert_allclose(out @ np.swapaxes(out, 1, 2), np.broadcast_to(np.eye(3), (5, 3, 3)), atol=1e-12)


def test_a_shot_without_postures_is_refused():
    skeleton, joints = shot(frames=2)
    with pytest.raises(ValueError):
        bvh_text(skeleton, joints, np.zeros(2, bool), fps=30.0)
