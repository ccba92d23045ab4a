"""The scene and core's frames: every conversion of the add-on between pixels, the
reference camera, a rig's armature and the world is here. The maths of a rig's
own frames is core.retarget's, the paper's image plane core.body's.

The reference camera's own axes ARE core's camera frame (CONTRACT §2, §4): a
Blender camera looks down its local -Z with local +X = image right and local
+Y = image up, so local +Z points toward the camera, exactly core's x, y, z.

The image plane is the camera-local plane z = -d (d = Scene.posture.image_distance).
A figure pixel (u right, v down, origin top-left; CONTRACT §3) lies on it at

    x = (u - cx) * k,   y = (cy - v) * k,   z = -d            (camera local)

with k the plane's size of one pixel and (cx, cy) the principal point:
  orthographic  k = ortho_scale / max(W, H), (cx, cy) = (W/2, H/2)
  perspective   k = d / focal_px,             (cx, cy) = the principal point (default the centre)
Back to pixels: orthographic drops z; perspective first slides the point along
its ray from the camera onto the plane (x, y scaled by d / -z).

Markers are empties parented to the camera, so moving the camera carries the
photo and the figure with it; they are read back by projecting through the
camera, so a marker moved off the plane (G in another view) still reads right.

A posed rig is set upright before the camera (its rest "up" along the world's
up, its rest "left" along image right for the front view: core.retarget's
armature -> camera, in the level camera's frame: a camera pitched by p sees
core's joints3d in its own frame, and to_level turns them upright) and then placed where its posed joints best cover the markers
(core.retarget.fit_to_markers: s pixels per armature unit, the pelvis's pixel; the
rig's proportions need not be the person's): orthographic, scaled by s * k
(pixels per unit times plane units per pixel) with the pelvis on that pixel's ray
at half the image distance; perspective, kept at its scale and slid along the
pelvis ray to the depth where the rig's size in pixels is s.

A rig's Actions are read in Blender's world (Z up, a rig faces -Y) and given to
core's library in its frame (Y up, facing +Z, metres): world_to_library.
"""

from __future__ import annotations

import math
import os
import re

import bpy
import numpy as np
from mathutils import Matrix, Vector

from ..core.body import JOINTS, MIRROR_JOINT, SEGMENT_NAMES
from ..core.errors import BadInput
from ..core.figure import FORMAT, parse_figure
from ..core.pitch import in_steps_deg
from ..core.retarget import ZUP_TO_YUP, camera_pitch_deg, level_camera, object_matrix, object_rotation

COLLECTION_NAME = "Posture"
MARKER_PREFIX = "Posture."
CAMERA_NAME = "Posture Camera"
IMAGE_NAME = "Posture Image"
MARKERS = "Posture markers"          # the `where` of BadInput raised about markers
# No rectilinear lens sees much wider than 130 degrees across the diagonal (the widest made are
# about 9 mm on a full-frame camera): a shorter focal length is a typo or a fisheye, which the
# perspective camera does not model.
MAX_FIELD_OF_VIEW = 150.0            # degrees, diagonal


def joint_side(name: str) -> str:
    return "left" if name.startswith("left_") else "right" if name.startswith("right_") else "centre"


# ------------------------------------------------------------------ the image plane

