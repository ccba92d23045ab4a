"""Rigify- and Mixamo-named armatures, presets, the mapping table."""

import json
import math

import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_e2e import check_directions, setup_scene  # noqa: E402


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(300, seed=1))


def test_rigify_named_armature(clean, tmp_path, library):
    ctx = clean
    setup_scene(ctx, tmp_path, library, index=11, k=8)
    ob = h.make_armature(ctx, "metarig", h.rigify_bones())
    pa = h.load_package().posture_addon
    assert pa.rigs.resolve_mapping(ob).preset == "RIGIFY_META"
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    check_directions(ctx, ob, library)


@pytest.mark.parametrize("prefix", ["mixamorig:", ""])
def test_mixamo_named_armature(clean, tmp_path, library, prefix):
    ctx = clean
    setup_scene(ctx, tmp_path, library, index=23, k=4)
    ob = h.make_armature(ctx, "Armature", h.mixamo_bones(prefix), rotation=(math.pi / 2, 0, 0), scale=0.01)
    pa = h.load_package().posture_addon
    assert pa.rigs.resolve_mapping(ob).preset == "MIXAMO"
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    check_directions(ctx, ob, library)
    # the rig stands upright before the camera: its rest up is the world's up
    assert ob.matrix_world.to_3x3().normalized()[2][1] == pytest.approx(1.0, abs=1e-6)


def test_custom_table_save_load(clean, tmp_path, library):
    ctx = clean
    setup_scene(ctx, tmp_path, library)
    bones = {k.replace("spine", "sp").replace("upper_arm", "ua").replace("forearm", "fa")
             .replace("thigh", "th").replace("shin", "sh"): (hd, tl, p and p.replace("spine", "sp")
             .replace("upper_arm", "ua").replace("forearm", "fa").replace("thigh", "th").replace("shin", "sh"))
             for k, (hd, tl, p) in h.rigify_bones().items()}
    ob = h.make_armature(ctx, "odd", bones)
    with pytest.raises(RuntimeError, match="unmapped segments"):
        bpy.ops.posture.reconstruct()
    assert bpy.ops.posture.detect_bone_map() == {'FINISHED'}      # no preset: empty table rows
    assert ob.posture.rig_preset == 'CUSTOM' and len(ob.posture.bone_map) == 9
    rows = {r.name: r for r in ob.posture.bone_map}
    rows["torso"].bones = "sp, sp.001, sp.002, sp.003"
    for side, s in (("left", "L"), ("right", "R")):
        rows[f"{side}_upper_arm"].bones = f"ua.{s}"
        rows[f"{side}_lower_arm"].bones = f"fa.{s}"
        rows[f"{side}_upper_leg"].bones = f"th.{s}"
        rows[f"{side}_lower_leg"].bones = f"sh.{s}"
    path = str(tmp_path / "map.json")
    assert bpy.ops.posture.save_bone_map(filepath=path) == {'FINISHED'}
    assert json.load(open(path))["segments"]["torso"] == ["sp", "sp.001", "sp.002", "sp.003"]
    ob.posture.bone_map.clear()
    assert bpy.ops.posture.load_bone_map(filepath=path) == {'FINISHED'}
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    check_directions(ctx, ob, library)
    rows = {r.name: r for r in ob.posture.bone_map}
    rows["torso"].bones = "sp, nonexistent"
    with pytest.raises(RuntimeError, match="do not exist"):
        bpy.ops.posture.reconstruct()


def test_mannequin_detected_by_names(clean):
    pa = h.load_package().posture_addon
    bpy.ops.posture.create_mannequin()
    ob = bpy.context.scene.posture.armature
    ob.posture.rig_preset = 'AUTO'
    assert pa.rigs.resolve_mapping(ob).preset == "MANNEQUIN"
    assert bpy.ops.posture.detect_bone_map() == {'FINISHED'}
    assert {r.name: r.bones for r in ob.posture.bone_map}["torso"] == "Torso"
    body = [o for o in bpy.data.objects if o.type == 'MESH' and o.parent == ob]
    assert body and body[0].modifiers[0].object == ob


def unreal_bones():
    """Unreal Engine mannequin names (no Posture preset), metres, Z up, facing -Y, with twist bones."""
    b = {"pelvis": ((0, 0, 1.0), (0, 0, 1.1), None),
         "spine_01": ((0, 0, 1.1), (0, 0, 1.25), "pelvis"),
         "spine_02": ((0, 0, 1.25), (0, 0, 1.4), "spine_01"),
         "spine_03": ((0, 0, 1.4), (0, 0, 1.5), "spine_02"),
         "neck_01": ((0, 0, 1.5), (0, 0, 1.6), "spine_03")}
    for s, x in (("l", 1), ("r", -1)):
        b[f"clavicle_{s}"] = ((x * 0.03, 0, 1.46), (x * 0.17, 0, 1.46), "spine_03")
        b[f"upperarm_{s}"] = ((x * 0.17, 0, 1.46), (x * 0.30, 0, 1.44), f"clavicle_{s}")
        b[f"upperarm_twist_01_{s}"] = ((x * 0.30, 0, 1.44), (x * 0.43, 0, 1.42), f"upperarm_{s}")
        b[f"lowerarm_{s}"] = ((x * 0.43, 0, 1.42), (x * 0.68, 0, 1.40), f"upperarm_twist_01_{s}")
        b[f"hand_{s}"] = ((x * 0.68, 0, 1.40), (x * 0.76, 0, 1.40), f"lowerarm_{s}")
        b[f"thigh_{s}"] = ((x * 0.09, 0, 0.96), (x * 0.10, 0, 0.54), "pelvis")
        b[f"calf_{s}"] = ((x * 0.10, 0, 0.54), (x * 0.10, 0.02, 0.10), f"thigh_{s}")
        b[f"foot_{s}"] = ((x * 0.10, 0.02, 0.10), (x * 0.10, -0.12, 0.02), f"calf_{s}")
    return b


def test_unknown_rig_mapped_by_the_bvh_name_table(clean, tmp_path, library):
    """No preset knows Unreal's names: core's BVH name table maps them, twist bones included."""
    ctx = clean
    setup_scene(ctx, tmp_path, library, index=5, k=3)
    ob = h.make_armature(ctx, "SK_Mannequin", unreal_bones())
    pa = h.load_package().posture_addon
    mapping = pa.rigs.resolve_mapping(ob)
    assert mapping.preset == "NAMES"
    assert mapping.segments["left_upper_arm"] == ["upperarm_l", "upperarm_twist_01_l"]
    assert mapping.segments["torso"] == ["pelvis", "spine_01", "spine_02", "spine_03"]
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    check_directions(ctx, ob, library)
