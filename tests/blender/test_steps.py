"""Alternatives, depth flips, undo, keying, libraries from Actions and BVH."""

import os
import sys

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_e2e import bone_world_dir, setup_scene  # noqa: E402


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(300, seed=1))


def posed(ctx, tmp_path, library, index=7, k=2):
    setup_scene(ctx, tmp_path, library, index=index, k=k)
    bpy.ops.posture.create_mannequin()
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    return ctx.scene.posture.armature


def camera_directions(ctx, ob, mapping):
    """Each segment's first bone's direction in the camera frame (core's)."""
    R = h.load_package().posture_addon.scene.image_plane(ctx.scene).rotation()
    return {s: R.T @ bone_world_dir(ob, chain[0]) for s, chain in mapping.segments.items()}


def degrees(a, b):
    return float(np.degrees(np.arccos(np.clip(np.dot(a, b), -1.0, 1.0))))


def figure_of(ctx, ob):
    pa = h.load_package().posture_addon
    return pa.scene.figure_from_scene(ctx.scene, pa.reconstruction.person_lengths(ob, pa.rigs.resolve_mapping(ob)))


def test_choose_candidate(clean, tmp_path, library):
    ctx = clean
    pkg = h.load_package()
    pa = pkg.posture_addon
    ob = posed(ctx, tmp_path, library)
    mapping = pa.rigs.resolve_mapping(ob)
    last = ctx.scene.posture.result
    rows = [(c.posture, c.score) for c in last.candidates]
    references = [r.posture for r in last.references]
    assert len(rows) == ctx.scene.posture.top_k and len(references) >= len(rows)
    before = camera_directions(ctx, ob, mapping)
    # the best row is the reconstruction itself
    assert bpy.ops.posture.choose_candidate(index=0) == {'FINISHED'}
    now = camera_directions(ctx, ob, mapping)
    assert max(degrees(before[s], now[s]) for s in before) < 0.5
    # another row: the pivotal posture, the most weight among the same references, the list kept
    assert bpy.ops.posture.choose_candidate(index=3) == {'FINISHED'}
    assert [(c.posture, c.score) for c in last.candidates] == rows
    assert last.candidate_index == 3 and last.pivotal == rows[3][0]
    assert sorted(r.posture for r in last.references) == sorted(references)
    want = pkg.core.reconstruct.reconstruct(figure_of(ctx, ob), library, candidate=rows[3][0],
                                            options=pa.reconstruction.OPTIONS)
    J = pkg.core.body.JOINT_INDEX
    got = camera_directions(ctx, ob, mapping)
    for name, p, c in pkg.core.body.SEGMENTS:
        v = want.joints3d[J[c]] - want.joints3d[J[p]]
        assert np.allclose(got[name], v / np.linalg.norm(v), atol=1e-4), name
    assert max(degrees(before[s], got[s]) for s in before) > 0.5
    # and back to the best row: the first pose again
    assert bpy.ops.posture.choose_candidate(index=0) == {'FINISHED'}
    now = camera_directions(ctx, ob, mapping)
    assert max(degrees(before[s], now[s]) for s in before) < 0.5 and last.candidate_index == 0
    with pytest.raises(RuntimeError, match="no candidate"):
        bpy.ops.posture.choose_candidate(index=99)


def test_depth_flip_changes_that_segment_and_what_the_limits_name(clean, tmp_path, library):
    ctx = clean
    pkg = h.load_package()
    pa = pkg.posture_addon
    ob = posed(ctx, tmp_path, library)
    mapping = pa.rigs.resolve_mapping(ob)
    last = ctx.scene.posture.result
    first = camera_directions(ctx, ob, mapping)
    signs = {d.name: d.sign for d in last.depth_signs}
    flipped = 0
    for seg in (s for s in pkg.core.body.SEGMENT_NAMES if signs[s]):
        solve, _ = pa.reconstruction.stored_solve(ctx, "test")
        named = pkg.core.reconstruct.resolve(figure_of(ctx, ob), library, solve, flip=seg,
                                             top_k=ctx.scene.posture.top_k, options=pa.reconstruction.OPTIONS).changed
        assert bpy.ops.posture.flip_depth(segment=seg) == {'FINISHED'}
        after = camera_directions(ctx, ob, mapping)
        new_signs = {d.name: d.sign for d in last.depth_signs}
        assert new_signs[seg] == -signs[seg] and {d.name: d.sign for d in last.forced} == {seg: -signs[seg]}
        b, a = first[seg], after[seg]
        assert np.allclose(a[:2], b[:2], atol=1e-5) and a[2] == pytest.approx(-b[2], abs=1e-5)
        for s in first:
            if s != seg and s not in named:
                assert degrees(first[s], after[s]) < 2.0, (seg, s)
                assert new_signs[s] == signs[s], (seg, s)
        # flipping back restores it
        assert bpy.ops.posture.flip_depth(segment=seg) == {'FINISHED'}
        back = camera_directions(ctx, ob, mapping)
        assert max(degrees(first[s], back[s]) for s in first) < 0.5, seg
        assert len(last.forced) == 0 and {d.name: d.sign for d in last.depth_signs} == signs
        flipped += 1
    assert flipped >= 5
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