class ImagePlane:
    """Pixels <-> camera-local <-> world, for one reference camera (see module doc)."""

    def __init__(self, camera, width, height, distance):
        self.camera = camera
        self.width, self.height = float(width), float(height)
        self.distance = float(distance)
        self.ortho = camera.data.type == 'ORTHO'
        longer = max(self.width, self.height)
        if self.ortho:
            self.k = camera.data.ortho_scale / longer
            self.cx, self.cy = self.width / 2.0, self.height / 2.0
            self.focal_px = None
        else:
            # read from the camera as it is (sensor fit AUTO: the sensor spans the longer side), so
            # markers are read back through the camera that placed them, whatever the panel now says
            self.focal_px = camera.data.lens * longer / camera.data.sensor_width
            self.k = self.distance / self.focal_px
            self.cx = self.width / 2.0 - camera.data.shift_x * longer
            self.cy = self.height / 2.0 + camera.data.shift_y * longer
        self.matrix = camera.matrix_world.copy()
        self.matrix.normalize()   # no scale: the camera frame is orthonormal
        self.matrix_inv = self.matrix.inverted()

    # camera local
    def pixels_to_local(self, uv, depth=None) -> np.ndarray:
        uv = np.asarray(uv, dtype=np.float64)
        d = self.distance if depth is None else depth
        k = self.k if self.ortho else self.k * d / self.distance
        x = (uv[..., 0] - self.cx) * k
        y = (self.cy - uv[..., 1]) * k
        return np.stack([x, y, np.full_like(x, -d)], axis=-1)

    def local_to_pixels(self, p) -> np.ndarray:
        p = np.asarray(p, dtype=np.float64)
        x, y = p[..., 0], p[..., 1]
        if not self.ortho:
            z = np.where(np.abs(p[..., 2]) > 1e-12, -p[..., 2], 1e-12)
            x, y = x * self.distance / z, y * self.distance / z
        return np.stack([self.cx + x / self.k, self.cy - y / self.k], axis=-1)

    # world
    def world_to_pixels(self, point) -> np.ndarray:
        return self.local_to_pixels(np.array(self.matrix_inv @ Vector(point)))

    def pixels_to_world(self, uv, depth=None) -> Vector:
        return self.matrix @ Vector(self.pixels_to_local(uv, depth).tolist())

    def rotation(self) -> np.ndarray:
        """World directions of core's camera axes: world_dir = R @ core_dir."""
        return np.array(self.matrix.to_3x3())

    def level_rotation(self) -> np.ndarray:
        """World directions of the level camera's axes (the camera's pitch taken out: y is world up)."""
        return level_camera(self.rotation())

    def pitch_deg(self) -> float:
        """How far the camera looks down, as core's given camera.pitch_deg, in core's steps
        (core.pitch.in_steps_deg): a camera tilted to an estimate reads it back as it was."""
        return in_steps_deg(camera_pitch_deg(self.rotation()))

    def to_level(self) -> np.ndarray:
        """3x3 taking core's camera-frame vectors to the level camera's frame (core.pitch.levelled)."""
        return self.level_rotation().T @ self.rotation()

    # a rig before the camera (see module doc)
    def armature_rotation(self, rest) -> np.ndarray:
        """World rotation of a rig's object standing upright (on the world's floor, whatever the
        camera's pitch) before the camera, from its rest joints."""
        return object_rotation(self.level_rotation(), rest)

    def armature_placement(self, px_scale, pelvis_px, rest, pelvis_pose, object_scale):
        """(4x4 world matrix, scale) of a rig px_scale pixels per armature unit whose armature-space
        pelvis `pelvis_pose` lands on pelvis_px; object_scale is the rig's scale now (kept by a
        perspective camera)."""
        if self.ortho:
            scale = float(px_scale) * self.k
            depth = self.distance / 2.0
        else:
            scale = float(object_scale)
            depth = scale * self.distance / (self.k * float(px_scale))
        pelvis_world = np.array(self.pixels_to_world(pelvis_px, depth))
        return object_matrix(self.armature_rotation(rest), scale, pelvis_world, pelvis_pose), scale

    def ray_to_pixels(self, origin, direction):
        """Where a world ray meets the image plane, in pixels; None if it misses."""
        o = np.array(self.matrix_inv @ Vector(origin))
        dv = np.array(self.matrix_inv.to_3x3() @ Vector(direction))
        return ray_plane_pixels(o, dv, self)


def ray_plane_pixels(origin_local, direction_local, plane: ImagePlane):
    """Plain maths of the marker click: a camera-local ray hits z = -d."""
    dz = float(direction_local[2])
    if abs(dz) < 1e-12:
        return None
    t = (-plane.distance - float(origin_local[2])) / dz
    if t < 0:
        return None
    hit = np.asarray(origin_local, dtype=np.float64) + t * np.asarray(direction_local, dtype=np.float64)
    return plane.local_to_pixels(hit)


