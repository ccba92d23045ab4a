"""Step 2, automatic: Detect Markers on the reference image with the optional 2D pose detector (issue 11).

The detector (core.detect: MediaPipe Pose 0.10.21 and OpenCV) runs in Blender's process when it can
be imported there and no other add-on has loaded a protobuf it cannot live with (>= 5: Blender
shares one site-packages among extensions). Otherwise it runs as `python -m core detect` in the
Python named by the add-on preference "Detector Python" (one with numpy<2 and
requirements-detect.txt, such as the repository's .venv after `make setup-detect`), in its own
process, where no other add-on's packages reach it.

Joints the detector writes as null become hidden markers. Each marker keeps the detector's
confidence and the place it was put as ID properties; draw.py rings the ones below 0.5 that have
not been moved since, so the artist checks those first.
"""

import glob
import importlib.metadata
import importlib.util
import json
import os
import subprocess
import sys
import tempfile

import bpy
import numpy as np
from bpy.props import EnumProperty, FloatVectorProperty, StringProperty

from ...core import detect as core_detect
from ...core.body import JOINTS
from ...core.errors import BadInput
from .. import scene as sc
from ..draw import CONFIDENCE_KEY, FLAG_BELOW, PLACED_KEY
from ._base import guarded

ADDON = __package__.rsplit(".", 2)[0]         # the extension's own package: its preferences' key
WHERE = "Detect Markers"
SUBPROCESS_TIMEOUT_S = 600


class POSTURE_AP_preferences(bpy.types.AddonPreferences):
    bl_idname = ADDON

    detector_python: StringProperty(
        name="Detector Python", subtype='FILE_PATH',
        description="A Python 3.9-3.12 with numpy<2 and the detector's packages (requirements-detect.txt), "
                    "used when the detector cannot be imported in Blender itself")

    def draw(self, context):
        self.layout.prop(self, "detector_python")


def detector_python(context) -> str:
    addon = context.preferences.addons.get(ADDON)
    return bpy.path.abspath(addon.preferences.detector_python) if addon and addon.preferences else ""


def detector_importable() -> bool:
    """mediapipe and cv2 importable here, and no protobuf >= 5 in the way (mediapipe 0.10.21 needs < 5)."""
    if importlib.util.find_spec("mediapipe") is None or importlib.util.find_spec("cv2") is None:
        return False
    loaded = sys.modules.get("google.protobuf")
    try:
        version = getattr(loaded, "__version__", None) or importlib.metadata.version("protobuf")
    except importlib.metadata.PackageNotFoundError:
        return False
    return int(version.split(".")[0]) < 5


def _in_process(path, box) -> dict:
    with core_detect.native_logs_silenced():
        detector = core_detect.load_detector()
        try:
            rgb = detector.read_image(path)
            if rgb is None:
                raise BadInput(path, "the detector cannot read the image")
            found = core_detect.find_person(detector, rgb, box)
        finally:
            detector.close()
    if found is None:
        raise BadInput(path, "no person found" + (" in the box" if box is not None else ""))
    return core_detect.figure_dict(found, rgb.shape[1], rgb.shape[0], path)


def _through(python, path, box) -> dict:
    """`python -m core detect` with this extension's core (its folder the working directory)."""
    if not os.path.isfile(python):
        raise BadInput(python, "no such file: set the add-on preference Detector Python to a Python with the "
                               "detector's packages")
    root = os.path.dirname(os.path.dirname(os.path.abspath(core_detect.__file__)))
    with tempfile.TemporaryDirectory(prefix="posture-detect-") as out:
        command = [python, "-m", "core", "detect", path, "-o", out]
        if box is not None:
            command += ["--box", *(f"{v:.6g}" for v in box)]
        try:
            proc = subprocess.run(command, cwd=root, capture_output=True, text=True, timeout=SUBPROCESS_TIMEOUT_S)
        except (OSError, subprocess.TimeoutExpired) as exc:
            raise BadInput(python, f"cannot run the detector ({exc})") from None
        figures = sorted(glob.glob(os.path.join(out, "*.json")))
        if proc.returncode != 0 or not figures:
            lines = [line for line in proc.stderr.splitlines() if line.strip()]
            message = lines[-1].removeprefix("error: ") if lines else f"exit status {proc.returncode}"
            raise BadInput(WHERE, message)
        with open(figures[0], encoding="utf-8") as f:
            return json.load(f)


