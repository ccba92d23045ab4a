"""The evaluation protocol of CONTRACT §7 (the paper's Sec. 4, Tables 2 and 3).

Each test posture (every `every`-th frame of each test clip) is seen by a
level perspective camera at a random root direction, turned by up to +-22.5
degrees more, at a random distance, focal length and principal point; the
projected joints get 2 px of labelling noise and become a figure with the
person's segment lengths. The reconstruction is scored against the truth in
that camera's frame. The random draws, per figure in this order from one
generator seeded with `seed`: k, the extra turn, the distance, the height
share, the principal point's u and v shifts, then the 14 x 2 noise values, and
only with a pitch range (CONTRACT §7.1's tilted case) the pitch last, so that a
seed gives the same figures with and without it (and as before it existed).
The pitch is drawn uniformly in [-min(5, pitch_max), pitch_max] degrees
(positive = looking down): pitch_max 15 is the contract's [-5, +15].
No lengths (CONTRACT §7.1's photo protocol): the figures carry no
segment_lengths, and nRMSE is computed after scaling the estimate by one
least-squares factor.
Scaled segments (issue 9's "+-15%" row, a body unlike any in the data): with
scale_segments x, each of the nine segments of the figure's posture is scaled
by its own factor drawn uniformly in [1 - x, 1 + x] (mirror pairs drawn
independently, so left and right may differ), the very last draws of a figure,
so that a seed's other draws stay as they are. The directions and the girdle
offsets are kept; the figure's segment_lengths (when given) are the scaled
ones, and the height that normalises the errors stays the clip's.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .body import (JOINT_INDEX as J, JOINTS, PERSON_HEIGHT, SEGMENT_INDEX, SEGMENT_NAMES, facing_angle, rebuild,
                   pitch_rotation, segment_vectors, view_rotation, yaw_matrices)
from .errors import BadInput
from .figure import Figure
from .io import write_atomic
from .metrics import (depth_sign_counts, kabsch, length_ratio_error, no_answer, nrmse, pa_mpjpe_mm,
                      segment_angle_error_deg)
from .reconstruct import Options, reconstruct

# The protocol's numbers (CONTRACT §7, step 2-3; Table 3's level feet)
IMAGE_SIZE = 1000.0
NOISE_PX = 2.0
EXTRA_TURN_DEG = 22.5        # the root direction is known to the nearest of eight
DISTANCE_M = (3.5, 8.0)      # for a person of PERSON_HEIGHT
HEIGHT_SHARE = (0.5, 0.85)   # of the image height, the person's
PRINCIPAL_SHIFT = 0.1        # of the image size, in u and in v
LEVEL_FEET_M = 0.03          # for a person of PERSON_HEIGHT
LEG_SEGMENTS = ("left_lower_leg", "left_upper_leg", "right_lower_leg", "right_upper_leg")


@dataclass
class View:
    k: int
    theta: float
    distance: float
    share: float
    principal: np.ndarray
    noise: np.ndarray
    pitch: float = 0.0          # radians, positive = looking down


def draw_view(rng: np.random.Generator, height: float) -> View:
    k = int(rng.integers(1, 9))
    theta = np.radians((k - 1) * 45.0 + rng.uniform(-EXTRA_TURN_DEG, EXTRA_TURN_DEG))
    distance = rng.uniform(*DISTANCE_M) * height / PERSON_HEIGHT
    share = rng.uniform(*HEIGHT_SHARE)
    principal = IMAGE_SIZE / 2 + rng.uniform(-PRINCIPAL_SHIFT, PRINCIPAL_SHIFT, size=2) * IMAGE_SIZE
    return View(k, theta, distance, share, principal, rng.normal(0.0, NOISE_PX, size=(len(JOINTS), 2)))


def draw_pitch(rng: np.random.Generator, pitch_max: float) -> float:
    """A camera pitch in radians, uniform in [-min(5, pitch_max), pitch_max] degrees."""
    return float(np.radians(rng.uniform(-min(5.0, pitch_max), pitch_max)))


def draw_segment_scales(rng: np.random.Generator, spread: float) -> np.ndarray:
    """(9,) factors, one per segment, uniform in [1 - spread, 1 + spread]."""
    return rng.uniform(1.0 - spread, 1.0 + spread, size=len(SEGMENT_NAMES))


def scale_segments_of(joints: np.ndarray, factors: np.ndarray) -> np.ndarray:
    """The posture (14, 3) with each segment's length times its factor (9,): directions and girdle
    offsets kept, the pelvis where it was."""
    vectors = segment_vectors(joints)
    lengths = np.linalg.norm(vectors, axis=-1)
    units = vectors / np.where(lengths > 0, lengths, 1.0)[:, None]
    return rebuild(joints, units, lengths * factors, 1.0) + joints[J["pelvis"]]


def camera_frame_truth(joints: np.ndarray, theta: float, pitch: float = 0.0) -> np.ndarray:
    """The posture in the frame of a camera at theta from its facing, pelvis at the origin, its
    line of sight to the pelvis pitched down by `pitch` (the camera above the pelvis)."""
    centred = joints - joints[J["pelvis"]]
    facing_plus_z = centred @ yaw_matrices(-facing_angle(joints)).T
    level = facing_plus_z @ view_rotation(theta).T
    return level if pitch == 0.0 else level @ pitch_rotation(pitch).T


def focal_length(view: View, height: float) -> float:
    """Pixels: the person's height spans `share` of the image at the camera's distance."""
    return view.share * IMAGE_SIZE * view.distance / height


def perspective(points: np.ndarray, distance: float, focal: float, principal: np.ndarray) -> np.ndarray:
    """Pixels (v down) of points in a camera's frame shifted by `distance` along its axis: the camera
    sits at (0, 0, distance), looking down -z."""
    depth = distance - points[:, 2]
    u = principal[0] + focal * points[:, 0] / depth
    v = principal[1] - focal * points[:, 1] / depth
    return np.stack([u, v], axis=1)


def project(truth: np.ndarray, view: View, height: float) -> np.ndarray:
    """Perspective projection to pixels (v down) by a camera at `distance` looking at the pelvis (truth in
    its frame), with the view's labelling noise."""
    return perspective(truth, view.distance, focal_length(view, height), view.principal) + view.noise


