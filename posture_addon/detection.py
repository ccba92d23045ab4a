"""Detecting the markers with the optional 2D pose detector, for the Detect Markers operator
(operators/detect.py; issue 11, a shot: issue 10).

The detector (core.detect: MediaPipe Pose 0.10.21 and OpenCV) runs, the first of these that can:
1. in Blender's process, when its pinned version can be imported there and no other add-on has
   loaded a protobuf it cannot live with (>= 5: Blender shares one site-packages among extensions);
2. through the Posture Detector companion extension (tools/build_companion.py), which carries the
   detector's packages unpacked in a private folder that Blender never puts on its path: `core
   detect` in a child process of Blender's own Python, isolated (-I: no PYTHONPATH, no user site),
   that private folder then this extension's core first on its path, so no other add-on's
   packages reach it and none of the companion's reach Blender;
3. as `python -m core detect` in the Python named by the add-on preference "Detector Python" (one
   with numpy<2 and requirements-detect.txt, such as the repository's .venv after `make
   setup-detect`), in its own process.

Joints the detector writes as null become hidden markers. Each marker keeps the detector's
confidence and the place it was put (Object.posture.confidence, .detected_at); draw.py rings the
ones below 0.5 that have not been moved since, so the artist checks those first.

On a shot's frames (ShotDetect) the detector follows the person from frame to frame as `core
detect` does through a movie, a few frames per timer event of the modal operator (Esc cancels), or
to the end from a script. Nothing changes in the scene until every frame is detected; then the
markers, their hidden state, confidence and detected place are keyed per frame in bulk (shot.py,
detected.py), and a frame without a person becomes a skipped frame (Reconstruct Sequence
interpolates it).
"""

import glob
import importlib.metadata
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass

import bpy
import numpy as np
from bpy.props import StringProperty

from ..core import detect as core_detect
from ..core.body import JOINTS
from ..core.errors import BadInput
from ..core.figure import parse_confidence, parse_detector_joints3d, parse_marker_noise
from . import detected, shot
from . import scene as sc
from .draw import FLAG_BELOW

ADDON = __package__.rsplit(".", 1)[0]         # the extension's own package: its preferences' key
WHERE = "Detect Markers"
SUBPROCESS_TIMEOUT_S = 600
COMPANION, COMPANION_NAME = "posture_detector", "Posture Detector"     # its id (bl_ext.<repo>.<id>), name
# `core detect` from the companion's private folder and this extension's core (argv: those two folders,
# then detect's arguments), in an isolated Python whose own path holds none of Blender's extensions
_COMPANION_BOOT = ("import runpy, sys; sys.path[:0] = sys.argv[1:3]; del sys.argv[1:3]; "
                   "runpy.run_module('core', run_name='__main__', alter_sys=True)")


class POSTURE_AP_preferences(bpy.types.AddonPreferences):
    bl_idname = ADDON

    detector_python: StringProperty(
        name="Detector Python", subtype='FILE_PATH',
        description="A Python 3.9-3.12 with numpy<2 and the detector's packages (requirements-detect.txt), "
                    "used when the detector cannot be imported in Blender itself and the Posture Detector "
                    "extension is not enabled")

    def draw(self, context):
        self.layout.prop(self, "detector_python")


def detector_python(context) -> str:
    addon = context.preferences.addons.get(ADDON)
    return bpy.path.abspath(addon.preferences.detector_python) if addon and addon.preferences else ""


def detector_importable() -> bool:
    """The pinned mediapipe and cv2 importable here, and no protobuf >= 5 in the way (mediapipe 0.10.21
    needs < 5). Another add-on may have put another mediapipe into the shared site-packages: newer
    ones ship no model (issue 11), so only the pinned one runs in process."""
    if importlib.util.find_spec("mediapipe") is None or importlib.util.find_spec("cv2") is None:
        return False
    loaded = sys.modules.get("google.protobuf")
    try:
        if importlib.metadata.version("mediapipe") != core_detect.DETECTOR.split("==")[1]:
            return False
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


def _core_root() -> str:
    """The folder holding this extension's `core` (the working directory of `-m core detect`)."""
    return os.path.dirname(os.path.dirname(os.path.abspath(core_detect.__file__)))


