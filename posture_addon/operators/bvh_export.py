"""Export the shot as BVH with Blender's own exporter (the io_anim_bvh add-on, bundled)."""

import os

import addon_utils
import bpy
from bpy.props import IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from ...core.errors import BadInput
from .. import keying
from ..reconstruction import target_armature
from ._base import guarded

EXPORTER = "io_anim_bvh"


def _keyed_range(ob):
    """First and last keyed frame of the armature's Action; BadInput where it has none."""
    fcurves = keying.fcurves_of(ob)
    frames = [k.co[0] for fc in (fcurves or ()) for k in fc.keyframe_points]
    if not frames:
        raise BadInput("Export BVH", f"the armature {ob.name!r} has no keys: reconstruct the sequence first")
    return int(round(min(frames))), int(round(max(frames)))


def export_bvh(context, path, frame_start=-1, frame_end=-1):
    ob = target_armature(context)
    first, last = _keyed_range(ob)
    start = first if frame_start < 0 else frame_start
    end = last if frame_end < 0 else frame_end
    if end < start:
        raise BadInput("Export BVH", f"the range ends at {end} before it starts at {start}")
    folder = os.path.dirname(path) or "."
    if not os.path.isdir(folder):
        raise BadInput(path, "the folder does not exist")
    if not addon_utils.check(EXPORTER)[1]:
        addon_utils.enable(EXPORTER)
    with context.temp_override(object=ob, active_object=ob, selected_objects=[ob]):
        done = bpy.ops.export_anim.bvh(filepath=path, frame_start=start, frame_end=end)
    if done != {'FINISHED'}:
        raise BadInput(path, "Blender's BVH exporter did not write it")
    return f"Exported {ob.name} frames {start} to {end} to {os.path.basename(path)}"


class POSTURE_OT_export_bvh(bpy.types.Operator, ExportHelper):
    """Export the armature's animation as BVH with Blender's exporter (the pose in the armature's own
    space: the exporter leaves out the object's placement)"""
    bl_idname = "posture.export_bvh"
    bl_label = "Export BVH"
    filename_ext = ".bvh"
    filter_glob: StringProperty(default="*.bvh", options={'HIDDEN'})
    frame_start: IntProperty(name="Start", default=-1, description="First frame (-1: the first key)")
    frame_end: IntProperty(name="End", default=-1, description="Last frame (-1: the last key)")

    def execute(self, context):
        return guarded(self, export_bvh, context, bpy.path.abspath(self.filepath), self.frame_start,
                       self.frame_end)


classes = (POSTURE_OT_export_bvh,)
