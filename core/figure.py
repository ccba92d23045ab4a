"""The 2D human figure F (paper Sec. 3.1) as the file posture-figure/1 (CONTRACT §3).

A figure is what the user marks on the photo: the 14 joints in pixels (u right,
v down, NaN where hidden), the root direction, and optionally the person's 3D
segment lengths. Validation lives here, so every caller sees the same rules.
"""

from __future__ import annotations

import json
import math
import os
import stat
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .body import (JOINTS, JOINT_INDEX, OPTIONAL_JOINTS, ROOT_DIRECTION_NAMES, SEGMENT_ALIASES,
                   SEGMENT_CHILD, SEGMENT_NAMES, SEGMENT_PARENT)
from .errors import BadInput
from .io import write_atomic

FORMAT = "posture-figure/1"

# Plausibility bounds: a figure is a few kB of pixel positions on a photo. Past these the input
# is a mistake (a wrong unit, a stray marker), and its numbers would only overflow downstream.
MAX_FIGURE_BYTES = 10_000_000
MAX_PIXELS = 1e6            # an image side, or a coordinate without an image
IMAGE_MARGIN = 1.0          # joints and principal point may lie this many image sizes outside it
MAX_JOINT_SPREAD = 50.0     # a joint lies within this many torso image lengths of the pelvis
MAX_OFF_AXIS_DEG = 80.0     # with a camera: how far off its axis a joint can be seen
MAX_PITCH_DEG = 80.0        # a camera's tilt, either way (as evaluate's --pitch-max)
LENGTH_RANGE = (1e-9, 1e9)  # segment_lengths in any unit, but a person's
MAX_MARKER_NOISE_PX = 1e6   # marker_noise_px: more is no marker at all


@dataclass
class Figure:
    name: str
    points: np.ndarray                      # (14, 2) pixels, NaN where hidden
    root_direction: int | str = 1           # 1..8 or "auto"
    width: float | None = None
    height: float | None = None
    image_path: str | None = None
    segment_lengths: dict = field(default_factory=dict)
    feet_on_floor: bool = False
    camera: dict | None = None
    person_height: float | None = None      # standing height, any unit (core.proportions)
    marker_noise_px: float | None = None    # how far off a marker may be: sd per axis, pixels (None: 2 px)
    head_top: np.ndarray | None = None
    frame: int | None = None                # the figure's frame number in a shot
    skip: bool = False                      # this frame of a shot has no usable markers
    confidence: np.ndarray = field(default_factory=lambda: np.ones(len(JOINTS)))  # (14,) in [0, 1]
    detector_joints3d: np.ndarray | None = None  # (14, 3) a 2D detector's own 3D guess, camera frame

    @property
    def visible(self) -> np.ndarray:
        return ~np.isnan(self.points[:, 0])

    @property
    def visible_segments(self) -> np.ndarray:
        v = self.visible
        return v[SEGMENT_PARENT] & v[SEGMENT_CHILD]


def _number(value, where, what) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise BadInput(where, f"{what} must be a number, not {_shown(value)}")
    try:
        number = float(value)
    except OverflowError:                   # an integer of hundreds of digits
        number = math.inf
    if not math.isfinite(number):
        raise BadInput(where, f"{what} must be a finite number, not {_shown(value)}")
    return number


def _shown(value) -> str:
    """A short rendering of a JSON value for a message (never one of thousands of digits)."""
    text = value if isinstance(value, str) else json.dumps(value) if not isinstance(value, int) \
        else (str(value) if abs(value) < 10 ** 40 else "an integer of many digits")
    return text if len(text) <= 40 else text[:37] + "..."


