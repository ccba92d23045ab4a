"""The shot's skeleton (beyond the paper): one body for every frame of a shot.

The 14 joints form a tree: the torso from the pelvis, the hips off the pelvis, the shoulders off
the neck, each limb segment off its parent joint. Over a shot the person's bones keep their
lengths and the girdles keep their shape; a frame reconstructed on its own keeps neither exactly
(its girdle offsets are its pivotal posture's, which changes from frame to frame).

Skeleton is the shot's body: the nine segment lengths and the girdles' offsets in their own
frames. pose() reads postures as rotations of it: the pelvis's frame (torso up, hip line left),
the chest's (the shoulder line turned about the torso) and each limb segment's direction.
rebuild() puts the body into such rotations, so every bone has the shot's length and a BVH file
(core.bvh_write) reproduces the joints exactly. smooth() averages rotations and directions over
neighbouring frames, which keeps every bone's length (positions are never averaged).

A frame's axes are columns [left, up, forward]: a posture facing +Z has them = the identity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .body import JOINT_INDEX as J, SEGMENT_CHILD, SEGMENT_PARENT, SEGMENTS, segment_vectors

GIRDLES = {"pelvis": ("left_hip", "right_hip"), "neck": ("left_shoulder", "right_shoulder")}


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def axes(up: np.ndarray, left_hint: np.ndarray) -> np.ndarray:
    """Frames (..., 3, 3), columns [left, up, forward]: up along `up`, left the part of the hint
    across it (any across direction where the hint is parallel to up), forward = left x up."""
    up = _unit(up)
    left = left_hint - np.sum(left_hint * up, -1, keepdims=True) * up
    spare = np.where(np.abs(up[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    spare = spare - np.sum(spare * up, -1, keepdims=True) * up
    left = _unit(np.where(np.linalg.norm(left, axis=-1, keepdims=True) > 1e-9, left, spare))
    return np.stack([left, up, np.cross(left, up)], axis=-1)


def pelvis_axes(joints: np.ndarray) -> np.ndarray:
    return axes(joints[..., J["neck"], :] - joints[..., J["pelvis"], :],
                joints[..., J["left_hip"], :] - joints[..., J["right_hip"], :])


def chest_axes(joints: np.ndarray) -> np.ndarray:
    """The shoulder line turned about the torso (the chest carries no lean of its own)."""
    return axes(joints[..., J["neck"], :] - joints[..., J["pelvis"], :],
                joints[..., J["left_shoulder"], :] - joints[..., J["right_shoulder"], :])


@dataclass(frozen=True)
class Pose:
    """Postures (F of them) as rotations of a skeleton."""
    pelvis: np.ndarray          # (F, 3, 3) the pelvis's axes
    chest: np.ndarray           # (F, 3, 3) the chest's axes (its up is the torso's)
    directions: np.ndarray      # (F, 9, 3) unit segment directions (the torso's is the pelvis's up)


@dataclass(frozen=True)
class Skeleton:
    lengths: np.ndarray         # (9,) segment lengths
    hips: np.ndarray            # (2, 3) left and right hip, from the pelvis, in the pelvis's axes
    shoulders: np.ndarray       # (2, 3) left and right shoulder, from the neck, in the chest's axes

    @classmethod
    def fit(cls, joints: np.ndarray, lengths: np.ndarray) -> "Skeleton":
        """The skeleton of postures (F, 14, 3) with these segment lengths: each girdle offset the
        median over the frames in its frame's axes, made mirror-symmetric."""
        joints = np.asarray(joints, dtype=np.float64)

        def girdle(frames, anchor):
            left, right = GIRDLES[anchor]
            local = [np.median(np.einsum("fab,fa->fb", frames, joints[:, J[j]] - joints[:, J[anchor]]), axis=0)
                     for j in (left, right)]
            half = np.array([(local[0][0] - local[1][0]) / 2, (local[0][1] + local[1][1]) / 2,
                             (local[0][2] + local[1][2]) / 2])
            return np.array([half, half * [-1.0, 1.0, 1.0]])
        return cls(np.asarray(lengths, dtype=np.float64), girdle(pelvis_axes(joints), "pelvis"),
                   girdle(chest_axes(joints), "neck"))

    def pose(self, joints: np.ndarray) -> Pose:
        joints = np.asarray(joints, dtype=np.float64)
        return Pose(pelvis_axes(joints), chest_axes(joints), _unit(segment_vectors(joints)))

    def rebuild(self, pose: Pose) -> np.ndarray:
        """Joints (F, 14, 3), pelvis at the origin, from the pose's rotations and this skeleton."""
        pelvis = pose.pelvis
        chest = axes(pelvis[..., 1], pose.chest[..., 0])       # the chest's up kept on the torso
        out = np.zeros(pelvis.shape[:-2] + (14, 3))
        out[..., J["neck"], :] = pelvis[..., 1] * self.lengths[0]
        for i, (hip, shoulder) in enumerate(zip(GIRDLES["pelvis"], GIRDLES["neck"])):
            out[..., J[hip], :] = pelvis @ self.hips[i]
            out[..., J[shoulder], :] = out[..., J["neck"], :] + chest @ self.shoulders[i]
        for i, (_, parent, child) in enumerate(SEGMENTS[1:], start=1):
            out[..., J[child], :] = out[..., J[parent], :] + pose.directions[..., i, :] * self.lengths[i]
        return out


