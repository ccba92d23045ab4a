"""Feet on the floor in Blender (paper Sec. 3.2.2, Fig. 9): IK helpers and their bake.

The floor is the horizontal plane (perpendicular to the reference camera's up)
through the ankle nearer the pelvis on that plane: the floor fulcrum. Each leg
gets an IK constraint on its lower-leg bone (chain: the lower and the upper leg
bones), aimed at an empty on the floor under (or over) its ankle, with a pole
empty on the side the knee already points to, so the knee stays in the plane
the reconstruction gave it. The hips do not move: the chains start at the thighs.
"Apply" copies the IK result into the pose (parents first) and removes the helpers.
"""

from __future__ import annotations

import math

import bpy
import numpy as np
from mathutils import Vector

from ..core.body import JOINT_INDEX as J
from ..core.errors import BadInput
from .pose import posed_joints, torso_frame, unit
from .scene import posture_collection

CONSTRAINT = "Posture Feet IK"
SIDES = ("left", "right")


def _leg_length(ob, mapping, side):
    scale = float(np.mean(ob.matrix_world.to_scale()))
    bones = mapping.segments[f"{side}_upper_leg"] + mapping.segments[f"{side}_lower_leg"]
    return scale * sum(ob.data.bones[b].length for b in bones)


def plan_targets(joints, up, lengths):
    """Floor height, fulcrum side and per-side (target, pole) points in world space (plain maths)."""
    up = unit(up)
    height = {s: float(np.dot(joints[J[f"{s}_ankle"]], up)) for s in SIDES}
    pelvis = joints[J["pelvis"]]

    def horizontal(p):
        return p - np.dot(p, up) * up

    dist = {s: np.linalg.norm(horizontal(joints[J[f"{s}_ankle"]] - pelvis)) for s in SIDES}
    fulcrum = min(SIDES, key=lambda s: dist[s])
    floor = height[fulcrum]
    _, lateral, _ = (None, None, None)
    f = torso_frame(joints)
    forward = unit(np.cross(f[:, 0], f[:, 1]))
    out = {}
    for s in SIDES:
        hip, knee, ankle = (joints[J[f"{s}_{n}"]] for n in ("hip", "knee", "ankle"))
        length = lengths[s] * 0.9995
        target = ankle - (height[s] - floor) * up
        drop = float(np.dot(hip, up)) - floor
        if abs(drop) >= length:
            raise BadInput("Feet on floor", f"the {s} leg cannot reach the floor (the hip is too high above it)")
        reach = target - hip
        if np.linalg.norm(reach) > length:          # slide the target toward the hip along the floor
            flat = horizontal(reach)
            r = math.sqrt(length * length - drop * drop)
            target = hip - drop * up + unit(flat) * r if np.linalg.norm(flat) > 1e-12 else hip - drop * up
        axis = unit(target - hip)
        bend = (knee - hip) - np.dot(knee - hip, axis) * axis
        if np.linalg.norm(bend) < 1e-4 * lengths[s]:
            bend = forward - np.dot(forward, axis) * axis
        pole = knee + unit(bend) * lengths[s]
        out[s] = (target, pole)
    return floor, fulcrum, out


def helpers(ob):
    """The IK helper empties of armature `ob`."""
    return [o for o in bpy.data.objects if o.posture.role in ('IK_TARGET', 'IK_POLE')
            and o.get("posture_armature") == ob.name]


def _signed_angle(a, b, axis):
    return math.atan2(float(np.dot(np.cross(a, b), axis)), float(np.dot(a, b)))


def _knee_error(ob, mapping, side, target, pole, view_layer):
    view_layer.update()
    j = posed_joints(ob, mapping)
    hip, knee = j[J[f"{side}_hip"]], j[J[f"{side}_knee"]]
    axis = unit(target - hip)
    have = (knee - hip) - np.dot(knee - hip, axis) * axis
    want = (pole - hip) - np.dot(pole - hip, axis) * axis
    return _signed_angle(have, want, axis)


def add_feet_ik(context, ob, mapping, plane):
    """Add the IK helpers; returns the floor height. BadInput (scene unchanged) when impossible."""
    view_layer = context.view_layer
    view_layer.update()
    joints = posed_joints(ob, mapping)
    up = plane.rotation()[:, 1]
    lengths = {s: _leg_length(ob, mapping, s) for s in SIDES}
    floor, fulcrum, targets = plan_targets(joints, up, lengths)
    remove_feet_ik(ob)
    coll = posture_collection(context.scene)
    size = 0.1 * max(lengths.values())
    for s in SIDES:
        target, pole = targets[s]
        empties = []
        for role, point, kind in (('IK_TARGET', target, "Target"), ('IK_POLE', pole, "Pole")):
            e = bpy.data.objects.new(f"Posture.IK {kind}.{s}", None)
            coll.objects.link(e)
            e.posture.role = role
            e["posture_armature"] = ob.name
            e.empty_display_type = 'SPHERE' if role == 'IK_TARGET' else 'CONE'
            e.empty_display_size = size
            e.location = Vector(point.tolist())
            empties.append(e)
        chain = mapping.segments[f"{s}_upper_leg"] + mapping.segments[f"{s}_lower_leg"]
        pb = ob.pose.bones[chain[-1]]
        c = pb.constraints.new('IK')
        c.name = CONSTRAINT
        c.target = empties[0]
        c.pole_target = empties[1]
        c.chain_count = len(chain)
        c.use_tail = True
        c.use_stretch = False
        c.iterations = 500
        c.pole_angle = 0.0
        # calibrate the pole angle: it depends on the bones' roll, so measure it
        err = _knee_error(ob, mapping, s, target, pole, view_layer)
        for _ in range(4):
            if abs(err) < 1e-5:
                break
            base = c.pole_angle
            c.pole_angle = base + err
            new = _knee_error(ob, mapping, s, target, pole, view_layer)
            if abs(new) > abs(err):
                c.pole_angle = base - err
                new = _knee_error(ob, mapping, s, target, pole, view_layer)
            err = new
    view_layer.update()
    ob["posture_floor"] = float(floor)
    return floor, fulcrum


def feet_constraints(ob):
    return [(pb, c) for pb in ob.pose.bones for c in pb.constraints if c.name.startswith(CONSTRAINT)]


def remove_feet_ik(ob):
    for pb, c in feet_constraints(ob):
        pb.constraints.remove(c)
    for e in helpers(ob):
        bpy.data.objects.remove(e, do_unlink=True)


def apply_feet_ik(context, ob):
    """Bake the IK result into the pose and remove the helpers."""
    cons = feet_constraints(ob)
    if not cons:
        raise BadInput("Feet on floor", f"armature {ob.name!r} has no feet IK to apply")
    context.view_layer.update()
    chain_bones = []
    for pb, c in cons:
        chain, b = [], pb
        for _ in range(max(1, c.chain_count)):
            if b is None:
                break
            chain.append(b)
            b = b.parent
        chain_bones += reversed(chain)
    bases = [(pb, ob.convert_space(pose_bone=pb, matrix=pb.matrix.copy(), from_space='POSE', to_space='LOCAL'))
             for pb in chain_bones]
    remove_feet_ik(ob)
    for pb, m in bases:
        pb.matrix_basis = m
    context.view_layer.update()
