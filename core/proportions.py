"""The person's segment lengths l_j, estimated with the pose (beyond the paper).

Eq. (5) turns a segment's image length into its depth through its 3D length
l_j, so wrong lengths give wrong depths. The paper takes them from the user;
a photo has none. Here they are the most probable lengths given

- the image: a segment of length l_j leaning out of the image plane by a depth
  fraction zeta (z = zeta l_j) shows l_j sqrt(1 - zeta^2) s pixels, with the
  noise of the MAP depths (core.physical: 2.8 px and 5%). So an image length
  bounds l_j from below, and where the references know the lean it measures l_j;
- the references (the re-ranked candidates, with their weights): their depth
  fractions zeta_c as a mixture, with the spread of the MAP depths' (0.25). DEV
  preferred a wider one (0.5-1.5, by 2-3 mm), but it was clearly worse on WALK and
  CROSS when measured there, so the depths' model was kept: a choice made after
  seeing those splits, and recorded as such in BENCHMARKS.md;
- the population: each segment's share of the body varies around a mean, the
  log-ratio l_j / (c mu_j) with a spread sigma_j per segment, the size c free.
  The torso's mean is the shoulder-to-hip span (shoulder height less hip height),
  so its prior is on the torso plus its girdle offsets along it (the pelvis's
  height above the hips' midpoint and the shoulders' midpoint's above the neck,
  from the figure): rigs put the pelvis and the neck at different heights of the
  trunk (a CMU "Hips" about 0.08 H above the hip joints and its "Neck" 0.05 H
  below the shoulders; the CC rig's near the hips' and above the shoulders'),
  while their shoulder and hip joints agree;
- mirror segments share one length (left = right), so the better seen side
  measures both;
- whatever the figure knows: given segment lengths are kept exactly (and fix the
  unit), a given person_height fixes the size c;
- how sure the markers are: a segment's image term is weighed by the confidence of
  its less sure joint (CONTRACT §3), so a doubtful marker measures its length less;
- a 2D detector's own 3D guess (the figure's detector_joints3d), where there is one:
  its lean of each segment is one more voice on the depth fraction zeta, the MAP
  depths' capped pull (core.physical.detector_pull) at twice their spread, and the
  references are weighed by how well they agree with it, as there. Only the guess's
  directions are heard, never its lengths: a detector's 3D bones have its model's
  proportions, not the person's. At the MAP depths' spread, a guess far worse than
  MediaPipe's cost DEV 2.8 mm (BENCHMARKS §12).

Each length is searched on a log grid around the starting lengths, its lean
minimised out per grid value (the energy of one segment depends on its own
length only), then the size c and the lengths are solved by a few rounds of
coordinate descent: a few small arrays per figure, a small part of its time.

The means mu_j and spreads are the anthropometric segment fractions of
stature of Drillis & Contini (1966), as tabulated in D. A. Winter, Biomechanics
and Motor Control of Human Movement (4th ed., 2009), Fig. 4.1, and the spread
of segment-to-stature ratios in adult anthropometric surveys (rounded to about
3.5-5% per segment; NASA-STD-3000 Vol. I, Sec. 3, Anthropometry and
Biomechanics, after the ANSUR surveys). They are never
fitted to motion capture. Rigs place the torso's and the shoulders' joints
differently (a mocap "neck" may sit anywhere from the chest to the skull), so
the spread used is `spread` times the people's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .body import JOINT_INDEX as J, SEGMENT_CHILD, SEGMENT_NAMES, SEGMENT_PARENT
from .physical import detector_pull, weighed_by_detector

# Fractions of standing height H (Winter Fig. 4.1, after Drillis & Contini): upper arm 0.186 H
# (shoulder to elbow), forearm 0.146 H, thigh 0.245 H (hip to knee), leg 0.246 H (knee to
# ankle); the torso from the hips' midpoint (0.530 H, greater trochanter) to the neck's base
# (0.818 H, the shoulders' height) is 0.288 H: the shoulder-to-hip span (see estimate's prior).
STATURE_FRACTION = {"torso": 0.288, "upper_arm": 0.186, "lower_arm": 0.146, "upper_leg": 0.245, "lower_leg": 0.246}
# Standing height = (torso + upper leg + lower leg) / 0.779: the rest of it is the head and
# neck above the neck's base (0.182 H) and the ankle's height above the floor (0.039 H).
STANDING_FROM_TORSO_AND_LEG = STATURE_FRACTION["torso"] + STATURE_FRACTION["upper_leg"] + \
    STATURE_FRACTION["lower_leg"]
# The people's spread of each log-ratio l_j / H (coefficients of variation of segment lengths
# relative to stature, adult surveys): the torso varies most (sitting height).
PEOPLE_SPREAD = {"torso": 0.05, "upper_arm": 0.04, "lower_arm": 0.04, "upper_leg": 0.035, "lower_leg": 0.04}

GROUPS = tuple(STATURE_FRACTION)                              # one length per mirror pair
GROUP_OF = np.array([GROUPS.index(n.replace("left_", "").replace("right_", "")) for n in SEGMENT_NAMES])
MEAN = np.array([STATURE_FRACTION[GROUPS[g]] for g in GROUP_OF])     # (9,) fractions of H


@dataclass(frozen=True)
class ProportionsOptions:
    spread: float = 8.0             # x PEOPLE_SPREAD: rigs and labelling differ more than people
    reference_spread: float = 0.25  # spread of the references' depth fractions (as core.physical's)
    length_noise_px: float = 2.8    # image-length noise, pixels (as core.physical's)
    length_noise_rel: float = 0.05  # ... and relative (perspective)
    span: float = 0.7               # the log grid reaches l_j x exp(+-span)
    grid: int = 57                  # lengths tried per segment
    lean_grid: int = 41             # depth fractions tried per length
    rounds: int = 1                 # rounds of estimate -> refit the references at the new lengths
    span_prior: bool = True         # the torso's prior on the shoulder-to-hip span (see estimate)
    detector_spread: float = 0.7    # a detector's 3D leans: spread (twice the MAP depths', chosen on
    detector_cap: float = 2.0       # DEV), cap, and the references reweighed by them (core.physical's)
    detector_reweigh: bool = True


def standing_height(lengths: np.ndarray) -> float:
    """The standing height of a person with these nine lengths (the torso and the mean leg)."""
    leg = lengths[GROUP_OF == GROUPS.index("upper_leg")].mean() + lengths[GROUP_OF == GROUPS.index("lower_leg")].mean()
    return float((lengths[GROUP_OF == 0][0] + leg) / STANDING_FROM_TORSO_AND_LEG)


def starting_lengths(given: dict, person_height: float | None, size: float) -> tuple[np.ndarray, np.ndarray]:
    """(lengths (9,), known (9,) bool): the given lengths (a mirror partner takes its side's), the
    rest the population's means sized by least squares to the given ones, else by the person's
    height, else so that the nine sum to `size`."""
    known = np.array([n in given for n in SEGMENT_NAMES])
    values = np.array([given.get(n, 0.0) for n in SEGMENT_NAMES], dtype=np.float64)
    for j in np.flatnonzero(~known):          # left = right
        partner = [i for i in np.flatnonzero(known) if GROUP_OF[i] == GROUP_OF[j]]
        if partner:
            values[j], known[j] = values[partner[0]], True
    if known.any():
        c = float(np.dot(MEAN[known], values[known]) / np.dot(MEAN[known], MEAN[known]))
    elif person_height is not None:
        c = float(person_height)
    else:
        c = size / MEAN.sum()
    return np.where(known, values, c * MEAN), known


def _lean_energy(zeta, ref_zeta, weights, spread):
    """-log of the references' mixture over depth fractions: (9, Z)."""
    d = zeta[None, :, None] - ref_zeta[:, None, :]                                 # (9, Z, K)
    mix = np.exp(-d * d / (2 * spread * spread)) @ weights
    return -np.log(np.maximum(mix, 1e-300))


def _vertex(e, t, i):
    """The grid minimum i of energies e (G,) at values t refined by a parabola's vertex."""
    if 0 < i < len(t) - 1:
        e0, e1, e2 = e[i - 1], e[i], e[i + 1]
        curve = e0 - 2 * e1 + e2
        if curve > 0:
            return t[i] + 0.5 * (e0 - e2) / curve * (t[1] - t[0])
    return t[i]


def _girdle_along_torso(points, visible, scale, references, weights) -> float:
    """How much longer the shoulder-to-hip span is than the torso, along the torso, in units: the
    pelvis's height above the hips' midpoint plus the shoulders' midpoint's above the neck. The
    figure shows the two offsets in the image (points / s), the references give their depth and the
    torso's direction. 0 when one of those six joints is hidden."""
    ends = [J[n] for n in ("pelvis", "neck", "left_hip", "right_hip", "left_shoulder", "right_shoulder")]
    if not np.all(visible[ends]):
        return 0.0

    def girdle(p):                                         # (..., 14, k) -> (..., k)
        return (0.5 * (p[..., J["left_shoulder"], :] + p[..., J["right_shoulder"], :]) - p[..., J["neck"], :]
                - 0.5 * (p[..., J["left_hip"], :] + p[..., J["right_hip"], :]) + p[..., J["pelvis"], :])

    offset = np.append(girdle(points) / scale, np.dot(weights, girdle(references)[:, 2]))
    torso = np.dot(weights, references[:, J["neck"]] - references[:, J["pelvis"]])
    return float(np.dot(offset, torso) / max(np.linalg.norm(torso), 1e-12))


def estimate(points: np.ndarray, visible: np.ndarray, lengths: np.ndarray, known: np.ndarray, scale: float,
             references: np.ndarray, weights: np.ndarray, size_known: bool = False,
             opts: ProportionsOptions = ProportionsOptions(), confidence=None, detected=None) -> np.ndarray:
    """The most probable segment lengths (9,), starting from `lengths` (the known ones kept).

    points (14, 2) image-plane pixels, scale s in pixels per unit (the references' fit), references
    (K, 14, 3) in the camera frame with weights (K,). size_known: the size c is that of `lengths`
    (a given person_height), else it is free and follows the image; known lengths set the unit.
    confidence (14,): the joints' (None: all 1). detected: None, or a detector's 3D guess as
    core.physical.detector_pull takes it, (joints (14, 3), confidence (14,), points (14, 2)).
    """
    if known.all() or not (np.isfinite(scale) and scale > 0):
        return lengths.copy()
    if known.any():
        # Some lengths given: they fix the unit, not the scale s, which the references were fitted
        # with at the other lengths' guesses (the means, sized to the given ones). Holding the given
        # ones while the rest are measured at that s would keep the guesses' error: a person's arms
        # given, their legs came out 10% short of them (DEV, BENCHMARKS §0). So all are estimated as
        # if none were given, then sized to the given ones, which are kept.
        free = estimate(points, visible, lengths, np.zeros_like(known), scale, references, weights, False, opts,
                        confidence, detected)
        unit = float(np.exp(np.mean(np.log(lengths[known] / free[known]))))
        return np.where(known, lengths, unit * free)
    d = points[SEGMENT_CHILD] - points[SEGMENT_PARENT]
    seen = visible[SEGMENT_PARENT] & visible[SEGMENT_CHILD] & ~known
    observed = np.hypot(d[:, 0], d[:, 1]) / scale                                  # (9,) units
    ref = references[:, SEGMENT_CHILD] - references[:, SEGMENT_PARENT]              # (K, 9, 3)
    ref_zeta = (ref[..., 2] / np.maximum(np.linalg.norm(ref, axis=-1), 1e-12)).T    # (9, K)
    zeta = np.linspace(-1.0, 1.0, opts.lean_grid)
    t = np.linspace(-opts.span, opts.span, opts.grid)
    if detected is not None and opts.detector_reweigh:
        weights = weighed_by_detector(references, weights, detected, opts)
    lean = _lean_energy(zeta, ref_zeta, weights, opts.reference_spread)            # (9, Z)
    if detected is not None:
        lean = lean + detector_pull(np.repeat(zeta[:, None], 9, axis=1), detected, opts).T
    trial = lengths[:, None] * np.exp(t)[None, :]                                  # (9, T)
    sigma = np.hypot(opts.length_noise_px / scale, opts.length_noise_rel * trial)   # (9, T)
    shown = trial[..., None] * np.sqrt(1.0 - zeta * zeta)                          # (9, T, Z)
    image = (shown - observed[:, None, None]) ** 2 / (2 * sigma[..., None] ** 2) + np.log(sigma)[..., None]
    if confidence is not None:
        image = image * np.minimum(confidence[SEGMENT_PARENT], confidence[SEGMENT_CHILD])[:, None, None]
    data = np.where(seen[:, None], (image + lean[:, None, :]).min(-1), 0.0)        # (9, T)
    profile = np.stack([data[GROUP_OF == g].sum(0) for g in range(len(GROUPS))])   # (G, T)

    first = [int(np.flatnonzero(GROUP_OF == g)[0]) for g in range(len(GROUPS))]
    base = np.log(lengths[first] / MEAN[first])            # (G,) log-ratio to the mean at t = 0
    fixed = known[first]
    sd = opts.spread * np.array([PEOPLE_SPREAD[g] for g in GROUPS])
    girdle = _girdle_along_torso(points, visible, scale, references, weights) if opts.span_prior else 0.0

    def ratio(g, shifts):
        """The log-ratio to its mean of what group g's prior is on, at these shifts: the torso's is
        the shoulder-to-hip span, the torso plus its girdle."""
        if g != 0 or girdle == 0.0:
            return base[g] + shifts
        span = np.maximum(lengths[first[0]] * np.exp(shifts) + girdle, 1e-3 * lengths[first[0]])
        return np.log(span / MEAN[first[0]])

    shift = np.zeros(len(GROUPS))
    log_c = float(np.mean(base)) if size_known else None
    for _ in range(4):                                     # size c <-> lengths, coordinate descent
        at = np.array([ratio(g, shift[g]) for g in range(len(GROUPS))])
        c = log_c if size_known else float(np.sum(at / sd ** 2) / np.sum(1 / sd ** 2))
        for g in np.flatnonzero(~fixed):
            e = profile[g] + (ratio(g, t) - c) ** 2 / (2 * sd[g] ** 2)
            shift[g] = _vertex(e, t, int(e.argmin()))
    out = np.where(known, lengths, lengths * np.exp(shift[GROUP_OF]))
    return out * (standing_height(lengths) / standing_height(out)) if size_known else out
