"""Markers: the one conversion, the placement logic as plain functions, swap, export/import, overlay lines."""

import json

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_e2e import setup_scene  # noqa: E402


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(50, seed=3))


def test_placement_state_order_hide_back_cancel(posture):
    PS = posture.posture_addon.operators.markers.PlacementState
    JOINTS = posture.core.body.JOINTS
    s = PS()
    assert s.current == "pelvis" and "pelvis" in s.prompt() and "1/14" in s.prompt()
    s.click((10, 20))
    s.click((11, 5))
    assert s.current == "left_shoulder"
    s.hide()
    assert np.isnan(s.points[2]).all() and s.current == "left_elbow"
    s.back()
    assert s.current == "left_shoulder" and np.isnan(s.points[2]).all()
    s.back()
    assert s.current == "neck" and np.isnan(s.points[1]).all()    # back restores what was there before
    for i in range(1, 14):
        s.click((i, i))
    assert s.done and s.current is None and s.points[13].tolist() == [13, 13]
    s.click((99, 99))                                              # ignored after the last joint
    assert s.points[13].tolist() == [13, 13]
    before = np.arange(28, dtype=float).reshape(14, 2)
    s = PS(before)
    s.click((0, 0))
    s.back()
    assert s.points[0].tolist() == [0, 1]
    s.click((5, 5))
    s.cancel()
    assert s.cancelled and np.array_equal(s.points, before)
    assert len(JOINTS) == 14


def test_ray_to_image_plane_maths(clean, tmp_path):
    pa = h.load_package().posture_addon
    h.png(str(tmp_path / "ref.png"), 600, 400)
    bpy.ops.posture.load_image(filepath=str(tmp_path / "ref.png"))
    plane = pa.scene.image_plane(clean.scene)
    cam = plane.camera
    # orthographic: a ray along the view axis from any point hits where it started
    for uv in ((0, 0), (600, 400), (123.4, 321.0)):
        world = plane.pixels_to_world(uv, depth=plane.distance * 0.3)
        view = np.array(cam.matrix_world.to_3x3()) @ np.array([0, 0, -1.0])
        assert np.allclose(plane.ray_to_pixels(world, view), uv, atol=1e-4)
        assert np.allclose(plane.world_to_pixels(plane.pixels_to_world(uv)), uv, atol=1e-4)
    # the image empty spans the image: its larger side is k * max(W, H)
    ob = clean.scene.posture.image_object
    assert ob.empty_display_size == pytest.approx(plane.k * 600)
    # a ray pointing away misses
    assert plane.ray_to_pixels(cam.matrix_world.translation, -view) is None
    # perspective: the ray from the camera centre through a plane point comes back to it
    clean.scene.posture.projection = 'PERSP'
    clean.scene.posture.focal_px = 800.0
    assert bpy.ops.posture.update_camera() == {'FINISHED'}
    plane = pa.scene.image_plane(clean.scene)
    origin = np.array(cam.matrix_world.translation)
    for uv in ((10, 10), (300, 200), (590, 20)):
        p = np.array(plane.pixels_to_world(uv, depth=plane.distance * 0.5))
        assert np.allclose(plane.ray_to_pixels(origin, p - origin), uv, atol=1e-4)
        assert np.allclose(plane.world_to_pixels(p), uv, atol=1e-4)
    # the camera's view matches: lens from the focal length in pixels
    assert cam.data.lens == pytest.approx(800.0 * cam.data.sensor_width / 600)