@dataclass(frozen=True)
class Child:
    """`core detect` in a child process: the command before detect's arguments, and what runs it (for
    the reports)."""
    prefix: tuple
    name: str

    def command(self, inputs, out, box, every=1) -> list:
        command = [*self.prefix, "detect", *inputs, "-o", out]
        if box is not None:
            command += ["--box", *(f"{v:.6g}" for v in box)]
        if every > 1:
            command += ["--every", str(every)]
        return command


def _failure(returncode, stderr: str) -> BadInput:
    """`detect`'s last one-line error (or its exit status) as the operator's report."""
    lines = [line for line in stderr.splitlines() if line.strip()]
    return BadInput(WHERE, lines[-1].removeprefix("error: ") if lines else f"exit status {returncode}")


def _through(child: Child, path, box) -> dict:
    """`core detect` on one image in a child process, with this extension's core."""
    with tempfile.TemporaryDirectory(prefix="posture-detect-") as out:
        command = child.command([path], out, box)
        try:
            proc = subprocess.run(command, cwd=_core_root(), capture_output=True, text=True,
                                  timeout=SUBPROCESS_TIMEOUT_S)
        except (OSError, subprocess.TimeoutExpired) as exc:
            raise BadInput(child.name, f"cannot run the detector ({exc})") from None
        figures = sorted(glob.glob(os.path.join(out, "*.json")))
        if proc.returncode != 0 or not figures:
            raise _failure(proc.returncode, proc.stderr)
        with open(figures[0], encoding="utf-8") as f:
            return json.load(f)


def companion(context):
    """The enabled Posture Detector extension's module (bl_ext.<repo>.posture_detector, whichever
    repository it was installed into), or None."""
    for addon in context.preferences.addons:
        if addon.module.startswith("bl_ext.") and addon.module.rsplit(".", 1)[-1] == COMPANION:
            return sys.modules.get(addon.module) or importlib.import_module(addon.module)
    return None


def companion_child(context) -> Child | None:
    """`core detect` through the companion: Blender's own Python (sys.executable), isolated, with the
    companion's private folder and then this extension's core first on its path."""
    module = companion(context)
    if module is None:
        return None
    if sys.version_info[:2] != tuple(module.PYTHON):
        raise BadInput(COMPANION_NAME, "its packages are built for Python {}.{}, this Blender runs {}.{}: "
                                       "install the one built for it".format(*module.PYTHON, *sys.version_info[:2]))
    if not os.path.isdir(module.site_packages()):
        raise BadInput(COMPANION_NAME, "its site-packages folder is missing: install it again")
    return Child((sys.executable, "-I", "-c", _COMPANION_BOOT, module.site_packages(), _core_root()),
                 COMPANION_NAME)


def preference_child(context) -> Child | None:
    """`python -m core detect` in the Python of the preference Detector Python, where it is set."""
    python = detector_python(context)
    if not python:
        return None
    if not os.path.isfile(python):
        raise BadInput(python, "no such file: set the add-on preference Detector Python to a Python with the "
                               "detector's packages")
    return Child((python, "-m", "core"), python)


def detector_route(context) -> Child | None:
    """Where the detector runs: None in Blender's process, else the child process to run `core
    detect` in (the companion's, else the Detector Python's); BadInput where none can run it."""
    if detector_importable():
        return None
    child = companion_child(context) or preference_child(context)
    if child is None:
        raise BadInput(WHERE, f"the 2D pose detector is not available in Blender: install and enable the "
                              f"{COMPANION_NAME} extension (make companion builds it), or set the add-on "
                              f"preference Detector Python to a Python that has the detector")
    return child


def detect_figure(context, path, box) -> dict:
    """The detector's posture-figure/1 for the image at `path` (box: pixels or None)."""
    child = detector_route(context)
    return _in_process(path, box) if child is None else _through(child, path, box)


def reference_image(scene):
    """The reference image and its file; BadInput where there is none to read."""
    image = scene.posture.image
    if image is None:
        raise BadInput(WHERE, "load the reference image first")
    path = bpy.path.abspath(image.filepath, library=image.library)
    if not os.path.isfile(path):
        raise BadInput(image.name, "the reference image's file is missing (packed into the .blend? unpack it)")
    return image, path


