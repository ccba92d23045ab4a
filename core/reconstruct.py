"""The whole reconstruction (paper Fig. 1) and its result, posture-result/1 (CONTRACT §4).

reconstruct() runs the figure's steps, one function each:

    figure -> image angles and visibility (figure_angles)
      -> retrieve_candidates       the posture tables' best (Sec. 3.1)
      -> pivotal_posture           re-ranked by their 2D fit (beyond the paper, core.rerank): the
                                   pivotal posture and the references that weigh on depths, with
                                   the lengths the figure lacks estimated from them (core.proportions)
      -> camera_pitch              a camera looking down or up (beyond the paper, core.pitch): the
                                   figure's camera.pitch_deg, else estimated from the level fits; the
                                   shortlist is then re-ranked as that camera sees it
      -> undo_perspective          the photo's perspective undone (beyond the paper, core.perspective)
      -> physical_constraint       segment depths from length ratios and their signs (Sec. 3.2.1)
      -> environmental_constraint  optional: feet on the floor (Sec. 3.2.2)

resolve() solves a reconstruction again, from its Solve, with the artist's changes: a depth flip or
another candidate as the pivotal posture (what each keeps: resolve's docstring).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from . import environmental, perspective, pitch as camera_tilt
from .body import (JOINT_INDEX as J, JOINTS, SEGMENT_CHILD, SEGMENT_NAMES, SEGMENT_PARENT, image_angle,
                   pixels_to_plane, rebuild, segment_vectors, view_angle, view_rotation)
from .errors import BadInput
from .figure import Figure
from .physical import PhysicalOptions, PhysicalResult, reconstruct_physical
from .proportions import ProportionsOptions, estimate, starting_lengths
from .rerank import Fit, RerankOptions, lead, refit_scale, rerank, seen_vectors, spread_factor
from .retrieval import RetrievalOptions, retrieve, scores, shortlist

RESULT_FORMAT = "posture-result/1"


@dataclass(frozen=True)
class Options:
    """How to reconstruct. The defaults are Posture's method; Options.paper() is the paper's."""
    retrieval: RetrievalOptions = RetrievalOptions()
    rerank: RerankOptions | None = RerankOptions()    # None: the best table score is the pivotal posture
    physical: PhysicalOptions = PhysicalOptions(depth="map", beta1="references")
    proportions: ProportionsOptions | None = ProportionsOptions()  # None: lengths the figure lacks are the
                                                                   # library's proportions (the paper's)
    feet_perspective: bool = True   # feet on the floor: first undo the perspective they reveal
    floor: str = "contact"          # feet on the floor: the feet in "contact" (Posture) or the paper's "fulcrum"
    use_camera: bool = True         # a figure's camera (focal length): undo its perspective
    assumed_focal: float | None = 3.0  # no camera given: a typical photo's focal length, in image sizes
                                       # (of the larger side), centred; None: no perspective assumed
    pitch: camera_tilt.PitchOptions | None = camera_tilt.PitchOptions()  # no pitch given: estimate it
                                                                        # (None: the camera is level)
    detector_3d: bool = True        # a figure's detector_joints3d pulls the depths (core.physical)
    detector_lengths: bool = True   # ... and, with detector_3d, the leans the lengths are estimated
                                    # with (core.proportions)

    @classmethod
    def paper(cls) -> "Options":
        """The paper as printed: table retrieval with ties to the lowest posture number, beta_1 from
        the pivotal torso, Eq. (5) depths, signs by joint limits then the pivotal posture, and
        shoulders and hips at the pivotal posture's offsets."""
        return cls(RetrievalOptions(tie_break="index"), None,
                   PhysicalOptions(girdle="pivotal", depth="paper", beta1="pivotal"),
                   proportions=None, feet_perspective=False, floor="fulcrum", use_camera=False,
                   assumed_focal=None, pitch=None, detector_3d=False)

    @classmethod
    def named(cls, method: str) -> "Options":
        return cls.paper() if method == "paper" else cls()


METHODS = ("posture", "paper")


