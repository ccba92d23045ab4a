"""A joint's confidence (CONTRACT §3, a detector's visibility) weighs its evidence: in the retrieval's
votes, the re-ranking's fit and the length estimate. All 1 changes nothing; 0 reconstructs as if
the joint were hidden; in between, a wrong marker misleads less."""

import numpy as np
import pytest

from core.body import JOINT_INDEX as J, JOINTS, SEGMENT_NAMES, plane_to_pixels, view_angle, view_rotation
from core.errors import BadInput
from core.figure import Figure
from core.library import PostureLibrary
from core.proportions import estimate
from core.reconstruct import figure_angles, reconstruct
from core.rerank import rerank
from core.retrieval import RetrievalOptions, scores, vote_weights
from tests.postures import random_postures, segment_length

LIBRARY = PostureLibrary.from_joints(random_postures(400, seed=23))
LENGTHS = np.array([segment_length(n) for n in SEGMENT_NAMES])
K = 2


def seen(i, k=K, scale=300.0):
    """Library posture i seen from root direction k, in pixels and on the image plane."""
    truth = LIBRARY.joints[i].astype(np.float64) @ view_rotation(view_angle(k)).T
    plane = truth[:, :2] * scale
    return plane, plane_to_pixels(plane) + 500


def figure(points, confidence=None, name="fig"):
    fig = Figure(name, np.array(points, dtype=np.float64), root_direction=K, width=1000, height=1000)
    if confidence is not None:
        fig.confidence = np.asarray(confidence, dtype=np.float64)
    return fig


def same_result(a, b):
    return (np.array_equal(a.joints3d, b.joints3d) and a.pivotal == b.pivotal and a.candidates == b.candidates
            and a.depth_signs == b.depth_signs)


def test_confidence_one_changes_nothing():
    _, px = seen(31)
    plain = reconstruct(figure(px), LIBRARY)
    sure = reconstruct(figure(px, np.ones(14)), LIBRARY)
    assert same_result(plain, sure)


@pytest.mark.parametrize("joint", ["left_wrist", "right_knee", "left_elbow"])
def test_confidence_zero_is_hidden(joint):
    _, px = seen(57)
    conf = np.full(14, 0.9)
    conf[J[joint]] = 0.0
    hidden = px.copy()
    hidden[J[joint]] = np.nan
    assert same_result(reconstruct(figure(px, conf), LIBRARY), reconstruct(figure(hidden, conf), LIBRARY))


def test_pelvis_and_neck_stay_at_confidence_zero_but_too_few_limbs_is_bad_input():
    _, px = seen(57)
    conf = np.ones(14)
    conf[[J["pelvis"], J["neck"]]] = 0.0
    reconstruct(figure(px, conf), LIBRARY)                       # the torso still anchors the figure
    conf = np.zeros(14)
    conf[[J["left_shoulder"], J["left_elbow"]]] = 1.0
    with pytest.raises(BadInput, match="confidence above 0"):
        reconstruct(figure(px, conf), LIBRARY)


def test_a_segments_vote_weighs_by_its_less_sure_end():
    plane, px = seen(88)
    _, alpha, voting = figure_angles(figure(px))
    opts = RetrievalOptions()
    conf = np.ones(14)
    conf[J["left_wrist"]], conf[J["left_elbow"]] = 0.25, 0.5
    w = vote_weights(opts, conf)
    j = SEGMENT_NAMES.index("left_lower_arm")
    assert w[j] == 0.25 * vote_weights(opts)[j]
    assert w[SEGMENT_NAMES.index("left_upper_arm")] == 0.5 * vote_weights(opts)[SEGMENT_NAMES.index("left_upper_arm")]
    full = scores(LIBRARY.codes, LIBRARY.bins, alpha, voting, K, opts)
    weighed = scores(LIBRARY.codes, LIBRARY.bins, alpha, voting, K, opts, conf)
    alone = np.zeros(9, dtype=bool)
    for segment, share in (("left_lower_arm", 0.75), ("left_upper_arm", 0.5)):
        alone[:] = False
        alone[SEGMENT_NAMES.index(segment)] = True
        full = full - share * scores(LIBRARY.codes, LIBRARY.bins, alpha, alone, K, opts)
    assert np.allclose(weighed, full, atol=1e-5)


def _wrong_elbow(i):
    plane, _ = seen(i)
    wrong = plane.copy()
    wrong[J["left_elbow"]] += (90.0, 60.0)            # a marker on the wrong spot
    return plane, wrong


def test_a_doubtful_marker_spoils_the_fit_less():
    i = 140
    _, wrong = _wrong_elbow(i)
    visible = np.ones(14, dtype=bool)
    residual, turn = [], []
    for c in (1.0, 0.3, 0.05):
        conf = np.ones(14)
        conf[J["left_elbow"]] = c
        fit = rerank(LIBRARY, np.array([i]), wrong, visible, K, LENGTHS, 1.0, confidence=conf)
        residual.append(fit.residual[0])
        turn.append(abs(fit.theta[0] - view_angle(K)))
    assert residual[0] > residual[1] > residual[2]
    assert turn[0] > turn[1] > turn[2]                    # the posture's own turn, found again


def test_a_doubtful_marker_moves_the_lengths_less():
    i = 140
    plane, wrong = _wrong_elbow(i)
    visible = np.ones(14, dtype=bool)
    refs = (LIBRARY.joints[[i]].astype(np.float64) @ view_rotation(view_angle(K)).T)
    start, known = LENGTHS * 1.0, np.zeros(9, dtype=bool)
    right = estimate(plane, visible, start, known, 300.0, refs, np.ones(1))
    upper = SEGMENT_NAMES.index("left_upper_arm")
    moved = []
    for c in (1.0, 0.2):
        conf = np.ones(14)
        conf[J["left_elbow"]] = c
        got = estimate(wrong, visible, start, known, 300.0, refs, np.ones(1), confidence=conf)
        moved.append(abs(got[upper] - right[upper]))
    assert moved[1] < moved[0]


def test_a_doubtful_wrong_marker_misleads_the_reconstruction_less():
    """The whole path: the posture is found again when the wrong marker is doubted."""
    errors = []
    for i in range(60, 400, 40):
        truth = LIBRARY.joints[i].astype(np.float64) @ view_rotation(view_angle(K)).T
        _, wrong = _wrong_elbow(i)
        px = plane_to_pixels(wrong) + 500
        for c in (1.0, 0.1):
            conf = np.ones(14)
            conf[J["left_elbow"]] = c
            result = reconstruct(figure(px, conf), LIBRARY)
            errors.append((c, np.abs(result.joints3d - (truth - truth[J["pelvis"]])).mean()))
    sure = np.mean([e for c, e in errors if c == 1.0])
    doubted = np.mean([e for c, e in errors if c == 0.1])
    assert doubted < sure


def test_a_detected_figure_with_confidences_reconstructs():
    _, px = seen(200)
    conf = np.random.default_rng(3).uniform(0.05, 1.0, len(JOINTS))
    result = reconstruct(figure(px, conf), LIBRARY)
    assert np.all(np.isfinite(result.joints3d))
