"""What every Posture operator shares: BadInput -> report + CANCELLED, nothing raised to the user."""

import traceback

from ...core.errors import BadInput


def frame_or_current(context, frame: int) -> int:
    """An operator's frame property: -1 means the scene's current frame."""
    return context.scene.frame_current if frame < 0 else frame


def guarded(op, fn, *args, **kwargs):
    """Run fn; on BadInput report it and cancel. Returns {'FINISHED'} or {'CANCELLED'}."""
    try:
        message = fn(*args, **kwargs)
    except BadInput as exc:
        op.report({'ERROR'}, str(exc))
        return {'CANCELLED'}
    except Exception as exc:   # a bug, not the user's fault: still no traceback in their face
        traceback.print_exc()
        op.report({'ERROR'}, f"Posture internal error ({exc.__class__.__name__}: {exc}); see the console")
        return {'CANCELLED'}
    if message:
        op.report({'INFO'}, str(message))
    return {'FINISHED'}
