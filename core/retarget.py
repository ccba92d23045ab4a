"""Retargeting: from core's 14 joints to the rotations of a rig's bones (CONTRACT §1-2).

A reconstruction gives joint positions; a rig is posed by rotating bones. This
module turns the one into the other without Blender, so that the add-on only
reads rest joints from an armature and writes the rotations found here back.

Full orientations, not just directions:
- direction: each segment's bone chain points from the segment's parent joint
  to its child joint;
- twist of a limb: from its bending plane, the hinge h = unit(upper x lower),
  shared by the upper and the lower bone. Where the limb is (nearly) straight
  the hinge is the rest hinge carried along by the torso, i.e. the rest twist
  (blended smoothly between 2 and 8 degrees of bend). The rest hinge is the
  rig's own bend where the rest limb is bent, else the natural one: elbows bend
  forward, knees backward;
- twist of the torso: from the shoulder and hip lines,
  lateral = unit(l_shoulder - r_shoulder) + unit(l_hip - r_hip), made
  perpendicular to the torso;
- several bones on one segment (a spine of three bones for the torso): 'RIGID'
  (the paper's rigid torso) gives every bone of the chain the same rotation;
  'EVEN' spreads it evenly along the chain (slerp i/n from the identity) and then
  turns the whole chain by the small rotation that puts its end back on the
  segment's direction.

Each segment's rotation R maps the rest frame (direction, hinge or lateral) to
the target frame, so a bone's pose in armature space is R @ rest.

Frames. A rig's armature space is whatever its author chose (Blender's habit:
Z up, facing -Y; an FBX import: Y up, facing +Z). Its canonical frame
(x = left, y = back, z = up) is found from its rest joints by snapping the rest
torso's axes to the armature's; canonical -> core's camera frame (x = image
right, y = up, z = toward the camera) is then fixed: a rig facing the camera
shows its left on the image's right.
"""

from __future__ import annotations

import math

import numpy as np

from .body import JOINT_INDEX as J, SEGMENT_NAMES, pitch_rotation, segment_vectors

LIMBS = (("left", "arm"), ("right", "arm"), ("left", "leg"), ("right", "leg"))
# Blender's Z up, facing -Y -> Y up, facing +Z: rig canonical -> core camera frame, and a
# Blender world -> core's library frame (a library posture faces +Z, CONTRACT §1)
ZUP_TO_YUP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
CANONICAL_TO_CAMERA = ZUP_TO_YUP
# a limb counts as straight below 2 degrees of bend, as bent above 8 (its hinge blends between)
_STRAIGHT_LO, _STRAIGHT_HI = math.sin(math.radians(2.0)), math.sin(math.radians(8.0))
# a rest limb bent less than this has no hinge of its own: the natural one is used
_REST_BENT = math.sin(math.radians(5.0))


def unit(v) -> np.ndarray:
    """v / |v|, or zeros for a zero vector."""
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    return v / n if n > 1e-12 else v * 0.0


def frame(y, x_hint) -> np.ndarray:
    """Orthonormal columns [x, y, z]: y along `y`, x the part of `x_hint` perpendicular to it."""
    y = unit(y)
    x = np.asarray(x_hint, dtype=np.float64) - np.dot(x_hint, y) * y
    if np.linalg.norm(x) < 1e-9:                       # hint parallel to y: any perpendicular
        alt = np.array([1.0, 0, 0]) if abs(y[0]) < 0.9 else np.array([0, 0, 1.0])
        x = alt - np.dot(alt, y) * y
    x = unit(x)
    return np.column_stack([x, y, np.cross(x, y)])


def axis_rotation(axis, angle) -> np.ndarray:
    """The rotation by `angle` (radians) about `axis` (Rodrigues)."""
    x, y, z = unit(axis)
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * k @ k


def rotation_between(a, b) -> np.ndarray:
    """The smallest rotation taking direction a to direction b."""
    a, b = unit(a), unit(b)
    v = np.cross(a, b)
    c = float(np.dot(a, b))
    s = np.linalg.norm(v)
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        f = frame(a, np.array([0, 0, 1.0]) if abs(a[2]) < 0.9 else np.array([1.0, 0, 0]))
        axis = f[:, 0]
        return 2.0 * np.outer(axis, axis) - np.eye(3)
    return axis_rotation(v, math.atan2(s, c))


