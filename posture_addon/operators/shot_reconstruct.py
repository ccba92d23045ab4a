"""Reconstruct Sequence: modal with a progress bar from the panel (Esc cancels), to the end from a
script or in background mode."""

import bpy
from bpy.props import BoolProperty, IntProperty

from ...core.errors import BadInput
from .. import shot_reconstruction as sr
from ._base import guarded

_TICK = 0.02         # seconds between timer events
_BUDGET = 0.1        # seconds of solving per timer event: the interface stays responsive


class POSTURE_OT_reconstruct_sequence(bpy.types.Operator):
    """Reconstruct every marked frame of the shot with core's sequence mode and key it into an Action
    on the armature (Esc cancels, leaving the armature and its Action as they were)"""
    bl_idname = "posture.reconstruct_sequence"
    bl_label = "Reconstruct Sequence"
    bl_options = {'REGISTER', 'UNDO'}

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
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            plan = self._gather(context)
        except BadInput as exc:
            self.report({'ERROR'}, str(exc))
            return {'CANCELLED'}
        self._plan = plan
        self._solve = sr.ShotSolve(context, plan, self.per_frame)
        wm = context.window_manager
        wm.progress_begin(0, max(1, self._solve.total))
        self._timer = wm.event_timer_add(_TICK, window=context.window)
        wm.modal_handler_add(self)
        self._status(context)
        return {'RUNNING_MODAL'}

    def _status(self, context, text=None):
        if context.workspace is not None:
            if text is None:
                text = (f"Reconstruct Sequence: frame {self._solve.done} of {self._solve.total}  |  "
                        "Esc: cancel")
            context.workspace.status_text_set(text)

    def _end(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)

    def modal(self, context, event):
        if event.type == 'ESC' and event.value == 'PRESS':
            self._solve.cancel()
            self._end(context)
            self.report({'WARNING'}, "Reconstruct Sequence cancelled: nothing was keyed")
            return {'CANCELLED'}
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        done = self._solve.step(_BUDGET)
        context.window_manager.progress_update(self._solve.done)
        self._status(context)
        if not done:
            return {'RUNNING_MODAL'}
        self._end(context)
        return guarded(self, sr.write, context, self._plan, self._solve.outcomes)


classes = (POSTURE_OT_reconstruct_sequence,)
