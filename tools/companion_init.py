"""Posture Detector: the 2D pose detector's packages for Posture's Detect Markers (issue 11).

tools/build_companion.py builds this extension for one platform, with this file as its
__init__.py. The detector's pinned packages (MediaPipe 0.10.21, OpenCV, protobuf 4, numpy<2, ...)
lie unpacked in site-packages/ beside it, on purpose not in the manifest's `wheels`: Blender
installs those into the one site-packages every extension shares, where another extension's
protobuf >= 5 (or numpy 2) would replace ours, or ours break theirs. Nothing here puts that folder
on Blender's sys.path: Posture runs `core detect` in a child process of Blender's own Python with
this folder first on its path (posture_addon/detection.py), so no other extension's packages reach
the detector and none of these reach Blender.
"""

import os

PYTHON = (3, 11)        # the CPython the wheels are built for: Blender 4.5's and 5.0's


def site_packages() -> str:
    """The private folder holding the detector's packages."""
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "site-packages")


def register():
    """Nothing to register: Posture's Detect Markers finds this module among the enabled add-ons."""


def unregister():
    pass
