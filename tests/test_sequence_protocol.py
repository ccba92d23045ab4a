"""The sequence protocol of CONTRACT §7.2: its figures, its measures in time, `evaluate --sequence`."""

import json
import math
import subprocess
import sys
import zlib
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from core.body import JOINT_INDEX as J, segment_vectors, view_angle, yaw_matrices
from core.errors import BadInput
from core.evaluate import NOISE_PX, camera_frame_truth, draw_view, focal_length
from core.library import PostureLibrary
from core.metrics import (acceleration_errors_mm, no_answer, pa_mpjpe_mm, spurious_flips_per_second,
                          true_flips_per_second)
from core.reconstruct import reconstruct
from core.sequence import SequenceOptions
from core.sequence_protocol import (MODES, clip_step, estimates, evaluate_sequences, make_shot, motion_start,
                                    nearest_root_direction, score_shot, summarise)
from tests.bvh_text import CMU_HUMANOID, channel_count, make_bvh_text
from tests.postures import random_postures

ROOT = Path(__file__).resolve().parents[1]


def walker(frames=60, fps=60.0, seed=0, source="walker_01.bvh", turn=1.5, speed=1.4):
    """A clip in the world: random postures carried along a curve at `speed` m/s, turning by `turn`
    radians over the clip, the pelvis bobbing around 1 m."""
    t = np.arange(frames) / fps
    heading = turn * t / t[-1]
    local = random_postures(frames, seed=seed)
    world = np.einsum("tab,tjb->tja", yaw_matrices(heading), local)
    path = np.cumsum(speed / fps * np.stack([np.sin(heading), np.zeros(frames), np.cos(heading)], 1), 0)
    world += path[:, None] + np.array([0.0, 1.0, 0.0]) + 0.03 * np.sin(2 * np.pi * 2 * t)[:, None, None] * [0, 1, 0]
    return SimpleNamespace(source=source, frames=np.arange(frames), joints=world, height=1.7, frame_time=1 / fps)


def seen_by(camera, target, posture, focal, principal):
    """Pixels of a level pinhole camera at `camera` turned about the vertical to look at `target`."""
    forward = target - camera
    forward[1] = 0.0
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 1.0, 0.0])
    rel = posture - camera
    depth = rel @ forward
    return np.stack([principal[0] + focal * (rel @ right) / depth, principal[1] - focal * rel[:, 1] / depth], 1)


# ---------------------------------------------------------------- the figures

def test_the_figures_are_what_one_fixed_panning_camera_sees():
    clip = walker()
    shot = make_shot(clip, seed=4)
    view = draw_view(np.random.default_rng([4, zlib.crc32(clip.source.encode())]), clip.height)
    focal = focal_length(view, clip.height)
    joints = clip.joints[::2]                                     # 60 fps -> 30 fps
    assert len(shot.figures) == len(joints) == 30 and list(shot.frames) == list(range(0, 60, 2))
    # frame 0: where step 2 of CONTRACT §7 puts the camera, level, at the pelvis's height and distance
    pelvis0 = joints[0, J["pelvis"]]
    assert math.isclose(shot.camera[1], pelvis0[1])
    assert math.isclose(np.linalg.norm(shot.camera - pelvis0), view.distance)
    assert np.allclose(shot.truth[0], camera_frame_truth(joints[0], view.theta))
    assert shot.figures[0].root_direction == view.k
    residuals = []
    for t, fig in enumerate(shot.figures):
        expected = seen_by(shot.camera, joints[t, J["pelvis"]].copy(), joints[t], focal, view.principal)
        residuals.append(fig.points - expected)
        assert fig.frame == t and fig.segment_lengths == {} and fig.camera is None
    residuals = np.array(residuals)
    assert 0.7 * NOISE_PX < residuals.std() < 1.3 * NOISE_PX and np.abs(residuals).max() < 6 * NOISE_PX
    assert np.allclose(residuals[0], view.noise)
    assert not np.allclose(residuals[1], residuals[0])           # fresh noise on every frame
    # panning to the pelvis: it stays on the principal point's column (up to the noise), not its row
    pelvis_px = np.array([f.points[J["pelvis"]] for f in shot.figures])
    assert np.abs(pelvis_px[:, 0] - view.principal[0]).max() < 6 * NOISE_PX
    assert np.ptp(pelvis_px[:, 1]) > 10 * NOISE_PX


