"""Feet on Floor in Blender: core's floor rule as IK, its checks and its bake.

On the mannequin library's postures, on the sample scenes (sample_scenes/build.py) and on the
labelled photos of ../shared/data/photos (skipped without them): the knees stay within
core.limits after the IK and after Apply, no ankle ends more than 10 px further from its marker
than Reconstruct left it, and a figure standing straight with both ankles visible is accepted.
"""

import json
import math
import os

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_e2e import setup_scene  # noqa: E402

SIDES = ("left", "right")
MAX_EXTRA_PX = 10.0
PHOTOS = os.path.join(h.ROOT, "..", "shared", "data", "photos")
SAMPLE_SIZE = 256


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(300, seed=1))


def _pa():
    return h.load_package().posture_addon


def ankle_errors(ctx, ob):
    """Pixels from each ankle of the posed armature to its marker, through the reference camera."""
    pa = _pa()
    J = h.core().body.JOINT_INDEX
    ctx.view_layer.update()
    plane = pa.scene.image_plane(ctx.scene)
    joints = pa.pose.posed_joints(ob, pa.rigs.resolve_mapping(ob))
    markers = pa.scene.read_markers(ctx.scene, plane, require_all=False)
    return {s: float(np.linalg.norm(plane.world_to_pixels(joints[J[f"{s}_ankle"]]) - markers[J[f"{s}_ankle"]]))
            for s in SIDES}


def knees_within(ctx, ob, sides):
    pa = _pa()
    ctx.view_layer.update()
    joints = pa.pose.posed_joints(ob, pa.rigs.resolve_mapping(ob))
    limits = h.core().limits
    return {s: round(float(limits.knee_flexion(joints, s)), 1) for s in sides
            if not bool(limits.segment_within_limits(joints, f"{s}_lower_leg"))}


def feet_on_floor_checked(ctx, ob, label):
    """Feet on Floor, then Apply, after a Reconstruct: every check of the issue. Returns the plan."""
    pa = _pa()
    ankles = ankle_errors(ctx, ob)
    targets = pa.feet.plan(ob, pa.rigs.resolve_mapping(ob), pa.scene.image_plane(ctx.scene))
    assert bpy.ops.posture.add_feet_ik() == {'FINISHED'}, label
    assert len(pa.feet.feet_constraints(ob)) == len(targets.contact), label
    after_ik = ankle_errors(ctx, ob)
    assert knees_within(ctx, ob, targets.contact) == {}, (label, "after IK")
    assert bpy.ops.posture.apply_feet_ik() == {'FINISHED'}, label
    assert knees_within(ctx, ob, targets.contact) == {}, (label, "after Apply")
    baked = ankle_errors(ctx, ob)
    for s in SIDES:
        assert after_ik[s] <= ankles[s] + MAX_EXTRA_PX, (label, s, ankles[s], after_ik[s])
        assert baked[s] == pytest.approx(after_ik[s], abs=1e-2), (label, s)
        if s in targets.raised:
            assert baked[s] == pytest.approx(ankles[s], abs=1e-3), (label, s, "a raised foot stays")
    return targets


def posed(ctx, tmp_path, library, index, k):
    setup_scene(ctx, tmp_path, library, index=index, k=k)
    bpy.ops.posture.create_mannequin()
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    return ctx.scene.posture.armature


# ------------------------------------------------------------------ the helpers and their bake

