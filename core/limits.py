"""Joint-angle limits (paper Sec. 3.2.1: "joint angle limitations of MPEG-4 [29]
and Lee's culling method [7]").

The paper cites MPEG-4 BDPs, which name the joints but give no numbers, so the
numbers here are the normal active ranges of motion of the American Academy
of Orthopaedic Surgeons (Greene & Heckman, "The Clinical Measurement of Joint
Motion", AAOS 1994), widened a little because markers on skin and mocap
skeletons are not bones:

| joint    | motion tested                        | range used            | AAOS normal |
|----------|--------------------------------------|-----------------------|-------------|
| knee     | flexion, signed (bends backward only)| -10 .. 160 deg        | 0 .. 140    |
| hip      | rotation (carries the knee's plane)  | +-70 deg              | 45 in, 45 out |
| elbow    | flexion, unsigned                    | 0 .. 160 deg          | 0 .. 150    |
| hip      | extension (thigh behind the pelvis)  | <= 45 deg             | 0 .. 30     |
| hip      | adduction (thigh across the midline) | <= 40 deg             | 0 .. 30     |
| shoulder | extension (arm straight back)        | within 25 deg of back | 0 .. 60     |

The knee is a hinge: the shank can only swing toward the back of the thigh,
and which way that is depends on how the hip has swung and turned the thigh
(knee_flexion). The elbow is a hinge too, but the humerus
turns about its own axis by some 150 degrees, so seen from the torso a forearm
may bend toward almost any side: only the amount of flexion is testable without
the arm's twist, which a figure of joint positions does not carry.

Every function takes postures of shape (..., 14, 3) (any facing, Y up) and
works on whole arrays at once.
"""

from __future__ import annotations

import numpy as np

from .body import JOINT_INDEX as J, SEGMENT_NAMES

KNEE_FLEXION = (-10.0, 160.0)
ELBOW_FLEXION_MAX = 160.0
HIP_EXTENSION_MAX = 45.0
HIP_ADDUCTION_MAX = 40.0
SHOULDER_EXTENSION_CONE = 25.0  # the arm may not point within this of straight back
HIP_ROTATION_MAX = 70.0         # the thigh's turn about its own axis (with the tibia's), either way

_SIDES = ("left", "right")


def _cross(a, b):
    """np.cross for (..., 3) arrays, without its axis shuffling (this runs in the inner loop)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def body_frame(joints: np.ndarray, girdle: str):
    """(up, left, forward) unit axes of the torso, per posture.

    up is the torso (pelvis -> neck); left is the hip line (girdle="hip") or the
    shoulder line (girdle="shoulder") made perpendicular to up; forward = left x up.
    """
    up = _unit(joints[..., J["neck"], :] - joints[..., J["pelvis"], :])
    lateral = joints[..., J[f"left_{girdle}"], :] - joints[..., J[f"right_{girdle}"], :]
    lateral = _unit(lateral - np.sum(lateral * up, -1, keepdims=True) * up)
    return up, lateral, _cross(lateral, up)


def knee_flexion(joints: np.ndarray, side: str, ankle: np.ndarray | None = None) -> np.ndarray:
    """Signed knee flexion in degrees: positive when the shank bends toward the back of the thigh.

    The back of the thigh is the pelvis's backward direction carried along by
    the hip's swing (the shortest rotation from hanging straight down to the
    thigh's direction), so a raised or spread thigh keeps its own back. The hip
    also turns the thigh about its own axis, by up to HIP_ROTATION_MAX either
    way, and a bend within that of the back counts as flexion; any other bend
    is hyperextension (negative). ankle: positions (..., 3) to test in place of the
    posture's own (the rest of the posture is then shared by all of them).
    """
    up, _, forward = body_frame(joints, "hip")
    thigh = _unit(joints[..., J[f"{side}_knee"], :] - joints[..., J[f"{side}_hip"], :])
    ankle = joints[..., J[f"{side}_ankle"], :] if ankle is None else ankle
    shank = _unit(ankle - joints[..., J[f"{side}_knee"], :])
    # swing -up onto the thigh (Rodrigues), and carry -forward with it
    down = -up
    axis = _cross(down, thigh)
    sin = np.linalg.norm(axis, axis=-1, keepdims=True)
    cos = np.sum(down * thigh, -1, keepdims=True)
    k = axis / np.where(sin > 1e-9, sin, 1.0)
    back = -forward
    swung = back * cos + _cross(k, back) * sin + k * np.sum(k * back, -1, keepdims=True) * (1 - cos)
    swung = np.where(sin > 1e-9, swung, np.where(cos > 0, back, -back))   # thigh straight down, or up
    bend = shank - np.sum(shank * thigh, -1, keepdims=True) * thigh
    angle = np.degrees(np.arccos(np.clip(np.sum(thigh * shank, -1), -1.0, 1.0)))
    toward_back = np.sum(_unit(bend) * swung, -1) >= np.cos(np.radians(HIP_ROTATION_MAX))
    return np.where(toward_back, angle, -angle)


def elbow_flexion(joints: np.ndarray, side: str, wrist: np.ndarray | None = None) -> np.ndarray:
    """Unsigned elbow flexion in degrees (0 = straight arm); wrist as knee_flexion's ankle."""
    upper = _unit(joints[..., J[f"{side}_elbow"], :] - joints[..., J[f"{side}_shoulder"], :])
    wrist = joints[..., J[f"{side}_wrist"], :] if wrist is None else wrist
    lower = _unit(wrist - joints[..., J[f"{side}_elbow"], :])
    return np.degrees(np.arccos(np.clip(np.sum(upper * lower, -1), -1.0, 1.0)))


