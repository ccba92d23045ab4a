"""A shot as a BVH file (CONTRACT §6, reconstruct-sequence --bvh).

The hierarchy is the shot's skeleton (core.skeleton) on the 14 joints: the root `pelvis` (6
channels) carries the `neck` and the hips, the neck the shoulders, each limb joint the next; every
other joint has 3 channels, Zrotation Xrotation Yrotation (R = Rz Rx Ry, core.bvh's reading).
End Sites: the hands and feet beyond the wrists and ankles. The rest pose
faces +Z (left = +X), Y up, arms out to the sides, legs down; its OFFSETs are the shot's bone
lengths and girdles, so the motion is rotations only and the pelvis stays at the origin, in the
camera frame of CONTRACT §4 and the result's unit.

Each joint's rotation takes its rest offsets to the frame's: the pelvis's and the chest's axes
(core.skeleton), and for a limb joint the smallest turn, relative to its parent, that points its
rest segment along the frame's segment. A frame with no posture takes its local rotations from
its nearest neighbours with postures (slerp by its place between them; before the first or after
the last, the nearest one's).
"""

from __future__ import annotations

import numpy as np

from .body import JOINT_INDEX as J, SEGMENT_INDEX, SEGMENTS
from .skeleton import Skeleton, chest_axes, pelvis_axes

HAND_SHARE = 0.25          # End Sites: the hand and the foot, x the lower limb
FOOT_SHARE = 0.3
_SIDE_X = {"left": 1.0, "right": -1.0}


def _joint_tree(skeleton: Skeleton):
    """[(name, parent name or None, rest offset (3,), end site offset or None)], parents first."""
    lengths = skeleton.lengths
    tree = [("pelvis", None, np.zeros(3), None),
            ("neck", "pelvis", np.array([0.0, lengths[0], 0.0]), None)]
    for i, side in enumerate(("left", "right")):
        tree.append((f"{side}_shoulder", "neck", skeleton.shoulders[i], None))
        tree.append((f"{side}_hip", "pelvis", skeleton.hips[i], None))
    for name, parent, child in SEGMENTS[1:]:
        side = name.split("_")[0]
        length = lengths[SEGMENT_INDEX[name]]
        rest = np.array([_SIDE_X[side] * length, 0.0, 0.0]) if "arm" in name else np.array([0.0, -length, 0.0])
        end = None
        if child.endswith("wrist"):
            end = rest / length * HAND_SHARE * length
        elif child.endswith("ankle"):
            end = np.array([0.0, 0.0, FOOT_SHARE * length])
        tree.append((child, parent, rest, end))
    order = {n: i for i, n in enumerate(("pelvis", "neck", "left_shoulder", "left_elbow", "left_wrist",
                                         "right_shoulder", "right_elbow", "right_wrist", "left_hip",
                                         "left_knee", "left_ankle", "right_hip", "right_knee", "right_ankle"))}
    return sorted(tree, key=lambda t: order[t[0]])


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotations (F, 3, 3) taking directions a (F, 3) to b (F, 3) (half a turn about
    an axis across a where they are opposite)."""
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    v = np.cross(a, b)
    c = np.sum(a * b, -1)
    k = np.zeros(a.shape[:-1] + (3, 3))
    k[..., 0, 1], k[..., 0, 2], k[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    k = k - np.swapaxes(k, -1, -2)
    opposite = c < -1.0 + 1e-9
    scale = np.where(opposite, 0.0, 1.0 / np.where(opposite, 1.0, 1.0 + c))
    r = np.eye(3) + k + k @ k * scale[..., None, None]
    if opposite.any():
        spare = np.where(np.abs(a[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
        axis = spare - np.sum(spare * a, -1, keepdims=True) * a
        axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
        half_turn = 2.0 * axis[..., :, None] * axis[..., None, :] - np.eye(3)
        r = np.where(opposite[..., None, None], half_turn, r)
    return r


def local_rotations(skeleton: Skeleton, joints: np.ndarray) -> dict:
    """Each joint's rotation relative to its parent, (F, 3, 3), for postures (F, 14, 3) of this
    skeleton (core.skeleton's rebuild): name -> rotations."""
    world = {"pelvis": pelvis_axes(joints), "neck": chest_axes(joints)}
    local = {"pelvis": world["pelvis"], "neck": np.swapaxes(world["pelvis"], -1, -2) @ world["neck"]}
    tree = _joint_tree(skeleton)
    for name, parent, _, _ in tree[2:]:
        children = [t for t in tree if t[1] == name]
        if not children:                                   # wrists and ankles: their End Sites follow
            world[name], local[name] = world[parent], np.broadcast_to(np.eye(3), world[parent].shape)
            continue
        child, _, child_rest, _ = children[0]
        target = joints[:, J[child]] - joints[:, J[name]]
        # the smallest turn, in the parent's axes, from the rest segment to the frame's
        turn = _rotation_between(np.broadcast_to(child_rest, target.shape),
                                 np.einsum("fba,fb->fa", world[parent], target))
        local[name], world[name] = turn, world[parent] @ turn
    return local


def zxy_degrees(r: np.ndarray) -> np.ndarray:
    """Angles (F, 3) in degrees, (z, x, y) with r = Rz Rx Ry (rotations (F, 3, 3))."""
    x = np.arcsin(np.clip(r[:, 2, 1], -1.0, 1.0))
    locked = np.cos(x) < 1e-9                  # gimbal lock: y folded into z
    y = np.where(locked, 0.0, np.arctan2(-r[:, 2, 0], r[:, 2, 2]))
    z = np.where(locked, np.arctan2(r[:, 1, 0], r[:, 0, 0]), np.arctan2(-r[:, 0, 1], r[:, 1, 1]))
    return np.degrees(np.stack([z, x, y], axis=-1))


def _quaternions(r: np.ndarray) -> np.ndarray:
    """Unit quaternions (F, 4), (w, x, y, z), of rotations (F, 3, 3)."""
    m = r
    t = np.stack([1 + m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2], 1 + m[:, 0, 0] - m[:, 1, 1] - m[:, 2, 2],
                  1 - m[:, 0, 0] + m[:, 1, 1] - m[:, 2, 2], 1 - m[:, 0, 0] - m[:, 1, 1] + m[:, 2, 2]], -1)
    best = np.argmax(t, axis=-1)
    q = np.empty((len(r), 4))
    s = np.sqrt(np.maximum(t[np.arange(len(r)), best], 1e-300)) * 2
    rows = [(s / 4, (m[:, 2, 1] - m[:, 1, 2]) / s, (m[:, 0, 2] - m[:, 2, 0]) / s, (m[:, 1, 0] - m[:, 0, 1]) / s),
            ((m[:, 2, 1] - m[:, 1, 2]) / s, s / 4, (m[:, 0, 1] + m[:, 1, 0]) / s, (m[:, 0, 2] + m[:, 2, 0]) / s),
            ((m[:, 0, 2] - m[:, 2, 0]) / s, (m[:, 0, 1] + m[:, 1, 0]) / s, s / 4, (m[:, 1, 2] + m[:, 2, 1]) / s),
            ((m[:, 1, 0] - m[:, 0, 1]) / s, (m[:, 0, 2] + m[:, 2, 0]) / s, (m[:, 1, 2] + m[:, 2, 1]) / s, s / 4)]
    for i, row in enumerate(rows):
        q[best == i] = np.stack(row, -1)[best == i]
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _matrices(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q.T
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
                     np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
                     np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)


