"""A photo taken from above (issue 9): core estimates the camera's pitch; Stand Upright tilts the
reference camera to it, so the rig stands on the world's floor as the person did, still on its
markers; from then on the camera's tilt is the pitch. A camera with keyed rotations is refused."""

import math

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_e2e import bone_world_dir  # noqa: E402
from test_steps import degrees  # noqa: E402

PITCH = 14.0          # the photo's camera looks down by this much
K, INDEX = 2, 11


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(300, seed=1))


def pitched_photo(ctx, tmp_path, library):
    """The markers of library posture INDEX seen from K by a camera pitched down by PITCH; returns
    the posture in the level camera's frame."""
    body = h.core().body
    level = library.joints[INDEX].astype(float) @ body.view_rotation(body.view_angle(K)).T
    seen = level @ body.pitch_rotation(math.radians(PITCH)).T
    seen = seen - seen[body.JOINT_INDEX["pelvis"]]
    points = np.stack([300.0 + 180.0 * seen[:, 0], 330.0 - 180.0 * seen[:, 1]], axis=-1)
    h.png(str(tmp_path / "ref.png"))
    assert bpy.ops.posture.load_image(filepath=str(tmp_path / "ref.png")) == {'FINISHED'}
    h.figure_json(str(tmp_path / "fig.json"), points, K)
    assert bpy.ops.posture.import_figure(filepath=str(tmp_path / "fig.json")) == {'FINISHED'}
    h.load_package().posture_addon.library.set_library(library, "test")
    assert bpy.ops.posture.create_mannequin() == {'FINISHED'}
    return level


def torso_lean(ob):
    """Degrees between the rig's torso bone and the world's up."""
    return degrees(bone_world_dir(ob, "Torso"), np.array([0.0, 0.0, 1.0]))


def test_stand_upright_tilts_the_camera_and_the_rig_stands_as_the_person(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    level = pitched_photo(ctx, tmp_path, library)
    body = h.core().body
    truth_lean = degrees(level[body.JOINT_INDEX["neck"]] / np.linalg.norm(level[body.JOINT_INDEX["neck"]]),
                         np.array([0.0, 1.0, 0.0]))
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    last = ctx.scene.posture.result
    ob = ctx.scene.posture.armature
    estimate = last.pitch_deg
    assert 0.5 * PITCH < estimate < 1.5 * PITCH                          # seen from above
    leaning = torso_lean(ob)
    assert abs(leaning - truth_lean) > 0.4 * estimate                     # the level camera: the rig leans
    assert last.residual_mean_px < 2.0
    camera = ctx.scene.posture.camera
    marker = pa.scene.marker_objects(ctx.scene)["left_wrist"]
    marker_local = marker.location.copy()

    assert bpy.ops.posture.stand_upright() == {'FINISHED'}
    plane = pa.scene.image_plane(ctx.scene)
    assert plane.pitch_deg() == estimate and ctx.scene.posture.pitch_source == 'CAMERA'
    assert last.pitch_deg == estimate
    assert (marker.location - marker_local).length < 1e-9                 # the markers went with the camera
    assert np.allclose(np.array(ob.matrix_world.to_3x3().normalized())[:, 2], [0, 0, 1], atol=1e-6)  # its up: the world's
    assert abs(torso_lean(ob) - truth_lean) < abs(leaning - truth_lean) - 0.4 * estimate
    assert last.residual_mean_px < 2.0                                    # still on its markers
    # the rig's segments are core's result turned from the (now tilted) camera's frame to the world
    fig = pa.scene.figure_from_scene(ctx.scene)
    again = h.core().reconstruct.reconstruct(fig, library, options=pa.reconstruction.options_for(ctx.scene, plane))
    assert again.pitch_deg == estimate                                    # the camera's tilt, given
    for name, bone in (("left_upper_arm", "UpperArm.L"), ("right_lower_leg", "LowerLeg.R")):
        j = body.SEGMENT_NAMES.index(name)
        want = plane.rotation() @ body.segment_vectors(again.joints3d)[j]
        assert degrees(bone_world_dir(ob, bone), want / np.linalg.norm(want)) < 0.5, name
    # Reconstruct again: the same pitch, given by the camera, and the same pose (to a hair: a given
    # pitch re-ranks the whole pool at once, an estimated one the level pass's best)
    before = [bone_world_dir(ob, b) for b in ("Torso", "UpperArm.L", "LowerLeg.R")]
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    assert ctx.scene.posture.result.pitch_deg == estimate
    after = [bone_world_dir(ob, b) for b in ("Torso", "UpperArm.L", "LowerLeg.R")]
    assert max(degrees(a, b) for a, b in zip(before, after)) < 0.2


def test_a_level_reference_camera_means_a_level_photo_and_keyed_rotations_are_refused(clean, tmp_path, library):
    ctx = clean
    pitched_photo(ctx, tmp_path, library)
    ctx.scene.posture.pitch_source = 'CAMERA'
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    assert ctx.scene.posture.result.pitch_deg == 0.0
    ctx.scene.posture.pitch_source = 'ESTIMATE'
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    camera = ctx.scene.posture.camera
    # a solve that cannot be posed again (the library changed since): the camera stays as it was
    h.load_package().posture_addon.library.set_library(h.library_of(library.joints[:50].astype(float)), "other")
    before = h.scene_state(ctx)
    with pytest.raises(RuntimeError, match="library changed"):
        bpy.ops.posture.stand_upright()
    assert h.scene_state(ctx) == before and ctx.scene.posture.pitch_source == 'ESTIMATE'
    h.load_package().posture_addon.library.set_library(library, "test")
    camera.keyframe_insert("rotation_euler", frame=1)
    before = h.scene_state(ctx)
    with pytest.raises(RuntimeError, match="keyed rotations"):
        bpy.ops.posture.stand_upright()
    assert h.scene_state(ctx) == before
