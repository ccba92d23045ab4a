"""Reconstruct Sequence: modal with a progress bar from the panel (Esc cancels), to the end from a
script or in background mode."""

import bpy
from bpy.props import BoolProperty, IntProperty

from ...core.errors import BadInput
from .. import shot_reconstruction as sr
from ._base import guarded
from ._modal import SteppedModal, runs_modal


class POSTURE_OT_reconstruct_sequence(SteppedModal, bpy.types.Operator):
    """Reconstruct every marked frame of the shot with core's sequence mode and key it into an Action
    on the armature (Esc cancels, leaving the armature and its Action as they were)"""
    bl_idname = "posture.reconstruct_sequence"
    bl_label = "Reconstruct Sequence"
    bl_options = {'REGISTER', 'UNDO'}
    cancelled_note = "nothing was keyed"

    frame_start: IntProperty(name="Start", default=-1, description="First frame (-1: the scene's start)")
    frame_end: IntProperty(name="End", default=-1, description="Last frame (-1: the scene's end)")
    per_frame: BoolProperty(name="Per Frame", default=False,
                            description="Every frame on its own, as Reconstruct does (no temporal coherence)")

    def _gather(self, context):
        return sr.gather(context, None if self.frame_start < 0 else self.frame_start,
                         None if self.frame_end < 0 else self.frame_end)

    def execute(self, context):
        def run():
            plan = self._gather(context)
            return sr.write(context, plan, sr.ShotSolve(context, plan, self.per_frame).run())
        return guarded(self, run)

    def invoke(self, context, event):
        if not runs_modal(context):
            return self.execute(context)
        try:
            self._plan = self._gather(context)
        except BadInput as exc:
            self.report({'ERROR'}, str(exc))
            return {'CANCELLED'}
        return self.start(context, sr.ShotSolve(context, self._plan, self.per_frame))

    def finish(self, context, job):
        return sr.write(context, self._plan, job.outcomes)


classes = (POSTURE_OT_reconstruct_sequence,)
