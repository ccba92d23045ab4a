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

A figure's joint confidence (CONTRACT §3) weighs each compared vector in the least
squares by the confidence of its less sure end (fit_on="segments", the default).

How well the best candidate fits also says how far to trust the kept ones: where the library
has nothing like the figure, the references' leans are spread wider (spread_factor) when the
person's lengths are weighed against them (core.proportions).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .body import GIRDLE_JOINTS, JOINT_INDEX as J, SEGMENT_CHILD, SEGMENT_PARENT, pitch_rotation, rebuild, view_angle


@dataclass(frozen=True)
class RerankOptions:
    pool: int = 4096              # table candidates fitted
    turn_deg: float = 30.0        # +- range of the continuous turn around the root direction
    turn_steps: int = 7           # grid over that range (then refined by a parabola)
    turn_polish: int = 6          # further parabola steps for the kept fits
    keep: int = 32                # best fits kept as references
    temperature: float = 0.5      # weight = exp(-(r - r_best) / (temperature * r_best))
    fit_on: str = "segments"      # compare "segments" (each counts once) or "joints" (shift free)
    scale: str = "fit"            # s from the fits' scales ("fit") or from the torso's beta_1 ("torso")
    spread_growth: float = 1.0    # the references' spread of leans, for the person's lengths, widens as
                                  # (r / good_residual)^this (0: never)
    good_residual: float = 0.02   # ... past this best relative residual r
    spread_cap: float = 5.0       # ... to at most this many times its width


@dataclass
class Fit:
    postures: np.ndarray          # (K,) library numbers, best fit first
    theta: np.ndarray             # (K,) camera angle of each (radians, CONTRACT §2)
    scale: np.ndarray             # (K,) pixels per unit
    residual: np.ndarray          # (K,) relative 2D residual
    joints: np.ndarray            # (K, 14, 3) the candidates in the camera frame, figure's lengths
    weights: np.ndarray           # (K,) sum to 1
    near: np.ndarray | None = None  # the library numbers best on the turn grid (8 x keep), best first


def spread_factor(fit: Fit | None, opts: RerankOptions) -> float:
    """How many times wider the references' spread of leans is for this figure (core.proportions'
    reference_spread): 1 where the best fit's relative residual r is good, else
    (r / good_residual)^spread_growth, capped. A figure the library fits badly has references that
    tell its lengths less well (on DEV the error doubles from the best quarter of fits to the worst)."""
    if fit is None or not opts.spread_growth or not len(fit.residual):
        return 1.0
    ratio = max(float(fit.residual[0]) / opts.good_residual, 1.0)
    return float(min(ratio ** opts.spread_growth, opts.spread_cap))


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
    """Relative residual and scale of each candidate's fit at turns thetas, (T, 1) for the same
    T turns of all n candidates or (T, n) for each its own: both (T, n), candidates innermost
    (numpy is slow on short inner loops). Moments seen by a pitched camera (_pitched's) have two
    more terms, linear in (cos, sin)."""
    c, s = np.cos(thetas).astype(moments[0].dtype), np.sin(thetas).astype(moments[0].dtype)
    if len(moments) == 8:
        a_x, a_z, a_y, s_xx, s_xz, s_zz, s_yy, total = moments
        cross = np.maximum(a_x * c - a_z * s + a_y, 0)
        norm = s_xx * (c * c) - 2 * s_xz * (c * s) + s_zz * (s * s) + s_yy
    else:
        a_c, a_s, a_0, n_cc, n_cs, n_ss, n_0, total, n_c, n_s = moments
        cross = np.maximum(a_c * c + a_s * s + a_0, 0)
        norm = n_cc * (c * c) + n_cs * (c * s) + n_ss * (s * s) + n_0 + n_c * c + n_s * s
    scale = cross / np.maximum(norm, 1e-12)
    return (total - scale * cross) / np.maximum(total, 1e-12), scale


def pitched_residuals(vectors: np.ndarray, figure: np.ndarray, weight: np.ndarray, turns: np.ndarray,
                      pitches: np.ndarray) -> np.ndarray:
    """The relative residuals (K, T, P) of vectors (K, V, 3) in a level camera's frame, turned further
    by each of `turns`, seen by a camera pitched by each of `pitches` (radians) at their best scale,
    against the figure's vectors (V, 2) weighed by `weight` (V,): the re-ranking's fit (_fit), from
    the same sums."""
    root = np.sqrt(weight)[:, None]
    q, f = vectors * root, figure * root
    level = _moments(q, f, False)
    x, y, z = q[..., 0], q[..., 1], q[..., 2]
    extra = x @ f[:, 1], z @ f[:, 1], (x * y).sum(1), (y * z).sum(1)
    return np.stack([_fit(_pitched(level, *extra, p), turns[:, None])[0] for p in pitches], -1).transpose(1, 0, 2)