def armature_to_world(ob, points) -> np.ndarray:
    """(..., 3) points of armature `ob`'s space in the world."""
    points = np.asarray(points, dtype=np.float64)
    m = ob.matrix_world
    return np.array([m @ Vector(p) for p in points.reshape(-1, 3)]).reshape(points.shape)


def world_to_library(points, metres=1.0) -> np.ndarray:
    """Blender world points (Z up, a rig facing -Y) in core's library frame (Y up, facing +Z), metres."""
    return np.asarray(points) @ ZUP_TO_YUP.T * metres


def check_focal(focal_px, width, height):
    """BadInput for a perspective focal length wider than any photo's (MAX_FIELD_OF_VIEW)."""
    shortest = math.hypot(width, height) / 2.0 / math.tan(math.radians(MAX_FIELD_OF_VIEW / 2.0))
    if focal_px < shortest:
        raise BadInput("Reference camera", f"a focal length of {focal_px:g} px sees more than "
                                           f"{MAX_FIELD_OF_VIEW:g} degrees across a {width} x {height} image: "
                                           f"a photo's is at least {math.ceil(shortest)} px")


def image_plane(scene) -> ImagePlane:
    """The scene's image plane; BadInput when there is no reference camera yet."""
    s = scene.posture
    cam = s.camera
    if cam is None or cam.name not in scene.objects:
        raise BadInput("Reference camera", "there is none: load a reference image or import a figure first")
    if s.image_width <= 0 or s.image_height <= 0:
        raise BadInput("Reference camera", "the reference image size is unknown: load a reference image")
    return ImagePlane(cam, s.image_width, s.image_height, s.image_distance)


# ------------------------------------------------------------------ camera and image

def posture_collection(scene):
    coll = bpy.data.collections.get(COLLECTION_NAME)
    if coll is None:
        coll = bpy.data.collections.new(COLLECTION_NAME)
    if coll.name not in scene.collection.children:
        scene.collection.children.link(coll)
    return coll


def configure_camera(scene, width, height):
    """Make (or update) the reference camera for a W x H photo (settings from Scene.posture)."""
    s = scene.posture
    coll = posture_collection(scene)
    cam = s.camera
    if cam is None or cam.name not in scene.objects:
        data = bpy.data.cameras.new(CAMERA_NAME)
        cam = bpy.data.objects.new(CAMERA_NAME, data)
        coll.objects.link(cam)
        # level, looking along +Y like Blender's front view; the rig lands near the origin
        cam.location = (0.0, -s.image_distance / 2.0, 1.0)
        cam.rotation_euler = (math.pi / 2.0, 0.0, 0.0)
        s.camera = cam
    data = cam.data
    data.sensor_fit = 'AUTO'
    data.clip_start = min(0.01, s.image_distance / 100.0)
    data.clip_end = s.image_distance * 4.0
    longer = float(max(width, height))
    if s.projection == 'ORTHO':
        data.type = 'ORTHO'
        data.ortho_scale = s.plane_size
        data.shift_x = data.shift_y = 0.0
    else:
        data.type = 'PERSP'
        data.lens = s.focal_px * data.sensor_width / longer
        cx, cy = (tuple(s.principal_point) if s.use_principal_point else (width / 2.0, height / 2.0))
        data.shift_x = (width / 2.0 - cx) / longer
        data.shift_y = (cy - height / 2.0) / longer
    s.image_width, s.image_height = int(width), int(height)
    scene.render.resolution_x, scene.render.resolution_y = int(width), int(height)
    scene.render.pixel_aspect_x = scene.render.pixel_aspect_y = 1.0
    if scene.camera is None:
        scene.camera = cam
    return cam


