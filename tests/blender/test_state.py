"""The last reconstruction lives on the scene: nothing of it crosses to a new file or an opened one."""

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_e2e import setup_scene  # noqa: E402


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(300, seed=1))


def reconstructed(ctx, tmp_path, library, index):
    setup_scene(ctx, tmp_path, library, index=index, k=2)
    assert bpy.ops.posture.create_mannequin() == {'FINISHED'}
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    return ctx.scene.posture.armature


def markers_only(ctx, tmp_path, library, index):
    """Another photo's markers and a mannequin, not reconstructed."""
    setup_scene(ctx, tmp_path, library, index=index, k=3)
    assert bpy.ops.posture.create_mannequin() == {'FINISHED'}
    ob = ctx.scene.posture.armature
    return ob, {pb.name: tuple(pb.rotation_quaternion) for pb in ob.pose.bones}


def refuses_to_re_solve(ctx, ob, rest):
    for call in (lambda: bpy.ops.posture.flip_depth(segment="left_lower_arm"),
                 lambda: bpy.ops.posture.choose_candidate(index=0)):
        with pytest.raises(RuntimeError, match="reconstruct first"):
            call()
    assert {pb.name: tuple(pb.rotation_quaternion) for pb in ob.pose.bones} == rest   # not posed


def test_a_new_file_does_not_flip_the_old_posture(clean, tmp_path, library):
    ctx = clean
    reconstructed(ctx, tmp_path, library, index=7)
    assert ctx.scene.posture.result.root_direction == 2
    bpy.ops.wm.read_homefile(use_empty=True, load_ui=False)
    assert ctx.scene.posture.result.root_direction == 0 and not len(ctx.scene.posture.result.candidates)
    ob, rest = markers_only(ctx, tmp_path, library, index=40)
    refuses_to_re_solve(ctx, ob, rest)


@pytest.mark.parametrize("load_ui", [False, True])
def test_an_opened_file_has_its_own_state(clean, tmp_path, library, load_ui):
    ctx = clean
    ob, rest = markers_only(ctx, tmp_path, library, index=40)
    fresh = str(tmp_path / "fresh.blend")
    bpy.ops.wm.save_as_mainfile(filepath=fresh)
    # another file, reconstructed and saved: its state goes with it
    bpy.ops.wm.read_factory_settings(use_empty=True)
    ob = reconstructed(ctx, tmp_path, library, index=7)
    signs = {d.name: d.sign for d in ctx.scene.posture.result.depth_signs}
    done = str(tmp_path / "done.blend")
    bpy.ops.wm.save_as_mainfile(filepath=done)
    assert bpy.context.window_manager.posture.library_count == len(library)
    # the never-reconstructed file, opened after it: nothing to flip, no library shown
    bpy.ops.wm.open_mainfile(filepath=fresh, load_ui=load_ui)
    assert bpy.context.window_manager.posture.library_count == -1
    ob = bpy.context.scene.posture.armature
    refuses_to_re_solve(bpy.context, ob, rest)
    # the reconstructed file, opened again: its own posture flips
    bpy.ops.wm.open_mainfile(filepath=done, load_ui=load_ui)
    ctx = bpy.context
    last = ctx.scene.posture.result
    assert last.armature is not None and last.armature.name == ctx.scene.posture.armature.name
    seg = next(s for s in ("left_lower_arm", "right_lower_arm", "left_lower_leg", "right_lower_leg") if signs[s])
    assert bpy.ops.posture.flip_depth(segment=seg) == {'FINISHED'}
    assert {d.name: d.sign for d in last.depth_signs}[seg] == -signs[seg]


def test_a_deleted_armature_is_not_re_solved(clean, tmp_path, library):
    ctx = clean
    ob = reconstructed(ctx, tmp_path, library, index=7)
    bpy.data.objects.remove(ob)
    with pytest.raises(RuntimeError, match="reconstruct first"):
        bpy.ops.posture.flip_depth(segment="left_lower_arm")


def test_the_panel_and_the_operators_pick_the_same_armature(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    a = reconstructed(ctx, tmp_path, library, index=7)
    assert bpy.ops.posture.create_mannequin() == {'FINISHED'}
    b = ctx.scene.posture.armature
    for chosen in (a, b):
        ctx.scene.posture.armature = chosen
        assert pa.reconstruction.find_armature(ctx) == chosen == pa.reconstruction.target_armature(ctx)
    ctx.scene.posture.armature = None
    with ctx.temp_override(active_object=None):
        assert pa.reconstruction.find_armature(ctx) is None
        with pytest.raises(pa.reconstruction.BadInput, match="several armatures"):
            pa.reconstruction.target_armature(ctx)
    # a flip poses the armature the reconstruction posed, whichever is chosen now
    ctx.scene.posture.armature = b
    before = np.array([tuple(pb.rotation_quaternion) for pb in b.pose.bones])
    assert bpy.ops.posture.flip_depth(segment="torso") == {'FINISHED'}
    assert np.array_equal(before, [tuple(pb.rotation_quaternion) for pb in b.pose.bones])