def slerp_identity(r, t) -> np.ndarray:
    """The fraction t of rotation r, along the shortest arc from the identity (slerp(1, q, t)).

    r is turned by angle theta in [0, pi] about its axis; the result is the turn by t * theta
    about the same axis.
    """
    r = np.asarray(r, dtype=np.float64)
    axis = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])   # 2 sin(theta) axis
    cos_theta = float(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0))
    theta = math.acos(cos_theta)
    if theta < 1e-12:
        return np.eye(3)
    if np.linalg.norm(axis) < 1e-6:                  # theta near pi: the axis from the symmetric part,
        sym = (r + np.eye(3)) / 2.0                  # = axis axis^T at theta = pi; the sign, where
        near = sym[:, int(np.argmax(np.diag(sym)))]  # it is left, from the antisymmetric part
        axis = -near if np.dot(near, axis) < 0 else near
    return axis_rotation(axis, t * theta)


def torso_frame(joints) -> np.ndarray:
    """Columns [lateral (left), up (pelvis -> neck), forward] of the torso of (14, 3) joints."""
    lateral = (unit(joints[J["left_shoulder"]] - joints[J["right_shoulder"]])
               + unit(joints[J["left_hip"]] - joints[J["right_hip"]]))
    return frame(joints[J["neck"]] - joints[J["pelvis"]], lateral)


def limb_joints(joints, side, limb):
    """The limb's three joints: shoulder, elbow, wrist or hip, knee, ankle."""
    names = ("shoulder", "elbow", "wrist") if limb == "arm" else ("hip", "knee", "ankle")
    return [joints[J[f"{side}_{n}"]] for n in names]


def rest_hinge(rest, side, limb, forward) -> np.ndarray:
    """The rest limb's hinge: its own bend if bent, else the natural bend (elbow forward, knee back)."""
    a_j, b_j, c_j = limb_joints(rest, side, limb)
    a, b = unit(b_j - a_j), unit(c_j - b_j)
    h = np.cross(a, b)
    if np.linalg.norm(h) > _REST_BENT:
        return unit(h)
    bend = forward if limb == "arm" else -forward
    return unit(np.cross(a, bend))


def segment_rotations(rest, target) -> dict:
    """Rotation of each segment, rest frame -> target frame.

    rest, target: (14, 3) joints in one space (a rig's armature space); the rotations act in it.
    """
    out = {}
    f_rest = torso_frame(rest)
    r_torso = torso_frame(target) @ f_rest.T
    out["torso"] = r_torso
    forward = f_rest[:, 2]                               # left x up
    for side, limb in LIMBS:
        upper, lower = (f"{side}_upper_{limb}", f"{side}_lower_{limb}")
        ra, rb, rc = limb_joints(rest, side, limb)
        ta, tb, tc = limb_joints(target, side, limb)
        a_r, b_r, a, b = unit(rb - ra), unit(rc - rb), unit(tb - ta), unit(tc - tb)
        h_r = rest_hinge(rest, side, limb, forward)
        carried = r_torso @ h_r
        carried = unit(carried - np.dot(carried, a) * a)
        bent = np.cross(a, b)
        s = np.linalg.norm(bent)
        w = float(np.clip((s - _STRAIGHT_LO) / (_STRAIGHT_HI - _STRAIGHT_LO), 0.0, 1.0))
        h = carried
        if w > 0:
            mixed = w * unit(bent) + (1 - w) * carried
            h = unit(mixed) if np.linalg.norm(mixed) > 1e-6 else unit(bent)
        out[upper] = frame(a, h) @ frame(a_r, h_r).T
        out[lower] = frame(b, h) @ frame(b_r, h_r).T
    return out


def chain_rotations(r, rest_vectors, share='RIGID') -> list:
    """Per-bone rotations of a chain (its bones' rest head -> tail vectors) carrying one segment
    rotation r: all r ('RIGID'), or r spread evenly along the chain ('EVEN')."""
    n = len(rest_vectors)
    if share != 'EVEN' or n == 1:
        return [r] * n
    qs = [slerp_identity(r, (i + 1) / n) for i in range(n)]
    chord = sum(q @ v for q, v in zip(qs, rest_vectors))
    correction = rotation_between(chord, r @ sum(rest_vectors))
    return [correction @ q for q in qs]


def bone_rotations(r, rest, parent_pose=None, parent_rest=None):
    """(pose, basis) of a bone turned by r: its armature-space rotation r @ rest, and the basis
    (local) rotation that gives it.

    rest: the bone's rest rotation; parent_pose, parent_rest: its parent's posed and rest
    rotations (None for a bone without a parent or one that does not inherit rotation).
    """
    pose = r @ rest
    if parent_pose is None:
        return pose, rest.T @ pose
    return pose, (parent_pose @ parent_rest.T @ rest).T @ pose


def segment_lengths(joints) -> dict:
    """{segment: length} of (14, 3) joints: a rig's own proportions, the figure's segment_lengths."""
    return dict(zip(SEGMENT_NAMES, np.linalg.norm(segment_vectors(np.asarray(joints)), axis=-1).tolist()))