@dataclass(frozen=True)
class Solve:
    """What a reconstruction was solved with, as plain numbers (a caller such as the add-on keeps
    them) so that resolve() can solve the same problem again. The references' fits, weights and
    the scale are recomputed from the figure: they follow from these."""
    root_direction: int
    proportions: int            # library posture whose lengths give the unit (and, paper's method, the proportions)
                                # of the segments the figure does not measure
    references: tuple           # library postures kept as depth references, best fit first (() without re-ranking)
    pivotal: int
    depth_signs: dict           # the forced signs, segment -> +1/-1
    pitch_deg: float = 0.0      # the camera's pitch the references were turned by (positive = looking down)


@dataclass
class Result:
    joints3d: np.ndarray            # (14, 3) camera frame, pelvis at the origin
    root_direction: int
    pivotal: int
    pivotal_score: float
    pivotal_source: str
    pivotal_frame: int
    pivotal_joints3d: np.ndarray
    candidates: list                # [(posture, score)], best first
    depth_signs: dict
    scale: float                    # pixels per output unit (scaled orthographic s)
    pelvis_px: np.ndarray           # the figure's pelvis in pixels: joint j ~ pelvis_px + s (x_j, -y_j)
    timings_ms: dict
    floor: float | None = None      # floor height when feet were put on the floor
    flat: list = field(default_factory=list)
    solve: Solve | None = None      # to solve it again (resolve)
    changed: list = field(default_factory=list)   # segments the forced signs moved besides the forced ones
    pitch_deg: float = 0.0          # the camera's pitch, given or estimated (core.pitch)


@dataclass
class Pivot:
    """The pivotal step's outcome, which the later steps solve against."""
    root_direction: int
    ranked: list                    # the candidates listed, best first
    proportions: int                # see Solve
    lengths: np.ndarray             # (9,) the person's segment lengths l_j
    girdle_scale: float
    pivotal: int
    joints: np.ndarray              # (14, 3) the pivotal posture in the camera frame, the figure's lengths
    fit: Fit | None = None          # the references (pivotal first) and their weights; None: the pivotal alone
    scale: float | None = None      # s from the fits; None: from the torso's beta_1 (Eq. 3)
    pitch: float = 0.0              # the camera's pitch (radians) the references are seen by

    @property
    def references(self):
        return None if self.fit is None else self.fit.joints

    @property
    def weights(self):
        return None if self.fit is None else self.fit.weights


def figure_angles(fig: Figure):
    """Image-plane points, image angles alpha_Fj (Eq. 1) and which segments vote in the retrieval."""
    plane = pixels_to_plane(fig.points)
    d = plane[SEGMENT_CHILD] - plane[SEGMENT_PARENT]
    length = np.hypot(d[:, 0], d[:, 1])
    voting = fig.visible_segments & (length > 0)     # a segment seen end-on has no angle
    alpha = np.where(voting, image_angle(np.nan_to_num(d)), 0.0)
    return plane, alpha, voting


def segment_lengths_for(fig: Figure, library_lengths: np.ndarray, proportions: ProportionsOptions | None = None):
    """The person's starting l_j: the figure's where given; the rest from the library's proportions
    (proportions None, the paper's) or the population's means (core.proportions), scaled to best match
    the given ones (least squares), else to the person_height, else to the library's size.
    Returns (lengths, girdle scale, known (9,) bool): the girdle offsets scale with the size."""
    ref = library_lengths.astype(np.float64)
    if proportions is None:
        given = np.array([n in fig.segment_lengths for n in SEGMENT_NAMES])
        if not given.any():
            return ref, 1.0, given
        g = np.array([fig.segment_lengths.get(n, 0.0) for n in SEGMENT_NAMES])
        c = float(np.dot(ref[given], g[given]) / np.dot(ref[given], ref[given]))
        return np.where(given, g, c * ref), c, given
    lengths, known = starting_lengths(fig.segment_lengths, fig.person_height, float(ref.sum()))
    on = known if known.any() else np.ones(len(ref), dtype=bool)
    return lengths, float(np.dot(ref[on], lengths[on]) / np.dot(ref[on], ref[on])), known


