"""The physical constraint (paper Sec. 3.2.1): segment depths from length ratios.

Under scaled orthographic projection a segment of 3D length l_j whose image is
a 2D vector of length l_Fj leans out of the image plane by beta_j, with
cos(beta_j) = l_Fj / (s l_j) (Eqs. 2-4; s is the pixels-per-unit scale). The
torso's beta_1 is taken from the pivotal posture, which fixes s; every other
segment's depth then follows up to its sign (Eq. 5). Each sign is chosen by
the joint-angle limits (core.limits) and, when both or neither candidate pass,
by closeness to the pivotal posture.

Cases Eq. (4) leaves open, handled here:
- l_Fj > s l_j (the segment looks longer than it can be, from labelling noise
  or a wrong beta_1): the argument of arccos exceeds 1; the segment is laid
  flat in the image plane at its true length, along the figure's direction.
- a segment whose markers coincide points straight toward or away from the
  camera (beta_j = pi/2): x_R = y_R = 0, z_R = +-l_j.
- a vertical segment needs no special care: the angle comes from atan2, not
  from Eq. (1)'s arccos, so the paper's horizontal perturbation is not needed.
- a hidden segment (an end joint not visible) takes the pivotal posture's
  direction, at its own length.

Shoulders and hips hang off the torso by offsets that are not segments of the
figure. girdle="figure" takes their image offsets from the figure and their
depth from the pivotal posture's offset length (the same construction as a
segment; with the MAP depths, the offset's length is the figure's image extent
and the references' depth, so a person whose girdle differs from the library's
is not laid flat); girdle="pivotal" copies the pivotal posture's offsets.

A 2D detector that also guesses 3D (MediaPipe's world landmarks; the figure's
detector_joints3d) is one more voice on the depths, beyond the paper: it pulls
each segment's depth toward its guess's and weighs the references by how well
they agree with it. Only its directions count, not its lengths or scale.

A photo is a perspective image, undone before the depths are known
(core.perspective, at depths guessed from the references); with the MAP
depths, each depth tried is seen by its own perspective instead (beyond the
paper), since the guess cannot know a segment's sign where the references
disagree on it.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, fields, replace

import numpy as np

from .body import GIRDLE_JOINTS, JOINT_INDEX as J, SEGMENT_CHILD, SEGMENT_NAMES, SEGMENT_PARENT, SEGMENTS
from .limits import segment_within_limits, stage_within_limits
MIN_COS_BETA1 = 0.2   # a torso pointing almost at the camera would make s unbounded
_FINE = np.linspace(0.0, 1.0, 21)


@functools.lru_cache(maxsize=8)
def _grid(n: int) -> np.ndarray:
    return np.linspace(-1.0, 1.0, n)


@dataclass(frozen=True)
class PhysicalOptions:
    girdle: str = "figure"                          # "figure" or "pivotal"
    depth_signs: dict = field(default_factory=dict)  # segment -> +1/-1 forced by the user
    depth: str = "paper"                            # "paper" (Eq. 5 exactly) or "map" (below)
    beta1: str = "pivotal"                          # torso's beta_1 from the "pivotal" or the "references"
    length_noise_px: float = 2.8                    # map: image-length noise of a segment, pixels
    length_noise_rel: float = 0.05                  # map: ... and relative (perspective, proportions)
    reference_spread: float = 0.25                  # map: spread of the references' depths, x l_j
    grid: int = 41                                  # map: depth values tried per segment
    refine: int = 3                                 # map: rounds of a 10x finer grid around the best
    detector_spread: float = 0.35                   # map: spread of a detector's 3D depths, x l_j
    detector_cap: float = 2.0                       # map: ... whose pull stops growing past this energy
    detector_reweigh: bool = True                   # map: ... also weighs the references by agreement
    perspective_depths: bool = True                 # map: each depth seen by its own perspective (undone)


@dataclass
class PhysicalResult:
    joints: np.ndarray          # (14, 3) camera frame, pelvis at the origin
    scale: float                # s, pixels per unit
    depth_signs: dict           # segment -> +1 (child nearer the camera), -1, or 0 (flat)
    flat: list                  # segments laid flat because Eq. (4)'s argument exceeded 1
    weights: np.ndarray | None = None   # the references' weights the depths were weighed with
    detected: tuple | None = None       # a detector's guess as the MAP depths heard it (joints,
                                        # confidence, points: detector_pull's), or None


def _sign(z) -> int:
    """int(np.sign(np.round(z, 12))) (zero within 5e-13), without numpy's slow rounding of a scalar."""
    z = float(z) * 1e12
    return int(z > 0.5) - int(z < -0.5)


