"""The sequence protocol of CONTRACT §7.2: a clip at 30 fps seen by one camera operator's camera.

One camera per clip, fixed in the world: it stands where CONTRACT §7's step 2 puts it for frame 0
(core.evaluate.draw_view: k, the extra turn, the distance, the image share and the principal point,
drawn once per clip), level at frame 0's pelvis height, and on every frame turns about the vertical
to look at that frame's pelvis (so the pelvis stays on the principal point's column, up to the noise;
its height in the image moves with the pelvis's). The focal length stays frame 0's. Each figure's
root_direction is the nearest of the eight to that frame's true view; fresh 2 px labelling noise on
every frame; no segment_lengths; `frame` = the 0-based frame of the shot.

The random draws, per clip from a generator seeded with (seed, crc32 of the clip's file name), so a
clip's figures do not depend on the other clips of the run nor on a cap on its frames: frame 0's
view with its noise (draw_view), then the noise of frames 1, 2, ... in order.

The clip's frames are every (fps / 30)-th frame of the capture (every 2nd at 60 fps, 4th at 120),
from the first frame after the capture's last jump: a pelvis moving more than JUMP_M (for a person
of PERSON_HEIGHT) from one captured frame to the next is no motion but a cut (the CC rig's clips
007_03 to 007_12 open on a rest pose 2 m away from the walk). The shot ends before the first frame
with a joint less than NEAR_M (for a person of PERSON_HEIGHT) in front of the camera: the person walks
into it, and nothing of them is in the picture (a joint behind the camera has no image at all).
The shot goes to core.sequence.solve_shot in one call; a failed frame scores as "no answer" (every
joint at the pelvis, CONTRACT §7).
"""

from __future__ import annotations

import math
import time
import zlib
from dataclasses import dataclass, field

import numpy as np

from .body import JOINT_INDEX as J, N_VIEWS, PERSON_HEIGHT, camera_direction, facing_angle, view_rotation
from .errors import BadInput
from .evaluate import IMAGE_SIZE, NOISE_PX, draw_view, focal_length, markdown_table, perspective
from .figure import Figure
from .metrics import (acceleration_errors_mm, depth_sign_counts, no_answer, pa_mpjpe_mm,
                      spurious_flips_per_second, true_flips_per_second)
from .reconstruct import Options, Result
from .sequence import SequenceOptions, solve_shot

FPS = 30.0
JUMP_M = 0.5                # per captured frame, for a person of PERSON_HEIGHT: 15 m/s even at 30 fps
NEAR_M = 0.5                # the nearest a joint comes to the camera, for a person of PERSON_HEIGHT
MODES = {"sequence": SequenceOptions(), "per-frame": SequenceOptions(per_frame=True)}


@dataclass
class Shot:
    """A clip's figures and the truth they are scored against."""
    source: str
    frames: np.ndarray          # (T,) the capture's frame numbers
    figures: list               # T core.figure.Figure, frame order
    truth: np.ndarray           # (T, 14, 3) each frame's camera frame, pelvis at the origin (clip units)
    height: float               # the person's height (CONTRACT §7), clip units
    camera: np.ndarray          # (3,) the camera's place in the clip's world
    views: np.ndarray           # (T,) each frame's true view theta (radians, CONTRACT §2)


def clip_step(clip) -> int:
    """Every how many captured frames one at 30 fps: fps / 30, which must be a whole number."""
    ratio = 1.0 / (FPS * clip.frame_time) if clip.frame_time > 0 else 0.0
    step = round(ratio)
    if step < 1 or abs(ratio - step) > 0.01 * step:
        fps = f"{1.0 / clip.frame_time:.4g} fps" if clip.frame_time > 0 else "no frame time"
        raise BadInput(getattr(clip, "path", "") or clip.source,
                       f"is at {fps}: the sequence protocol needs a multiple of 30 fps")
    return step


def motion_start(clip) -> int:
    """The first captured frame after the clip's last cut (JUMP_M), 0 when it has none."""
    pelvis = np.asarray(clip.joints, dtype=np.float64)[:, J["pelvis"]]
    moved = np.linalg.norm(np.diff(pelvis, axis=0), axis=1) * PERSON_HEIGHT / clip.height
    cuts = np.flatnonzero(moved > JUMP_M)
    return int(cuts[-1]) + 1 if len(cuts) else 0


def nearest_root_direction(theta: float) -> int:
    """The k of the eight whose view angle is nearest to theta."""
    return int(round(theta / (2.0 * math.pi / N_VIEWS))) % N_VIEWS + 1


