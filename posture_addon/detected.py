"""A detected marker's confidence and 3D guess in a shot, kept per frame (issue 11's detector on
issue 10's shots).

Beside its location and hidden state (shot.py), a marker the detector placed on a shot's frames
keys its `posture.confidence` (stepped) and `posture.detected_at`, the location the detector gave
it, keyed as the location is: a marker not moved since reads the same on every frame. Where the two
differ the artist has moved the marker, and its confidence is 1 there (scene.marker_confidence, the
same rule for a still). The detector's 3D guess of the joint (the figure's detector_joints3d) is
keyed stepped beside them, and counts only where the marker was not moved (scene.marker_guess_3d);
so is how far off the detector's markers may be (`posture.noise`, the figure's marker_noise_px),
which a frame's figure says while most of its markers were not moved (scene.detected_noise).
"""

from __future__ import annotations

import numpy as np

from ..core.body import JOINTS
from . import keying
from .scene import (ImagePlane, detected_noise, marker_confidence, marker_guess_3d, marker_objects,
                    pixels_to_marker_locations)

CONFIDENCE, DETECTED_AT, NOISE = "posture.confidence", "posture.detected_at", "posture.noise"
HAS_GUESS, GUESS = "posture.has_guess_3d", "posture.guess_3d"


def key_detected(scene, frames, points, confidence, plane: ImagePlane, group, guess_3d=None, noise=None):
    """Key the markers' confidence and detected place at `frames` from (F, 14, 2) pixels (NaN: a
    hidden joint, whose place is not keyed) and (F, 14) confidences, the detector's 3D guess from
    (F, 14, 3) (NaN: none) and its markers' noise from (F,) pixels (0: unknown) where given, in
    bulk. The markers exist."""
    markers = marker_objects(scene)
    frames = np.asarray(frames, dtype=np.float64)
    points = np.asarray(points, dtype=np.float64)
    for j, name in enumerate(JOINTS):
        ob = markers[name]
        keying.ensure_action(ob, ob.name)
        keying.set_keys(ob, CONFIDENCE, 0, frames, np.asarray(confidence)[:, j], group, interpolation='CONSTANT')
        if noise is not None:
            keying.set_keys(ob, NOISE, 0, frames, np.asarray(noise, dtype=np.float64), group, interpolation='CONSTANT')
        seen = ~np.isnan(points[:, j, 0])
        at = pixels_to_marker_locations(ob, points[seen, j], plane)
        for i in range(3):
            keying.set_keys(ob, DETECTED_AT, i, frames[seen], at[:, i], group)
        if guess_3d is not None:
            guess = np.asarray(guess_3d, dtype=np.float64)[:, j]
            known = np.all(np.isfinite(guess), axis=1)
            keying.set_keys(ob, HAS_GUESS, 0, frames, known.astype(np.float64), group, interpolation='CONSTANT')
            for i in range(3):
                keying.set_keys(ob, GUESS, i, frames[known], guess[known, i], group, interpolation='CONSTANT')


def _where_detected(ob, fcurves, frames) -> list:
    """Per frame, whether the marker is where the detector put it (not moved by the artist since)."""
    loc = [None if fcurves is None else fcurves.find("location", index=i) for i in range(3)]
    at = [None if fcurves is None else fcurves.find(DETECTED_AT, index=i) for i in range(3)]
    out = []
    for f in frames:
        here = [c.evaluate(f) if c is not None else ob.location[i] for i, c in enumerate(loc)]
        put = [c.evaluate(f) if c is not None else ob.posture.detected_at[i] for i, c in enumerate(at)]
        out.append(max(abs(a - b) for a, b in zip(here, put)) < 1e-6)
    return out


def _markers_keyed(scene, path):
    """(joint index, marker, its fcurves or None, its channel `path` or None) of each marker."""
    for j, name in enumerate(JOINTS):
        ob = marker_objects(scene).get(name)
        if ob is not None:
            fcurves = keying.fcurves_of(ob)
            yield j, ob, fcurves, None if fcurves is None else fcurves.find(path, index=0)


def confidence_at(scene, frames) -> np.ndarray:
    """(F, 14) confidence of the markers at each frame: the detector's where a marker is where it
    put it, else 1 (and 1 for a marker never detected)."""
    frames = list(frames)
    out = np.ones((len(frames), len(JOINTS)))
    for j, ob, fcurves, kept in _markers_keyed(scene, CONFIDENCE):
        if kept is None:
            out[:, j] = marker_confidence(ob)
            continue
        for k, (f, here) in enumerate(zip(frames, _where_detected(ob, fcurves, frames))):
            out[k, j] = kept.evaluate(f) if here else 1.0
    return out


def guess_3d_at(scene, frames) -> list:
    """Per frame, the detector's 3D guesses {joint: [x, y, z] or None} (scene.marker_guess_3d's
    rule: none for a marker moved since), or None where no marker has one."""
    frames = list(frames)
    out = [{} for _ in frames]
    for name in JOINTS:
        ob = marker_objects(scene).get(name)
        fcurves = None if ob is None else keying.fcurves_of(ob)
        has = None if fcurves is None else fcurves.find(HAS_GUESS, index=0)
        guess = [None if has is None else fcurves.find(GUESS, index=i) for i in range(3)]
        if has is None or None in guess:
            still = marker_guess_3d(ob) if ob is not None else None
            for row in out:
                row[name] = still
            continue
        for row, f, here in zip(out, frames, _where_detected(ob, fcurves, frames)):
            row[name] = [c.evaluate(f) for c in guess] if here and has.evaluate(f) > 0.5 else None
    return [row if any(v is not None for v in row.values()) else None for row in out]


def noise_at(scene, frames, points) -> list:
    """Per frame, the figure's marker_noise_px (scene.detected_noise over the markers shown there,
    (F, 14, 2) `points`, NaN where hidden), or None."""
    frames = list(frames)
    noise = np.zeros((len(frames), len(JOINTS)))
    here = np.zeros((len(frames), len(JOINTS)), dtype=bool)
    for j, ob, fcurves, kept in _markers_keyed(scene, NOISE):
        noise[:, j] = [kept.evaluate(f) for f in frames] if kept is not None else ob.posture.noise
        if noise[:, j].any():
            here[:, j] = _where_detected(ob, fcurves, frames)
    shown = ~np.isnan(np.asarray(points)[:, :, 0])
    return [detected_noise(n[s], h[s]) for n, h, s in zip(noise, here, shown)]
