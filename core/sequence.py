"""A shot: the figures of one person seen by one camera, frame after frame (CONTRACT §6,
reconstruct-sequence). Temporal coherence is beyond the paper, which treats each image alone.

The interface (callers: core.cli, core.evaluate's sequence protocol, the Blender add-on):

    solve_shot(figures, library, ...)     a generator: yields (done, total) as it goes, so that a
                                          caller can show progress or stop (a Blender modal
                                          operator steps it); returns the frames' outcomes
    reconstruct_sequence(figures, ...)    runs solve_shot to the end

An outcome per figure, in the figures' order: a core.reconstruct.Result, or a str (why that frame
has none: a skipped frame, bad markers; "internal error: ..." for a failure of ours). A figure
given as a str is a frame whose file could not be read (its message is passed through).

Sequence mode solves the shot in three passes over its frames:

1. frames spread over the shot (SequenceOptions.length_frames of them) as `reconstruct` does, to
   the pivotal step: each one's estimate of the person's lengths (core.proportions) and its scale
   (the re-ranked fits');
2. every frame with ONE set of segment lengths for the shot (shot_lengths: each segment's median
   share of the standing height over those frames, never shorter than a high percentile of its
   image length over the scale, which bounds it from below) and one root direction track
   (root_direction_track: the figures' own, and for "auto" the best path over the eight views,
   a change of view costing in proportion to the turn);
3. the depth signs as a best path over the frames (depth_sign_track, Viterbi, per segment): a
   frame's cost of a sign is how badly it fits the frame's references (the re-ranked candidates
   core.physical weighs, with its spread), the joint limits, and a detector's 3D guess where the
   figure has one (core.physical.detector_pull); changing sign between two frames
   costs in proportion to the segment's depth there, so a segment flips where it passes near flat,
   as a real one does, and not where one frame's references disagree, plus a little for any change
   (reconstructed segments look flat far more often than they are). A segment whose sign the
   path changes keeps its lean, mirrored in depth, as core.physical forces a sign (with_signs).

A frame is solved by reconstruct()'s own steps (_tables, _pivots, _solved: reconstruct's result),
which keep what is reused rather than computed again (issue 10's throughput): the tables'
shortlist (the lengths do not change it), which a frame of pass 2 takes from a frame within
SequenceOptions.pool_reach at the same root direction (2 frames cost no accuracy on DEV: the
re-ranking, not the tables, orders the candidates); the references (the sign path's). Frames
are re-ranked together (_pivots, core.rerank.rerank_figures: the same fits), pass 1's all at once,
pass 2's _TOGETHER at a time.

Then the postures become rotations of one skeleton (core.skeleton: the shot's lengths, one shape
of the girdles), smoothed over neighbouring frames by a Gaussian of SequenceOptions.smoothing
frames (rotations and directions, never positions, so bone lengths stay), and feet go on the
shot's one floor where asked (shot_floor; core.environmental chooses the contact per frame).
Parameters were chosen on the DEV split's clips (benchmarks/splits.py) with the sequence protocol
(core.sequence_protocol).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from statistics import NormalDist

import numpy as np

from . import environmental, pitch as camera_tilt
from .body import (GIRDLE_JOINTS, JOINT_INDEX as J, N_VIEWS, SEGMENT_CHILD, SEGMENT_NAMES, SEGMENT_PARENT,
                   pixels_to_plane)
from .errors import BadInput
from .figure import Figure
from .limits import segment_within_limits
from .physical import detector_pull
from .proportions import GROUP_OF, estimate, standing_height
from .reconstruct import (Options, Pivot, Result, Solve, _check, _fitted_pivot, _result, _Solved, detector_guess,
                          figure_angles, given_pitch, marker_length_noise, pitch_evidence, pivotal_posture,
                          proportions_options, reconstruct, retrieve_candidates, rounded_pitch, seen_with_confidence,
                          segment_lengths_for)
from .rerank import refit_scale, rerank_figures
from .retrieval import retrieve
from .skeleton import Skeleton, smooth

SKIPPED = "skipped: the frame has no markers"
INTERNAL = "internal error"
_TOGETHER = 16      # pass 2's frames re-ranked together (a caller's progress and cancel wait for them)


@dataclass(frozen=True)
class SequenceOptions:
    """How a shot is solved."""
    per_frame: bool = False         # True: every frame on its own, as `reconstruct` does
    smoothing: float = 1.5          # Gaussian of the rotations' smoothing, in frames (0: none)
    length_frames: int = 24         # frames (spread over the shot) whose own estimates give its lengths
    length_percentile: float = 90.0  # a segment is at least this percentile of its image length / scale
    sign_switch: float = 60.0       # cost of a depth sign change, x the segment's depth share |z| / l there
    sign_change: float = 1.0        # ... plus this for any change (a flat frame does not make it free)
    sign_limits: float = 3.0        # cost of a depth sign that breaks the segment's joint limit
    view_switch: float = 3.0        # "auto" root direction: cost of a change, per 45 degrees (table score units)
    perspective_depths: bool = False  # each frame's depths seen by their own perspective (core.physical);
                                      # off: the sign path mirrors a depth, as if both signs saw it alike
    pool_reach: int = 2             # a frame re-ranks the shortlist of a frame this near (same view), if any


def _failure(exc: Exception) -> str:
    return " ".join(f"{INTERNAL}: {exc.__class__.__name__}: {exc}".split())


def _solve_one(solve, *args, **kwargs):
    """A frame's solve(...), or the str saying why it has none (a bad figure, or our failure)."""
    try:
        return solve(*args, **kwargs)
    except BadInput as exc:
        return exc.problem
    except Exception as exc:    # a bug of ours: that frame's failure, the shot goes on
        return _failure(exc)