FIT_PAIRS = [(J[a], J[b]) for a, b in GIRDLE_JOINTS] + list(zip(SEGMENT_PARENT.tolist(), SEGMENT_CHILD.tolist()))


def _seen(visible):
    """Which of FIT_PAIRS the figure shows: both ends visible."""
    return np.array([visible[a] and visible[b] for a, b in FIT_PAIRS])


def _pairs(visible):
    """The visible segment and girdle vectors of FIT_PAIRS: (parents, children)."""
    return np.array(FIT_PAIRS)[_seen(visible)].T


def seen_vectors(points: np.ndarray, visible: np.ndarray, confidence=None):
    """The figure's FIT_PAIRS with both ends visible: (parents, children), their image vectors (V, 2)
    and their confidences (V,)."""
    a, b = _pairs(visible)
    return (a, b), points[b] - points[a], pair_confidence(confidence)[_seen(visible)]


def pair_confidence(confidence) -> np.ndarray:
    """Each of FIT_PAIRS as sure as its less sure joint (confidence (14,), None: all 1)."""
    if confidence is None:
        return np.ones(len(FIT_PAIRS))
    a, b = np.array(FIT_PAIRS).T
    return np.minimum(confidence[a], confidence[b])


def _basis_moments(library, cand, lengths, girdle_scale, points, visible, confidence=None, shared=None,
                   pitch=0.0):
    """_moments of the segment and girdle vectors (no shift), straight from the gathered fit
    basis: each sum is a product with a 13-vector that holds the figure's vectors and lengths
    (0 for a pair not seen), so no per-candidate vectors are formed. float32, as the basis.
    A pair's terms are weighed by its confidence c: sum c |s R q - f|^2. shared: a dict that
    keeps the gathered basis and the squares' sums (no figure's vectors in them) for figures with
    the same candidates and weights (a shot's neighbouring frames). A camera pitched by `pitch`
    radians needs four sums more (_pitched), two of them shared as the squares are."""
    seen = _seen(visible)
    a, b = np.array(FIT_PAIRS).T
    c = pair_confidence(confidence)
    f = np.where(seen[:, None], points[b] - points[a], 0.0)
    w = np.where(seen, np.concatenate([np.full(len(GIRDLE_JOINTS), girdle_scale), lengths]), 0.0)
    w2 = (c * (w * w)).astype(np.float32)
    key = None if shared is None else (cand.tobytes(), w2.tobytes(), pitch != 0.0)
    found = None if shared is None else shared.get(key)
    if found is None:
        g = np.take(library.fit_basis, cand, axis=0)              # (n, 13, 3)
        square = np.zeros((len(FIT_PAIRS), 3, 3), dtype=np.float32)   # -> |x|^2, |y|^2, |z|^2
        square[:, 0, 0], square[:, 1, 1], square[:, 2, 2] = w2, w2, w2
        s_xx, s_yy, s_zz = square.reshape(-1, 3).T @ (g * g).reshape(len(cand), -1).T
        found = g, s_xx, s_yy, s_zz, (g[..., 0] * g[..., 2]) @ w2
        if pitch != 0.0:
            found += ((g[..., 0] * g[..., 1]) @ w2, (g[..., 1] * g[..., 2]) @ w2)
        if shared is not None:
            shared[key] = found
    g, s_xx, s_yy, s_zz, s_xz = found[:5]
    linear = np.zeros((len(FIT_PAIRS), 3, 3), dtype=np.float32)   # -> x . f_u, z . f_u, y . f_v
    cw = c * w
    linear[:, 0, 0], linear[:, 2, 1], linear[:, 1, 2] = cw * f[:, 0], cw * f[:, 0], cw * f[:, 1]
    a_x, a_z, a_y = linear.reshape(-1, 3).T @ g.reshape(len(cand), -1).T      # rows: contiguous
    level = a_x, a_z, a_y, s_xx, s_xz, s_zz, s_yy, float((c[:, None] * f ** 2).sum())
    if pitch == 0.0:
        return level
    v = (cw * f[:, 1]).astype(np.float32)
    return _pitched(level, g[..., 0] @ v, g[..., 2] @ v, *found[5:], pitch)


