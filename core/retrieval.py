"""Pivotal posture retrieval (paper Sec. 3.1).

Each visible segment j of the figure has an image angle alpha_Fj, quantised to
a bin a_Fj. A (2m+1) x (2m+1) Gaussian mask centred on (a_Fj, k_F) covers
cells of the posture table T_j, wrapping around in both the angle and the view
dimension; a posture listed in covered cells scores S_ij, the largest mask
weight among them. The total S_i = sum_j W_j S_ij, and the best posture is the
pivotal posture.

Many postures tie at the top score (the tables are coarse: 12 x 8 cells), so
ties need a rule. Ours, `tie_break="angle"`: among equal scores, the posture
whose unquantised segment angles at the view k_F are nearest the figure's
(weighted squared angle difference) comes first, then the lower posture
number. `tie_break="index"` is the plain rule: the lower posture number.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .body import N_VIEWS, image_angle, segment_weights, view_angle
from .tables import quantise


@dataclass(frozen=True)
class RetrievalOptions:
    mask_size: int = 3                    # 2m + 1 cells in each dimension
    sigma_bins: float = 1.0               # sigma_x, in angle bins
    sigma_views: float = 1.0              # sigma_y, in views
    weights: tuple = (3.0, 2.0, 1.0)      # W_j for torso, upper limbs, lower limbs
    tie_break: str = "angle"              # "angle" or "index"


@dataclass
class Retrieval:
    root_direction: int                   # k used (the best one when asked for "auto")
    postures: np.ndarray                  # candidate posture numbers, best first
    scores: np.ndarray                    # their S_i

    @property
    def pivotal(self) -> int:
        return int(self.postures[0])


def mask_weight(dx, dy, opts: RetrievalOptions):
    """G(x, y) of Sec. 3.1 at a bin offset dx and a view offset dy from the mask's centre."""
    return np.exp(-np.square(dx) / (2 * opts.sigma_bins ** 2) - np.square(dy) / (2 * opts.sigma_views ** 2))