def test_feet_on_floor_ik_and_apply(clean, tmp_path, library):
    ctx = clean
    pa = _pa()
    J = h.core().body.JOINT_INDEX
    ob = posed(ctx, tmp_path, library, index=41, k=1)
    mapping = pa.rigs.resolve_mapping(ob)
    targets = pa.feet.plan(ob, mapping, pa.scene.image_plane(ctx.scene))
    up = targets.up
    assert bpy.ops.posture.add_feet_ik() == {'FINISHED'}
    assert len(pa.feet.feet_constraints(ob)) == len(targets.contact) == len(pa.feet.helpers(ob)) // 2 >= 1
    ctx.view_layer.update()
    joints = pa.pose.posed_joints(ob, mapping)
    for side in targets.contact:
        assert float(np.dot(joints[J[f"{side}_ankle"]], up)) == pytest.approx(targets.height, abs=1e-3)
        assert joints[J[f"{side}_knee"]] == pytest.approx(targets.legs[side].knee, abs=1e-3)
    # the hips did not move: compare with the pose without the constraints
    hips = joints[[J["left_hip"], J["right_hip"], J["pelvis"]]]
    for pb, c in pa.feet.feet_constraints(ob):
        c.mute = True
    ctx.view_layer.update()
    free = pa.pose.posed_joints(ob, mapping)
    assert np.allclose(free[[J["left_hip"], J["right_hip"], J["pelvis"]]], hips, atol=1e-6)
    for pb, c in pa.feet.feet_constraints(ob):
        c.mute = False
    ctx.view_layer.update()
    # apply: same joints, no constraints, no helpers
    assert bpy.ops.posture.apply_feet_ik() == {'FINISHED'}
    assert not pa.feet.feet_constraints(ob) and not pa.feet.helpers(ob)
    assert not [o for o in bpy.data.objects if o.posture.role in ('IK_TARGET', 'IK_POLE')]
    ctx.view_layer.update()
    baked = pa.pose.posed_joints(ob, mapping)
    assert np.allclose(baked, joints, atol=1e-4)
    with pytest.raises(RuntimeError, match="no feet IK"):
        bpy.ops.posture.apply_feet_ik()


def test_knees_within_limits_and_ankles_near_their_markers(clean, tmp_path, library):
    """Fifteen reconstructions from all eight root directions."""
    ctx = clean
    contact = raised = 0
    for n, index in enumerate(range(40, 300, 17)):
        bpy.ops.wm.read_factory_settings(use_empty=True)
        _pa().library.clear_cache()
        ob = posed(ctx, tmp_path, library, index=index, k=1 + n % 8)
        targets = feet_on_floor_checked(ctx, ob, f"posture {index}")
        contact += len(targets.contact)
        raised += len(targets.raised)
    assert contact >= 15


def test_a_standing_figure_with_both_ankles_visible_is_accepted(clean, tmp_path, library):
    """Standing straight, one hip a little higher: the floor through the lower ankle is out of the
    other straight leg's reach (the issue's 'cannot reach the floor')."""
    ctx = clean
    core = h.core()
    J = core.body.JOINT_INDEX
    rest = h.rig_rest_yup(_pa().rigs.mannequin_bones())
    joints = np.array([rest[n] for n in core.body.JOINTS])
    joints -= joints[J["pelvis"]]
    for side in SIDES:                                      # straight legs, straight down
        hip = joints[J[f"{side}_hip"]]
        l1 = np.linalg.norm(joints[J[f"{side}_knee"]] - hip)
        l2 = np.linalg.norm(joints[J[f"{side}_ankle"]] - joints[J[f"{side}_knee"]])
        joints[J[f"{side}_knee"]] = hip - [0, l1, 0]
        joints[J[f"{side}_ankle"]] = hip - [0, l1 + l2, 0]
    for n in ("hip", "knee", "ankle"):
        joints[J[f"right_{n}"], 1] += 0.008
    lib = h.library_of(np.vstack([joints[None], library.joints[:50]]))
    for k in (1, 2, 3):
        bpy.ops.wm.read_factory_settings(use_empty=True)
        _pa().library.clear_cache()
        ob = posed(ctx, tmp_path, lib, index=0, k=k)
        targets = feet_on_floor_checked(ctx, ob, f"standing, k={k}")
        assert targets.contact == SIDES


@pytest.mark.parametrize("rig", ["metarig", "mixamo", "perspective"])
def test_other_rigs_and_a_perspective_camera(clean, tmp_path, library, rig):
    """A Rigify metarig, a Mixamo-style rig in centimetres lying in its FBX axes, and the mannequin
    before a perspective reference camera (the lines of sight then meet at the eye)."""
    ctx = clean
    for index in (41, 75, 160):
        bpy.ops.wm.read_factory_settings(use_empty=True)
        _pa().library.clear_cache()
        h.png(str(tmp_path / "ref.png"))
        projection = 'PERSP' if rig == "perspective" else 'ORTHO'
        assert bpy.ops.posture.load_image(filepath=str(tmp_path / "ref.png"), projection=projection) == {'FINISHED'}
        assert ctx.scene.posture.camera.data.type == projection
        h.figure_json(str(tmp_path / "fig.json"), h.project(library.joints[index].astype(float), 2), 2)
        assert bpy.ops.posture.import_figure(filepath=str(tmp_path / "fig.json")) == {'FINISHED'}
        _pa().library.set_library(library, "test")
        if rig == "metarig":
            ob = h.make_armature(ctx, "metarig", h.rigify_bones())
        elif rig == "mixamo":
            ob = h.make_armature(ctx, "Armature", h.mixamo_bones(), rotation=(math.pi / 2, 0, 0), scale=0.01)
        else:
            bpy.ops.posture.create_mannequin()
            ob = ctx.scene.posture.armature
        ctx.scene.posture.armature = ob
        assert bpy.ops.posture.reconstruct() == {'FINISHED'}
        feet_on_floor_checked(ctx, ob, f"{rig}, posture {index}")


