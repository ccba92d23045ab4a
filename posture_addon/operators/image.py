"""Step 1: the reference image (a photo, an image sequence or a movie) and its camera."""

import os

import bpy
from bpy.props import BoolProperty, EnumProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from ...core.errors import BadInput
from .. import scene as sc
from ._base import guarded


def _check_camera(scene, projection, width, height):
    if projection == 'PERSP':
        sc.check_focal(scene.posture.focal_px, width, height)


def _load_image(path, scene, projection, sequence=False):
    """(the image, its width, its height), checked (with the camera it will get) before the scene
    changes; a movie file loads as a movie, `sequence` makes the file the first of a numbered image
    sequence (whose size then reads 0 until the image is shown: it is read before)."""
    if not os.path.isfile(path):
        raise BadInput(path, "no such image file")
    before = set(bpy.data.images)
    try:
        image = bpy.data.images.load(path, check_existing=True)
    except RuntimeError as exc:
        raise BadInput(path, f"cannot read the image ({exc})") from None
    try:
        w, h = image.size
        if w <= 0 or h <= 0:
            raise BadInput(path, "cannot read the image (unknown format or empty)")
        _check_camera(scene, projection, w, h)
        if sequence and image.source == 'FILE':
            image.source = 'SEQUENCE'
    except BadInput:
        if image not in before:
            bpy.data.images.remove(image)
        raise
    return image, w, h


def _frames(image, path) -> int:
    """How many frames the reference has."""
    if image.source == 'MOVIE':
        return max(1, image.frame_duration)
    if image.source == 'SEQUENCE':
        return sc.sequence_numbers(path)[1]
    return 1


def _reconfigure(scene, width, height):
    """Camera for a W x H image; the markers keep their pixels."""
    points = None
    if scene.posture.camera is not None and scene.posture.image_width > 0 and sc.marker_objects(scene):
        points = sc.read_markers(scene, require_all=False)
        hidden = {j for j, ob in sc.marker_objects(scene).items() if ob.posture.hidden}
    sc.configure_camera(scene, width, height)
    if scene.posture.image is not None:
        sc.place_image_empty(scene, scene.posture.image)
    if points is not None:
        markers = sc.marker_objects(scene)
        plane = sc.image_plane(scene)
        for i, name in enumerate(sc.JOINTS):
            if name in markers and name not in hidden and points[i][0] == points[i][0]:
                sc.set_marker_pixels(markers[name], points[i], plane)
                sc._style_marker(markers[name], plane)


class POSTURE_OT_load_image(bpy.types.Operator, ImportHelper):
    """Load the reference photo and put it before a reference camera made for it"""
    bl_idname = "posture.load_image"
    bl_label = "Load Reference Image"
    bl_options = {'REGISTER', 'UNDO'}

    filter_glob: StringProperty(default="*.png;*.jpg;*.jpeg;*.tif;*.tiff;*.bmp;*.exr;*.webp;"
                                        "*.mp4;*.mov;*.avi;*.mkv;*.webm", options={'HIDDEN'})
    sequence: BoolProperty(name="Image Sequence", default=False,
                           description="The file is the first of a numbered image sequence (a movie file "
                                       "needs nothing): the image follows the scene frame")
    projection: EnumProperty(name="Projection", items=[
        ('KEEP', "Keep", "Keep the scene's projection setting"),
        ('ORTHO', "Orthographic", "Scaled orthographic (the paper's model)"),
        ('PERSP', "Perspective", "Perspective with the focal length set in the panel")], default='KEEP')

    def execute(self, context):
        def run():
            path = bpy.path.abspath(self.filepath)
            scene = context.scene
            projection = scene.posture.projection if self.projection == 'KEEP' else self.projection
            image, width, height = _load_image(path, scene, projection, self.sequence)
            s = scene.posture
            s.projection = projection
            s.image = image
            frames = _frames(image, path)
            s.reference_frames = frames
            if frames > 1:     # the scene plays the reference through
                scene.frame_start, scene.frame_end = s.reference_start, s.reference_start + frames - 1
            _reconfigure(scene, width, height)
            kind = {'SEQUENCE': "sequence", 'MOVIE': "movie"}.get(image.source, "image")
            more = f", {frames} frames from frame {s.reference_start}" if frames > 1 else ""
            return f"Reference {kind} {width} x {height} px{more}"
        return guarded(self, run)


class POSTURE_OT_update_camera(bpy.types.Operator):
    """Apply the projection, focal length and image settings to the reference camera (markers keep their pixels)"""
    bl_idname = "posture.update_camera"
    bl_label = "Update Camera"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def run():
            s = context.scene.posture
            if s.image_width <= 0 or s.image_height <= 0:
                raise BadInput("Reference camera", "load a reference image or import a figure first")
            _check_camera(context.scene, s.projection, s.image_width, s.image_height)
            _reconfigure(context.scene, s.image_width, s.image_height)
        return guarded(self, run)


classes = (POSTURE_OT_load_image, POSTURE_OT_update_camera)
