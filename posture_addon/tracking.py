"""Markers carried forward with Blender's own tracker (movie clip tracking, issue 10).

The reference sequence or movie is also loaded as a MovieClip (Scene.posture.clip), starting at
the scene frame the reference does. Each marker gets a track named after its joint; tracking from a
frame anchors it where the marker is on that frame (its other markers dropped) and runs
bpy.ops.clip.track_markers forward; what it followed is keyed on the marker, and a lost track
hides its marker from the frame it was lost on. Blender's defaults lose most tracks on a moving person; these
settings kept 14 of 14 over 20 frames of a rendered walk (issue 10): each frame matched against the
previous one (PREV_FRAME), a 31 px pattern, no minimum correlation, brute-force search first.

The operator needs a clip editor: it runs with a window's largest area switched to CLIP_EDITOR (and
switched back), inside context.temp_override, so it also runs headless. A drifting marker is
re-anchored by moving it on the frame where it drifted and tracking again from there.
"""

from __future__ import annotations

import bpy

from ..core.errors import BadInput

WHERE = "Track markers"
TRACK_PREFIX = "Posture "
PATTERN_PX = 31
SEARCH_PX = 71


def reference_clip(scene):
    """The reference as a movie clip (loaded once, kept on Scene.posture.clip); BadInput for a still."""
    s = scene.posture
    image = s.image
    if image is None or image.source not in {'SEQUENCE', 'MOVIE'}:
        raise BadInput(WHERE, "the reference is not a sequence or a movie: load one (Load Reference Image)")
    path = bpy.path.abspath(image.filepath)
    clip = s.clip
    if clip is None or bpy.path.abspath(clip.filepath) != path:
        try:
            clip = bpy.data.movieclips.load(path, check_existing=True)
        except RuntimeError as exc:
            raise BadInput(path, f"cannot read it as a movie clip ({exc})") from None
        if tuple(clip.size) != (s.image_width, s.image_height):
            size = tuple(clip.size)
            bpy.data.movieclips.remove(clip)
            raise BadInput(path, f"the clip is {size[0]} x {size[1]} px but the reference image is "
                                 f"{s.image_width} x {s.image_height} px")
        s.clip = clip
    clip.frame_start = s.reference_start
    return clip


def clip_frame(clip, frame) -> int:
    """A scene frame's frame in the clip (the clip's markers count from its own first frame, 1)."""
    return frame - clip.frame_start + 1


def _anchor(clip, joint, frame, uv):
    """The joint's track anchored at uv (pixels) on `frame`, its other markers dropped: the tracker
    predicts a marker's motion from the frames before, and a re-anchored marker's jump is no motion."""
    w, h = clip.size
    tracks = clip.tracking.tracks
    name = TRACK_PREFIX + joint
    track = tracks.get(name)
    cf = clip_frame(clip, frame)
    if track is None:
        track = tracks.new(name=name, frame=frame)   # a scene frame, unlike the markers' own
    for other in [m.frame for m in track.markers]:
        track.markers.delete_frame(other)
    marker = track.markers.insert_frame(cf, co=(uv[0] / w, 1.0 - uv[1] / h))
    marker.mute = False
    a, b = PATTERN_PX / 2.0 / w, PATTERN_PX / 2.0 / h
    marker.pattern_corners = ((-a, -b), (a, -b), (a, b), (-a, b))
    marker.search_min = (-SEARCH_PX / 2.0 / w, -SEARCH_PX / 2.0 / h)
    marker.search_max = (SEARCH_PX / 2.0 / w, SEARCH_PX / 2.0 / h)
    track.pattern_match = 'PREV_FRAME'
    track.correlation_min = 0.0
    track.use_brute = True
    track.motion_model = 'Loc'
    track.frames_limit = 0
    track.hide = track.lock = False
    track.select = True
    return track


def _clip_editor(context):
    """(window, area) to track in: the largest area of the window (not the one the operator runs
    from, when there is another)."""
    window = context.window or context.window_manager.windows[0]
    areas = [a for a in window.screen.areas if a != context.area] or list(window.screen.areas)
    return window, max(areas, key=lambda a: a.width * a.height)


def _run_tracker(context, clip, start, end):
    scene = context.scene
    window, area = _clip_editor(context)
    kept = (area.type, scene.frame_current, scene.frame_end)
    try:
        area.type = 'CLIP_EDITOR'
        space = area.spaces.active
        space.clip = clip
        region = next(r for r in area.regions if r.type == 'WINDOW')
        scene.frame_end = end            # the tracker stops at the scene's end
        scene.frame_set(start)
        space.clip_user.frame_current = start   # the tracker starts here (a redraw would set it)
        with context.temp_override(window=window, screen=window.screen, area=area, region=region):
            bpy.ops.clip.track_markers(backwards=False, sequence=True)
    finally:
        area.type = kept[0]
        scene.frame_end = kept[2]
        scene.frame_set(kept[1])


def track_forward(context, clip, anchors: dict, start: int, end: int) -> dict:
    """Track each joint of `anchors` ({joint: (u, v) pixels on frame `start`}) to frame `end`.
    Returns {joint: (frames followed after start, [(u, v)], the frame it was lost on or None)}."""
    for track in clip.tracking.tracks:
        track.select = False
    tracks = {joint: _anchor(clip, joint, start, uv) for joint, uv in anchors.items()}
    _run_tracker(context, clip, start, end)
    w, h = clip.size
    out = {}
    for joint, track in tracks.items():
        frames, points, lost = [], [], None
        for frame in range(start + 1, end + 1):
            m = track.markers.find_frame(clip_frame(clip, frame), exact=True)
            if m is None or m.mute:
                lost = frame
                break
            frames.append(frame)
            points.append((m.co[0] * w, (1.0 - m.co[1]) * h))
        out[joint] = (frames, points, lost)
    return out
