"""The physical constraint (paper Sec. 3.2.1): segment depths from length ratios.

Under scaled orthographic projection a segment of 3D length l_j whose image is
a 2D vector of length l_Fj leans out of the image plane by beta_j, with
cos(beta_j) = l_Fj / (s l_j) (Eqs. 2-4; s is the pixels-per-unit scale). The
torso's beta_1 is taken from the pivotal posture, which fixes s; every other
segment's depth then follows up to its sign (Eq. 5). Each sign is chosen by
the joint-angle limits (core.limits) and, when both or neither candidate pass,
by closeness to the pivotal posture.

Cases Eq. (4) leaves open, handled here:
- l_Fj > s l_j (the segment looks longer than it can be, from labelling noise
  or a wrong beta_1): the argument of arccos exceeds 1; the segment is laid
  flat in the image plane at its true length, along the figure's direction.
- a segment whose markers coincide points straight toward or away from the
  camera (beta_j = pi/2): x_R = y_R = 0, z_R = +-l_j.
- a vertical segment needs no special care: the angle comes from atan2, not
  from Eq. (1)'s arccos, so the paper's horizontal perturbation is not needed.
- a hidden segment (an end joint not visible) takes the pivotal posture's
  direction, at its own length.

Shoulders and hips hang off the torso by offsets that are not segments of the
figure. girdle="figure" takes their image offsets from the figure and their
depth from the pivotal posture's offset length (the same construction as a
segment); girdle="pivotal" copies the pivotal posture's offsets.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .body import JOINT_INDEX as J, SEGMENT_NAMES, SEGMENTS
from .limits import segment_within_limits

GIRDLE_JOINTS = (("neck", "left_shoulder"), ("neck", "right_shoulder"),
                 ("pelvis", "left_hip"), ("pelvis", "right_hip"))
MIN_COS_BETA1 = 0.2   # a torso pointing almost at the camera would make s unbounded


@dataclass(frozen=True)
class PhysicalOptions:
    girdle: str = "figure"                          # "figure" or "pivotal"
    depth_signs: dict = field(default_factory=dict)  # segment -> +1/-1 forced by the user


@dataclass
class PhysicalResult:
    joints: np.ndarray          # (14, 3) camera frame, pelvis at the origin
    scale: float                # s, pixels per unit
    depth_signs: dict           # segment -> +1 (child nearer the camera), -1, or 0 (flat)
    flat: list                  # segments laid flat because Eq. (4)'s argument exceeded 1


def _depth_candidates(d2, length, s):
    """The two candidate 3D vectors (Eq. 5) of a segment with image vector d2 (pixels)."""
    l_f = float(np.hypot(*d2))
    cos_b = l_f / (s * length)
    if cos_b >= 1.0:                                  # looks longer than it can be: lay it flat
        xy = d2 / l_f * length if l_f > 0 else np.zeros(2)
        return np.array([xy[0], xy[1], 0.0]), None, True
    z = length * np.sqrt(1.0 - cos_b * cos_b)
    xy = d2 / s
    return np.array([xy[0], xy[1], z]), np.array([xy[0], xy[1], -z]), False


def _choose(joints, segment, parent, child, near, far, pivotal_vec, forced):
    """The depth sign rule: forced by the user, else joint limits, else closeness to the pivotal."""
    if far is None:
        return near
    if forced in (1, -1):
        return near if forced == 1 else far
    trial = np.repeat(joints[None], 2, axis=0)
    trial[0, child] = joints[parent] + near
    trial[1, child] = joints[parent] + far
    ok = segment_within_limits(trial, segment)
    if ok[0] != ok[1]:
        return near if ok[0] else far
    return near if np.linalg.norm(pivotal_vec - near) <= np.linalg.norm(pivotal_vec - far) else far


def reconstruct_physical(points: np.ndarray, visible: np.ndarray, lengths: np.ndarray,
                         pivotal: np.ndarray, opts: PhysicalOptions = PhysicalOptions()) -> PhysicalResult:
    """Rebuild the posture of a figure.

    points:   (14, 2) figure joints on the image plane (U right, V up), pixels
    visible:  (14,) bool
    lengths:  (9,) 3D segment lengths l_j, in the output unit
    pivotal:  (14, 3) the pivotal posture turned to the root direction (camera
              frame), with the same segment lengths, pelvis at the origin
    """
    out = np.zeros((14, 3))
    signs, flat = {}, []
    piv_torso = pivotal[J["neck"]] - pivotal[J["pelvis"]]
    cos_b1 = max(np.hypot(piv_torso[0], piv_torso[1]) / np.linalg.norm(piv_torso), MIN_COS_BETA1)
    d_torso = points[J["neck"]] - points[J["pelvis"]]
    s = float(np.hypot(*d_torso) / (lengths[0] * cos_b1))       # Eq. (3) for j = 1

    def place(name, parent, child, d2, length, target):
        forced = opts.depth_signs.get(name)
        if d2 is None:                                   # hidden: the pivotal direction
            vec = target / max(np.linalg.norm(target), 1e-12) * length
            if forced in (1, -1) and vec[2] * forced < 0:
                vec[2] = -vec[2]
        else:
            near, far, is_flat = _depth_candidates(d2, length, s)
            if is_flat:
                flat.append(name)
            vec = _choose(out, name, parent, child, near, far, target, forced)
        out[child] = out[parent] + vec
        signs[name] = int(np.sign(np.round(vec[2], 12)))

    # the torso, then the girdle joints it carries, then the limbs (Sec. 3.2.1's order)
    seg_name, p, c = SEGMENTS[0]
    place(seg_name, J[p], J[c], d_torso, lengths[0], piv_torso)
    for anchor, joint in GIRDLE_JOINTS:
        a, g = J[anchor], J[joint]
        offset = pivotal[g] - pivotal[a]
        if opts.girdle == "figure" and visible[g]:
            near, far, _ = _depth_candidates(points[g] - points[a], np.linalg.norm(offset), s)
            offset = near if far is None or np.sign(offset[2]) >= 0 else far
        out[g] = out[a] + offset
    for j, (name, parent, child) in enumerate(SEGMENTS[1:], start=1):
        p, c = J[parent], J[child]
        d2 = points[c] - points[p] if visible[p] and visible[c] else None
        place(name, p, c, d2, lengths[j], pivotal[c] - pivotal[p])
    return PhysicalResult(out, s, {n: signs[n] for n in SEGMENT_NAMES}, flat)
