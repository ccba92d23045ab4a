"""Export BVH: the keyed shot through Blender's own exporter with the rig's placement in the scene,
read back by Blender's importer with the same world joints on every frame (both Blender versions),
and the scene as it was."""

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_rigify import generate_rig, rigify  # noqa: E402,F401 (rigify: Rigify enabled for a test)
from test_sequence_shot import shot_scene  # noqa: E402

# The file holds 6 decimals (5e-7 m a position, 5e-7 degree an angle: 1e-8 m at 1 m), summed along a
# chain from the root (a dozen joints to a Rigify fingertip), and Blender's float32 pose (~1e-7 relative
# at a few metres): well under 1e-5 m (measured: below 2e-6 m here), so 1e-4 m is a bound with room,
# and thousands of times finer than the travel checked.
TOL = 1e-4


def world_joints(ob):
    """What a BVH holds of a posed armature, in the world: every bone's head (a joint) and the tail of
    every bone without children (an end site)."""
    m = ob.matrix_world
    return {**{b.name: np.array(m @ b.head) for b in ob.pose.bones},
            **{b.name + "/end": np.array(m @ b.tail) for b in ob.pose.bones if not b.children}}


def state(ctx, ob):
    """The scene, the armature's Action, the selection and the frame, to compare before and after."""
    return {**h.scene_state(ctx), "armatures": sorted(a.name for a in bpy.data.armatures),
            "action": h.action_state(ob), "frame": ctx.scene.frame_current,
            "selected": sorted(o.name for o in ctx.view_layer.objects if o.select_get()),
            "active": ctx.view_layer.objects.active.name}


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(300, seed=1))


def travelling_shot(ctx, tmp_path, library):
    """A shot of five frames whose camera travels and turns: the rig, placed before it on every frame,
    travels and turns with it."""
    shot_scene(ctx, tmp_path, library, indices=(3, 7, 11, 19), frames=[0, 1, 3, 4])
    cam = ctx.scene.posture.camera
    for prop in ("location", "rotation_euler"):
        cam.keyframe_insert(prop, frame=1)
    cam.location.x += 0.8
    cam.location.y += 0.5
    cam.rotation_euler.z += 0.5
    for prop in ("location", "rotation_euler"):
        cam.keyframe_insert(prop, frame=5)
    bpy.ops.posture.create_mannequin()
    ob = ctx.scene.posture.armature
    assert bpy.ops.posture.reconstruct_sequence() == {'FINISHED'}
    return ob


def mean_scale(ob):
    return float(np.mean(ob.matrix_world.to_scale()))


@pytest.mark.parametrize("constant_scale", [False, True])
def test_export_bvh_carries_the_placement(clean, tmp_path, library, constant_scale):
    ctx = clean
    scene = ctx.scene
    ob = travelling_shot(ctx, tmp_path, library)
    if constant_scale:            # the artist holds the rig at one size: then every joint is exact
        for fc in h.load_package().posture_addon.keying.fcurves_of(ob):
            if fc.data_path == "scale":
                for k in fc.keyframe_points:
                    k.co[1] = k.handle_left[1] = k.handle_right[1] = 0.75
                fc.update()
    scene.frame_set(3)
    before = state(ctx, ob)
    path = str(tmp_path / "shot.bvh")
    assert bpy.ops.posture.export_bvh(filepath=path) == {'FINISHED'}
    assert state(ctx, ob) == before           # the temporary copy and its Action are gone
    frames = list(range(1, 6))                # the keyed range
    want, scales, turns = [], [], []
    for f in frames:
        scene.frame_set(f)
        want.append(world_joints(ob))
        scales.append(mean_scale(ob))
        turns.append(ob.matrix_world.to_quaternion())
    # the rig travels and turns over the shot, and its size changes unless held
    assert np.linalg.norm(want[-1]["Torso"] - want[0]["Torso"]) > 0.5
    assert np.degrees(turns[0].rotation_difference(turns[-1]).angle) > 20
    assert (np.ptp(scales) < 1e-6) == constant_scale
    # the file is in Blender's axes: imported without an axis change
    assert bpy.ops.import_anim.bvh(filepath=path, axis_forward='Y', axis_up='Z', frame_start=1,
                                   update_scene_fps=False, update_scene_duration=False) == {'FINISHED'}
    back = bpy.context.object
    assert back is not ob and back.type == 'ARMATURE'
    # one scale for the skeleton, the mean; the root where it is in the world, each joint's offset
    # from it as the scene's times the mean over that frame's scale (1 where the scale is held)
    skeleton = float(np.mean(scales))
    for f, joints, s in zip(frames, want, scales):
        scene.frame_set(f)
        got = world_joints(back)
        assert got.keys() == joints.keys()
        assert np.allclose(got["Torso"], joints["Torso"], atol=TOL), (f, got["Torso"], joints["Torso"])
        for name in joints:
            offset = (joints[name] - joints["Torso"]) * skeleton / s
            assert np.allclose(got[name] - got["Torso"], offset, atol=TOL), (f, name)
            if constant_scale:
                assert np.allclose(got[name], joints[name], atol=TOL), (f, name, got[name], joints[name])
    # between the frames the pose changes: the file holds the motion, not one pose
    assert max(np.abs((want[0][n] - want[0]["Torso"]) - (want[-1][n] - want[-1]["Torso"])).max()
               for n in want[0]) > 0.05


