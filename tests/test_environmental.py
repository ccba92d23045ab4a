"""The environmental constraint (Sec. 3.2.2): one floor rule for the core and the add-on."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from core.body import JOINT_INDEX as J
from core.environmental import (CONTACT, MAX_SHIFT_PX, feet_on_floor, floor_targets, fulcrum_side, knee_turn,
                                leg_length, two_bone_ik, with_targets)
from core.limits import KNEE_FLEXION, knee_flexion, within_limits
from tests.postures import random_postures

SIDES = ("left", "right")
LEG = ("hip", "knee", "ankle")


def _down(angle_deg):
    """A unit direction down, turned forward (+Z, where the posture faces) by angle_deg."""
    a = math.radians(angle_deg)
    return np.array([0.0, -math.cos(a), math.sin(a)])


def standing(thigh=0.44, shank=0.42):
    """Standing straight, facing +Z, pelvis at the origin (tests.postures' proportions)."""
    p = np.zeros((14, 3))
    p[J["neck"]] = [0.0, 0.5, 0.0]
    for side, x in (("left", 1.0), ("right", -1.0)):
        p[J[f"{side}_shoulder"]] = [0.18 * x, 0.47, 0.0]
        p[J[f"{side}_elbow"]] = [0.2 * x, 0.17, 0.0]
        p[J[f"{side}_wrist"]] = [0.2 * x, -0.09, 0.02]
        p[J[f"{side}_hip"]] = [0.1 * x, -0.02, 0.0]
        p[J[f"{side}_knee"]] = p[J[f"{side}_hip"]] + thigh * _down(0)
        p[J[f"{side}_ankle"]] = p[J[f"{side}_knee"]] + shank * _down(0)
    return p


def bend(p, side, thigh_deg, shank_deg):
    """The leg's thigh and shank turned forward from hanging straight down by these angles."""
    p = p.copy()
    hip, knee, ankle = (J[f"{side}_{n}"] for n in LEG)
    l1, l2 = np.linalg.norm(p[knee] - p[hip]), np.linalg.norm(p[ankle] - p[knee])
    p[knee] = p[hip] + l1 * _down(thigh_deg)
    p[ankle] = p[knee] + l2 * _down(shank_deg)
    return p


def ankle_height(p, side, up=(0.0, 1.0, 0.0)):
    return float(np.dot(p[J[f"{side}_ankle"]], up))


def check_legs(joints, out, targets):
    """What every rule keeps: the hips and everything above them, the leg lengths, raised legs."""
    legs = [J[f"{s}_{n}"] for s in SIDES for n in ("knee", "ankle")]
    rest = [i for i in range(14) if i not in legs]
    assert np.array_equal(out[rest], joints[rest])
    for s in SIDES:
        hip, knee, ankle = (J[f"{s}_{n}"] for n in LEG)
        for a, b in ((hip, knee), (knee, ankle)):
            assert math.isclose(np.linalg.norm(out[b] - out[a]), np.linalg.norm(joints[b] - joints[a]), rel_tol=1e-9)
        if s in targets.raised:
            assert np.array_equal(out[[knee, ankle]], joints[[knee, ankle]])


# ------------------------------------------------------------------ Posture's contact rule

@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_contact_feet_go_to_the_floor_within_the_knee_limits(seed):
    joints = random_postures(1, seed=seed)[0]
    targets = floor_targets(joints)
    out = with_targets(joints, targets)
    check_legs(joints, out, targets)
    heights = {s: ankle_height(joints, s) for s in SIDES}
    lowest = min(heights.values())
    # the stated rule: within CONTACT of the leg's length above the lowest ankle
    assert targets.contact == tuple(s for s in SIDES if heights[s] - lowest <= CONTACT * leg_length(joints, s))
    assert min(heights, key=heights.get) in targets.contact
    lo, hi = KNEE_FLEXION
    for s in targets.contact:
        assert ankle_height(out, s) == pytest.approx(targets.height, abs=1e-9)
        assert lo <= knee_flexion(out, s) <= hi
        assert np.allclose(targets.legs[s].ankle, out[J[f"{s}_ankle"]])


def test_a_raised_foot_stays():
    kick = bend(standing(), "right", 70, 20)            # thigh forward and up, shank hanging forward
    assert within_limits(kick)
    targets = floor_targets(kick)
    assert targets.contact == ("left",) and targets.raised == ("right",)
    out = with_targets(kick, targets)
    check_legs(kick, out, targets)
    assert np.allclose(out, kick, atol=1e-7)            # the standing leg is on the floor already
    assert targets.height == ankle_height(kick, "left")


@pytest.mark.parametrize("share, contact", [(0.5 * CONTACT, ("left", "right")), (2.0 * CONTACT, ("left",))])
def test_contact_is_a_share_of_the_leg_above_the_lowest_ankle(share, contact):
    joints = standing()
    length = leg_length(joints, "right")
    # the right foot lifted by bending the knee back: the ankle rises by `share` of the leg
    for knee_deg in np.linspace(0, 120, 24001):
        lifted = bend(joints, "right", 0, -knee_deg)
        if ankle_height(lifted, "right") - ankle_height(joints, "left") >= share * length:
            break
    assert within_limits(lifted)
    targets = floor_targets(lifted)
    assert targets.contact == contact
    out = with_targets(lifted, targets)
    check_legs(lifted, out, targets)
    assert ankle_height(out, "left") == pytest.approx(targets.height, abs=1e-9)


def test_standing_straight_is_accepted():
    """Both legs straight, one hip 8 mm higher: the floor through the lower ankle is out of the
    other's reach, so the floor is where the higher straight leg reaches and the other foot rises."""
    joints = standing()
    for n in LEG:
        joints[J[f"right_{n}"], 1] += 0.008
    targets = floor_targets(joints)
    assert targets.contact == SIDES
    out = with_targets(joints, targets)
    check_legs(joints, out, targets)
    for s in SIDES:
        assert ankle_height(out, s) == pytest.approx(targets.height, abs=1e-9)
        assert targets.legs[s].within_limits
    assert targets.height == pytest.approx(ankle_height(joints, "right"), abs=1e-3)
    assert ankle_height(joints, "left") < targets.height            # above the lower ankle
    assert np.allclose(out[J["right_ankle"]], joints[J["right_ankle"]], atol=1e-3)


def test_a_knee_that_would_hyperextend_turns_within_its_limits():
    # the right knee slightly hyperextended (valid); the left foot a little higher (bent knee): the
    # floor between them shortens the right leg, which in its own bend plane would hyperextend more
    joints = bend(bend(standing(), "right", 0, 8), "left", 15, -20)
    assert knee_flexion(joints, "right") == pytest.approx(-8, abs=0.1) and within_limits(joints)
    targets = floor_targets(joints)
    assert targets.contact == SIDES
    right = targets.legs["right"]
    hip, knee, ankle = (joints[J[f"right_{n}"]] for n in LEG)
    kept_plane = joints.copy()
    kept_plane[[J["right_knee"], J["right_ankle"]]] = two_bone_ik(hip, knee, ankle, right.ankle, np.array([0, 0, 1.0]))
    assert knee_flexion(kept_plane, "right") < KNEE_FLEXION[0]          # the bend plane would break it
    out = with_targets(joints, targets)
    assert right.within_limits and within_limits(out)
    assert KNEE_FLEXION[0] <= knee_flexion(out, "right") <= KNEE_FLEXION[1]


# ------------------------------------------------------------------ the image

@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_a_level_camera_moves_ankles_only_up_or_down(seed):
    """Orthographic and level: an ankle keeps its image x and its depth, and moves in the image by
    no more than its height above or below the floor."""
    joints = random_postures(1, seed=seed)[0]
    targets = floor_targets(joints)
    for s, leg in targets.legs.items():
        a = joints[J[f"{s}_ankle"]]
        assert leg.ankle[[0, 2]] == pytest.approx(a[[0, 2]], abs=1e-9)
        assert abs(leg.ankle[1] - a[1]) == pytest.approx(abs(a[1] - targets.height), abs=1e-9)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), pixels_per_metre=st.floats(100.0, 2000.0))
