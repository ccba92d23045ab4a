"""The sidebar tab "Posture" of the 3D View: one sub-panel per step of the artist's path."""

import bpy

from ..core.body import ROOT_DIRECTION_NAMES, SEGMENT_NAMES
from .properties import ROOT_DIRECTION_HELP
from .reconstruction import find_armature

UPRIGHT_FROM_DEG = 0.5     # an estimated pitch this large offers Stand Upright (a rig leans by it)


class _Panel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Posture"


class POSTURE_PT_main(_Panel, bpy.types.Panel):
    bl_label = "Posture"
    bl_idname = "POSTURE_PT_main"

    def draw(self, context):
        layout = self.layout
        s = context.scene.posture
        col = layout.column(align=True)
        col.label(text="1. Reference Image", icon='IMAGE_DATA')
        col.operator("posture.load_image", icon='FILEBROWSER')
        if s.image is not None:
            col.label(text=f"{s.image.name}  {s.image_width} x {s.image_height} px")
        col.prop(s, "projection", expand=True)
        if s.projection == 'PERSP':
            col.prop(s, "focal_px")
            col.prop(s, "use_principal_point")
            if s.use_principal_point:
                col.prop(s, "principal_point", text="")
        else:
            col.prop(s, "plane_size")
        col.prop(s, "image_distance")
        col.operator("posture.update_camera", icon='CAMERA_DATA')


class POSTURE_PT_markers(_Panel, bpy.types.Panel):
    bl_label = "2. Markers"
    bl_parent_id = "POSTURE_PT_main"

    def draw(self, context):
        layout = self.layout
        col = layout.column(align=True)
        col.operator("posture.place_markers", icon='RESTRICT_SELECT_OFF')
        s = context.scene.posture
        row = col.row(align=True)
        row.operator("posture.detect_markers", icon='VIEWZOOM')
        if s.reference_frames > 1:
            row.operator("posture.detect_markers", text="All Frames", icon='RENDER_ANIMATION').all_frames = True
        row = col.row(align=True)
        row.prop(s, "use_box", text="")
        row.operator("posture.set_person_box", icon='SELECT_SET').source = 'DRAW'
        row.operator("posture.set_person_box", text="", icon='PIVOT_BOUNDBOX').source = 'MARKERS'
        if s.use_box:
            sub = col.row(align=True)
            sub.prop(s, "box_min", text="")
            sub.prop(s, "box_max", text="")
        col.operator("posture.swap_left_right", icon='ARROW_LEFTRIGHT')
        row = col.row(align=True)
        row.operator("posture.import_figure", icon='IMPORT')
        row.operator("posture.export_figure", icon='EXPORT')
        layout.label(text="Blue: left   Red: right   (the person's own)")


class POSTURE_PT_root(_Panel, bpy.types.Panel):
    bl_label = "3. Root Direction"
    bl_parent_id = "POSTURE_PT_main"

    # seen from above, the person in the middle facing the bottom of the grid; each
    # button is where the camera stands
    GRID = (("6", "5", "4"), ("7", "AUTO", "3"), ("8", "1", "2"))

    def draw(self, context):
        layout = self.layout
        s = context.scene.posture
        layout.label(text="Where is the camera? (seen from above,")
        layout.label(text="the person in the middle facing down)")
        grid = layout.grid_flow(row_major=True, columns=3, even_columns=True, align=True)
        for row in self.GRID:
            for key in row:
                grid.prop_enum(s, "root_direction", key)
        if s.root_direction != 'AUTO':
            name = ROOT_DIRECTION_NAMES[int(s.root_direction) - 1]
            layout.label(text=ROOT_DIRECTION_HELP[name], icon='INFO')


class POSTURE_PT_library(_Panel, bpy.types.Panel):
    bl_label = "4. Posture Library"
    bl_parent_id = "POSTURE_PT_main"

    def draw(self, context):
        layout = self.layout
        s = context.scene.posture
        wm = context.window_manager.posture
        layout.prop(s, "library_source", text="")
        if s.library_source == 'FILES':
            box = layout.box()
            for i, p in enumerate(s.library_files):
                row = box.row(align=True)
                row.label(text=bpy.path.basename(p.path.rstrip("/\\")) or p.path, icon='FILE')
                row.operator("posture.remove_library_file", text="", icon='X').index = i
            box.operator("posture.add_library_files", icon='ADD')
            row = layout.row(align=True)
            row.prop(s, "library_step")
            row.prop(s, "library_unit")
        elif s.library_source == 'LIBRARY':
            layout.prop(s, "library_file", text="")
        elif s.library_source == 'ACTIONS':
            layout.label(text=f"{len(bpy.data.actions)} Actions in this file")
            layout.prop(s, "library_step")
        layout.operator("posture.build_library", icon='FILE_REFRESH')
        if wm.library_count >= 0:
            layout.label(text=f"{wm.library_count} postures ({wm.library_label})", icon='CHECKMARK')
        else:
            layout.label(text="Not built yet (Reconstruct builds it)")