# ------------------------------------------------------------------ frames

def snapped_axis(v) -> np.ndarray:
    """The coordinate axis (with its sign) nearest to v."""
    i = int(np.argmax(np.abs(v)))
    out = np.zeros(3)
    out[i] = math.copysign(1.0, v[i])
    return out


def armature_to_canonical(rest) -> np.ndarray:
    """U: the rig's armature axes snapped to (left, back, up), from its rest joints."""
    f = torso_frame(rest)
    left, up = snapped_axis(f[:, 0]), snapped_axis(f[:, 1])
    if abs(np.dot(left, up)) > 0.5:
        return np.eye(3)
    ut = np.column_stack([left, np.cross(up, left), up])    # canonical -> armature
    return ut.T


def armature_to_camera(rest) -> np.ndarray:
    """3x3 taking a rig's armature-space vectors to core's camera frame, the rig standing upright
    before the camera (rest up = camera up, rest left = image right: the front view)."""
    return CANONICAL_TO_CAMERA @ armature_to_canonical(rest)


def camera_to_armature(rest) -> np.ndarray:
    """The inverse of armature_to_camera: core's joints3d directions in the rig's armature space."""
    return armature_to_camera(rest).T


def object_rotation(camera_rotation, rest) -> np.ndarray:
    """World rotation of the rig's object: camera @ canonical->camera @ armature->canonical.

    camera_rotation: world directions of core's camera axes (world_dir = R @ core_dir).
    """
    return np.asarray(camera_rotation, dtype=np.float64) @ armature_to_camera(rest)


def camera_pitch_deg(camera_rotation, up=(0.0, 0.0, 1.0)) -> float:
    """How far a camera looks down, in degrees (core.body.pitch_rotation's sense): its axis toward
    the viewer rises by the pitch. camera_rotation as object_rotation's; up: the world's up."""
    toward = np.asarray(camera_rotation, dtype=np.float64)[:, 2]
    return math.degrees(math.asin(float(np.clip(np.dot(toward, unit(up)), -1.0, 1.0))))


def level_camera(camera_rotation, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """The camera turned level (its pitch and roll taken out, its heading kept): world directions of
    the level camera frame's axes, y the world's up. camera = level @ pitch_rotation(p).T."""
    return frame(up, np.asarray(camera_rotation, dtype=np.float64)[:, 0])


def pitched_camera(camera_rotation, pitch_deg: float, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """The camera with its heading kept, looking down by pitch_deg, without roll."""
    return level_camera(camera_rotation, up) @ pitch_rotation(math.radians(pitch_deg)).T


def object_matrix(rotation, scale, anchor_world, anchor_armature) -> np.ndarray:
    """The 4x4 world matrix rotating by `rotation`, scaling by `scale`, that puts the armature-space
    point `anchor_armature` at `anchor_world`."""
    m = np.eye(4)
    m[:3, :3] = np.asarray(rotation, dtype=np.float64) * scale
    m[:3, 3] = np.asarray(anchor_world, dtype=np.float64) - m[:3, :3] @ np.asarray(anchor_armature)
    return m


# ------------------------------------------------------------------ placement

def fit_to_markers(joints, markers):
    """(s, pelvis_px): the scale (pixels per unit) and the pelvis's pixel that put a posed rig's
    joints on the figure's markers, seen as core sees a person (scaled orthographic, Eq. 1:
    u = u0 + s x, v = v0 - s y), its rotation fixed; least squares over the visible markers.

    joints: (14, 3) the rig's posed joints in core's camera frame; markers: (14, 2) pixels, NaN
    where hidden. The rig's proportions need not be the person's: the fit is then the rig's best
    overlay, not an exact one. The figure's torso is visible (core.figure), so the fit is defined.
    """
    joints = np.asarray(joints, dtype=np.float64)
    markers = np.asarray(markers, dtype=np.float64)
    seen = ~np.isnan(markers[:, 0])
    xy = joints[seen, :2] * np.array([1.0, -1.0])         # image axes: v grows downwards
    uv = markers[seen]
    dx, du = xy - xy.mean(axis=0), uv - uv.mean(axis=0)
    s = float(np.sum(dx * du) / np.sum(dx * dx))
    offset = uv.mean(axis=0) - s * xy.mean(axis=0)
    return s, offset + s * joints[J["pelvis"], :2] * np.array([1.0, -1.0])


def marker_distances(pixels, markers) -> np.ndarray:
    """Each joint's distance in px from its marker (NaN where the marker is hidden): how well the
    placed rig overlays the figure (14, 2) each."""
    d = np.asarray(pixels, dtype=np.float64) - np.asarray(markers, dtype=np.float64)
    return np.hypot(d[:, 0], d[:, 1])