def test_swap_export_import_roundtrip(clean, tmp_path, library):
    ctx = clean
    pkg = h.load_package()
    pa = pkg.posture_addon
    points = setup_scene(ctx, tmp_path, library, index=5, k=3, hidden=("left_wrist",))
    markers = pa.scene.read_markers(ctx.scene)
    assert np.isnan(markers[pkg.core.body.JOINT_INDEX["left_wrist"]]).all()
    assert bpy.ops.posture.swap_left_right() == {'FINISHED'}
    swapped = pa.scene.read_markers(ctx.scene)
    J = pkg.core.body.JOINT_INDEX
    assert np.allclose(swapped[J["left_elbow"]], points[J["right_elbow"]], atol=1e-3)
    assert np.isnan(swapped[J["right_wrist"]]).all()
    out = str(tmp_path / "out.json")
    assert bpy.ops.posture.export_figure(filepath=out) == {'FINISHED'}
    data = json.load(open(out))
    assert data["format"] == "posture-figure/1" and data["root_direction"] == 3
    assert data["joints"]["right_wrist"] is None
    assert data["image"]["width"] == 600
    fig = pkg.core.figure.load_figure(out)          # the command line reads what the add-on writes
    assert np.allclose(np.nan_to_num(fig.points), np.nan_to_num(swapped), atol=1e-6)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    assert bpy.ops.posture.import_figure(filepath=out) == {'FINISHED'}   # no image: the figure's size
    assert ctx.scene.posture.image_width == 600
    assert np.allclose(np.nan_to_num(pa.scene.read_markers(ctx.scene)), np.nan_to_num(swapped), atol=1e-3)


def test_markers_moved_like_with_g(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    setup_scene(ctx, tmp_path, library)
    plane = pa.scene.image_plane(ctx.scene)
    ob = pa.scene.marker_objects(ctx.scene)["neck"]
    ob.location.x += plane.k * 10          # 10 px to the right
    ob.location.z += 1.0                   # off the plane: an orthographic camera does not care
    uv = pa.scene.read_markers(ctx.scene)[1]
    before = h.project(library.joints[7].astype(float), 2)[1]
    assert np.allclose(uv, before + [10, 0], atol=1e-3)


def test_overlay_lines(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    setup_scene(ctx, tmp_path, library, hidden=("right_knee",))
    ctx.view_layer.update()
    lines = pa.draw.skeleton_lines(ctx.scene)
    assert len(lines) == 13 - 2          # 9 segments + 4 girdle links, minus the two at the right knee
    colours = {c for _, _, c in lines}
    assert pa.draw.COLOURS["left"] in colours and pa.draw.COLOURS["right"] in colours


def test_scene_frames_rig_placement_and_library(clean, tmp_path):
    """scene.py's conversions of a rig: upright before the camera, its pelvis on the pelvis ray,
    and its world joints in core's library frame (Y up, facing +Z)."""
    pkg = h.load_package()
    pa, body = pkg.posture_addon, pkg.core.body
    h.png(str(tmp_path / "ref.png"))
    bpy.ops.posture.load_image(filepath=str(tmp_path / "ref.png"))
    bpy.ops.posture.create_mannequin()
    ob = clean.scene.posture.armature
    mapping = pa.rigs.resolve_mapping(ob)
    rest = pa.rigs.rest_joints(ob, mapping)
    plane = pa.scene.image_plane(clean.scene)
    rot = plane.armature_rotation(rest)
    # the rig's up (armature +Z) is the world's, the level camera's up; its left (+X) is image right
    assert np.allclose(rot @ [0, 0, 1], [0, 0, 1], atol=1e-12)
    assert np.allclose(rot @ [0, 0, 1], plane.rotation()[:, 1], atol=1e-6)
    assert np.allclose(rot @ [1, 0, 0], plane.rotation()[:, 0], atol=1e-6)
    pelvis = rest[body.JOINT_INDEX["pelvis"]]
    matrix, scale = plane.armature_placement(200.0, (250.0, 310.0), rest, pelvis, 1.0)
    assert scale == pytest.approx(200.0 * plane.k)
    world = matrix[:3, :3] @ pelvis + matrix[:3, 3]
    assert np.allclose(plane.world_to_pixels(world), (250.0, 310.0), atol=1e-6)
    # the mannequin faces -Y in Blender's world: +Z in core's library frame, in metres
    clean.view_layer.update()
    joints = pa.scene.world_to_library(pa.pose.posed_joints(ob, mapping), 2.0)
    assert np.allclose(body.facing(joints), [0, 0, 1], atol=1e-6)
    assert joints[body.JOINT_INDEX["neck"], 1] - joints[body.JOINT_INDEX["pelvis"], 1] == pytest.approx(2 * 0.5)
