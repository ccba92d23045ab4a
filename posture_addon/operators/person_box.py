"""The person box: which person Detect Markers looks for, drawn on the photo or taken from the markers."""

import bpy
import numpy as np
from bpy.props import EnumProperty

from ...core import detect as core_detect
from ...core.errors import BadInput
from .. import scene as sc
from ..detection import WHERE, markers_box
from ._base import guarded


def box_corners(a, b):
    """(top-left, bottom-right) pixels of the box with corners a and b; BadInput if it has no area."""
    (x0, x1), (y0, y1) = sorted((a[0], b[0])), sorted((a[1], b[1]))
    core_detect.check_box((x0, y0, x1, y1))
    return (x0, y0), (x1, y1)


class BoxDrag:
    """Drawing the person box, without Blender: a drag from corner to corner, or two clicks."""
    MIN_DRAG_PX = 3.0        # a release nearer its press than this is a click (wait for the second)

    def __init__(self):
        self.first = self.last = None

    def press(self, uv) -> bool:
        """A click: the first corner, or the second (then the box is done)."""
        if self.first is None:
            self.first = tuple(uv)
            return False
        self.last = tuple(uv)
        return True

    def move(self, uv):
        if self.first is not None:
            self.last = tuple(uv)

    def release(self, uv) -> bool:
        """The end of a drag (done), or of the first click (not)."""
        if self.first is None or np.hypot(*np.subtract(uv, self.first)) <= self.MIN_DRAG_PX:
            return False
        self.last = tuple(uv)
        return True


def set_box(scene, a, b):
    s = scene.posture
    s.box_min, s.box_max = box_corners(a, b)
    s.use_box = True
    return f"Person box {s.box_min[0]:.0f}, {s.box_min[1]:.0f} to {s.box_max[0]:.0f}, {s.box_max[1]:.0f} px"


class POSTURE_OT_set_person_box(bpy.types.Operator):
    """Choose the person the detector looks for: drag a box over them on the photo (or click two corners;
    Esc: cancel), or take the box around the markers"""
    bl_idname = "posture.set_person_box"
    bl_label = "Set Person Box"
    bl_options = {'REGISTER', 'UNDO'}

    source: EnumProperty(name="From", items=[
        ('DRAW', "Draw", "Drag (or click two corners) on the photo in the 3D View"),
        ('MARKERS', "Markers", "The box around the markers placed, grown by 25% per side"),
        ('CLEAR', "Off", "No person box: the most prominent person")], default='DRAW')

    def execute(self, context):
        def run():
            scene = context.scene
            if self.source == 'CLEAR':
                scene.posture.use_box = False
                return "Person box off"
            if self.source == 'MARKERS':
                sc.image_plane(scene)
                box = markers_box(scene)
                return set_box(scene, box[:2], box[2:])
            raise BadInput(WHERE, "drawing the person box needs the 3D View (or use From: Markers)")
        return guarded(self, run)

    def invoke(self, context, event):
        if self.source != 'DRAW':
            return self.execute(context)
        if context.area is None or context.area.type != 'VIEW_3D':
            return self.execute(context)
        try:
            self._plane = sc.image_plane(context.scene)
        except BadInput as exc:
            self.report({'ERROR'}, str(exc))
            return {'CANCELLED'}
        s = context.scene.posture
        self._before = (s.use_box, tuple(s.box_min), tuple(s.box_max))
        self._drag = BoxDrag()
        context.area.header_text_set("Posture: drag over the person, or click two corners  |  Esc: cancel")
        context.window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _pixels(self, context, event):
        from bpy_extras import view3d_utils
        region, rv3d = context.region, context.region_data
        if region is None or rv3d is None:
            return None
        coord = (event.mouse_region_x, event.mouse_region_y)
        return self._plane.ray_to_pixels(view3d_utils.region_2d_to_origin_3d(region, rv3d, coord),
                                         view3d_utils.region_2d_to_vector_3d(region, rv3d, coord))

    def _finish(self, context, outcome):
        context.area.header_text_set(None)
        context.area.tag_redraw()
        return outcome

    def modal(self, context, event):
        s = context.scene.posture
        if event.type in {'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE', 'TRACKPADPAN', 'TRACKPADZOOM'}:
            return {'PASS_THROUGH'}
        if event.type in {'ESC', 'RIGHTMOUSE'} and event.value == 'PRESS':
            s.use_box, s.box_min, s.box_max = self._before
            return self._finish(context, {'CANCELLED'})
        uv = self._pixels(context, event)
        if uv is None:
            return {'RUNNING_MODAL'}
        drag = self._drag
        if event.type == 'MOUSEMOVE':
            drag.move(uv)
            if drag.last is not None:                         # drawn as it is dragged
                s.box_min, s.box_max, s.use_box = drag.first, drag.last, True
                context.area.tag_redraw()
            return {'RUNNING_MODAL'}
        if event.type != 'LEFTMOUSE' or not (drag.press(uv) if event.value == 'PRESS' else drag.release(uv)):
            return {'RUNNING_MODAL'}
        try:
            self.report({'INFO'}, set_box(context.scene, drag.first, drag.last))
        except BadInput as exc:
            self.report({'ERROR'}, str(exc))
            s.use_box, s.box_min, s.box_max = self._before
            return self._finish(context, {'CANCELLED'})
        return self._finish(context, {'FINISHED'})


classes = (POSTURE_OT_set_person_box,)