def _finite(result: Result):
    if not (np.isfinite(result.joints3d).all() and np.isfinite(result.scale)):
        return f"{INTERNAL}: the reconstruction is not finite"
    return result


@dataclass
class _Pivotal:
    """A frame up to its pivotal step, as reconstruct() solves it (core.reconstruct)."""
    fig: Figure                 # with its joints of confidence 0 hidden
    plane: np.ndarray
    alpha: np.ndarray
    voting: np.ndarray
    root_direction: int
    pool: np.ndarray            # the candidates re-ranked (the tables' shortlist at that root direction)
    timings_ms: dict            # "tables", then "retrieve" (to the pivotal posture), as reconstruct's
    pivot: Pivot | None = None
    pitch_deg: float = 0.0      # the camera's pitch the fits are seen by (known: core.reconstruct.given_pitch)


@dataclass
class _Frame:
    """A frame solved in sequence mode, with what the sign track reuses of its solve."""
    result: Result
    references: np.ndarray      # (K, 14, 3) the postures its depths were weighed with
    weights: np.ndarray         # (K,) ... as core.physical weighed them (a detector's guess heard)
    detected: tuple | None = None   # a detector's 3D guess as core.physical heard it, or None


def _tables(fig: Figure, library, pool=None, *, top_k: int, options: Options) -> _Pivotal:
    """reconstruct()'s steps to the pivotal one; pool: the candidates to re-rank at the figure's
    root direction (None: the tables' shortlist)."""
    _check(library, None, None)
    fig = seen_with_confidence(fig)
    t0 = time.perf_counter()
    plane, alpha, voting = figure_angles(fig)
    if pool is None:
        k, pool = retrieve_candidates(fig, library, alpha, voting, top_k, options)
    else:
        k = fig.root_direction
    return _Pivotal(fig, plane, alpha, voting, k, pool, {"tables": (time.perf_counter() - t0) * 1e3},
                    pitch_deg=given_pitch(fig, options) or 0.0)


def _pivot(first: _Pivotal, library, *, top_k: int, options: Options) -> _Pivotal:
    """reconstruct()'s pivotal step for a frame of _tables'."""
    t0 = time.perf_counter()
    first.pivot = pivotal_posture(first.fig, library, first.plane, first.root_direction, first.pool, top_k, options,
                                  np.radians(first.pitch_deg))
    first.timings_ms["retrieve"] = first.timings_ms["tables"] + (time.perf_counter() - t0) * 1e3
    return first


