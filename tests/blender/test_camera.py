"""A perspective reference camera with an impossible focal length (1-2 px) is bad input:
CANCELLED with a message naming it, the scene unchanged (issue 12, item 5), where it was an
internal ZeroDivisionError."""

import json
import math

import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_e2e import setup_scene  # noqa: E402

TOO_SHORT = "Reference camera: a focal length of .* px sees more than 150 degrees"


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(100, seed=2))


def camera_state(ctx):
    state = h.scene_state(ctx)
    s = ctx.scene.posture
    state["camera"] = (s.camera.data.type, round(s.camera.data.lens, 6), s.projection)
    return state


def refused(ctx, op, **kwargs):
    before = camera_state(ctx)
    with pytest.raises(RuntimeError, match=TOO_SHORT) as exc:
        op(**kwargs)
    assert "internal error" not in str(exc.value)
    assert camera_state(ctx) == before


@pytest.mark.parametrize("focal", [1.0, 1.5, 2.0])
def test_update_camera_and_reconstruct_refuse_a_tiny_focal_length(clean, tmp_path, library, focal):
    ctx = clean
    setup_scene(ctx, tmp_path, library)
    bpy.ops.posture.create_mannequin()
    s = ctx.scene.posture
    s.projection, s.focal_px = 'PERSP', focal
    refused(ctx, bpy.ops.posture.update_camera)
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}    # the camera is still the orthographic one
    # a figure that brings such a focal length with it is refused on import (core's figure rules)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    points = h.project(library.joints[7].astype(float), 2)
    path = h.figure_json(str(tmp_path / "fig.json"), points, 2)
    data = json.load(open(path))
    data["camera"] = {"focal_px": focal}
    json.dump(data, open(path, "w"))
    before = h.scene_state(ctx)
    with pytest.raises(RuntimeError, match="camera.focal_px"):
        bpy.ops.posture.import_figure(filepath=path)
    assert h.scene_state(ctx) == before
    # a perspective reference camera whose lens is then set too short on the camera itself:
    # Reconstruct and Export refuse it
    data["camera"] = {"focal_px": 1000.0}
    json.dump(data, open(path, "w"))
    assert bpy.ops.posture.import_figure(filepath=path) == {'FINISHED'}
    h.load_package().posture_addon.library.set_library(library, "test")
    bpy.ops.posture.create_mannequin()
    assert ctx.scene.posture.camera.data.type == 'PERSP'
    ctx.scene.posture.camera.data.lens = 1.0           # Blender's shortest: 16.7 px here
    refused(ctx, bpy.ops.posture.reconstruct)
    refused(ctx, bpy.ops.posture.export_figure, filepath=str(tmp_path / "out.json"))


def test_load_image_refuses_a_tiny_focal_length(clean, tmp_path):
    ctx = clean
    path = h.png(str(tmp_path / "ref.png"))
    ctx.scene.posture.focal_px = 1.0
    before = h.scene_state(ctx)
    with pytest.raises(RuntimeError, match=TOO_SHORT):
        bpy.ops.posture.load_image(filepath=path, projection='PERSP')
    assert h.scene_state(ctx) == before and ctx.scene.posture.projection == 'ORTHO'
    assert bpy.ops.posture.load_image(filepath=path) == {'FINISHED'}     # orthographic: no focal length


def test_the_shortest_focal_length_accepted(clean, tmp_path, library):
    ctx = clean
    setup_scene(ctx, tmp_path, library)
    bpy.ops.posture.create_mannequin()
    s = ctx.scene.posture
    s.projection = 'PERSP'
    shortest = math.hypot(600, 600) / 2 / math.tan(math.radians(75.0))      # 113.7 px
    s.focal_px = math.floor(shortest)
    refused(ctx, bpy.ops.posture.update_camera)
    for focal in (math.ceil(shortest), 600.0, 1000.0):
        s.focal_px = focal
        assert bpy.ops.posture.update_camera() == {'FINISHED'}
        assert bpy.ops.posture.reconstruct() == {'FINISHED'}
