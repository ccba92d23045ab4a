"""Step 9: keyframes and pose assets."""

import bpy
from bpy.props import IntProperty, StringProperty

from ...core.errors import BadInput
from .. import keying
from ..reconstruction import target_armature
from ..rigs import resolve_mapping
from ._base import frame_or_current, guarded


class POSTURE_OT_insert_keyframe(bpy.types.Operator):
    """Key the pose (mapped bones and the armature's placement) at the current frame"""
    bl_idname = "posture.insert_keyframe"
    bl_label = "Insert Keyframe"
    bl_options = {'REGISTER', 'UNDO'}

    frame: IntProperty(name="Frame", default=-1, description="Frame to key (-1: the current frame)")

    def execute(self, context):
        def run():
            ob = target_armature(context)
            mapping = resolve_mapping(ob)
            frame = frame_or_current(context, self.frame)
            keying.insert_pose_keyframe(ob, mapping.bones(), frame)
            return f"Keyed {ob.name} at frame {frame}"
        return guarded(self, run)


class POSTURE_OT_save_pose_asset(bpy.types.Operator):
    """Save the pose as a pose asset (an Action marked as an asset, for the Pose Library)"""
    bl_idname = "posture.save_pose_asset"
    bl_label = "Save Pose Asset"
    bl_options = {'REGISTER', 'UNDO'}

    name: StringProperty(name="Name", default="Posture Pose")

    def execute(self, context):
        def run():
            if not self.name.strip():
                raise BadInput("Pose asset", "give it a name")
            ob = target_armature(context)
            mapping = resolve_mapping(ob)
            action = keying.create_pose_asset(ob, mapping.bones(), self.name.strip())
            return f"Pose asset {action.name!r} saved in this file"
        return guarded(self, run)


classes = (POSTURE_OT_insert_keyframe, POSTURE_OT_save_pose_asset)
