"""Step 8: feet on the floor with Blender IK, and its bake."""

import bpy

from .. import feet
from ..reconstruction import target_armature
from ..rigs import resolve_mapping
from ..scene import image_plane
from ._base import guarded


def _feet(sides, word="foot", words="feet"):
    return f"both {words}" if len(sides) == 2 else f"the {sides[0]} {word}"


def _outside(sides):
    """The warning for knees that end outside core.limits (none: nothing to say)."""
    return f"; {_feet(sides, 'knee', 'knees')} outside the joint limits: move the pole" if sides else ""


class POSTURE_OT_add_feet_ik(bpy.types.Operator):
    """Put the feet that touch the floor on it with IK on the legs (a raised foot stays)"""
    bl_idname = "posture.add_feet_ik"
    bl_label = "Feet on Floor"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def run():
            ob = target_armature(context)
            targets, outside = feet.add_feet_ik(context, ob, resolve_mapping(ob), image_plane(context.scene))
            raised = f"; {_feet(targets.raised)} is raised and stays" if targets.raised else ""   # never both
            return f"Feet IK added: {_feet(targets.contact)} on the floor{raised}{_outside(outside)}"
        return guarded(self, run)


class POSTURE_OT_apply_feet_ik(bpy.types.Operator):
    """Bake the feet IK into the pose and remove the IK helpers"""
    bl_idname = "posture.apply_feet_ik"
    bl_label = "Apply Feet IK"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def run():
            ob = target_armature(context)
            return "Feet IK applied" + _outside(feet.apply_feet_ik(context, ob, resolve_mapping(ob)))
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
