"""The 2D human figure F (paper Sec. 3.1) as the file posture-figure/1 (CONTRACT §3).

A figure is what the user marks on the photo: the 14 joints in pixels (u right,
v down, NaN where hidden), the root direction, and optionally the person's 3D
segment lengths. Validation lives here, so every caller sees the same rules.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .body import (JOINTS, JOINT_INDEX, OPTIONAL_JOINTS, ROOT_DIRECTION_NAMES, SEGMENT_ALIASES,
                   SEGMENT_CHILD, SEGMENT_NAMES, SEGMENT_PARENT)
from .errors import BadInput
from .io import write_atomic

FORMAT = "posture-figure/1"
_KEYS = {"format", "image", "root_direction", "joints", "segment_lengths", "feet_on_floor", "camera"}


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
    head_top: np.ndarray | None = None

    @property
    def visible(self) -> np.ndarray:
        return ~np.isnan(self.points[:, 0])

    @property
    def visible_segments(self) -> np.ndarray:
        v = self.visible
        return v[SEGMENT_PARENT] & v[SEGMENT_CHILD]


def _number(value, where, what) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise BadInput(where, f"{what} must be a number, not {json.dumps(value)[:40]}")
    if not math.isfinite(value):
        raise BadInput(where, f"{what} must be finite, not {value}")
    return float(value)


def parse_root_direction(value, where) -> int | str:
    """1..8, one of the eight names, or "auto" (CONTRACT §2)."""
    if isinstance(value, str):
        key = value.strip().lower().replace("_", "-").replace(" ", "-")
        if key == "auto":
            return "auto"
        if key in ROOT_DIRECTION_NAMES:
            return ROOT_DIRECTION_NAMES.index(key) + 1
        if key.isdigit():
            value = int(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value) or not 1 <= value <= 8:
        raise BadInput(where, f"root_direction must be 1..8, a direction name or \"auto\", not {json.dumps(value)}")
    return int(value)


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
        lengths.update((name, length) for name in names)
    return lengths


def _point(value, where, name):
    if value is None:
        return (math.nan, math.nan)
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise BadInput(where, f"joint {name} must be [u, v] or null")
    return (_number(value[0], where, f"joint {name}"), _number(value[1], where, f"joint {name}"))


def parse_figure(data, where: str) -> Figure:
    """Validate a decoded posture-figure/1 object; BadInput for everything CONTRACT §3 calls bad."""
    if not isinstance(data, dict):
        raise BadInput(where, "a figure must be a JSON object")
    if data.get("format") != FORMAT:
        raise BadInput(where, f"format must be {FORMAT!r}, not {json.dumps(data.get('format'))}")
    joints = data.get("joints")
    if not isinstance(joints, dict):
        raise BadInput(where, "joints must be an object of the 14 joint names")
    unknown = sorted(set(joints) - set(JOINTS) - set(OPTIONAL_JOINTS))
    if unknown:
        raise BadInput(where, f"unknown joint name {unknown[0]!r}")
    missing = [n for n in JOINTS if n not in joints]
    if missing:
        raise BadInput(where, f"joints lacks {', '.join(missing)} (use null for a hidden joint)")
    points = np.array([_point(joints[n], where, n) for n in JOINTS], dtype=np.float64)
    head_top = None
    if joints.get("head_top") is not None:
        head_top = np.array(_point(joints["head_top"], where, "head_top"))

    fig = Figure(name=str(where), points=points)
    for n in ("pelvis", "neck"):
        if not fig.visible[JOINT_INDEX[n]]:
            raise BadInput(where, f"the {n} must be visible (it anchors the torso)")
    if np.allclose(points[JOINT_INDEX["pelvis"]], points[JOINT_INDEX["neck"]]):
        raise BadInput(where, "pelvis and neck coincide: the torso has no length in the image")
    if int(fig.visible_segments[1:].sum()) < 2:
        raise BadInput(where, "fewer than two limb segments are visible")

    fig.root_direction = parse_root_direction(data.get("root_direction", "auto"), where)
    image = data.get("image") or {}
    if not isinstance(image, dict):
        raise BadInput(where, "image must be an object")
    for key in ("width", "height"):
        if key in image:
            value = _number(image[key], where, f"image.{key}")
            if value <= 0:
                raise BadInput(where, f"image.{key} must be > 0")
            setattr(fig, key, value)
    if image.get("path") is not None:
        if not isinstance(image["path"], str):
            raise BadInput(where, "image.path must be a string")
        fig.image_path = image["path"]
    fig.segment_lengths = parse_segment_lengths(data.get("segment_lengths"), where)
    feet = data.get("feet_on_floor", False)
    if not isinstance(feet, bool):
        raise BadInput(where, "feet_on_floor must be true or false")
    fig.feet_on_floor = feet
    camera = data.get("camera")
    if camera is not None:
        if not isinstance(camera, dict) or "focal_px" not in camera:
            raise BadInput(where, "camera must be {\"focal_px\": F, \"principal_point\": [cx, cy]}")
        focal = _number(camera["focal_px"], where, "camera.focal_px")
        if focal <= 0:
            raise BadInput(where, "camera.focal_px must be > 0")
        pp = camera.get("principal_point")
        fig.camera = {"focal_px": focal,
                      "principal_point": list(_point(pp, where, "camera.principal_point")) if pp is not None else None}
    fig.head_top = head_top
    return fig


def load_figure(path) -> Figure:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise BadInput(path, f"cannot read the figure ({exc.__class__.__name__}: {exc.strerror or exc})") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise BadInput(path, f"malformed JSON at line {exc.lineno} column {exc.colno}: {exc.msg}") from None
    return parse_figure(data, str(path))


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
    if fig.feet_on_floor:
        out["feet_on_floor"] = True
    if fig.camera:
        out["camera"] = fig.camera
    return out


def save_figure(fig: Figure, path) -> None:
    write_atomic(path, json.dumps(figure_to_dict(fig), indent=2) + "\n")