def place_image_empty(scene, image):
    """The photo as an image empty on the image plane, parented to the camera."""
    s = scene.posture
    plane = image_plane(scene)
    ob = s.image_object
    if ob is None or ob.name not in scene.objects:
        ob = bpy.data.objects.new(IMAGE_NAME, None)
        posture_collection(scene).objects.link(ob)
        s.image_object = ob
    ob.posture.role = 'IMAGE'
    ob.empty_display_type = 'IMAGE'
    ob.data = image
    ob.empty_image_offset = (-0.5, -0.5)
    ob.empty_image_depth = 'BACK'
    ob.parent = plane.camera
    ob.matrix_parent_inverse = Matrix.Identity(4)
    ob.location = plane.pixels_to_local((plane.width / 2.0, plane.height / 2.0)).tolist()
    ob.rotation_euler = (0.0, 0.0, 0.0)
    ob.scale = (1.0, 1.0, 1.0)
    ob.empty_display_size = plane.k * max(plane.width, plane.height)
    ob.hide_select = True
    follow_scene_frame(ob, scene)
    return ob


SEQUENCE_NAME = re.compile(r"^(.*?)(\d+)(\.[^.]*)?$")     # head, number, suffix


def sequence_numbers(path) -> tuple[int, int]:
    """(the number in the file's name, how many files of consecutive numbers follow from it) of a
    numbered image sequence (frame_0001.png, frame_0002.png, ...); (1, 1) for a name without one."""
    folder, name = os.path.split(path)
    m = SEQUENCE_NAME.match(name)
    if m is None:
        return 1, 1
    head, digits, tail = m.group(1), m.group(2), m.group(3) or ""
    first = int(digits)
    count = 1
    while os.path.isfile(os.path.join(folder, f"{head}{first + count:0{len(digits)}d}{tail}")):
        count += 1
    return first, count


def sequence_paths(path) -> list[str]:
    """The files of a numbered image sequence from `path` on (sequence_numbers' count of them)."""
    folder, name = os.path.split(path)
    m = SEQUENCE_NAME.match(name)
    if m is None:
        return [path]
    head, digits, tail = m.group(1), m.group(2), m.group(3) or ""
    first, count = sequence_numbers(path)
    return [os.path.join(folder, f"{head}{n:0{len(digits)}d}{tail}") for n in range(first, first + count)]


def follow_scene_frame(ob, scene):
    """An image sequence or movie shows the scene's frame: its first image at
    Scene.posture.reference_start, for Scene.posture.reference_frames frames."""
    image, s = ob.data, scene.posture
    if image is None or image.source not in {'SEQUENCE', 'MOVIE'}:
        return
    user = ob.image_user
    user.frame_start = s.reference_start
    user.frame_duration = max(1, s.reference_frames)
    # a sequence's frame n shows the file numbered n + offset: its first file at the first frame
    user.frame_offset = (sequence_numbers(bpy.path.abspath(image.filepath))[0] - 1
                         if image.source == 'SEQUENCE' else 0)
    user.use_auto_refresh = True


# ------------------------------------------------------------------ markers

def marker_objects(scene) -> dict:
    """joint name -> marker object, for the markers in this scene."""
    out = {}
    for ob in scene.objects:
        if ob.type == 'EMPTY' and ob.posture.role == 'MARKER' and ob.posture.joint in JOINTS:
            out.setdefault(ob.posture.joint, ob)
    return out


def marker_local(ob, plane: ImagePlane) -> np.ndarray:
    if ob.parent == plane.camera:
        return np.array((ob.matrix_parent_inverse @ ob.matrix_basis).translation)
    return np.array(plane.matrix_inv @ ob.matrix_world.translation)


def _marker_to_local(ob, plane: ImagePlane) -> np.ndarray:
    """4x4: a marker's `location` -> camera local (through its parent, when not the camera)."""
    m = ob.matrix_parent_inverse
    if ob.parent != plane.camera:
        m = plane.matrix_inv @ (ob.parent.matrix_world @ m if ob.parent is not None else m)
    return np.array(m)


def marker_locations_to_pixels(ob, locations, plane: ImagePlane) -> np.ndarray:
    """(F, 2) pixels of a marker at (F, 3) values of its `location` (its keys on F frames)."""
    m = _marker_to_local(ob, plane)
    return plane.local_to_pixels(np.asarray(locations, dtype=np.float64) @ m[:3, :3].T + m[:3, 3])


