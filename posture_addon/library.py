"""The posture library inside Blender: built-in, BVH files, a library file, or this file's Actions.

A built library is cached for the session, keyed by what it was built from
(paths with their modification times, step and unit; or the Actions' names and
keyframe counts), so Reconstruct does not rebuild it on every click.
"""

from __future__ import annotations

import os

import bpy
import numpy as np
from mathutils import Matrix, Vector

from ..core.builtin import default_cache_dir
from ..core.errors import BadInput
from ..core.library import BUILTIN, PostureLibrary, open_library
from .scene import armature_to_world, world_to_library

_CACHE = {"key": None, "library": None, "label": "", "pinned": False}


def clear_cache():
    _CACHE.update(key=None, library=None, label="", pinned=False)


def cached():
    return _CACHE["library"]


def cache_dir() -> str:
    pkg = __package__.rsplit(".", 1)[0]
    try:
        return bpy.utils.extension_path_user(pkg, create=True)
    except Exception:       # not installed as an extension (tests, a plain add-on folder)
        path = default_cache_dir()
        path.mkdir(parents=True, exist_ok=True)
        return str(path)


def _paths(scene):
    return [bpy.path.abspath(p.path) for p in scene.posture.library_files if p.path.strip()]


def _mtime(path):
    try:
        return os.path.getmtime(path)
    except OSError:
        return None


def source_key(scene):
    s = scene.posture
    if s.library_source == 'BUILTIN':
        return ("BUILTIN",)
    if s.library_source == 'LIBRARY':
        p = bpy.path.abspath(s.library_file)
        return ("LIBRARY", p, _mtime(p))
    if s.library_source == 'FILES':
        return ("FILES", tuple((p, _mtime(p)) for p in _paths(scene)), s.library_step, s.library_unit.strip())
    return ("ACTIONS", s.library_step,
            tuple((a.name, sum(len(fc.keyframe_points) for fc in action_fcurves(a))) for a in bpy.data.actions))


# ------------------------------------------------------------------ Actions as a library

def action_fcurves(action):
    """All F-curves of an action, for the legacy (4.5) and the layered (5.0) API."""
    if bpy.app.version < (5, 0, 0) and hasattr(action, "fcurves"):
        return list(action.fcurves)
    out = []
    for layer in getattr(action, "layers", ()):
        for strip in layer.strips:
            for bag in getattr(strip, "channelbags", ()):
                out.extend(bag.fcurves)
    return out


def _channel_values(fcurves, frame):
    """{bone: {prop: [values]}} of pose-bone channels at `frame`."""
    out = {}
    for fc in fcurves:
        path = fc.data_path
        if not path.startswith('pose.bones["'):
            continue
        end = path.find('"]', 12)
        bone, prop = path[12:end], path[end + 3:]
        out.setdefault(bone, {}).setdefault(prop, {})[fc.array_index] = fc.evaluate(frame)
    return out


def _basis(pb, ch):
    loc = Matrix.Translation([ch.get("location", {}).get(i, 0.0) for i in range(3)])
    if "rotation_quaternion" in ch and pb.rotation_mode == 'QUATERNION':
        from mathutils import Quaternion
        q = Quaternion([ch["rotation_quaternion"].get(i, 1.0 if i == 0 else 0.0) for i in range(4)])
        rot = q.normalized().to_matrix().to_4x4()
    elif "rotation_euler" in ch:
        from mathutils import Euler
        mode = pb.rotation_mode if pb.rotation_mode not in ('QUATERNION', 'AXIS_ANGLE') else 'XYZ'
        rot = Euler([ch["rotation_euler"].get(i, 0.0) for i in range(3)], mode).to_matrix().to_4x4()
    else:
        rot = Matrix.Identity(4)
    sc = [ch.get("scale", {}).get(i, 1.0) for i in range(3)]
    return loc @ rot @ Matrix.Diagonal((*sc, 1.0))


def action_joints(ob, mapping, action, step=1):
    """(F, 14, 3) joints of `action` played on armature `ob` (plain FK, no constraints), in core's
    library frame."""
    from ..core.body import JOINTS
    fcurves = action_fcurves(action)
    start, end = (int(round(v)) for v in action.frame_range)
    frames = list(range(start, end + 1, max(1, step)))
    bones = ob.data.bones
    needed = set()
    for bone, _ in mapping.joints.values():
        b = bones[bone]
        while b is not None:
            needed.add(b.name)
            b = b.parent
    order = [b.name for b in bones if b.name in needed]          # bones are listed parents first
    out = np.zeros((len(frames), len(JOINTS), 3))
    for f_i, frame in enumerate(frames):
        ch = _channel_values(fcurves, frame)
        pose = {}
        for name in order:
            bone = bones[name]
            basis = _basis(ob.pose.bones[name], ch.get(name, {}))
            if bone.parent is None:
                pose[name] = bone.matrix_local @ basis
            else:
                pose[name] = pose[bone.parent.name] @ bone.parent.matrix_local.inverted() @ bone.matrix_local @ basis
        for j, joint in enumerate(JOINTS):
            bone, end_ = mapping.joints[joint]
            m = pose[bone]
            p = m.translation if end_ == "head" else m @ Vector((0.0, bones[bone].length, 0.0))
            out[f_i, j] = p
    metres = bpy.context.scene.unit_settings.scale_length or 1.0
    return world_to_library(armature_to_world(ob, out), metres), frames


