"""Track Markers: Blender's tracker carries the markers through an image sequence drawn in the test
(moving dots), headless; a marker that drifts is re-anchored on its frame and tracked again."""

import os

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402

W, H, N = 480, 360, 12
JUMP = 6            # the frame (of the sequence, from 0) on which the last dot jumps out of the tracker's reach
JUMP_PX = 80.0


def dots(t):
    """(14, 2) pixels of the dots on sequence frame t: a grid, each dot drifting at its own speed,
    the last one jumping JUMP_PX down at frame JUMP."""
    rng = np.random.default_rng(0)
    start = np.array([(60.0 + 70 * (i % 5), 50.0 + 70 * (i // 5)) for i in range(14)])
    p = start + rng.uniform(-2.0, 2.0, size=(14, 2)) * t
    if t >= JUMP:
        p[13, 1] += JUMP_PX
    return p


def dot_sequence(folder):
    """N PNG frames of soft dots on grey, written with bpy's image API (bottom row first)."""
    os.makedirs(folder, exist_ok=True)
    yy, xx = np.mgrid[0:H, 0:W]
    paths = []
    for t in range(N):
        grey = np.full((H, W), 0.3, np.float32)
        for u, v in dots(t):
            grey += 0.7 * np.exp(-((xx - u) ** 2 + (yy - v) ** 2) / (2 * 5.0 ** 2)).astype(np.float32)
        rgba = np.ones((H, W, 4), np.float32)
        rgba[..., :3] = grey[::-1, :, None]
        img = bpy.data.images.new(f"dots{t}", W, H)
        img.pixels.foreach_set(rgba.ravel())
        paths.append(os.path.join(str(folder), f"dots_{t + 1:04d}.png"))
        img.filepath_raw = paths[-1]
        img.file_format = 'PNG'
        img.save()
        bpy.data.images.remove(img)
    return paths


@pytest.fixture(scope="module")
def sequence(posture, tmp_path_factory):
    return dot_sequence(tmp_path_factory.mktemp("dots"))


def truth(scene, frames):
    start = scene.posture.reference_start
    return np.array([dots(f - start) for f in frames])


@pytest.mark.parametrize("reference_start", [1, 5])
def test_tracker_follows_the_dots_and_a_marker_is_re_anchored(clean, tmp_path, sequence, reference_start):
    ctx = clean
    pa = h.load_package().posture_addon
    scene = ctx.scene
    scene.posture.reference_start = reference_start
    assert bpy.ops.posture.load_image(filepath=sequence[0], sequence=True) == {'FINISHED'}
    first, last = reference_start, reference_start + N - 1
    assert (scene.frame_start, scene.frame_end) == (first, last)
    h.figure_json(str(tmp_path / "dots.json"), dots(0), 1, width=W, height=H)
    assert bpy.ops.posture.import_figure(filepath=str(tmp_path / "dots.json")) == {'FINISHED'}
    scene.frame_set(first)
    area_types = [a.type for a in bpy.context.window_manager.windows[0].screen.areas]

    assert bpy.ops.posture.track_markers() == {'FINISHED'}
    assert scene.frame_current == first and scene.frame_end == last
    assert [a.type for a in bpy.context.window_manager.windows[0].screen.areas] == area_types
    plane = pa.scene.image_plane(scene)
    frames = list(range(first, last + 1))
    assert pa.shot.keyed_frames(scene) == frames
    got, want = pa.shot.markers_at(scene, frames, plane), truth(scene, frames)
    error = np.hypot(*(got - want).transpose(2, 0, 1))        # (frames, joints) px, NaN = hidden
    assert np.all(error[:, :13] < 1.0), np.nanmax(error[:, :13])
    assert np.all(error[:JUMP, 13] < 1.0)
    # past the jump the last dot is out of the tracker's reach: lost (hidden) or left behind
    assert np.all(np.isnan(error[JUMP:, 13]) | (error[JUMP:, 13] > 20.0))

    # re-anchor: on the jump's frame move the marker onto its dot, track it alone from there
    others = {j: h.key_frames(ob) for j, ob in pa.scene.marker_objects(scene).items() if j != pa.shot.JOINTS[13]}
    other_points = got[:, :13].copy()
    scene.frame_set(first + JUMP)
    marker = pa.scene.marker_objects(scene)[pa.shot.JOINTS[13]]
    marker.posture.hidden = False
    pa.scene.set_marker_pixels(marker, dots(JUMP)[13], plane)
    for ob in scene.objects:
        ob.select_set(ob == marker)
    assert bpy.ops.posture.track_markers(selected_only=True) == {'FINISHED'}
    got = pa.shot.markers_at(scene, frames, plane)
    error = np.hypot(*(got - want).transpose(2, 0, 1))
    assert np.all(error[:, 13] < 1.0), error[:, 13]
    assert {j: h.key_frames(ob) for j, ob in pa.scene.marker_objects(scene).items() if j in others} == others
    assert np.allclose(got[:, :13], other_points)


def test_tracking_a_still_is_refused(clean, tmp_path):
    ctx = clean
    h.png(str(tmp_path / "still.png"), W, H)
    assert bpy.ops.posture.load_image(filepath=str(tmp_path / "still.png")) == {'FINISHED'}
    h.figure_json(str(tmp_path / "dots.json"), dots(0), 1, width=W, height=H)
    assert bpy.ops.posture.import_figure(filepath=str(tmp_path / "dots.json")) == {'FINISHED'}
    before = h.scene_state(ctx)
    with pytest.raises(RuntimeError, match="not a sequence or a movie"):
        bpy.ops.posture.track_markers()
    assert h.scene_state(ctx) == before
