"""Joint markers that place themselves: `python -m core detect` (issue 11, CONTRACT §6).

A 2D pose detector finds the person on each image or movie frame and writes a posture-figure/1
for it. The detector, MediaPipe Pose 0.10.21 (the last release whose wheel ships its models), is
an optional component with its own pinned packages (requirements-detect.txt, `make setup-detect`):
it is imported only in `load_detector`, so core stays importable with numpy alone. The rest --
which person, where the crop goes, the 14 joints from its 33 landmarks, the root direction from
its 3D -- is plain numpy, tested with a stubbed model (tests/test_detect.py).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .body import JOINT_INDEX, JOINTS, N_VIEWS
from .errors import BadInput, shown_path
from .figure import FORMAT, near_image
from .io import write_atomic

DETECTOR = "mediapipe==0.10.21"
INSTALL_HINT = ("the 2D pose detector is not installed: run `make setup-detect` (or "
                "`pip install --no-deps -r requirements-detect.txt`; wheels for CPython 3.9-3.12 on "
                "linux x86_64, Windows and macOS only)")

# BlazePose's 33 landmarks: the 12 of the body model. Its left is the person's own left, as ours.
LANDMARK = {"left_shoulder": 11, "right_shoulder": 12, "left_elbow": 13, "right_elbow": 14,
            "left_wrist": 15, "right_wrist": 16, "left_hip": 23, "right_hip": 24,
            "left_knee": 25, "right_knee": 26, "left_ankle": 27, "right_ankle": 28}
N_LANDMARKS = 33
# pelvis and neck are the midpoints of the hips and of the shoulders (the MPII labels' own
# convention, to 0.2% of the box: issue 11)
MIDPOINTS = {"pelvis": ("left_hip", "right_hip"), "neck": ("left_shoulder", "right_shoulder")}

BOX_MARGIN = 0.25        # a person's box grown by this much per side: what the detector sees next
MIN_HEIGHT_IN_BOX = 0.3  # the person found in a box is at least this share of its height
# The looks at a box (find_person): the box as given, then grown by BOX_MARGIN per side (what a
# tight box cut off), each upright and turned by one, two and three quarters (the person detector
# misses or misreads a lying or upside-down person, and a person it misreads in one look it often
# reads right in a turned one). A look whose person fits the box to CLEAR_FIT (fit()) ends the
# search, so a clear person costs one look. Chosen on the DEV half of the labelled photos
# (benchmarks/detect.py): 17 -> 21 of 21 people found.
LOOK_MARGINS = (0.0, BOX_MARGIN)
QUARTER_TURNS = (0, 1, 2, 3)
CLEAR_FIT = 0.7
VISIBILITY_WEIGHT = 0.5  # in a look's score, beside the fit and the torso's offset from the box's centre
# MediaPipe's person detector keeps a person at a score of 0.5; inside a box that the user drew
# (or around the person of the previous frame) 0.1 is enough: 32 of the 38 labelled people of
# ../shared/data/photos found instead of 27 (benchmarks/detect.py)
MIN_SCORE, MIN_SCORE_EXPECTED = 0.5, 0.1
IMAGE_SUFFIXES = {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp"}
MOVIE_SUFFIXES = {".mp4", ".mov", ".avi", ".mkv", ".webm", ".m4v", ".mpg", ".mpeg"}


@dataclass
class Landmarks:
    """One person as the landmark model gives it, in the pixels of the image it was shown."""
    points: np.ndarray               # (33, 2): u right, v down
    visibility: np.ndarray           # (33,) in [0, 1]: how likely the landmark is seen, not occluded
    world: np.ndarray | None = None  # (33, 3) metres about the hips: x right, y down, z away from the camera

    def shifted(self, offset) -> "Landmarks":
        return Landmarks(self.points + np.asarray(offset, dtype=np.float64), self.visibility, self.world)

    def turned_back(self, turns: int, width: int, height: int) -> "Landmarks":
        """Found on a width x height image turned counter-clockwise by `turns` quarter turns
        (np.rot90): the same person on the image as it was. Undoing one quarter turn of an image
        whose width was w takes its pixel (u, v) to (w - v, u) and a direction (x, y) to (-y, x):
        the 3D landmarks turn with the image (they are in the camera's frame)."""
        points, world = self.points, self.world
        for k in range(turns % 4, 0, -1):
            w = width if k % 2 == 1 else height          # the width before the k-th turn
            points = np.column_stack([w - points[:, 1], points[:, 0]])
            if world is not None:
                world = np.column_stack([-world[:, 1], world[:, 0], world[:, 2]])
        return Landmarks(points, self.visibility, world)

    def box(self) -> np.ndarray:
        """The person's box (x0, y0, x1, y1) around the landmarks the model sees."""
        seen = self.visibility >= 0.5
        points = self.points[seen] if seen.sum() >= 2 else self.points
        return np.concatenate([points.min(axis=0), points.max(axis=0)])


# ---------------------------------------------------------------- the detector (optional packages)

class MediaPipeDetector:
    """MediaPipe's legacy `solutions.pose` (model_complexity=1: the only model its wheel ships) and
    OpenCV to read images and movies. Run it inside native_logs_silenced()."""

    def __init__(self):
        import cv2
        import mediapipe

        self.cv2, self.version, self.solution = cv2, mediapipe.__version__, mediapipe.solutions.pose
        self.poses = {}

    def landmarks(self, rgb: np.ndarray, expected: bool = False) -> Landmarks | None:
        """The most prominent person; `expected`: someone is known to be there (a fainter one kept)."""
        score = MIN_SCORE_EXPECTED if expected else MIN_SCORE
        if score not in self.poses:
            self.poses[score] = self.solution.Pose(static_image_mode=True, model_complexity=1,
                                                   min_detection_confidence=score)
        found = self.poses[score].process(np.ascontiguousarray(rgb))
        if found.pose_landmarks is None:
            return None
        marks = found.pose_landmarks.landmark
        h, w = rgb.shape[:2]
        points = np.array([(m.x * w, m.y * h) for m in marks])
        visibility = np.clip([m.visibility for m in marks], 0.0, 1.0)
        world = None
        if found.pose_world_landmarks is not None:
            world = np.array([(m.x, m.y, m.z) for m in found.pose_world_landmarks.landmark])
        return Landmarks(points, visibility, world)

    def read_image(self, path) -> np.ndarray | None:
        """RGB pixels as stored: EXIF orientation is ignored, as Blender shows the image."""
        cv2 = self.cv2
        data = np.fromfile(str(path), dtype=np.uint8)       # (a non-ASCII path too)
        bgr = cv2.imdecode(data, cv2.IMREAD_COLOR | cv2.IMREAD_IGNORE_ORIENTATION) if data.size else None
        return None if bgr is None else bgr[:, :, ::-1]

    def movie_frames(self, path, every: int = 1):
        """(0-based frame number, RGB pixels) of every `every`-th frame; nothing if unreadable."""
        movie = self.cv2.VideoCapture(str(path))
        try:
            index = 0
            while movie.grab():
                if index % every == 0:
                    ok, bgr = movie.retrieve()
                    if ok:
                        yield index, bgr[:, :, ::-1]
                index += 1
        finally:
            movie.release()

    def close(self):
        for pose in self.poses.values():
            pose.close()


@contextlib.contextmanager
def native_logs_silenced():
    """MediaPipe's C++ side and TFLite write INFO and WARNING lines to file descriptor 2, also from
    their own threads: for the while, that descriptor goes to /dev/null. Python's sys.stderr, where
    it wrote to that descriptor, writes to the real standard error meanwhile: our one-line messages
    still get there."""
    try:
        real = os.dup(2)
    except OSError:
        yield
        return
    try:
        direct = sys.stderr.fileno() == 2
    except (AttributeError, OSError, ValueError):      # redirected to a Python object
        direct = False
    shown = sys.stderr
    shown.flush()
    if direct:
        sys.stderr = open(os.dup(real), "w", encoding=getattr(shown, "encoding", None) or "utf-8",
                          errors="backslashreplace", buffering=1)
    with open(os.devnull, "wb") as null:
        os.dup2(null.fileno(), 2)
    try:
        yield
    finally:
        if direct:
            sys.stderr.close()
            sys.stderr = shown
        os.dup2(real, 2)
        os.close(real)


def load_detector() -> MediaPipeDetector:
    """The detector, or BadInput (exit 2, one line) saying how to install it."""
    try:
        return MediaPipeDetector()
    except ImportError:
        raise BadInput("detect", INSTALL_HINT) from None


def check_detector() -> str:
    """`make setup-detect`'s check: the detector loads and runs (on a blank image)."""
    with native_logs_silenced():
        detector = load_detector()
        try:
            detector.landmarks(np.zeros((64, 64, 3), np.uint8))
        finally:
            detector.close()
    return f"mediapipe {detector.version}"


# ---------------------------------------------------------------- one person's figure

def grown(box, margin: float = BOX_MARGIN) -> np.ndarray:
    """A box (x0, y0, x1, y1) grown by `margin` of its size per side."""
    x0, y0, x1, y1 = map(float, box)
    dx, dy = margin * (x1 - x0), margin * (y1 - y0)
    return np.array([x0 - dx, y0 - dy, x1 + dx, y1 + dy])


def crop_box(box, width: int, height: int, margin: float = 0.0):
    """The pixel rectangle (x0, y0, x1, y1), integers, that the detector sees for a box: grown by
    `margin` per side and clipped to the image; None if nothing is left."""
    x0, y0, x1, y1 = grown(box, margin)
    x0, x1 = max(0, math.floor(x0)), min(width, math.ceil(x1))
    y0, y1 = max(0, math.floor(y0)), min(height, math.ceil(y1))
    return (x0, y0, x1, y1) if x1 - x0 >= 2 and y1 - y0 >= 2 else None


def find_person(detector, rgb: np.ndarray, box=None) -> Landmarks | None:
    """The person inside `box` (pixels; None: the most prominent person of the whole image), in the
    image's pixels. The model takes the looks at the box (LOOK_MARGINS, each at QUARTER_TURNS) in
    turn; of the people found whose torso lies in the box, the one who fits it best, is centred in it
    and is seen most surely is taken, at once when they fit it to CLEAR_FIT. Where two people share
    the box (the nearer player, a dance partner), the user's is the one the box frames: one look
    finds one, another the other. Inside a box someone is expected, so a fainter detection is
    accepted there. One look per person found is chosen, never an average of looks: averaging
    three looks helped DEV and hurt TEST (BENCHMARKS.md §11)."""
    if box is None:
        return detector.landmarks(rgb, expected=False)
    best, best_score = None, -math.inf
    for margin in LOOK_MARGINS:
        crop = crop_box(box, rgb.shape[1], rgb.shape[0], margin)
        if crop is None:
            return None
        for turns in QUARTER_TURNS:
            found = seen(detector, rgb, crop, turns)
            if found is None or not in_box(found, box):
                continue
            score = fit(found, box) - centre_offset(found, box) + VISIBILITY_WEIGHT * body_visibility(found)
            if score > best_score:
                best, best_score = found, score
            if fit(found, box) >= CLEAR_FIT:
                return best
    return best


def in_box(found: Landmarks, box) -> bool:
    """The person found is the box's: the torso's centre inside it, and not a small figure in a corner."""
    x0, y0, x1, y1 = box
    u, v = torso_centre(found)
    person = found.box()
    return x0 <= u <= x1 and y0 <= v <= y1 and person[3] - person[1] >= MIN_HEIGHT_IN_BOX * (y1 - y0)


def torso_centre(found: Landmarks) -> np.ndarray:
    return found.points[[LANDMARK[n] for n in MIDPOINTS["pelvis"] + MIDPOINTS["neck"]]].mean(axis=0)


def seen(detector, rgb: np.ndarray, crop, turns: int) -> Landmarks | None:
    """The person the model finds in the pixel rectangle `crop` of the image, turned counter-clockwise
    by `turns` quarter turns, in the image's pixels."""
    x0, y0, x1, y1 = crop
    found = detector.landmarks(np.ascontiguousarray(np.rot90(rgb[y0:y1, x0:x1], turns)), expected=True)
    return None if found is None else found.turned_back(turns, x1 - x0, y1 - y0).shifted((x0, y0))


def fit(found: Landmarks, box) -> float:
    """How well the person found fills the box: the IoU of all their landmarks' box with the box
    less its BOX_MARGIN (a box is a person's box grown by BOX_MARGIN per side, as the benchmark's
    and a movie's next crop are)."""
    person = np.concatenate([found.points.min(axis=0), found.points.max(axis=0)])
    inner = grown(box, -BOX_MARGIN / (1 + 2 * BOX_MARGIN))
    overlap = np.prod(np.clip(np.minimum(person[2:], inner[2:]) - np.maximum(person[:2], inner[:2]), 0, None))
    union = np.prod(person[2:] - person[:2]) + np.prod(inner[2:] - inner[:2]) - overlap
    return float(overlap / union) if union > 0 else 0.0


def centre_offset(found: Landmarks, box) -> float:
    """The torso centre's distance from the box's centre, in box widths and heights."""
    x0, y0, x1, y1 = map(float, box)
    torso = torso_centre(found)
    return float(np.hypot((torso[0] - (x0 + x1) / 2) / (x1 - x0), (torso[1] - (y0 + y1) / 2) / (y1 - y0)))


def body_visibility(found: Landmarks) -> float:
    """The mean visibility of the 12 landmarks that are joints of the body model."""
    return float(found.visibility[list(LANDMARK.values())].mean())


def root_direction(world) -> int | str:
    """The root direction k (CONTRACT §2) of the person in the detector's 3D landmarks, else "auto".

    In the camera frame (x right, y up, z toward the camera) the person's left is
    l = unit(left_hip - right_hip) + unit(left_shoulder - right_shoulder) on the floor plane, and
    their forward f = l x up = (-l_z, 0, l_x). The camera lies at theta from f toward l:
    theta = atan2(c.l, c.f) with c = +z, so theta = atan2(l_z, l_x); k = theta / 45 degrees + 1.
    """
    camera = camera_frame_joints(world)
    if camera is None:
        return "auto"
    left = np.zeros(3)
    for a, b in (("left_hip", "right_hip"), ("left_shoulder", "right_shoulder")):
        d = camera[JOINT_INDEX[a]] - camera[JOINT_INDEX[b]]
        n = np.linalg.norm(d)
        if not np.isfinite(n) or n == 0:
            return "auto"
        left += d / n
    left[1] = 0.0
    if np.hypot(left[0], left[2]) < 1e-6:
        return "auto"
    theta = math.atan2(left[2], left[0])
    return int(round(theta / (2 * math.pi / N_VIEWS))) % N_VIEWS + 1


# The detector's marker error, measured on the labelled photos' DEV half (BENCHMARKS §11): a median of
# 5.7% of the box's height, the box 1.5 times the person's; for a Gaussian error per axis the median
# distance is 1.18 sd, so the sd per axis is about 0.07 of the person's extent.
MARKER_NOISE_SHARE = 0.07


def marker_noise_px(points: np.ndarray) -> float | None:
    """How far off the detected markers (14, 2) are, as the figure's marker_noise_px: an sd per axis
    of MARKER_NOISE_SHARE of the person's extent (the larger side of their markers' box)."""
    seen = points[np.isfinite(points[:, 0])]
    if len(seen) < 2:
        return None
    extent = float(np.max(seen.max(axis=0) - seen.min(axis=0)))
    return round(MARKER_NOISE_SHARE * extent, 2) if extent > 0 else None


def figure_dict(found: Landmarks, width: int, height: int, image_path, frame: int | None = None) -> dict:
    """The posture-figure/1 of a detected person (CONTRACT §6).

    A joint whose landmark lies outside the image is null (the model guesses it; nobody sees it),
    with confidence 0; every other joint keeps the model's visibility as its confidence, also below
    0.5 (core weighs such a joint's evidence by it; the add-on flags its marker). Pelvis and neck
    are the midpoints of the model's hips and shoulders wherever it located both, also outside the
    image (a photo cut at the waist), at their lower visibility: core needs them to anchor the
    torso. The model's 3D landmarks go along as `detector_joints3d`, evidence for the depth signs,
    and how far off its markers are as `marker_noise_px` (marker_noise_px).
    """
    points = np.full((len(JOINTS), 2), np.nan)
    confidence = np.zeros(len(JOINTS))
    for name, i in LANDMARK.items():
        u, v = found.points[i]
        if np.isfinite(u) and np.isfinite(v) and 0 <= u <= width and 0 <= v <= height:
            points[JOINT_INDEX[name]] = (u, v)
            confidence[JOINT_INDEX[name]] = found.visibility[i]
    for name, pair in MIDPOINTS.items():
        ends = [LANDMARK[n] for n in pair]
        mid = found.points[ends].mean(axis=0)
        if np.all(np.isfinite(found.points[ends])) and near_image(mid, width, height):
            points[JOINT_INDEX[name]] = mid
            confidence[JOINT_INDEX[name]] = found.visibility[ends].min()
    out = {"format": FORMAT,
           "image": {"width": int(width), "height": int(height), "path": str(Path(image_path).absolute())},
           "root_direction": root_direction(found.world),
           "joints": {n: None if np.isnan(p[0]) else [round(float(p[0]), 2), round(float(p[1]), 2)]
                      for n, p in zip(JOINTS, points)},
           "confidence": {n: round(float(c), 4) for n, c in zip(JOINTS, confidence)}}
    noise = marker_noise_px(points)
    if noise is not None:
        out["marker_noise_px"] = noise
    world = camera_frame_joints(found.world)
    if world is not None:
        out["detector_joints3d"] = {n: [round(float(x), 4) for x in p] for n, p in zip(JOINTS, world)}
    if frame is not None:
        out["frame"] = int(frame)
    return out


def camera_frame_joints(world) -> np.ndarray | None:
    """The model's 3D landmarks as the 14 joints in the camera frame of CONTRACT §2 (x right, y up,
    z toward the camera; metres), pelvis and neck as midpoints; None without finite 3D."""
    if world is None:
        return None
    camera = np.asarray(world, dtype=np.float64) * (1.0, -1.0, -1.0)   # y down, z away -> up, toward
    out = np.empty((len(JOINTS), 3))
    for name, i in LANDMARK.items():
        out[JOINT_INDEX[name]] = camera[i]
    for name, pair in MIDPOINTS.items():
        out[JOINT_INDEX[name]] = out[[JOINT_INDEX[n] for n in pair]].mean(axis=0)
    return out if np.all(np.isfinite(out)) else None


# ---------------------------------------------------------------- the run

def input_files(sources) -> list[Path]:
    """Images and movies, folders expanded (their images and movies in sorted order), each once."""
    files, seen = [], set()
    for source in map(Path, sources):
        if source.is_dir():
            inside = sorted(p for p in source.iterdir()
                            if p.suffix.lower() in IMAGE_SUFFIXES | MOVIE_SUFFIXES and p.is_file())
            if not inside:
                raise BadInput(source, "the folder holds no images or movies")
        elif source.is_file():
            inside = [source]
        else:
            raise BadInput(source, "no such image, movie or folder")
        for path in inside:
            if path.resolve() not in seen:
                seen.add(path.resolve())
                files.append(path)
    return files


def output_stems(files: list[Path]) -> list[str]:
    """`<stem>` per input, `<parent>_<stem>` for inputs that share a stem (CONTRACT §6)."""
    stems = [p.stem for p in files]
    named = [f"{p.parent.name}_{p.stem}" if stems.count(p.stem) > 1 else p.stem for p in files]
    for name in named:
        if named.count(name) > 1:
            clash = [str(p) for p, n in zip(files, named) if n == name]
            raise BadInput(clash[1], f"would write {name}.json as {clash[0]} does: rename one of them")
    return named


def is_movie(path: Path) -> bool:
    return path.suffix.lower() in MOVIE_SUFFIXES


def check_box(box):
    if box is None:
        return None
    x0, y0, x1, y1 = box
    if not (x1 > x0 and y1 > y0):
        raise BadInput("--box", f"X0 Y0 X1 Y1 must have X1 > X0 and Y1 > Y0, not {x0:g} {y0:g} {x1:g} {y1:g}")
    return np.array(box, dtype=np.float64)


def output_folder(path) -> Path:
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise BadInput(path, "-o is the folder to write the figures into, not a file")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BadInput(path, f"cannot create the folder ({exc.strerror})") from None
    return folder


class _Run:
    """One `detect` run: its figures written as it goes, its worst status kept (0, 2 or 1)."""

    def __init__(self, detector, folder: Path, box, every: int, progress):
        self.detector, self.folder, self.box, self.every = detector, folder, box, every
        self.progress, self.status = progress, 0
        self.done, self.total = 0, 0                     # inputs, for the progress counter

    def fail(self, where, problem, status=2):
        print(f"error: {shown_path(where)}: {' '.join(str(problem).split())}", file=sys.stderr)
        self.status = 1 if 1 in (self.status, status) else 2        # our bug outranks bad input

    def write(self, path: Path, name: str, rgb, found, frame=None):
        figure = figure_dict(found, rgb.shape[1], rgb.shape[0], path, frame)
        write_atomic(self.folder / f"{name}.json", json.dumps(figure, indent=2) + "\n", [path])

    def start_box(self, rgb, where):
        """The user's --box on this image, or None (the most prominent person); False if it misses."""
        if self.box is None or crop_box(self.box, rgb.shape[1], rgb.shape[0]) is not None:
            return self.box
        self.fail(where, f"the --box lies outside the {rgb.shape[1]} x {rgb.shape[0]} image")
        return False

    def image(self, path: Path, name: str):
        rgb = self.detector.read_image(path)
        if rgb is None:
            return self.fail(path, "cannot read it as an image")
        box = self.start_box(rgb, path)
        if box is False:
            return
        found = find_person(self.detector, rgb, box)
        if found is None:
            return self.fail(path, "no person found" + (" in the --box" if box is not None else ""))
        self.write(path, name, rgb, found)

    def movie(self, path: Path, name: str):
        """Frame by frame, the person of the previous frame followed: the crop goes around them."""
        previous, frames = None, 0
        for frame, rgb in self.detector.movie_frames(path, self.every):
            frames += 1
            where = f"{path} frame {frame}"
            box = self.start_box(rgb, where)
            if box is False:
                return
            found = None if previous is None else find_person(self.detector, rgb, grown(previous.box()))
            if found is None:
                found = find_person(self.detector, rgb, box)
            if found is None:
                self.fail(where, "no person found")
            else:
                self.write(path, f"{name}_{frame:05d}", rgb, found, frame)
            previous = found if found is not None else previous
            self.progress(self.done, self.total, f"{path.name} frame {frame}")
        if frames == 0:
            self.fail(path, "cannot read it as a movie")


def detect_files(sources, out_dir, *, box=None, every: int = 1, progress=None) -> int:
    """CONTRACT §6's `detect`: one posture-figure/1 per image or movie frame into out_dir. Returns the
    exit status: 0, 2 when some input had no person or could not be read, 1 for an internal failure."""
    box = check_box(box)
    files = input_files(sources)
    names = output_stems(files)
    folder = output_folder(out_dir)
    with native_logs_silenced():
        detector = load_detector()
        run = _Run(detector, folder, box, every, progress or (lambda done, total, name="": None))
        run.total = len(files)
        try:
            for path, name in zip(files, names):
                try:
                    (run.movie if is_movie(path) else run.image)(path, name)
                except BadInput as exc:
                    run.fail(exc.where, exc.problem)
                except Exception as exc:  # our bug, not the user's: that input's error, exit 1 at the end
                    run.fail(path, f"internal error: {exc.__class__.__name__}: {exc} (please report it)", 1)
                run.done += 1
                run.progress(run.done, run.total, path.name)
        finally:
            detector.close()
    return run.status
