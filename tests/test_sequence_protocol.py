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