@pytest.mark.usefixtures("rigify")
def test_export_bvh_of_a_rigify_rig_carries_its_placement(clean, tmp_path):
    """A generated Rigify rig: ten bones without a parent, constraints, IK, bones that do not inherit
    their parent's scale; its object travels and turns at a scale of 1.3."""
    ctx = clean
    scene = ctx.scene
    _, rig = generate_rig(ctx)
    scene.posture.armature = rig
    arm = rig.pose.bones["upper_arm_fk.L"]
    for f in (1, 2, 3):
        rig.location, rig.rotation_euler, rig.scale = (f, 0.5 * f, 0.0), (0.0, 0.0, 0.4 * f), (1.3,) * 3
        arm.rotation_quaternion = (np.cos(f / 3), np.sin(f / 3), 0.0, 0.0)
        for prop in ("location", "rotation_euler", "scale"):
            rig.keyframe_insert(prop, frame=f)
        arm.keyframe_insert("rotation_quaternion", frame=f)
    scene.frame_set(2)
    before = state(ctx, rig)
    path = str(tmp_path / "rigify.bvh")
    assert bpy.ops.posture.export_bvh(filepath=path) == {'FINISHED'}
    assert state(ctx, rig) == before
    want, stretched = [], set()
    for f in (1, 2, 3):
        scene.frame_set(f)
        want.append(world_joints(rig))
        # a BVH's bones keep their length: a bone a constraint stretches (Rigify's pole lines) ends elsewhere
        stretched |= {pb.name + "/end" for pb in rig.pose.bones if abs(pb.length - pb.bone.length) > 1e-6}
    assert bpy.ops.import_anim.bvh(filepath=path, axis_forward='Y', axis_up='Z', frame_start=1,
                                   update_scene_fps=False, update_scene_duration=False) == {'FINISHED'}
    assert len(stretched) < 0.05 * len(want[0])     # all but a few ends are checked
    back = bpy.context.object
    for f, joints in zip((1, 2, 3), want):
        scene.frame_set(f)
        got = world_joints(back)
        got.pop("__0")                 # the exporter's common root of the bones without a parent
        assert got.keys() == joints.keys()
        for name in joints.keys() - stretched:
            assert np.allclose(got[name], joints[name], atol=TOL), (f, name, got[name], joints[name])


def test_export_bvh_refuses_a_mirrored_rig(clean, tmp_path):
    ctx = clean
    bpy.ops.posture.create_mannequin()
    ob = ctx.scene.posture.armature
    ob.scale.x = -ob.scale.x
    ob.keyframe_insert("scale", frame=1)
    ctx.scene.frame_set(1)
    before = state(ctx, ob)
    with pytest.raises(RuntimeError, match="mirrored"):
        bpy.ops.posture.export_bvh(filepath=str(tmp_path / "mirrored.bvh"))
    assert state(ctx, ob) == before
    assert not (tmp_path / "mirrored.bvh").exists()


def test_export_bvh_without_keys_is_refused(clean, tmp_path):
    bpy.ops.posture.create_mannequin()
    with pytest.raises(RuntimeError, match="has no keys"):
        bpy.ops.posture.export_bvh(filepath=str(tmp_path / "none.bvh"))
    assert not (tmp_path / "none.bvh").exists()