def make_shot(clip, seed: int = 0, max_frames: int | None = None, with_camera: bool = False) -> Shot:
    """The protocol's figures of one clip (see the module's docstring); clip: an object with source,
    frames, joints (F, 14, 3), height and frame_time, as core.bvh.Clip. max_frames: only the first ones.
    with_camera: give each figure the true focal length and principal point (beyond the protocol)."""
    step, start = clip_step(clip), motion_start(clip)
    joints = np.asarray(clip.joints, dtype=np.float64)[start::step][:max_frames]
    frames = np.asarray(clip.frames)[start::step][:max_frames]
    height = clip.height
    rng = np.random.default_rng([seed, zlib.crc32(clip.source.encode())])
    view = draw_view(rng, height)
    focal = focal_length(view, height)
    pelvis = joints[:, J["pelvis"]]
    camera = pelvis[0] + view.distance * camera_direction(facing_angle(joints[0]) + view.theta)
    figures, truth, views = [], [], []
    for t, posture in enumerate(joints):
        to_camera = camera - pelvis[t]
        distance = math.hypot(to_camera[0], to_camera[2])
        pan = math.atan2(to_camera[0], to_camera[2])          # the camera's turn about the vertical
        posed = (posture - pelvis[t]) @ view_rotation(pan).T
        if np.min(distance - posed[:, 2]) < NEAR_M * height / PERSON_HEIGHT:
            break                                           # never on frame 0, 3.5 m away or more
        truth.append(posed)
        views.append(pan - facing_angle(posture))
        noise = view.noise if t == 0 else rng.normal(0.0, NOISE_PX, size=view.noise.shape)
        # in the camera's own frame the pelvis is at (0, its height above the camera, -distance)
        seen = posed + np.array([0.0, -to_camera[1], 0.0])
        points = perspective(seen, distance, focal, view.principal) + noise
        fig = Figure(name=f"{clip.source}#{int(frames[t])}", points=points,
                     root_direction=nearest_root_direction(views[-1]), width=IMAGE_SIZE, height=IMAGE_SIZE,
                     frame=t)
        if with_camera:
            fig.camera = {"focal_px": focal, "principal_point": view.principal.tolist()}
        figures.append(fig)
    return Shot(clip.source, frames[:len(figures)], figures, np.array(truth), height, camera, np.array(views))


@dataclass
class FrameScore:
    source: str
    mode: str
    frame: int                  # of the shot
    k: int
    failed: bool
    pa_mpjpe: float
    signs_correct: int
    signs_counted: int


@dataclass
class ShotScore:
    """One shot solved in one mode, scored (CONTRACT §7.2)."""
    source: str
    mode: str
    frames: int
    failed: int
    pa_mpjpe: float             # mean over frames, mm
    signs_correct: int
    signs_counted: int
    accel_error: float          # mm / frame^2
    truth_accel: float
    flips_per_s: float
    truth_flips_per_s: float
    ms: float                   # the whole shot
    error: str = ""             # the solver's own failure, if it raised
    frame_scores: list = field(default_factory=list)   # FrameScore per frame

    @property
    def depth_sign_accuracy(self) -> float:
        return self.signs_correct / self.signs_counted if self.signs_counted else float("nan")


