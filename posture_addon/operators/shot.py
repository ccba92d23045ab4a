"""A shot's markers: keyed per frame, skipped frames, a folder of figures in one step (issue 10)."""

import os

import bpy
import numpy as np
from bpy.props import BoolProperty, IntProperty, StringProperty

from ...core.errors import BadInput
from ...core.figure import load_figure
from .. import scene as sc
from .. import detected, shot, tracking
from ._base import frame_or_current, guarded
from .figure_io import figure_size, set_up_reference


class POSTURE_OT_key_markers(bpy.types.Operator):
    """Key the markers where they are (and which are hidden) at the current frame: frames between
    keys are interpolated"""
    bl_idname = "posture.key_markers"
    bl_label = "Key Markers"
    bl_options = {'REGISTER', 'UNDO'}

    frame: IntProperty(name="Frame", default=-1, description="Frame to key (-1: the current frame)")

    def execute(self, context):
        def run():
            scene = context.scene
            plane = sc.image_plane(scene)
            points = sc.read_markers(scene, plane)
            frame = frame_or_current(context, self.frame)
            shot.key_markers(scene, [frame], points[None], plane)
            return f"Markers keyed at frame {frame}"
        return guarded(self, run)


class POSTURE_OT_skip_frame(bpy.types.Operator):
    """Mark the frame as having no usable markers (Reconstruct Sequence interpolates it), or unmark it"""
    bl_idname = "posture.skip_frame"
    bl_label = "Skip Frame"
    bl_options = {'REGISTER', 'UNDO'}

    frame: IntProperty(name="Frame", default=-1, description="Frame to skip (-1: the current frame)")
    skip: BoolProperty(name="Skip", default=True, description="Skip the frame (off: use it again)")

    def execute(self, context):
        def run():
            frame = frame_or_current(context, self.frame)
            shot.set_skipped(context.scene, [frame], self.skip)
            return f"Frame {frame} {'skipped' if self.skip else 'used again'}"
        return guarded(self, run)


def _folder_figures(folder):
    """The folder's figures in their frames' order, [(frame, figure, path)]: frame numbers from their
    `frame` key, else their place in the sorted file names; BadInput naming the first bad file."""
    if not os.path.isdir(folder):
        raise BadInput(folder, "no such folder")
    paths = sorted(os.path.join(folder, n) for n in os.listdir(folder) if n.lower().endswith(".json"))
    if not paths:
        raise BadInput(folder, "the folder holds no figure (.json) files")
    taken, out = {}, []
    for i, path in enumerate(paths):
        fig = load_figure(path)
        frame = i if fig.frame is None else fig.frame
        if frame in taken:
            raise BadInput(path, f"frame {frame} is also {os.path.basename(taken[frame])}'s")
        taken[frame] = path
        out.append((frame, fig, path))
    return sorted(out, key=lambda t: t[0])


def import_figure_folder(context, folder):
    scene = context.scene
    s = scene.posture
    figures = _folder_figures(folder)
    sizes = [figure_size(scene, fig, path) for _, fig, path in figures]
    for (_, _, path), size in zip(figures, sizes):
        if size != sizes[0]:
            raise BadInput(path, f"the figure is {size[0]} x {size[1]} px but "
                                 f"{os.path.basename(figures[0][2])} is {sizes[0][0]} x {sizes[0][1]} px")
    # validated: now change the scene
    first = next((t for t in figures if not t[1].skip), figures[0])
    set_up_reference(scene, first[1], first[2], *sizes[0])
    frames = [s.reference_start + frame for frame, _, _ in figures]
    points = np.array([fig.points for _, fig, _ in figures])
    used = [f for f, (_, fig, _) in zip(frames, figures) if not fig.skip]
    sc.write_markers(scene, first[1].points)
    plane = sc.image_plane(scene)
    shot.key_markers(scene, used, points[[not fig.skip for _, fig, _ in figures]], plane)
    confidence = np.array([fig.confidence for _, fig, _ in figures if not fig.skip])
    noise = [fig.marker_noise_px or 0.0 for _, fig, _ in figures if not fig.skip]
    if (confidence < 1).any() or any(noise):   # a detector's figures (core detect): kept per frame
        detected.key_detected(scene, used, points[[not fig.skip for _, fig, _ in figures]], confidence, plane,
                              shot.GROUP, noise=noise)
    shot.set_skipped(scene, frames, False)
    shot.set_skipped(scene, [f for f, (_, fig, _) in zip(frames, figures) if fig.skip], True)
    skipped = len(frames) - len(used)
    return (f"Imported {len(frames)} figures as markers keyed on frames {frames[0]} to {frames[-1]}"
            + (f" ({skipped} skipped)" if skipped else ""))


