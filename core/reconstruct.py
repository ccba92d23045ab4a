"""The whole reconstruction (paper Fig. 1) and its result, posture-result/1 (CONTRACT §4).

figure -> angles and visibility -> pivotal posture retrieval (Sec. 3.1) ->
pivotal posture turned to the root direction and given the figure's segment
lengths -> physical constraint (Sec. 3.2.1) -> optional environmental
constraint (Sec. 3.2.2).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .body import (JOINT_INDEX as J, JOINTS, SEGMENT_CHILD, SEGMENT_NAMES, SEGMENT_PARENT, SEGMENTS,
                   image_angle, pixels_to_plane, view_angle, view_rotation)
from .environmental import feet_on_floor as apply_feet_on_floor
from .errors import BadInput
from .figure import Figure
from .physical import GIRDLE_JOINTS, PhysicalOptions, reconstruct_physical
from .retrieval import RetrievalOptions, retrieve, scores

RESULT_FORMAT = "posture-result/1"


@dataclass(frozen=True)
class Options:
    retrieval: RetrievalOptions = RetrievalOptions()
    girdle: str = "figure"          # shoulders and hips: "figure" or "pivotal" (core.physical)


@dataclass
class Result:
    joints3d: np.ndarray            # (14, 3) camera frame, pelvis at the origin
    root_direction: int
    pivotal: int
    pivotal_score: float
    pivotal_source: str
    pivotal_frame: int
    pivotal_joints3d: np.ndarray
    candidates: list                # [(posture, score)], best first
    depth_signs: dict
    scale: float                    # pixels per output unit (scaled orthographic s)
    pelvis_px: np.ndarray           # the figure's pelvis in pixels: joint j ~ pelvis_px + s (x_j, -y_j)
    timings_ms: dict
    floor: float | None = None      # floor height when feet were put on the floor
    flat: list = field(default_factory=list)


def figure_angles(fig: Figure):
    """Image-plane points, image angles alpha_Fj (Eq. 1) and which segments vote in the retrieval."""
    plane = pixels_to_plane(fig.points)
    d = plane[SEGMENT_CHILD] - plane[SEGMENT_PARENT]
    length = np.hypot(d[:, 0], d[:, 1])
    voting = fig.visible_segments & (length > 0)     # a segment seen end-on has no angle
    alpha = np.where(voting, image_angle(np.nan_to_num(d)), 0.0)
    return plane, alpha, voting


def segment_lengths_for(fig: Figure, library_lengths: np.ndarray):
    """The person's l_j: the figure's where given, the rest from the library's proportions
    scaled to best match the given ones (least squares). Returns (lengths, scale)."""
    given = np.array([n in fig.segment_lengths for n in SEGMENT_NAMES])
    if not given.any():
        return library_lengths.astype(np.float64), 1.0
    g = np.array([fig.segment_lengths.get(n, 0.0) for n in SEGMENT_NAMES])
    ref = library_lengths.astype(np.float64)
    c = float(np.dot(ref[given], g[given]) / np.dot(ref[given], ref[given]))
    return np.where(given, g, c * ref), c


def retarget(joints: np.ndarray, unit_vectors: np.ndarray, lengths: np.ndarray, girdle_scale: float):
    """A posture (14, 3) rebuilt with segment lengths `lengths`: directions kept, girdle offsets scaled."""
    out = np.zeros((14, 3))
    name, p, c = SEGMENTS[0]
    out[J[c]] = unit_vectors[0] * lengths[0]
    for anchor, joint in GIRDLE_JOINTS:
        out[J[joint]] = out[J[anchor]] + (joints[J[joint]] - joints[J[anchor]]) * girdle_scale
    for j, (name, p, c) in enumerate(SEGMENTS[1:], start=1):
        out[J[c]] = out[J[p]] + unit_vectors[j] * lengths[j]
    return out


def reconstruct(fig: Figure, library, *, top_k: int = 10, feet_on_floor: bool | None = None,
                candidate: int | None = None, depth_signs: dict | None = None,
                options: Options = Options()) -> Result:
    """Reconstruct one figure against a posture library."""
    if len(library) == 0:
        raise BadInput("library", "the library holds no postures")
    t0 = time.perf_counter()
    plane, alpha, voting = figure_angles(fig)
    found = retrieve(library, alpha, voting, fig.root_direction, top_k, options.retrieval)
    pivotal = found.pivotal
    if candidate is not None:
        if not 0 <= candidate < len(library):
            raise BadInput("candidate", f"posture {candidate} is not in the library of {len(library)}")
        pivotal = int(candidate)
    t1 = time.perf_counter()

    k = found.root_direction
    lengths, girdle_scale = segment_lengths_for(fig, library.segment_lengths[pivotal])
    rot = view_rotation(view_angle(k))
    piv = retarget(library.joints[pivotal].astype(np.float64), library.unit_vectors[pivotal].astype(np.float64),
                   lengths, girdle_scale) @ rot.T
    unknown = set(depth_signs or {}) - set(SEGMENT_NAMES)
    if unknown:
        raise BadInput("depth_signs", f"unknown segment {sorted(unknown)[0]!r}")
    phys = reconstruct_physical(plane, fig.visible, lengths, piv,
                                PhysicalOptions(girdle=options.girdle, depth_signs=dict(depth_signs or {})))
    joints, floor = phys.joints, None
    if fig.feet_on_floor if feet_on_floor is None else feet_on_floor:
        joints, floor = apply_feet_on_floor(joints)
    t2 = time.perf_counter()

    by_number = dict(zip(found.postures.tolist(), found.scores.tolist()))
    if pivotal not in by_number:
        by_number[pivotal] = float(scores(library.codes, library.bins, alpha, voting, k,
                                          options.retrieval)[pivotal])
    return Result(
        joints3d=joints, root_direction=k, pivotal=pivotal, pivotal_score=by_number[pivotal],
        pivotal_source=library.source(pivotal), pivotal_frame=int(library.frame[pivotal]),
        pivotal_joints3d=piv, candidates=list(zip(found.postures.tolist(), found.scores.tolist())),
        depth_signs=phys.depth_signs, scale=phys.scale, pelvis_px=fig.points[J["pelvis"]].copy(),
        timings_ms={"retrieve": (t1 - t0) * 1e3, "reconstruct": (t2 - t1) * 1e3},
        floor=floor, flat=phys.flat)


def _joints_dict(joints):
    return {n: [round(float(x), 6) for x in p] for n, p in zip(JOINTS, joints)}


def result_to_dict(result: Result, figure_name: str) -> dict:
    out = {
        "format": RESULT_FORMAT,
        "figure": figure_name,
        "root_direction": result.root_direction,
        "joints3d": _joints_dict(result.joints3d),
        "pivotal": {"posture": result.pivotal, "source": result.pivotal_source, "frame": result.pivotal_frame,
                    "score": round(result.pivotal_score, 6), "joints3d": _joints_dict(result.pivotal_joints3d)},
        "candidates": [{"posture": int(i), "score": round(float(s), 6)} for i, s in result.candidates],
        "depth_signs": dict(result.depth_signs),
        "timings_ms": {k: round(v, 3) for k, v in result.timings_ms.items()},
        "scale_px": round(result.scale, 6),
    }
    if result.floor is not None:
        out["floor_height"] = round(result.floor, 6)
    return out


def error_dict(figure_name: str, message: str) -> dict:
    return {"format": RESULT_FORMAT, "figure": figure_name, "error": message}