def _pivots(firsts: list, library, *, top_k: int, options: Options) -> list:
    """_pivot() of several frames (_tables' outcomes), each a _Pivotal or the str saying why it has
    none, with the re-ranking's rounds (core.reconstruct._fitted_references': the fits, then the
    lengths estimated with them and the kept fits again at those) done for all of them together
    (core.rerank.rerank_figures, the same fits)."""
    if options.rerank is None:
        return [first if isinstance(first, str) else _solve_one(_pivot, first, library, top_k=top_k, options=options)
                for first in firsts]
    t0 = time.perf_counter()
    rr = options.rerank
    rows = [[first, *segment_lengths_for(first.fig, library.segment_lengths[int(first.pool[0])], options.proportions)]
            for first in firsts if isinstance(first, _Pivotal)]
    try:
        fits = _rerank_rows(library, rows, [first.pool for first, *_ in rows], [rr] * len(rows))
        for _ in range(0 if options.proportions is None else options.proportions.rounds):
            again = [n for n, (_, _, _, known) in enumerate(rows) if not known.all()]
            for n in again:
                (first, lengths, _, known), fit = rows[n], fits[n]
                plane, fig = first.plane, first.fig
                scale = refit_scale(fit, plane, fig.visible, rr.fit_on, fig.confidence)
                rows[n][1] = estimate(plane, fig.visible, lengths, known, scale, fit.joints, fit.weights,
                                      fig.person_height is not None, proportions_options(fit, options, fig),
                                      fig.confidence, detector_guess(fig, options, plane))
            refits = _rerank_rows(library, [rows[n] for n in again], [fits[n].postures for n in again],
                                  [replace(rr, keep=len(fits[n].postures)) for n in again])
            for n, fit in zip(again, refits):
                fits[n] = fit
    except Exception:               # a bug of ours: each frame on its own, to fail alone
        return [first if isinstance(first, str) else _solve_one(_pivot, first, library, top_k=top_k, options=options)
                for first in firsts]
    share = (time.perf_counter() - t0) * 1e3 / max(len(rows), 1)
    for (first, lengths, girdle_scale, _), fit in zip(rows, fits):
        first.pivot = _fitted_pivot(first.root_direction, fit.postures[:top_k].tolist(), int(first.pool[0]), lengths,
                                    girdle_scale, fit, options, np.radians(first.pitch_deg))
        first.timings_ms["retrieve"] = first.timings_ms["tables"] + share
    return firsts


def _rerank_rows(library, rows: list, candidates: list, opts: list) -> list:
    """The Fits of _pivots' rows [first, lengths, girdle scale, known] with these candidates and
    options, one rerank_figures per distinct options."""
    fits = [None] * len(rows)
    for o in set(opts):
        mine = [n for n, x in enumerate(opts) if x == o]
        together = rerank_figures(library, [(candidates[n], rows[n][0].plane, rows[n][0].fig.visible,
                                             rows[n][0].root_direction, rows[n][1], rows[n][2],
                                             rows[n][0].fig.confidence, np.radians(rows[n][0].pitch_deg))
                                            for n in mine], o)
        for n, fit in zip(mine, together):
            fits[n] = fit
    return fits


def _solved(first: _Pivotal, library, *, feet_on_floor, options: Options) -> _Frame:
    """reconstruct()'s steps after the pivotal one."""
    fig, pivot = first.fig, first.pivot
    solve = Solve(first.root_direction, pivot.proportions,
                  () if pivot.fit is None else tuple(pivot.fit.postures.tolist()), pivot.pivotal, {}, first.pitch_deg)
    t1 = time.perf_counter()
    solved = _Solved(fig, first.plane, pivot, fig.feet_on_floor if feet_on_floor is None else feet_on_floor,
                     options, first.pitch_deg)
    joints, floor = solved.final({})
    timings = {**first.timings_ms, "reconstruct": (time.perf_counter() - t1) * 1e3}
    phys = solved.physical({})
    result = _finite(_result(fig, library, first.alpha, first.voting, pivot, solve, phys, joints,
                             floor, [], timings, options))
    if isinstance(result, str):
        return result
    return _Frame(result, pivot.joints[None] if pivot.fit is None else pivot.fit.joints, phys.weights, phys.detected)


def _sized(first, library, *, feet_on_floor, options: Options):
    """Pass 1's frame from its pivotal step (a _Pivotal, which estimates the person's lengths, or the
    str saying why it has none): (it, its scale s), or the str. s is the fits' (undoing the
    perspective refits it, within about a percent), or where they see no size the whole solve's."""
    if isinstance(first, str) or first.pivot.scale is not None:
        return first if isinstance(first, str) else (first, first.pivot.scale)
    whole = _solve_one(_solved, first, library, feet_on_floor=feet_on_floor, options=options)
    return whole if isinstance(whole, str) else (first, whole.result.scale)


