"""The body model (paper Sec. 2.1, Fig. 2; CONTRACT §1-2).

Fourteen joints, nine segments (parent joint -> child joint), the eight root
directions (the paper's ERO) and the camera frame each of them defines.

Coordinates: right-handed, Y up. A posture in the library faces +Z with its
left side toward +X. The camera frame of root direction k has x = image right,
y = up, z = toward the camera (CONTRACT §2, which fixes the sense of rotation
the paper prints the other way round).
"""

from __future__ import annotations

import math

import numpy as np

JOINTS = (
    "pelvis", "neck",
    "left_shoulder", "left_elbow", "left_wrist",
    "right_shoulder", "right_elbow", "right_wrist",
    "left_hip", "left_knee", "left_ankle",
    "right_hip", "right_knee", "right_ankle",
)
JOINT_INDEX = {name: i for i, name in enumerate(JOINTS)}
OPTIONAL_JOINTS = ("head_top",)

# Parents come before children: the order in which the physical constraint
# rebuilds the body (paper Sec. 3.2.1: torso, upper limbs, lower limbs).
SEGMENTS = (
    ("torso", "pelvis", "neck"),
    ("left_upper_arm", "left_shoulder", "left_elbow"),
    ("right_upper_arm", "right_shoulder", "right_elbow"),
    ("left_upper_leg", "left_hip", "left_knee"),
    ("right_upper_leg", "right_hip", "right_knee"),
    ("left_lower_arm", "left_elbow", "left_wrist"),
    ("right_lower_arm", "right_elbow", "right_wrist"),
    ("left_lower_leg", "left_knee", "left_ankle"),
    ("right_lower_leg", "right_knee", "right_ankle"),
)
SEGMENT_NAMES = tuple(s[0] for s in SEGMENTS)
SEGMENT_INDEX = {name: i for i, name in enumerate(SEGMENT_NAMES)}
SEGMENT_PARENT = np.array([JOINT_INDEX[s[1]] for s in SEGMENTS])
SEGMENT_CHILD = np.array([JOINT_INDEX[s[2]] for s in SEGMENTS])

# Shoulders and hips hang off the torso's ends by offsets that are not segments.
GIRDLE_JOINTS = (("neck", "left_shoulder"), ("neck", "right_shoulder"),
                 ("pelvis", "left_hip"), ("pelvis", "right_hip"))

# The segment a segment hangs from (None for the torso and for the upper
# limbs, which hang from the shoulders and hips, fixed to the torso).
PARENT_SEGMENT = {
    "left_lower_arm": "left_upper_arm", "right_lower_arm": "right_upper_arm",
    "left_lower_leg": "left_upper_leg", "right_lower_leg": "right_upper_leg",
}

# Mirror pairs may be given once under the side-free name (CONTRACT §3).
SEGMENT_ALIASES = {
    "upper_arm": ("left_upper_arm", "right_upper_arm"),
    "lower_arm": ("left_lower_arm", "right_lower_arm"),
    "upper_leg": ("left_upper_leg", "right_upper_leg"),
    "lower_leg": ("left_lower_leg", "right_lower_leg"),
}

# Left <-> right, for mirroring postures and for "swap left/right".
MIRROR_JOINT = np.array([JOINT_INDEX[n.replace("left_", "@").replace("right_", "left_").replace("@", "right_")]
                         for n in JOINTS])

# A person's height (CONTRACT §5, §7): BVH units are guessed by it, and the protocol's errors are
# in mm for a person scaled to it.
PERSON_HEIGHT = 1.7   # metres

# Segment weights W_j of the retrieval score (paper Sec. 3.1): the torso
# highest, the lower limbs lowest.
DEFAULT_WEIGHTS = {"torso": 3.0, "upper": 2.0, "lower": 1.0}


def segment_weights(torso: float = 3.0, upper: float = 2.0, lower: float = 1.0) -> np.ndarray:
    """W_j for the nine segments, in SEGMENTS order."""
    w = {"torso": torso}
    for name in SEGMENT_NAMES[1:]:
        w[name] = upper if "upper" in name else lower
    return np.array([w[n] for n in SEGMENT_NAMES], dtype=np.float64)


# ---------------------------------------------------------------- root directions

ROOT_DIRECTION_NAMES = ("front", "front-left", "left", "back-left",
                        "back", "back-right", "right", "front-right")
N_VIEWS = 8


def view_angle(k: int | float) -> float:
    """theta = (k - 1) * 45 degrees, in radians (CONTRACT §2)."""
    return (k - 1) * (2.0 * math.pi / N_VIEWS)


def view_rotation(theta: float) -> np.ndarray:
    """The 3x3 matrix taking a facing-+Z posture into the camera frame at theta.

    Rows are the camera axes: x_c = (cos, 0, -sin) (image right), y_c = up,
    z_c = (sin, 0, cos) (toward the camera). So x_R = x cos - z sin,
    z_R = x sin + z cos (CONTRACT §2).
    """
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def pitch_rotation(pitch: float) -> np.ndarray:
    """The 3x3 matrix taking the level camera frame to that of a camera pitched down by `pitch`
    radians about its x axis: y_c = (0, cos, -sin), z_c = (0, sin, cos) (toward the camera), so the
    person's up leans toward a camera looking down (core.pitch)."""
    c, s = math.cos(pitch), math.sin(pitch)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def camera_direction(theta: float) -> np.ndarray:
    """c = (sin theta, 0, cos theta): from the person toward the camera."""
    return np.array([math.sin(theta), 0.0, math.cos(theta)])