def markers_box(scene):
    """The box of the markers already placed (the person to detect again)."""
    points = sc.read_markers(scene, require_all=False)
    seen = points[~np.isnan(points[:, 0])]
    if len(seen) < 2:
        raise BadInput(WHERE, "fewer than two markers are placed: no box around them")
    return core_detect.grown(np.concatenate([seen.min(axis=0), seen.max(axis=0)])).tolist()


def scene_box(scene):
    """The scene's person box (Set Person Box), pixels, or None where it is off."""
    s = scene.posture
    return core_detect.check_box((*s.box_min, *s.box_max)).tolist() if s.use_box else None


def _check_size(scene, figure: dict):
    s = scene.posture
    size = (figure.get("image", {}).get("width"), figure.get("image", {}).get("height"))
    if size != (s.image_width, s.image_height):
        raise BadInput(WHERE, f"the detector saw a {size[0]} x {size[1]} image, the reference is "
                              f"{s.image_width} x {s.image_height} px")


def _points(figure: dict) -> np.ndarray:
    """(14, 2) pixels of a detected figure, NaN where the joint is null."""
    return np.array([figure["joints"][n] if figure["joints"][n] is not None else (np.nan, np.nan)
                     for n in JOINTS], dtype=np.float64)


def _confidence(figure: dict) -> np.ndarray:
    return parse_confidence(figure.get("confidence"), WHERE)


def _guess_3d(figure: dict) -> np.ndarray:
    """(14, 3) the detector's own 3D guess of the joints (detector_joints3d), NaN where it has none."""
    guess = parse_detector_joints3d(figure.get("detector_joints3d"), WHERE)
    return np.full((len(JOINTS), 3), np.nan) if guess is None else guess


def _noise(figure: dict) -> float | None:
    """How far off the detector's markers may be (marker_noise_px, pixels), or None."""
    return parse_marker_noise(figure.get("marker_noise_px"), WHERE)


def apply_figure(scene, figure: dict):
    """The detected figure as the 14 markers: null joints hidden, confidences kept for the flags."""
    _check_size(scene, figure)
    points, confidence = _points(figure), _confidence(figure)
    sc.write_markers(scene, points, confidence=confidence, guess_3d=_guess_3d(figure),
                     noise=_noise(figure))
    k = figure.get("root_direction", "auto")
    scene.posture.root_direction = 'AUTO' if k == "auto" else str(k)
    hidden = [n for n, p in zip(JOINTS, points) if np.isnan(p[0])]
    doubtful = sorted((c, n) for n, c in zip(JOINTS, confidence) if c < FLAG_BELOW and n not in hidden)
    message = f"Detected {len(JOINTS) - len(hidden)} markers"
    if hidden:
        message += f", {len(hidden)} hidden ({', '.join(hidden)})"
    if doubtful:
        message += "; check first: " + ", ".join(f"{n} ({c:.2f})" for c, n in doubtful)
    return message


# ---------------------------------------------------------------- a shot's frames

class ShotFrames:
    """The frames of a movie or image-sequence reference to detect: scene frames, the reference's
    0-based frame numbers (as `core detect` numbers a movie's frames) and each frame's file."""

    def __init__(self, scene, start=None, end=None, every=1):
        image, path = reference_image(scene)
        s = scene.posture
        if image.source not in {'MOVIE', 'SEQUENCE'}:
            raise BadInput(image.name, "the reference is a still image: it has no frames to detect")
        self.movie = path if image.source == 'MOVIE' else None
        files = None if self.movie else sc.sequence_paths(path)
        count = s.reference_frames if self.movie else len(files)
        first, last = s.reference_start, s.reference_start + count - 1
        start, end = first if start is None else start, last if end is None else end
        # every N-th frame of the reference, its frame 0 first: `core detect --every`'s frames
        self.indices = [i for i in range(max(start, first) - first, min(end, last) - first + 1) if i % every == 0]
        if not self.indices:
            raise BadInput(WHERE, f"no frame of the reference (frames {first} to {last}, every {every}) "
                                  f"lies within frames {start} to {end}")
        self.every = every
        self.frames = [first + i for i in self.indices]
        self.paths = [self.movie] * len(self.indices) if self.movie else [files[i] for i in self.indices]


