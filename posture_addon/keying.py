"""Keyframes, Actions and pose assets; the one place that branches on the Blender version (GUIDE.md):
Blender 5's layered actions keep an object's fcurves in the channelbag of its slot, 4.5's Action.fcurves.

Keys of a shot are written in bulk (keyframe_points.add + foreach_set, not one call per key) and
merged into what an fcurve holds: a key at a frame written again replaces the old one.
"""

from __future__ import annotations

import bpy
import numpy as np

INTERPOLATION = bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items


def _rotation_path(pb):
    return {"QUATERNION": "rotation_quaternion", "AXIS_ANGLE": "rotation_axis_angle"}.get(
        pb.rotation_mode, "rotation_euler")


def pose_channels(ob, bone_names):
    """(data_path, index, value, group) of the pose of `bone_names`."""
    out = []
    for name in bone_names:
        pb = ob.pose.bones[name]
        for prop in ("location", _rotation_path(pb), "scale"):
            values = getattr(pb, prop)
            for i, v in enumerate(values):
                out.append((f'pose.bones["{name}"].{prop}', i, float(v), name))
    return out


def insert_pose_keyframe(ob, bone_names, frame):
    """Key the mapped bones and the object's placement at `frame` (both Blender versions)."""
    for name in bone_names:
        pb = ob.pose.bones[name]
        for prop in ("location", _rotation_path(pb), "scale"):
            pb.keyframe_insert(prop, frame=frame, group=name)
    for prop in object_transform_paths(ob):
        ob.keyframe_insert(prop, frame=frame, group="Object Transforms")


def object_transform_paths(ob):
    """The object's placement channels (location, its rotation mode's rotation, scale)."""
    rot = "rotation_quaternion" if ob.rotation_mode == 'QUATERNION' else (
        "rotation_axis_angle" if ob.rotation_mode == 'AXIS_ANGLE' else "rotation_euler")
    return ("location", rot, "scale")


def object_channels(ob):
    """(data_path, index, value, group) of the object's placement."""
    return [(prop, i, float(v), "Object Transforms")
            for prop in object_transform_paths(ob) for i, v in enumerate(getattr(ob, prop))]


def fcurves_of(ob):
    """The fcurves animating `ob` (its Action's, its slot's in Blender 5), or None."""
    ad = ob.animation_data
    if ad is None or ad.action is None:
        return None
    if bpy.app.version >= (5, 0, 0):
        from bpy_extras.anim_utils import action_get_channelbag_for_slot
        bag = action_get_channelbag_for_slot(ad.action, ad.action_slot)
        return None if bag is None else bag.fcurves
    return ad.action.fcurves


def ensure_action(ob, name):
    """The object's Action (a new one named `name` where it has none), assigned with its slot."""
    ad = ob.animation_data or ob.animation_data_create()
    if ad.action is None:
        ad.action = bpy.data.actions.new(name)
    if ad.action_slot is None:
        slot = ad.action.slots[0] if len(ad.action.slots) else ad.action.slots.new(id_type='OBJECT', name=ob.name)
        ad.action_slot = slot
    return ad.action


def _fcurve(ob, data_path, index, group):
    """The fcurve of `ob`'s Action for (data_path, index), made where missing."""
    action = ob.animation_data.action
    if bpy.app.version >= (5, 0, 0):
        from bpy_extras.anim_utils import action_ensure_channelbag_for_slot
        bag = action_ensure_channelbag_for_slot(action, ob.animation_data.action_slot)
        fc = bag.fcurves.find(data_path, index=index)
        if fc is None:
            fc = bag.fcurves.new(data_path, index=index)
            fc.group = bag.groups.get(group) or bag.groups.new(group)
        return fc
    fc = action.fcurves.find(data_path, index=index)
    return fc if fc is not None else action.fcurves.new(data_path, index=index, action_group=group)


def _keys(points) -> dict:
    """An fcurve's keyframes as arrays (frame and value, handles, interpolation, handle types)."""
    n = len(points)
    keys = {}
    for name, width, dtype in _KEY_FIELDS:
        a = np.zeros(n * width, dtype=dtype)
        points.foreach_get(name, a)
        keys[name] = a.reshape(n, width)
    return keys


_KEY_FIELDS = (("co", 2, np.float64), ("handle_left", 2, np.float64), ("handle_right", 2, np.float64),
               ("interpolation", 1, np.int32), ("handle_left_type", 1, np.int32), ("handle_right_type", 1, np.int32))
_AUTO_CLAMPED = bpy.types.Keyframe.bl_rna.properties["handle_left_type"].enum_items["AUTO_CLAMPED"].value


def set_keys(ob, data_path, index, frames, values, group, interpolation='LINEAR'):
    """Key `ob`'s channel at `frames` with `values` in bulk, merged into the keys it has (a frame
    keyed again is replaced; the others keep their handles). `ob` must have an Action (ensure_action)."""
    frames = np.asarray(frames, dtype=np.float64)
    if not len(frames):
        return
    fc = _fcurve(ob, data_path, index, group)
    points = fc.keyframe_points
    old = _keys(points)
    keep = ~np.isin(np.round(old["co"][:, 0], 6), np.round(frames, 6))
    co = np.stack([frames, np.asarray(values, dtype=np.float64)], axis=1)
    new = {"co": co, "handle_left": co, "handle_right": co,
           "interpolation": np.full((len(frames), 1), INTERPOLATION[interpolation].value, np.int32),
           "handle_left_type": np.full((len(frames), 1), _AUTO_CLAMPED, np.int32),
           "handle_right_type": np.full((len(frames), 1), _AUTO_CLAMPED, np.int32)}
    merged = {k: np.concatenate([old[k][keep], new[k]]) for k in new}
    order = np.argsort(merged["co"][:, 0], kind="stable")
    points.clear()
    points.add(len(order))
    for name, _, _ in _KEY_FIELDS:
        points.foreach_set(name, merged[name][order].ravel())
    fc.update()


def set_channel_keys(ob, frames, channels_per_frame, interpolation='LINEAR'):
    """Key many channels at once: channels_per_frame is one list of (data_path, index, value, group)
    per frame, every list naming the same channels in the same order."""
    if not channels_per_frame:
        return
    values = np.array([[c[2] for c in row] for row in channels_per_frame])
    for j, (path, index, _, group) in enumerate(channels_per_frame[0]):
        set_keys(ob, path, index, frames, values[:, j], group, interpolation)


def _new_fcurve(action, slot, data_path, index, group):
    if bpy.app.version >= (5, 0, 0):
        from bpy_extras.anim_utils import action_ensure_channelbag_for_slot
        bag = action_ensure_channelbag_for_slot(action, slot)
        fc = bag.fcurves.new(data_path, index=index)
        grp = bag.groups.get(group) or bag.groups.new(group)
        fc.group = grp
        return fc
    return action.fcurves.new(data_path, index=index, action_group=group)


def create_pose_asset(ob, bone_names, name):
    """An Action holding one frame of the pose, marked as a pose asset (Blender's pose library)."""
    action = bpy.data.actions.new(name)
    slot = None
    if bpy.app.version >= (5, 0, 0):
        slot = action.slots.new(id_type='OBJECT', name=ob.name)
    for path, index, value, group in pose_channels(ob, bone_names):
        fc = _new_fcurve(action, slot, path, index, group)
        fc.keyframe_points.insert(1.0, value)
    action.asset_mark()
    action.use_fake_user = True
    return action