def _depth_candidates(d2, length, s):
    """The two candidate 3D vectors (Eq. 5) of a segment with image vector d2 (pixels)."""
    l_f = float(np.hypot(*d2))
    cos_b = l_f / (s * length)
    if cos_b >= 1.0:                                  # looks longer than it can be: lay it flat
        xy = d2 / l_f * length if l_f > 0 else np.zeros(2)
        return np.array([xy[0], xy[1], 0.0]), None, True
    z = length * np.sqrt(1.0 - cos_b * cos_b)
    xy = d2 / s
    return np.array([xy[0], xy[1], z]), np.array([xy[0], xy[1], -z]), False


def _choose(joints, segment, parent, child, near, far, references, weights, forced):
    """The depth sign rule: forced by the user, else joint limits, else closeness to the references
    (the pivotal posture's segment vector, or several candidates' with weights)."""
    if far is None:
        return near
    if forced in (1, -1):
        return near if forced == 1 else far
    ok = segment_within_limits(joints, segment, np.stack([joints[parent] + near, joints[parent] + far]))
    if ok[0] != ok[1]:
        return near if ok[0] else far
    ref = references[:, child] - references[:, parent]
    d_near = np.dot(weights, np.linalg.norm(ref - near, axis=1))
    d_far = np.dot(weights, np.linalg.norm(ref - far, axis=1))
    return near if d_near <= d_far else far


@dataclass(frozen=True)
class _MapTerms:
    """The terms of _map_depths' energy for a figure's segments (rows), which do not depend on
    where earlier stages put the parent joints, so all stages' are computed at once; the depth grid
    and its energies with them (but for a perspective, whose energies depend on the parents')."""
    names: list              # the segments' names ("girdle" for a girdle offset)
    parents: np.ndarray      # (R,) parent joints
    direction: np.ndarray    # (R, 2) image directions
    observed: np.ndarray     # (R, 1) image lengths / s
    squared: np.ndarray      # (R, 1) lengths^2
    spread_p: np.ndarray     # (R, 1) 2 sigma_p^2
    spread_r: np.ndarray     # (R, 1, 1) -2 sigma_r^2 (negative: -x / y is x / -y, one operation fewer)
    z_ref: np.ndarray        # (R, 1, K) the references' depths
    weights: np.ndarray      # (K,)
    cap: float               # where a detector's pull stops growing (energy per unit weight)
    detected: tuple | None   # a detector's 3D: (R, 1) depths, weights, 2 sigma_d^2; or None
    perspective: tuple | None  # how the image vectors change with depth (_perspective_terms), or None
    z: np.ndarray            # (R, G) the depth grid
    flat: np.ndarray         # (R, G) ... its image-plane lengths
    e: np.ndarray | None     # (R, G) ... its energies (None: computed stage by stage)

    @classmethod
    def of(cls, segments, d2, lengths, s, references, weights, opts, detected=None, undone=None):
        """segments: [(name, parent, child)]; d2 (R, 2) image vectors in pixels; lengths (R,);
        detected: None, or a detector's 3D guess as detector_pull takes it; undone: None, or the
        perspective the points were undone from (core.perspective.Undone)."""
        parents, children = (np.array([seg[i] for seg in segments]) for i in (1, 2))
        norm = np.hypot(d2[:, 0], d2[:, 1])
        sigma_p = np.hypot(opts.length_noise_px / s, opts.length_noise_rel * lengths)[:, None]
        sigma_r = (opts.reference_spread * lengths)[:, None, None]
        z = lengths[:, None] * _grid(opts.grid)
        terms = cls([n for n, _, _ in segments], parents, d2 / np.where(norm > 0, norm, 1.0)[:, None],
                    (norm / s)[:, None], lengths[:, None] ** 2, 2 * sigma_p ** 2, -2 * sigma_r ** 2,
                    (references[:, children, 2] - references[:, parents, 2]).T[:, None, :], weights, opts.detector_cap,
                    _detected_depths(detected, parents, children, lengths, opts),
                    _perspective_terms(undone, d2, parents, children, s, [n == "girdle" for n, _, _ in segments]),
                    z, None, None)
        flat = terms.projected(z)
        # with a perspective, a stage's energies wait for its parents' depths (_map_depths)
        return replace(terms, flat=flat, e=None if terms.perspective is not None else terms.energy(z, flat))

    def rows(self, part: slice) -> _MapTerms:
        """The terms of the rows `part` (one stage's), as views."""
        def part_of(name, value):
            if name in ("weights", "cap") or value is None:
                return value
            return tuple(v[part] for v in value) if name in ("detected", "perspective") else value[part]
        return _MapTerms(**{f.name: part_of(f.name, getattr(self, f.name)) for f in fields(self)})

    def projected(self, z):                              # (R, G) depths -> image-plane lengths
        return np.sqrt(np.maximum(self.squared - z * z, 0.0))

    def seen(self, z, parent_z=None):                    # (R, G) depths -> the image lengths / s they imply
        if self.perspective is None:
            return self.observed
        # the points were undone at depths z_used; a joint at another depth z' has its undone point
        # moved along its ray by (z_used - z') / D of its image offset from the pelvis
        # (core.perspective): the child at the parent's depth plus z, the parent where it was placed
        d, child_ray, parent_ray, child_used, parent_used = self.perspective
        parent_z = parent_used if parent_z is None else parent_z
        v = d[:, None, :] + child_ray[:, None, :] * (child_used - parent_z - z)[:, :, None] \
            - (parent_ray * (parent_used - parent_z))[:, None, :]
        return np.hypot(v[..., 0], v[..., 1])

    def energy(self, z, flat, parent_z=None):            # (R, G) depths and their projected(z) -> (R, G)
        mix = np.exp((z[:, :, None] - self.z_ref) ** 2 / self.spread_r) @ self.weights
        e = (flat - self.seen(z, parent_z)) ** 2 / self.spread_p - np.log(np.maximum(mix, 1e-300))
        if self.detected is not None:                    # the detector's depth, a capped pull
            z_det, w, spread = self.detected
            e = e + w * np.minimum((z - z_det) ** 2 / spread, self.cap)
        return e


