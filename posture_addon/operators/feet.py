"""Step 8: feet on the floor with Blender IK, and its bake."""

import bpy

from .. import feet
from ..reconstruction import target_armature
from ..rigs import resolve_mapping
from ..scene import image_plane
from ._base import guarded


class POSTURE_OT_add_feet_ik(bpy.types.Operator):
    """Put both feet on the floor with IK on the legs (floor through the ankle nearer the pelvis)"""
    bl_idname = "posture.add_feet_ik"
    bl_label = "Feet on Floor"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def run():
            ob = target_armature(context)
            mapping = resolve_mapping(ob)
            plane = image_plane(context.scene)
            floor, fulcrum = feet.add_feet_ik(context, ob, mapping, plane)
            return f"Feet IK added; floor through the {fulcrum} ankle"
        return guarded(self, run)


class POSTURE_OT_apply_feet_ik(bpy.types.Operator):
    """Bake the feet IK into the pose and remove the IK helpers"""
    bl_idname = "posture.apply_feet_ik"
    bl_label = "Apply Feet IK"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def run():
            feet.apply_feet_ik(context, target_armature(context))
            return "Feet IK applied"
        return guarded(self, run)


class POSTURE_OT_remove_feet_ik(bpy.types.Operator):
    """Remove the feet IK helpers without applying them"""
    bl_idname = "posture.remove_feet_ik"
    bl_label = "Remove Feet IK"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def run():
            feet.remove_feet_ik(target_armature(context))
        return guarded(self, run)


classes = (POSTURE_OT_add_feet_ik, POSTURE_OT_apply_feet_ik, POSTURE_OT_remove_feet_ik)
