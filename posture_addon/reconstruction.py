"""Reconstruct, and solve it again: gather from the scene, call core, write the pose back.

gather() only reads and validates (BadInput for anything wrong), so an operator
that fails leaves the scene as it was; write() cannot fail on gathered input.
The last reconstruction lives on the scene (Scene.posture.result): a depth flip
or another candidate re-solves it there (core.reconstruct.resolve), so nothing
carries over to another file.

The figure is the person's, not the rig's: it carries no segment_lengths (core
estimates the person's proportions, core.proportions) unless the armature says the
rig is the person (Object.posture.rig_is_person, a scanned actor's rig). The rig
takes the directions only; its object's scale and pelvis are then fitted to the
markers (core.retarget.fit_to_markers), and each joint's distance from its marker
is kept with the result.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from mathutils import Matrix

from ..core.body import JOINT_INDEX, JOINTS, SEGMENT_NAMES
from ..core.errors import BadInput
from ..core.reconstruct import Options, Solve, reconstruct, resolve
from ..core.retarget import armature_to_camera, camera_to_armature, fit_to_markers, marker_distances, pitched_camera
from . import keying, library as library_mod
from .pose import apply_pose, place_armature, posed_joints
from .rigs import Mapping, resolve_mapping, rest_joints, rest_segment_lengths
from .scene import ImagePlane, figure_from_scene, image_plane

# The reference camera is orthographic and the rig must land on the markers it shows, so no
# photo perspective is assumed here (core's default for figure files assumes a moderate one).
OPTIONS = replace(Options(), assumed_focal=None)


def options_for(scene, plane: ImagePlane) -> Options:
    """OPTIONS, the camera's pitch given by the reference camera's tilt where the scene says so
    (Scene.posture.pitch_source 'CAMERA'), else estimated by core."""
    if scene.posture.pitch_source != 'CAMERA':
        return OPTIONS
    return replace(OPTIONS, pitch=replace(OPTIONS.pitch, given_deg=plane.pitch_deg()))


@dataclass
class Plan:
    armature: object
    mapping: Mapping
    rest: np.ndarray
    figure: object
    plane: ImagePlane
    library: object
    label: str
    options: Options = OPTIONS


def find_armature(context):
    """The armature Posture poses: the panel's, else the active armature, else the scene's only
    one; None where there is none or the choice is not clear."""
    ob = context.scene.posture.armature
    if ob is not None and ob.name in context.scene.objects:
        return ob
    ob = context.active_object
    if ob is not None and ob.type == 'ARMATURE':
        return ob
    arms = [o for o in context.scene.objects if o.type == 'ARMATURE']
    return arms[0] if len(arms) == 1 else None


def target_armature(context):
    """find_armature, or BadInput saying why there is none."""
    ob = find_armature(context)
    if ob is not None:
        return ob
    if not any(o.type == 'ARMATURE' for o in context.scene.objects):
        raise BadInput("Armature", "there is no armature: create the mannequin or add a rig")
    raise BadInput("Armature", "several armatures: choose one in the panel or make it active")


def person_lengths(ob, mapping, rig_is_person=None):
    """The person's segment lengths as the figure gives them to core: the rig's own where the rig is
    the person (rig_is_person, else the armature's setting), else None (core estimates them)."""
    if rig_is_person is None:
        rig_is_person = ob.posture.rig_is_person
    return rest_segment_lengths(ob, mapping) if rig_is_person else None


def gather(context, armature=None, rig_is_person=None) -> Plan:
    scene = context.scene
    ob = armature or target_armature(context)
    mapping = resolve_mapping(ob)
    rest = rest_joints(ob, mapping)
    plane = image_plane(scene)
    figure = figure_from_scene(scene, person_lengths(ob, mapping, rig_is_person), plane)
    lib, label = library_mod.build(scene, context.window_manager)
    return Plan(ob, mapping, rest, figure, plane, lib, label, options_for(scene, plane))


def write(context, plan: Plan, result) -> np.ndarray:
    """Pose the rig with the result's directions, fit its placement to the markers; returns each
    joint's distance from its marker in px (NaN where hidden)."""
    ob = plan.armature
    to_level = plan.plane.to_level()                  # the rig stands on the world's floor
    target = np.asarray(result.joints3d) @ to_level.T @ camera_to_armature(plan.rest).T
    apply_pose(ob, plan.mapping, target, ob.posture.torso_share, context.view_layer)
    posed = posed_joints(ob, plan.mapping, world=False)
    scale, pelvis_px = fit_to_markers(posed @ armature_to_camera(plan.rest).T @ to_level, plan.figure.points)
    place_armature(ob, plan.plane, scale, pelvis_px, plan.rest, posed[JOINT_INDEX["pelvis"]])
    context.view_layer.update()
    pixels = np.array([plan.plane.world_to_pixels(p) for p in posed_joints(ob, plan.mapping)])
    return marker_distances(pixels, plan.figure.points)


def _signs(collection, signs: dict):
    collection.clear()
    for name, sign in signs.items():
        d = collection.add()
        d.name, d.sign = name, int(sign)


def _residuals(last, residuals):
    last.residuals.clear()
    for name, px in zip(JOINTS, residuals):
        if not np.isnan(px):
            r = last.residuals.add()
            r.name, r.px = name, float(px)
    seen = residuals[~np.isnan(residuals)]
    worst = int(np.nanargmax(residuals))
    last.residual_mean_px, last.residual_worst_px = float(seen.mean()), float(residuals[worst])
    last.residual_worst_joint = JOINTS[worst]


def remember(context, plan: Plan, result, residuals, new_list: bool):
    """Keep the result on the scene. new_list: list its candidates (Reconstruct); else keep the list
    the artist chose from (a re-solve's own list holds the references, not the retrieval's best)."""
    last = context.scene.posture.result
    _residuals(last, residuals)
    solve = result.solve
    last.armature = plan.armature
    last.rig_is_person = bool(plan.figure.segment_lengths)
    last.root_direction, last.proportions, last.pivotal = solve.root_direction, solve.proportions, solve.pivotal
    last.pitch_deg = solve.pitch_deg
    last.references.clear()
    for posture in solve.references:
        last.references.add().posture = int(posture)
    _signs(last.forced, solve.depth_signs)
    _signs(last.depth_signs, {n: result.depth_signs.get(n, 0) for n in SEGMENT_NAMES})
    last.library_size, last.library_label = len(plan.library), plan.label
    if new_list:
        last.candidates.clear()
        for posture, score in result.candidates:
            c = last.candidates.add()
            c.posture, c.score = int(posture), float(score)
            c.source, c.frame = plan.library.source(int(posture)), int(plan.library.frame[int(posture)])
    rows = [c.posture for c in last.candidates]
    if result.pivotal in rows:
        last.candidate_index = rows.index(result.pivotal)
    wm = context.window_manager.posture
    wm.library_count, wm.library_label = len(plan.library), plan.label
    last.core_ms = result.timings_ms["retrieve"] + result.timings_ms["reconstruct"]
    last.info = (f"posture {result.pivotal} ({result.pivotal_source} #{result.pivotal_frame}), "
                 f"root direction {result.root_direction}, camera pitch {result.pitch_deg:+.1f} deg, "
                 f"{last.core_ms:.1f} ms")


def residual_note(last) -> str:
    """How far the rig's joints lie from the markers, in words for a report."""
    return (f"joints {last.residual_mean_px:.1f} px from their markers on average, the farthest "
            f"{last.residual_worst_joint.replace('_', ' ')} ({last.residual_worst_px:.1f} px)")


def run(context, armature=None, candidate=None):
    """Reconstruct: a new solve (no flips). Returns core's Result; raises BadInput with the scene unchanged."""
    plan = gather(context, armature)
    result = reconstruct(plan.figure, plan.library, top_k=context.scene.posture.top_k, candidate=candidate,
                         options=plan.options)
    remember(context, plan, result, write(context, plan, result), new_list=True)
    return result


def stored_solve(context, where: str) -> tuple[Solve, object]:
    """The scene's last reconstruction as core's Solve, and the armature it posed."""
    last = context.scene.posture.result
    ob = last.armature
    if last.root_direction == 0 or ob is None or ob.name not in context.scene.objects:
        raise BadInput(where, "reconstruct first")
    return Solve(last.root_direction, last.proportions, tuple(r.posture for r in last.references), last.pivotal,
                 {d.name: d.sign for d in last.forced}, last.pitch_deg), ob


def run_again(context, where: str, flip=None, candidate=None):
    """The last reconstruction solved again (core.reconstruct.resolve) with a depth flip or another
    candidate, on the armature it posed and the figure it solved (with the rig's lengths or without,
    as Reconstruct had them). Returns core's Result."""
    solve, ob = stored_solve(context, where)
    last = context.scene.posture.result
    plan = gather(context, ob, last.rig_is_person)
    if (len(plan.library), plan.label) != (last.library_size, last.library_label):
        raise BadInput(where, "the library changed since Reconstruct: reconstruct again")
    result = resolve(plan.figure, plan.library, solve, flip=flip, candidate=candidate,
                     top_k=context.scene.posture.top_k, options=plan.options)
    remember(context, plan, result, write(context, plan, result), new_list=False)
    return result


TRANSFORM = ("location", "rotation_euler", "rotation_quaternion", "rotation_axis_angle", "scale")


def stand_upright(context, where: str):
    """Tilt the reference camera to the last solve's pitch (about its own place: the photo and the
    markers, its children, go with it) and pose the rig again before it, upright on the world's
    floor; from then on the camera's tilt is the pitch (Scene.posture.pitch_source 'CAMERA')."""
    solve, ob = stored_solve(context, where)
    scene = context.scene
    plane = image_plane(scene)
    camera = plane.camera
    if any(c.data_path.startswith("rotation") for c in keying.fcurves_of(camera) or ()):
        raise BadInput(where, f"the reference camera {camera.name!r} has keyed rotations: tilt it by "
                              f"{solve.pitch_deg:+.1f} degrees on its keys")
    rotation = pitched_camera(plane.rotation(), solve.pitch_deg)
    kept = {p: tuple(getattr(camera, p)) for p in TRANSFORM} | {"pitch_source": scene.posture.pitch_source}
    placed = camera.matrix_world
    camera.matrix_world = Matrix.LocRotScale(placed.translation, Matrix(rotation.tolist()).to_quaternion(),
                                             placed.to_scale())
    context.view_layer.update()
    scene.posture.pitch_source = 'CAMERA'
    try:
        return run_again(context, where)
    except BadInput:                 # nothing posed: the camera as it was, exactly
        for p in TRANSFORM:
            setattr(camera, p, kept[p])
        scene.posture.pitch_source = kept["pitch_source"]
        context.view_layer.update()
        raise