def _perspective_terms(undone, d2, parents, children, s, fixed):
    """_MapTerms.perspective: each segment's image vector / s (R, 2), its child's and parent's
    image change per unit of depth (R, 2) each, and the depths they were undone at (R, 1) each;
    None without a perspective undone."""
    if undone is None:
        return None
    rays = (undone.points - undone.points[J["pelvis"]]) / (undone.distance * s)
    child, parent = rays[children], rays[parents]
    child[fixed] = parent[fixed] = 0.0       # a girdle offset's length is its image extent's (as undone)
    return d2 / s, child, parent, undone.depths[children][:, None], undone.depths[parents][:, None]


def detector_pull(shares, detected, opts):
    """The detector's capped pull (_MapTerms.energy's term) on the nine segments at depth shares
    (..., 9) (depth over length): (..., 9) energies. detected as reconstruct_physical's, with the
    figure's points: (joints (14, 3), confidence (14,), points (14, 2))."""
    share, w = _depth_shares(detected, SEGMENT_PARENT, SEGMENT_CHILD)
    return w * np.minimum((shares - share) ** 2 / (2 * opts.detector_spread ** 2), opts.detector_cap)


def weighed_by_detector(references, weights, detected, opts):
    """The references' (K, 14, 3) weights times the detector's likelihood of each (detector_pull)."""
    d = references[:, SEGMENT_CHILD] - references[:, SEGMENT_PARENT]
    e = detector_pull(d[..., 2] / np.maximum(np.linalg.norm(d, axis=-1), 1e-12), detected, opts).sum(-1)
    out = weights * np.exp(-(e - e.min()))
    return out / out.sum()