class ShotDetect:
    """The detector over a shot's frames, stepped: step(seconds) until it returns True, or cancel().
    `figures`: scene frame -> the detected posture-figure/1 (a dict), None where nobody was found."""

    def __init__(self, shot_frames: ShotFrames, box):
        self.shot, self.box = shot_frames, box
        self.done, self.total = 0, len(shot_frames.frames)
        self.figures = {}

    def run(self):
        while not self.step(None):
            pass
        return self.figures


class InProcess(ShotDetect):
    """core.detect in Blender's process, frame by frame: the person of the frame before followed
    (the crop around them), else the box's (or the most prominent) person, as `core detect` does."""

    def __init__(self, shot_frames, box):
        super().__init__(shot_frames, box)
        self._detector = None
        self._frames = self._detect()

    def _images(self):
        """(scene frame, 0-based frame, file, RGB) of the wanted frames."""
        shot = self.shot
        wanted = dict(zip(shot.indices, shot.frames))
        if shot.movie:
            seen = False
            for index, rgb in self._detector.movie_frames(shot.movie, shot.every):
                seen = True
                if index in wanted:
                    yield wanted[index], index, shot.movie, rgb
                if index >= shot.indices[-1]:
                    break
            if not seen:
                raise BadInput(shot.movie, "the detector cannot read it as a movie")
            return
        for frame, index, path in zip(shot.frames, shot.indices, shot.paths):
            rgb = self._detector.read_image(path)
            if rgb is None:
                raise BadInput(path, "the detector cannot read the image")
            yield frame, index, path, rgb

    def _detect(self):
        self._detector = core_detect.load_detector()
        previous = None
        for frame, index, path, rgb in self._images():
            found = None
            if previous is not None:
                found = core_detect.find_person(self._detector, rgb, core_detect.grown(previous.box()))
            if found is None:
                found = core_detect.find_person(self._detector, rgb, self.box)
            self.figures[frame] = (None if found is None else
                                   core_detect.figure_dict(found, rgb.shape[1], rgb.shape[0], path, index))
            previous = found if found is not None else previous
            self.done += 1
            yield

    def step(self, seconds):
        t0 = time.perf_counter()
        try:
            with core_detect.native_logs_silenced():
                for _ in self._frames:
                    if seconds is not None and time.perf_counter() - t0 >= seconds:
                        return False
        except BaseException:
            self.cancel()
            raise
        self.cancel()
        return True

    def cancel(self):
        self._frames.close()
        if self._detector is not None:
            self._detector.close()
            self._detector = None


class Through(ShotDetect):
    """`core detect` on the movie (or the sequence's files) in a child process (the companion's or the
    Detector Python's), its figures counted as they are written; cancel() stops it. `detect` follows
    the person through a movie; a sequence's images it takes one by one (each the box's or the most
    prominent person)."""

    def __init__(self, shot_frames, box, child: Child):
        super().__init__(shot_frames, box)
        shot = shot_frames
        self._folder = tempfile.TemporaryDirectory(prefix="posture-detect-")
        self._out = os.path.join(self._folder.name, "figures")
        inputs = [shot.movie] if shot.movie else shot.paths
        stem = os.path.splitext(os.path.basename(shot.movie))[0] if shot.movie else None
        # the figure files `core detect` names (CONTRACT §6): <movie>_<frame:05d>.json, or <image>.json
        self._names = ({f"{stem}_{i:05d}.json": f for i, f in zip(shot.indices, shot.frames)} if shot.movie else
                       {os.path.splitext(os.path.basename(p))[0] + ".json": f for p, f in zip(shot.paths, shot.frames)})
        self._last = f"{stem}_{shot.indices[-1]:05d}.json" if shot.movie else None
        self._stopped = False
        try:
            command = child.command(inputs, self._out, box, shot.every if shot.movie else 1)
            self._log = open(os.path.join(self._folder.name, "stderr.txt"), "w+", encoding="utf-8")
            self._proc = subprocess.Popen(command, cwd=_core_root(), stdout=subprocess.DEVNULL, stderr=self._log)
        except OSError as exc:
            self._folder.cleanup()
            raise BadInput(child.name, f"cannot run the detector ({exc})") from None

    def _written(self) -> list:
        return [n for n in os.listdir(self._out) if n in self._names] if os.path.isdir(self._out) else []

    def step(self, seconds):
        limit = SUBPROCESS_TIMEOUT_S + self.total           # seconds: a frame takes well under one
        deadline = time.monotonic() + limit
        try:
            while True:
                running = self._proc.poll() is None     # before the listing: a finished run's is complete
                written = self._written()
                self.done = len(written)
                if running and self._last in written:   # a movie past the range: stop there
                    self._stopped = True
                    self._proc.terminate()
                    self._proc.wait()
                    running = False
                if not running:
                    self._collect(written)
                    return True
                if seconds is not None:
                    return False
                if time.monotonic() > deadline:
                    raise BadInput(WHERE, f"the detector ran longer than {limit} s: stopped")
                time.sleep(0.05)
        except BaseException:
            self.cancel()
            raise
        finally:
            if self._proc.poll() is not None:
                self._close()

    def _collect(self, written):
        self._log.seek(0)
        stderr = self._log.read()
        if not (self._stopped or self._proc.returncode in (0, 2)) or not written:
            raise _failure(self._proc.returncode, stderr)
        for frame in self.shot.frames:
            self.figures[frame] = None
        for name in written:
            with open(os.path.join(self._out, name), encoding="utf-8") as f:
                self.figures[self._names[name]] = json.load(f)
        self.done = self.total

    def _close(self):
        if not self._log.closed:
            self._log.close()
            self._folder.cleanup()

    def cancel(self):
        if self._proc.poll() is None:
            self._proc.terminate()
            self._proc.wait()
        self._close()


