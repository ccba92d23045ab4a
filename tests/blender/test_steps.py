"""Alternatives, depth flips, undo, keying, libraries from Actions and BVH."""

import os
import sys

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_e2e import bone_world_dir, check_directions, setup_scene  # noqa: E402


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(300, seed=1))


def posed(ctx, tmp_path, library, index=7, k=2):
    setup_scene(ctx, tmp_path, library, index=index, k=k)
    bpy.ops.posture.create_mannequin()
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    return ctx.scene.posture.armature


def directions(ob, mapping):
    return {s: bone_world_dir(ob, chain[0]) for s, chain in mapping.segments.items()}


def test_choose_candidate(clean, tmp_path, library):
    ctx = clean
    pkg = h.load_package()
    ob = posed(ctx, tmp_path, library)
    wm = ctx.window_manager.posture
    rows = [(c.posture, c.score) for c in wm.candidates]
    assert len(rows) == ctx.scene.posture.top_k
    assert bpy.ops.posture.choose_candidate(index=3) == {'FINISHED'}
    assert [(c.posture, c.score) for c in wm.candidates] == rows      # the list stays
    assert wm.candidate_index == 3
    pa = pkg.posture_addon
    mapping = pa.rigs.resolve_mapping(ob)
    fig = pa.scene.figure_from_scene(ctx.scene, pa.rigs.rest_segment_lengths(ob, mapping))
    want = pkg.core.reconstruct.reconstruct(fig, library, candidate=rows[3][0], options=pa.reconstruction.OPTIONS)
    assert pa.reconstruction.last(ctx)["result"].pivotal == rows[3][0]
    R = pa.scene.image_plane(ctx.scene).rotation()
    J = pkg.core.body.JOINT_INDEX
    for name, p, c in pkg.core.body.SEGMENTS:
        v = want.joints3d[J[c]] - want.joints3d[J[p]]
        assert np.allclose(bone_world_dir(ob, mapping.segments[name][0]), R @ (v / np.linalg.norm(v)), atol=1e-4)
    with pytest.raises(RuntimeError, match="no candidate"):
        bpy.ops.posture.choose_candidate(index=99)