class POSTURE_PT_armature(_Panel, bpy.types.Panel):
    bl_label = "5. Target Armature"
    bl_parent_id = "POSTURE_PT_main"

    def draw(self, context):
        layout = self.layout
        s = context.scene.posture
        layout.prop(s, "armature")
        layout.operator("posture.create_mannequin", icon='OUTLINER_OB_ARMATURE')
        ob = find_armature(context)
        if ob is None:
            layout.label(text="No armature selected")
            return
        p = ob.posture
        layout.prop(p, "rig_preset")
        layout.prop(p, "torso_share")
        layout.prop(p, "rig_is_person")
        if p.rig_preset in ('CUSTOM', 'AUTO'):
            box = layout.box()
            box.label(text="Bone mapping (bones parent first, comma separated)")
            rows = {r.name: r for r in p.bone_map}
            for name in SEGMENT_NAMES:
                row = rows.get(name)
                if row is not None:
                    box.prop(row, "bones", text=name.replace("_", " "))
            r = box.row(align=True)
            r.operator("posture.detect_bone_map", icon='VIEWZOOM')
            r.operator("posture.save_bone_map", text="", icon='EXPORT')
            r.operator("posture.load_bone_map", text="", icon='IMPORT')


class POSTURE_UL_candidates(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        layout.label(text=f"#{item.posture}  {item.source} [{item.frame}]")
        layout.label(text=f"{item.score:.3f}")
        layout.operator("posture.choose_candidate", text="", icon='PLAY').index = index


class POSTURE_PT_reconstruct(_Panel, bpy.types.Panel):
    bl_label = "6. Reconstruct"
    bl_parent_id = "POSTURE_PT_main"

    def draw(self, context):
        layout = self.layout
        s = context.scene.posture
        last = s.result
        row = layout.row(align=True)
        row.prop(s, "top_k")
        row.prop(s, "feet_on_floor", text="Core Feet")
        layout.prop(s, "pitch_source")
        layout.operator("posture.reconstruct", icon='ARMATURE_DATA')
        if last.info:
            layout.label(text=last.info)
        if last.armature is not None and s.pitch_source == 'ESTIMATE' and abs(last.pitch_deg) >= UPRIGHT_FROM_DEG:
            layout.operator("posture.stand_upright", icon='ORIENTATION_GIMBAL',
                            text=f"Stand Upright (tilt the camera {last.pitch_deg:+.1f} deg)")
        if len(last.residuals):
            col = layout.column(align=True)
            col.label(text=f"Joints from markers: mean {last.residual_mean_px:.1f} px")
            col.label(text=f"farthest: {last.residual_worst_joint.replace('_', ' ')} "
                           f"{last.residual_worst_px:.1f} px")
        if len(last.candidates):
            layout.label(text="7. Alternatives")
            layout.template_list("POSTURE_UL_candidates", "", last, "candidates", last, "candidate_index", rows=4)
            layout.label(text="Depth (toward / away from the camera)")
            col = layout.column(align=True)
            for d in last.depth_signs:
                row = col.row(align=True)
                arrow = {1: "toward", -1: "away", 0: "flat"}.get(d.sign, "?")
                row.label(text=f"{d.name.replace('_', ' ')}: {arrow}")
                row.operator("posture.flip_depth", text="Flip", icon='ARROW_LEFTRIGHT').segment = d.name


class POSTURE_PT_feet(_Panel, bpy.types.Panel):
    bl_label = "8. Feet on the Floor"
    bl_parent_id = "POSTURE_PT_main"

    def draw(self, context):
        row = self.layout.row(align=True)
        row.operator("posture.add_feet_ik", icon='CON_KINEMATIC')
        row.operator("posture.apply_feet_ik", text="Apply", icon='CHECKMARK')
        row.operator("posture.remove_feet_ik", text="", icon='X')


class POSTURE_PT_keying(_Panel, bpy.types.Panel):
    bl_label = "9. Keying"
    bl_parent_id = "POSTURE_PT_main"

    def draw(self, context):
        col = self.layout.column(align=True)
        col.operator("posture.insert_keyframe", icon='KEY_HLT')
        col.operator("posture.save_pose_asset", icon='ASSET_MANAGER')


class POSTURE_PT_shot(_Panel, bpy.types.Panel):
    bl_label = "10. Shot"
    bl_parent_id = "POSTURE_PT_main"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        scene = context.scene
        s = scene.posture
        if s.reference_frames > 1:
            layout.label(text=f"Reference: {s.reference_frames} frames from frame {s.reference_start}")
        layout.prop(s, "reference_start")
        col = layout.column(align=True)
        col.operator("posture.import_figure_folder", icon='FILE_FOLDER')
        row = col.row(align=True)
        row.operator("posture.key_markers", icon='KEY_HLT')
        skipped = scene.frame_current in {f.frame for f in s.skipped_frames}
        op = row.operator("posture.skip_frame", text="Use Frame" if skipped else "Skip Frame",
                          icon='CHECKBOX_HLT' if skipped else 'CHECKBOX_DEHLT')
        op.skip = not skipped
        col.operator("posture.track_markers", icon='TRACKER')
        col = layout.column(align=True)
        col.operator("posture.reconstruct_sequence", icon='RENDER_ANIMATION')
        col.operator("posture.export_bvh", icon='EXPORT')
        if s.shot_info:
            layout.label(text=s.shot_info)


classes = (POSTURE_UL_candidates, POSTURE_PT_main, POSTURE_PT_markers, POSTURE_PT_root, POSTURE_PT_library,
           POSTURE_PT_armature, POSTURE_PT_reconstruct, POSTURE_PT_feet, POSTURE_PT_keying, POSTURE_PT_shot)