def estimates(outcomes, truth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T, 14, 3) estimated joints and (T,) failed: a frame without a finite Result is "no answer"."""
    out, failed = np.empty(truth.shape), np.zeros(len(truth), dtype=bool)
    for t, outcome in enumerate(outcomes):
        ok = isinstance(outcome, Result) and np.all(np.isfinite(outcome.joints3d))
        out[t] = outcome.joints3d if ok else no_answer(truth[t])
        failed[t] = not ok
    return out, failed


def score_shot(shot: Shot, library, sequence: SequenceOptions = SequenceOptions(), *,
               options: Options = Options(), feet_on_floor: bool | None = None, mode: str | None = None) -> ShotScore:
    """Solve the shot with core.sequence.solve_shot in one call and score it. sequence:
    SequenceOptions(per_frame=True) for per-frame `reconstruct`; mode: the label of the scores
    (default "per-frame" or "sequence")."""
    mode = mode or ("per-frame" if sequence.per_frame else "sequence")
    error = ""
    t0 = time.perf_counter()
    try:
        steps = solve_shot(shot.figures, library, feet_on_floor=feet_on_floor, options=options, sequence=sequence)
        while True:
            next(steps)
    except StopIteration as stop:
        outcomes = stop.value
    except (BadInput, ValueError, FloatingPointError, np.linalg.LinAlgError) as exc:
        outcomes, error = [str(exc)] * len(shot.figures), f"{exc.__class__.__name__}: {exc}"
    ms = (time.perf_counter() - t0) * 1e3
    if len(outcomes) != len(shot.figures):
        raise RuntimeError(f"solve_shot gave {len(outcomes)} outcomes for {len(shot.figures)} figures")
    est, failed = estimates(outcomes, shot.truth)
    frames = []
    for t, (e, truth) in enumerate(zip(est, shot.truth)):
        correct, counted = depth_sign_counts(e, truth)
        frames.append(FrameScore(shot.source, mode, t, int(shot.figures[t].root_direction), bool(failed[t]),
                                 pa_mpjpe_mm(e, truth, shot.height), correct, counted))
    accel, truth_accel = acceleration_errors_mm(est, shot.truth, shot.height)
    return ShotScore(shot.source, mode, len(est), int(failed.sum()), float(np.mean([f.pa_mpjpe for f in frames])),
                     sum(f.signs_correct for f in frames), sum(f.signs_counted for f in frames),
                     accel, truth_accel, spurious_flips_per_second(est, shot.truth, FPS),
                     true_flips_per_second(shot.truth, FPS), ms, error, frames)


def evaluate_clip(clip, library, seed: int = 0, sequence: SequenceOptions = SequenceOptions(), *,
                  max_frames: int | None = None, **kwargs) -> ShotScore:
    """One clip through the protocol in one mode: make_shot, then score_shot (for tuning on DEV)."""
    return score_shot(make_shot(clip, seed, max_frames), library, sequence, **kwargs)


def evaluate_sequences(library, clips, seed: int = 0, modes=("sequence",), *, max_frames: int | None = None,
                       with_camera: bool = False, progress=None, **kwargs) -> list[ShotScore]:
    """Every clip through the protocol, each mode on the same figures. modes: names of MODES, or a dict
    of labels to SequenceOptions (to compare settings)."""
    modes = modes if isinstance(modes, dict) else {m: MODES[m] for m in modes}
    scores = []
    for n, clip in enumerate(clips, start=1):
        shot = make_shot(clip, seed, max_frames, with_camera)
        scores += [score_shot(shot, library, sequence, mode=m, **kwargs) for m, sequence in modes.items()]
        if progress:
            progress(n, len(clips), clip.source)
    return scores


def summarise(scores: list[ShotScore]) -> dict:
    """Per mode, per clip and overall. Overall pools the frames: PA-MPJPE over all frames, depth signs
    over all counted segments, acceleration errors over all their samples (each clip with its own
    scale), flips over the summed durations, ms per frame over all frames."""
    def stats(group):
        frames = sum(s.frames for s in group)
        counted = sum(s.signs_counted for s in group)
        accel_w = [max(s.frames - 2, 0) for s in group]
        secs = sum(max(s.frames - 1, 0) for s in group) / FPS

        def pooled(key, weights):
            return float(np.average([getattr(s, key) for s in group], weights=weights)) if sum(weights) else float("nan")
        return {
            "frames": frames,
            "pa_mpjpe_mm": pooled("pa_mpjpe", [s.frames for s in group]),
            "depth_sign_accuracy": sum(s.signs_correct for s in group) / counted if counted else float("nan"),
            "accel_error_mm": pooled("accel_error", accel_w),
            "truth_accel_mm": pooled("truth_accel", accel_w),
            "flips_per_s": sum(s.flips_per_s * (s.frames - 1) / FPS for s in group if s.frames > 1) / secs
            if secs else float("nan"),
            "truth_flips_per_s": sum(s.truth_flips_per_s * (s.frames - 1) / FPS for s in group if s.frames > 1) / secs
            if secs else float("nan"),
            "failed_share": sum(s.failed for s in group) / frames if frames else float("nan"),
            "ms_per_frame": sum(s.ms for s in group) / frames if frames else float("nan"),
        }

    out = {}
    for mode in dict.fromkeys(s.mode for s in scores):
        group = [s for s in scores if s.mode == mode]
        out[mode] = {**{s.source: stats([s]) for s in group}, "overall": stats(group)}
    return out


COLUMNS = (("frames", "frames", "{:d}"), ("PA-MPJPE mm", "pa_mpjpe_mm", "{:.1f}"),
           ("depth signs", "depth_sign_accuracy", "{:.1%}"), ("accel err mm/f²", "accel_error_mm", "{:.1f}"),
           ("truth |a| mm/f²", "truth_accel_mm", "{:.1f}"), ("flips/s", "flips_per_s", "{:.2f}"),
           ("truth flips/s", "truth_flips_per_s", "{:.2f}"), ("failed", "failed_share", "{:.1%}"),
           ("ms/frame", "ms_per_frame", "{:.2f}"))


def format_table(summary: dict) -> str:
    """A plain-text table: a row per clip and mode (the modes side by side), then overall per mode."""
    modes = list(summary)
    clips = list(dict.fromkeys(c for m in modes for c in summary[m] if c != "overall")) + ["overall"]
    lines = [["clip", "mode"] + [label for label, _, _ in COLUMNS]]
    for clip in clips:
        for mode in modes:
            if clip in summary[mode]:
                row = summary[mode][clip]
                lines.append([clip, mode] + [fmt.format(row[key]) if row[key] == row[key] else "-"
                                             for _, key, fmt in COLUMNS])
    return markdown_table(lines)