def _fitted_references(fig: Figure, library, plane, k: int, candidates, proportions: int, options: Options,
                       keep: int | None = None, pitch: float = 0.0):
    """The re-ranking's fits (core.rerank) and the lengths they are built with: the person's
    lengths estimated with the fits (core.proportions), each round refitting the kept references
    at the new lengths. Returns (fit, lengths, girdle scale)."""
    lengths, girdle_scale, known = segment_lengths_for(fig, library.segment_lengths[proportions],
                                                       options.proportions)
    rr = options.rerank if keep is None else replace(options.rerank, keep=keep)
    fit = rerank(library, candidates, plane, fig.visible, k, lengths, girdle_scale, rr, fig.confidence, pitch)
    if options.proportions is None or known.all():
        return fit, lengths, girdle_scale
    for _ in range(options.proportions.rounds):
        # s refitted in float64 (the fits' own sums are float32): a figure in another unit gives the
        # same proportions to the last digits
        scale = refit_scale(fit, plane, fig.visible, rr.fit_on, fig.confidence)
        lengths = estimate(plane, fig.visible, lengths, known, scale, fit.joints, fit.weights,
                           fig.person_height is not None, proportions_options(fit, options, fig), fig.confidence,
                           detector_guess(fig, options, plane))
        fit = rerank(library, fit.postures, plane, fig.visible, k, lengths, girdle_scale,
                     replace(rr, keep=len(fit.postures)), fig.confidence, pitch)
    return fit, lengths, girdle_scale


# ---------------------------------------------------------------- the steps of Fig. 1

def retrieve_candidates(fig: Figure, library, alpha, voting, top_k: int, options: Options):
    """Pivotal posture retrieval (Sec. 3.1): the root direction and the tables' best postures, best
    first (with re-ranking, a long shortlist: the fit orders it)."""
    if options.rerank is None:
        found = retrieve(library, alpha, voting, fig.root_direction, top_k, options.retrieval, fig.confidence)
        return found.root_direction, found.postures
    k = fig.root_direction if fig.root_direction != "auto" else \
        retrieve(library, alpha, voting, "auto", 1, options.retrieval, fig.confidence).root_direction
    return k, shortlist(library, alpha, voting, k, options.rerank.pool, options.retrieval, fig.confidence)


def pivotal_posture(fig: Figure, library, plane, k: int, pool, top_k: int, options: Options,
                    pitch: float = 0.0, proportions: int | None = None) -> Pivot:
    """The pivotal posture: the tables' best, or (re-ranking) the best 2D fit among the shortlist,
    with the best fits kept as weighted references, seen by a camera pitched by `pitch` radians.
    proportions: see Solve (default: the shortlist's first)."""
    proportions = int(pool[0]) if proportions is None else proportions
    if options.rerank is None:
        lengths, girdle_scale, _ = segment_lengths_for(fig, library.segment_lengths[pool[0]], options.proportions)
        return _table_pivot(library, k, pool[:top_k].tolist(), int(pool[0]), lengths, girdle_scale, int(pool[0]),
                            pitch)
    fit, lengths, girdle_scale = _fitted_references(fig, library, plane, k, pool, proportions, options,
                                                    pitch=pitch)
    return _fitted_pivot(k, fit.postures[:top_k].tolist(), proportions, lengths, girdle_scale, fit, options, pitch)


def given_pitch(fig: Figure, options: Options) -> float | None:
    """The pitch in degrees that is known: the figure's camera.pitch_deg (when cameras are used),
    else Options.pitch.given_deg; None: to be estimated."""
    pitch = (fig.camera or {}).get("pitch_deg") if options.use_camera else None
    if pitch is None and options.pitch is not None:
        pitch = options.pitch.given_deg
    return pitch