def _pitched(level, b_x, b_z, s_xy, s_yz, pitch):
    """The moments as a camera pitched by `pitch` sees the turned candidates: image v = cos(p) y -
    sin(p) (x sin + z cos), so cross and norm gain terms in the sums b_x = x . f_v, b_z = z . f_v,
    s_xy and s_yz, folded here once into coefficients of cos, sin and their products."""
    a_x, a_z, a_y, s_xx, s_xz, s_zz, s_yy, total = level
    cp, sp = float(np.cos(pitch)), float(np.sin(pitch))       # Python floats keep float32 sums float32
    return (a_x - sp * b_z, -a_z - sp * b_x, cp * a_y,
            s_xx + sp * sp * s_zz, 2 * (sp * sp - 1) * s_xz, s_zz + sp * sp * s_xx, cp * cp * s_yy, total,
            -2 * cp * sp * s_yz, -2 * cp * sp * s_xy)


def _vectors(library, cand, lengths, girdle_scale, points, visible):
    """For fit_on="joints": the candidates rebuilt with the figure's lengths and the figure's
    visible joints (both compared with a free shift)."""
    base = rebuild(library.joints[cand], library.unit_vectors[cand].astype(np.float64), lengths,
                   np.full(len(cand), girdle_scale))
    return base[:, visible], points[visible]


def _parabola(r0, r1, r2):
    """The vertex offset, in steps, of the parabola through three equally spaced values (0 if flat)."""
    denom = r0 - 2 * r1 + r2
    safe = np.where(denom > 1e-18, denom, 1.0)
    return np.clip(np.where(denom > 1e-18, 0.5 * (r0 - r2) / safe, 0.0), -1, 1)


def _best(residual, cand, keep):
    """Positions of the `keep` smallest residuals, smallest first, ties to the lower posture number."""
    if len(residual) > 4 * keep:
        cut = residual[np.argpartition(residual, keep - 1)[:keep]].max()
        near = np.flatnonzero(residual <= cut)
    else:
        near = np.arange(len(residual))
    return near[np.lexsort((cand[near], residual[near]))][:keep]


def rerank(library, candidates: np.ndarray, points: np.ndarray, visible: np.ndarray, k: int,
           lengths: np.ndarray, girdle_scale: float, opts: RerankOptions = RerankOptions(),
           confidence=None, pitch: float = 0.0) -> Fit:
    """Fit every candidate to the figure's image-plane points (14, 2) and rank them by residual;
    confidence (14,) weighs the joints' vectors (None: all 1). pitch: the camera's, in radians
    (core.pitch; fit_on="segments" only), which the fits are seen by and the joints turned to."""
    return rerank_figures(library, [(candidates, points, visible, k, lengths, girdle_scale, confidence, pitch)],
                          opts)[0]


def rerank_figures(library, figures: list, opts: RerankOptions = RerankOptions()) -> list:
    """rerank() of several figures, each (candidates, points, visible, k, lengths, girdle_scale,
    confidence[, pitch]): the same Fits, with the kept fits of all of them polished and rebuilt
    together (numpy is slow on short arrays)."""
    shared = {}
    pitch = [float(figure[7]) if len(figure) > 7 else 0.0 for figure in figures]
    turned = [_turned(library, *figure[:6], opts, figure[6], shared, p) for figure, p in zip(figures, pitch)]
    nears, turned = [x[3] for x in turned], [x[:3] for x in turned]
    if len({len(moments) for _, moments, _ in turned}) > 1:     # level and pitched together: all pitched
        turned = [(p, m if len(m) > 8 else _pitched(m, *(np.zeros(len(p)),) * 4, 0.0), t) for p, m, t in turned]
    postures = np.concatenate([p for p, _, _ in turned])          # each figure's kept, one after another
    spans = np.diff(np.cumsum([0] + [len(p) for p, _, _ in turned]))
    figure_of = np.repeat(np.arange(len(figures)), spans)
    kept = tuple(np.concatenate(m) for m in zip(*(moments for _, moments, _ in turned)))
    t = np.concatenate([theta for _, _, (theta, _) in turned])
    h = np.concatenate([np.full(len(theta), step / 2) for _, _, (theta, step) in turned])
    # the kept ones: a few more parabola steps on shrinking brackets make the turn exact
    for _ in range(opts.turn_polish):
        r = _fit(kept, t + np.stack([-h, np.zeros(len(h)), h]))[0]
        t = t + _parabola(r[0], r[1], r[2]) * h
        h /= 4
    res, sc = (a[0] for a in _fit(kept, t[None]))
    rows = np.lexsort((postures, res, figure_of))              # each figure's by residual, ties to the lower number
    postures, figure_of, t, res, sc = postures[rows], figure_of[rows], t[rows], res[rows], sc[rows]
    # the kept candidates, rebuilt with the figure's lengths, in their own camera frames
    girdle = np.array([float(f[5]) for f in figures])[figure_of]
    b = np.empty((len(postures), 14, 3))
    by_lengths = {}
    for n, figure in enumerate(figures):
        by_lengths.setdefault(np.asarray(figure[4], dtype=np.float64).tobytes(), []).append(n)
    for lengths, members in by_lengths.items():
        mine = np.isin(figure_of, members)
        b[mine] = rebuild(library.joints[postures[mine]], library.unit_vectors[postures[mine]].astype(np.float64),
                          np.frombuffer(lengths), girdle[mine])
    rot_c, rot_s = np.cos(t)[:, None], np.sin(t)[:, None]
    cam = np.stack([b[..., 0] * rot_c - b[..., 2] * rot_s, b[..., 1], b[..., 0] * rot_s + b[..., 2] * rot_c], -1)
    for f, p in enumerate(pitch):       # and seen by a pitched camera (core.pitch.turned)
        if p:
            cam[figure_of == f] = cam[figure_of == f] @ pitch_rotation(p).T
    return [Fit(postures[n], t[n], sc[n], res[n], cam[n], _weights(res[n], opts.temperature), near)
            for n, near in zip((figure_of == f for f in range(len(figures))), nears)]


