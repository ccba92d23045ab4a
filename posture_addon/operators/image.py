"""Step 1: the reference image and its camera."""

import os

import bpy
from bpy.props import EnumProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from ...core.errors import BadInput
from .. import scene as sc
from ._base import guarded


def _check_camera(scene, projection, width, height):
    if projection == 'PERSP':
        sc.check_focal(scene.posture.focal_px, width, height)


def _load_image(path, scene, projection):
    """The image, checked (with the camera it will get) before the scene changes."""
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
    except BadInput:
        if image not in before:
            bpy.data.images.remove(image)
        raise
    return image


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

    filter_glob: StringProperty(default="*.png;*.jpg;*.jpeg;*.tif;*.tiff;*.bmp;*.exr;*.webp", options={'HIDDEN'})
    projection: EnumProperty(name="Projection", items=[
        ('KEEP', "Keep", "Keep the scene's projection setting"),
        ('ORTHO', "Orthographic", "Scaled orthographic (the paper's model)"),
        ('PERSP', "Perspective", "Perspective with the focal length set in the panel")], default='KEEP')

    def execute(self, context):
        def run():
            path = bpy.path.abspath(self.filepath)
            scene = context.scene
            projection = scene.posture.projection if self.projection == 'KEEP' else self.projection
            image = _load_image(path, scene, projection)
            scene.posture.projection = projection
            scene.posture.image = image
            _reconfigure(scene, image.size[0], image.size[1])
            return f"Reference image {image.size[0]} x {image.size[1]} px"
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
