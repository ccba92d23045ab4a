"""The environmental constraint: feet on the floor (paper Sec. 3.2.2, Fig. 9).

Step 1: project both ankles and the root on the floor plane (XZ); the ankle
nearer the projected root is the floor fulcrum, and the floor is the
horizontal plane through it. Step 2: move the other leg by inverse kinematics
so its ankle touches the floor while the hip holds fixed. The paper cites
Tolani et al.'s analytic IK [30]; for a two-bone leg with the foot's
horizontal position kept, it reduces to the law of cosines in the plane the
knee already bends in, so the leg keeps the shape the image shows as far as
the new ankle allows.
"""

from __future__ import annotations

import numpy as np

from .body import JOINT_INDEX as J
from .limits import body_frame

_EPS = 1e-9


def fulcrum_side(joints: np.ndarray) -> str:
    """The side whose ankle is nearer the root on the floor plane (Step 1)."""
    root = joints[J["pelvis"], [0, 2]]
    near = {side: np.linalg.norm(joints[J[f"{side}_ankle"], [0, 2]] - root) for side in ("left", "right")}
    return min(near, key=near.get)


def two_bone_ik(hip, knee, ankle, target, bend_hint):
    """New knee and ankle for a two-bone chain with the hip fixed, reaching for `target`.

    The knee stays in the plane spanned by the hip-target line and the knee's
    current offset from it; where the leg is straight that offset is zero and
    `bend_hint` (the direction the knee points, e.g. forward) is used instead.
    An unreachable target is approached along the hip-target line.
    """
    l1, l2 = np.linalg.norm(knee - hip), np.linalg.norm(ankle - knee)
    reach = target - hip
    d = np.clip(np.linalg.norm(reach), abs(l1 - l2) + _EPS, l1 + l2 - _EPS)
    axis = reach / max(np.linalg.norm(reach), _EPS)
    bend = knee - hip
    bend = bend - np.dot(bend, axis) * axis
    if np.linalg.norm(bend) < 1e-6 * max(l1, _EPS):
        bend = bend_hint - np.dot(bend_hint, axis) * axis
    bend /= max(np.linalg.norm(bend), _EPS)
    along = (l1 * l1 - l2 * l2 + d * d) / (2 * d)        # law of cosines
    new_knee = hip + along * axis + np.sqrt(max(l1 * l1 - along * along, 0.0)) * bend
    return new_knee, hip + d * axis


def feet_on_floor(joints: np.ndarray, floor: str = "fulcrum"):
    """Put both ankles on one floor; returns (joints, floor height).

    floor="fulcrum": the paper's Step 1, the floor through the fulcrum ankle, and
    Step 2, the other ankle moved up or down to it. floor="mean": the floor
    halfway between the ankles and both legs moved half as far, which changes
    each leg's shape less.
    """
    out = np.array(joints, dtype=np.float64)
    ankles = {side: out[J[f"{side}_ankle"], 1] for side in ("left", "right")}
    height = ankles[fulcrum_side(out)] if floor == "fulcrum" else 0.5 * (ankles["left"] + ankles["right"])
    _, _, forward = body_frame(out, "hip")
    for side in ("left", "right"):
        hip, knee, ankle = (J[f"{side}_{n}"] for n in ("hip", "knee", "ankle"))
        if out[ankle, 1] != height:
            target = out[ankle].copy()
            target[1] = height
            out[knee], out[ankle] = two_bone_ik(out[hip], out[knee], out[ankle], target, forward)
    return out, float(height)

