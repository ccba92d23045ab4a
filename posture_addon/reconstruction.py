"""Reconstruct: gather from the scene, call core, write the pose back.

gather() only reads and validates (BadInput for anything wrong), so an operator
that fails leaves the scene as it was; write() cannot fail on gathered input.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..core.body import SEGMENT_NAMES
from ..core.errors import BadInput
from ..core.reconstruct import Options, reconstruct
from . import library as library_mod
from .pose import apply_pose, camera_to_armature, place_armature
from .rigs import Mapping, resolve_mapping, rest_joints, rest_segment_lengths
from .scene import ImagePlane, figure_from_scene, image_plane

# per scene: the last reconstruction, for alternatives and depth flips
_LAST: dict = {}

# The reference camera is orthographic and the rig must land on the markers it shows, so no
# photo perspective is assumed here (core's default for figure files assumes a moderate one).
OPTIONS = replace(Options(), assumed_focal=None)


@dataclass
class Plan:
    armature: object
    mapping: Mapping
    rest: np.ndarray
    lengths: dict
    figure: object
    plane: ImagePlane
    library: object
    label: str


def target_armature(context):
    s = context.scene.posture
    ob = s.armature
    if ob is not None and ob.name in context.scene.objects:
        return ob
    ob = context.active_object
    if ob is not None and ob.type == 'ARMATURE':
        return ob
    arms = [o for o in context.scene.objects if o.type == 'ARMATURE']
    if len(arms) == 1:
        return arms[0]
    if not arms:
        raise BadInput("Armature", "there is no armature: create the mannequin or add a rig")
    raise BadInput("Armature", "several armatures: choose one in the panel or make it active")


def gather(context, armature=None) -> Plan:
    scene = context.scene
    ob = armature or target_armature(context)
    mapping = resolve_mapping(ob)
    rest = rest_joints(ob, mapping)
    lengths = rest_segment_lengths(ob, mapping)
    plane = image_plane(scene)
    figure = figure_from_scene(scene, lengths, plane)
    lib, label = library_mod.build(scene, context.window_manager)
    return Plan(ob, mapping, rest, lengths, figure, plane, lib, label)


def write(context, plan: Plan, result):
    ob = plan.armature
    to_arm = camera_to_armature(plan.plane.rotation(), plan.rest)
    target = np.asarray(result.joints3d) @ to_arm.T
    apply_pose(ob, plan.mapping, target, ob.posture.torso_share, context.view_layer)
    bone, end = plan.mapping.joints["pelvis"]
    pb = ob.pose.bones[bone]
    pelvis = np.array(pb.head if end == "head" else pb.tail)
    place_armature(ob, plan.plane, result, plan.rest, pelvis)
    context.view_layer.update()


def remember(context, plan: Plan, result, forced_signs):
    wm = context.window_manager.posture
    _LAST[context.scene.name] = {"armature": plan.armature.name, "result": result,
                                 "forced": dict(forced_signs or {}), "pivotal": result.pivotal}
    wm.candidates.clear()
    for i, (posture, score) in enumerate(result.candidates):
        c = wm.candidates.add()
        c.posture, c.score = int(posture), float(score)
        c.source, c.frame = plan.library.source(int(posture)), int(plan.library.frame[int(posture)])
        if int(posture) == result.pivotal:
            wm.candidate_index = i
    wm.depth_signs.clear()
    for name in SEGMENT_NAMES:
        d = wm.depth_signs.add()
        d.name, d.sign = name, int(result.depth_signs.get(name, 0))
    wm.result_armature = plan.armature.name
    wm.library_count = len(plan.library)
    wm.library_label = plan.label
    t = result.timings_ms["retrieve"] + result.timings_ms["reconstruct"]
    wm.result_info = (f"posture {result.pivotal} ({result.pivotal_source} #{result.pivotal_frame}), "
                      f"root direction {result.root_direction}, {t:.1f} ms")


def last(context):
    return _LAST.get(context.scene.name)


def run(context, armature=None, candidate=None, depth_signs=None):
    """The whole step: returns core's Result; raises BadInput with the scene unchanged."""
    plan = gather(context, armature)
    s = context.scene.posture
    result = reconstruct(plan.figure, plan.library, top_k=s.top_k, candidate=candidate,
                         depth_signs=depth_signs or None, options=OPTIONS)
    write(context, plan, result)
    remember(context, plan, result, depth_signs)
    return result


def flipped_signs(context, segment):
    """The forced depth signs for flipping `segment` on the last reconstruction."""
    if segment not in SEGMENT_NAMES:
        raise BadInput("Depth flip", f"unknown segment {segment!r}")
    prev = last(context)
    if prev is None:
        raise BadInput("Depth flip", "reconstruct first")
    signs = dict(prev["forced"])
    current = signs.get(segment, prev["result"].depth_signs.get(segment, 0))
    if current == 0:
        raise BadInput("Depth flip", f"the {segment.replace('_', ' ')} lies flat in the image plane: "
                                     "there is no depth to flip")
    signs[segment] = -int(current)
    return signs, prev["pivotal"]
