"""Re-ranking the retrieved candidates by their exact 2D fit (beyond the paper).

The posture tables score a posture by coarse angle bins at one of eight views.
Among the best few hundred of them, the pivotal posture is chosen here by how
well its projection fits the figure itself: each candidate, given the
figure's segment lengths, is turned about the vertical axis through a
continuous range around the root direction, projected (scaled orthographic:
the camera is level, so only a scale and a shift in the image remain) and
compared with the marked joints by least squares. The fit gives each
candidate its own turn and scale; the best ones are kept, with weights, to
choose depth signs by (core.physical) and to estimate the scale s from all
segments rather than from the torso alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .body import GIRDLE_JOINTS, JOINT_INDEX as J, SEGMENT_CHILD, SEGMENT_PARENT, rebuild, view_angle


@dataclass(frozen=True)
class RerankOptions:
    pool: int = 1024              # table candidates fitted
    turn_deg: float = 30.0        # +- range of the continuous turn around the root direction
    turn_steps: int = 7           # grid over that range (then refined by a parabola)
    turn_polish: int = 6          # further parabola steps for the kept fits
    keep: int = 16                # best fits kept as references
    temperature: float = 1.0      # weight = exp(-(r - r_best) / (temperature * r_best))
    fit_on: str = "segments"      # compare "segments" (each counts once) or "joints" (shift free)
    scale: str = "fit"            # s from the fits' scales ("fit") or from the torso's beta_1 ("torso")


@dataclass
class Fit:
    postures: np.ndarray          # (K,) library numbers, best fit first
    theta: np.ndarray             # (K,) camera angle of each (radians, CONTRACT §2)
    scale: np.ndarray             # (K,) pixels per unit
    residual: np.ndarray          # (K,) relative 2D residual
    joints: np.ndarray            # (K, 14, 3) the candidates in the camera frame, figure's lengths
    weights: np.ndarray           # (K,) sum to 1


def _weights(residual, temperature):
    w = np.exp(-(residual - residual[0]) / (temperature * max(residual[0], 1e-9)))
    return w / w.sum()


def _fit(q, f, thetas, centre):
    """Least-squares scale (and shift, when `centre`) of the projections of q (n, V, 3) onto the
    figure's f (V, 2) at each turn: relative residual and scale, both (n, T)."""
    if centre:
        f = f - f.mean(0)
    total = float((f ** 2).sum())
    c, s = np.cos(thetas)[..., None], np.sin(thetas)[..., None]      # thetas: (1, T) or (n, 1)
    # x_R = x cos - z sin for every candidate and turn: (n, T, V)
    u = q[:, None, :, 0] * c - q[:, None, :, 2] * s
    v = np.broadcast_to(q[:, None, :, 1], u.shape)
    if centre:
        u, v = u - u.mean(-1, keepdims=True), v - v.mean(-1, keepdims=True)
    cross = (u * f[:, 0]).sum(-1) + (v * f[:, 1]).sum(-1)
    norm = (u ** 2).sum(-1) + (v ** 2).sum(-1)
    scale = np.maximum(cross, 0) / np.maximum(norm, 1e-12)
    residual = (total - scale * np.maximum(cross, 0)) / max(total, 1e-12)
    return residual, scale


def _fit_vectors(base, points, visible, on):
    """What is compared: the visible joints (shift free), or the visible segment and girdle vectors."""
    if on == "joints":
        return base[:, visible], points[visible], True
    pairs = [(J[a], J[b]) for a, b in GIRDLE_JOINTS] + list(zip(SEGMENT_PARENT, SEGMENT_CHILD))
    pairs = [(a, b) for a, b in pairs if visible[a] and visible[b]]
    a, b = np.array(pairs).T
    return base[:, b] - base[:, a], points[b] - points[a], False


def rerank(library, candidates: np.ndarray, points: np.ndarray, visible: np.ndarray, k: int,
           lengths: np.ndarray, girdle_scale: float, opts: RerankOptions = RerankOptions()) -> Fit:
    """Fit every candidate to the figure's image-plane points (14, 2) and rank them by residual."""
    cand = np.asarray(candidates[: opts.pool])
    base = rebuild(library.joints[cand], library.unit_vectors[cand].astype(np.float64), lengths,
                   np.full(len(cand), girdle_scale))
    q, f, centre_fit = _fit_vectors(base, points, visible, opts.fit_on)
    centre = view_angle(k)
    half = np.radians(opts.turn_deg)
    thetas = centre + np.linspace(-half, half, opts.turn_steps)
    residual, scale = _fit(q, f, thetas[None, :], centre_fit)
    best_t = residual.argmin(1)
    # refine the turn by a parabola through the best grid point and its neighbours
    step = thetas[1] - thetas[0]
    i = np.clip(best_t, 1, opts.turn_steps - 2)
    r0, r1, r2 = (residual[np.arange(len(cand)), i + d] for d in (-1, 0, 1))
    denom = r0 - 2 * r1 + r2
    offset = np.where(denom > 1e-15, 0.5 * (r0 - r2) / np.where(denom > 1e-15, denom, 1), 0.0)
    theta = thetas[i] + np.clip(offset, -1, 1) * step
    res, sc = (a[:, 0] for a in _fit(q, f, theta[:, None], centre_fit))
    order = np.lexsort((cand, res))[: opts.keep]
    # the kept ones: a few more parabola steps on shrinking brackets make the turn exact
    h = step / 2
    for _ in range(opts.turn_polish):
        t = theta[order]
        r0, r1, r2 = _fit(q[order], f, t[:, None] + np.array([-h, 0.0, h]), centre_fit)[0].T
        denom = r0 - 2 * r1 + r2
        theta[order] = t + np.clip(np.where(denom > 1e-18, 0.5 * (r0 - r2) / np.where(denom > 1e-18, denom, 1),
                                            0.0), -1, 1) * h
        h /= 4
    res[order], sc[order] = (a[:, 0] for a in _fit(q[order], f, theta[order][:, None], centre_fit))
    order = order[np.lexsort((cand[order], res[order]))]
    # the kept candidates in their own camera frames
    rot_c, rot_s = np.cos(theta[order])[:, None], np.sin(theta[order])[:, None]
    b = base[order]
    cam = np.stack([b[..., 0] * rot_c - b[..., 2] * rot_s, b[..., 1], b[..., 0] * rot_s + b[..., 2] * rot_c], -1)
    return Fit(cand[order], theta[order], sc[order], res[order], cam,
               _weights(res[order], opts.temperature))


def refit_scale(fit: Fit, points: np.ndarray, visible: np.ndarray, on: str = "segments") -> float:
    """The weighted scale of the kept fits against other image points (turns kept)."""
    q, f, centre_fit = _fit_vectors(fit.joints, points, visible, on)
    # fit.joints are already in their camera frames: no further turn
    _, scale = _fit(q, f, np.zeros((len(q), 1)), centre_fit)
    return float(np.dot(fit.weights, scale[:, 0]))