def parse_root_direction(value, where) -> int | str:
    """1..8, one of the eight names, or "auto" (CONTRACT §2)."""
    if isinstance(value, str):
        key = value.strip().lower().replace("_", "-").replace(" ", "-")
        if key == "auto":
            return "auto"
        if key in ROOT_DIRECTION_NAMES:
            return ROOT_DIRECTION_NAMES.index(key) + 1
        if key in {str(k) for k in range(1, 9)}:
            return int(key)
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value in range(1, 9):
        return int(value)
    raise BadInput(where, f"root_direction must be 1..8, a direction name or \"auto\", not {_shown(value)}")


def parse_segment_lengths(data, where) -> dict:
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise BadInput(where, "segment_lengths must be an object of segment names to lengths")
    lengths = {}
    # side-free names first, so that a side's own entry wins over its pair's
    for key in sorted(data, key=lambda k: k not in SEGMENT_ALIASES):
        names = SEGMENT_ALIASES.get(key, (key,))
        if names[0] not in SEGMENT_NAMES:
            raise BadInput(where, f"unknown segment {key!r} in segment_lengths")
        length = _number(data[key], where, f"segment_lengths.{key}")
        if length <= 0:
            raise BadInput(where, f"segment_lengths.{key} must be > 0, not {length:g}")
        if not LENGTH_RANGE[0] <= length <= LENGTH_RANGE[1]:
            raise BadInput(where, f"segment_lengths.{key} = {length:g} is not a person's segment in any unit "
                                  f"(expected {LENGTH_RANGE[0]:g} to {LENGTH_RANGE[1]:g})")
        lengths.update((name, length) for name in names)
    return lengths


def parse_person_height(value, where) -> float | None:
    if value is None:
        return None
    height = _number(value, where, "person_height")
    if height <= 0:
        raise BadInput(where, f"person_height must be > 0, not {height:g}")
    if not LENGTH_RANGE[0] <= height <= LENGTH_RANGE[1]:
        raise BadInput(where, f"person_height = {height:g} is not a person's height in any unit "
                              f"(expected {LENGTH_RANGE[0]:g} to {LENGTH_RANGE[1]:g})")
    return height


def parse_marker_noise(value, where) -> float | None:
    if value is None:
        return None
    noise = _number(value, where, "marker_noise_px")
    if not 0 < noise <= MAX_MARKER_NOISE_PX:
        raise BadInput(where, f"marker_noise_px must be > 0 and at most {MAX_MARKER_NOISE_PX:g}, not {noise:g}")
    return noise


def parse_frame(value, where) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or abs(value) > 10 ** 9:
        raise BadInput(where, f"frame must be an integer frame number, not {_shown(value)}")
    return value


def parse_confidence(data, where) -> np.ndarray:
    """A joint's confidence in [0, 1] (a detector's visibility score); absent joints are sure (1)."""
    confidence = np.ones(len(JOINTS))
    if data is None:
        return confidence
    if not isinstance(data, dict):
        raise BadInput(where, "confidence must be an object of joint names to numbers in [0, 1]")
    for name, value in data.items():
        if name in OPTIONAL_JOINTS:
            continue
        if name not in JOINT_INDEX:
            raise BadInput(where, f"unknown joint name {name!r} in confidence")
        if value is None:
            continue
        c = _number(value, where, f"confidence.{name}")
        if not 0 <= c <= 1:
            raise BadInput(where, f"confidence.{name} must be in [0, 1], not {c:g}")
        confidence[JOINT_INDEX[name]] = c
    return confidence


def parse_detector_joints3d(data, where) -> np.ndarray | None:
    """A detector's own 3D estimate of the 14 joints (optional; `detect` writes MediaPipe's): the
    camera frame of CONTRACT §2 (x right, y up, z toward the camera), any unit; null (NaN) for a
    joint it has no guess for. The depth signs lean on it (core.physical); its lengths and
    placement are not used."""
    if data is None:
        return None
    if not isinstance(data, dict) or set(data) - set(OPTIONAL_JOINTS) != set(JOINTS):
        raise BadInput(where, "detector_joints3d must be an object of the 14 joint names to [x, y, z] or null")
    out = np.full((len(JOINTS), 3), np.nan)
    for name, i in JOINT_INDEX.items():
        value = data[name]
        if value is None:
            continue
        if not isinstance(value, (list, tuple)) or len(value) != 3:
            raise BadInput(where, f"detector_joints3d.{name} must be [x, y, z] or null")
        out[i] = [_number(v, where, f"detector_joints3d.{name}") for v in value]
        if np.abs(out[i]).max() > LENGTH_RANGE[1]:
            raise BadInput(where, f"detector_joints3d.{name} lies too far out")
    return out