def mask_lookup(a_f: int, dy: int, bins: int, opts: RetrievalOptions) -> np.ndarray:
    """G(x, k_F + dy) for every bin code x = 0..M, zero outside the mask (wrapping in x)."""
    m = opts.mask_size // 2
    codes = np.arange(bins + 1)
    dx = (codes - a_f + bins // 2) % bins - bins // 2          # wrapped signed bin distance
    g = mask_weight(dx, dy, opts)
    g[np.abs(dx) > m] = 0.0
    g[0] = 0.0                                                  # code 0 is never used
    return g.astype(np.float32)


def scores(codes: np.ndarray, bins: int, alpha: np.ndarray, voting: np.ndarray, k: int,
           opts: RetrievalOptions) -> np.ndarray:
    """S_i for every posture of the tables `codes` (9, 8, N) at root direction k."""
    weights = segment_weights(*opts.weights)
    a_f = quantise(alpha, bins)
    m = opts.mask_size // 2
    total = np.zeros(codes.shape[2], dtype=np.float32)
    for j in np.flatnonzero(voting):
        s_j = None
        for dy in range(-m, m + 1):
            view = (k - 1 + dy) % N_VIEWS                       # wrap-around in the view dimension
            hit = np.take(mask_lookup(int(a_f[j]), dy, bins, opts), codes[j, view])
            s_j = hit if s_j is None else np.maximum(s_j, hit)  # S_ij: the largest covered weight
        total += np.float32(weights[j]) * s_j
    return total


_QUANTUM = 1000          # integer score units per unit of S (the fast pass)
_CHUNK = 1 << 15


def _integer_scores(codes, bins, a_f, voting, k, opts):
    """round(1000 W_j S_ij) summed over segments, uint16, for every posture: the fast pass.

    Equality tests on the byte codes are an order of magnitude faster than
    table lookups, and the mask covers few codes: for each covered view and
    bin offset, postures with that code get that cell's weight (the largest
    over cells is kept). Each term is off by at most half a unit.
    """
    weights = segment_weights(*opts.weights)
    m = opts.mask_size // 2
    cells = [(j, (k - 1 + dy) % N_VIEWS, (int(a_f[j]) - 1 + dx) % bins + 1,
              np.uint16(round(_QUANTUM * weights[j] * float(mask_weight(dx, dy, opts)))))
             for j in np.flatnonzero(voting) for dy in range(-m, m + 1) for dx in range(-m, m + 1)]
    n = codes.shape[2]
    total = np.zeros(n, dtype=np.uint16)
    for start in range(0, n, _CHUNK):      # chunks that stay in the cache across the many passes
        stop = min(start + _CHUNK, n)
        part = total[start:stop]
        best = np.empty(stop - start, dtype=np.uint16)
        hit = np.empty(stop - start, dtype=np.uint16)
        eq = np.empty(stop - start, dtype=bool)
        for i, (j, view, code, value) in enumerate(cells):
            if i == 0 or cells[i - 1][0] != j:
                best[:] = 0
            np.equal(codes[j, view, start:stop], code, out=eq)
            np.multiply(eq, value, out=hit)
            np.maximum(best, hit, out=best)
            if i == len(cells) - 1 or cells[i + 1][0] != j:
                part += best
    return total


def angle_error(unit_vectors: np.ndarray, alpha: np.ndarray, voting: np.ndarray, k: int,
                opts: RetrievalOptions) -> np.ndarray:
    """Weighted squared difference of exact image angles at view k (the tie-break)."""
    theta = view_angle(k)
    v = unit_vectors.astype(np.float64)
    xy = np.stack([v[..., 0] * np.cos(theta) - v[..., 2] * np.sin(theta), v[..., 1]], -1)
    diff = (image_angle(xy) - alpha + np.pi) % (2 * np.pi) - np.pi
    return (diff ** 2 * (segment_weights(*opts.weights) * voting)).sum(-1)


def _ranked(library, alpha, voting, k, top_k, opts):
    n = len(library)
    top_k = min(top_k, n)
    # the fast integer pass, then exact scores for every posture that can still be in the top K:
    # with each of <= 9 terms off by <= 1/2 unit, those are within 9 units of the K-th best
    fast = _integer_scores(library.codes, library.bins, quantise(alpha, library.bins), voting, k, opts)
    near = np.flatnonzero(fast >= int(np.partition(fast, n - top_k)[n - top_k]) - 9)
    exact = scores(library.codes[:, :, near], library.bins, alpha, voting, k, opts)
    # every posture scoring at least the k-th best is in the pool, ties included
    kth = np.partition(exact, len(near) - top_k)[len(near) - top_k]
    pool = near[exact >= kth]
    s = np.zeros(n, dtype=np.float32)
    s[pool] = exact[exact >= kth]
    if opts.tie_break == "angle":
        err = angle_error(library.unit_vectors[pool], alpha, voting, k, opts)
        order = np.lexsort((pool, err, -s[pool]))
    else:
        err = np.zeros(len(pool))
        order = np.lexsort((pool, -s[pool]))
    best = order[:top_k]
    return pool[best], s[pool[best]], err[best[0]]


def retrieve(library, alpha: np.ndarray, voting: np.ndarray, root_direction, top_k: int = 10,
             opts: RetrievalOptions = RetrievalOptions()) -> Retrieval:
    """The pivotal posture and the top-K candidates for figure angles alpha (9,) at the root direction.

    `voting` marks the segments that take part (visible, with an image length).
    root_direction "auto" searches all eight views and keeps the best.
    """
    views = range(1, N_VIEWS + 1) if root_direction == "auto" else (int(root_direction),)
    best = None
    for k in views:
        postures, s, err = _ranked(library, alpha, voting, k, max(top_k, 1), opts)
        key = (float(s[0]), -float(err))
        if best is None or key > best[0]:
            best = (key, Retrieval(k, postures, s))
    return best[1]
