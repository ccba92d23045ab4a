"""Step 2, automatic: Detect Markers on the reference image, or on the frames of a movie or image
sequence reference (the work: posture_addon/detection.py)."""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatVectorProperty, IntProperty

from ...core import detect as core_detect
from ...core.errors import BadInput
from .. import scene as sc
from ..detection import (POSTURE_AP_preferences, ShotFrames, apply_figure, apply_shot, detect_figure,
                         markers_box, reference_image, scene_box, shot_detect)
from ._base import guarded
from ._modal import SteppedModal, runs_modal


class POSTURE_OT_detect_markers(SteppedModal, bpy.types.Operator):
    """Place the 14 markers on the reference image with the 2D pose detector, or key them on every frame
    of a movie or image sequence (optional: the Posture Detector extension, or the add-on preference
    Detector Python)"""
    bl_idname = "posture.detect_markers"
    bl_label = "Detect Markers"
    bl_options = {'REGISTER', 'UNDO'}
    cancelled_note = "the markers are as they were"

    person: EnumProperty(name="Person", items=[
        ('AUTO', "Person Box or Most Prominent", "The person in the scene's person box where it is on (Set "
                                                 "Person Box), else the most prominent person"),
        ('PROMINENT', "Most Prominent", "The most prominent person of the image"),
        ('MARKERS', "Around the Markers", "The person around the markers already placed (their box grown by 25%)"),
        ('BOX', "Pixel Box", "The person inside the pixel box below")], default='AUTO')
    box: FloatVectorProperty(name="Box (px)", size=4, default=(0.0, 0.0, 0.0, 0.0),
                             description="X0 Y0 X1 Y1 in pixels, from the image's top-left corner")
    all_frames: BoolProperty(name="All Frames", default=False,
                             description="Every frame of a movie or image-sequence reference in the range, keyed "
                                         "(off: the frame shown)")
    frame_start: IntProperty(name="Start", default=-1, description="First frame (-1: the reference's first)")
    frame_end: IntProperty(name="End", default=-1, description="Last frame (-1: the reference's last)")
    every: IntProperty(name="Every", default=1, min=1,
                       description="Every N-th frame of the reference (its frames 0, N, 2N, ...): the markers "
                                   "are interpolated between")

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "person")
        if self.person == 'BOX':
            layout.prop(self, "box")
        layout.prop(self, "all_frames")
        if self.all_frames:
            row = layout.row(align=True)
            row.prop(self, "frame_start")
            row.prop(self, "frame_end")
            layout.prop(self, "every")

    def _box(self, scene):
        if self.person == 'AUTO':
            return scene_box(scene)
        if self.person == 'MARKERS':
            return markers_box(scene)
        if self.person == 'BOX':
            return core_detect.check_box(tuple(self.box)).tolist()
        return None

    def _shot(self, context):
        """(the frames to detect, the box), or None for a still reference."""
        scene = context.scene
        image, _ = reference_image(scene)
        sc.image_plane(scene)                 # a reference camera to put the markers on
        box = self._box(scene)
        if image.source == 'FILE':
            return None, box
        if self.all_frames:
            frames = ShotFrames(scene, None if self.frame_start < 0 else self.frame_start,
                                None if self.frame_end < 0 else self.frame_end, self.every)
        else:
            frames = ShotFrames(scene, scene.frame_current, scene.frame_current)
        return frames, box

    def execute(self, context):
        def run():
            scene = context.scene
            frames, box = self._shot(context)
            if frames is None:
                return apply_figure(scene, detect_figure(context, reference_image(scene)[1], box))
            return apply_shot(scene, shot_detect(context, frames, box).run())
        return guarded(self, run)

    def invoke(self, context, event):
        if not self.all_frames or not runs_modal(context):
            return self.execute(context)
        try:
            frames, box = self._shot(context)
            if frames is None:
                return self.execute(context)
            job = shot_detect(context, frames, box)
        except BadInput as exc:
            self.report({'ERROR'}, str(exc))
            return {'CANCELLED'}
        return self.start(context, job)

    def finish(self, context, job):
        return apply_shot(context.scene, job.figures)


classes = (POSTURE_AP_preferences, POSTURE_OT_detect_markers)