def pitch_evidence(fig: Figure, plane, pivot: Pivot, options: Options):
    """-log of the level camera's references' evidence for each pitch of core.pitch's grid
    (core.pitch.reference_energy); None without references or with Options.pitch None."""
    if options.pitch is None or pivot.fit is None:
        return None
    (a, b), vectors, confidence = seen_vectors(plane, fig.visible, fig.confidence)
    return camera_tilt.reference_energy(pivot.fit.joints[:, b] - pivot.fit.joints[:, a], pivot.fit.weights, vectors,
                                        confidence, options.pitch)


def rounded_pitch(evidence, options: Options) -> float:
    """The most probable pitch in degrees given the evidence (core.pitch.most_probable), in
    core.pitch.in_steps_deg's steps."""
    return camera_tilt.in_steps_deg(np.degrees(camera_tilt.most_probable(evidence, options.pitch)))


def camera_pitch(fig: Figure, plane, pivot: Pivot, options: Options) -> float:
    """The camera's pitch in degrees, the most probable given the level camera's references (0
    without them, or with Options.pitch None)."""
    evidence = pitch_evidence(fig, plane, pivot, options)
    return 0.0 if evidence is None else rounded_pitch(evidence, options)


def undo_perspective(fig: Figure, plane, pivot: Pivot, feet: bool, options: Options):
    """The image points a scaled orthographic camera would see, and the scale s (None: from the
    torso): a camera's perspective undone, else that of two feet on one floor (core.perspective).
    Also the physical constraint solved there without forced signs, where the undoing solved it
    (else None), and how the points were undone (core.perspective.Undone, else None)."""
    def solve(points, scale, undone=None):
        return physical_constraint(fig, points, scale, pivot, {}, options, undone)

    def refit(points):
        return None if pivot.fit is None else refit_scale(pivot.fit, points, fig.visible, options.rerank.fit_on,
                                                          fig.confidence)

    points, scale, solved, undone = plane, pivot.scale, None, None
    camera, passes = perspective.camera(fig, options.use_camera, options.assumed_focal)
    if camera:
        if pivot.fit is not None:     # start from the references' depths and scale (weighted means)
            w = pivot.fit.weights
            depths, s = np.tensordot(w, pivot.fit.joints, 1), float(np.dot(w, pivot.fit.scale))
        else:
            solved = solve(plane, scale)
            depths, s = solved.joints, solved.scale
        points, scale, solved, undone = perspective.undo_camera(plane, camera, passes, depths, s, solve, refit)
    if feet and options.feet_perspective and not (fig.camera and options.use_camera):
        solved = solve(points, scale, undone) if solved is None else solved
        points, scale, solved, undone = perspective.undo_level_feet(plane, solved, pivot.scale, solve) or \
            (points, scale, solved, undone)
    return points, scale, solved, undone


def proportions_options(fit, options: Options, fig: Figure):
    """options.proportions for the figure: its markers' noise heard (seen_noise), and the references'
    spread of leans as wide as their fit warrants (core.rerank.spread_factor): a figure the library
    fits badly has references whose leans tell its lengths less well. Only the lengths': widened in
    the MAP depths too (core.physical), DEV gained 1.2 mm more at 2 px of marker noise but lost it at
    25 px (a detector's), and a detector's 3D guess, weighed against the narrow references, then
    outvoted them (BENCHMARKS §0)."""
    if options.proportions is None:
        return None
    opts = seen_noise(fig, options.proportions)
    if options.rerank is None or fit is None:
        return opts
    return replace(opts, reference_spread=opts.reference_spread * spread_factor(fit, options.rerank))


def marker_length_noise(fig: Figure) -> float:
    """The noise of an image length between two of the figure's markers, pixels, where it says how
    far off they are (marker_noise_px, a detector's): two markers each off by n pixels per axis put
    their distance off by sqrt(2) n. 0 where the figure does not say."""
    return math.sqrt(2.0) * fig.marker_noise_px if fig.marker_noise_px is not None else 0.0


def seen_noise(fig: Figure, opts):
    """opts (core.physical's or core.proportions' options) with the image-length noise of the figure's
    markers where it says how far off they are (marker_length_noise). Never below the options' own
    (2.8 px, markers placed by hand to about 2 px)."""
    if fig.marker_noise_px is None:
        return opts
    return replace(opts, length_noise_px=max(opts.length_noise_px, marker_length_noise(fig)))


