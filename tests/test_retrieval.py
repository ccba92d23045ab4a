"""Posture tables (Sec. 2.2) and pivotal posture retrieval (Sec. 3.1)."""

import functools
import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from core.body import N_VIEWS, segment_vectors, view_angle, view_rotation, plane_to_pixels
from core.figure import Figure
from core.library import PostureLibrary
from core.reconstruct import Options, figure_angles, reconstruct
from core.retrieval import RetrievalOptions, mask_lookup, retrieve, scores, shortlist
from core.tables import bin_codes, cell, quantise, view_projections
from tests.postures import random_postures

M = 12


def test_quantisation_is_the_papers_ceiling_with_zero_in_bin_one():
    edge = 2 * math.pi / M
    assert quantise(0.0, M) == 1                      # the paper's formula gives 0 here
    assert quantise(1e-9, M) == 1
    assert quantise(edge, M) == 1                     # an upper edge belongs to its bin
    assert quantise(edge + 1e-9, M) == 2
    assert quantise(2 * math.pi - 1e-9, M) == M
    a = np.random.default_rng(0).uniform(1e-6, 2 * math.pi - 1e-6, 1000)
    assert np.array_equal(quantise(a, M), np.ceil(M * a / (2 * math.pi)).astype(int))


def test_codes_match_eq1_at_each_view():
    joints = random_postures(50, seed=1)
    codes = bin_codes(segment_vectors(joints), M)
    assert codes.shape == (9, N_VIEWS, 50) and codes.dtype == np.uint8
    for k in range(1, 9):
        camera = segment_vectors(joints) @ view_rotation(view_angle(k)).T
        alpha = np.mod(np.arctan2(camera[..., 1], camera[..., 0]), 2 * math.pi)
        assert np.array_equal(codes[:, k - 1].T, quantise(alpha, M))
    # T_j(a, k) lists exactly the postures with that code
    for j, a, k in [(0, int(codes[0, 0, 0]), 1), (5, int(codes[5, 3, 7]), 4)]:
        assert set(cell(codes, j, a, k)) == set(np.flatnonzero(codes[j, k - 1] == a))


