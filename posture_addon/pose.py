"""Bone orientations from core's joints3d, and the armature's placement.

Full orientations, not just directions (issue 4, step 6):
- direction: each bone chain of a segment points from the segment's parent
  joint to its child joint;
- twist of a limb: from its bending plane, the hinge h = unit(upper x lower),
  shared by the upper and the lower bone; where the limb is (nearly) straight
  the hinge is the rest hinge carried along by the torso, i.e. the rest twist
  (blended smoothly between 2 and 8 degrees of bend). The rest hinge is the
  rig's own bend where the rest limb is bent, else the natural one: elbows bend
  forward, knees backward;
- twist of the torso: from the shoulder and hip lines,
  lateral = unit(l_shoulder - r_shoulder) + unit(l_hip - r_hip), made
  perpendicular to the torso;
- several bones on one segment (a spine of three bones for the torso):
  Object.posture.torso_share 'RIGID' (default, the paper's rigid torso) gives
  every bone of the chain the same armature-space rotation (the first bone
  turns, the others keep their rest pose relative to it); 'EVEN' spreads the
  rotation evenly along the chain (slerp i/n) and then turns the whole chain
  by the small rotation that puts its end back on the segment's direction.

Each segment's rotation R maps the rest frame (direction, hinge or lateral) to
the target frame, so a bone's pose matrix in armature space is R @ rest.

The armature object is set upright before the camera (its rest "up" along the
camera's up, its rest "left" along image right for the front view) and then
placed: orthographic, scaled by result.scale * k (pixels per unit times plane
units per pixel) with the pelvis on the pelvis marker's ray at half the image
distance; perspective, kept at its scale and slid along the pelvis ray to the
depth where the rig's size in pixels equals result.scale.
"""

from __future__ import annotations

import math

import numpy as np
from mathutils import Matrix, Quaternion

from ..core.body import JOINT_INDEX as J, SEGMENT_NAMES

# rig canonical (x = left, y = back, z = up; Blender's habit: facing -Y) -> core camera frame
CANONICAL_TO_CAMERA = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
LIMBS = (("left", "arm"), ("right", "arm"), ("left", "leg"), ("right", "leg"))
_STRAIGHT_LO, _STRAIGHT_HI = math.sin(math.radians(2.0)), math.sin(math.radians(8.0))


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    return v / n if n > 1e-12 else v * 0.0


def frame(y, x_hint):
    """Orthonormal columns [x, y, z]: y along `y`, x the part of `x_hint` perpendicular to it."""
    y = unit(y)
    x = np.asarray(x_hint, dtype=np.float64) - np.dot(x_hint, y) * y
    if np.linalg.norm(x) < 1e-9:                       # hint parallel to y: any perpendicular
        alt = np.array([1.0, 0, 0]) if abs(y[0]) < 0.9 else np.array([0, 0, 1.0])
        x = alt - np.dot(alt, y) * y
    x = unit(x)
    return np.column_stack([x, y, np.cross(x, y)])


def rotation_between(a, b):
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
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k * ((1 - c) / (s * s))


def torso_frame(joints):
    lateral = (unit(joints[J["left_shoulder"]] - joints[J["right_shoulder"]])
               + unit(joints[J["left_hip"]] - joints[J["right_hip"]]))
    return frame(joints[J["neck"]] - joints[J["pelvis"]], lateral)


def limb_joints(joints, side, limb):
    names = ("shoulder", "elbow", "wrist") if limb == "arm" else ("hip", "knee", "ankle")
    return [joints[J[f"{side}_{n}"]] for n in names]


def rest_hinge(rest, side, limb, forward):
    """The rest limb's hinge: its own bend if bent, else the natural bend (elbow forward, knee back)."""
    a_j, b_j, c_j = limb_joints(rest, side, limb)
    a, b = unit(b_j - a_j), unit(c_j - b_j)
    h = np.cross(a, b)
    if np.linalg.norm(h) > math.sin(math.radians(5.0)):
        return unit(h)
    bend = forward if limb == "arm" else -forward
    return unit(np.cross(a, bend))


def segment_rotations(rest, target):
    """Armature-space rotation of each segment, rest frame -> target frame.

    rest, target: (14, 3) joints in the same (armature) space.
    """
    out = {}
    f_rest = torso_frame(rest)
    r_torso = torso_frame(target) @ f_rest.T
    out["torso"] = r_torso
    forward = np.cross(f_rest[:, 0], f_rest[:, 1])      # left x up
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


def _slerp_identity(r, t):
    q = Matrix(r.tolist()).to_quaternion()
    return np.array(Quaternion().slerp(q, t).to_matrix())


def chain_rotations(r, rest_vectors, share):
    """Per-bone armature-space rotations of a chain carrying one segment rotation r."""
    n = len(rest_vectors)
    if share != 'EVEN' or n == 1:
        return [r] * n
    qs = [_slerp_identity(r, (i + 1) / n) for i in range(n)]
    chord = sum(q @ v for q, v in zip(qs, rest_vectors))
    correction = rotation_between(chord, r @ sum(rest_vectors))
    return [correction @ q for q in qs]