def shot_detect(context, shot_frames: ShotFrames, box) -> ShotDetect:
    """The detector over the frames, in process when it can be, else in a child process."""
    child = detector_route(context)
    return InProcess(shot_frames, box) if child is None else Through(shot_frames, box, child)


def shot_root_direction(directions) -> str:
    """One root direction for the shot: the commonest detected one where every frame's lies within
    one 45-degree step of it, else Auto (the sequence mode's own track follows a turning person)."""
    known = [k for k in directions if k != "auto"]
    if not known:
        return 'AUTO'
    mode = max(set(known), key=known.count)
    near = all(min((k - mode) % core_detect.N_VIEWS, (mode - k) % core_detect.N_VIEWS) <= 1 for k in known)
    return str(mode) if near else 'AUTO'


def apply_shot(scene, figures: dict) -> str:
    """The detected frames keyed as markers in bulk (location and hidden: shot.key_markers; the
    confidence and the detected place: detected.key_detected), a frame without a person skipped."""
    found = sorted(f for f, fig in figures.items() if fig is not None)
    missing = sorted(f for f, fig in figures.items() if fig is None)
    if not found:
        raise BadInput(WHERE, f"no person found on frames {min(figures)} to {max(figures)}")
    for f in found:
        _check_size(scene, figures[f])
    # validated: now change the scene
    points = np.array([_points(figures[f]) for f in found])
    confidence = np.array([_confidence(figures[f]) for f in found])
    guess_3d = np.array([_guess_3d(figures[f]) for f in found])
    noise = [_noise(figures[f]) or 0.0 for f in found]
    plane = sc.image_plane(scene)
    sc.write_markers(scene, points[0], plane)
    shot.key_markers(scene, found, points, plane)
    detected.key_detected(scene, found, points, confidence, plane, shot.GROUP, guess_3d, noise)
    shot.set_skipped(scene, list(figures), False)
    shot.set_skipped(scene, missing, True)
    scene.posture.root_direction = shot_root_direction([figures[f].get("root_direction", "auto") for f in found])
    scene.frame_set(scene.frame_current)          # the markers as keyed on the frame shown
    hidden = int(np.isnan(points[:, :, 0]).sum())
    doubtful = int(((confidence < FLAG_BELOW) & ~np.isnan(points[:, :, 0])).sum())
    message = f"Detected markers keyed on {len(found)} frames ({found[0]} to {found[-1]})"
    if hidden:
        message += f", {hidden} hidden"
    if doubtful:
        message += f", {doubtful} below {FLAG_BELOW:g} confidence (ringed)"
    if missing:
        message += f"; no person on {len(missing)} frames (skipped: {', '.join(map(str, missing[:8]))}" \
                   f"{', ...' if len(missing) > 8 else ''})"
    return message
