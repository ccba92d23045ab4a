"""Long work stepped on a timer (Reconstruct Sequence, Detect Markers on a shot): a progress bar, the
frame count in the status bar, and Esc cancels. The job is any object with `total`, `done`,
`step(seconds) -> finished?` and `cancel()`; nothing in the scene changes until `finish` runs."""

import bpy

from ._base import guarded

TICK = 0.02         # seconds between timer events
BUDGET = 0.1        # seconds of work per timer event: the interface stays responsive


class SteppedModal:
    """Mixin for an operator: `start(context, job)` from invoke; the subclass gives `finish(context, job)`
    (its return value is reported, as guarded() does) and `cancelled_note` (what Esc leaves)."""
    cancelled_note = "nothing was changed"

    def start(self, context, job):
        self._job = job
        wm = context.window_manager
        wm.progress_begin(0, max(1, job.total))
        self._timer = wm.event_timer_add(TICK, window=context.window)
        wm.modal_handler_add(self)
        self._status(context)
        return {'RUNNING_MODAL'}

    def _status(self, context):
        if context.workspace is not None:
            context.workspace.status_text_set(
                f"{self.bl_label}: frame {self._job.done} of {self._job.total}  |  Esc: cancel")

    def _end(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)

    def _stop(self, context):
        self._job.cancel()
        self._end(context)
        return {'CANCELLED'}

    def modal(self, context, event):
        if event.type == 'ESC' and event.value == 'PRESS':
            self.report({'WARNING'}, f"{self.bl_label} cancelled: {self.cancelled_note}")
            return self._stop(context)
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        finished = []
        if guarded(self, lambda: finished.append(self._job.step(BUDGET))) == {'CANCELLED'}:
            return self._stop(context)
        context.window_manager.progress_update(self._job.done)
        self._status(context)
        if not finished[0]:
            return {'RUNNING_MODAL'}
        self._end(context)
        return guarded(self, self.finish, context, self._job)


def runs_modal(context) -> bool:
    """A modal run needs a window; a script in background mode runs to the end instead."""
    return not bpy.app.background and context.window is not None