def median_segment_lengths(joints: np.ndarray) -> dict:
    lengths = np.median(np.linalg.norm(segment_vectors(joints), axis=-1), axis=0)
    return {n: float(l) for n, l in zip(SEGMENT_NAMES, lengths)}


def leg_errors(estimate, truth, height):
    """Per leg segment |R e_j - t_j| / height with R the whole body's Kabsch rotation (Table 3)."""
    e, t = segment_vectors(estimate), segment_vectors(truth)
    rot = kabsch(e, t)
    err = np.linalg.norm(e @ rot.T - t, axis=1) / height
    return {n: float(err[SEGMENT_INDEX[n]]) for n in LEG_SEGMENTS}


@dataclass
class Record:
    group: str
    source: str
    frame: int
    k: int
    failed: bool
    pivotal_nrmse: float
    nrmse: float
    pa_mpjpe: float
    signs_correct: int
    signs_counted: int
    ms: float
    level_feet: bool
    angle_deg: float = float("nan")                # segment angle error
    ratio_error: float = float("nan")              # the proportions' error (metrics.length_ratio_error)
    legs: dict = field(default_factory=dict)       # feet off -> per-segment error
    legs_floor: dict = field(default_factory=dict)  # feet on


def _score(estimate, truth, height, rescale):
    return (nrmse(estimate, truth, height, rescale), pa_mpjpe_mm(estimate, truth, height),
            depth_sign_counts(estimate, truth))


def evaluate(library, clips, seed: int = 0, every: int = 10, feet_on_floor: bool = False,
             options: Options = Options(), progress=None, with_camera: bool = False, no_lengths: bool = False,
             pitch_max: float | None = None, scale_segments: float | None = None, observe=None) -> list[Record]:
    """Run the protocol over test clips (objects with source, frames, joints, height).

    with_camera: give each figure its true camera (focal length and principal point), as a
    user with the photo's EXIF data would; the contract's protocol itself does not.
    no_lengths: the figures carry no segment_lengths (the photo protocol, CONTRACT §7.1).
    pitch_max: tilt the camera (the tilted case, CONTRACT §7.1; see the module's docstring).
    scale_segments: scale each segment by a factor in [1 - x, 1 + x] (see the module's docstring).
    observe(record, estimate, truth): called for every figure, for finer measures than a Record's
    (benchmarks/segments.py's per segment and per joint).
    """
    rng = np.random.default_rng(seed)
    records = []
    for n, clip in enumerate(clips, start=1):
        lengths = median_segment_lengths(clip.joints)
        group = Path(clip.source).stem.split("_")[0]
        for i in range(0, len(clip.joints), every):
            joints = clip.joints[i]
            view = draw_view(rng, clip.height)
            if pitch_max is not None:
                view.pitch = draw_pitch(rng, pitch_max)
            given = lengths
            if scale_segments is not None:
                factors = draw_segment_scales(rng, scale_segments)
                joints = scale_segments_of(joints, factors)
                given = {n: l * f for (n, l), f in zip(lengths.items(), factors)}
            truth = camera_frame_truth(joints, view.theta, view.pitch)
            fig = Figure(name=f"{clip.source}#{int(clip.frames[i])}", points=project(truth, view, clip.height),
                         root_direction=view.k, width=IMAGE_SIZE, height=IMAGE_SIZE,
                         segment_lengths={} if no_lengths else given)
            if with_camera:
                fig.camera = {"focal_px": focal_length(view, clip.height),
                              "principal_point": view.principal.tolist()}
            ankles = truth[[J["left_ankle"], J["right_ankle"]], 1]
            level = abs(ankles[0] - ankles[1]) * PERSON_HEIGHT / clip.height < LEVEL_FEET_M
            t0 = time.perf_counter()
            try:
                result = reconstruct(fig, library, feet_on_floor=feet_on_floor, options=options)
                estimate, pivotal, failed = result.joints3d, result.pivotal_joints3d, False
                if not np.all(np.isfinite(estimate)):
                    raise ValueError("non-finite joints")
            except (BadInput, ValueError, FloatingPointError, np.linalg.LinAlgError):
                estimate = pivotal = no_answer(truth)
                failed = True
            ms = (time.perf_counter() - t0) * 1e3
            piv_err = nrmse(pivotal, truth, clip.height, no_lengths)
            err, pa, (correct, counted) = _score(estimate, truth, clip.height, no_lengths)
            rec = Record(group, clip.source, int(clip.frames[i]), view.k, failed, piv_err, err, pa,
                         correct, counted, ms, bool(level), segment_angle_error_deg(estimate, truth),
                         length_ratio_error(estimate, truth))
            if level and not failed:
                other = reconstruct(fig, library, feet_on_floor=not feet_on_floor, options=options).joints3d
                off, on = (estimate, other) if not feet_on_floor else (other, estimate)
                rec.legs, rec.legs_floor = leg_errors(off, truth, clip.height), leg_errors(on, truth, clip.height)
            records.append(rec)
            if observe:
                observe(rec, estimate, truth)
        if progress:
            progress(n, len(clips), clip.source)
    return records


