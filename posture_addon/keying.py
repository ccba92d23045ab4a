"""Keyframes and pose assets; the one place that branches on the Blender version (GUIDE.md)."""

from __future__ import annotations

import bpy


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
    rot = "rotation_quaternion" if ob.rotation_mode == 'QUATERNION' else (
        "rotation_axis_angle" if ob.rotation_mode == 'AXIS_ANGLE' else "rotation_euler")
    for prop in ("location", rot, "scale"):
        ob.keyframe_insert(prop, frame=frame, group="Object Transforms")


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