def test_the_truth_is_each_frames_level_camera_frame_and_the_root_direction_the_nearest_view():
    clip = walker(turn=4.0)
    shot = make_shot(clip, seed=1)
    joints = clip.joints[::2]
    centred = joints - joints[:, J["pelvis"]][:, None]
    assert np.allclose(shot.truth[..., 1], centred[..., 1])                          # level: up stays up
    assert np.allclose(np.linalg.norm(shot.truth, axis=-1), np.linalg.norm(centred, axis=-1))
    for t in range(len(joints)):
        assert np.allclose(shot.truth[t], camera_frame_truth(joints[t], shot.views[t]))
        k = shot.figures[t].root_direction
        off = (shot.views[t] - view_angle(k) + math.pi) % (2 * math.pi) - math.pi
        assert abs(off) <= math.radians(22.5) + 1e-9
    assert len({f.root_direction for f in shot.figures}) > 1                         # a turn of 4 rad shows


def test_nearest_root_direction():
    assert [nearest_root_direction(math.radians(d)) for d in (0, 22, 23, 44, 180, -10, -30, 350, 337)] == \
           [1, 1, 2, 2, 5, 1, 8, 1, 8]


def test_a_cap_keeps_the_first_frames_and_a_cut_is_left_out():
    clip = walker()
    whole, capped = make_shot(clip, seed=2), make_shot(clip, seed=2, max_frames=5)
    assert len(capped.figures) == 5
    assert all(np.array_equal(a.points, b.points) for a, b in zip(capped.figures, whole.figures))
    assert motion_start(clip) == 0
    clip.joints[0] += [3.0, 0.0, 0.0]                  # a rest pose 3 m away before the motion
    assert motion_start(clip) == 1
    assert list(make_shot(clip, seed=2).frames) == list(range(1, 60, 2))


def test_the_clip_is_taken_at_30_fps():
    assert clip_step(walker(fps=30.0)) == 1 and clip_step(walker(fps=120.0)) == 4
    assert clip_step(SimpleNamespace(frame_time=0.033333, source="a.bvh")) == 1     # as BVH files round it
    with pytest.raises(BadInput, match="30 fps"):
        clip_step(walker(fps=25.0))


# ---------------------------------------------------------------- the measures in time

def still(frames=12, seed=3):
    """A posture held still (no acceleration), pelvis at the origin."""
    return np.repeat(random_postures(1, seed=seed), frames, axis=0)


def test_acceleration_error_of_a_jittering_joint():
    truth = still()
    est = truth.copy()
    d = 0.01
    est[:, J["left_wrist"], 0] += d * (-1.0) ** np.arange(len(est))     # +-1 cm, alternating
    err, own = acceleration_errors_mm(est, truth, 1.7)
    # the estimate is scaled by one least-squares factor s first: |a| = s * 4 d on one joint of 14
    s = np.sum(est * truth) / np.sum(est * est)
    assert own == 0.0 and math.isclose(err, s * 4 * d / 14 * 1000.0, rel_tol=1e-9)
    assert math.isclose(acceleration_errors_mm(est, truth, 0.85)[0], 2 * err)         # mm for a 1.7 m person


def test_acceleration_error_ignores_scale_and_where_the_pelvis_is():
    truth = still()
    truth[:, J["right_ankle"], 2] += 0.5 * 0.004 * np.arange(len(truth)) ** 2       # 4 mm/frame^2 forward
    err, own = acceleration_errors_mm(truth, truth, 1.7)
    assert err < 1e-9 and math.isclose(own, 4.0 / 14, rel_tol=1e-6)
    moved = 3.0 * truth + np.random.default_rng(0).normal(size=(len(truth), 1, 3))  # another unit, anywhere
    assert acceleration_errors_mm(moved, truth, 1.7)[0] < 1e-9
    assert all(math.isnan(v) for v in acceleration_errors_mm(truth[:2], truth[:2], 1.7))


