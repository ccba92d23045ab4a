"""Export the shot as BVH with Blender's own exporter (the io_anim_bvh add-on, bundled).

Blender's exporter writes the pose in the armature's own space only, but the shot's travel is on the
armature object (Reconstruct Sequence keys its location, rotation and scale per frame). So the file is
written from a temporary copy of the armature (and of its bones, made plain: no constraints, each
inheriting all of its parent's transform as a BVH joint does) whose root carries the object's
placement: the evaluated pose (constraints, IK and drivers included) is baked frame by frame into the
copy's own Action, the exporter runs on the copy, and the copy, its bones and its Action are removed
whatever happens, the frame set back.
"""

import os

import addon_utils
import bpy
from bpy.props import IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper
from mathutils import Matrix

from ...core.errors import BadInput
from .. import keying
from ..reconstruction import target_armature
from ._base import guarded

EXPORTER = "io_anim_bvh"
WHERE = "Export BVH"
# the exporter's own bounds on its global_scale (io_anim_bvh's ExportBVH.global_scale)
SCALE_RANGE = (1e-4, 1e6)


def _keyed_range(ob):
    """First and last keyed frame of the armature's Action; BadInput where it has none."""
    fcurves = keying.fcurves_of(ob)
    frames = [k.co[0] for fc in (fcurves or ()) for k in fc.keyframe_points]
    if not frames:
        raise BadInput(WHERE, f"the armature {ob.name!r} has no keys: reconstruct the sequence first")
    return int(round(min(frames))), int(round(max(frames)))


def _sample(scene, ob, frames):
    """Per frame: the object's rotation and scale, the root's head (armature space and world), and every
    bone's pose matrix as evaluated (constraints, IK and drivers included)."""
    root = next((b.name for b in ob.data.bones if b.parent is None), None)   # as the exporter picks it
    if root is None:
        raise BadInput(WHERE, f"the armature {ob.name!r} has no bones")
    samples = []
    for frame in frames:
        scene.frame_set(frame)
        _, rotation, scale = ob.matrix_world.decompose()
        head = ob.pose.bones[root].head.copy()
        poses = {pb.name: pb.matrix.copy() for pb in ob.pose.bones}
        samples.append((rotation.to_matrix().to_4x4(), tuple(scale), head, ob.matrix_world @ head, poses))
    return samples


def _uniform_scale(samples):
    """The one scale the skeleton is written at: the object's, averaged over its axes and the frames."""
    scales = [s[1] for s in samples]
    if min(min(s) for s in scales) <= 0.0:
        raise BadInput(WHERE, "the armature is mirrored or flat (a scale at or below 0): a BVH cannot carry it")
    scale = sum(sum(s) for s in scales) / (3.0 * len(scales))
    if not SCALE_RANGE[0] <= scale <= SCALE_RANGE[1]:
        raise BadInput(WHERE, f"the armature's scale {scale:g} is outside what the exporter takes "
                              f"({SCALE_RANGE[0]:g} to {SCALE_RANGE[1]:g})")
    return scale


def _placed_bases(bones, samples, scale):
    """Every bone's basis per frame on a copy whose bones inherit fully (the BVH's own hierarchy): its
    pose matrix moved by the placement (the pose turned by the object's rotation about the root, the
    root at its world position over `scale`, which the exporter's global_scale multiplies back), taken
    relative to its parent's as Blender composes them: pose = parent's pose @ rest offset @ basis."""
    offsets = {b.name: b.matrix_local if b.parent is None else b.parent.matrix_local.inverted() @ b.matrix_local
               for b in bones}
    out = []
    for rotation, _, head, head_world, poses in samples:
        placement = Matrix.Translation(head_world / scale) @ rotation @ Matrix.Translation(-head)
        placed = {name: placement @ m for name, m in poses.items()}
        bases = {}
        for b in bones:
            rest = offsets[b.name] if b.parent is None else placed[b.parent.name] @ offsets[b.name]
            bases[b.name] = rest.inverted() @ placed[b.name]
        out.append(bases)
    return out