# ------------------------------------------------------------------ the sample scenes

@pytest.fixture(scope="module")
def samples(posture, tmp_path_factory):
    from sample_scenes import build
    out = tmp_path_factory.mktemp("feet-samples")
    entries = build.build_samples(out, SAMPLE_SIZE, log=None)
    yield out, entries
    bpy.ops.wm.read_factory_settings(use_empty=True)


def test_sample_scenes(samples):
    out, entries = samples
    raised = []
    for e in entries:
        bpy.ops.wm.open_mainfile(filepath=str(out / e["blend"]))
        _pa().library.clear_cache()
        ctx = bpy.context
        assert bpy.ops.posture.reconstruct() == {'FINISHED'}, e["name"]
        targets = feet_on_floor_checked(ctx, ctx.scene.posture.armature, e["name"])
        raised += [(e["name"], s) for s in targets.raised]
    assert raised                     # the kick or the arabesque keeps a foot up
    bpy.ops.wm.read_factory_settings(use_empty=True)


# ------------------------------------------------------------------ labelled photos

def _name(label):
    return label.lower().replace("-", "_").replace(" ", "_")


def photo_figures():
    """(label, width, height, (14, 2) pixels) of every labelled person of ../shared/data/photos
    with all twelve limb joints (so both ankles) labelled; pelvis and neck where the data set
    has none: the midpoints of the hips and of the shoulders."""
    JOINTS = h.core().body.JOINTS
    out = []
    for root, _, files in os.walk(PHOTOS):
        for f in sorted(files):
            if not f.startswith("test_") or not f.endswith(".json") or "_det_" in f or "detections" in f:
                continue
            with open(os.path.join(root, f)) as fh:
                data = json.load(fh)
            if "categories" not in data or "annotations" not in data:
                continue
            names = [_name(n) for n in data["categories"][0]["keypoints"]]
            aliases = {"thorax": "neck"}
            images = {im["id"]: im for im in data["images"]}
            for ann in data["annotations"]:
                kp = np.asarray(ann.get("keypoints", []), dtype=float).reshape(-1, 3)
                if len(kp) != len(names) or ann["image_id"] not in images:
                    continue
                got = {aliases.get(n, n): p[:2] for n, p in zip(names, kp) if p[2] > 0}
                limbs = [n for n in JOINTS if n not in ("pelvis", "neck")]
                if any(n not in got for n in limbs):
                    continue
                got.setdefault("pelvis", 0.5 * (got["left_hip"] + got["right_hip"]))
                got.setdefault("neck", 0.5 * (got["left_shoulder"] + got["right_shoulder"]))
                im = images[ann["image_id"]]
                out.append((f"{f}#{ann.get('id')}", im["width"], im["height"], np.array([got[n] for n in JOINTS])))
    return out


def test_labelled_photos(clean, tmp_path):
    if not os.path.isdir(PHOTOS):
        pytest.skip(f"no labelled photos at {os.path.normpath(PHOTOS)} (see the data's SOURCE.md)")
    figures = photo_figures()
    if not figures:
        pytest.skip("no photo label with both legs labelled")
    ctx = clean
    for label, width, height, points in figures:
        bpy.ops.wm.read_factory_settings(use_empty=True)
        _pa().library.clear_cache()
        path = h.figure_json(str(tmp_path / "photo.json"), points, 1, width, height)
        with open(path) as f:
            data = json.load(f)
        data["root_direction"] = "auto"
        with open(path, "w") as f:
            json.dump(data, f)
        assert bpy.ops.posture.import_figure(filepath=path) == {'FINISHED'}, label
        assert bpy.ops.posture.create_mannequin() == {'FINISHED'}
        assert bpy.ops.posture.reconstruct() == {'FINISHED'}, label
        feet_on_floor_checked(ctx, ctx.scene.posture.armature, label)