def test_no_ankle_moves_more_than_the_image_budget(seed, pixels_per_metre):
    """With the pixel size known, a contact ankle moves at most MAX_SHIFT_PX in the image; one
    that would move more is left raised (the lowest always touches the floor)."""
    joints = random_postures(1, seed=seed)[0]
    targets = floor_targets(joints, pixel=1.0 / pixels_per_metre)
    heights = {s: ankle_height(joints, s) for s in SIDES}
    assert min(heights, key=heights.get) in targets.contact
    for s, leg in targets.legs.items():
        assert np.linalg.norm(leg.ankle[:2] - joints[J[f"{s}_ankle"], :2]) * pixels_per_metre <= MAX_SHIFT_PX + 1e-9
    both = floor_targets(joints)
    assert set(targets.contact) <= set(both.contact)


def test_ankles_further_apart_than_the_budget_leave_the_higher_raised():
    joints = bend(standing(), "left", 15, -20)                  # the left ankle 4 cm up
    rise = ankle_height(joints, "left") - ankle_height(joints, "right")
    assert floor_targets(joints, pixel=rise / (1.5 * MAX_SHIFT_PX)).contact == SIDES     # 7.5 px each
    assert floor_targets(joints, pixel=rise / (3.0 * MAX_SHIFT_PX)).contact == ("right",)


def _pitched(deg):
    """The world's up in the camera frame of a camera pitched down by deg."""
    a = math.radians(deg)
    return np.array([0.0, math.cos(a), math.sin(a)])


