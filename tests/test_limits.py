"""The joint limits (core.limits): a stage's segments tested at once answer as each tested alone."""

import math

import numpy as np
from hypothesis import given, strategies as st

from core.body import SEGMENT_CHILD, SEGMENT_NAMES, SEGMENT_PARENT, view_rotation
from core.limits import segment_within_limits, stage_within_limits
from tests.postures import random_postures

LIMBS = SEGMENT_NAMES[1:]


def _children(joints, segments, rng, grid=41):
    """Child positions per segment spread all round its parent joint, as a depth grid puts them,
    with the degenerate ones: on the parent joint, and straight down from it."""
    out = []
    for name in segments:
        parent = joints[SEGMENT_PARENT[SEGMENT_NAMES.index(name)]]
        child = parent + rng.normal(0, 0.3, (grid, 3))
        child[0] = parent
        child[1] = parent - [0.0, 0.4, 0.0]
        out.append(child)
    return np.stack(out)


@given(seed=st.integers(0, 10_000), theta=st.floats(-math.pi, math.pi),
       segments=st.lists(st.sampled_from(LIMBS + ("torso",)), min_size=1, max_size=8, unique=True))
def test_a_stage_at_once_answers_as_each_segment_alone(seed, theta, segments):
    joints = random_postures(1, seed=seed)[0] @ view_rotation(theta).T
    children = _children(joints, segments, np.random.default_rng(seed))
    got = stage_within_limits(joints, segments, children)
    assert got.shape == children.shape[:2]
    for name, child, ok in zip(segments, children, got):
        assert np.array_equal(ok, segment_within_limits(joints, name, child)), name
        moved = np.repeat(joints[None], len(child), axis=0)       # the posture with each child in place
        moved[:, SEGMENT_CHILD[SEGMENT_NAMES.index(name)]] = child
        assert np.array_equal(ok, segment_within_limits(moved, name)), name


def test_the_limits_cull_some_positions_and_keep_others():
    joints = random_postures(1, seed=3)[0]
    ok = stage_within_limits(joints, LIMBS, _children(joints, LIMBS, np.random.default_rng(0), grid=400))
    assert ok.any(1).all() and not ok.all(1).any()


def test_body_frames_kept_for_a_later_stage_give_the_same_answers():
    """The physical constraint keeps the frames of the upper limbs' stage for the lower limbs'."""
    joints = random_postures(1, seed=4)[0]
    rng = np.random.default_rng(1)
    upper, lower = LIMBS[:4], LIMBS[4:]
    frames = {}
    stage_within_limits(joints, upper, _children(joints, upper, rng), frames)
    assert set(frames) == {"shoulder", "hip"}
    children = _children(joints, lower, rng)
    assert np.array_equal(stage_within_limits(joints, lower, children, frames),
                          stage_within_limits(joints, lower, children))