def pixels_to_marker_locations(ob, uv, plane: ImagePlane) -> np.ndarray:
    """(F, 3) values of a marker's `location` that put it on (F, 2) pixels, just before the photo."""
    m = np.linalg.inv(_marker_to_local(ob, plane))
    return plane.pixels_to_local(uv, marker_depth(plane)) @ m[:3, :3].T + m[:3, 3]


def read_markers(scene, plane: ImagePlane | None = None, require_all=True):
    """(14, 2) pixels (NaN where hidden) from the markers; BadInput for missing ones."""
    plane = plane or image_plane(scene)
    markers = marker_objects(scene)
    missing = [j for j in JOINTS if j not in markers]
    if missing and require_all:
        raise BadInput(MARKERS, f"no marker for {', '.join(missing)}: place the markers or import a figure")
    points = np.full((len(JOINTS), 2), np.nan)
    for i, name in enumerate(JOINTS):
        ob = markers.get(name)
        if ob is not None and not ob.posture.hidden:
            points[i] = plane.local_to_pixels(marker_local(ob, plane))
    return points


def _style_marker(ob, plane: ImagePlane):
    ob.empty_display_type = 'PLAIN_AXES' if ob.posture.hidden else 'SPHERE'
    ob.empty_display_size = plane.k * max(plane.width, plane.height) * 0.012
    ob.show_name = True
    side = joint_side(ob.posture.joint)
    ob.color = {"left": (0.2, 0.55, 1.0, 1.0), "right": (1.0, 0.3, 0.25, 1.0),
                "centre": (1.0, 0.85, 0.2, 1.0)}[side]


def marker_depth(plane: ImagePlane) -> float:
    """Markers sit just in front of the photo."""
    return plane.distance * 0.999


def write_markers(scene, points, plane: ImagePlane | None = None, confidence=None, guess_3d=None,
                  noise: float | None = None):
    """Create or move the 14 markers to `points` (pixels; NaN = hidden, keeps its position); with a
    detector's (14,) `confidence` and perhaps its (14, 3) `guess_3d` (NaN: none) and how far off its
    markers may be (`noise`, pixels, the figure's marker_noise_px), each keeps them for as long as it
    stays where it is put."""
    plane = plane or image_plane(scene)
    coll = posture_collection(scene)
    markers = marker_objects(scene)
    for i, name in enumerate(JOINTS):
        ob = markers.get(name)
        if ob is None:
            ob = bpy.data.objects.new(MARKER_PREFIX + name, None)
            coll.objects.link(ob)
            ob.posture.role = 'MARKER'
            ob.posture.joint = name
            ob.parent = plane.camera
            ob.matrix_parent_inverse = Matrix.Identity(4)
            ob.location = plane.pixels_to_local((plane.cx, plane.cy), marker_depth(plane)).tolist()
        uv = points[i]
        hidden = bool(np.isnan(uv[0]))
        ob.posture.hidden = hidden
        if not hidden:
            set_marker_pixels(ob, uv, plane)
        if confidence is not None:
            ob.posture.confidence = float(confidence[i])
            ob.posture.detected_at = ob.location
            known = guess_3d is not None and bool(np.all(np.isfinite(guess_3d[i])))
            ob.posture.has_guess_3d = known
            if known:
                ob.posture.guess_3d = [float(v) for v in guess_3d[i]]
            ob.posture.noise = float(noise or 0.0)
        _style_marker(ob, plane)
    return marker_objects(scene)


def _where_detected(ob) -> bool:
    return max(abs(a - b) for a, b in zip(ob.posture.detected_at, ob.location)) < 1e-6


def marker_confidence(ob) -> float:
    """The detector's confidence in a marker while it stays where the detector put it; 1 once the
    artist has moved it (they placed it)."""
    return ob.posture.confidence if _where_detected(ob) else 1.0


def marker_guess_3d(ob):
    """The detector's 3D guess of a marker's joint while the marker stays where the detector put it
    (once moved, the detector was wrong about it); else None."""
    p = ob.posture
    return [float(v) for v in p.guess_3d] if p.has_guess_3d and _where_detected(ob) else None


