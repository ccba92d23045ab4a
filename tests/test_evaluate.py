"""The evaluation protocol's photo and tilted cases (CONTRACT §7.1): no lengths, a pitched camera."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from core.evaluate import camera_frame_truth, draw_pitch, evaluate, summarise
from core.library import PostureLibrary
from tests.postures import random_postures

LIBRARY = PostureLibrary.from_joints(random_postures(300, seed=5))
CLIP = SimpleNamespace(source="walker_01.bvh", frames=np.arange(40), joints=random_postures(40, seed=6), height=1.7)


def test_a_pitched_camera_looks_down_at_the_pelvis():
    joints = random_postures(1, seed=7)[0]
    level = camera_frame_truth(joints, 0.3)
    pitch = math.radians(12.0)
    tilted = camera_frame_truth(joints, 0.3, pitch)
    camera = np.array([0.0, math.sin(pitch), math.cos(pitch)]) * 5.0      # above the pelvis, in the level frame
    rot = np.linalg.lstsq(level, tilted, rcond=None)[0].T
    assert np.allclose(rot @ camera, [0.0, 0.0, 5.0])                  # on the pitched camera's axis
    assert np.allclose(rot @ rot.T, np.eye(3)) and math.isclose(np.linalg.det(rot), 1.0)
    assert np.allclose(tilted[:, 0], level[:, 0])                     # the pitch turns about image-right
    assert np.allclose(camera_frame_truth(joints, 0.3, 0.0), level)


def test_the_pitch_is_drawn_in_its_range():
    rng = np.random.default_rng(0)
    drawn = np.degrees([draw_pitch(rng, 15.0) for _ in range(2000)])
    assert drawn.min() >= -5.0 and drawn.max() <= 15.0
    assert drawn.min() < -4.5 and drawn.max() > 14.5
    small = np.degrees([draw_pitch(rng, 2.0) for _ in range(200)])
    assert small.min() >= -2.0 and small.max() <= 2.0


def test_the_new_cases_draw_after_the_old_ones():
    plain = evaluate(LIBRARY, [CLIP], seed=3, every=5)
    photo = evaluate(LIBRARY, [CLIP], seed=3, every=5, no_lengths=True)
    tilted = evaluate(LIBRARY, [CLIP], seed=3, every=5, pitch_max=15.0)
    assert [r.k for r in photo] == [r.k for r in plain]                # the same figures, without lengths
    assert tilted[0].k == plain[0].k                                   # the pitch comes after a figure's draws
    assert [r.k for r in evaluate(LIBRARY, [CLIP], seed=3, every=5)] == [r.k for r in plain]


@pytest.mark.parametrize("case", [{}, {"no_lengths": True}, {"pitch_max": 15.0}])
def test_every_case_is_scored_with_the_segment_angle(case):
    overall = summarise(evaluate(LIBRARY, [CLIP], seed=1, every=5, **case))["overall"]
    assert overall["figures"] == 8 and overall["failures"] == 0
    assert 0 < overall["segment_angle_deg"] < 45 and 0 < overall["nrmse"] < 0.2
    assert 0 <= overall["length_ratio_error"] < 0.2