def summarise(records: list[Record]) -> dict:
    """Per group and overall: the rows of the paper's Table 2, and Table 3 on level-feet figures."""
    def stats(recs):
        counted = sum(r.signs_counted for r in recs)
        level = [r for r in recs if r.legs]
        out = {
            "figures": len(recs),
            "pivotal_nrmse": float(np.mean([r.pivotal_nrmse for r in recs])),
            "nrmse": float(np.mean([r.nrmse for r in recs])),
            "pa_mpjpe_mm": float(np.mean([r.pa_mpjpe for r in recs])),
            "segment_angle_deg": float(np.mean([r.angle_deg for r in recs])),
            "length_ratio_error": float(np.mean([r.ratio_error for r in recs])),
            "depth_sign_accuracy": sum(r.signs_correct for r in recs) / counted if counted else float("nan"),
            "failures": sum(r.failed for r in recs),
            "ms_per_figure": float(np.mean([r.ms for r in recs])),
            "level_feet_figures": len(level),
        }
        if level:
            out["legs_physical"] = {n: float(np.mean([r.legs[n] for r in level])) for n in LEG_SEGMENTS}
            out["legs_environmental"] = {n: float(np.mean([r.legs_floor[n] for r in level])) for n in LEG_SEGMENTS}
        return out

    groups = sorted({r.group for r in records})
    summary = {g: stats([r for r in records if r.group == g]) for g in groups}
    summary["overall"] = stats(records)
    return summary


def format_table(summary: dict) -> str:
    """A plain-text table like the paper's Table 2 (columns: groups, then overall)."""
    cols = list(summary)
    rows = [("figures", "figures", "{:d}"),
            ("pivotal nRMSE", "pivotal_nrmse", "{:.2%}"),
            ("reconstructed nRMSE", "nrmse", "{:.2%}"),
            ("PA-MPJPE (mm)", "pa_mpjpe_mm", "{:.1f}"),
            ("segment angle error (deg)", "segment_angle_deg", "{:.1f}"),
            ("length ratio error", "length_ratio_error", "{:.1%}"),
            ("depth-sign accuracy", "depth_sign_accuracy", "{:.1%}"),
            ("failures", "failures", "{:d}"),
            ("ms per figure", "ms_per_figure", "{:.2f}")]
    lines = [[""] + cols]
    for label, key, fmt in rows:
        lines.append([label] + [fmt.format(summary[c][key]) for c in cols])
    overall = summary["overall"]
    if overall.get("level_feet_figures"):
        lines.append(["level-feet figures"] + [str(summary[c]["level_feet_figures"]) for c in cols])
        for phase, key in (("physical", "legs_physical"), ("+ feet on floor", "legs_environmental")):
            for seg in LEG_SEGMENTS:
                label = f"{seg} {phase}"
                lines.append([label] + [f"{summary[c][key][seg]:.2%}" if key in summary[c] else "-" for c in cols])
    return markdown_table(lines)


def markdown_table(lines: list) -> str:
    """Rows of cells (the first the header) as an aligned Markdown table."""
    widths = [max(len(row[i]) for row in lines) for i in range(len(lines[0]))]
    out = []
    for n, row in enumerate(lines):
        out.append("| " + " | ".join(cell.ljust(w) for cell, w in zip(row, widths)) + " |")
        if n == 0:
            out.append("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    return "\n".join(out)


def _defined(value):
    """A score with nothing to score (no segment counted for the depth signs) is null, not NaN."""
    if isinstance(value, dict):
        return {k: _defined(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_defined(v) for v in value]
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def write_report(path, summary: dict, records: list[Record], meta: dict, inputs=()) -> None:
    data = {"meta": meta, "summary": summary,
            "figures": [{k: v for k, v in r.__dict__.items()} for r in records]}
    write_atomic(path, json.dumps(_defined(data), indent=1, allow_nan=False) + "\n", inputs)