def detector_guess(fig: Figure, options: Options, points=None):
    """A 2D detector's own 3D guess as the depths (and, with the points, the lengths) hear it: the
    figure's detector_joints3d and its joints' confidence (and the image points its directions are
    checked against: the lengths' guess), or None where the figure has none or the options turn it
    off."""
    heard = options.detector_3d and (points is None or options.detector_lengths)
    if not heard or fig.detector_joints3d is None:
        return None
    guess = (fig.detector_joints3d, fig.confidence)
    return guess if points is None else (*guess, points)


def physical_constraint(fig: Figure, points, scale, pivot: Pivot, depth_signs: dict,
                        options: Options, undone=None) -> PhysicalResult:
    """The physical constraint (Sec. 3.2.1): each segment's depth from its image length, its sign by
    the joint limits and the references (core.physical), and a detector's 3D guess where the figure
    has one; depth_signs forces signs."""
    detected = detector_guess(fig, options)
    return reconstruct_physical(points, fig.visible, pivot.lengths, pivot.joints,
                                replace(seen_noise(fig, options.physical), depth_signs=dict(depth_signs)), scale=scale,
                                references=pivot.references, weights=pivot.weights, detected=detected,
                                undone=undone)


def environmental_constraint(phys: PhysicalResult, floor: str, pitch: float = 0.0):
    """The environmental constraint (Sec. 3.2.2): feet on the floor, the ankles kept near their
    markers (a pixel is 1 / s). The floor is level in the world: with the camera pitched by `pitch`
    radians, the feet are put on it in the level camera's frame. Returns (joints, floor height)."""
    joints, height = environmental.feet_on_floor(camera_tilt.levelled(phys.joints, pitch), floor,
                                                 1.0 / phys.scale if phys.scale > 0 else None)
    return camera_tilt.turned(joints, pitch), height


# ---------------------------------------------------------------- reconstruct, and solve again

def seen_with_confidence(fig: Figure) -> Figure:
    """The figure with its joints of confidence 0 hidden: they reconstruct as if hidden (CONTRACT §3;
    a lower confidence weighs a joint's evidence in the retrieval, the re-ranking and the lengths).
    Pelvis and neck anchor the torso: they stay."""
    unseen = fig.visible & (fig.confidence <= 0)
    unseen[[J["pelvis"], J["neck"]]] = False
    if not unseen.any():
        return fig
    points = fig.points.copy()
    points[unseen] = np.nan
    fig = replace(fig, points=points)
    if int(fig.visible_segments[1:].sum()) < 2:
        raise BadInput(fig.name, "fewer than two limb segments are visible with a confidence above 0")
    return fig


