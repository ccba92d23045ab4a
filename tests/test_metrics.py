"""The measures of CONTRACT §7."""

import math

import numpy as np
from hypothesis import given, strategies as st

from core.body import JOINT_INDEX as J, segment_vectors
from core.metrics import (depth_sign_counts, kabsch, length_ratio_error, nrmse, no_answer, pa_mpjpe_mm,
                          segment_angle_error_deg, similarity_align)
from tests.postures import random_postures


def random_rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


@given(st.integers(0, 10_000))
def test_kabsch_recovers_a_rotation_and_is_proper(seed):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(9, 3))
    r = random_rotation(rng)
    assert np.allclose(kabsch(a, a @ r.T), r, atol=1e-8)
    mirrored = a * [-1, 1, 1]                      # the best rotation onto a reflection is still proper
    assert math.isclose(np.linalg.det(kabsch(a, mirrored)), 1.0)


@given(st.integers(0, 10_000), st.floats(0.2, 5.0))
def test_measures_ignore_what_they_should(seed, scale):
    rng = np.random.default_rng(seed)
    truth = random_postures(1, seed=seed % 50)[0]
    moved = (truth @ random_rotation(rng).T) * scale + rng.normal(size=3)
    assert pa_mpjpe_mm(moved, truth, 1.7) < 1e-6
    assert np.allclose(similarity_align(moved, truth), truth, atol=1e-9)
    assert nrmse(truth @ random_rotation(rng).T, truth, 1.7) < 1e-9


def test_nrmse_and_pa_mpjpe_values():
    truth = random_postures(1, seed=1)[0]
    est = truth.copy()
    est[4] += [0.0, 0.0, 0.17]                       # one wrist 17 cm off in depth
    assert 0 < nrmse(est, truth, 1.7) < 0.17 / 1.7 / math.sqrt(9) + 1e-9
    assert 0 < pa_mpjpe_mm(est, truth, 1.7) < 170 / math.sqrt(14) + 1e-6   # mean <= RMS <= unaligned RMS
    # a person of 0.85 m: the same error counts double in mm at 1.7 m
    assert math.isclose(pa_mpjpe_mm(est * 0.5, truth * 0.5, 0.85), pa_mpjpe_mm(est, truth, 1.7), rel_tol=1e-9)


def test_depth_signs_and_no_answer():
    truth = random_postures(1, seed=2)[0]
    correct, counted = depth_sign_counts(truth, truth)
    assert correct == counted
    flat = truth.copy()
    flat[:, 2] = 0
    assert depth_sign_counts(flat, truth)[0] == 0                  # flat counts as wrong
    mirrored = truth * [1, 1, -1]
    assert depth_sign_counts(mirrored, truth) == (0, counted)
    blank = no_answer(truth)
    assert np.allclose(blank, truth[0]) and depth_sign_counts(blank, truth)[0] == 0
    assert pa_mpjpe_mm(blank, truth, 1.7) > 100


@given(st.integers(0, 10_000), st.floats(0.2, 5.0))
def test_unit_free_measures_ignore_the_scale(seed, scale):
    rng = np.random.default_rng(seed)
    truth = random_postures(1, seed=seed % 50)[0]
    moved = (truth @ random_rotation(rng).T) * scale
    assert nrmse(moved, truth, 1.7, rescale=True) < 1e-9
    assert segment_angle_error_deg(moved, truth) < 1e-5
    assert length_ratio_error(moved, truth) < 1e-9
    if abs(scale - 1) > 0.05:
        assert nrmse(moved, truth, 1.7) > 1e-3          # without rescaling a scale is an error


def test_segment_angle_error_and_length_ratio_values():
    truth = random_postures(1, seed=4)[0]
    bent = truth.copy()
    e = segment_vectors(truth)[7]                    # left lower leg, turned 90 degrees about an axis across it
    axis = np.cross(e, [0.3, 0.1, 1.0])
    axis /= np.linalg.norm(axis)
    bent[J["left_ankle"]] = bent[J["left_knee"]] + np.cross(axis, e)    # e is perpendicular to the axis
    error = segment_angle_error_deg(bent, truth)
    assert 0 < error < 90.0
    turned = bent @ random_rotation(np.random.default_rng(4)).T
    assert math.isclose(segment_angle_error_deg(turned, truth), error, rel_tol=1e-6)
    assert length_ratio_error(bent, truth) < 1e-9    # the same lengths
    longer = truth.copy()
    longer[J["neck"]:] += (truth[J["neck"]] - truth[J["pelvis"]]) * 0.1    # the torso 10% longer, the rest moved
    assert 0 < length_ratio_error(longer, truth) < 0.1
    assert segment_angle_error_deg(longer, truth) < 1e-6     # the directions are right, whatever the lengths
    assert length_ratio_error(no_answer(truth), truth) == 1.0
