"""A rig whose proportions are not the person's (issue 9): it takes the directions, its placement is
fitted to the markers, and its own lengths reach core only where it is marked as the person."""

import json

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_e2e import setup_scene  # noqa: E402
from test_steps import camera_directions, degrees  # noqa: E402

# the mannequin's bone of each segment
SEGMENT_BONES = {"torso": "Torso"}
for _side, _s in (("left", "L"), ("right", "R")):
    for _part, _bone in (("upper_arm", "UpperArm"), ("lower_arm", "LowerArm"),
                         ("upper_leg", "UpperLeg"), ("lower_leg", "LowerLeg")):
        SEGMENT_BONES[f"{_side}_{_part}"] = f"{_bone}.{_s}"


def scaled_mannequin(context, name, factors):
    """The mannequin with each segment's bone `factors[segment]` times as long (1 where not named);
    a bone starting at its parent's tail moves with that tail, any other with its parent's head."""
    rest = h.load_package().posture_addon.rigs.mannequin_bones()
    scale = {SEGMENT_BONES[s]: f for s, f in factors.items()}
    new = {}
    for bone, (head, tail, parent, conn, r) in rest.items():       # parents first
        head, tail = np.array(head, dtype=float), np.array(tail, dtype=float)
        if parent is None:
            shift = np.zeros(3)
        elif np.allclose(head, rest[parent][1]):
            shift = new[parent][1] - np.array(rest[parent][1])
        else:
            shift = new[parent][0] - np.array(rest[parent][0])
        h0 = head + shift
        new[bone] = (h0, h0 + scale.get(bone, 1.0) * (tail - head))
    bones = {b: (tuple(new[b][0]), tuple(new[b][1]), rest[b][2]) for b in rest}
    ob = h.make_armature(context, name, bones)
    context.scene.posture.armature = ob
    return ob


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(300, seed=1))


DOUBLE_LEGS = {f"{s}_{p}_leg": 2.0 for s in ("left", "right") for p in ("upper", "lower")}


def _reconstruct(ctx, ob):
    ctx.scene.posture.armature = ob
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    pa = h.load_package().posture_addon
    return camera_directions(ctx, ob, pa.rigs.resolve_mapping(ob))


def test_long_legged_rig_gets_the_mannequins_directions_and_reports_its_distances(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    setup_scene(ctx, tmp_path, library, index=7, k=2)
    bpy.ops.posture.create_mannequin()
    mannequin = ctx.scene.posture.armature
    want = _reconstruct(ctx, mannequin)
    last = ctx.scene.posture.result
    fitted = last.residual_mean_px
    long_legs = scaled_mannequin(ctx, "Long Legs", DOUBLE_LEGS)
    lengths = pa.rigs.rest_segment_lengths(long_legs, pa.rigs.resolve_mapping(long_legs))
    assert lengths["left_lower_leg"] == pytest.approx(2 * pa.rigs.rest_segment_lengths(
        mannequin, pa.rigs.resolve_mapping(mannequin))["left_lower_leg"])
    got = _reconstruct(ctx, long_legs)
    worst = max(degrees(want[s], got[s]) for s in want)
    assert worst < 0.5, {s: round(degrees(want[s], got[s]), 3) for s in want}
    # each visible joint's distance from its marker, the mean and the worst named
    px = {r.name: r.px for r in last.residuals}
    assert len(px) == 14 and all(np.isfinite(v) and v >= 0 for v in px.values())
    assert last.residual_mean_px == pytest.approx(np.mean(list(px.values())))
    assert last.residual_worst_px == pytest.approx(max(px.values())) == px[last.residual_worst_joint]
    # the legs cannot all lie on their markers: the fit spreads the misfit, the mannequin fits closely
    assert last.residual_mean_px > fitted and fitted < 2.0
    plane = pa.scene.image_plane(ctx.scene)
    joints = pa.pose.posed_joints(long_legs, pa.rigs.resolve_mapping(long_legs))
    markers = pa.scene.read_markers(ctx.scene)
    err = np.linalg.norm(np.array([plane.world_to_pixels(p) for p in joints]) - markers, axis=1)
    assert np.allclose(err, [px[n] for n in h.core().body.JOINTS], atol=1e-6)


def test_rig_is_the_person_gives_core_its_lengths(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    setup_scene(ctx, tmp_path, library, index=7, k=2)
    ob = scaled_mannequin(ctx, "Long Legs", DOUBLE_LEGS)
    mapping = pa.rigs.resolve_mapping(ob)
    assert not pa.reconstruction.gather(ctx, ob).figure.segment_lengths
    ob.posture.rig_is_person = True
    lengths = pa.reconstruction.gather(ctx, ob).figure.segment_lengths
    assert lengths == pytest.approx(pa.rigs.rest_segment_lengths(ob, mapping))
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    assert all(np.isfinite(r.px) for r in ctx.scene.posture.result.residuals)


def test_export_figure_writes_lengths_only_for_the_person(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    setup_scene(ctx, tmp_path, library, index=7, k=2)
    bpy.ops.posture.create_mannequin()
    ob = ctx.scene.posture.armature
    path = tmp_path / "out.json"
    assert bpy.ops.posture.export_figure(filepath=str(path)) == {'FINISHED'}
    assert "segment_lengths" not in json.loads(path.read_text())
    ob.posture.rig_is_person = True
    assert bpy.ops.posture.export_figure(filepath=str(path)) == {'FINISHED'}
    written = json.loads(path.read_text())["segment_lengths"]
    assert written == pytest.approx(pa.rigs.rest_segment_lengths(ob, pa.rigs.resolve_mapping(ob)))


def test_flips_and_candidates_resolve_the_persons_figure_and_restore(clean, tmp_path, library):
    ctx = clean
    pkg = h.load_package()
    pa = pkg.posture_addon
    setup_scene(ctx, tmp_path, library, index=7, k=2)
    ob = scaled_mannequin(ctx, "Long Legs", {"left_upper_leg": 2.0, "right_lower_leg": 2.0})
    first = _reconstruct(ctx, ob)
    mapping = pa.rigs.resolve_mapping(ob)
    last = ctx.scene.posture.result
    seg = next(d.name for d in last.depth_signs if d.sign)
    solve, _ = pa.reconstruction.stored_solve(ctx, "test")
    person = pa.scene.figure_from_scene(ctx.scene)                  # no segment_lengths
    want = pkg.core.reconstruct.resolve(person, library, solve, flip=seg, top_k=ctx.scene.posture.top_k,
                                        options=pa.reconstruction.OPTIONS)
    ob.posture.rig_is_person = True           # after Reconstruct: its solve keeps the figure it had
    assert bpy.ops.posture.flip_depth(segment=seg) == {'FINISHED'}
    got = camera_directions(ctx, ob, mapping)
    J = pkg.core.body.JOINT_INDEX
    for name, p, c in pkg.core.body.SEGMENTS:
        v = want.joints3d[J[c]] - want.joints3d[J[p]]
        assert degrees(got[name], v / np.linalg.norm(v)) < 0.5, name
    assert bpy.ops.posture.flip_depth(segment=seg) == {'FINISHED'}
    assert bpy.ops.posture.choose_candidate(index=2) == {'FINISHED'}
    assert bpy.ops.posture.choose_candidate(index=0) == {'FINISHED'}
    back = camera_directions(ctx, ob, mapping)
    # core restores exactly; Blender's float32 bones leave dot products within about 1e-7 of 1,
    # which arccos reads as up to about 0.03 degrees
    assert max(degrees(first[s], back[s]) for s in first) < 0.1
    assert all(np.isfinite(r.px) for r in last.residuals)
