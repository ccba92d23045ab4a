"""Posture tables (paper Sec. 2.2).

T_j(a, k) lists the postures whose segment j, seen from view direction D_k,
projects at an image angle alpha in angle bin a. Rather than nine M x 8 arrays
of Python lists, the tables are stored the other way round and without loss:
one byte per posture, segment and view, the bin code a_{i,j,k} (shape 9 x 8 x N,
72 bytes a posture). A cell's list is then `np.flatnonzero(codes[j, k] == a)`,
and the Gaussian range search of Sec. 3.1 becomes one small lookup per covered
view, vectorised over all postures. Adding or removing postures is appending or
deleting columns, as the paper promises.
"""

from __future__ import annotations

import math

import numpy as np

from .body import N_VIEWS, image_angle, view_angle

DEFAULT_BINS = 12
_CHUNK = 1 << 16


def view_projections(vectors: np.ndarray) -> np.ndarray:
    """2D projections (U right, V up) of segment vectors (..., 3) at the eight views -> (8, ..., 2).

    Scaled orthographic projection at D_k: (u', v') = s (x_R, y_R) with
    x_R = x cos(theta) - z sin(theta), y_R = y (CONTRACT §2's sense of rotation).
    The scale s cancels in Eq. (1), so it is left out.
    """
    thetas = np.array([view_angle(k) for k in range(1, N_VIEWS + 1)])
    c = np.cos(thetas).reshape((-1,) + (1,) * (vectors.ndim - 1))
    s = np.sin(thetas).reshape(c.shape)
    x_r = vectors[..., 0] * c - vectors[..., 2] * s
    y_r = np.broadcast_to(vectors[..., 1], x_r.shape)
    return np.stack([x_r, y_r], axis=-1)


def quantise(alpha: np.ndarray, bins: int) -> np.ndarray:
    """a = ceil(M alpha / 2 pi) in 1..M (Sec. 2.2), with alpha = 0 put in bin 1.

    The ceiling puts each bin's upper edge in that bin and alpha = 0 alone in a
    bin 0; it belongs with the bin just above it.
    """
    a = np.ceil(bins * np.asarray(alpha) / (2.0 * math.pi)).astype(np.int64)
    return np.clip(a, 1, bins)


def bin_codes(vectors: np.ndarray, bins: int = DEFAULT_BINS) -> np.ndarray:
    """The posture tables of postures with segment vectors (N, 9, 3): codes (9, 8, N) uint8."""
    if bins > 255:
        raise ValueError("at most 255 angle bins fit the one-byte codes")
    vectors = np.asarray(vectors)
    codes = np.empty((vectors.shape[1], N_VIEWS, vectors.shape[0]), dtype=np.uint8)
    for start in range(0, len(vectors), _CHUNK):  # bounded memory for million-posture libraries
        part = np.asarray(vectors[start:start + _CHUNK], dtype=np.float64)
        alpha = image_angle(view_projections(part))  # (8, n, 9)
        codes[:, :, start:start + len(part)] = quantise(alpha, bins).transpose(2, 0, 1)
    return codes

def cell(codes: np.ndarray, segment: int, a: int, k: int) -> np.ndarray:
    """T_j(a, k): the posture numbers listed in one cell (a in 1..M, k in 1..8)."""
    return np.flatnonzero(codes[segment, k - 1] == a)