def _turned(library, candidates, points, visible, k, lengths, girdle_scale, opts: RerankOptions, confidence,
            shared=None, pitch=0.0):
    """A figure's fits on the turn grid, refined by a parabola: the `keep` best (their postures,
    their moments in float64, (their turns, the grid's step)), and the 8 x keep best on the grid
    (their postures, best first). shared, pitch: as _basis_moments'."""
    cand = np.asarray(candidates[: opts.pool])
    if opts.fit_on == "joints":
        moments = _moments(*_vectors(library, cand, lengths, girdle_scale, points, visible), True)
    else:
        moments = _basis_moments(library, cand, lengths, girdle_scale, points, visible, confidence, shared, pitch)
    half = np.radians(opts.turn_deg)
    thetas = view_angle(k) + np.linspace(-half, half, opts.turn_steps)
    residual, _ = _fit(moments, thetas[:, None])                 # (T, n)
    # the best on the grid (a margin of 8 x keep), their turns refined by a parabola through the
    # best grid point and its neighbours, then the best `keep` of those
    near = _best(residual.min(0), cand, 8 * opts.keep)
    step, grid = thetas[1] - thetas[0], residual[:, near]
    i = np.clip(grid.argmin(0), 1, opts.turn_steps - 2)
    columns = np.arange(len(near))
    theta = thetas[i] + _parabola(*(grid[i + d, columns] for d in (-1, 0, 1))) * step
    near_moments = tuple(m[near] if isinstance(m, np.ndarray) else m for m in moments)
    best = _best(_fit(near_moments, theta[None])[0][0], cand[near], opts.keep)
    order, theta = near[best], theta[best]
    kept = tuple(m[order].astype(np.float64) if isinstance(m, np.ndarray) else np.full(len(order), m)
                 for m in moments)
    return cand[order], kept, (theta, step), cand[near]


def refit_scale(fit: Fit, points: np.ndarray, visible: np.ndarray, on: str = "segments", confidence=None) -> float:
    """The weighted scale of the kept fits against other image points (turns kept); confidence as
    rerank's (the vectors scaled by its square root: a weighted least squares)."""
    if on == "joints":
        q, f, shift = fit.joints[:, visible], points[visible], True
    else:
        (a, b), f, c = seen_vectors(points, visible, confidence)
        root = np.sqrt(c)[:, None]
        q, f, shift = (fit.joints[:, b] - fit.joints[:, a]) * root, f * root, False
    # fit.joints are already in their camera frames: no further turn
    _, scale = _fit(_moments(q, f, shift), np.zeros((1, 1)))
    return float(np.dot(fit.weights, scale[0]))


def lead(fit: Fit, row: int, own: Fit | None = None) -> Fit:
    """The same references with `row` leading: it and the best fit swap places, so it is the pivotal
    posture and takes the best's weight; every other weight is kept. own: the fit of a posture
    outside the references, which first takes the place of the least-weighted one (row = the last)."""
    rows = [fit.postures, fit.theta, fit.scale, fit.residual, fit.joints]
    if own is not None:
        rows = [np.concatenate([a[:row], b[:1], a[row + 1:]])
                for a, b in zip(rows, (own.postures, own.theta, own.scale, own.residual, own.joints))]
    order = np.arange(len(fit.postures))
    order[[0, row]] = row, 0
    return Fit(*(a[order] for a in rows), fit.weights)
