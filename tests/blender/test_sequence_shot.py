"""A shot: an image sequence as the reference, markers keyed per frame, a folder of figures, skipped
and hidden frames, Reconstruct Sequence into an Action, and its cancel."""

import os

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402
from test_e2e import bone_world_dir  # noqa: E402

K = 2


@pytest.fixture(scope="module")
def library(posture):
    return h.library_of(h.mannequin_postures(300, seed=1))


def sequence_pngs(folder, n, width=600, height=600):
    os.makedirs(folder, exist_ok=True)
    return [h.png(os.path.join(str(folder), f"ref_{i:04d}.png"), width, height) for i in range(1, n + 1)]


def shot_scene(ctx, tmp_path, library, indices=(3, 7, 11, 19, 23), frames=None, hidden=None, skip=()):
    pa = h.load_package().posture_addon
    pngs = sequence_pngs(tmp_path / "ref", 12)
    assert bpy.ops.posture.load_image(filepath=pngs[0], sequence=True) == {'FINISHED'}
    postures = [library.joints[i].astype(float) for i in indices]
    h.figure_folder(tmp_path / "figs", postures, K, frames=frames, hidden=hidden, skip=skip)
    assert bpy.ops.posture.import_figure_folder(directory=str(tmp_path / "figs")) == {'FINISHED'}
    pa.library.set_library(library, "test")
    return postures


def test_image_sequence_follows_the_scene_frame(clean, tmp_path):
    ctx = clean
    pngs = sequence_pngs(tmp_path / "ref", 7)
    assert bpy.ops.posture.load_image(filepath=pngs[0], sequence=True) == {'FINISHED'}
    s = ctx.scene.posture
    ob = s.image_object
    assert s.image.source == 'SEQUENCE' and s.reference_frames == 7
    assert (ob.image_user.frame_start, ob.image_user.frame_duration) == (s.reference_start, 7)
    assert ob.image_user.use_auto_refresh and ob.image_user.frame_offset == 0
    assert (ctx.scene.frame_start, ctx.scene.frame_end) == (1, 7)


def movie(folder, frames=6, width=64, height=48):
    """A small movie file rendered by Blender (Workbench, an empty scene) through its FFMPEG output."""
    scene = bpy.context.scene
    cam = bpy.data.objects.new("movie camera", bpy.data.cameras.new("movie camera"))
    scene.collection.objects.link(cam)
    scene.camera = cam
    r = scene.render
    r.engine = 'BLENDER_WORKBENCH'
    r.resolution_x, r.resolution_y, r.resolution_percentage = width, height, 100
    if hasattr(r.image_settings, "media_type"):      # Blender 5 names still and movie outputs apart
        r.image_settings.media_type = 'VIDEO'
    r.image_settings.file_format = 'FFMPEG'
    r.ffmpeg.format, r.ffmpeg.codec = 'AVI', 'MPEG4'
    scene.frame_start, scene.frame_end = 1, frames
    r.filepath = os.path.join(str(folder), "movie")
    bpy.ops.render.render(animation=True)
    return os.path.join(str(folder), next(n for n in os.listdir(str(folder)) if n.endswith(".avi")))


def test_movie_reference_follows_the_scene_frame(clean, tmp_path):
    pa = h.load_package().posture_addon
    path = movie(tmp_path)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    ctx = bpy.context
    s = ctx.scene.posture
    s.reference_start = 3
    assert bpy.ops.posture.load_image(filepath=path) == {'FINISHED'}
    ob = s.image_object
    assert s.image.source == 'MOVIE' and s.reference_frames == 6 and (s.image_width, s.image_height) == (64, 48)
    assert (ob.image_user.frame_start, ob.image_user.frame_duration) == (3, 6) and ob.image_user.use_auto_refresh
    assert (ctx.scene.frame_start, ctx.scene.frame_end) == (3, 8)
    clip = pa.tracking.reference_clip(ctx.scene)
    assert clip.frame_duration == 6 and clip.frame_start == 3 and s.clip == clip
    s.reference_start = 10           # the reference moves with its start
    assert ob.image_user.frame_start == 10 and clip.frame_start == 10