# ------------------------------------------------------------------ armature space

def snapped_axis(v):
    i = int(np.argmax(np.abs(v)))
    out = np.zeros(3)
    out[i] = math.copysign(1.0, v[i])
    return out


def armature_to_canonical(rest):
    """U: the rig's armature axes snapped to (left, back, up), from its rest joints."""
    f = torso_frame(rest)
    left, up = snapped_axis(f[:, 0]), snapped_axis(f[:, 1])
    if abs(np.dot(left, up)) > 0.5:
        return np.eye(3)
    ut = np.column_stack([left, np.cross(up, left), up])    # canonical -> armature
    return ut.T


def object_rotation(plane_rotation, rest):
    """World rotation of the armature object: camera @ canonical->camera @ armature->canonical."""
    return plane_rotation @ CANONICAL_TO_CAMERA @ armature_to_canonical(rest)


def camera_to_armature(plane_rotation, rest):
    """3x3 taking core camera-frame vectors to armature space (given object_rotation)."""
    return object_rotation(plane_rotation, rest).T @ plane_rotation


# ------------------------------------------------------------------ writing the pose

def _rot3(m):
    return np.array(m.to_3x3().normalized())


def _set_rotation(pb, basis):
    q = Matrix(basis.tolist()).to_quaternion()
    mode = pb.rotation_mode
    if mode == 'QUATERNION':
        if q.dot(pb.rotation_quaternion) < 0:
            q.negate()
        pb.rotation_quaternion = q
    elif mode == 'AXIS_ANGLE':
        axis, angle = q.to_axis_angle()
        pb.rotation_axis_angle = (angle, *axis)
    else:
        pb.rotation_euler = q.to_euler(mode, pb.rotation_euler)


def pose_levels(mapping):
    return ([["torso"]],
            [[f"{s}_upper_{l}" for s, l in LIMBS]],
            [[f"{s}_lower_{l}" for s, l in LIMBS]])


def apply_pose(ob, mapping, target_arm, share='RIGID', view_layer=None):
    """Pose armature `ob` so that its mapped segments follow `target_arm` (14, 3, armature space).

    Returns the armature-space rotations set on each mapped bone.
    """
    from .rigs import rest_joints
    rest = rest_joints(ob, mapping)
    rots = segment_rotations(rest, target_arm)
    bones = ob.data.bones
    pbs = ob.pose.bones
    posed = {}
    for level, (segments,) in enumerate(pose_levels(mapping)):
        if level < 2 and view_layer is not None:
            view_layer.update()   # unmapped parents (clavicles, hips, Rigify MCH) follow the level above
        for seg in segments:
            chain = mapping.segments[seg]
            vectors = [np.array(bones[b].tail_local - bones[b].head_local) for b in chain]
            for bname, r in zip(chain, chain_rotations(rots[seg], vectors, share)):
                bone, pb = bones[bname], pbs[bname]
                rest_rot = _rot3(bone.matrix_local)
                want = r @ rest_rot
                parent = bone.parent
                if parent is None or not bone.use_inherit_rotation:
                    basis = rest_rot.T @ want
                else:
                    parent_pose = posed.get(parent.name)
                    if parent_pose is None:
                        parent_pose = _rot3(pbs[parent.name].matrix)
                    rel = _rot3(parent.matrix_local).T @ rest_rot
                    basis = (parent_pose @ rel).T @ want
                pb.location = (0.0, 0.0, 0.0)
                pb.scale = (1.0, 1.0, 1.0)
                _set_rotation(pb, basis)
                posed[bname] = want
    if view_layer is not None:
        view_layer.update()
    return posed


def place_armature(ob, plane, result, rest, pelvis_pose):
    """Put the armature before the reference camera so its joints fall on the markers."""
    rot = object_rotation(plane.rotation(), rest)
    if plane.ortho:
        s = float(result.scale) * plane.k
        depth = plane.distance / 2.0
    else:
        s = float(np.mean(ob.matrix_world.to_scale()))
        depth = s * plane.distance / (plane.k * float(result.scale))
    pelvis_world = np.array(plane.pixels_to_world(result.pelvis_px, depth))
    loc = pelvis_world - s * rot @ np.asarray(pelvis_pose)
    m = np.eye(4)
    m[:3, :3] = rot * s
    m[:3, 3] = loc
    ob.matrix_world = Matrix(m.tolist())
    return s


def posed_joints(ob, mapping, world=True):
    """(14, 3) joints of the evaluated pose (world space, or armature space)."""
    out = np.zeros((14, 3))
    mw = ob.matrix_world
    for name, (bone, end) in mapping.joints.items():
        pb = ob.pose.bones[bone]
        p = pb.head if end == "head" else pb.tail
        out[J[name]] = mw @ p if world else p
    return out


SEGMENTS = SEGMENT_NAMES