def test_a_tilted_floor_keeps_the_ankles_on_their_image_positions():
    """Seen from above, the floor tilts toward the camera: a foot put too far back in depth (too
    low on that floor) comes forward along its line of sight, barely moving in the image."""
    up = _pitched(15)
    joints = standing()                                    # both feet on the floor, side by side
    joints[J["left_ankle"], 2] -= 0.1                      # a depth error: the left foot is put back
    targets = floor_targets(joints, up=up)
    assert targets.contact == SIDES
    level_move = abs(np.dot(joints[J["left_ankle"]], up) - targets.height) / up[1]
    moved = targets.legs["left"].ankle - joints[J["left_ankle"]]
    assert np.linalg.norm(moved[:2]) < 0.3 * level_move                # the image position, nearly kept
    assert moved[2] > 0.05                                             # forward, toward the truth
    assert ankle_height(with_targets(joints, targets), "left", up) == pytest.approx(targets.height, abs=1e-9)


def test_a_perspective_camera_slides_ankles_along_their_rays():
    joints = bend(standing(), "left", 15, -20)
    eye = np.array([0.0, 0.2, 3.0])                        # 3 m away, a little above the pelvis
    targets = floor_targets(joints, eye=eye)
    assert targets.contact == SIDES

    def image(p):
        return (p[:2] - eye[:2]) / (eye[2] - p[2])
    for s, leg in targets.legs.items():
        a = joints[J[f"{s}_ankle"]]
        vertical = a + (targets.height - a[1]) * np.array([0, 1.0, 0])
        assert ankle_height(with_targets(joints, targets), s) == pytest.approx(targets.height, abs=1e-9)
        assert np.linalg.norm(image(leg.ankle) - image(a)) <= 0.5 * np.linalg.norm(image(vertical) - image(a)) + 1e-12


def test_up_and_view_in_another_frame():
    """World space (Z up, the camera looking along +Y): the same targets, turned."""
    joints = bend(standing(), "left", 15, -20)
    turn = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])     # camera frame -> world
    here = floor_targets(joints)
    there = floor_targets(joints @ turn.T, up=turn @ [0, 1.0, 0], view=turn @ [0, 0, 1.0])
    assert there.height == pytest.approx(here.height)
    for s in here.contact:
        for key in ("ankle", "knee", "pole"):
            assert getattr(there.legs[s], key) == pytest.approx(turn @ getattr(here.legs[s], key))


def test_knee_turn_is_the_angle_about_the_hip_ankle_axis():
    hip, target = np.zeros(3), np.array([0.0, -0.8, 0.1])
    knee = np.array([0.0, -0.4, 0.25])
    axis = target / np.linalg.norm(target)
    c, s = math.cos(0.3), math.sin(0.3)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    turned = (np.eye(3) + s * k + (1 - c) * k @ k) @ knee
    assert knee_turn(hip, target, knee, turned) == pytest.approx(0.3)
    assert knee_turn(hip, target, turned, knee) == pytest.approx(-0.3)


# ------------------------------------------------------------------ the paper's rule

@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_paper_fulcrum_rule(seed):
    """Step 1: the floor through the ankle nearer the root on the floor plane (the fulcrum, which
    stays); Step 2: the other leg by IK in its bend plane, its ankle on the floor where it reaches."""
    joints = random_postures(1, seed=seed)[0]
    out, height = feet_on_floor(joints, "fulcrum")
    targets = floor_targets(joints, "fulcrum")
    fulcrum = fulcrum_side(joints)
    other = "right" if fulcrum == "left" else "left"
    assert targets.fulcrum == fulcrum and targets.contact == SIDES and height == targets.height
    assert height == ankle_height(joints, fulcrum)
    check_legs(joints, out, targets)
    for n in LEG:
        assert np.array_equal(out[J[f"{fulcrum}_{n}"]], joints[J[f"{fulcrum}_{n}"]])
    a = joints[J[f"{other}_ankle"]]
    hip = joints[J[f"{other}_hip"]]
    if np.linalg.norm(hip - [a[0], height, a[2]]) < leg_length(joints, other) - 1e-6:
        assert out[J[f"{other}_ankle"]] == pytest.approx([a[0], height, a[2]], abs=1e-9)
    # the knee stays in its bend plane: the plane through the hip-ankle line and the old knee
    hip, knee = joints[J[f"{other}_hip"]], joints[J[f"{other}_knee"]]
    normal = np.cross(out[J[f"{other}_ankle"]] - hip, knee - hip)
    assert abs(np.dot(out[J[f"{other}_knee"]] - hip, normal)) < 1e-9 * max(1.0, np.linalg.norm(normal))


def test_an_unknown_floor_rule_is_a_programming_error():
    with pytest.raises(ValueError, match="floor"):
        floor_targets(standing(), "mean")