def reconstruct(fig: Figure, library, *, top_k: int = 10, feet_on_floor: bool | None = None,
                candidate: int | None = None, depth_signs: dict | None = None,
                options: Options = Options()) -> Result:
    """Reconstruct one figure against a posture library.

    candidate: a library posture to make the pivotal posture instead of the best one, as
    resolve(candidate=) does. depth_signs: {segment: +1 or -1} forcing those segments' depth signs;
    Result.changed then names the other segments that differ from the solve without them (signs are
    forced as resolve(flip=) forces them).
    """
    _check(library, candidate, depth_signs)
    if fig.skip:
        raise BadInput(fig.name, "the figure is marked skip: it has no markers to reconstruct")
    fig = seen_with_confidence(fig)
    t0 = time.perf_counter()
    plane, alpha, voting = figure_angles(fig)
    k, pool = retrieve_candidates(fig, library, alpha, voting, top_k, options)
    t_tables = time.perf_counter()
    pitch_deg = given_pitch(fig, options)
    pivot = pivotal_posture(fig, library, plane, k, pool, top_k, options, np.radians(pitch_deg or 0.0))
    if pitch_deg is None:        # estimated from the level camera's fits, then the fits seen by that camera
        pitch_deg = camera_pitch(fig, plane, pivot, options)
        if pitch_deg:        # the candidates the level fits found best (a pitch reorders them a little)
            near = pool if not options.pitch.pool or pivot.fit.near is None else pivot.fit.near[:options.pitch.pool]
            pivot = pivotal_posture(fig, library, plane, k, near, top_k, options, np.radians(pitch_deg),
                                    pivot.proportions)
    solve = Solve(k, pivot.proportions, () if pivot.fit is None else tuple(pivot.fit.postures.tolist()),
                  pivot.pivotal if candidate is None else int(candidate), dict(depth_signs or {}), float(pitch_deg))
    if candidate is not None:
        pivot = _choose(pivot, int(candidate), fig, library, plane, options)
    t1 = time.perf_counter()
    feet = fig.feet_on_floor if feet_on_floor is None else feet_on_floor
    solved = _Solved(fig, plane, pivot, feet, options, pitch_deg)
    joints, floor = solved.final(solve.depth_signs)
    changed = solved.changed(solve.depth_signs, {}, set(solve.depth_signs))
    t2 = time.perf_counter()
    return _result(fig, library, alpha, voting, pivot, solve, solved.physical(solve.depth_signs), joints, floor,
                   changed, {"retrieve": (t1 - t0) * 1e3, "reconstruct": (t2 - t1) * 1e3,
                             "tables": (t_tables - t0) * 1e3}, options)


def resolve(fig: Figure, library, solve: Solve, *, flip: str | None = None, candidate: int | None = None,
            top_k: int = 10, feet_on_floor: bool | None = None, options: Options = Options()) -> Result:
    """Solve a reconstruction again (its Result.solve) with a segment's depth flipped, or another
    candidate as the pivotal posture. Without either it repeats the reconstruction.

    Both keep the root direction, the segment lengths and the reference postures (the re-ranking's
    kept fits, refitted to the figure: the same fits where the markers did not move).

    flip: the segment's depth sign is reversed, within the same solve: it also keeps the pivotal
    posture, the references' weights, the scale s, the image points with the perspective undone (as
    without forced signs) and every other forced sign. The segment keeps its image direction and
    lean, mirrored in depth. The segments whose joint limits are checked at a joint it moved (the
    lower limb below a flipped upper limb; every limb below the torso) are chosen again under those
    limits, and those that come out different, with any leg the feet-on-floor step then moved, are
    named in Result.changed. Every other segment is exactly as before, and flipping the same
    segment again restores the first solve (a sign forced back to the one the solve chooses by
    itself is no longer forced).

    candidate: that posture becomes the pivotal posture (the hidden segments' directions, the
    girdle, beta_1) and takes the most weight among the same references: it and the best fit swap
    weights, every other weight is kept (a posture outside the references first takes the place of
    the least-weighted one). The forced signs are kept; the scale and the perspective follow from
    the new weights. Choosing the best fit is the reconstruction itself: it changes nothing.
    """
    _check(library, candidate, solve.depth_signs)
    if not all(0 <= p < len(library) for p in (solve.proportions, solve.pivotal, *solve.references)):
        raise BadInput("reconstruction", "the library changed since it was made: reconstruct again")
    if flip is not None and flip not in SEGMENT_NAMES:
        raise BadInput("depth flip", f"unknown segment {flip!r}")
    fig = seen_with_confidence(fig)
    t0 = time.perf_counter()
    plane, alpha, voting = figure_angles(fig)
    k, pitch = solve.root_direction, float(np.radians(solve.pitch_deg))
    if options.rerank is None or not solve.references:
        lengths, girdle_scale, _ = segment_lengths_for(fig, library.segment_lengths[solve.proportions],
                                                       options.proportions)
        pivot = _table_pivot(library, k, [solve.pivotal], solve.proportions, lengths, girdle_scale, solve.pivotal,
                             pitch)
    else:
        fit, lengths, girdle_scale = _fitted_references(fig, library, plane, k, np.array(solve.references),
                                                        solve.proportions, options, keep=len(solve.references),
                                                        pitch=pitch)
        pivot = _fitted_pivot(k, fit.postures[:top_k].tolist(), solve.proportions, lengths, girdle_scale, fit,
                              options, pitch)
        solve = replace(solve, references=tuple(fit.postures.tolist()))
    pivotal = solve.pivotal if candidate is None else int(candidate)
    if pivotal != pivot.pivotal:
        pivot = _choose(pivot, pivotal, fig, library, plane, options)
    t1 = time.perf_counter()
    feet = fig.feet_on_floor if feet_on_floor is None else feet_on_floor
    solved = _Solved(fig, plane, pivot, feet, options, solve.pitch_deg)
    before, forced, changed = solve.depth_signs, solve.depth_signs, []
    if flip is not None:
        sign = solved.physical(before).depth_signs[flip]
        if sign == 0:
            raise BadInput("depth flip", f"the {flip.replace('_', ' ')} lies flat in the image plane: "
                                         "there is no depth to flip")
        forced = {n: s for n, s in before.items() if n != flip}
        if solved.physical(forced).depth_signs[flip] != -sign:
            forced[flip] = -sign
        changed = solved.changed(forced, before, {flip})
    joints, floor = solved.final(forced)
    t2 = time.perf_counter()
    return _result(fig, library, alpha, voting, pivot, replace(solve, pivotal=pivotal, depth_signs=forced),
                   solved.physical(forced), joints, floor, changed,
                   {"retrieve": (t1 - t0) * 1e3, "reconstruct": (t2 - t1) * 1e3}, options)


