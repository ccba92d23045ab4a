"""The measures of the evaluation protocol (CONTRACT §7), exactly as written there."""

from __future__ import annotations

import numpy as np

from .body import PERSON_HEIGHT, segment_vectors


def kabsch(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The proper rotation R minimising sum |R a_i - b_i|^2 over rows a of source, b of target."""
    u, _, vt = np.linalg.svd(source.T @ target)
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    return (u @ np.diag([1.0, 1.0, d]) @ vt).T


def similarity_align(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """source (n, 3) moved by the best rotation, translation and scale onto target (Umeyama)."""
    mu_s, mu_t = source.mean(0), target.mean(0)
    a, b = source - mu_s, target - mu_t
    rot = kabsch(a, b)
    rotated = a @ rot.T
    var = np.sum(a * a)
    scale = np.sum(rotated * b) / var if var > 0 else 0.0
    return scale * rotated + mu_t


def nrmse(estimate: np.ndarray, truth: np.ndarray, height: float, rescale: bool = False) -> float:
    """sqrt(mean_j |R e_j - t_j|^2) / height over the nine segment vectors, R by Kabsch (no scale).
    rescale: the estimate's unit is unknown (no segment lengths, CONTRACT §7.1), so the rotated e_j
    are first scaled by the one factor that best fits them to t_j (least squares)."""
    e, t = segment_vectors(estimate), segment_vectors(truth)
    rotated = e @ kabsch(e, t).T
    if rescale:
        norm = np.sum(rotated * rotated)
        rotated = rotated * (np.sum(rotated * t) / norm if norm > 0 else 0.0)
    return float(np.sqrt(np.mean(np.sum((rotated - t) ** 2, axis=1))) / height)


def segment_angle_error_deg(estimate: np.ndarray, truth: np.ndarray) -> float:
    """The mean over the nine segments of the angle between R e_j and t_j, degrees, R the Kabsch
    rotation of nRMSE (what a rig shows, whatever its proportions). A zero-length estimated
    segment is 90 degrees off (no direction)."""
    e, t = segment_vectors(estimate), segment_vectors(truth)
    rotated = e @ kabsch(e, t).T
    norms = np.linalg.norm(rotated, axis=1) * np.linalg.norm(t, axis=1)
    cos = np.where(norms > 0, np.sum(rotated * t, axis=1) / np.where(norms > 0, norms, 1.0), 0.0)
    return float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))).mean())


def pa_mpjpe_mm(estimate: np.ndarray, truth: np.ndarray, height: float) -> float:
    """Mean per-joint error after similarity alignment, in mm with the person scaled to PERSON_HEIGHT."""
    aligned = similarity_align(estimate, truth)
    return float(np.mean(np.linalg.norm(aligned - truth, axis=1)) * PERSON_HEIGHT / height * 1000.0)


def depth_sign_counts(estimate: np.ndarray, truth: np.ndarray) -> tuple[int, int]:
    """(correct, counted): segments whose true depth extent exceeds 10% of their true length,
    and of those, the ones whose estimated sign of z_child - z_parent matches (flat is wrong)."""
    e, t = segment_vectors(estimate), segment_vectors(truth)
    counted = np.abs(t[:, 2]) > 0.1 * np.linalg.norm(t, axis=1)
    correct = counted & (np.sign(e[:, 2]) == np.sign(t[:, 2])) & (e[:, 2] != 0)
    return int(correct.sum()), int(counted.sum())


def no_answer(truth: np.ndarray) -> np.ndarray:
    """What a failed figure is scored as: every joint at the pelvis."""
    return np.repeat(truth[:1], len(truth), axis=0)


def length_ratio_error(estimate: np.ndarray, truth: np.ndarray) -> float:
    """The mean over the nine segments of |r_e - r_t| / r_t, r a segment's length over the sum of
    the nine: how far the estimate's proportions are from the person's, whatever the unit."""
    e, t = (np.linalg.norm(segment_vectors(p), axis=1) for p in (estimate, truth))
    if e.sum() <= 0:
        return 1.0
    return float(np.mean(np.abs(e / e.sum() - t / t.sum()) / (t / t.sum())))


# ---------------------------------------------------------------- in time (CONTRACT §7.2)

def _pelvis_centred(frames: np.ndarray) -> np.ndarray:
    frames = np.asarray(frames, dtype=np.float64)
    return frames - frames[:, :1]


def acceleration_errors_mm(estimates: np.ndarray, truths: np.ndarray, height: float) -> tuple[float, float]:
    """(error, truth's own): the mean over joints and frames of |a_est - a_true| and of |a_true|, in mm per
    frame^2 for a person scaled to PERSON_HEIGHT, a(t) = x(t+1) - 2 x(t) + x(t-1) on the joints of
    (T, 14, 3) postures, pelvis-centred in each frame's camera frame. The estimate's unit is unknown,
    so it is first scaled by the one factor that best fits all its frames to the truth (least squares).
    The pelvis counts among the 14 joints (its acceleration is 0 in both). NaN below three frames."""
    e, t = _pelvis_centred(estimates), _pelvis_centred(truths)
    if len(t) < 3:
        return float("nan"), float("nan")
    norm = np.sum(e * e)
    e = e * (np.sum(e * t) / norm if norm > 0 else 0.0)
    a_e, a_t = (x[2:] - 2.0 * x[1:-1] + x[:-2] for x in (e, t))
    mm = PERSON_HEIGHT / height * 1000.0
    return (float(np.mean(np.linalg.norm(a_e - a_t, axis=-1)) * mm),
            float(np.mean(np.linalg.norm(a_t, axis=-1)) * mm))


def _kept_depth_signs(truths: np.ndarray):
    """Per consecutive pair of frames and segment: whether the segment's true depth extent exceeds 10% of
    its length in both frames, and the true signs of z_child - z_parent."""
    t = segment_vectors(np.asarray(truths, dtype=np.float64))
    deep = np.abs(t[..., 2]) > 0.1 * np.linalg.norm(t, axis=-1)
    sign = np.sign(t[..., 2])
    return deep[1:] & deep[:-1], sign


def spurious_flips_per_second(estimates: np.ndarray, truths: np.ndarray, fps: float = 30.0) -> float:
    """Changes of an estimated segment's depth sign between consecutive frames where the truth keeps its
    sign (segments deep in both frames, as depth_sign_counts counts them; an estimated flat segment is a
    change), over the nine segments, per second of the clip ((T - 1) / fps). NaN below two frames."""
    if len(truths) < 2:
        return float("nan")
    deep, true_sign = _kept_depth_signs(truths)
    kept = deep & (true_sign[1:] == true_sign[:-1])
    e = np.sign(segment_vectors(np.asarray(estimates, dtype=np.float64))[..., 2])
    changed = (e[1:] != e[:-1]) | (e[1:] == 0) | (e[:-1] == 0)
    return float(np.sum(kept & changed) / ((len(truths) - 1) / fps))


def true_flips_per_second(truths: np.ndarray, fps: float = 30.0) -> float:
    """The truth's own depth-sign changes between consecutive frames, over the segments deep in both
    frames, per second (for scale beside spurious_flips_per_second). NaN below two frames."""
    if len(truths) < 2:
        return float("nan")
    deep, sign = _kept_depth_signs(truths)
    return float(np.sum(deep & (sign[1:] != sign[:-1])) / ((len(truths) - 1) / fps))
