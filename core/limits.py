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

import functools

import numpy as np

from .body import JOINT_INDEX as J, SEGMENT_NAMES

KNEE_FLEXION = (-10.0, 160.0)
ELBOW_FLEXION_MAX = 160.0
HIP_EXTENSION_MAX = 45.0
HIP_ADDUCTION_MAX = 40.0
SHOULDER_EXTENSION_CONE = 25.0  # the arm may not point within this of straight back
HIP_ROTATION_MAX = 70.0         # the thigh's turn about its own axis (with the tibia's), either way

_COS_HIP_ROTATION = np.cos(np.radians(HIP_ROTATION_MAX))
_SIN_HIP_EXTENSION = np.sin(np.radians(HIP_EXTENSION_MAX))
_SIN_HIP_ADDUCTION = np.sin(np.radians(HIP_ADDUCTION_MAX))
_COS_SHOULDER_CONE = np.cos(np.radians(SHOULDER_EXTENSION_CONE))
_NEXT, _AFTER = np.array([1, 2, 0]), np.array([2, 0, 1])     # the axes after each, cyclically
_GIRDLES = ("shoulder", "hip")
_LEFT_GIRDLES, _RIGHT_GIRDLES = ([J[f"{side}_{g}"] for g in _GIRDLES] for side in ("left", "right"))
_CHILD_JOINT = {"upper_arm": "elbow", "lower_arm": "wrist", "upper_leg": "knee", "lower_leg": "ankle"}


def _cross(a, b):
    """np.cross for (..., 3) arrays, without its axis shuffling (this runs in the inner loop):
    a_y b_z - a_z b_y, a_z b_x - a_x b_z, a_x b_y - a_y b_x."""
    return a.take(_NEXT, -1) * b.take(_AFTER, -1) - a.take(_AFTER, -1) * b.take(_NEXT, -1)


def _dot(a, b, keepdims=False):
    """The dot products of (..., 3) arrays (np.sum's and np.linalg.norm's own reduction, without
    their Python wrappers: this runs in the inner loop)."""
    return np.add.reduce(a * b, -1, keepdims=keepdims)


def _within_one(x):
    """np.clip(x, -1, 1), without its Python wrapper."""
    return np.minimum(np.maximum(x, -1.0), 1.0)


def _unit(v):
    n = np.sqrt(_dot(v, v, keepdims=True))
    return v / np.where(n > 1e-12, n, 1.0)


def body_frame(joints: np.ndarray, girdle: str):
    """(up, left, forward) unit axes of the torso, per posture.

    up is the torso (pelvis -> neck); left is the hip line (girdle="hip") or the
    shoulder line (girdle="shoulder") made perpendicular to up; forward = left x up.
    """
    up = _unit(joints[..., J["neck"], :] - joints[..., J["pelvis"], :])
    return _frame(up, joints[..., J[f"left_{girdle}"], :] - joints[..., J[f"right_{girdle}"], :])


def _frame(up, lateral):
    lateral = _unit(lateral - _dot(lateral, up, keepdims=True) * up)
    return up, lateral, _cross(lateral, up)


def _body_frames(joints: np.ndarray) -> dict:
    """girdle -> body_frame(joints, girdle) of one posture (14, 3), both girdles computed together."""
    up = _unit(joints[J["neck"]] - joints[J["pelvis"]])
    _, lateral, forward = _frame(up, joints[_LEFT_GIRDLES] - joints[_RIGHT_GIRDLES])
    return {girdle: (up, lateral[n], forward[n]) for n, girdle in enumerate(_GIRDLES)}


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
    ankle = joints[..., J[f"{side}_ankle"], :] if ankle is None else ankle
    return _knee_flexion(up, forward, joints[..., J[f"{side}_hip"], :], joints[..., J[f"{side}_knee"], :], ankle)


def _knee_flexion(up, forward, hip, knee, ankle):
    thigh = _unit(knee - hip)
    shank = _unit(ankle - knee)
    # swing -up onto the thigh (Rodrigues), and carry -forward with it
    down = -up
    axis = _cross(down, thigh)
    sin = np.sqrt(_dot(axis, axis, keepdims=True))
    cos = _dot(down, thigh, keepdims=True)
    k = axis / np.where(sin > 1e-9, sin, 1.0)
    back = -forward
    swung = back * cos + _cross(k, back) * sin + k * _dot(k, back, keepdims=True) * (1 - cos)
    swung = np.where(sin > 1e-9, swung, np.where(cos > 0, back, -back))   # thigh straight down, or up
    bend = shank - _dot(shank, thigh, keepdims=True) * thigh
    angle = np.degrees(np.arccos(_within_one(_dot(thigh, shank))))
    toward_back = _dot(_unit(bend), swung) >= _COS_HIP_ROTATION
    return np.where(toward_back, angle, -angle)