def detect_figure(context, path, box) -> dict:
    """The detector's posture-figure/1 for the image at `path` (box: pixels or None)."""
    if detector_importable():
        return _in_process(path, box)
    python = detector_python(context)
    if python:
        return _through(python, path, box)
    raise BadInput(WHERE, "the 2D pose detector is not available in Blender: set the add-on preference "
                          "Detector Python to a Python that has it (make setup-detect installs it into the "
                          "repository's .venv)")


def reference_path(scene) -> str:
    image = scene.posture.image
    if image is None:
        raise BadInput(WHERE, "load the reference image first")
    if image.source != 'FILE':
        raise BadInput(image.name, "the detector reads still images: this reference is not one")
    path = bpy.path.abspath(image.filepath, library=image.library)
    if not os.path.isfile(path):
        raise BadInput(image.name, "the reference image's file is missing (packed into the .blend? unpack it)")
    return path


def markers_box(scene):
    """The box of the markers already placed (the person to detect again)."""
    points = sc.read_markers(scene, require_all=False)
    seen = points[~np.isnan(points[:, 0])]
    if len(seen) < 2:
        raise BadInput(WHERE, "fewer than two markers are placed: no box around them")
    return core_detect.grown(np.concatenate([seen.min(axis=0), seen.max(axis=0)])).tolist()


def apply_figure(scene, figure: dict):
    """The detected figure as the 14 markers: null joints hidden, confidences kept for the flags."""
    s = scene.posture
    size = (figure.get("image", {}).get("width"), figure.get("image", {}).get("height"))
    if size != (s.image_width, s.image_height):
        raise BadInput(WHERE, f"the detector saw a {size[0]} x {size[1]} image, the reference is "
                              f"{s.image_width} x {s.image_height} px")
    points = np.array([figure["joints"][n] if figure["joints"][n] is not None else (np.nan, np.nan)
                       for n in JOINTS], dtype=np.float64)
    confidence = figure.get("confidence") or {}
    markers = sc.write_markers(scene, points)
    for name, ob in markers.items():
        ob[CONFIDENCE_KEY] = float(confidence.get(name, 1.0))
        ob[PLACED_KEY] = list(ob.location)
    k = figure.get("root_direction", "auto")
    s.root_direction = 'AUTO' if k == "auto" else str(k)
    hidden = [n for n, p in zip(JOINTS, points) if np.isnan(p[0])]
    doubtful = sorted((c, n) for n, c in confidence.items() if c < FLAG_BELOW and n not in hidden)
    message = f"Detected {len(JOINTS) - len(hidden)} markers"
    if hidden:
        message += f", {len(hidden)} hidden ({', '.join(hidden)})"
    if doubtful:
        message += "; check first: " + ", ".join(f"{n} ({c:.2f})" for c, n in doubtful)
    return message


class POSTURE_OT_detect_markers(bpy.types.Operator):
    """Place the 14 markers on the reference image with the 2D pose detector (optional: make setup-detect,
    or the add-on preference Detector Python)"""
    bl_idname = "posture.detect_markers"
    bl_label = "Detect Markers"
    bl_options = {'REGISTER', 'UNDO'}

    person: EnumProperty(name="Person", items=[
        ('PROMINENT', "Most Prominent", "The most prominent person of the image"),
        ('MARKERS', "Around the Markers", "The person around the markers already placed (their box grown by 25%)"),
        ('BOX', "Pixel Box", "The person inside the pixel box below")], default='PROMINENT')
    box: FloatVectorProperty(name="Box (px)", size=4, default=(0.0, 0.0, 0.0, 0.0),
                             description="X0 Y0 X1 Y1 in pixels, from the image's top-left corner")

    def draw(self, context):
        self.layout.prop(self, "person")
        if self.person == 'BOX':
            self.layout.prop(self, "box")

    def execute(self, context):
        def run():
            scene = context.scene
            path = reference_path(scene)
            sc.image_plane(scene)                 # a reference camera to put the markers on
            box = None
            if self.person == 'MARKERS':
                box = markers_box(scene)
            elif self.person == 'BOX':
                box = core_detect.check_box(tuple(self.box)).tolist()
            return apply_figure(scene, detect_figure(context, path, box))
        return guarded(self, run)


classes = (POSTURE_AP_preferences, POSTURE_OT_detect_markers)
