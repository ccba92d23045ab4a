"""End to end without a mouse: image, figure JSON, library, reconstruct onto the mannequin."""

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(300, seed=1))


def setup_scene(ctx, tmp_path, library, index=7, k=2, hidden=()):
    pkg = h.load_package()
    h.png(str(tmp_path / "ref.png"))
    assert bpy.ops.posture.load_image(filepath=str(tmp_path / "ref.png")) == {'FINISHED'}
    points = h.project(library.joints[index].astype(float), k)
    h.figure_json(str(tmp_path / "fig.json"), points, k, hidden=hidden)
    assert bpy.ops.posture.import_figure(filepath=str(tmp_path / "fig.json")) == {'FINISHED'}
    pkg.posture_addon.library.set_library(library, "test")
    return points


def expected_result(ctx, ob, library):
    pkg = h.load_package()
    pa = pkg.posture_addon
    mapping = pa.rigs.resolve_mapping(ob)
    fig = pa.scene.figure_from_scene(ctx.scene, pa.reconstruction.person_lengths(ob, mapping))
    return pkg.core.reconstruct.reconstruct(fig, library, top_k=ctx.scene.posture.top_k,
                                            options=pkg.posture_addon.reconstruction.OPTIONS), mapping


def bone_world_dir(ob, bone):
    pb = ob.pose.bones[bone]
    m = ob.matrix_world.to_3x3().normalized()
    d = np.array(m @ (pb.tail - pb.head))
    return d / np.linalg.norm(d)


def chain_world_dir(ob, chain):
    m = ob.matrix_world
    d = np.array(m @ ob.pose.bones[chain[-1]].tail) - np.array(m @ ob.pose.bones[chain[0]].head)
    return d / np.linalg.norm(d)


def check_directions(ctx, ob, library, tol=1e-4):
    pkg = h.load_package()
    body = pkg.core.body
    result, mapping = expected_result(ctx, ob, library)
    plane = pkg.posture_addon.scene.image_plane(ctx.scene)
    R = plane.rotation()
    for name, p, c in body.SEGMENTS:
        v = result.joints3d[body.JOINT_INDEX[c]] - result.joints3d[body.JOINT_INDEX[p]]
        want = R @ (v / np.linalg.norm(v))
        chain = mapping.segments[name]
        got = bone_world_dir(ob, chain[0]) if len(chain) == 1 else chain_world_dir(ob, chain)
        assert np.allclose(got, want, atol=tol), (name, got, want)
    return result, mapping


def test_mannequin_end_to_end(clean, tmp_path, library):
    ctx = clean
    pkg = h.load_package()
    pa = pkg.posture_addon
    points = setup_scene(ctx, tmp_path, library)
    assert bpy.ops.posture.create_mannequin() == {'FINISHED'}
    ob = ctx.scene.posture.armature
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    assert ctx.window_manager.posture.library_count == len(library)
    assert len(ctx.scene.posture.result.candidates) > 0
    result, mapping = check_directions(ctx, ob, library)
    # through the orthographic reference camera, the joints land on the markers
    plane = pa.scene.image_plane(ctx.scene)
    joints = pa.pose.posed_joints(ob, mapping)
    px = np.array([plane.world_to_pixels(p) for p in joints])
    markers = pa.scene.read_markers(ctx.scene)
    assert np.allclose(markers, points, atol=1e-3)
    err = np.linalg.norm(px - markers, axis=1)
    assert err.max() < 2.0, dict(zip(pkg.core.body.JOINTS, err.round(2)))


def test_torso_chain_even_share(clean, tmp_path, library):
    ctx = clean
    setup_scene(ctx, tmp_path, library)
    bpy.ops.posture.create_mannequin()
    ob = ctx.scene.posture.armature
    ob.posture.torso_share = 'EVEN'
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    check_directions(ctx, ob, library)