def _action_users(action, armatures):
    """Armatures (with a bone mapping) whose bones the action animates."""
    from .rigs import resolve_mapping
    names = set()
    for fc in action_fcurves(action):
        if fc.data_path.startswith('pose.bones["'):
            names.add(fc.data_path[12:fc.data_path.find('"]', 12)])
    for ob in armatures:
        if names & {b.name for b in ob.data.bones}:
            try:
                yield ob, resolve_mapping(ob)
            except BadInput:
                continue


def library_from_actions(scene, step=1, progress=None):
    armatures = [ob for ob in scene.objects if ob.type == 'ARMATURE']
    joints, sources, frames = [], [], []
    actions = list(bpy.data.actions)
    for i, action in enumerate(actions):
        for ob, mapping in _action_users(action, armatures):
            j, f = action_joints(ob, mapping, action, step)
            joints.append(j)
            sources += [action.name] * len(f)
            frames += f
            break
        if progress:
            progress(i + 1)
    if not joints:
        raise BadInput("Actions", "no Action of this file animates an armature whose bones are mapped")
    return PostureLibrary.from_joints(np.concatenate(joints), sources, np.array(frames))


# ------------------------------------------------------------------ building

def _files(paths):
    from ..core.bvh import iter_bvh_files
    out = []
    for p in paths:
        if not os.path.exists(p):
            raise BadInput(p, "no such file or folder")
        if p.lower().endswith(".npz"):
            out.append(p)
        else:
            out.extend(str(f) for f in iter_bvh_files([p]))
    if not out:
        raise BadInput(", ".join(paths) or "BVH files", "no BVH files found")
    return out


def build(scene, wm=None, force=False):
    """Build (or return the cached) library of the scene's source. BadInput on failure; no scene change.

    A library installed with set_library() is used until a forced build (the Build button).
    """
    if _CACHE["pinned"] and _CACHE["library"] is not None and not force:
        return _CACHE["library"], _CACHE["label"]
    key = source_key(scene)
    if _CACHE["key"] == key and _CACHE["library"] is not None and not force:
        return _CACHE["library"], _CACHE["label"]
    s = scene.posture
    begin = getattr(wm, "progress_begin", None)
    if begin:
        wm.progress_begin(0, 100)
    try:
        if s.library_source == 'BUILTIN':
            lib, label = open_library([BUILTIN], cache_dir=cache_dir()), "Built-in"
        elif s.library_source == 'LIBRARY':
            if not s.library_file.strip():
                raise BadInput("Library file", "none chosen")
            lib = open_library([bpy.path.abspath(s.library_file)], allow_build=False)
            label = os.path.basename(s.library_file)
        elif s.library_source == 'FILES':
            paths = _paths(scene)
            if not paths:
                raise BadInput("BVH files", "none chosen: add BVH files or a folder")
            files = _files(paths)
            progress = (lambda done, total, name: wm.progress_update(int(100 * done / total))) if begin else None
            lib = open_library(files, step=s.library_step, unit=s.library_unit.strip() or None, progress=progress)
            label = f"{len(files)} file{'s' if len(files) != 1 else ''}"
        else:
            n = max(1, len(bpy.data.actions))
            lib = library_from_actions(scene, s.library_step,
                                       (lambda i: wm.progress_update(int(100 * i / n))) if begin else None)
            label = "Actions"
    except BadInput:
        raise
    except (OSError, ValueError) as exc:
        raise BadInput("Library", f"cannot build it ({exc.__class__.__name__}: {exc})") from None
    finally:
        if begin:
            wm.progress_end()
    if len(lib) == 0:
        raise BadInput("Library", "it holds no postures")
    _CACHE.update(key=key, library=lib, label=label, pinned=False)
    return lib, label


def set_library(library, label="Custom", key=("CUSTOM",)):
    """Install an already built library (scripts, the benchmark) as the cached one."""
    _CACHE.update(key=key, library=library, label=label, pinned=True)