def _weighted_sum(values: np.ndarray, weights: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """sum_d kernel[d] weights[t + d] values[t + d] over the window, per frame t (edges: fewer terms)."""
    half = len(kernel) // 2
    w = weights.reshape(weights.shape + (1,) * (values.ndim - 1))
    out = np.zeros(values.shape)
    for d, k in zip(range(-half, half + 1), kernel):
        lo, hi = max(0, -d), min(len(values), len(values) - d)
        if lo < hi:                                      # a window wider than the shot
            out[lo:hi] += k * (w * values)[lo + d:hi + d]
    return out


def _nearest_rotation(m: np.ndarray) -> np.ndarray:
    """The proper rotations nearest to matrices (..., 3, 3) (the polar factor, by SVD)."""
    u, _, vt = np.linalg.svd(m)
    d = np.sign(np.linalg.det(u @ vt))
    u[..., :, 2] *= np.where(d == 0, 1.0, d)[..., None]
    return u @ vt


def smooth(pose: Pose, strength: float, good: np.ndarray | None = None) -> Pose:
    """The pose with each frame's rotations and directions averaged over its neighbours by a
    Gaussian of `strength` frames (0: unchanged). Frames not `good` take no part. A direction
    whose neighbours cancel out (it turns half a circle within the window) is kept as it was."""
    if strength <= 0 or len(pose.pelvis) < 2:
        return pose
    n = len(pose.pelvis)
    good = np.ones(n, dtype=bool) if good is None else np.asarray(good, dtype=bool)
    half = int(np.ceil(3 * strength))
    kernel = np.exp(-0.5 * (np.arange(-half, half + 1) / strength) ** 2)
    weights = good.astype(np.float64)

    def rotations(r):
        mean = _weighted_sum(r, weights, kernel)
        return np.where(good[:, None, None], _nearest_rotation(mean), r)

    mean = _weighted_sum(pose.directions, weights, kernel)
    norm = np.linalg.norm(mean, axis=-1, keepdims=True)
    total = _weighted_sum(np.ones((n, 1, 1)), weights, kernel)
    steady = good[:, None, None] & (norm > 0.5 * total)
    directions = np.where(steady, mean / np.where(norm > 0, norm, 1.0), pose.directions)
    return Pose(rotations(pose.pelvis), rotations(pose.chest), directions)


def bone_lengths(joints: np.ndarray) -> np.ndarray:
    """(..., 9) segment lengths of postures."""
    return np.linalg.norm(joints[..., SEGMENT_CHILD, :] - joints[..., SEGMENT_PARENT, :], axis=-1)