def _point(value, where, name):
    if value is None:
        return (math.nan, math.nan)
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise BadInput(where, f"{name} must be [u, v] or null")
    return (_number(value[0], where, name), _number(value[1], where, name))


def near_image(point, width, height) -> bool:
    """A pixel position on (or near) a width x height photo: inside it grown by IMAGE_MARGIN sizes."""
    size = np.array([width, height], dtype=np.float64)
    return bool(np.all((np.asarray(point) >= -IMAGE_MARGIN * size) & (np.asarray(point) <= (1 + IMAGE_MARGIN) * size)))


def _within(point, where, what, fig: "Figure") -> None:
    """A pixel position on (or near) the photo (near_image), else within MAX_PIXELS of the origin."""
    if fig.width and fig.height:
        if near_image(point, fig.width, fig.height):
            return
        raise BadInput(where, f"{what} at ({point[0]:g}, {point[1]:g}) lies far outside the "
                              f"{fig.width:g} x {fig.height:g} image")
    if np.all(np.abs(point) <= MAX_PIXELS):
        return
    raise BadInput(where, f"{what} at ({point[0]:g}, {point[1]:g}) is not a pixel position "
                          f"(|u| and |v| at most {MAX_PIXELS:g})")


def _parse_image(data, where, fig: "Figure") -> None:
    image = data.get("image")
    if image is None:
        return
    if not isinstance(image, dict):
        raise BadInput(where, "image must be an object {\"width\": W, \"height\": H, \"path\": ...}")
    for key in ("width", "height"):
        if key in image:
            value = _number(image[key], where, f"image.{key}")
            if not 0 < value <= MAX_PIXELS:
                raise BadInput(where, f"image.{key} must be > 0 and at most {MAX_PIXELS:g} pixels, not {value:g}")
            setattr(fig, key, value)
    if image.get("path") is not None:
        if not isinstance(image["path"], str):
            raise BadInput(where, "image.path must be a string")
        fig.image_path = image["path"]


def _parse_camera(data, where, fig: "Figure") -> None:
    camera = data.get("camera")
    if camera is None:
        return
    if not isinstance(camera, dict) or "focal_px" not in camera:
        raise BadInput(where, "camera must be {\"focal_px\": F, \"principal_point\": [cx, cy]}")
    focal = _number(camera["focal_px"], where, "camera.focal_px")
    # the figure seen through a lens this short would span more than ~127 degrees: no photo does
    extent = float(np.nanmax(np.ptp(fig.points[fig.visible], axis=0)))
    if not 0.25 * extent <= focal <= 1e3 * MAX_PIXELS:
        raise BadInput(where, f"camera.focal_px = {focal:g} is not a photo's focal length for a figure "
                              f"{extent:.0f} px across (expected {0.25 * extent:.0f} to {1e3 * MAX_PIXELS:g})")
    pp = camera.get("principal_point")
    if pp is not None:
        pp = np.array(_point(pp, where, "camera.principal_point"))
        if np.isnan(pp[0]):
            pp = None
        else:
            _within(pp, where, "camera.principal_point", fig)
            off = np.degrees(np.arctan(np.hypot(*(fig.points[fig.visible] - pp).T).max() / focal))
            if off > MAX_OFF_AXIS_DEG:
                raise BadInput(where, f"a joint lies {off:.1f} degrees off the camera's axis, more than any "
                                      f"photo sees: check camera.focal_px and camera.principal_point")
    fig.camera = {"focal_px": focal, "principal_point": None if pp is None else pp.tolist()}
    if camera.get("pitch_deg") is not None:
        pitch = _number(camera["pitch_deg"], where, "camera.pitch_deg")
        if not -MAX_PITCH_DEG <= pitch <= MAX_PITCH_DEG:
            raise BadInput(where, f"camera.pitch_deg = {pitch:g} is outside -{MAX_PITCH_DEG:g} to "
                                  f"{MAX_PITCH_DEG:g} degrees: a camera steeper than that sees no posture")
        fig.camera["pitch_deg"] = pitch


