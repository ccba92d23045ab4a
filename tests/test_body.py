"""The body model and camera frame of CONTRACT §1-2."""

import math

import numpy as np
from hypothesis import given, strategies as st

from core.body import (JOINT_INDEX as J, MIRROR_JOINT, facing, image_angle, mirror, normalise_facing,
                       pixels_to_plane, plane_to_pixels, view_angle, view_rotation, yaw_matrices)
from tests.postures import random_postures

finite = st.floats(-1e3, 1e3, allow_nan=False)


def test_left_profile_at_k3():
    # a person facing +Z seen from k = 3 faces image-left (CONTRACT §2)
    forward = np.array([0.0, 0.0, 1.0])
    assert np.allclose(view_rotation(view_angle(3)) @ forward, [-1.0, 0.0, 0.0])
    # k = 7: faces image-right; k = 1: faces the camera; k = 5: away
    assert np.allclose(view_rotation(view_angle(7)) @ forward, [1.0, 0.0, 0.0])
    assert np.allclose(view_rotation(view_angle(1)) @ forward, [0.0, 0.0, 1.0])
    assert np.allclose(view_rotation(view_angle(5)) @ forward, [0.0, 0.0, -1.0])


def test_k2_shows_the_left_side_nearer():
    left = np.array([1.0, 0.0, 0.0])
    assert (view_rotation(view_angle(2)) @ left)[2] > 0  # the left side comes toward the camera


@given(st.floats(-10, 10), finite, finite, finite)
def test_camera_frame_formula(theta, x, y, z):
    xr, yr, zr = view_rotation(theta) @ np.array([x, y, z])
    assert math.isclose(xr, x * math.cos(theta) - z * math.sin(theta), abs_tol=1e-9)
    assert yr == y
    assert math.isclose(zr, x * math.sin(theta) + z * math.cos(theta), abs_tol=1e-9)
    r = view_rotation(theta)
    assert np.allclose(r @ r.T, np.eye(3)) and math.isclose(np.linalg.det(r), 1.0)
    assert np.allclose(np.cross(r[1], r[2]), r[0])  # x_c = y_c x z_c


@given(finite, finite)
def test_eq1_against_atan2(x, y):
    if x == 0 and y == 0:
        return
    a = float(image_angle(np.array([x, y])))
    # the paper's Eq. (1)
    r = math.hypot(x, y)
    eq1 = math.acos(max(-1.0, min(1.0, x / r)))
    eq1 = eq1 if y >= 0 else 2 * math.pi - eq1
    assert 0 <= a < 2 * math.pi
    # acos loses about sqrt(machine epsilon) near 0 and pi: atan2 is the accurate form of Eq. (1)
    assert abs((a - eq1 + math.pi) % (2 * math.pi) - math.pi) < 1e-6


def test_pixel_angle_convention():
    # a segment pointing up the image (v decreasing) has alpha = 90 degrees
    d = pixels_to_plane(np.array([500.0, 400.0])) - pixels_to_plane(np.array([500.0, 500.0]))
    assert math.isclose(float(image_angle(d)), math.pi / 2)
    assert np.allclose(plane_to_pixels(pixels_to_plane([[3.0, 4.0]])), [[3.0, 4.0]])


@given(st.floats(-math.pi, math.pi))
def test_normalise_facing(angle):
    p = random_postures(1, seed=3)[0] + [0.3, 1.0, -2.0]
    turned = p @ yaw_matrices(np.array(angle)).T
    n = normalise_facing(turned)
    assert np.allclose(n[J["pelvis"]], 0)
    assert np.allclose(facing(n), [0, 0, 1], atol=1e-9)
    assert np.allclose(n, normalise_facing(p), atol=1e-9)


def test_facing_is_plus_z_when_left_is_plus_x():
    p = random_postures(1, seed=4)[0]
    n = normalise_facing(p)
    assert (n[J["left_hip"]] - n[J["right_hip"]])[0] > 0


def test_mirror_swaps_sides():
    p = normalise_facing(random_postures(1, seed=5)[0])
    m = mirror(p)
    assert np.allclose(m[J["left_wrist"]], p[J["right_wrist"]] * [-1, 1, 1])
    assert np.allclose(mirror(m), p)
    assert (MIRROR_JOINT[MIRROR_JOINT] == np.arange(14)).all()
    assert np.allclose(facing(m), [0, 0, 1], atol=1e-9)