class POSTURE_OT_import_figure_folder(bpy.types.Operator):
    """Import a folder of posture-figure/1 files as markers keyed per frame (a figure's frame: its
    `frame` key, else its place in the sorted names; frame 0 is the reference's first frame)"""
    bl_idname = "posture.import_figure_folder"
    bl_label = "Import Figure Folder"
    bl_options = {'REGISTER', 'UNDO'}

    directory: StringProperty(name="Folder", subtype='DIR_PATH')

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        return guarded(self, import_figure_folder, context, bpy.path.abspath(self.directory))


def track_markers(context, frame_end=-1, selected_only=False):
    """Track the visible markers (or the selected ones) from the current frame; key what the tracker
    followed, and hide a marker from the frame its track was lost on."""
    scene = context.scene
    s = scene.posture
    plane = sc.image_plane(scene)
    clip = tracking.reference_clip(scene)
    start = scene.frame_current
    last = s.reference_start + s.reference_frames - 1
    end = min(last, scene.frame_end if frame_end < 0 else frame_end)
    if end <= start:
        raise BadInput(tracking.WHERE, f"nothing to track after frame {start} (the reference and the range end at {end})")
    markers = sc.marker_objects(scene)
    points = sc.read_markers(scene, plane)
    anchors = {j: points[i] for i, j in enumerate(sc.JOINTS)
               if not np.isnan(points[i][0]) and (not selected_only or markers[j].select_get())}
    if not anchors:
        raise BadInput(tracking.WHERE, "no visible marker to track" + (" is selected" if selected_only else ""))
    followed = tracking.track_forward(context, clip, anchors, start, end)
    frames = np.arange(start, end + 1)
    lost_notes = []
    for joint, (done, uv, lost) in followed.items():
        track = np.full((len(frames), 2), np.nan)
        track[0] = anchors[joint]
        if done:
            track[1:1 + len(done)] = uv
        shot.key_marker(markers[joint], frames, track, plane)   # past the loss: hidden
        if lost is not None:
            lost_notes.append(f"{joint.replace('_', ' ')} at frame {lost}")
    note = f"; lost (hidden from there): {', '.join(lost_notes)}" if lost_notes else ""
    return f"Tracked {len(anchors) - len(lost_notes)} of {len(anchors)} markers from frame {start} to {end}{note}"


class POSTURE_OT_track_markers(bpy.types.Operator):
    """Carry the markers forward from the current frame with Blender's tracker and key them (a
    drifting marker: move it on that frame and track again from there)"""
    bl_idname = "posture.track_markers"
    bl_label = "Track Markers"
    bl_options = {'REGISTER', 'UNDO'}

    frame_end: IntProperty(name="End", default=-1, description="Last frame to track to (-1: the scene's end)")
    selected_only: BoolProperty(name="Selected Only", default=False,
                                description="Track only the selected markers (the others keep their keys)")

    def execute(self, context):
        return guarded(self, track_markers, context, self.frame_end, self.selected_only)


classes = (POSTURE_OT_key_markers, POSTURE_OT_skip_frame, POSTURE_OT_import_figure_folder, POSTURE_OT_track_markers)
