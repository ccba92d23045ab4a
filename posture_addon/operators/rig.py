"""Step 5: the target armature, the mannequin, the bone mapping."""

import bpy
from bpy.props import StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ...core.errors import BadInput
from .. import rigs
from ..reconstruction import target_armature
from ._base import guarded


class POSTURE_OT_create_mannequin(bpy.types.Operator):
    """Add a clean armature with a simple body, mapped for Posture"""
    bl_idname = "posture.create_mannequin"
    bl_label = "Create Mannequin"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def run():
            if context.mode != 'OBJECT':
                raise BadInput("Create mannequin", "switch to Object Mode first")
            ob = rigs.create_mannequin(context)
            context.scene.posture.armature = ob
            return f"Created {ob.name}"
        return guarded(self, run)


class POSTURE_OT_detect_bone_map(bpy.types.Operator):
    """Fill the bone mapping table from the rig's recognised preset (or the chosen one)"""
    bl_idname = "posture.detect_bone_map"
    bl_label = "Fill Mapping"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def run():
            ob = target_armature(context)
            names = [b.name for b in ob.data.bones]
            preset = ob.posture.rig_preset
            if preset in ('AUTO', 'CUSTOM'):
                preset = rigs.detect_preset(names)
            mapping = rigs.preset_mapping(preset, names) if preset else None
            if mapping is None:
                rigs.ensure_table_rows(ob)
                ob.posture.rig_preset = 'CUSTOM'
                return "No preset recognises these bones: fill the mapping table by hand"
            rigs.fill_table(ob, mapping)
            return f"Mapping filled from the {preset.replace('_', ' ').title()} preset"
        return guarded(self, run)


class POSTURE_OT_save_bone_map(bpy.types.Operator, ExportHelper):
    """Save the bone mapping table as JSON"""
    bl_idname = "posture.save_bone_map"
    bl_label = "Save Mapping"
    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={'HIDDEN'})

    def execute(self, context):
        def run():
            ob = target_armature(context)
            try:
                rigs.save_table(ob, bpy.path.abspath(self.filepath))
            except OSError as exc:
                raise BadInput(self.filepath, f"cannot write ({exc.strerror or exc})") from None
        return guarded(self, run)


class POSTURE_OT_load_bone_map(bpy.types.Operator, ImportHelper):
    """Load a bone mapping table from JSON (the rig's preset becomes Custom)"""
    bl_idname = "posture.load_bone_map"
    bl_label = "Load Mapping"
    bl_options = {'REGISTER', 'UNDO'}
    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={'HIDDEN'})

    def execute(self, context):
        def run():
            ob = target_armature(context)
            segments = rigs.load_table(bpy.path.abspath(self.filepath))
            ob.posture.bone_map.clear()
            for s, bones in segments.items():
                row = ob.posture.bone_map.add()
                row.name, row.bones = s, ", ".join(bones)
            ob.posture.rig_preset = 'CUSTOM'
        return guarded(self, run)


classes = (POSTURE_OT_create_mannequin, POSTURE_OT_detect_bone_map, POSTURE_OT_save_bone_map,
           POSTURE_OT_load_bone_map)