class _Solved:
    """The steps after the pivotal one, for any forced signs, each set solved once: the perspective
    is undone once (without forced signs) and every set is solved at those points and scale."""

    def __init__(self, fig, plane, pivot, feet, options, pitch_deg: float = 0.0):
        self.fig, self.pivot, self.feet, self.options = fig, pivot, feet, options
        self.pitch = float(np.radians(pitch_deg))
        self.points, self.scale, free, self.undone = undo_perspective(fig, plane, pivot, feet, options)
        self._physical = {} if free is None else {(): free}
        self._final = {}

    def physical(self, signs: dict) -> PhysicalResult:
        key = tuple(sorted(signs.items()))
        if key not in self._physical:
            self._physical[key] = physical_constraint(self.fig, self.points, self.scale, self.pivot, signs,
                                                      self.options, self.undone)
        return self._physical[key]

    def final(self, signs: dict):
        """The posture with those signs forced, after the environmental constraint: (joints, floor)."""
        key = tuple(sorted(signs.items()))
        if key not in self._final:
            phys = self.physical(signs)
            self._final[key] = environmental_constraint(phys, self.options.floor, self.pitch) if self.feet \
                else (phys.joints, None)
        return self._final[key]

    def changed(self, signs: dict, before: dict, named: set) -> list:
        """The segments not in `named` whose direction differs between the two sets of forced signs."""
        if signs == before:
            return []
        now, then = (segment_vectors(self.final(s)[0]) for s in (signs, before))
        return [n for n, a, b in zip(SEGMENT_NAMES, now, then)
                if n not in named and not np.allclose(a, b, rtol=0.0, atol=1e-9)]


def _check(library, candidate, depth_signs):
    if len(library) == 0:
        raise BadInput("library", "the library holds no postures")
    unknown = set(depth_signs or {}) - set(SEGMENT_NAMES)
    if unknown:
        raise BadInput("depth_signs", f"unknown segment {sorted(unknown)[0]!r}")
    if candidate is not None and not 0 <= candidate < len(library):
        raise BadInput("candidate", f"posture {candidate} is not in the library of {len(library)}")


def _table_pivot(library, k, ranked, proportions, lengths, girdle_scale, pivotal, pitch: float = 0.0) -> Pivot:
    """Without re-ranking: the pivotal posture turned to the root direction (and the pitch), alone."""
    joints = rebuild(library.joints[pivotal], library.unit_vectors[pivotal].astype(np.float64), lengths,
                     girdle_scale) @ view_rotation(view_angle(k)).T
    return Pivot(k, ranked, proportions, lengths, girdle_scale, int(pivotal), camera_tilt.turned(joints, pitch),
                 pitch=pitch)