def segment_depths(depth):
    """Frames whose left lower arm points straight out by `depth` of its length along z (and down)."""
    out = still(len(depth))
    elbow = out[:, J["left_elbow"]]
    out[:, J["left_wrist"]] = elbow + np.stack([np.zeros(len(depth)), -np.sqrt(1 - depth ** 2), depth], 1) * 0.25
    return out


def test_spurious_flips_count_changes_where_the_truth_keeps_its_sign():
    truth = segment_depths(np.full(11, 0.5))                    # 10 pairs: 1/3 s
    seg = 5                                                         # left_lower_arm among the nine
    assert segment_vectors(truth)[0, seg, 2] > 0
    est = truth.copy()
    base = spurious_flips_per_second(est, truth)
    assert base == 0.0 and true_flips_per_second(truth) == 0.0
    est[6:, J["left_wrist"], 2] -= 0.25                             # the estimate flips once at frame 6
    assert math.isclose(spurious_flips_per_second(est, truth), 1 / (10 / 30))
    flat = truth.copy()
    flat[4, J["left_wrist"], 2] = flat[4, J["left_elbow"], 2]       # flat on frame 4: two changes
    assert math.isclose(spurious_flips_per_second(flat, truth), 2 / (10 / 30))
    failed = truth.copy()
    failed[4] = no_answer(truth[4])                                 # every deep segment, twice
    deep = np.abs(segment_vectors(truth)[:, :, 2]) > 0.1 * np.linalg.norm(segment_vectors(truth), axis=-1)
    assert math.isclose(spurious_flips_per_second(failed, truth), 2 * (deep[3] & deep[4] & deep[5]).sum() / (10 / 30))
    assert math.isnan(spurious_flips_per_second(truth[:1], truth[:1]))


def test_a_true_flip_or_a_shallow_segment_is_not_spurious():
    depth = np.array([0.5, 0.5, 0.5, -0.5, -0.5, 0.05, -0.05, 0.05])
    truth = segment_depths(depth)
    wrong = truth.copy()
    wrong[:, J["left_wrist"], 2] = 2 * truth[:, J["left_elbow"], 2] - truth[:, J["left_wrist"], 2]   # mirrored in z
    # the mirrored estimate flips exactly where the truth does, and on the shallow frames: none counted
    assert spurious_flips_per_second(wrong, truth) == 0.0 == spurious_flips_per_second(truth, truth)
    assert math.isclose(true_flips_per_second(truth), 1 / (7 / 30))        # 2->3 only; 5-6-7 are shallow
    keep = truth.copy()
    keep[:, J["left_wrist"], 2] = truth[:, J["left_elbow"], 2] + 0.1        # never flips: misses the true one
    assert spurious_flips_per_second(keep, truth) == 0.0


# ---------------------------------------------------------------- a shot solved and scored

LIBRARY = PostureLibrary.from_joints(random_postures(300, seed=5))


def test_per_frame_mode_is_scored_as_reconstruct_on_each_figure():
    shot = make_shot(walker(frames=24), seed=0)
    score = score_shot(shot, LIBRARY, SequenceOptions(per_frame=True))
    assert score.mode == "per-frame" and score.frames == 12 and score.failed == 0 and not score.error
    for t in (0, 7):
        alone = reconstruct(shot.figures[t], LIBRARY).joints3d
        assert math.isclose(score.frame_scores[t].pa_mpjpe, pa_mpjpe_mm(alone, shot.truth[t], shot.height))
    assert 0 < score.pa_mpjpe < 150 and 0 < score.depth_sign_accuracy <= 1
    assert score.accel_error > 0 and score.truth_accel > 0 and score.flips_per_s >= 0


def test_a_frame_without_an_answer_scores_as_no_answer():
    shot = make_shot(walker(frames=8), seed=0)
    outcomes = [reconstruct(f, LIBRARY) for f in shot.figures]
    outcomes[2] = "skipped: the frame has no markers"
    est, failed = estimates(outcomes, shot.truth)
    assert list(failed) == [False, False, True, False]
    assert np.array_equal(est[2], no_answer(shot.truth[2])) and np.array_equal(est[1], outcomes[1].joints3d)