def _plain(context, copy):
    """Link the copy into the scene and make it plain: no constraints, and bones inheriting location,
    rotation and scale from their parents as a BVH's joints do."""
    context.scene.collection.objects.link(copy)
    for bone in copy.data.bones:
        bone.use_inherit_rotation, bone.inherit_scale = True, 'FULL'
        bone.use_local_location, bone.use_relative_parent = True, False
    for pb in copy.pose.bones:
        for c in list(pb.constraints):
            pb.constraints.remove(c)


def _key(copy, frames, bases):
    """Key the copy's bones with `bases` on `frames`, in bulk into an Action of its own."""
    names = [pb.name for pb in copy.pose.bones]
    rows = []
    for basis in bases:
        for name in names:
            copy.pose.bones[name].matrix_basis = basis[name]
        rows.append(keying.pose_channels(copy, names))
    keying.ensure_action(copy, f"{copy.name} BVH export")
    keying.set_channel_keys(copy, frames, rows)


def export_bvh(context, path, frame_start=-1, frame_end=-1):
    scene = context.scene
    ob = target_armature(context)
    first, last = _keyed_range(ob)
    start = first if frame_start < 0 else frame_start
    end = last if frame_end < 0 else frame_end
    if end < start:
        raise BadInput(WHERE, f"the range ends at {end} before it starts at {start}")
    folder = os.path.dirname(path) or "."
    if not os.path.isdir(folder):
        raise BadInput(path, "the folder does not exist")
    frames = list(range(start, end + 1))
    current = scene.frame_current
    try:
        samples = _sample(scene, ob, frames)
    finally:
        scene.frame_set(current)
    scale = _uniform_scale(samples)
    if not addon_utils.check(EXPORTER)[1]:
        addon_utils.enable(EXPORTER)
    copy = ob.copy()            # the same bones and rotation modes, on a copy of the armature data
    copy.animation_data_clear()
    copy.data = ob.data.copy()
    try:
        _plain(context, copy)
        _key(copy, frames, _placed_bases(copy.data.bones, samples, scale))
        with context.temp_override(object=copy, active_object=copy, selected_objects=[copy]):
            done = bpy.ops.export_anim.bvh(filepath=path, frame_start=start, frame_end=end, global_scale=scale)
    finally:
        action = copy.animation_data.action if copy.animation_data else None
        armature = copy.data
        bpy.data.objects.remove(copy)
        bpy.data.armatures.remove(armature)
        if action is not None:
            bpy.data.actions.remove(action)
        scene.frame_set(current)
    if done != {'FINISHED'}:
        raise BadInput(path, "Blender's BVH exporter did not write it")
    return f"Exported {ob.name} frames {start} to {end} to {os.path.basename(path)}"


class POSTURE_OT_export_bvh(bpy.types.Operator, ExportHelper):
    """Export the armature's animation, with its placement in the scene, as BVH with Blender's exporter.

    What the file carries of the placement: the root (the first bone without a parent; where there are
    several, the exporter puts them under a still root at the origin) moves and turns as it does in the
    world, in world units and Blender's axes (Z up, as Blender's exporter writes them). A BVH has no
    scale channel and its bones keep their lengths, so the skeleton is written at one uniform scale, the
    object's averaged over its three axes and the exported frames. Where the scale is uniform and the
    same on every frame, every joint lands where it is in the scene. Where it changes over the shot
    (Reconstruct Sequence fits it to each frame's markers), the root still lands where it is and each
    joint's offset from the root is the scene's times that mean over the frame's scale. A scale that
    differs between the axes is written as its mean; a mirrored one is refused. A bone a constraint
    stretches keeps its rest length as well.
    """
    bl_idname = "posture.export_bvh"
    bl_label = "Export BVH"
    bl_description = "Export the armature's animation, with its placement in the scene, as BVH"
    filename_ext = ".bvh"
    filter_glob: StringProperty(default="*.bvh", options={'HIDDEN'})
    frame_start: IntProperty(name="Start", default=-1, description="First frame (-1: the first key)")
    frame_end: IntProperty(name="End", default=-1, description="Last frame (-1: the last key)")

    def execute(self, context):
        return guarded(self, export_bvh, context, bpy.path.abspath(self.filepath), self.frame_start,
                       self.frame_end)


classes = (POSTURE_OT_export_bvh,)