def markers_noise(markers) -> float | None:
    """The figure's marker_noise_px of the markers as they are (detected_noise)."""
    shown = [ob for ob in markers.values() if not ob.posture.hidden]
    return detected_noise([ob.posture.noise for ob in shown], [_where_detected(ob) for ob in shown])


def detected_noise(noise, where_detected) -> float | None:
    """The figure's marker_noise_px from its shown markers' detector noise (0: placed by hand) and
    whether each stays where the detector put it: the detector's, while most of the markers it
    placed (at least half of those shown) stay there; None once the artist has placed most."""
    detected = [n for n, here in zip(noise, where_detected) if n > 0 and here]
    return float(np.median(detected)) if detected and 2 * len(detected) >= len(noise) else None


def set_marker_pixels(ob, uv, plane: ImagePlane):
    local = plane.pixels_to_local(uv, marker_depth(plane))
    if ob.parent == plane.camera:
        ob.matrix_parent_inverse = Matrix.Identity(4)
        ob.location = local.tolist()
    else:
        ob.matrix_world.translation = plane.matrix @ Vector(local.tolist())


def swapped(points) -> np.ndarray:
    """Left and right exchanged (the commonest labelling mistake)."""
    return np.asarray(points)[MIRROR_JOINT]


# ------------------------------------------------------------------ figure <-> scene

def root_direction_value(scene):
    rd = scene.posture.root_direction
    return "auto" if rd == 'AUTO' else int(rd)


def figure_dict_from_scene(scene, segment_lengths=None, plane: ImagePlane | None = None, points=None,
                           confidence=None, guess_3d=None, noise: float | None = None) -> dict:
    """The figure of the markers as they are, with their confidences, 3D guesses and noise
    (marker_confidence, marker_guess_3d, markers_noise); or of `points`, (14, 2) pixels,
    `confidence`, (14,) or None for sure joints, `guess_3d`, {joint: [x, y, z] or None} or None, and
    `noise` (marker_noise_px) or None: a frame of a shot."""
    s = scene.posture
    plane = plane or image_plane(scene)
    if points is None:
        points = read_markers(scene, plane)
        markers = marker_objects(scene)
        confidence = [marker_confidence(markers[n]) for n in JOINTS]
        guess_3d = {n: marker_guess_3d(markers[n]) for n in JOINTS}
        noise = markers_noise(markers)
    image = {"width": s.image_width, "height": s.image_height}
    if s.image is not None and s.image.filepath:
        image["path"] = bpy.path.abspath(s.image.filepath)
    data = {
        "format": FORMAT,
        "image": image,
        "root_direction": root_direction_value(scene),
        "joints": {n: (None if np.isnan(p[0]) else [float(p[0]), float(p[1])]) for n, p in zip(JOINTS, points)},
        "feet_on_floor": bool(s.feet_on_floor),
    }
    if confidence is not None and min(confidence) < 1.0:
        data["confidence"] = {n: float(c) for n, c in zip(JOINTS, confidence)}
    if guess_3d is not None and any(g is not None for g in guess_3d.values()):
        data["detector_joints3d"] = guess_3d
    if noise is not None:
        data["marker_noise_px"] = noise
    if segment_lengths:
        data["segment_lengths"] = {n: float(segment_lengths[n]) for n in SEGMENT_NAMES if n in segment_lengths}
    if s.camera is not None and s.camera.data.type == 'PERSP':
        check_focal(plane.focal_px, s.image_width, s.image_height)
        data["camera"] = {"focal_px": float(plane.focal_px),
                          "principal_point": [float(plane.cx), float(plane.cy)]}
        if s.pitch_source == 'CAMERA':
            data["camera"]["pitch_deg"] = plane.pitch_deg()
    return data


def figure_from_scene(scene, segment_lengths=None, plane: ImagePlane | None = None):
    """The markers as a validated core Figure (BadInput as core rules it)."""
    return parse_figure(figure_dict_from_scene(scene, segment_lengths, plane), MARKERS)
