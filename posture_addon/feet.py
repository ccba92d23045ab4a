"""Feet on the floor in Blender (paper Sec. 3.2.2, Fig. 9): IK helpers and their bake.

core.environmental.floor_targets decides, with the rule the core's feet option
uses: which feet touch the floor, where each of their ankles goes and where its
knee points (within core.limits). Here the posed joints and the reference
camera's up and line of sight go in, and the plan comes out as Blender IK: each
leg in contact gets an IK constraint on its lower-leg bone (chain: the lower
and the upper leg bones) aimed at an empty at its ankle target, with a pole
empty its knee bends toward. A raised foot gets none and stays. The pole angle
depends on the bones' roll, so it is measured: set, look where the knee went,
correct. The hips do not move: the chains start at the thighs. After the IK
and after "Apply" (which copies the IK result into the pose, parents first,
and removes the helpers) the knees are checked against core.limits.
"""

from __future__ import annotations

import bpy
import numpy as np
from mathutils import Vector

from ..core.body import JOINT_INDEX as J
from ..core.environmental import floor_targets, knee_turn, leg_length
from ..core.errors import BadInput
from ..core.limits import segment_within_limits
from .pose import posed_joints
from .scene import posture_collection

CONSTRAINT = "Posture Feet IK"
_POLE_TRIES = 6          # pole-angle corrections per leg (each one measures the posed knee)
_POLE_TOLERANCE = 1e-4   # radians about the hip-ankle axis


def plan(ob, mapping, plane):
    """core's floor rule for the posed armature, seen by the reference camera (world space): the
    floor is level in the world, whatever the camera's pitch."""
    if plane.ortho:
        eye, pixel = None, plane.k
    else:                                 # the plane's pixel, plane.distance before the eye
        eye, pixel = np.array(plane.matrix.translation), plane.k / plane.distance
    return floor_targets(posed_joints(ob, mapping), up=plane.level_rotation()[:, 1], view=plane.rotation()[:, 2],
                         eye=eye, pixel=pixel)


def knees_outside_limits(ob, mapping, sides):
    """The sides (of `sides`) whose posed knee is outside core.limits."""
    joints = posed_joints(ob, mapping)
    return [s for s in sides if not bool(segment_within_limits(joints, f"{s}_lower_leg"))]


def feet_constraints(ob):
    return [(pb, c) for pb in ob.pose.bones for c in pb.constraints if c.name.startswith(CONSTRAINT)]


def helpers(ob):
    """The IK helper empties of armature `ob` (its feet constraints' targets and poles)."""
    found = []
    for _, c in feet_constraints(ob):
        found += [e for e in (c.target, c.pole_target) if e is not None and e not in found]
    return found


def _empty(coll, side, role, point, size):
    kind = "Target" if role == 'IK_TARGET' else "Pole"
    e = bpy.data.objects.new(f"Posture.IK {kind}.{side}", None)
    coll.objects.link(e)
    e.posture.role = role
    e.empty_display_type = 'SPHERE' if role == 'IK_TARGET' else 'CONE'
    e.empty_display_size = size
    e.location = Vector(point.tolist())
    return e


def _calibrate_pole(c, ob, mapping, side, leg, view_layer):
    """Turn the pole angle until the posed knee is where the plan put it."""
    def error():
        view_layer.update()
        j = posed_joints(ob, mapping)
        return knee_turn(j[J[f"{side}_hip"]], leg.ankle, j[J[f"{side}_knee"]], leg.knee)
    err = error()
    for _ in range(_POLE_TRIES):
        if abs(err) < _POLE_TOLERANCE:
            break
        base = c.pole_angle
        c.pole_angle = base + err
        new = error()
        if abs(new) > abs(err):       # the solver turns the other way for this roll
            c.pole_angle = base - err
            new = error()
        err = new
    return err


def add_feet_ik(context, ob, mapping, plane):
    """Add IK helpers for the feet in contact; returns (core's FloorTargets, the sides whose knee
    still ends outside core.limits)."""
    view_layer = context.view_layer
    view_layer.update()
    targets = plan(ob, mapping, plane)
    remove_feet_ik(ob)
    coll = posture_collection(context.scene)
    joints = posed_joints(ob, mapping)
    for s, leg in targets.legs.items():
        size = 0.1 * leg_length(joints, s)
        target = _empty(coll, s, 'IK_TARGET', leg.ankle, size)
        pole = _empty(coll, s, 'IK_POLE', leg.pole, size)
        chain = mapping.segments[f"{s}_upper_leg"] + mapping.segments[f"{s}_lower_leg"]
        c = ob.pose.bones[chain[-1]].constraints.new('IK')
        c.name = CONSTRAINT
        c.target, c.pole_target = target, pole
        c.chain_count = len(chain)
        c.use_tail = True
        c.use_stretch = False
        c.iterations = 500
        c.pole_angle = 0.0
        _calibrate_pole(c, ob, mapping, s, leg, view_layer)
    view_layer.update()
    return targets, knees_outside_limits(ob, mapping, targets.contact)


def remove_feet_ik(ob):
    gone = helpers(ob)
    for pb, c in feet_constraints(ob):
        pb.constraints.remove(c)
    for e in gone:
        bpy.data.objects.remove(e, do_unlink=True)


def apply_feet_ik(context, ob, mapping):
    """Bake the IK result into the pose and remove the helpers; returns the sides whose knee
    ends outside core.limits."""
    cons = feet_constraints(ob)
    if not cons:
        raise BadInput("Feet on floor", f"armature {ob.name!r} has no feet IK to apply")
    context.view_layer.update()
    sides = [s for s in ("left", "right") if any(pb.name in mapping.segments[f"{s}_lower_leg"] for pb, _ in cons)]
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
    return knees_outside_limits(ob, mapping, sides)
