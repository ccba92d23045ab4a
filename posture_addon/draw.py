"""The skeleton over the photo: overlay lines between the markers (gpu module), a ring around
each marker a detector was unsure of, and the person box the detector looks in."""

import math

import bpy

from ..core.errors import BadInput
from .physical_links import LINKS
from .scene import image_plane, joint_side, marker_confidence, marker_depth, marker_objects

COLOURS = {"left": (0.25, 0.6, 1.0, 1.0), "right": (1.0, 0.35, 0.25, 1.0), "centre": (1.0, 0.85, 0.2, 1.0)}
FLAG_COLOUR = (1.0, 0.2, 0.9, 1.0)
BOX_COLOUR = (0.3, 1.0, 0.4, 1.0)
FLAG_BELOW = 0.5         # a marker the detector was less sure of is checked first (issue 11)
_handle = None


def flagged_markers(scene) -> list:
    """The markers to check first: placed by the detector below FLAG_BELOW and not moved since."""
    return [ob for ob in marker_objects(scene).values()
            if not ob.posture.hidden and marker_confidence(ob) < FLAG_BELOW]


def flag_rings(scene, segments=16) -> list:
    """[(p0, p1)] in world space: a ring in the camera's image plane around each flagged marker."""
    camera = scene.posture.camera
    if camera is None:
        return []
    right, up = camera.matrix_world.col[0].xyz.normalized(), camera.matrix_world.col[1].xyz.normalized()
    out = []
    for ob in flagged_markers(scene):
        centre, r = ob.matrix_world.translation, 2.0 * ob.empty_display_size * max(ob.matrix_world.to_scale())
        ring = [centre + r * (math.cos(t) * right + math.sin(t) * up)
                for t in (2 * math.pi * i / segments for i in range(segments + 1))]
        out += [(tuple(a), tuple(b)) for a, b in zip(ring, ring[1:])]
    return out


def box_lines(scene) -> list:
    """[(p0, p1)] in world space: the person box's four sides on the image plane, where it is on."""
    s = scene.posture
    if not s.use_box:
        return []
    try:
        plane = image_plane(scene)
    except BadInput:                     # no reference camera (yet): nothing to draw on
        return []
    (x0, y0), (x1, y1) = s.box_min, s.box_max
    corners = [plane.pixels_to_world(uv, marker_depth(plane)) for uv in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
    return [(tuple(a), tuple(b)) for a, b in zip(corners, corners[1:] + corners[:1])]


def skeleton_lines(scene):
    """[(p0, p1, colour)] in world space for every link whose two markers are placed (plain data)."""
    markers = marker_objects(scene)
    out = []
    for a, b in LINKS:
        ma, mb = markers.get(a), markers.get(b)
        if ma is None or mb is None or ma.posture.hidden or mb.posture.hidden:
            continue
        side = joint_side(b) if joint_side(b) != "centre" else joint_side(a)
        out.append((tuple(ma.matrix_world.translation), tuple(mb.matrix_world.translation), COLOURS[side]))
    return out


def draw_skeleton():
    context = bpy.context
    scene = context.scene
    if scene is None or not hasattr(scene, "posture"):
        return
    lines = (skeleton_lines(scene) + [(p0, p1, FLAG_COLOUR) for p0, p1 in flag_rings(scene)]
             + [(p0, p1, BOX_COLOUR) for p0, p1 in box_lines(scene)])
    if not lines:
        return
    import gpu
    from gpu_extras.batch import batch_for_shader
    shader = gpu.shader.from_builtin('POLYLINE_UNIFORM_COLOR')
    region = context.region
    size = (region.width, region.height) if region is not None else (1, 1)
    gpu.state.blend_set('ALPHA')
    gpu.state.depth_test_set('NONE')
    shader.bind()
    shader.uniform_float("viewportSize", size)
    shader.uniform_float("lineWidth", 3.0)
    for colour in (*COLOURS.values(), FLAG_COLOUR, BOX_COLOUR):
        coords = [p for p0, p1, c in lines if c == colour for p in (p0, p1)]
        if not coords:
            continue
        shader.uniform_float("color", colour)
        batch_for_shader(shader, 'LINES', {"pos": coords}).draw(shader)
    gpu.state.blend_set('NONE')


def register():
    global _handle
    if _handle is None and not bpy.app.background:
        _handle = bpy.types.SpaceView3D.draw_handler_add(draw_skeleton, (), 'WINDOW', 'POST_VIEW')


def unregister():
    global _handle
    if _handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_handle, 'WINDOW')
        _handle = None
