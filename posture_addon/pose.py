"""Writing core's joints3d to a rig's bones, and reading the posed joints back.

The rotations are core.retarget's; this module only reads the bones' rest
matrices, writes each bone's basis rotation in its own rotation mode, and
places the armature object where scene.py's image plane says.

Bones are written a level at a time (the torso, the upper limbs, the lower
limbs) with the depsgraph updated in between, so that bones the mapping does
not name (clavicles, hips, Rigify's MCH bones) follow the level above before
the next level reads its parents' pose.

A generated Rigify rig's limbs follow their IK controls until the limb's IK_FK
switch is 1 (GUIDE.md), while the mapping poses the FK controls: the limbs are
switched to FK before they are posed (rigs.use_fk_limbs).
"""

from __future__ import annotations

import numpy as np
from mathutils import Matrix

from ..core.body import JOINT_INDEX as J
from ..core.retarget import LIMBS, bone_rotations, chain_rotations, segment_rotations
from .rigs import rest_joints, use_fk_limbs
from .scene import armature_to_world

# parents first: each level reads the pose of the one before
LEVELS = (("torso",),
          tuple(f"{s}_upper_{limb}" for s, limb in LIMBS),
          tuple(f"{s}_lower_{limb}" for s, limb in LIMBS))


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


def apply_pose(ob, mapping, target_arm, share='RIGID', view_layer=None):
    """Pose armature `ob` so that its mapped segments follow `target_arm` (14, 3, armature space).

    Returns the armature-space rotations set on each mapped bone.
    """
    use_fk_limbs(ob, mapping)
    rots = segment_rotations(rest_joints(ob, mapping), target_arm)
    bones = ob.data.bones
    pbs = ob.pose.bones
    posed = {}
    for segments in LEVELS:
        if view_layer is not None:
            view_layer.update()
        for seg in segments:
            chain = mapping.segments[seg]
            vectors = [np.array(bones[b].tail_local - bones[b].head_local) for b in chain]
            for bname, r in zip(chain, chain_rotations(rots[seg], vectors, share)):
                bone, pb = bones[bname], pbs[bname]
                rest = _rot3(bone.matrix_local)
                parent = bone.parent
                if parent is None or not bone.use_inherit_rotation:
                    posed[bname], basis = bone_rotations(r, rest)
                else:
                    parent_pose = posed.get(parent.name)
                    if parent_pose is None:
                        parent_pose = _rot3(pbs[parent.name].matrix)
                    posed[bname], basis = bone_rotations(r, rest, parent_pose, _rot3(parent.matrix_local))
                pb.location = (0.0, 0.0, 0.0)
                pb.scale = (1.0, 1.0, 1.0)
                _set_rotation(pb, basis)
    if view_layer is not None:
        view_layer.update()
    return posed


def place_armature(ob, plane, px_scale, pelvis_px, rest, pelvis_pose):
    """Put the armature before the reference camera, px_scale pixels per armature unit, its pelvis on
    pelvis_px (core.retarget.fit_to_markers); returns its scale."""
    matrix, scale = plane.armature_placement(px_scale, pelvis_px, rest, pelvis_pose,
                                             sum(ob.matrix_world.to_scale()) / 3.0)
    ob.matrix_world = Matrix(matrix.tolist())
    return scale


def posed_joints(ob, mapping, world=True):
    """(14, 3) joints of the evaluated pose (world space, or armature space)."""
    out = np.zeros((14, 3))
    for name, (bone, end) in mapping.joints.items():
        pb = ob.pose.bones[bone]
        out[J[name]] = pb.head if end == "head" else pb.tail
    return armature_to_world(ob, out) if world else out