def _depth_shares(detected, parents, children):
    """Each segment's depth over its length in the detector's 3D (d_z / |d|), and its weight: the
    lower confidence of its two joints, times how well the guess's image direction agrees with the
    figure's (cos^2 of the angle between them, 0 past 90 degrees: a guess that shows the segment
    elsewhere than the markers do is of another posture); 0 where the detector has no guess."""
    joints, confidence, points = detected
    d = joints[children] - joints[parents]
    norm = np.linalg.norm(d, axis=1)
    known = np.isfinite(norm) & (norm > 0)
    share = np.where(known, d[:, 2] / np.where(known, norm, 1.0), 0.0)
    d2 = points[children] - points[parents]
    across = np.hypot(d[:, 0], d[:, 1]) * np.hypot(d2[:, 0], d2[:, 1])
    cos = np.where(across > 0, (d[:, 0] * d2[:, 0] + d[:, 1] * d2[:, 1]) / np.where(across > 0, across, 1.0), 1.0)
    agree = np.where(np.isfinite(cos), np.maximum(cos, 0.0) ** 2, 0.0)
    return share, np.where(known, np.minimum(confidence[children], confidence[parents]) * agree, 0.0)


def _detected_depths(detected, parents, children, lengths, opts):
    """The detector's depth of each row's segment at the row's length, l_j d_z / |d| of its 3D
    vector d (only its direction is used: the detector's lengths and scale are its own), the weight
    of its pull (_depth_shares) and its 2 sigma_d^2."""
    if detected is None:
        return None
    share, w = _depth_shares(detected, parents, children)
    return (lengths * share)[:, None], w[:, None], (2 * (opts.detector_spread * lengths) ** 2)[:, None]


def _map_depths(joints, terms: _MapTerms, forced, refine: int, limits: bool, frames: dict):
    """The most probable segment vectors given the figure and the references (beyond the paper).

    Eq. (5) trusts the image length exactly, so 2 px of noise or a little
    perspective turns a segment that leans slightly toward the camera flat or
    flips its depth magnitude wildly (dz / dcos(beta) is unbounded near
    beta = 0). Here the depth z in [-l, l] minimises
        (sqrt(l^2 - z^2) - l_F(z) / s)^2 / (2 sigma_p^2)
        - log sum_c w_c exp(-(z - z_c)^2 / (2 sigma_r^2))
        + c_d min((z - z_d)^2 / (2 sigma_d^2), cap)
    (image length with its noise sigma_p, against the references' depths z_c
    as a mixture, and a 2D detector's own 3D guess z_d at its confidence c_d
    where the figure has one, capped so that a wrong guess cannot outvote the
    image and the references together), over depths the joint limits allow;
    the image direction is kept exactly. l_F(z) is the image length with the
    photo's perspective undone for the segment at depth z (its child at the
    parent's placed depth plus z): a perspective image shows a segment
    leaning toward the camera longer than one leaning away, so undoing it at
    one guessed depth for both signs would lay the nearer one too flat.

    terms: the rows of one stage, none of which moves a joint another's limits look at (the
    girdle, the upper limbs, the lower limbs), so all are solved at once; forced [+1, -1 or None].
    limits: whether they have joint limits (the limbs; not the torso and girdle), frames the
    body frames they are tested in (core.limits.stage_within_limits). Returns (R, 3).
    """
    rows = np.arange(len(terms.names))
    z, e = terms.z, terms.e
    parent_z = None
    if terms.perspective is not None:    # the parents are placed now: their own perspective too
        parent_z = joints[terms.parents, 2][:, None]
        e = terms.energy(z, terms.flat, parent_z)
    if limits:                     # each segment's limits at its own grid depths
        child = np.concatenate([joints[terms.parents, None, :2] + terms.direction[:, None] * terms.flat[..., None],
                                (joints[terms.parents, 2][:, None] + z)[..., None]], axis=-1)     # (R, G, 3)
        ok = stage_within_limits(joints, terms.names, child, frames)
        ok |= ~ok.any(1, keepdims=True)  # where no depth is within the limits, the limits cannot choose
        e = np.where(ok, e, np.inf)
    # refine between the best grid depth's neighbours within the limits (the limits are taken to
    # hold between two grid depths that pass them): finer grids, then a parabola's vertex
    i = e.argmin(1)
    below, above = np.maximum(i - 1, 0), np.minimum(i + 1, z.shape[1] - 1)
    if limits:
        below, above = np.where(ok[rows, below], below, i), np.where(ok[rows, above], above, i)
    lo, hi = z[rows, below], z[rows, above]
    for _ in range(refine):
        z = lo[:, None] + (hi - lo)[:, None] * _FINE
        e = terms.energy(z, terms.projected(z), parent_z)
        i = e.argmin(1)
        lo, hi = z[rows, np.maximum(i - 1, 0)], z[rows, np.minimum(i + 1, len(_FINE) - 1)]
    z_best = z[rows, i]
    c = np.minimum(np.maximum(i, 1), z.shape[1] - 2)
    e0, e1, e2 = e[rows, c - 1], e[rows, c], e[rows, c + 1]
    curve = e0 - 2 * e1 + e2
    with np.errstate(invalid="ignore"):
        vertex = (z[rows, c] + 0.5 * (e0 - e2) / np.where(curve > 0, curve, 1.0) * (z[rows, c + 1] - z[rows, c]))[:, None]
        better = (i == c) & (curve > 0) & (terms.energy(vertex, terms.projected(vertex), parent_z)[:, 0] <= e1)
    z_best = np.where(better, vertex[:, 0], z_best)[:, None]
    vec = np.concatenate([terms.direction * terms.projected(z_best), z_best], axis=1)
    for r, f in enumerate(forced):
        if f in (1, -1) and vec[r, 2] * f < 0:
            vec[r, 2] *= -1          # the user's flip: the same lean, mirrored in depth
    return vec


