"""A shot in the scene: markers keyed frame by frame, its skipped frames, its figures (issue 10).

Each marker (an empty parented to the reference camera, scene.py) keys its `location` and its
`posture.hidden` per frame. Locations are keyed LINEAR, so a frame between two keys has its
markers on the straight line between them, never past them (the artist may change that in the
Graph Editor); `hidden` is stepped (CONSTANT). A frame's markers are read by evaluating those
fcurves (scene.py converts a marker's `location` to pixels through the camera), so the scene
frame does not change, and a panning camera carries its markers along.

The shot's frames are those from the first marker key to the last (the keys and the frames
between them), within the scene's range or a given one. A frame can be skipped: it is listed in
Scene.posture.skipped_frames (Skip Frame) and goes to core as a skipped figure.
"""

from __future__ import annotations

import numpy as np

from ..core.body import JOINTS
from ..core.errors import BadInput
from ..core.figure import parse_figure
from . import keying
from .detected import confidence_at, guess_3d_at, noise_at
from .scene import (MARKERS, ImagePlane, figure_dict_from_scene, marker_locations_to_pixels, marker_objects,
                    pixels_to_marker_locations, read_markers)

HIDDEN = "posture.hidden"
GROUP = "Posture Marker"


def _channel(fcurves, path, index):
    return None if fcurves is None else fcurves.find(path, index=index)


def keyed_frames(scene) -> list[int]:
    """Every frame at which a marker has a key, sorted."""
    frames = set()
    for ob in marker_objects(scene).values():
        fcurves = keying.fcurves_of(ob)
        for fc in fcurves or ():
            if fc.data_path in ("location", HIDDEN):
                frames.update(int(round(k.co[0])) for k in fc.keyframe_points)
    return sorted(frames)


def shot_frames(scene, start=None, end=None) -> list[int]:
    """The shot's frames within [start, end] (default the scene's range); BadInput where the
    markers have no keys there."""
    keyed = keyed_frames(scene)
    start = scene.frame_start if start is None else start
    end = scene.frame_end if end is None else end
    if not keyed:
        raise BadInput(MARKERS, "no marker is keyed: key the markers (Key Markers) or import a folder of figures")
    if end < start:
        raise BadInput("Frame range", f"ends at {end} before it starts at {start}")
    frames = list(range(max(start, keyed[0]), min(end, keyed[-1]) + 1))
    if not frames:
        raise BadInput(MARKERS, f"no marker is keyed within frames {start} to {end} "
                                f"(the keys run from {keyed[0]} to {keyed[-1]})")
    return frames


def markers_at(scene, frames, plane: ImagePlane) -> np.ndarray:
    """(F, 14, 2) pixels of the markers at each frame (NaN where hidden, or no marker)."""
    frames = list(frames)
    out = np.full((len(frames), len(JOINTS), 2), np.nan)
    markers = marker_objects(scene)
    for j, name in enumerate(JOINTS):
        ob = markers.get(name)
        if ob is None:
            continue
        fcurves = keying.fcurves_of(ob)
        loc = [_channel(fcurves, "location", i) for i in range(3)]
        hid = _channel(fcurves, HIDDEN, 0)
        locations = np.array([[c.evaluate(f) if c is not None else ob.location[i] for i, c in enumerate(loc)]
                              for f in frames])
        hidden = np.array([hid.evaluate(f) > 0.5 if hid is not None else ob.posture.hidden for f in frames])
        pixels = marker_locations_to_pixels(ob, locations, plane)
        out[~hidden, j] = pixels[~hidden]
    return out


def key_marker(ob, frames, points, plane: ImagePlane):
    """Key one marker at `frames` from (F, 2) pixels, NaN = hidden on that frame (its location is
    then not keyed, so it interpolates between its visible frames)."""
    frames = np.asarray(frames, dtype=np.float64)
    points = np.asarray(points, dtype=np.float64)
    keying.ensure_action(ob, ob.name)
    seen = ~np.isnan(points[:, 0])
    locations = pixels_to_marker_locations(ob, points[seen], plane)
    for i in range(3):
        keying.set_keys(ob, "location", i, frames[seen], locations[:, i], GROUP)
    keying.set_keys(ob, HIDDEN, 0, frames, (~seen).astype(np.float64), GROUP, interpolation='CONSTANT')


def key_markers(scene, frames, points, plane: ImagePlane):
    """Key the 14 markers at `frames` from (F, 14, 2) pixels (key_marker). The markers must exist
    (scene.write_markers)."""
    markers = marker_objects(scene)
    points = np.asarray(points, dtype=np.float64)
    for j, name in enumerate(JOINTS):
        key_marker(markers[name], frames, points[:, j], plane)


def key_if_shot(scene, plane: ImagePlane):
    """Markers placed or swapped on a frame of a shot (markers already keyed) are keyed there, or a
    change of frame would put them back."""
    if keyed_frames(scene):
        key_markers(scene, [scene.frame_current], read_markers(scene, plane)[None], plane)


def skipped(scene) -> set[int]:
    return {f.frame for f in scene.posture.skipped_frames}


def set_skipped(scene, frames, skip: bool):
    """Add `frames` to the skipped frames (skip) or take them out."""
    listed = scene.posture.skipped_frames
    frames = set(frames)
    for i in reversed(range(len(listed))):
        if listed[i].frame in frames:
            listed.remove(i)
    if skip:
        for f in sorted(frames):
            listed.add().frame = f


def shot_figures(scene, frames, plane: ImagePlane, segment_lengths=None) -> list:
    """The figure of each frame (core.figure.Figure, `frame` its scene frame), in order: a skipped
    frame's is marked skip; a frame whose markers core refuses is the one-line reason (a str), as
    core.sequence takes it."""
    points = markers_at(scene, frames, plane)
    confidence = confidence_at(scene, frames)
    guesses = guess_3d_at(scene, frames)
    noise = noise_at(scene, frames, points)
    skip = skipped(scene)
    out = []
    for frame, p, c, g, n in zip(frames, points, confidence, guesses, noise):
        where = f"frame {frame}"
        data = figure_dict_from_scene(scene, segment_lengths, plane, p, c, g, n)
        data["frame"] = int(frame)
        if frame in skip:
            data["skip"] = True
        try:
            out.append(parse_figure(data, where))
        except BadInput as exc:
            out.append(exc.problem)     # the report names the frame
    return out