@given(a_f=st.integers(1, M), k_f=st.integers(1, 8), a=st.integers(1, M), k=st.integers(1, 8))
def test_mask_wraps_in_both_dimensions(a_f, k_f, a, k):
    """A posture in cell (a, k) of one segment scores the Gaussian of the wrapped cell distance."""
    opts = RetrievalOptions()
    # segment 0 sits in bin a at view k, and opposite the figure's bin (6 bins away,
    # outside any 3 x 3 mask) at every other view
    codes = np.full((9, 8, 1), (a_f - 1 + 6) % M + 1, dtype=np.uint8)
    codes[0, k - 1, 0] = a
    voting = np.zeros(9, dtype=bool)
    voting[0] = True
    alpha = np.zeros(9)
    alpha[0] = (a_f - 0.5) * 2 * math.pi / M          # the middle of bin a_f
    s = float(scores(codes, M, alpha, voting, k_f, opts)[0])
    dx = (a - a_f + M // 2) % M - M // 2
    dy = (k - k_f + 4) % 8 - 4
    expected = math.exp(-dx * dx / 2 - dy * dy / 2) * 3.0 if abs(dx) <= 1 and abs(dy) <= 1 else 0.0
    assert math.isclose(s, expected, rel_tol=1e-6, abs_tol=1e-7)


def test_score_takes_the_largest_covered_weight():
    """A segment indexed in several covered cells scores the maximum, not the sum (Sec. 3.1)."""
    codes = np.full((9, 8, 1), 3, dtype=np.uint8)    # the same bin at every view
    voting = np.zeros(9, dtype=bool)
    voting[1] = True
    alpha = np.zeros(9)
    alpha[1] = 2.5 * 2 * math.pi / M                  # bin 3
    s = float(scores(codes, M, alpha, voting, 4, RetrievalOptions())[0])
    assert math.isclose(s, 2.0)                       # W = 2 for an upper limb, G(0, 0) = 1


def test_mask_lookup_shape_and_sigma():
    g = mask_lookup(1, 0, M, RetrievalOptions(mask_size=5, sigma_bins=2.0))
    expected = {1: 1.0, 2: math.exp(-1 / 8), M: math.exp(-1 / 8), 3: math.exp(-4 / 8), M - 1: math.exp(-4 / 8)}
    assert np.allclose(g, [expected.get(c, 0.0) for c in range(M + 1)], rtol=1e-6)


@functools.lru_cache(maxsize=None)
def _off_edge_library(n=3000, seed=2, margin=0.04):
    """Postures whose segments are off bin edges at every view and whose table cells are unique."""
    joints = random_postures(n, seed=seed)
    v = segment_vectors(joints)
    proj = view_projections(v)
    alpha = np.mod(np.arctan2(proj[..., 1], proj[..., 0]), 2 * math.pi)
    frac = np.mod(alpha * M / (2 * math.pi), 1.0)
    off_edge = ((frac > margin) & (frac < 1 - margin)).all(axis=(0, 2))
    joints = joints[off_edge]
    codes = bin_codes(segment_vectors(joints), M)
    keys = [codes[:, :, i].tobytes() for i in range(len(joints))]
    _, first = np.unique(keys, return_index=True)
    return joints[np.sort(first)]


@pytest.mark.parametrize("k", range(1, 9))
def test_library_posture_is_retrieved_and_reconstructs_to_itself(k):
    library = PostureLibrary.from_joints(_off_edge_library())
    i = len(library) // 3
    truth = library.joints[i].astype(np.float64) @ view_rotation(view_angle(k)).T
    fig = Figure("self", plane_to_pixels(truth[:, :2] * 300.0) + 500.0, root_direction=k)
    result = reconstruct(fig, library, options=Options(proportions=None))    # the library's lengths: exact
    assert result.pivotal == i
    assert result.candidates[0][0] == i and math.isclose(result.candidates[0][1], 15.0, rel_tol=1e-6)
    assert np.abs(result.joints3d - truth).max() < 1e-6
    assert math.isclose(result.scale, 300.0, rel_tol=1e-6)


def test_auto_root_direction_finds_the_view():
    library = PostureLibrary.from_joints(_off_edge_library())
    i = 5
    truth = library.joints[i].astype(np.float64) @ view_rotation(view_angle(6)).T
    fig = Figure("auto", plane_to_pixels(truth[:, :2] * 300.0) + 500.0, root_direction="auto")
    result = reconstruct(fig, library)
    assert result.root_direction == 6 and result.pivotal == i


def test_ties_are_broken_by_exact_angle_then_index():
    base = random_postures(1, seed=9)[0]
    nudged = base.copy()
    nudged[9] += [0.0, 0.0, 0.004]      # moves the left knee slightly: same cells, other exact angles
    library = PostureLibrary.from_joints(np.array([nudged, base, base]))
    fig_pts = library.joints[1].astype(np.float64)[:, :2] * 300.0
    fig = Figure("tie", plane_to_pixels(fig_pts) + 500.0, root_direction=1)
    _, alpha, voting = figure_angles(fig)
    assert len(set(scores(library.codes, M, alpha, voting, 1, RetrievalOptions()).tolist())) == 1
    by_angle = retrieve(library, alpha, voting, 1, 3, RetrievalOptions(tie_break="angle"))
    by_index = retrieve(library, alpha, voting, 1, 3, RetrievalOptions(tie_break="index"))
    assert by_angle.postures.tolist() == [1, 2, 0]
    assert by_index.postures.tolist() == [0, 1, 2]


def test_hidden_segments_do_not_vote():
    library = PostureLibrary.from_joints(random_postures(200, seed=4))
    truth = library.joints[0].astype(np.float64)
    pts = plane_to_pixels(truth[:, :2] * 300.0) + 500.0
    pts[4] = np.nan                                   # left wrist hidden
    _, alpha, voting = figure_angles(Figure("h", pts))
    assert not voting[5] and voting.sum() == 8        # left_lower_arm is segment 5


@pytest.mark.parametrize("opts", [RetrievalOptions(), RetrievalOptions(tie_break="index"),
                                  RetrievalOptions(mask_size=5, sigma_bins=2.0, sigma_views=0.7),
                                  RetrievalOptions(mask_size=15, weights=(1.0, 0.5, 0.25))])
def test_fast_retrieval_ranks_as_the_exact_scores(opts):
    """The fast pass only shortlists: the top K are the exact scores' top K, ties in order."""
    rng = np.random.default_rng(3)
    library = PostureLibrary.from_joints(random_postures(4000, seed=5))
    for trial in range(12):
        alpha = rng.uniform(0, 2 * math.pi, 9)
        voting = rng.random(9) > 0.15
        k = int(rng.integers(1, 9))
        exact = scores(library.codes, M, alpha, voting, k, opts)
        found = retrieve(library, alpha, voting, k, 50, opts)
        assert np.array_equal(found.scores, exact[found.postures])
        kth = np.sort(exact)[::-1][49]
        assert set(np.flatnonzero(exact > kth)) <= set(found.postures.tolist())
        assert np.all(found.scores >= kth) and np.all(np.diff(found.scores) <= 0)
        if opts.tie_break == "index":
            assert found.postures.tolist() == np.lexsort((np.arange(len(exact)), -exact))[:50].tolist()


def test_fast_threshold_on_a_large_library_keeps_the_top():
    from core.retrieval import _threshold
    values = np.random.default_rng(0).integers(0, 60000, 1 << 20).astype(np.uint16)
    for top_k in (1, 100, 4096, 200_000):
        t = _threshold(values, top_k)
        assert np.count_nonzero(values >= t) >= top_k
        assert t >= np.sort(values)[::-1][min(len(values) - 1, 4 * top_k)]   # and not far below the K-th


class _Codes:
    """Just the posture tables of a library: random codes, correlated across views and segments."""

    def __init__(self, n, seed):
        rng = np.random.default_rng(seed)
        base = rng.integers(0, M, (1, 1, n)) + rng.integers(0, 3, (9, 8, 1))
        self.codes = ((base + rng.integers(-1, 2, (9, 8, n))) % M + 1).astype(np.uint8)
        self.bins = M

    def __len__(self):
        return self.codes.shape[2]


def test_shortlist_of_a_large_library_is_the_top_of_the_full_fast_pass():
    from core.retrieval import _integer_scores
    lib = _Codes(1 << 18, 2)
    rng = np.random.default_rng(4)
    for size in (1, 500, 4096):
        alpha = rng.uniform(0, 2 * math.pi, 9)
        voting = np.ones(9, dtype=bool)
        full = _integer_scores(lib.codes, M, quantise(alpha, M), voting, 5, RetrievalOptions())[0]
        expected = np.lexsort((np.arange(len(full)), -full.astype(np.int64)))[:size]
        assert shortlist(lib, alpha, voting, 5, size).tolist() == expected.tolist()
        if size == 500:        # and the exact ranking over the same shortlisting
            opts = RetrievalOptions(tie_break="index")
            exact = scores(lib.codes, M, alpha, voting, 5, opts)
            found = retrieve(lib, alpha, voting, 5, 50, opts)
            assert found.postures.tolist() == np.lexsort((np.arange(len(exact)), -exact))[:50].tolist()
