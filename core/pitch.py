"""The camera's pitch (beyond the paper): a photo taken from above or below.

The posture tables and the re-ranking see the library's postures through level
cameras (Sec. 3.1's eight horizontal views). A camera pitched down by p sees the
level camera's frame turned about its own x axis: the person's up leans toward
the camera by p, so a standing person's legs and torso, which a level camera sees
flat, lean in depth by sin(p) of their length, and a depth-wise hip or shoulder
line tilts in the image. References left level vote those segments' depth signs
against the truth (core.physical). So the shortlist is re-ranked as the pitched
camera sees it (core.rerank's pitch): at the figure's camera.pitch_deg where
given, else at the most probable pitch: the level fits' 2D evidence for each
pitch of a grid (reference_energy) plus a Gaussian prior over photographers'
tilts, refined by a parabola (most_probable).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .body import pitch_rotation
from .rerank import pitched_residuals


@dataclass(frozen=True)
class PitchOptions:
    given_deg: float | None = None    # known for every figure (a shot's, core.sequence): not estimated
    prior_deg: float = 0.0            # the prior's mean: most photos are taken about level ...
    prior_sd_deg: float = 8.0         # ... give or take this (a Gaussian, in degrees)
    lowest_deg: float = -15.0         # the grid of pitches tried (positive = looking down)
    highest_deg: float = 25.0
    step_deg: float = 5.0
    evidence: float = 1.0             # weight of the references' 2D evidence against the prior
    temperature: float = 0.5          # as core.rerank's weights
    turn_deg: float = 12.0            # each reference may turn this much further about the vertical
    turn_steps: int = 9
    pool: int = 256                   # re-ranked at the pitch: the level fits' best this many (0: all)


def turned(joints: np.ndarray, pitch: float) -> np.ndarray:
    """Postures (..., 14, 3) in a level camera's frame, as the pitched camera sees them."""
    return joints if pitch == 0.0 else joints @ pitch_rotation(pitch).T


def levelled(joints: np.ndarray, pitch: float) -> np.ndarray:
    """turned's inverse: postures seen by the pitched camera, in the level camera's frame."""
    return joints if pitch == 0.0 else joints @ pitch_rotation(pitch)


def most_probable(energy: np.ndarray, opts: PitchOptions = PitchOptions()) -> float:
    """The pitch in radians minimising energy (one per pitch of grid(opts), -log of the evidence)
    plus the prior's -log: the best grid point, refined by a parabola through it and its neighbours."""
    grid = grid_deg(opts)
    total = opts.evidence * np.asarray(energy, dtype=np.float64) + \
        (grid - opts.prior_deg) ** 2 / (2 * opts.prior_sd_deg ** 2)
    total = np.where(np.isfinite(total), total, np.inf)
    if not np.isfinite(total).any():
        return float(np.radians(opts.prior_deg))
    i = int(np.argmin(total))
    best = grid[i]
    if 0 < i < len(grid) - 1 and np.isfinite(total[i - 1]) and np.isfinite(total[i + 1]):
        curve = total[i - 1] - 2 * total[i] + total[i + 1]
        if curve > 0:
            best += 0.5 * (total[i - 1] - total[i + 1]) / curve * opts.step_deg
    return float(np.radians(best))


def in_steps_deg(pitch_deg: float) -> float:
    """A pitch in steps of 1/64 degree, far below what an image tells: exact in a float32 (Blender's
    FloatProperty keeps a solve's pitch), so solving again, or a camera tilted to it, sees the very
    same pitch."""
    return float(np.round(pitch_deg * 64.0) / 64.0)


def grid_deg(opts: PitchOptions) -> np.ndarray:
    return np.arange(opts.lowest_deg, opts.highest_deg + 0.5 * opts.step_deg, opts.step_deg)


def reference_energy(vectors: np.ndarray, weights: np.ndarray, figure: np.ndarray, weight: np.ndarray,
                     opts: PitchOptions = PitchOptions()) -> np.ndarray:
    """-log of the references' 2D evidence for each pitch of grid(opts): each reference (its vectors
    (K, V, 3) in the level camera frame, turned a little further where that fits better) projected
    at each pitch, its residual weighed as core.rerank weighs the fits (a temperature times the best
    residual), summed over the references with their weights (K,)."""
    half = np.radians(opts.turn_deg)
    turn = np.linspace(-half, half, opts.turn_steps)
    best = pitched_residuals(vectors, figure, weight, turn, np.radians(grid_deg(opts))).min(1)     # (K, P)
    r0 = max(float(best.min()), 1e-9)       # relative residuals: a floor in no unit
    like = np.exp(-(best - r0) / (opts.temperature * r0)).T @ weights
    return -np.log(np.maximum(like, 1e-300))
