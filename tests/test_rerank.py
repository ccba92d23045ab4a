"""Re-ranking candidates by their 2D fit (core.rerank)."""

import math

import numpy as np
import pytest

from core.body import SEGMENT_NAMES, view_angle, view_rotation
from core.library import PostureLibrary
from core.rerank import FIT_PAIRS, RerankOptions, _basis_moments, _best, _moments, rerank, rerank_figures
from tests.postures import random_postures, segment_length

LIBRARY = PostureLibrary.from_joints(random_postures(300, seed=17))
LENGTHS = np.array([segment_length(n) for n in SEGMENT_NAMES])


@pytest.mark.parametrize("hidden", [(), (4,), (4, 10, 13)])
def test_moments_from_the_basis_are_those_of_the_vectors(hidden):
    """The seven sums gathered from the fit basis equal the sums over explicit segment vectors."""
    rng = np.random.default_rng(len(hidden))
    points = rng.normal(0, 100, (14, 2))
    visible = np.ones(14, dtype=bool)
    visible[list(hidden)] = False
    cand = np.arange(0, 300, 7)
    fast = _basis_moments(LIBRARY, cand, LENGTHS, 1.1, points, visible)
    pairs = [(a, b) for a, b in FIT_PAIRS if visible[a] and visible[b]]
    scale = np.array([1.1 if i < 4 else LENGTHS[i - 4] for i, (a, b) in enumerate(FIT_PAIRS)
                      if visible[a] and visible[b]])
    columns = [i for i, (a, b) in enumerate(FIT_PAIRS) if visible[a] and visible[b]]
    q = LIBRARY.fit_basis[cand][:, columns].astype(np.float64) * scale[:, None]
    f = np.array([points[b] - points[a] for a, b in pairs])
    slow = _moments(q, f, False)
    for got, want in zip(fast, slow):
        assert np.allclose(got, want, rtol=1e-5, atol=1e-3)


def test_a_library_posture_is_fitted_at_its_own_turn_and_scale():
    i, turn, s = 123, math.radians(17.0), 240.0
    k = 3
    truth = LIBRARY.joints[i].astype(np.float64) @ view_rotation(view_angle(k) + turn).T
    points = truth[:, :2] * s + [40.0, -25.0]                  # the image plane (U right, V up), shifted
    lengths = LIBRARY.segment_lengths[i].astype(np.float64)
    fit = rerank(LIBRARY, np.arange(len(LIBRARY)), points, np.ones(14, dtype=bool), k, lengths, 1.0,
                 RerankOptions(keep=4))
    assert fit.postures[0] == i
    assert math.isclose(fit.theta[0], view_angle(k) + turn, abs_tol=1e-6)
    assert math.isclose(fit.scale[0], s, rel_tol=1e-6)
    assert fit.residual[0] < 1e-9 and np.all(np.diff(fit.residual) >= 0)
    assert np.isclose(fit.weights.sum(), 1.0) and fit.weights[0] == fit.weights.max()
    assert np.allclose(fit.joints[0], truth, atol=1e-6)


def test_best_keeps_ties_in_posture_order():
    residual = np.array([0.5, 0.1, 0.3, 0.1, 0.1, 0.9] * 5, dtype=np.float32)
    cand = np.arange(100, 130)
    order = _best(residual, cand, 4)
    assert cand[order].tolist() == [101, 103, 104, 107]


def test_figures_reranked_together_are_fitted_as_each_alone():
    """rerank_figures fits several figures at once (the kept fits polished and rebuilt together, the
    sums that need no figure shared by figures of the same candidates and weights): each Fit is
    rerank()'s."""
    rng = np.random.default_rng(5)
    figures = []
    for n, k in enumerate((1, 4, 4, 7)):
        truth = LIBRARY.joints[10 * n + 3].astype(np.float64) @ view_rotation(view_angle(k) + 0.1 * n).T
        points = truth[:, :2] * 200 + rng.normal(0, 2, (14, 2))
        if n == 2:                                       # figure 1's candidates, lengths and weights
            figures.append((figures[1][0], points, *figures[1][2:]))
            continue
        visible = np.ones(14, dtype=bool)
        visible[[4, 13][: n % 3]] = False
        lengths = LENGTHS * (1.0 + 0.05 * n)             # the figures' own lengths: rebuilt apart
        figures.append((rng.permutation(len(LIBRARY))[:200], points, visible, k, lengths, 1.0 + 0.1 * n,
                        rng.uniform(0.5, 1, 14)))
    together = rerank_figures(LIBRARY, figures, RerankOptions(keep=8))
    for figure, fit in zip(figures, together):
        alone = rerank(LIBRARY, *figure[:6], RerankOptions(keep=8), figure[6])
        for field in ("postures", "theta", "scale", "residual", "joints", "weights"):
            np.testing.assert_array_equal(getattr(fit, field), getattr(alone, field))


def test_the_references_spread_widens_with_their_misfit_only():
    """spread_factor: 1 up to a good fit, then (r / good)^growth, capped; off at growth 0."""
    from core.rerank import Fit, spread_factor

    def fit(r):
        return Fit(np.arange(2), np.zeros(2), np.ones(2), np.array([r, r * 2]), np.zeros((2, 14, 3)),
                   np.array([0.5, 0.5]))

    opts = RerankOptions(spread_growth=1.0, good_residual=0.02, spread_cap=5.0)
    assert spread_factor(fit(0.0), opts) == spread_factor(fit(0.02), opts) == 1.0
    assert math.isclose(spread_factor(fit(0.05), opts), 2.5)
    assert spread_factor(fit(0.5), opts) == 5.0
    assert math.isclose(spread_factor(fit(0.08), RerankOptions(spread_growth=0.5, good_residual=0.02)), 2.0)
    assert spread_factor(fit(0.5), RerankOptions(spread_growth=0.0)) == 1.0
    assert spread_factor(None, opts) == 1.0