def reconstruct_physical(points: np.ndarray, visible: np.ndarray, lengths: np.ndarray,
                         pivotal: np.ndarray, opts: PhysicalOptions = PhysicalOptions(), scale: float | None = None,
                         references: np.ndarray | None = None, weights: np.ndarray | None = None,
                         detected: tuple | None = None, undone=None) -> PhysicalResult:
    """Rebuild the posture of a figure.

    points:   (14, 2) figure joints on the image plane (U right, V up), pixels
    visible:  (14,) bool
    lengths:  (9,) 3D segment lengths l_j, in the output unit
    pivotal:  (14, 3) the pivotal posture turned to the root direction (camera
              frame), with the same segment lengths, pelvis at the origin
    scale:    s in pixels per unit; by default from the pivotal torso's beta_1 (Eq. 3)
    references, weights: (K, 14, 3) postures like `pivotal` and their weights, whose
              segments vote on depth signs; by default the pivotal posture alone
    detected: None, or a 2D detector's own 3D guess (14, 3) in the camera frame and each joint's
              weight (14,): with the MAP depths, each segment's depth is also pulled toward the
              guess's (beyond the paper; the figure's detector_joints3d)
    undone:   None, or how `points` were undone from a perspective image (core.perspective.Undone):
              with the MAP depths (and opts.perspective_depths), each depth tried is seen by its
              own perspective
    """
    out = np.zeros((14, 3))
    signs, flat = {}, []
    if references is None:
        references, weights = pivotal[None], np.ones(1)
    detected = (*detected, points) if detected is not None and opts.depth == "map" else None
    if detected is not None and opts.detector_reweigh:
        weights = weighed_by_detector(references, weights, detected, opts)
    d_torso = points[J["neck"]] - points[J["pelvis"]]
    if scale is None:                    # Eq. (3), j = 1
        if opts.beta1 == "references":
            ref_torso = references[:, J["neck"]] - references[:, J["pelvis"]]
            cos_b1 = np.dot(weights, np.maximum(np.hypot(ref_torso[:, 0], ref_torso[:, 1])
                                                / np.linalg.norm(ref_torso, axis=1), MIN_COS_BETA1))
        else:
            piv_torso = pivotal[J["neck"]] - pivotal[J["pelvis"]]
            cos_b1 = max(np.hypot(piv_torso[0], piv_torso[1]) / np.linalg.norm(piv_torso), MIN_COS_BETA1)
        scale = np.hypot(*d_torso) / (lengths[0] * cos_b1)
    s = float(scale)

    def segment(j):
        name, parent, child = SEGMENTS[j]
        return name, J[parent], J[child]

    def place(j, vec):
        name, parent, child = segment(j)
        out[child] = out[parent] + vec
        signs[name] = _sign(vec[2])

    def pivotal_direction(j):                            # a hidden segment
        name, parent, child = segment(j)
        target = pivotal[child] - pivotal[parent]
        vec = target / max(np.linalg.norm(target), 1e-12) * lengths[j]
        if opts.depth_signs.get(name) in (1, -1) and vec[2] * opts.depth_signs[name] < 0:
            vec[2] = -vec[2]
        return vec

    def paper_depth(j, d2):                              # Eq. (5), then the sign rule
        name, parent, child = segment(j)
        near, far, is_flat = _depth_candidates(d2, lengths[j], s)
        if is_flat:
            flat.append(name)
        return _choose(out, name, parent, child, near, far, references, weights, opts.depth_signs.get(name))

    frames = {}                    # the limbs' body frames, once the torso and girdle are placed

    def map_depths(terms, forced, limits):
        vecs = _map_depths(out, terms, forced, opts.refine, limits, frames)
        flat.extend(name for name, vec in zip(terms.names, vecs) if name != "girdle" and vec[2] == 0.0)
        return vecs

    # the torso, then the girdle joints it carries, then the limbs (Sec. 3.2.1's order); the limbs
    # in two stages whose segments do not limit one another, so each stage is solved at once
    girdle = [(J[a], J[g]) for a, g in GIRDLE_JOINTS]
    offsets = [pivotal[g] - pivotal[a] for a, g in girdle]
    seen = [i for i, (_, g) in enumerate(girdle) if opts.girdle == "figure" and visible[g]]
    d_girdle = [points[girdle[i][1]] - points[girdle[i][0]] for i in seen]
    stages = [[j for j in stage if visible[segment(j)[1]] and visible[segment(j)[2]]]
              for stage in ((1, 2, 3, 4), (5, 6, 7, 8))]      # the limbs shown
    d_limbs = [[points[segment(j)[2]] - points[segment(j)[1]] for j in shown] for shown in stages]
    if opts.depth == "map":          # the torso and the girdle offsets have no limits: one stage
        # A girdle offset's length is the person's, not the library's (rigs and people differ most
        # there: hips hung lower or wider, shoulders above or below the neck): the figure shows its
        # extent in the image, the references its depth.
        own = [np.hypot(np.hypot(*d) / s, np.dot(weights, references[:, g, 2] - references[:, a, 2]))
               for d, (a, g) in zip(d_girdle, (girdle[i] for i in seen))]
        limbs = stages[0] + stages[1]
        terms = _MapTerms.of([segment(0)] + [("girdle", *girdle[i]) for i in seen] + [segment(j) for j in limbs],
                             np.array([d_torso] + d_girdle + d_limbs[0] + d_limbs[1]),
                             np.array([lengths[0]] + own + list(lengths[limbs])), s, references, weights, opts,
                             detected, undone if opts.perspective_depths else None)
        ends = np.cumsum([1 + len(seen)] + [len(shown) for shown in stages])
        vecs = map_depths(terms.rows(slice(0, ends[0])), [opts.depth_signs.get("torso")] + [None] * len(seen),
                          False)
        place(0, vecs[0])
        for i, vec in zip(seen, vecs[1:]):
            offsets[i] = vec
    else:
        place(0, paper_depth(0, d_torso))
        for i, d2 in zip(seen, d_girdle):    # the nearer of Eq. (5)'s two unless the pivotal's is behind
            near, far, _ = _depth_candidates(d2, np.linalg.norm(offsets[i]), s)
            offsets[i] = near if far is None or np.sign(offsets[i][2]) >= 0 else far
    for (a, g), offset in zip(girdle, offsets):
        out[g] = out[a] + offset
    for n, (stage, shown, d2) in enumerate(zip(((1, 2, 3, 4), (5, 6, 7, 8)), stages, d_limbs)):
        for j in (j for j in stage if j not in shown):
            place(j, pivotal_direction(j))
        if opts.depth == "map" and shown:
            vecs = map_depths(terms.rows(slice(ends[n], ends[n + 1])),
                              [opts.depth_signs.get(SEGMENT_NAMES[j]) for j in shown], True)
        else:
            vecs = [paper_depth(j, d) for j, d in zip(shown, d2)]
        for j, vec in zip(shown, vecs):
            place(j, vec)
    return PhysicalResult(out, s, {n: signs[n] for n in SEGMENT_NAMES}, flat, weights, detected)