def test_both_modes_run_on_the_same_figures_and_pool_over_clips():
    clips = [walker(frames=20, seed=1, source="a_01.bvh"), walker(frames=30, seed=2, source="b_01.bvh")]
    scores = evaluate_sequences(LIBRARY, clips, seed=0, modes=tuple(MODES))
    assert [(s.source, s.mode) for s in scores] == [("a_01.bvh", "sequence"), ("a_01.bvh", "per-frame"),
                                                    ("b_01.bvh", "sequence"), ("b_01.bvh", "per-frame")]
    summary = summarise(scores)
    overall = summary["per-frame"]["overall"]
    a, b = summary["per-frame"]["a_01.bvh"], summary["per-frame"]["b_01.bvh"]
    assert overall["frames"] == a["frames"] + b["frames"] == 25
    assert math.isclose(overall["pa_mpjpe_mm"], (10 * a["pa_mpjpe_mm"] + 15 * b["pa_mpjpe_mm"]) / 25)
    assert math.isclose(overall["flips_per_s"], (9 * a["flips_per_s"] + 14 * b["flips_per_s"]) / 23)
    assert math.isclose(overall["accel_error_mm"], (8 * a["accel_error_mm"] + 13 * b["accel_error_mm"]) / 21)
    labelled = evaluate_sequences(LIBRARY, clips[:1], seed=0, modes={"mine": SequenceOptions(per_frame=True)})
    assert labelled[0].mode == "mine" and labelled[0].pa_mpjpe == scores[1].pa_mpjpe


# ---------------------------------------------------------------- evaluate --sequence

def walking_bvh(path, frames, seed):
    """A humanoid clip at 60 fps: small random joint rotations, the root walking forward along +Z."""
    rng = np.random.default_rng(seed)
    motion = rng.uniform(-15, 15, (frames, channel_count(CMU_HUMANOID)))
    motion[:, :3] = np.stack([np.zeros(frames), np.full(frames, 95.0), 2.3 * np.arange(frames)], 1)
    path.write_text(make_bvh_text(CMU_HUMANOID, motion, frame_time=1 / 60))
    return path


def run(*args):
    proc = subprocess.run([sys.executable, "-m", "core", *map(str, args)], cwd=ROOT, capture_output=True, text=True)
    return proc.returncode, proc.stdout, proc.stderr


def test_evaluate_sequence_end_to_end(tmp_path):
    lib_clip = walking_bvh(tmp_path / "a_01.bvh", 80, seed=1)
    test_clip = walking_bvh(tmp_path / "b_01.bvh", 40, seed=2)
    report = tmp_path / "report.json"
    code, out, err = run("evaluate", "--library", lib_clip, "--test", test_clip, "--sequence", "--per-frame",
                         "--seed", "3", "--json", report)
    assert code == 0, err
    assert "accel err" in out and "flips/s" in out and "per-frame" in out
    data = json.loads(report.read_text())
    assert data["meta"]["sequence"] is True and data["meta"]["modes"] == ["sequence", "per-frame"]
    for mode in ("sequence", "per-frame"):
        overall = data["summary"][mode]["overall"]
        assert overall["frames"] == 20 and overall["failed_share"] == 0.0       # 60 fps -> 30 fps
        assert 0 < overall["pa_mpjpe_mm"] < 200 and overall["accel_error_mm"] > 0
    assert len(data["figures"]) == 40 and {f["frame"] for f in data["figures"]} == set(range(20))
    code, out, err = run("evaluate", "--library", lib_clip, "--test", test_clip, "--sequence", "--frames", "5")
    assert code == 0, err
    assert "test: 5 frames" in out
    for bad in (["--sequence", "--pitch-max", "10"], ["--frames", "5"], ["--per-frame"]):
        code, _, err = run("evaluate", "--library", lib_clip, "--test", test_clip, *bad)
        assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