def test_depth_flip_changes_exactly_that_segment(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    ob = posed(ctx, tmp_path, library)
    mapping = pa.rigs.resolve_mapping(ob)
    before = directions(ob, mapping)
    signs = {d.name: d.sign for d in ctx.window_manager.posture.depth_signs}
    seg = next(s for s in ("left_lower_arm", "right_lower_arm", "left_lower_leg", "right_lower_leg") if signs[s])
    R = pa.scene.image_plane(ctx.scene).rotation()
    assert bpy.ops.posture.flip_depth(segment=seg) == {'FINISHED'}
    after = directions(ob, mapping)
    new_signs = {d.name: d.sign for d in ctx.window_manager.posture.depth_signs}
    assert new_signs[seg] == -signs[seg]
    b, a = R.T @ before[seg], R.T @ after[seg]       # camera frame
    assert np.allclose(a[:2], b[:2], atol=1e-5) and a[2] == pytest.approx(-b[2], abs=1e-5)
    for s in before:
        if s != seg:
            assert np.allclose(before[s], after[s], atol=1e-6), s
    # flipping back restores it
    assert bpy.ops.posture.flip_depth(segment=seg) == {'FINISHED'}
    assert np.allclose(directions(ob, mapping)[seg], before[seg], atol=1e-6)
    with pytest.raises(RuntimeError, match="unknown segment"):
        bpy.ops.posture.flip_depth(segment="tail")


def test_undo_restores_previous_pose(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    ob = posed(ctx, tmp_path, library)
    name = ob.name
    bone = pa.rigs.resolve_mapping(ob).segments["left_upper_arm"][0]
    q0 = tuple(ob.pose.bones[bone].rotation_quaternion)
    m0 = [tuple(r) for r in ob.matrix_world]
    bpy.ops.ed.undo_push(message="before")
    assert bpy.ops.posture.choose_candidate(index=4) == {'FINISHED'}
    bpy.ops.ed.undo_push(message="after")
    ob = bpy.data.objects[name]
    assert tuple(ob.pose.bones[bone].rotation_quaternion) != pytest.approx(q0, abs=1e-4)
    bpy.ops.ed.undo()
    ob = bpy.data.objects[name]
    assert tuple(ob.pose.bones[bone].rotation_quaternion) == pytest.approx(q0, abs=1e-6)
    assert [tuple(r) for r in ob.matrix_world] == [pytest.approx(r, abs=1e-6) for r in m0]


def test_keyframe_pose_asset_and_actions_library(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    ob = posed(ctx, tmp_path, library)
    ctx.scene.frame_set(1)
    assert bpy.ops.posture.insert_keyframe() == {'FINISHED'}
    assert bpy.ops.posture.choose_candidate(index=2) == {'FINISHED'}
    assert bpy.ops.posture.insert_keyframe(frame=5) == {'FINISHED'}
    action = ob.animation_data.action
    curves = pa.library.action_fcurves(action)
    assert curves and all(len(fc.keyframe_points) == 2 for fc in curves)
    assert bpy.ops.posture.save_pose_asset(name="Photo pose") == {'FINISHED'}
    asset = bpy.data.actions["Photo pose"]
    assert asset.asset_data is not None and pa.library.action_fcurves(asset)
    # the Actions of the file as a library: frames 1..5 of the keyed action (the asset's one frame too)
    ctx.scene.posture.library_source = 'ACTIONS'
    pa.library.clear_cache()
    assert bpy.ops.posture.build_library() == {'FINISHED'}
    lib = pa.library.cached()
    n_key = len(range(int(action.frame_range[0]), int(action.frame_range[1]) + 1))
    assert len(lib) >= n_key and ctx.window_manager.posture.library_count == len(lib)
    # its postures carry the rig's own segment lengths (object scale included, metres)
    lengths = pa.rigs.rest_segment_lengths(ob, pa.rigs.resolve_mapping(ob))
    scale = float(np.mean(ob.matrix_world.to_scale()))
    got = lib.segment_lengths[0]
    want = np.array([lengths[s] for s in h.core().body.SEGMENT_NAMES]) * scale
    assert np.allclose(got, want, rtol=1e-4)


def test_bvh_library_through_operators(clean, tmp_path):
    sys.path.insert(0, os.path.join(h.ROOT, "tests"))
    bvh_text = pytest.importorskip("bvh_text")
    ctx = clean
    rng = np.random.default_rng(0)
    root = bvh_text.CMU_HUMANOID
    frames = 12
    motion = rng.normal(scale=15.0, size=(frames, bvh_text.channel_count(root)))
    motion[:, :3] = 0.0
    folder = tmp_path / "bvh"
    folder.mkdir()
    (folder / "walk.bvh").write_text(bvh_text.make_bvh_text(root, motion))
    (folder / "run.bvh").write_text(bvh_text.make_bvh_text(root, motion[:5]))
    assert bpy.ops.posture.add_library_files(directory=str(folder), files=[{"name": "walk.bvh"}]) == {'FINISHED'}
    assert bpy.ops.posture.add_library_files(filepath=str(folder)) == {'FINISHED'}    # a folder
    assert ctx.scene.posture.library_source == 'FILES' and len(ctx.scene.posture.library_files) == 2
    assert bpy.ops.posture.build_library() == {'FINISHED'}
    assert ctx.window_manager.posture.library_count == frames + frames + 5
    lib = h.load_package().posture_addon.library.cached()
    assert bpy.ops.posture.build_library() == {'FINISHED'}          # forced rebuild is a new object
    ctx.scene.posture.library_step = 2
    lib2, _ = h.load_package().posture_addon.library.build(ctx.scene)
    assert len(lib2) == 6 + 6 + 3
    again, _ = h.load_package().posture_addon.library.build(ctx.scene)
    assert again is lib2                                             # cached, not rebuilt
    assert lib is not lib2
