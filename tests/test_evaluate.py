"""The evaluation protocol's photo and tilted cases (CONTRACT §7.1): no lengths, a pitched camera; and
issue 9's scaled segments."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from core.body import segment_vectors
from core.evaluate import (camera_frame_truth, draw_pitch, draw_segment_scales, evaluate, scale_segments_of,
                           summarise)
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
    scaled = evaluate(LIBRARY, [CLIP], seed=3, every=5, scale_segments=0.15)
    assert scaled[0].k == plain[0].k                                   # the factors come last too


def test_scaled_segments_keep_directions_and_girdle():
    joints = random_postures(1, seed=8)[0] + np.array([0.3, 1.0, -2.0])
    factors = draw_segment_scales(np.random.default_rng(4), 0.15)
    assert factors.shape == (9,) and np.all(np.abs(factors - 1.0) <= 0.15) and np.ptp(factors) > 0
    scaled = scale_segments_of(joints, factors)
    before, after = segment_vectors(joints), segment_vectors(scaled)
    assert np.allclose(after, before * factors[:, None])              # each its own length, same direction
    assert np.allclose(scaled[0], joints[0])                           # the pelvis stays
    for anchor, joint in ((1, 2), (1, 5), (0, 8), (0, 11)):            # the girdle offsets are kept
        assert np.allclose(scaled[joint] - scaled[anchor], joints[joint] - joints[anchor])


def test_scaled_segments_give_the_scaled_lengths(monkeypatch):
    import core.evaluate as ev
    seen = []
    real = ev.reconstruct
    monkeypatch.setattr(ev, "reconstruct", lambda fig, *a, **k: seen.append(fig) or real(fig, *a, **k))
    evaluate(LIBRARY, [CLIP], seed=2, every=20, scale_segments=0.15)
    scaled = seen[0]
    seen.clear()
    evaluate(LIBRARY, [CLIP], seed=2, every=20)
    lengths = ev.median_segment_lengths(CLIP.joints)
    ratios = [scaled.segment_lengths[n] / lengths[n] for n in lengths]
    assert all(0.85 <= r <= 1.15 for r in ratios) and max(ratios) - min(ratios) > 0.01
    assert seen[0].segment_lengths == lengths                          # without the option, as before


@pytest.mark.parametrize("case", [{}, {"no_lengths": True}, {"pitch_max": 15.0}, {"scale_segments": 0.15}])
def test_every_case_is_scored_with_the_segment_angle(case):
    overall = summarise(evaluate(LIBRARY, [CLIP], seed=1, every=5, **case))["overall"]
    assert overall["figures"] == 8 and overall["failures"] == 0
    assert 0 < overall["segment_angle_deg"] < 45 and 0 < overall["nrmse"] < 0.2
    assert 0 <= overall["length_ratio_error"] < 0.2
