"""Step 2: markers. The modal placement's logic is PlacementState (plain, tested without a mouse)."""

import bpy
import numpy as np

from ...core.body import JOINTS
from ...core.errors import BadInput
from .. import scene as sc
from .. import shot
from ._base import guarded


class PlacementState:
    """Click order, hide, back and cancel of "Place Markers", without Blender."""

    def __init__(self, points=None):
        before = np.full((len(JOINTS), 2), np.nan) if points is None else np.array(points, dtype=np.float64)
        self.before = before.copy()
        self.points = before.copy()
        self.index = 0
        self.cancelled = False

    @property
    def current(self):
        return JOINTS[self.index] if self.index < len(JOINTS) else None

    @property
    def done(self):
        return self.index >= len(JOINTS)

    def click(self, uv):
        if self.done:
            return
        self.points[self.index] = uv
        self.index += 1

    def hide(self):
        if self.done:
            return
        self.points[self.index] = np.nan
        self.index += 1

    def back(self):
        if self.index > 0:
            self.index -= 1
            self.points[self.index] = self.before[self.index]

    def cancel(self):
        self.cancelled = True
        self.points = self.before.copy()

    def prompt(self):
        if self.done:
            return "All 14 joints placed"
        name = self.current.replace("_", " ")
        return (f"Posture: click the {name} ({self.index + 1}/{len(JOINTS)})  |  "
                "H: hidden  |  Backspace: back  |  Esc: cancel")


def _snapshot(scene):
    snap = {}
    for j, ob in sc.marker_objects(scene).items():
        snap[j] = (ob.location.copy(), ob.matrix_parent_inverse.copy(), ob.posture.hidden, ob.parent)
    return snap


def _restore(scene, snap):
    for j, ob in list(sc.marker_objects(scene).items()):
        if j not in snap:
            bpy.data.objects.remove(ob, do_unlink=True)
            continue
        loc, inv, hidden, parent = snap[j]
        ob.parent = parent
        ob.matrix_parent_inverse = inv
        ob.location = loc
        ob.posture.hidden = hidden


class POSTURE_OT_place_markers(bpy.types.Operator):
    """Click the 14 joints on the photo in turn (H: hidden, Backspace: back, Esc: cancel)"""
    bl_idname = "posture.place_markers"
    bl_label = "Place Markers"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.area is not None and context.area.type == 'VIEW_3D' and context.scene.posture.camera

    def invoke(self, context, event):
        scene = context.scene
        try:
            plane = sc.image_plane(scene)
        except BadInput as exc:
            self.report({'ERROR'}, str(exc))
            return {'CANCELLED'}
        self._snap = _snapshot(scene)
        existing = sc.read_markers(scene, plane, require_all=False)
        self.state = PlacementState(existing)
        # every marker exists from the start so that each click only moves one
        sc.write_markers(scene, existing, plane)
        self._set_prompt(context)
        context.window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _set_prompt(self, context):
        text = self.state.prompt()
        context.area.header_text_set(text)
        if context.workspace is not None:
            context.workspace.status_text_set(text)

    def _finish(self, context):
        context.area.header_text_set(None)
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        context.area.tag_redraw()

    def modal(self, context, event):
        scene = context.scene
        plane = sc.image_plane(scene)
        if event.type in {'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE', 'TRACKPADPAN', 'TRACKPADZOOM'}:
            return {'PASS_THROUGH'}
        if event.value != 'PRESS':
            return {'RUNNING_MODAL'}
        if event.type in {'ESC', 'RIGHTMOUSE'}:
            self.state.cancel()
            _restore(scene, self._snap)
            self._finish(context)
            return {'CANCELLED'}
        if event.type == 'LEFTMOUSE':
            uv = self._pixels(context, event, plane)
            if uv is None:
                return {'RUNNING_MODAL'}
            self.state.click(uv)
        elif event.type == 'H':
            self.state.hide()
        elif event.type == 'BACK_SPACE':
            self.state.back()
        else:
            return {'RUNNING_MODAL'}
        sc.write_markers(scene, self.state.points, plane)
        if self.state.done:
            shot.key_if_shot(scene, plane)
            self._finish(context)
            return {'FINISHED'}
        self._set_prompt(context)
        context.area.tag_redraw()
        return {'RUNNING_MODAL'}

    @staticmethod
    def _pixels(context, event, plane):
        from bpy_extras import view3d_utils
        region, rv3d = context.region, context.region_data
        if region is None or rv3d is None:
            return None
        coord = (event.mouse_region_x, event.mouse_region_y)
        origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, coord)
        direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, coord)
        return plane.ray_to_pixels(origin, direction)


class POSTURE_OT_swap_left_right(bpy.types.Operator):
    """Swap the left and right markers (the commonest labelling mistake)"""
    bl_idname = "posture.swap_left_right"
    bl_label = "Swap Left/Right"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def run():
            scene = context.scene
            plane = sc.image_plane(scene)
            points = sc.read_markers(scene, plane)
            sc.write_markers(scene, sc.swapped(points), plane)
            shot.key_if_shot(scene, plane)
            return "Swapped left and right markers"
        return guarded(self, run)


classes = (POSTURE_OT_place_markers, POSTURE_OT_swap_left_right)