def test_folder_of_figures_keyed_per_frame_and_interpolated_between(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    # figure frames 0, 3, 6, 9, 10 -> scene frames 1, 4, 7, 10, 11 (reference_start 1)
    frames = [0, 3, 6, 9, 10]
    postures = shot_scene(ctx, tmp_path, library, frames=frames)
    scene = ctx.scene
    plane = pa.scene.image_plane(scene)
    keyed = [f + 1 for f in frames]
    assert pa.shot.keyed_frames(scene) == keyed
    for ob in pa.scene.marker_objects(scene).values():
        keys = h.key_frames(ob)
        assert keys[("location", 0)] == keyed and keys[("posture.hidden", 0)] == keyed
    got = pa.shot.markers_at(scene, keyed, plane)
    want = np.array([h.project(p, K) for p in postures])
    assert np.allclose(got, want, atol=1e-3)
    # between two keys every marker lies on the segment between its keyed positions
    between = pa.shot.markers_at(scene, [2, 3, 5, 6], plane)
    for f, (a, b, t) in enumerate([(0, 1, 1 / 3), (0, 1, 2 / 3), (1, 2, 1 / 3), (1, 2, 2 / 3)]):
        assert np.allclose(between[f], want[a] + t * (want[b] - want[a]), atol=1e-3)
        lo, hi = np.minimum(want[a], want[b]), np.maximum(want[a], want[b])
        assert np.all(between[f] >= lo - 1e-3) and np.all(between[f] <= hi + 1e-3)
    # the scene frame follows: the markers on frame 4 are the second figure's
    scene.frame_set(4)
    assert np.allclose(pa.scene.read_markers(scene, plane), want[1], atol=1e-3)


def test_sorted_order_without_frame_keys_and_hidden_per_frame(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    shot_scene(ctx, tmp_path, library, indices=(3, 7, 11), hidden={1: ("left_wrist",)})
    scene = ctx.scene
    assert pa.shot.keyed_frames(scene) == [1, 2, 3]
    got = pa.shot.markers_at(scene, [1, 2, 3], pa.scene.image_plane(scene))
    w = pa.shot.JOINTS.index("left_wrist")
    assert np.isnan(got[1, w]).all() and not np.isnan(got[[0, 2], w]).any()
    assert not np.isnan(np.delete(got, w, axis=1)).any()
    scene.frame_set(2)
    assert pa.scene.marker_objects(scene)["left_wrist"].posture.hidden
    scene.frame_set(3)
    assert not pa.scene.marker_objects(scene)["left_wrist"].posture.hidden


def test_key_markers_and_skip_frame(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    shot_scene(ctx, tmp_path, library, indices=(3, 7))
    scene = ctx.scene
    plane = pa.scene.image_plane(scene)
    scene.frame_set(6)
    markers = pa.scene.marker_objects(scene)
    before = pa.scene.read_markers(scene, plane)
    pa.scene.set_marker_pixels(markers["right_knee"], before[pa.shot.JOINTS.index("right_knee")] + (12.0, -5.0), plane)
    assert bpy.ops.posture.key_markers() == {'FINISHED'}
    assert pa.shot.keyed_frames(scene) == [1, 2, 6]
    assert np.allclose(pa.shot.markers_at(scene, [6], plane)[0, pa.shot.JOINTS.index("right_knee")],
                       before[pa.shot.JOINTS.index("right_knee")] + (12.0, -5.0), atol=1e-3)
    # on a shot's frame, Swap Left/Right keys what it swapped there
    keyed = pa.shot.markers_at(scene, [6], plane)[0]
    assert bpy.ops.posture.swap_left_right() == {'FINISHED'}
    scene.frame_set(5)
    scene.frame_set(6)
    assert np.allclose(pa.shot.markers_at(scene, [6], plane)[0], pa.scene.swapped(keyed), atol=1e-3)
    assert bpy.ops.posture.swap_left_right() == {'FINISHED'}
    assert bpy.ops.posture.skip_frame(frame=2) == {'FINISHED'}
    assert pa.shot.skipped(scene) == {2}
    figures = pa.shot.shot_figures(scene, pa.shot.shot_frames(scene), plane)
    assert [f.frame for f in figures] == [1, 2, 3, 4, 5, 6] and [f.skip for f in figures].count(True) == 1
    assert figures[1].skip
    assert bpy.ops.posture.skip_frame(frame=2, skip=False) == {'FINISHED'}
    assert pa.shot.skipped(scene) == set()


@pytest.mark.parametrize("bad", ["malformed", "duplicate", "size", "empty"])
def test_bad_folder_cancelled_with_the_scene_unchanged(clean, tmp_path, library, bad):
    ctx = clean
    shot_scene(ctx, tmp_path, library, indices=(3, 7))
    folder = tmp_path / "bad"
    paths = h.figure_folder(folder, [library.joints[i].astype(float) for i in (1, 2, 4)], K, frames=[0, 1, 2])
    if bad == "malformed":
        with open(paths[1], "w") as f:
            f.write("{not json")
    elif bad == "duplicate":
        h.figure_folder(folder, [library.joints[i].astype(float) for i in (1, 2, 4)], K, frames=[0, 1, 1])
    elif bad == "size":
        h.figure_json(paths[2], h.project(library.joints[4].astype(float), K), K, width=800, height=600)
    else:
        for p in paths:
            os.remove(p)
    before = h.scene_state(ctx)
    keys = {n: h.key_frames(ob) for n, ob in h.load_package().posture_addon.scene.marker_objects(ctx.scene).items()}
    with pytest.raises(RuntimeError) as err:
        bpy.ops.posture.import_figure_folder(directory=str(folder))
    message = str(err.value).strip().splitlines()
    assert len([m for m in message if m.strip()]) == 1
    named = {"malformed": "shot_001.json", "duplicate": "shot_002.json", "size": "shot_002.json", "empty": "bad"}[bad]
    assert named in message[0]
    assert h.scene_state(ctx) == before
    assert {n: h.key_frames(ob) for n, ob in
            h.load_package().posture_addon.scene.marker_objects(ctx.scene).items()} == keys


def _mapped_fcurve_frames(ob, mapping):
    keys = h.key_frames(ob)
    return {path: frames for path, frames in keys.items()
            if any(f'"{b}"' in path[0] for b in mapping.bones()) or not path[0].startswith("pose.")}


def test_reconstruct_sequence_keys_an_action(clean, tmp_path, library):
    ctx = clean
    pkg = h.load_package()
    pa = pkg.posture_addon
    shot_scene(ctx, tmp_path, library, indices=(3, 7, 11, 19, 23), frames=[0, 1, 2, 4, 5], skip=(3,))
    assert pa.shot.skipped(ctx.scene) == {5}
    # frame 2's pelvis hidden (until the next key, frame 3): markers core refuses
    plane = pa.scene.image_plane(ctx.scene)
    pa.shot.key_marker(pa.scene.marker_objects(ctx.scene)["pelvis"], [2], [[np.nan, np.nan]], plane)
    bpy.ops.posture.create_mannequin()
    ob = ctx.scene.posture.armature
    assert bpy.ops.posture.reconstruct_sequence() == {'FINISHED'}
    mapping = pa.rigs.resolve_mapping(ob)
    frames = _mapped_fcurve_frames(ob, mapping)
    channels = len(pa.keying.pose_channels(ob, mapping.bones())) + len(pa.keying.object_channels(ob))
    assert len(frames) == channels
    # frame 4 has markers interpolated between keys: posed and keyed; frames 2 and 5 are not
    assert all(f == [1, 3, 4, 6] for f in frames.values()), frames
    info = ctx.scene.posture.shot_info
    assert "frame 5: skipped" in info and "frame 2: the pelvis must be visible" in info, info
    # invoked (as the panel's button does) in background mode, it runs to the end as well
    assert bpy.ops.posture.reconstruct_sequence('INVOKE_DEFAULT') == {'FINISHED'}
    assert _mapped_fcurve_frames(ob, mapping) == frames


@pytest.mark.parametrize("feet", [False, True])
def test_per_frame_sequence_poses_each_frame_as_reconstruct_before_a_panning_camera(clean, tmp_path, library, feet):
    ctx = clean
    pkg = h.load_package()
    pa = pkg.posture_addon
    body = pkg.core.body
    shot_scene(ctx, tmp_path, library, indices=(3, 7, 11))
    scene = ctx.scene
    scene.posture.feet_on_floor = feet          # core's, for the whole shot
    # a panning camera: its markers (parented to it) pan with it, the rig must follow them
    cam = scene.posture.camera
    cam.keyframe_insert("location", frame=1)
    cam.location.x += 0.4
    cam.location.z -= 0.2
    cam.keyframe_insert("location", frame=3)
    bpy.ops.posture.create_mannequin()
    ob = scene.posture.armature
    assert bpy.ops.posture.reconstruct_sequence(per_frame=True) == {'FINISHED'}
    mapping = pa.rigs.resolve_mapping(ob)
    for frame in (1, 2, 3):
        scene.frame_set(frame)
        plane = pa.scene.image_plane(scene)
        fig = pa.scene.figure_from_scene(scene, None, plane)
        want = pkg.core.reconstruct.reconstruct(fig, library, top_k=scene.posture.top_k, feet_on_floor=feet,
                                                options=pa.reconstruction.OPTIONS)
        assert (want.floor is not None) == feet
        R = plane.rotation()
        for name, p, c in body.SEGMENTS:
            v = want.joints3d[body.JOINT_INDEX[c]] - want.joints3d[body.JOINT_INDEX[p]]
            got = bone_world_dir(ob, mapping.segments[name][0])
            assert np.allclose(got, R @ (v / np.linalg.norm(v)), atol=1e-3), (frame, name)
        # and the rig stands on that frame's markers (the camera pans ~50 px a frame; feet on the
        # floor move the legs off their markers a little)
        pixels = np.array([plane.world_to_pixels(q) for q in pa.pose.posed_joints(ob, mapping)])
        assert np.nanmean(np.hypot(*(pixels - fig.points).T)) < (15.0 if feet else 5.0)


def test_cancel_leaves_the_armature_and_its_action_unchanged(clean, tmp_path, library):
    ctx = clean
    pa = h.load_package().posture_addon
    shot_scene(ctx, tmp_path, library, indices=(3, 7, 11, 19))
    bpy.ops.posture.create_mannequin()
    ob = ctx.scene.posture.armature
    ctx.scene.frame_set(1)
    assert bpy.ops.posture.reconstruct() == {'FINISHED'}
    assert bpy.ops.posture.insert_keyframe(frame=1) == {'FINISHED'}
    before, keys = h.scene_state(ctx), h.action_state(ob)
    plan = pa.shot_reconstruction.gather(ctx)
    run = pa.shot_reconstruction.ShotSolve(ctx, plan)
    assert not run.step(seconds=0.0)          # one step: the shot is not solved yet
    assert run.done < run.total                # (total counts core's solving steps, not frames)
    run.cancel()
    assert h.scene_state(ctx) == before and h.action_state(ob) == keys
    # the same shot to the end keys into that Action, keeping its frame-1 key replaced, not doubled
    plan = pa.shot_reconstruction.gather(ctx)
    pa.shot_reconstruction.write(ctx, plan, pa.shot_reconstruction.ShotSolve(ctx, plan).run())
    assert h.action_state(ob)["action"] == keys["action"]
    assert all(f == [1, 2, 3, 4] for f in _mapped_fcurve_frames(ob, pa.rigs.resolve_mapping(ob)).values())


def test_reconstruct_sequence_bad_input(clean, tmp_path, library):
    ctx = clean
    pngs = sequence_pngs(tmp_path / "ref", 3)
    assert bpy.ops.posture.load_image(filepath=pngs[0], sequence=True) == {'FINISHED'}
    h.figure_json(str(tmp_path / "one.json"), h.project(library.joints[3].astype(float), K), K)
    assert bpy.ops.posture.import_figure(filepath=str(tmp_path / "one.json")) == {'FINISHED'}
    bpy.ops.posture.create_mannequin()
    before = h.scene_state(ctx)
    with pytest.raises(RuntimeError, match="no marker is keyed"):
        bpy.ops.posture.reconstruct_sequence()
    assert h.scene_state(ctx) == before
    assert bpy.ops.posture.key_markers(frame=2) == {'FINISHED'}
    before = h.scene_state(ctx)
    with pytest.raises(RuntimeError, match="no marker is keyed within frames 5 to 9"):
        bpy.ops.posture.reconstruct_sequence(frame_start=5, frame_end=9)
    assert h.scene_state(ctx) == before
