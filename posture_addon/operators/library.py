"""Step 4: the posture library."""

import os

import bpy
from bpy.props import CollectionProperty, IntProperty, StringProperty
from bpy.types import OperatorFileListElement

from ...core.errors import BadInput
from .. import library as lib_mod
from ._base import guarded


class POSTURE_OT_add_library_files(bpy.types.Operator):
    """Add BVH files (or a folder of them) to the posture library's sources"""
    bl_idname = "posture.add_library_files"
    bl_label = "Add BVH Files"
    bl_options = {'REGISTER', 'UNDO'}

    filepath: StringProperty(subtype='FILE_PATH', options={'SKIP_SAVE'})
    directory: StringProperty(subtype='DIR_PATH', options={'SKIP_SAVE'})
    files: CollectionProperty(type=OperatorFileListElement, options={'HIDDEN', 'SKIP_SAVE'})
    filter_glob: StringProperty(default="*.bvh;*.npz", options={'HIDDEN'})

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        def run():
            paths = [os.path.join(self.directory, f.name) for f in self.files if f.name]
            if not paths:
                paths = [self.filepath or self.directory]
            paths = [bpy.path.abspath(p) for p in paths if p]
            missing = [p for p in paths if not os.path.exists(p)]
            if not paths or missing:
                raise BadInput(missing[0] if missing else "BVH files", "no such file or folder")
            s = context.scene.posture
            have = {p.path for p in s.library_files}
            for p in paths:
                if p not in have:
                    s.library_files.add().path = p
            s.library_source = 'FILES'
            return f"{len(s.library_files)} library source(s)"
        return guarded(self, run)


class POSTURE_OT_remove_library_file(bpy.types.Operator):
    """Remove a BVH source from the posture library"""
    bl_idname = "posture.remove_library_file"
    bl_label = "Remove"
    bl_options = {'REGISTER', 'UNDO'}
    index: IntProperty(default=-1)

    def execute(self, context):
        files = context.scene.posture.library_files
        if not 0 <= self.index < len(files):
            self.report({'ERROR'}, "Library: no such source")
            return {'CANCELLED'}
        files.remove(self.index)
        return {'FINISHED'}


class POSTURE_OT_build_library(bpy.types.Operator):
    """Build the posture library from the chosen source (kept for the session)"""
    bl_idname = "posture.build_library"
    bl_label = "Build Library"

    def execute(self, context):
        def run():
            lib, label = lib_mod.build(context.scene, context.window_manager, force=True)
            wm = context.window_manager.posture
            wm.library_count, wm.library_label = len(lib), label
            return f"Library: {len(lib)} postures ({label})"
        return guarded(self, run)


classes = (POSTURE_OT_add_library_files, POSTURE_OT_remove_library_file, POSTURE_OT_build_library)