def root_direction_label(k: int) -> str:
    return ROOT_DIRECTION_NAMES[k - 1]


# ---------------------------------------------------------------- facing

def _unit(v: np.ndarray, axis: int = -1) -> np.ndarray:
    n = np.linalg.norm(v, axis=axis, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def facing(joints: np.ndarray) -> np.ndarray:
    """Horizontal forward direction(s) of posture(s) (..., 14, 3) -> (..., 3).

    left = unit(left_hip - right_hip) + unit(left_shoulder - right_shoulder),
    on the floor plane and normalised; forward = left x up (CONTRACT §1).
    """
    j = JOINT_INDEX
    left = (_unit(joints[..., j["left_hip"], :] - joints[..., j["right_hip"], :])
            + _unit(joints[..., j["left_shoulder"], :] - joints[..., j["right_shoulder"], :]))
    left = left.copy()
    left[..., 1] = 0.0
    left = _unit(left)
    # left x up, with up = (0, 1, 0): (-l_z, 0, l_x)
    return np.stack([-left[..., 2], np.zeros_like(left[..., 0]), left[..., 0]], axis=-1)


def facing_angle(joints: np.ndarray) -> np.ndarray:
    """Angle of the forward direction about +Y, measured from +Z toward +X."""
    f = facing(joints)
    return np.arctan2(f[..., 0], f[..., 2])


def yaw_matrices(angles: np.ndarray) -> np.ndarray:
    """Rotations about +Y by `angles` (taking +Z toward +X), shape (..., 3, 3)."""
    c, s = np.cos(angles), np.sin(angles)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack([np.stack([c, z, s], -1),
                     np.stack([z, o, z], -1),
                     np.stack([-s, z, c], -1)], -2)


def normalise_facing(joints: np.ndarray) -> np.ndarray:
    """Pelvis to the origin and facing to +Z (paper Sec. 2.1: B_i = (0, 0, 1))."""
    joints = np.asarray(joints, dtype=np.float64)
    centred = joints - joints[..., JOINT_INDEX["pelvis"]:JOINT_INDEX["pelvis"] + 1, :]
    # rotate by -facing_angle so that forward lands on +Z
    rot = yaw_matrices(-facing_angle(centred))
    return np.einsum("...ab,...jb->...ja", rot, centred)


def segment_vectors(joints: np.ndarray) -> np.ndarray:
    """Child minus parent for the nine segments: (..., 14, 3) -> (..., 9, 3)."""
    return joints[..., SEGMENT_CHILD, :] - joints[..., SEGMENT_PARENT, :]


def mirror(joints: np.ndarray) -> np.ndarray:
    """The left/right mirror image of posture(s) facing +Z (x -> -x, sides swapped)."""
    out = np.array(joints[..., MIRROR_JOINT, :], dtype=np.float64)
    out[..., 0] *= -1.0
    return out


# ---------------------------------------------------------------- image plane

def pixels_to_plane(uv: np.ndarray) -> np.ndarray:
    """Pixels (u right, v down) -> the paper's image plane (U right, V up)."""
    uv = np.asarray(uv, dtype=np.float64)
    return np.stack([uv[..., 0], -uv[..., 1]], axis=-1)


def plane_to_pixels(xy: np.ndarray) -> np.ndarray:
    """The inverse of pixels_to_plane."""
    xy = np.asarray(xy, dtype=np.float64)
    return np.stack([xy[..., 0], -xy[..., 1]], axis=-1)


def image_angle(d: np.ndarray) -> np.ndarray:
    """The paper's Eq. (1): angle in [0, 2 pi) of a 2D vector (U right, V up)."""
    a = np.mod(np.arctan2(d[..., 1], d[..., 0]), 2.0 * math.pi)
    return np.where(a >= 2.0 * math.pi, 0.0, a)  # mod of a tiny negative angle rounds up to 2 pi


def rebuild(joints: np.ndarray, units: np.ndarray, lengths: np.ndarray, girdle_scale) -> np.ndarray:
    """Postures (..., 14, 3) rebuilt with other segment lengths (9,): segment directions `units`
    (..., 9, 3) kept, shoulder and hip offsets scaled by `girdle_scale`, pelvis at the origin."""
    joints = np.asarray(joints, dtype=np.float64)
    out = np.zeros(joints.shape)
    g = np.asarray(girdle_scale, dtype=np.float64)[..., None]
    out[..., JOINT_INDEX["neck"], :] = units[..., 0, :] * lengths[0]
    for anchor, joint in GIRDLE_JOINTS:
        a, j = JOINT_INDEX[anchor], JOINT_INDEX[joint]
        out[..., j, :] = out[..., a, :] + (joints[..., j, :] - joints[..., a, :]) * g
    for i, (_, parent, child) in enumerate(SEGMENTS[1:], start=1):
        out[..., JOINT_INDEX[child], :] = out[..., JOINT_INDEX[parent], :] + units[..., i, :] * lengths[i]
    return out
