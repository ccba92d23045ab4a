"""Posture's Blender layer: gather input from the scene, call core, write back.

    properties   Scene.posture, Object.posture, WindowManager.posture
    scene        markers <-> figure, camera <-> image plane (the one conversion)
    rigs         bone-mapping presets, the mapping table, the mannequin
    pose         bone orientations from core's joints3d; placing the armature
    library      the posture library inside Blender (built-in, BVH, file, Actions), cached
    reconstruction  Reconstruct and solving it again (flip, candidate); the target armature rule
    feet, keying helpers of steps 8 and 9 (keying: Actions, bulk keys, the Blender version branch)
    shot         a shot's markers keyed per frame, its skipped frames, its figures
    detection    Detect Markers: the detector in process or through the Detector Python, on a still or a shot
    detected     a detected marker's confidence kept per frame
    shot_reconstruction  Reconstruct Sequence: core.sequence stepped, the shot keyed into an Action
    tracking     markers carried forward with Blender's movie clip tracker
    operators/   one module per step;  ui  the sidebar tab;  draw  the overlay
"""

import bpy

from . import draw, operators, properties, ui

_classes = (*properties.classes, *operators.classes, *ui.classes)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(_classes)


@bpy.app.handlers.persistent
def _forget_library_shown(_file):
    """The library size the panel shows was built for the file that was open: another file (even
    opened with Load UI off, which keeps WindowManager properties) starts without it."""
    bpy.context.window_manager.posture.library_count = -1


def register():
    _register_classes()
    properties.register_properties()
    draw.register()
    bpy.app.handlers.load_post.append(_forget_library_shown)


def unregister():
    bpy.app.handlers.load_post.remove(_forget_library_shown)
    draw.unregister()
    properties.unregister_properties()
    _unregister_classes()
    from . import library
    library.clear_cache()
