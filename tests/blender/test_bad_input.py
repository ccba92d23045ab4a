"""Bad input in the scene: a report (RuntimeError for a Python caller), CANCELLED, the scene unchanged."""

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_e2e import setup_scene  # noqa: E402


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(100, seed=2))


def unchanged(ctx, op, match, **kwargs):
    before = h.scene_state(ctx)
    with pytest.raises(RuntimeError, match=match):
        op(**kwargs)
    assert h.scene_state(ctx) == before


def test_reconstruct_without_markers(clean, tmp_path, library):
    ctx = clean
    h.png(str(tmp_path / "ref.png"))
    bpy.ops.posture.load_image(filepath=str(tmp_path / "ref.png"))
    bpy.ops.posture.create_mannequin()
    h.load_package().posture_addon.library.set_library(library)
    unchanged(ctx, bpy.ops.posture.reconstruct, "no marker for pelvis")


def test_reconstruct_without_camera(clean, library):
    bpy.ops.posture.create_mannequin()
    h.load_package().posture_addon.library.set_library(library)
    unchanged(clean, bpy.ops.posture.reconstruct, "Reference camera")


def test_missing_marker_and_hidden_pelvis(clean, tmp_path, library):
    ctx = clean
    setup_scene(ctx, tmp_path, library)
    bpy.ops.posture.create_mannequin()
    pa = h.load_package().posture_addon
    markers = pa.scene.marker_objects(ctx.scene)
    bpy.data.objects.remove(markers["left_elbow"], do_unlink=True)
    unchanged(ctx, bpy.ops.posture.reconstruct, "no marker for left_elbow")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    setup_scene(ctx, tmp_path, library)
    bpy.ops.posture.create_mannequin()
    pa.scene.marker_objects(ctx.scene)["pelvis"].posture.hidden = True
    unchanged(ctx, bpy.ops.posture.reconstruct, "pelvis must be visible")


def test_no_armature_and_several(clean, tmp_path, library):
    ctx = clean
    setup_scene(ctx, tmp_path, library)
    unchanged(ctx, bpy.ops.posture.reconstruct, "no armature")
    h.make_armature(ctx, "a", h.rigify_bones())
    h.make_armature(ctx, "b", h.rigify_bones())
    ctx.view_layer.objects.active = None
    unchanged(ctx, bpy.ops.posture.reconstruct, "several armatures")


def test_unmapped_bones(clean, tmp_path, library):
    ctx = clean
    setup_scene(ctx, tmp_path, library)
    h.make_armature(ctx, "blob", {"Bone": ((0, 0, 0), (0, 0, 1), None), "Bone.001": ((0, 0, 1), (0, 0, 2), "Bone")})
    unchanged(ctx, bpy.ops.posture.reconstruct, "unmapped segments: torso")
    unchanged(ctx, bpy.ops.posture.add_feet_ik, "unmapped segments")
    unchanged(ctx, bpy.ops.posture.insert_keyframe, "unmapped segments")


def test_unreadable_image(clean, tmp_path):
    ctx = clean
    bad = tmp_path / "broken.png"
    bad.write_bytes(b"this is not a png")
    unchanged(ctx, bpy.ops.posture.load_image, "cannot read the image", filepath=str(bad))
    unchanged(ctx, bpy.ops.posture.load_image, "no such image", filepath=str(tmp_path / "none.png"))


def test_unreadable_bvh_and_figure(clean, tmp_path, library):
    ctx = clean
    setup_scene(ctx, tmp_path, library)
    bpy.ops.posture.create_mannequin()
    bad = tmp_path / "broken.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{ OFFSET 0 0\n")
    pa = h.load_package().posture_addon
    pa.library.clear_cache()
    bpy.ops.posture.add_library_files(filepath=str(bad))
    unchanged(ctx, bpy.ops.posture.build_library, "broken.bvh")
    unchanged(ctx, bpy.ops.posture.reconstruct, "broken.bvh")
    fig = tmp_path / "bad.json"
    fig.write_text('{"format": "posture-figure/1", "joints": {"pelvis": [1, 2]}}')
    unchanged(ctx, bpy.ops.posture.import_figure, "lacks", filepath=str(fig))
    fig.write_text('{"format": "posture-figure/1",')
    unchanged(ctx, bpy.ops.posture.import_figure, "malformed JSON", filepath=str(fig))


def test_figure_size_mismatch_and_no_size(clean, tmp_path, library):
    ctx = clean
    points = h.project(library.joints[3].astype(float), 1)
    h.figure_json(str(tmp_path / "f.json"), points, 1, width=800, height=600)
    h.png(str(tmp_path / "ref.png"))
    bpy.ops.posture.load_image(filepath=str(tmp_path / "ref.png"))
    unchanged(ctx, bpy.ops.posture.import_figure, "reference image is 600 x 600", filepath=str(tmp_path / "f.json"))


def test_flip_and_candidates_before_reconstruct(clean):
    unchanged(clean, bpy.ops.posture.flip_depth, "reconstruct first", segment="torso")
    unchanged(clean, bpy.ops.posture.choose_candidate, "reconstruct first", index=0)


def test_binary_figure_is_refused_with_a_message(clean, tmp_path, library):
    ctx = clean
    setup_scene(ctx, tmp_path, library)
    fig = tmp_path / "photo.json"
    fig.write_bytes(bytes(range(256)) * 4)
    unchanged(ctx, bpy.ops.posture.import_figure, "must be UTF-8 text", filepath=str(fig))


@pytest.mark.parametrize("where", [(1e300, -1e300), (-1e5, 4e5)])
def test_a_marker_far_off_the_image_is_refused(clean, tmp_path, library, where):
    """A stray marker would give a NaN armature or one scaled x400: refused, naming the joint."""
    ctx = clean
    setup_scene(ctx, tmp_path, library)
    bpy.ops.posture.create_mannequin()
    pa = h.load_package().posture_addon
    plane = pa.scene.image_plane(ctx.scene)
    pa.scene.set_marker_pixels(pa.scene.marker_objects(ctx.scene)["left_wrist"], np.array(where), plane)
    ctx.view_layer.update()
    unchanged(ctx, bpy.ops.posture.reconstruct, "left_wrist")
