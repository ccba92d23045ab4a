"""Step 2: figures as posture-figure/1 JSON, shared with the command line."""

import os

import bpy
from bpy.props import StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ...core.errors import BadInput
from ...core.figure import load_figure, save_figure
from .. import scene as sc
from ..reconstruction import person_lengths, target_armature
from ..rigs import resolve_mapping
from ._base import guarded


def figure_size(scene, fig, path):
    """The image size the figure's markers go on (the reference's, which the figure must match);
    BadInput naming `path` before anything changes."""
    s = scene.posture
    width, height = fig.width, fig.height
    if s.camera is not None and s.image_width > 0:
        if width is not None and (round(width) != s.image_width or round(height or 0) != s.image_height):
            raise BadInput(path, f"the figure is {width:g} x {height or 0:g} px but the reference image is "
                                 f"{s.image_width} x {s.image_height} px")
        return s.image_width, s.image_height
    if width is None or height is None:
        raise BadInput(path, "the figure has no image size and there is no reference image: load the image first")
    return int(round(width)), int(round(height))


def _figure_image(scene, fig, path):
    """The photo a figure names, where the scene has none yet and it can be read (else None)."""
    if scene.posture.image is not None or not fig.image_path:
        return None
    candidate = fig.image_path if os.path.isabs(fig.image_path) else os.path.join(
        os.path.dirname(os.path.abspath(path)), fig.image_path)
    if os.path.isfile(candidate):
        try:
            return bpy.data.images.load(candidate, check_existing=True)
        except RuntimeError:
            return None
    return None


def set_up_reference(scene, fig, path, width, height):
    """The camera (and photo, where the figure names one) for a figure's markers; fig has passed
    figure_size, so nothing here fails."""
    s = scene.posture
    image = _figure_image(scene, fig, path)
    if fig.camera and s.camera is None:
        s.projection = 'PERSP'
        s.focal_px = fig.camera["focal_px"]
        if fig.camera.get("principal_point"):
            s.use_principal_point = True
            s.principal_point = fig.camera["principal_point"]
    sc.configure_camera(scene, width, height)
    if image is not None and tuple(image.size) == (width, height):
        s.image = image
        if image.source == 'MOVIE':         # a detector's figures name the movie they come from
            s.reference_frames = max(1, image.frame_duration)
    if s.image is not None:
        sc.place_image_empty(scene, s.image)
    s.root_direction = 'AUTO' if fig.root_direction == "auto" else str(fig.root_direction)
    s.feet_on_floor = bool(fig.feet_on_floor)


def import_figure(context, path):
    scene = context.scene
    fig = load_figure(path)
    width, height = figure_size(scene, fig, path)
    # validated: now change the scene
    set_up_reference(scene, fig, path, width, height)
    sc.write_markers(scene, fig.points, confidence=fig.confidence, noise=fig.marker_noise_px)
    return f"Imported {os.path.basename(path)}"


class POSTURE_OT_import_figure(bpy.types.Operator, ImportHelper):
    """Import a posture-figure/1 JSON file as markers"""
    bl_idname = "posture.import_figure"
    bl_label = "Import Figure"
    bl_options = {'REGISTER', 'UNDO'}
    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={'HIDDEN'})

    def execute(self, context):
        return guarded(self, import_figure, context, bpy.path.abspath(self.filepath))


class POSTURE_OT_export_figure(bpy.types.Operator, ExportHelper):
    """Export the markers as a posture-figure/1 JSON file (with the armature's segment lengths only if
    it is marked as having the person's proportions)"""
    bl_idname = "posture.export_figure"
    bl_label = "Export Figure"
    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={'HIDDEN'})

    def execute(self, context):
        def run():
            lengths = None
            try:
                ob = target_armature(context)
                lengths = person_lengths(ob, resolve_mapping(ob))
            except BadInput:
                pass
            fig = sc.figure_from_scene(context.scene, lengths)
            path = bpy.path.abspath(self.filepath)
            fig.name = path
            try:
                save_figure(fig, path)
            except OSError as exc:
                raise BadInput(path, f"cannot write ({exc.strerror or exc})") from None
            return f"Exported {os.path.basename(path)}"
        return guarded(self, run)


classes = (POSTURE_OT_import_figure, POSTURE_OT_export_figure)