def elbow_flexion(joints: np.ndarray, side: str, wrist: np.ndarray | None = None) -> np.ndarray:
    """Unsigned elbow flexion in degrees (0 = straight arm); wrist as knee_flexion's ankle."""
    wrist = joints[..., J[f"{side}_wrist"], :] if wrist is None else wrist
    return _elbow_flexion(joints[..., J[f"{side}_shoulder"], :], joints[..., J[f"{side}_elbow"], :], wrist)


def _elbow_flexion(shoulder, elbow, wrist):
    upper = _unit(elbow - shoulder)
    lower = _unit(wrist - elbow)
    return np.degrees(np.arccos(_within_one(_dot(upper, lower))))


def _limit(part: str, frame, at, outward, child):
    """Whether the joint that a segment of kind `part` ("upper_arm", ...) turns about is within
    limits with its child joint at `child`. frame(girdle): body_frame's axes; at(name): the
    posture's joint of that name ("hip", ...) on the segment's side; outward: +1 on the left,
    -1 on the right (body_frame's lateral points left)."""
    if part == "upper_arm":
        arm = _unit(child - at("shoulder"))
        return -_dot(arm, frame("shoulder")[2]) <= _COS_SHOULDER_CONE
    if part == "upper_leg":
        _, lateral, forward = frame("hip")
        thigh = _unit(child - at("hip"))
        extension_ok = -_dot(thigh, forward) <= _SIN_HIP_EXTENSION
        adduction_ok = -_dot(thigh, lateral * outward) <= _SIN_HIP_ADDUCTION
        return extension_ok & adduction_ok
    if part == "lower_arm":
        return _elbow_flexion(at("shoulder"), at("elbow"), child) <= ELBOW_FLEXION_MAX
    up, _, forward = frame("hip")
    flexion = _knee_flexion(up, forward, at("hip"), at("knee"), child)
    lo, hi = KNEE_FLEXION
    return (flexion >= lo) & (flexion <= hi)


def segment_within_limits(joints: np.ndarray, segment: str, child: np.ndarray | None = None) -> np.ndarray:
    """Whether the joint that `segment` turns about (its parent joint) is within limits.

    Used by the physical constraint to cull depth candidates; the torso has no
    limit of its own. child: positions (..., 3) of the segment's child joint to
    test in place of the posture's own (where may this segment point?).
    """
    if segment == "torso":
        return np.ones((joints if child is None else child[..., None, :]).shape[:-2], dtype=bool)
    side, part = segment.split("_", 1)
    if child is None:
        child = joints[..., J[f"{side}_{_CHILD_JOINT[part]}"], :]
    return _limit(part, lambda girdle: body_frame(joints, girdle), lambda name: joints[..., J[f"{side}_{name}"], :],
                  1.0 if side == "left" else -1.0, child)


def stage_within_limits(joints: np.ndarray, segments, children: np.ndarray, frames: dict | None = None) -> np.ndarray:
    """segment_within_limits(joints, segments[r], children[r]) for every r, at once: one posture
    (14, 3), children (R, G, 3) -> (R, G). The physical constraint asks this of a stage's limbs on
    their depth grids: both sides of a joint are tested together, with the same arithmetic element
    by element (so the same answers). frames: girdle -> body_frame(joints, girdle), filled here
    (both girdles) if empty; a caller may keep it for another stage while the torso and girdle
    joints stay put."""
    ok = np.ones(children.shape[:-1], dtype=bool)
    frames = {} if frames is None else frames

    def frame(girdle):
        if not frames:
            frames.update(_body_frames(joints))
        return frames[girdle]

    for part, rows, sides, outward in _stage_kinds(tuple(segments)):
        ok[rows] = _limit(part, frame, lambda name: joints[sides[name]][:, None, :], outward, children[rows])
    return ok


@functools.lru_cache(maxsize=64)
def _stage_kinds(segments: tuple) -> list:
    """stage_within_limits' segments by kind of joint: (part, their rows (a slice where they are
    adjacent), name -> their sides' joints of that name, +1/-1 outward per side)."""
    kinds = {}
    for r, segment in enumerate(segments):
        if segment != "torso":
            side, part = segment.split("_", 1)
            kinds.setdefault(part, []).append((r, side))
    out = []
    for part, members in kinds.items():
        rows, sides = [r for r, _ in members], [side for _, side in members]
        if rows == list(range(rows[0], rows[-1] + 1)):
            rows = slice(rows[0], rows[-1] + 1)
        at = {name: np.array([J[f"{side}_{name}"] for side in sides])
                  for name in ("shoulder", "elbow", "hip", "knee")}
        out.append((part, rows, at, np.array([1.0 if side == "left" else -1.0 for side in sides])[:, None, None]))
    return out


def within_limits(joints: np.ndarray) -> np.ndarray:
    """True for each posture whose every joint is within the limits above."""
    ok = np.ones(np.asarray(joints).shape[:-2], dtype=bool)
    for name in SEGMENT_NAMES[1:]:
        ok &= segment_within_limits(joints, name)
    return ok
