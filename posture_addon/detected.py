"""A detected marker's confidence in a shot, kept per frame (issue 11's detector on issue 10's shots).

Beside its location and hidden state (shot.py), a marker the detector placed on a shot's frames
keys its `posture.confidence` (stepped) and `posture.detected_at`, the location the detector gave
it, keyed as the location is: a marker not moved since reads the same on every frame. Where the two
differ the artist has moved the marker, and its confidence is 1 there (scene.marker_confidence, the
same rule for a still).
"""

from __future__ import annotations

import numpy as np

from ..core.body import JOINTS
from . import keying
from .scene import ImagePlane, marker_confidence, marker_objects, pixels_to_marker_locations

CONFIDENCE, DETECTED_AT = "posture.confidence", "posture.detected_at"


def key_detected(scene, frames, points, confidence, plane: ImagePlane, group):
    """Key the markers' confidence and detected place at `frames` from (F, 14, 2) pixels (NaN: a
    hidden joint, whose place is not keyed) and (F, 14) confidences, in bulk. The markers exist."""
    markers = marker_objects(scene)
    frames = np.asarray(frames, dtype=np.float64)
    points = np.asarray(points, dtype=np.float64)
    for j, name in enumerate(JOINTS):
        ob = markers[name]
        keying.ensure_action(ob, ob.name)
        keying.set_keys(ob, CONFIDENCE, 0, frames, np.asarray(confidence)[:, j], group, interpolation='CONSTANT')
        seen = ~np.isnan(points[:, j, 0])
        at = pixels_to_marker_locations(ob, points[seen, j], plane)
        for i in range(3):
            keying.set_keys(ob, DETECTED_AT, i, frames[seen], at[:, i], group)


def confidence_at(scene, frames) -> np.ndarray:
    """(F, 14) confidence of the markers at each frame: the detector's where a marker is where it
    put it, else 1 (and 1 for a marker never detected)."""
    frames = list(frames)
    out = np.ones((len(frames), len(JOINTS)))
    for j, name in enumerate(JOINTS):
        ob = marker_objects(scene).get(name)
        if ob is None:
            continue
        fcurves = keying.fcurves_of(ob)
        kept = None if fcurves is None else fcurves.find(CONFIDENCE, index=0)
        if kept is None:
            out[:, j] = marker_confidence(ob)
            continue
        loc = [fcurves.find("location", index=i) for i in range(3)]
        at = [fcurves.find(DETECTED_AT, index=i) for i in range(3)]
        for k, f in enumerate(frames):
            here = [c.evaluate(f) if c is not None else ob.location[i] for i, c in enumerate(loc)]
            put = [c.evaluate(f) if c is not None else ob.posture.detected_at[i] for i, c in enumerate(at)]
            moved = max(abs(a - b) for a, b in zip(here, put)) >= 1e-6
            out[k, j] = 1.0 if moved else kept.evaluate(f)
    return out
