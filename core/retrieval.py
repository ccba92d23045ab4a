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

A figure's joint confidence (a detector's visibility, CONTRACT §3) weighs each segment's vote:
W_j times the confidence of its less sure end; at 0 the segment does not vote, as if hidden.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .body import N_VIEWS, SEGMENT_CHILD, SEGMENT_PARENT, image_angle, segment_weights, view_angle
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


def vote_weights(opts: RetrievalOptions, confidence=None) -> np.ndarray:
    """W_j (9,), each times the confidence of its segment's less sure joint (confidence (14,), None: 1)."""
    weights = segment_weights(*opts.weights)
    if confidence is None:
        return weights
    return weights * np.minimum(confidence[SEGMENT_PARENT], confidence[SEGMENT_CHILD])


def mask_weight(dx, dy, opts: RetrievalOptions):
    """G(x, y) of Sec. 3.1 at a bin offset dx and a view offset dy from the mask's centre."""
    return np.exp(-np.square(dx) / (2 * opts.sigma_bins ** 2) - np.square(dy) / (2 * opts.sigma_views ** 2))


@functools.lru_cache(maxsize=4096)
def mask_lookup(a_f: int, dy: int, bins: int, opts: RetrievalOptions) -> np.ndarray:
    """G(x, k_F + dy) for every bin code x = 0..M, zero outside the mask (wrapping in x). Read-only:
    the tables are few and asked for again and again."""
    m = opts.mask_size // 2
    codes = np.arange(bins + 1)
    dx = (codes - a_f + bins // 2) % bins - bins // 2          # wrapped signed bin distance
    g = mask_weight(dx, dy, opts)
    g[np.abs(dx) > m] = 0.0
    g[0] = 0.0                                                  # code 0 is never used
    g = g.astype(np.float32)
    g.flags.writeable = False
    return g


def scores(codes: np.ndarray, bins: int, alpha: np.ndarray, voting: np.ndarray, k: int,
           opts: RetrievalOptions, confidence=None) -> np.ndarray:
    """S_i for every posture of the tables `codes` (9, 8, N) at root direction k."""
    weights = vote_weights(opts, confidence)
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


_CHUNK = 1 << 15         # postures per pass of the fast scores: the working arrays stay in the cache


@functools.lru_cache(maxsize=32)
def _mask_levels(opts: RetrievalOptions, bins: int):
    """The mask's cells grouped by weight, largest first: [(weight step, [(dx, dy), ...]), ...].

    S_ij, the largest covered weight, is the sum over levels l of (w_l - w_(l-1)) times
    "some cell of weight >= w_l is covered" (w_0 = 0): a sum of yes/no tests.
    Cells that wrap onto one another (a mask wider than the table) count once, at their largest weight.
    """
    m = opts.mask_size // 2
    cells = {}
    for dy in range(-m, m + 1):
        for dx in range(-m, m + 1):
            key = (dx % bins, dy % N_VIEWS)
            cells[key] = max(cells.get(key, 0.0), float(mask_weight(dx, dy, opts)))
    weights = sorted(set(cells.values()), reverse=True)
    return tuple((w - (weights[i + 1] if i + 1 < len(weights) else 0.0),
                  tuple(c for c, wc in cells.items() if wc == w)) for i, w in enumerate(weights))


def _integer_scores(codes, bins, a_f, voting, k, opts, confidence=None):
    """About 65000 S_i / sum W_j, uint16, for every posture: the fast pass, and its largest error
    in those units.

    A level of S_ij is one "any of these cells" test and a cell one equality test on the byte
    codes, done for the nine segments at once (an order of magnitude faster than table
    lookups). Segments of equal weight W_j (torso, upper, lower limbs) are counted together and
    the counts weighed by round(units x level step x W_j): each such term is off by half a unit
    per segment at most. A hidden segment looks for code 0, which no posture has.
    """
    levels = _mask_levels(opts, bins)
    weights = vote_weights(opts, confidence)
    quantum = 65000.0 / max(float(weights[voting].sum()), 1e-9)
    runs = [slice(i, j) for i, j in _runs(weights)]            # segments of equal weight
    targets = [np.where(voting, (a_f - 1 + dx) % bins + 1, 0).astype(np.uint8)[:, None]
               for _, cells in levels for dx, _ in cells]
    values = [[int(round(quantum * step * weights[run.start])) for run in runs] for step, _ in levels]
    n = codes.shape[2]
    total = np.zeros(n, dtype=np.uint16)
    for start in range(0, n, _CHUNK):
        stop = min(start + _CHUNK, n)
        hit = np.empty((codes.shape[0], stop - start), dtype=bool)
        eq, hits = np.empty_like(hit), hit.view(np.uint8)
        count, term = np.empty(stop - start, dtype=np.uint8), np.empty(stop - start, dtype=np.uint16)
        cell = 0
        for (_, cells), level_values in zip(levels, values):
            for _, dy in cells:
                np.equal(codes[:, (k - 1 + dy) % N_VIEWS, start:stop], targets[cell], out=eq if cell else hit)
                if cell:
                    np.logical_or(hit, eq, out=hit)
                cell += 1
            for run, value in zip(runs, level_values):
                if run.stop - run.start > 1:
                    np.add(hits[run.start], hits[run.start + 1], out=count)
                    for row in range(run.start + 2, run.stop):   # row by row: faster than .sum(0)
                        np.add(count, hits[row], out=count)
                np.multiply(count if run.stop - run.start > 1 else hits[run.start], value, out=term,
                            dtype=np.uint16)                      # not in uint8: it would wrap
                total[start:stop] += term
    return total, 0.5 * len(levels) * len(weights) + 1


def _runs(values):
    """(start, stop) of each run of equal consecutive values."""
    edges = [0] + [i for i in range(1, len(values)) if values[i] != values[i - 1]] + [len(values)]
    return list(zip(edges[:-1], edges[1:]))


def _threshold(values: np.ndarray, top_k: int) -> int:
    """A value t with at least top_k of `values` >= t, and usually not many more: the top_k-th
    largest on a small library, estimated from a sample (then checked) on a large one."""
    n = len(values)
    if n <= 32 * top_k or n < 1 << 17:
        return int(np.partition(values, n - top_k)[n - top_k])
    sample = values[:: n // (1 << 14)]
    rank = max(1, int(np.ceil(2 * top_k * len(sample) / n)))    # twice the share: rarely a retry
    while rank < len(sample):
        t = int(np.partition(sample, len(sample) - rank)[len(sample) - rank])
        if np.count_nonzero(values >= t) >= top_k:
            return t
        rank = min(2 * rank, len(sample))
    return int(values.min())


def angle_error(unit_vectors: np.ndarray, alpha: np.ndarray, voting: np.ndarray, k: int,
                opts: RetrievalOptions, confidence=None) -> np.ndarray:
    """Weighted squared difference of exact image angles at view k (the tie-break)."""
    theta = view_angle(k)
    v = unit_vectors.astype(np.float64)
    xy = np.stack([v[..., 0] * np.cos(theta) - v[..., 2] * np.sin(theta), v[..., 1]], -1)
    diff = (image_angle(xy) - alpha + np.pi) % (2 * np.pi) - np.pi
    return (diff ** 2 * (vote_weights(opts, confidence) * voting)).sum(-1)


def _ranked(library, alpha, voting, k, top_k, opts, confidence=None):
    top_k = min(top_k, len(library))
    # the fast integer pass, then exact scores for every posture that can still be in the top K:
    # those within the fast pass's error (twice: the K-th best's and their own) of the K-th best
    fast, error = _integer_scores(library.codes, library.bins, quantise(alpha, library.bins), voting, k, opts,
                                  confidence)
    near = np.flatnonzero(fast >= _threshold(fast, top_k) - int(np.ceil(2 * error)))
    exact = scores(library.codes[:, :, near], library.bins, alpha, voting, k, opts, confidence)
    # every posture scoring at least the k-th best is in the pool, ties included
    kth = np.partition(exact, len(near) - top_k)[len(near) - top_k]
    pool, s = near[exact >= kth], exact[exact >= kth]
    if opts.tie_break == "angle":
        err = angle_error(library.unit_vectors[pool], alpha, voting, k, opts, confidence)
        order = np.lexsort((pool, err, -s))
    else:
        err = np.zeros(len(pool))
        order = np.lexsort((pool, -s))
    best = order[:top_k]
    return pool[best], s[best], err[best[0]]


def shortlist(library, alpha: np.ndarray, voting: np.ndarray, k: int, size: int,
              opts: RetrievalOptions = RetrievalOptions(), confidence=None) -> np.ndarray:
    """The `size` postures of the best table scores at view k, by the fast pass alone (ties to
    the lower number): candidates for a finer ranking (core.rerank), which needs no exact order.
    A posture is left out only for a score below the size-th best's by less than the fast pass's
    rounding (0.007 of a unit of S with the default mask)."""
    size = min(size, len(library))
    fast, _ = _integer_scores(library.codes, library.bins, quantise(alpha, library.bins), voting, k, opts,
                              confidence)
    near = np.flatnonzero(fast >= _threshold(fast, size))
    best = np.argsort(np.iinfo(np.uint16).max - fast[near], kind="stable")[:size]   # radix sort of 16 bits
    return near[best]


def retrieve(library, alpha: np.ndarray, voting: np.ndarray, root_direction, top_k: int = 10,
             opts: RetrievalOptions = RetrievalOptions(), confidence=None) -> Retrieval:
    """The pivotal posture and the top-K candidates for figure angles alpha (9,) at the root direction.

    `voting` marks the segments that take part (visible, with an image length); `confidence` (14,)
    the joints' confidence (None: all 1), which weighs their segments' votes.
    root_direction "auto" searches all eight views and keeps the best.
    """
    views = range(1, N_VIEWS + 1) if root_direction == "auto" else (int(root_direction),)
    best = None
    for k in views:
        postures, s, err = _ranked(library, alpha, voting, k, max(top_k, 1), opts, confidence)
        key = (float(s[0]), -float(err))
        if best is None or key > best[0]:
            best = (key, Retrieval(k, postures, s))
    return best[1]
