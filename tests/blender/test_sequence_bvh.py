"""Export BVH: the keyed shot through Blender's own exporter, read back by Blender's importer with
the same pose on every frame (both Blender versions)."""

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_sequence_shot import shot_scene  # noqa: E402


def bvh_joints(ob):
    """What a BVH holds of a posed armature, in its own space: every bone's head (a joint) and the
    tail of every bone without children (an end site)."""
    return {**{b.name: np.array(b.head) for b in ob.pose.bones},
            **{b.name + "/end": np.array(b.tail) for b in ob.pose.bones if not b.children}}


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(300, seed=1))


def test_export_bvh_round_trips(clean, tmp_path, library):
    ctx = clean
    scene = ctx.scene
    shot_scene(ctx, tmp_path, library, indices=(3, 7, 11, 19), frames=[0, 1, 3, 4])
    bpy.ops.posture.create_mannequin()
    ob = scene.posture.armature
    assert bpy.ops.posture.reconstruct_sequence() == {'FINISHED'}
    path = str(tmp_path / "shot.bvh")
    frame = scene.frame_current
    assert bpy.ops.posture.export_bvh(filepath=path) == {'FINISHED'}
    assert scene.frame_current == frame
    frames = list(range(1, 6))
    want = []
    for f in frames:
        scene.frame_set(f)
        want.append(bvh_joints(ob))
    # the exporter writes the armature's own axes: imported without an axis change
    assert bpy.ops.import_anim.bvh(filepath=path, axis_forward='Y', axis_up='Z', frame_start=1,
                                   update_scene_fps=False, update_scene_duration=False) == {'FINISHED'}
    back = bpy.context.object
    assert back is not ob and back.type == 'ARMATURE'
    for f, joints in zip(frames, want):
        scene.frame_set(f)
        got = bvh_joints(back)
        assert got.keys() == joints.keys()
        for name in joints:
            assert np.allclose(got[name], joints[name], atol=1e-4), (f, name, got[name], joints[name])
    # between the frames the pose changes: the file holds the motion, not one pose
    assert max(np.abs(want[0][n] - want[-1][n]).max() for n in want[0]) > 0.05


def test_export_bvh_without_keys_is_refused(clean, tmp_path):
    bpy.ops.posture.create_mannequin()
    with pytest.raises(RuntimeError, match="has no keys"):
        bpy.ops.posture.export_bvh(filepath=str(tmp_path / "none.bvh"))
    assert not (tmp_path / "none.bvh").exists()
