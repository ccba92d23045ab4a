"""Posture as a Blender extension (installed by Blender as bl_ext.<repo>.posture).

This file must stay importable without bpy: the command line and the numpy-only
tests import the repository root as a package. The Blender layer
(posture_addon/) is imported only when Blender registers the extension.
"""


def register():
    from .posture_addon import register as _register
    _register()


def unregister():
    from .posture_addon import unregister as _unregister
    _unregister()
