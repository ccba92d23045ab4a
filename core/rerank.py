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
    pool: int = 4096              # table candidates fitted
    turn_deg: float = 30.0        # +- range of the continuous turn around the root direction
    turn_steps: int = 13          # grid over that range (then refined by a parabola)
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


def _moments(q, f, centre):
    """The sums that give the least-squares fit of the vectors q (n, V, 3), turned by any theta and
    projected, to the figure's f (V, 2): x_R = x cos - z sin is linear in (cos, sin), so the fit at
    every turn needs only these seven sums per candidate (and `centre` removes the shift)."""
    if centre:
        f = f - f.mean(0)
        q = q - q.mean(1, keepdims=True)
    x, y, z = q[..., 0], q[..., 1], q[..., 2]
    return (x @ f[:, 0], z @ f[:, 0], y @ f[:, 1], (x * x).sum(1), (x * z).sum(1), (z * z).sum(1),
            (y * y).sum(1), float((f ** 2).sum()))


def _fit(moments, thetas):
    """Relative residual and scale of each candidate's fit at turns thetas ((1, T) or (n, T))."""
    a_x, a_z, a_y, s_xx, s_xz, s_zz, s_yy, total = moments
    c, s = np.cos(thetas), np.sin(thetas)
    cross = a_x[:, None] * c - a_z[:, None] * s + a_y[:, None]
    norm = s_xx[:, None] * c * c - 2 * s_xz[:, None] * c * s + s_zz[:, None] * s * s + s_yy[:, None]
    cross = np.maximum(cross, 0)
    scale = cross / np.maximum(norm, 1e-12)
    return (total - scale * cross) / max(total, 1e-12), scale


FIT_PAIRS = [(J[a], J[b]) for a, b in GIRDLE_JOINTS] + list(zip(SEGMENT_PARENT.tolist(), SEGMENT_CHILD.tolist()))


def _pairs(visible):
    """The visible segment and girdle vectors: their columns in FIT_PAIRS, and (parents, children)."""
    columns = [i for i, (a, b) in enumerate(FIT_PAIRS) if visible[a] and visible[b]]
    return columns, np.array([FIT_PAIRS[i] for i in columns]).T


def _vectors(library, cand, lengths, girdle_scale, points, visible, on):
    """The candidates' compared vectors with the figure's lengths (n, V, 3), the figure's (V, 2), and
    whether the fit has a shift. Segment vectors need no rebuilt posture: unit vector x length."""
    if on == "joints":
        base = rebuild(library.joints[cand], library.unit_vectors[cand].astype(np.float64), lengths,
                       np.full(len(cand), girdle_scale))
        return base[:, visible], points[visible], True
    columns, (a, b) = _pairs(visible)     # library.fit_basis is in FIT_PAIRS order
    scale = np.concatenate([np.full(len(GIRDLE_JOINTS), girdle_scale), lengths])[columns]
    return library.fit_basis[cand][:, columns] * scale[:, None], points[b] - points[a], False


def _parabola(r0, r1, r2):
    """The vertex offset, in steps, of the parabola through three equally spaced values (0 if flat)."""
    denom = r0 - 2 * r1 + r2
    safe = np.where(denom > 1e-18, denom, 1.0)
    return np.clip(np.where(denom > 1e-18, 0.5 * (r0 - r2) / safe, 0.0), -1, 1)


def rerank(library, candidates: np.ndarray, points: np.ndarray, visible: np.ndarray, k: int,
           lengths: np.ndarray, girdle_scale: float, opts: RerankOptions = RerankOptions()) -> Fit:
    """Fit every candidate to the figure's image-plane points (14, 2) and rank them by residual."""
    cand = np.asarray(candidates[: opts.pool])
    q, f, shift = _vectors(library, cand, lengths, girdle_scale, points, visible, opts.fit_on)
    moments = _moments(q, f, shift)
    half = np.radians(opts.turn_deg)
    thetas = view_angle(k) + np.linspace(-half, half, opts.turn_steps)
    residual, _ = _fit(moments, thetas[None, :])
    # refine each candidate's turn by a parabola through its best grid point and their neighbours
    step = thetas[1] - thetas[0]
    i = np.clip(residual.argmin(1), 1, opts.turn_steps - 2)
    rows = np.arange(len(cand))
    theta = thetas[i] + _parabola(*(residual[rows, i + d] for d in (-1, 0, 1))) * step
    res, sc = (a[:, 0] for a in _fit(moments, theta[:, None]))
    order = np.lexsort((cand, res))[: opts.keep]
    # the kept ones: a few more parabola steps on shrinking brackets make the turn exact
    kept = tuple(m[order] if isinstance(m, np.ndarray) else m for m in moments)
    t, h = theta[order], step / 2
    for _ in range(opts.turn_polish):
        r = _fit(kept, t[:, None] + np.array([-h, 0.0, h]))[0]
        t = t + _parabola(r[:, 0], r[:, 1], r[:, 2]) * h
        h /= 4
    res_k, sc_k = (a[:, 0] for a in _fit(kept, t[:, None]))
    again = np.lexsort((cand[order], res_k))
    order, t, res_k, sc_k = order[again], t[again], res_k[again], sc_k[again]
    # the kept candidates, rebuilt with the figure's lengths, in their own camera frames
    b = rebuild(library.joints[cand[order]], library.unit_vectors[cand[order]].astype(np.float64), lengths,
                np.full(len(order), girdle_scale))
    rot_c, rot_s = np.cos(t)[:, None], np.sin(t)[:, None]
    cam = np.stack([b[..., 0] * rot_c - b[..., 2] * rot_s, b[..., 1], b[..., 0] * rot_s + b[..., 2] * rot_c], -1)
    return Fit(cand[order], t, sc_k, res_k, cam, _weights(res_k, opts.temperature))


def refit_scale(fit: Fit, points: np.ndarray, visible: np.ndarray, on: str = "segments") -> float:
    """The weighted scale of the kept fits against other image points (turns kept)."""
    if on == "joints":
        q, f, shift = fit.joints[:, visible], points[visible], True
    else:
        _, (a, b) = _pairs(visible)
        q, f, shift = fit.joints[:, b] - fit.joints[:, a], points[b] - points[a], False
    # fit.joints are already in their camera frames: no further turn
    _, scale = _fit(_moments(q, f, shift), np.zeros((len(q), 1)))
    return float(np.dot(fit.weights, scale[:, 0]))