def _hip_ok(joints, side, knee=None):
    up, lateral, forward = body_frame(joints, "hip")
    knee = joints[..., J[f"{side}_knee"], :] if knee is None else knee
    thigh = _unit(knee - joints[..., J[f"{side}_hip"], :])
    extension_ok = -np.sum(thigh * forward, -1) <= np.sin(np.radians(HIP_EXTENSION_MAX))
    outward = lateral if side == "left" else -lateral
    adduction_ok = -np.sum(thigh * outward, -1) <= np.sin(np.radians(HIP_ADDUCTION_MAX))
    return extension_ok & adduction_ok


def _shoulder_ok(joints, side, elbow=None):
    _, _, forward = body_frame(joints, "shoulder")
    elbow = joints[..., J[f"{side}_elbow"], :] if elbow is None else elbow
    arm = _unit(elbow - joints[..., J[f"{side}_shoulder"], :])
    return -np.sum(arm * forward, -1) <= np.cos(np.radians(SHOULDER_EXTENSION_CONE))


def segment_within_limits(joints: np.ndarray, segment: str, child: np.ndarray | None = None) -> np.ndarray:
    """Whether the joint that `segment` turns about (its parent joint) is within limits.

    Used by the physical constraint to cull depth candidates; the torso has no
    limit of its own. child: positions (..., 3) of the segment's child joint to
    test in place of the posture's own (where may this segment point?).
    """
    if segment == "torso":
        return np.ones((joints if child is None else child[..., None, :]).shape[:-2], dtype=bool)
    side, part = segment.split("_", 1)
    if part == "upper_arm":
        return _shoulder_ok(joints, side, child)
    if part == "upper_leg":
        return _hip_ok(joints, side, child)
    if part == "lower_arm":
        return elbow_flexion(joints, side, child) <= ELBOW_FLEXION_MAX
    lo, hi = KNEE_FLEXION
    flexion = knee_flexion(joints, side, child)
    return (flexion >= lo) & (flexion <= hi)


def within_limits(joints: np.ndarray) -> np.ndarray:
    """True for each posture whose every joint is within the limits above."""
    ok = np.ones(np.asarray(joints).shape[:-2], dtype=bool)
    for name in SEGMENT_NAMES[1:]:
        ok &= segment_within_limits(joints, name)
    return ok