def _fitted_pivot(k, ranked, proportions, lengths, girdle_scale, fit: Fit, options: Options,
                  pitch: float = 0.0) -> Pivot:
    scale = float(np.dot(fit.weights, fit.scale)) if options.rerank.scale == "fit" else None
    if scale is not None and not (np.isfinite(scale) and scale > 0):
        scale = None     # the fits see no size (a figure the postures cannot match): s from the torso
    return Pivot(k, ranked, proportions, lengths, girdle_scale, int(fit.postures[0]), fit.joints[0], fit, scale,
                 pitch)


def _choose(pivot: Pivot, candidate: int, fig, library, plane, options: Options) -> Pivot:
    """The artist's candidate as the pivotal posture: with re-ranking it leads the same references
    (core.rerank.lead)."""
    if pivot.fit is None:
        return _table_pivot(library, pivot.root_direction, pivot.ranked, pivot.proportions, pivot.lengths,
                            pivot.girdle_scale, candidate, pivot.pitch)
    rows = np.flatnonzero(pivot.fit.postures == candidate)
    if rows.size:
        fit = lead(pivot.fit, int(rows[0]))
    else:
        own = rerank(library, np.array([candidate]), plane, fig.visible, pivot.root_direction, pivot.lengths,
                     pivot.girdle_scale, options.rerank, fig.confidence, pivot.pitch)
        fit = lead(pivot.fit, len(pivot.fit.postures) - 1, own)
    return _fitted_pivot(pivot.root_direction, pivot.ranked, pivot.proportions, pivot.lengths, pivot.girdle_scale,
                         fit, options, pivot.pitch)


def _result(fig, library, alpha, voting, pivot: Pivot, solve: Solve, phys: PhysicalResult, joints, floor,
            changed, timings, options) -> Result:
    shown = np.array(pivot.ranked + [pivot.pivotal])
    table_score = dict(zip(shown.tolist(), scores(library.codes[:, :, shown], library.bins, alpha, voting,
                                                  pivot.root_direction, options.retrieval, fig.confidence).tolist()))
    p = pivot.pivotal
    return Result(
        joints3d=joints, root_direction=pivot.root_direction, pivotal=p, pivotal_score=table_score[p],
        pivotal_source=library.source(p), pivotal_frame=int(library.frame[p]), pivotal_joints3d=pivot.joints,
        candidates=[(i, table_score[i]) for i in pivot.ranked], depth_signs=phys.depth_signs, scale=phys.scale,
        pelvis_px=fig.points[J["pelvis"]].copy(), timings_ms=timings, floor=floor, flat=phys.flat,
        solve=solve, changed=changed, pitch_deg=solve.pitch_deg)


def _joints_dict(joints):
    # floats as their shortest round-tripping repr: a scale of 1e-6 must not become zeros
    return {n: [float(x) for x in p] for n, p in zip(JOINTS, joints)}


def result_to_dict(result: Result, figure_name: str) -> dict:
    out = {
        "format": RESULT_FORMAT,
        "figure": figure_name,
        "root_direction": result.root_direction,
        "joints3d": _joints_dict(result.joints3d),
        "pivotal": {"posture": result.pivotal, "source": result.pivotal_source, "frame": result.pivotal_frame,
                    "score": float(result.pivotal_score), "joints3d": _joints_dict(result.pivotal_joints3d)},
        "candidates": [{"posture": int(i), "score": float(s)} for i, s in result.candidates],
        "depth_signs": dict(result.depth_signs),
        "timings_ms": {k: round(v, 3) for k, v in result.timings_ms.items()},
        "scale_px": float(result.scale),
    }
    if result.floor is not None:
        out["floor_height"] = float(result.floor)
    if result.pitch_deg:
        out["camera_pitch_deg"] = float(result.pitch_deg)
    return out


def error_dict(figure_name: str, message: str) -> dict:
    return {"format": RESULT_FORMAT, "figure": figure_name, "error": message}
