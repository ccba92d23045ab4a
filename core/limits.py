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
| elbow    | flexion, unsigned                    | 0 .. 160 deg          | 0 .. 150    |
| hip      | extension (thigh behind the pelvis)  | <= 45 deg             | 0 .. 30     |
| hip      | adduction (thigh across the midline) | <= 40 deg             | 0 .. 30     |
| shoulder | extension (arm straight back)        | within 25 deg of back | 0 .. 60     |

The knee is a hinge whose axis is the pelvis's left-right axis: the shank can
only swing backward from the thigh. The elbow is a hinge too, but the humerus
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

_SIDES = ("left", "right")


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
    return up, lateral, np.cross(lateral, up)


def knee_flexion(joints: np.ndarray, side: str) -> np.ndarray:
    """Signed knee flexion in degrees: positive when the shank swings backward."""
    _, lateral, _ = body_frame(joints, "hip")
    thigh = joints[..., J[f"{side}_knee"], :] - joints[..., J[f"{side}_hip"], :]
    shank = joints[..., J[f"{side}_ankle"], :] - joints[..., J[f"{side}_knee"], :]
    sin = np.sum(np.cross(_unit(thigh), _unit(shank)) * lateral, -1)
    cos = np.sum(_unit(thigh) * _unit(shank), -1)
    return np.degrees(np.arctan2(sin, cos))


def elbow_flexion(joints: np.ndarray, side: str) -> np.ndarray:
    """Unsigned elbow flexion in degrees (0 = straight arm)."""
    upper = _unit(joints[..., J[f"{side}_elbow"], :] - joints[..., J[f"{side}_shoulder"], :])
    lower = _unit(joints[..., J[f"{side}_wrist"], :] - joints[..., J[f"{side}_elbow"], :])
    return np.degrees(np.arccos(np.clip(np.sum(upper * lower, -1), -1.0, 1.0)))


def _hip_ok(joints, side):
    up, lateral, forward = body_frame(joints, "hip")
    thigh = _unit(joints[..., J[f"{side}_knee"], :] - joints[..., J[f"{side}_hip"], :])
    extension_ok = -np.sum(thigh * forward, -1) <= np.sin(np.radians(HIP_EXTENSION_MAX))
    outward = lateral if side == "left" else -lateral
    adduction_ok = -np.sum(thigh * outward, -1) <= np.sin(np.radians(HIP_ADDUCTION_MAX))
    return extension_ok & adduction_ok


def _shoulder_ok(joints, side):
    _, _, forward = body_frame(joints, "shoulder")
    arm = _unit(joints[..., J[f"{side}_elbow"], :] - joints[..., J[f"{side}_shoulder"], :])
    return -np.sum(arm * forward, -1) <= np.cos(np.radians(SHOULDER_EXTENSION_CONE))


def segment_within_limits(joints: np.ndarray, segment: str) -> np.ndarray:
    """Whether the joint that `segment` turns about (its parent joint) is within limits.

    Used by the physical constraint to cull one of a segment's two depth
    candidates; the torso has no limit of its own.
    """
    if segment == "torso":
        return np.ones(joints.shape[:-2], dtype=bool)
    side, part = segment.split("_", 1)
    if part == "upper_arm":
        return _shoulder_ok(joints, side)
    if part == "upper_leg":
        return _hip_ok(joints, side)
    if part == "lower_arm":
        return elbow_flexion(joints, side) <= ELBOW_FLEXION_MAX
    lo, hi = KNEE_FLEXION
    flexion = knee_flexion(joints, side)
    return (flexion >= lo) & (flexion <= hi)


def within_limits(joints: np.ndarray) -> np.ndarray:
    """True for each posture whose every joint is within the limits above."""
    ok = np.ones(np.asarray(joints).shape[:-2], dtype=bool)
    for name in SEGMENT_NAMES[1:]:
        ok &= segment_within_limits(joints, name)
    return ok