def fill_missing(r: np.ndarray, have: np.ndarray) -> np.ndarray:
    """Rotations (F, 3, 3) where `have`, the others slerped between their nearest neighbours that
    have one (the nearest one's before the first and after the last)."""
    have = np.asarray(have, dtype=bool)
    rows = np.flatnonzero(have)
    out = np.array(r, dtype=np.float64)
    missing = np.flatnonzero(~have)
    if not len(missing) or not len(rows):
        return out
    idx = np.searchsorted(rows, missing)
    a = rows[np.clip(idx - 1, 0, len(rows) - 1)]
    b = rows[np.clip(idx, 0, len(rows) - 1)]
    a = np.where(idx == 0, b, a)                                   # before the first: the first
    b = np.where(idx == len(rows), a, b)                           # after the last: the last
    t = np.where(b > a, (missing - a) / np.where(b > a, b - a, 1), 0.0)
    qa, qb = _quaternions(out[a]), _quaternions(out[b])
    qb = np.where(np.sum(qa * qb, -1, keepdims=True) < 0, -qb, qb)   # the short way round
    angle = np.arccos(np.clip(np.sum(qa * qb, -1), -1.0, 1.0))
    sin = np.sin(angle)
    small = sin < 1e-9
    wa = np.where(small, 1 - t, np.sin((1 - t) * angle) / np.where(small, 1.0, sin))
    wb = np.where(small, t, np.sin(t * angle) / np.where(small, 1.0, sin))
    q = wa[:, None] * qa + wb[:, None] * qb
    out[missing] = _matrices(q / np.linalg.norm(q, axis=-1, keepdims=True))
    return out


def _number(x: float) -> str:
    return format(float(x), ".10g")


def bvh_text(skeleton: Skeleton, joints: np.ndarray, have: np.ndarray, fps: float) -> str:
    """The BVH file of a shot: postures (F, 14, 3) of this skeleton, pelvis at the origin, where
    `have` (F,) is true; the other frames are filled (see the module's docstring)."""
    joints = np.asarray(joints, dtype=np.float64)
    have = np.asarray(have, dtype=bool)
    if not have.any():
        raise ValueError("a shot without any posture has no motion to write")
    filled = np.where(have[:, None, None], joints, joints[np.flatnonzero(have)[0]])
    local = {n: fill_missing(r, have) for n, r in local_rotations(skeleton, filled).items()}
    tree = _joint_tree(skeleton)
    lines, depth = ["HIERARCHY"], {}

    def close_to(level):
        while len(open_) > level:
            open_.pop()
            lines.append("  " * len(open_) + "}")

    open_ = []
    for name, parent, offset, end in tree:
        level = 0 if parent is None else depth[parent] + 1
        close_to(level)
        pad = "  " * level
        lines.append(f"{pad}{'ROOT' if parent is None else 'JOINT'} {name}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}  OFFSET {' '.join(map(_number, offset))}")
        channels = "6 Xposition Yposition Zposition" if parent is None else "3"
        lines.append(f"{pad}  CHANNELS {channels} Zrotation Xrotation Yrotation")
        open_.append(name)
        depth[name] = level
        if end is not None:
            lines += [f"{pad}  End Site", f"{pad}  {{", f"{pad}    OFFSET {' '.join(map(_number, end))}",
                      f"{pad}  }}"]
    close_to(0)
    angles = [zxy_degrees(local[name]) for name, *_ in tree]
    motion = np.concatenate([np.zeros((len(joints), 3))] + angles, axis=1)
    lines += ["MOTION", f"Frames: {len(joints)}", f"Frame Time: {_number(1.0 / fps)}"]
    lines += [" ".join(map(_number, row)) for row in motion]
    return "\n".join(lines) + "\n"