def parse_figure(data, where: str) -> Figure:
    """Validate a decoded posture-figure/1 object; BadInput for everything CONTRACT §3 calls bad."""
    if not isinstance(data, dict):
        raise BadInput(where, "a figure must be a JSON object")
    if data.get("format") != FORMAT:
        raise BadInput(where, f"format must be {FORMAT!r}, not {_shown(data.get('format'))}")
    joints = data.get("joints")
    if not isinstance(joints, dict):
        raise BadInput(where, "joints must be an object of the 14 joint names")
    unknown = sorted(set(joints) - set(JOINTS) - set(OPTIONAL_JOINTS))
    if unknown:
        raise BadInput(where, f"unknown joint name {unknown[0]!r}")
    missing = [n for n in JOINTS if n not in joints]
    if missing:
        raise BadInput(where, f"joints lacks {', '.join(missing)} (use null for a hidden joint)")
    fig = Figure(name=str(where), points=np.array([_point(joints[n], where, f"joint {n}") for n in JOINTS]))
    if joints.get("head_top") is not None:
        fig.head_top = np.array(_point(joints["head_top"], where, "joint head_top"))
    _parse_image(data, where, fig)
    fig.frame = parse_frame(data.get("frame"), where)
    skip = data.get("skip")                          # null: as if absent
    if skip is not None and not isinstance(skip, bool):
        raise BadInput(where, "skip must be true or false")
    if skip:                                         # a shot's frame without usable markers
        fig.skip = True                              # (its joints are not checked further)
        fig.root_direction = parse_root_direction(data.get("root_direction", "auto"), where)
        return fig

    for n in ("pelvis", "neck"):
        if not fig.visible[JOINT_INDEX[n]]:
            raise BadInput(where, f"the {n} must be visible (it anchors the torso)")
    for n, p in zip(JOINTS, fig.points):
        if not np.isnan(p[0]):
            _within(p, where, f"joint {n}", fig)
    pelvis = fig.points[JOINT_INDEX["pelvis"]]
    torso = float(np.hypot(*(fig.points[JOINT_INDEX["neck"]] - pelvis)))
    if torso <= 1e-9 * max(1.0, float(np.abs(pelvis).max())):
        raise BadInput(where, "pelvis and neck coincide: the torso has no length in the image")
    spread = np.hypot(*(fig.points[fig.visible] - pelvis).T).max() / torso
    if spread > MAX_JOINT_SPREAD:
        far = JOINTS[int(np.nanargmax(np.hypot(*(fig.points - pelvis).T)))]
        raise BadInput(where, f"joint {far} lies {spread:.0f} torso lengths from the pelvis: a misplaced marker?")
    if int(fig.visible_segments[1:].sum()) < 2:
        raise BadInput(where, "fewer than two limb segments are visible")

    fig.root_direction = parse_root_direction(data.get("root_direction", "auto"), where)
    fig.segment_lengths = parse_segment_lengths(data.get("segment_lengths"), where)
    fig.person_height = parse_person_height(data.get("person_height"), where)
    fig.marker_noise_px = parse_marker_noise(data.get("marker_noise_px"), where)
    feet = data.get("feet_on_floor")                 # null: as if absent
    if feet is not None and not isinstance(feet, bool):
        raise BadInput(where, "feet_on_floor must be true or false")
    fig.feet_on_floor = bool(feet)
    fig.confidence = parse_confidence(data.get("confidence"), where)
    fig.detector_joints3d = parse_detector_joints3d(data.get("detector_joints3d"), where)
    _parse_camera(data, where, fig)
    return fig