def solve_shot(figures, library, *, top_k: int = 10, feet_on_floor: bool | None = None,
               options: Options = Options(), sequence: SequenceOptions = SequenceOptions()):
    figures = list(figures)
    outcomes = [fig if isinstance(fig, str) else SKIPPED if fig.skip else None for fig in figures]
    valid = [i for i, o in enumerate(outcomes) if o is None]
    if sequence.per_frame:
        for step, i in enumerate(valid):
            outcomes[i] = _solve_one(reconstruct, figures[i], library, top_k=top_k, feet_on_floor=feet_on_floor,
                                     options=options)
            if isinstance(outcomes[i], Result):
                outcomes[i] = _finite(outcomes[i])
            yield step + 1, len(valid)
        return outcomes
    options = replace(options, physical=replace(options.physical, perspective_depths=sequence.perspective_depths))
    # pass 1 on frames spread over the shot (the person's lengths need no more), re-ranked together;
    # should they all fail, on the others one at a time until one does not
    every = max(1, -(-len(valid) // sequence.length_frames))
    sample = valid[::every]
    rest = sorted(set(valid) - set(sample))
    total = len(sample) + 2 * len(valid)
    first = {}
    for batch in [sample] + [[i] for i in rest]:
        if first:
            break
        firsts = [_solve_one(_tables, figures[i], library, top_k=top_k, options=options) for i in batch]
        for step, (i, pivotal) in enumerate(zip(batch, _pivots(firsts, library, top_k=top_k, options=options))):
            sized = _sized(pivotal, library, feet_on_floor=feet_on_floor, options=options)
            if isinstance(sized, str):
                outcomes[i] = sized            # bad markers stay bad
            else:
                first[i] = sized
            yield (step + 1 if batch is sample else len(sample)), total
    if not first:
        return outcomes
    good = [i for i in valid if outcomes[i] is None]

    lengths = shot_lengths([figures[i] for i in first], np.array([p.pivot.lengths for p, _ in first.values()]),
                           np.array([s for _, s in first.values()]), sequence.length_percentile)
    options = shot_pitch([p for p, _ in first.values()], options)
    views = root_direction_track(figures, good, library, options, sequence.view_switch)
    named = dict(zip(SEGMENT_NAMES, map(float, lengths)))
    shot = {i: replace(figures[i], segment_lengths=named, root_direction=views[i]) for i in good}
    # the frames whose own shortlist is known (the lengths do not change it), by their root direction
    shortlists = {(i, p.root_direction): p.pool for i, (p, _) in first.items()}
    solved = {}
    for start in range(0, len(good), _TOGETHER):                        # pass 2
        firsts = []
        for i in good[start:start + _TOGETHER]:
            near = [j for j in range(i - sequence.pool_reach, i + sequence.pool_reach + 1)
                    if (j, views[i]) in shortlists]
            pool = shortlists[min(near, key=lambda j: abs(j - i)), views[i]] if near else None
            firsts.append(_solve_one(_tables, shot[i], library, pool, top_k=top_k, options=options))
            if pool is None and isinstance(firsts[-1], _Pivotal):
                shortlists[i, views[i]] = firsts[-1].pool
        for step, (i, first) in enumerate(zip(good[start:], _pivots(firsts, library, top_k=top_k, options=options)),
                                          start=start):
            solved[i] = first if isinstance(first, str) else \
                _solve_one(_solved, first, library, feet_on_floor=feet_on_floor, options=options)
            outcomes[i] = solved[i].result if isinstance(solved[i], _Frame) else solved[i]
            yield len(sample) + step + 1, total
    good = [i for i in good if isinstance(outcomes[i], Result)]
    if not good:
        return outcomes
    signs = depth_sign_track([solved[i] for i in good], options, sequence)
    for step, (i, forced) in enumerate(zip(good, signs)):              # pass 3
        outcomes[i] = with_signs(outcomes[i], forced)
        yield len(sample) + len(valid) + step + 1, total
    feet = [i for i in good if (figures[i].feet_on_floor if feet_on_floor is None else feet_on_floor)]
    for i, joints, floor in zip(good, *_one_body(outcomes, good, lengths, sequence.smoothing, feet, options)):
        z = joints[SEGMENT_CHILD, 2] - joints[SEGMENT_PARENT, 2]
        outcomes[i] = replace(outcomes[i], joints3d=joints, floor=floor,
                              depth_signs={s: int(np.sign(np.round(v, 12))) for s, v in zip(SEGMENT_NAMES, z)})
    return outcomes


def reconstruct_sequence(figures: list[Figure | str], library, *, progress=None, **kwargs) -> list:
    """Every frame's outcome (see the module's docstring); progress(done, total) as it goes."""
    steps = solve_shot(figures, library, **kwargs)
    while True:
        try:
            done, total = next(steps)
        except StopIteration as stop:
            return stop.value
        if progress is not None:
            progress(done, total)


# ---------------------------------------------------------------- the shot's person and views

def shot_pitch(firsts: list, options: Options) -> Options:
    """The options that see the whole shot by one camera pitch (core.pitch): one camera films the
    shot, so its pitch is one number, the most probable given the sample frames' evidence
    together (summed) under the prior once. Frames whose figure gives its pitch keep theirs."""
    if options.pitch is None or options.pitch.given_deg is not None:
        return options
    evidence = [e for e in (pitch_evidence(p.fig, p.plane, p.pivot, options) for p in firsts
                            if given_pitch(p.fig, options) is None) if e is not None]
    if not evidence:
        return options
    return replace(options, pitch=replace(options.pitch, given_deg=rounded_pitch(np.sum(evidence, 0), options)))


def shot_lengths(figures: list, own: np.ndarray, scales: np.ndarray, percentile: float = 90.0) -> np.ndarray:
    """One set of segment lengths (9,) for the person of a shot, from its frames' own estimates
    (F, 9) (core.proportions) at their scales s (F,).

    A frame's lengths vary in size with the frame's scale, so each segment's share of the standing
    height is taken (the median over the frames, both sides of a mirror pair together) at the
    median height. A segment seen at its full length in some frames shows it there: a high
    percentile (not the maximum, which the labelling noise biases) of its image length over the
    frame's scale bounds its length from below. Where a frame says how far off its markers are
    (marker_noise_px, a detector's: tens of pixels), its image lengths are first lowered by that
    percentile's share of their noise, sqrt(2) n: else the bound is the noise's, not the body's.
    Lengths the figures give are kept.
    """
    height = np.array([standing_height(l) for l in own])                         # (F,)
    size = float(np.median(height))
    share = own / height[:, None]
    points = np.array([pixels_to_plane(f.points) for f in figures])
    d = points[:, SEGMENT_CHILD] - points[:, SEGMENT_PARENT]
    noise = np.array([marker_length_noise(f) for f in figures])                    # (F,) px
    above = NormalDist().inv_cdf(percentile / 100.0) if 0.0 < percentile < 100.0 else 0.0
    image = (np.hypot(d[..., 0], d[..., 1]) - above * noise[:, None]) / scales[:, None] * (size / height)[:, None]
    out = np.empty(len(SEGMENT_NAMES))
    for g in np.unique(GROUP_OF):
        members = GROUP_OF == g
        out[members] = np.median(share[:, members]) * size
        seen = image[:, members][np.isfinite(image[:, members])]
        if len(seen):
            out[members] = max(out[members][0], float(np.percentile(seen, percentile)))
    given = [{n: f.segment_lengths[n] for n in SEGMENT_NAMES if n in f.segment_lengths} for f in figures]
    for j, name in enumerate(SEGMENT_NAMES):
        values = [g[name] for g in given if name in g]
        if len(values) == len(figures):
            out[j] = float(np.median(values))
    return out


def viterbi(unary: np.ndarray, transition: np.ndarray) -> np.ndarray:
    """The best path: unary (T, S) costs, transition (T - 1, S, S) costs [from, to]. Returns (T,)."""
    cost = unary[0].astype(np.float64)
    back = np.zeros(unary.shape, dtype=np.int64)
    for t in range(1, len(unary)):
        total = cost[:, None] + transition[t - 1]
        back[t] = np.argmin(total, axis=0)
        cost = total[back[t], np.arange(unary.shape[1])] + unary[t]
    path = np.empty(len(unary), dtype=np.int64)
    path[-1] = int(np.argmin(cost))
    for t in range(len(unary) - 1, 0, -1):
        path[t - 1] = back[t, path[t]]
    return path


def root_direction_track(figures: list, rows: list, library, options: Options, switch: float) -> list:
    """A root direction per figure: its own where it gives one; for "auto" figures the best path
    over the eight views, a view's cost its table score below the frame's best, a change between
    frames `switch` per 45 degrees (the figures that give one hold the path there). rows: the
    figures to solve, in order (the others keep theirs)."""
    views = [f.root_direction if isinstance(f, Figure) else None for f in figures]
    if "auto" not in [views[i] for i in rows]:
        return views
    unary = np.zeros((len(rows), N_VIEWS))
    for r, i in enumerate(rows):
        if views[i] == "auto":
            _, alpha, voting = figure_angles(figures[i])
            best = np.array([retrieve(library, alpha, voting, k, 1, options.retrieval).scores[0]
                             for k in range(1, N_VIEWS + 1)])
            unary[r] = best.max() - best
        else:
            unary[r] = np.where(np.arange(1, N_VIEWS + 1) == views[i], 0.0, np.inf)
    turn = np.abs(np.arange(N_VIEWS)[:, None] - np.arange(N_VIEWS)[None, :])
    step = switch * np.minimum(turn, N_VIEWS - turn)
    path = viterbi(unary, np.broadcast_to(step, (max(len(rows) - 1, 0), N_VIEWS, N_VIEWS)))
    for r, i in enumerate(rows):
        views[i] = int(path[r]) + 1
    return views


# ---------------------------------------------------------------- depth signs

def depth_sign_track(frames: list, options: Options, sequence: SequenceOptions) -> list:
    """Each frame's depth signs {segment: +1 or -1}, a best path per segment over the frames
    (see the module's docstring). frames: the _Frames with a posture, in order."""
    results = [f.result for f in frames]
    joints = np.array([r.joints3d for r in results])                              # (F, 14, 3)
    vec = joints[:, SEGMENT_CHILD] - joints[:, SEGMENT_PARENT]                    # (F, 9, 3)
    length = np.linalg.norm(vec, axis=-1)
    depth = np.abs(vec[..., 2])
    share = depth / np.where(length > 0, length, 1.0)
    spread = options.physical.reference_spread * length                           # as core.physical's
    unary = np.zeros((len(results), len(SEGMENT_NAMES), 2))                       # signs (+1, -1)
    for t, frame in enumerate(frames):
        refs, weights = frame.references, frame.weights
        z_ref = refs[:, SEGMENT_CHILD, 2] - refs[:, SEGMENT_PARENT, 2]             # (K, 9)
        for s, sign in enumerate((1.0, -1.0)):
            fit = np.exp(-(sign * depth[t] - z_ref) ** 2 / (2 * spread[t] ** 2)) * weights[:, None]
            unary[t, :, s] = -np.log(np.maximum(fit.sum(0), 1e-300))
            if frame.detected is not None:           # the detector's 3D guess, as core.physical weighs it
                unary[t, :, s] += detector_pull(sign * share[t], frame.detected, options.physical)
    for j, name in enumerate(SEGMENT_NAMES[1:], start=1):
        ok = []
        for sign in (1.0, -1.0):
            child = joints[:, SEGMENT_PARENT[j]] + vec[:, j] * [1.0, 1.0, 0.0]
            child[:, 2] += sign * depth[:, j]
            ok.append(segment_within_limits(joints, name, child))
        for s in range(2):
            unary[:, j, s] += sequence.sign_limits * (~ok[s] & ok[1 - s])
    paths = [sign_path(unary[:, j], share[:, j], sequence.sign_switch, sequence.sign_change)
             for j in range(len(SEGMENT_NAMES))]
    return [{name: int(paths[j][t]) for j, name in enumerate(SEGMENT_NAMES)} for t in range(len(results))]


def with_signs(result: Result, signs: dict) -> Result:
    """The result with those depth signs: each segment whose sign differs keeps its image direction
    and lean, mirrored in depth (as core.physical forces a sign), and what hangs from it follows."""
    joints = result.joints3d
    vec = joints[SEGMENT_CHILD] - joints[SEGMENT_PARENT]
    flip = np.array([result.depth_signs[n] not in (0, signs[n]) for n in SEGMENT_NAMES])
    if not flip.any():
        return result
    vec[flip, 2] *= -1.0
    out = np.zeros_like(joints)
    out[J["neck"]] = vec[0]
    for anchor, joint in GIRDLE_JOINTS:          # the girdle's offsets ride on the torso
        out[J[joint]] = out[J[anchor]] + joints[J[joint]] - joints[J[anchor]]
    for j in range(1, len(SEGMENT_NAMES)):
        out[SEGMENT_CHILD[j]] = out[SEGMENT_PARENT[j]] + vec[j]
    forced = {n: signs[n] if result.depth_signs[n] else 0 for n in SEGMENT_NAMES}
    return replace(result, joints3d=out, depth_signs=forced, solve=replace(result.solve, depth_signs=dict(signs)))


def sign_path(unary: np.ndarray, share: np.ndarray, switch: float, change: float = 0.0) -> np.ndarray:
    """One segment's depth signs (F,) of +1 or -1 over the frames: the best path given each frame's
    costs of the two signs (F, 2) [+1, -1] and the segment's depth share |z| / l (F,); a change
    between two frames costs `change` plus switch x the smaller share of the two. The share alone
    would make a change free where the segment looks flat, and a reconstruction lays a segment flat
    far more often than it is (its image looks as long as the segment or longer): there one
    frame's references would flip it, and `change` asks the frames after it to agree."""
    transition = np.zeros((max(len(unary) - 1, 0), 2, 2))
    transition[:, 0, 1] = transition[:, 1, 0] = change + switch * np.minimum(share[1:], share[:-1])
    return np.where(viterbi(unary - unary.min(-1, keepdims=True), transition) == 0, 1, -1)


# ---------------------------------------------------------------- one body

def _one_body(outcomes: list, good: list, lengths: np.ndarray, smoothing: float, feet: list, options: Options):
    """The frames' postures as one skeleton's, smoothed; feet on the floor in the frames `feet`.
    Returns (joints per good frame, floor height or None per good frame)."""
    joints = np.array([outcomes[i].joints3d for i in good])
    skeleton = Skeleton.fit(joints, lengths)
    # smoothing weighs neighbours by their distance in frames: the shot's missing frames leave gaps
    span = np.arange(good[0], good[-1] + 1)
    have = np.isin(span, good)
    full = np.zeros((len(span), 14, 3))
    full[np.array(good) - good[0]] = joints
    rows = np.array(good) - good[0]
    filled = full[rows[np.clip(np.searchsorted(rows, np.arange(len(span))), 0, len(rows) - 1)]]
    posed = skeleton.rebuild(smooth(skeleton.pose(filled), smoothing, have))[rows]
    floors = [None] * len(good)
    if feet:                    # the floor is level in the world: the feet meet it in the level camera's frame
        pitch = np.radians(outcomes[good[0]].pitch_deg)
        level = camera_tilt.levelled(posed, pitch)
        rows = [r for r, i in enumerate(good) if i in feet]
        for r, height in zip(rows, shot_floor(level[rows], [outcomes[good[r]] for r in rows])):
            scale = outcomes[good[r]].scale
            level[r], floors[r] = environmental.feet_on_floor(level[r], options.floor,
                                                              1.0 / scale if scale > 0 else None, height)
        posed = camera_tilt.turned(level, pitch)
    return list(posed), floors


def shot_floor(joints: np.ndarray, results: list) -> np.ndarray:
    """The shot's one floor, as its height in each frame's joints (pelvis at the origin).

    The camera is level and the floor flat, so the floor's height below the camera is one number
    for the shot, and each frame's pelvis height above the camera's level is its image height
    over the scale (v is measured down; the principal point's row only shifts that number). A
    frame's lowest ankle puts the floor there; the shot's floor is their median (the lowest foot
    is down in most frames of a shot, so a jump or a kick does not move it)."""
    pelvis = np.array([-r.pelvis_px[1] / r.scale if r.scale > 0 else 0.0 for r in results])
    lowest = np.minimum(joints[:, J["left_ankle"], 1], joints[:, J["right_ankle"], 1])
    return float(np.median(lowest + pelvis)) - pelvis