def _unique_keys(pairs):
    """JSON objects with a key given twice are ambiguous: refuse them rather than keep the last."""
    keys = [k for k, _ in pairs]
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        raise ValueError(f"the key {dup!r} is given twice")
    return dict(pairs)


def read_json_file(path, what: str, max_bytes: int = MAX_FIGURE_BYTES):
    """A small JSON document from a regular file; BadInput naming the file for anything wrong with it
    (not a regular file, too large, not UTF-8, malformed, nested too deeply, duplicate keys)."""
    path = Path(path)
    try:
        st = os.stat(path)
        if not stat.S_ISREG(st.st_mode):
            raise BadInput(path, f"not a regular file: cannot read it as {what}")
        if st.st_size > max_bytes:
            raise BadInput(path, f"{st.st_size / 1e6:.1f} MB is too large for {what} (at most {max_bytes / 1e6:g} MB)")
        raw = path.read_bytes()
    except OSError as exc:
        raise BadInput(path, f"cannot read {what} ({exc.strerror or exc.__class__.__name__})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise BadInput(path, f"{what} must be UTF-8 text (byte {exc.start} is not)") from None
    try:
        return json.loads(text, object_pairs_hook=_unique_keys)
    except json.JSONDecodeError as exc:
        raise BadInput(path, f"malformed JSON at line {exc.lineno} column {exc.colno}: {exc.msg}") from None
    except ValueError as exc:           # a duplicate key, or an integer of thousands of digits
        problem = "a number of thousands of digits" if "digits" in str(exc) else exc
        raise BadInput(path, f"malformed JSON: {problem}") from None
    except RecursionError:
        raise BadInput(path, "malformed JSON: nested too deeply") from None


def load_figure(path) -> Figure:
    return parse_figure(read_json_file(path, "a figure"), str(path))


def figure_to_dict(fig: Figure) -> dict:
    joints = {n: (None if np.isnan(p[0]) else [float(p[0]), float(p[1])]) for n, p in zip(JOINTS, fig.points)}
    if fig.head_top is not None:
        joints["head_top"] = [float(fig.head_top[0]), float(fig.head_top[1])]
    out = {"format": FORMAT}
    image = {k: v for k, v in (("width", fig.width), ("height", fig.height), ("path", fig.image_path)) if v is not None}
    if image:
        out["image"] = image
    out["root_direction"] = fig.root_direction
    out["joints"] = joints
    if fig.segment_lengths:
        out["segment_lengths"] = dict(fig.segment_lengths)
    if fig.person_height is not None:
        out["person_height"] = fig.person_height
    if fig.marker_noise_px is not None:
        out["marker_noise_px"] = fig.marker_noise_px
    if fig.feet_on_floor:
        out["feet_on_floor"] = True
    if fig.camera:
        out["camera"] = fig.camera
    if fig.frame is not None:
        out["frame"] = fig.frame
    if fig.skip:
        out["skip"] = True
    if np.any(fig.confidence < 1):
        out["confidence"] = {n: float(c) for n, c in zip(JOINTS, fig.confidence)}
    if fig.detector_joints3d is not None:
        out["detector_joints3d"] = {n: None if np.isnan(p[0]) else [float(v) for v in p]
                                    for n, p in zip(JOINTS, fig.detector_joints3d)}
    return out


def save_figure(fig: Figure, path) -> None:
    write_atomic(path, json.dumps(figure_to_dict(fig), indent=2) + "\n")
