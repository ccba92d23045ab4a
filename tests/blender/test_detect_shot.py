"""Detect Markers on a shot (posture_addon/detection.py, operators/detect.py): every frame of a movie or image
sequence detected and keyed, null joints hidden on their frames, the confidence per frame; cancel
leaves the scene as it was; the person box reaches the detector, in process and through the
Detector Python; a folder `core detect` writes from a movie imports as keyed markers. A stubbed
landmark model (detect_stub.py) drives it all; the real detector runs where it is installed and
../shared has photos (not under Blender 4.5's venv, which has no detector)."""

import importlib.util
import json
import os
import shutil
import stat
import sys

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import detect_stub as ds  # noqa: E402
import posture_bhelpers as h  # noqa: E402
from test_sequence_shot import movie, sequence_pngs  # noqa: E402

FRAMES = list(range(1, ds.FRAMES + 1))          # the scene frames of the reference (it starts at 1)
PHOTO = os.path.join(h.ROOT, "..", "shared", "data", "photos", "mhp", "10084.jpg")


@pytest.fixture(scope="module")
def movie_file(posture, tmp_path_factory):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    return movie(tmp_path_factory.mktemp("movie"), ds.FRAMES, ds.WIDTH, ds.HEIGHT)


@pytest.fixture
def op(posture):
    return posture.posture_addon.detection


@pytest.fixture
def person_box(posture):
    return posture.posture_addon.operators.person_box


@pytest.fixture
def pa(posture):
    return posture.posture_addon


@pytest.fixture
def reference(clean, movie_file):
    assert bpy.ops.posture.load_image(filepath=movie_file) == {'FINISHED'}
    s = clean.scene.posture
    assert s.image.source == 'MOVIE' and s.reference_frames == ds.FRAMES
    return clean


def stubbed(monkeypatch, op, nobody=()):
    stub = ds.Stub(op.core_detect.Landmarks, nobody)
    monkeypatch.setattr(op, "detector_importable", lambda: True)
    monkeypatch.setattr(op.core_detect, "load_detector", lambda: stub)
    return stub


def expected(posture, i) -> np.ndarray:
    """(14, 2) pixels the detector gives on frame i, NaN where the joint lies outside the image."""
    detect, JOINTS = posture.core.detect, posture.core.body.JOINTS
    marks = ds.landmarks_at(i)
    out = np.full((14, 2), np.nan)
    for name, k in detect.LANDMARK.items():
        if 0 <= marks[k, 0] <= ds.WIDTH and 0 <= marks[k, 1] <= ds.HEIGHT:
            out[JOINTS.index(name)] = marks[k]
    for name, (a, b) in detect.MIDPOINTS.items():
        out[JOINTS.index(name)] = (out[JOINTS.index(a)] + out[JOINTS.index(b)]) / 2
    return out


def keys(pa, scene):
    return {n: h.key_frames(ob) for n, ob in pa.scene.marker_objects(scene).items()}


def check_keyed(posture, scene, frames):
    """The markers keyed on exactly `frames`, on the detector's pixels, null joints hidden there."""
    pa = posture.posture_addon
    assert pa.shot.keyed_frames(scene) == frames
    plane = pa.scene.image_plane(scene)
    got = pa.shot.markers_at(scene, frames, plane)
    want = np.array([expected(posture, f - 1) for f in frames])
    assert np.array_equal(np.isnan(got), np.isnan(want))
    assert np.allclose(got[~np.isnan(got)], want[~np.isnan(want)], atol=1e-3)
    return got


def test_every_frame_of_a_movie_keyed_with_null_joints_hidden_per_frame(reference, posture, pa, op, monkeypatch):
    stub = stubbed(monkeypatch, op)
    scene = reference.scene
    assert bpy.ops.posture.detect_markers(all_frames=True) == {'FINISHED'}
    assert stub.read == list(range(ds.FRAMES)) and stub.closed
    got = check_keyed(posture, scene, FRAMES)
    JOINTS = posture.core.body.JOINTS
    ankles = [JOINTS.index("left_ankle"), JOINTS.index("right_ankle")]
    assert np.isnan(got[1::2][:, ankles]).all() and not np.isnan(got[0::2]).any()   # odd frames: below the image
    markers = pa.scene.marker_objects(scene)
    for frame in (2, 3):
        scene.frame_set(frame)
        assert markers["left_ankle"].posture.hidden == (frame == 2)
        # the confidence kept per frame, read by the flags: the right wrist, seen at 0.3
        assert markers["right_wrist"].posture.confidence == pytest.approx(0.3)
        assert [ob.posture.joint for ob in pa.draw.flagged_markers(scene)] == ["right_wrist"]
    assert scene.posture.root_direction == '1' and not pa.shot.skipped(scene)
    # the artist corrects the wrist on frame 3: no longer flagged there, and sure in the figure
    plane = pa.scene.image_plane(scene)
    pa.scene.set_marker_pixels(markers["right_wrist"], got[2, JOINTS.index("right_wrist")] + (3.0, 0.0), plane)
    assert pa.draw.flagged_markers(scene) == []
    assert pa.scene.figure_dict_from_scene(scene)["confidence"]["right_wrist"] == 1.0


def test_a_range_every_other_frame_and_frames_without_a_person(reference, posture, pa, op, monkeypatch):
    stub = stubbed(monkeypatch, op, nobody={4})
    scene = reference.scene
    assert bpy.ops.posture.detect_markers(all_frames=True, frame_start=2, frame_end=6, every=2) == {'FINISHED'}
    # the reference's frames 2 and 4 (scene frames 3 and 5) are asked for: frame 4 has nobody, skipped
    assert stub.read == [0, 2, 4]
    check_keyed(posture, scene, [3])
    assert pa.shot.skipped(scene) == {5}
    # the frame shown only, on a movie
    scene.frame_set(2)
    assert bpy.ops.posture.detect_markers() == {'FINISHED'}
    check_keyed(posture, scene, [2, 3])


def test_an_image_sequence_detected_on_every_frame(clean, tmp_path, posture, op, monkeypatch):
    stub = stubbed(monkeypatch, op)
    pngs = sequence_pngs(tmp_path / "ref", ds.FRAMES, ds.WIDTH, ds.HEIGHT)
    assert bpy.ops.posture.load_image(filepath=pngs[0], sequence=True) == {'FINISHED'}
    assert bpy.ops.posture.detect_markers(all_frames=True) == {'FINISHED'}
    assert stub.read == list(range(ds.FRAMES))
    check_keyed(posture, clean.scene, FRAMES)


def test_cancel_leaves_the_scene_unchanged(reference, posture, pa, op, monkeypatch):
    stub = stubbed(monkeypatch, op)
    scene = reference.scene
    assert bpy.ops.posture.detect_markers() == {'FINISHED'}          # frame 1 only
    before, keyed = h.scene_state(reference), keys(pa, scene)
    run = op.shot_detect(reference, op.ShotFrames(scene), None)
    assert not run.step(seconds=0.0)          # one frame: the shot is not detected yet
    assert run.done == 1 < run.total == ds.FRAMES
    run.cancel()
    assert stub.closed
    assert h.scene_state(reference) == before and keys(pa, scene) == keyed
    assert pa.shot.keyed_frames(scene) == [1]


def test_nobody_on_any_frame_or_no_detector_cancels(reference, pa, op, monkeypatch):
    scene = reference.scene
    before = h.scene_state(reference)
    stubbed(monkeypatch, op, nobody=set(range(ds.FRAMES)))
    with pytest.raises(RuntimeError, match="no person found on frames 1 to 6"):
        bpy.ops.posture.detect_markers(all_frames=True)
    monkeypatch.setattr(op, "detector_importable", lambda: False)
    with pytest.raises(RuntimeError, match="Detector Python"):
        bpy.ops.posture.detect_markers(all_frames=True)
    with pytest.raises(RuntimeError, match="no frame of the reference"):
        bpy.ops.posture.detect_markers(all_frames=True, frame_start=20, frame_end=30)
    assert h.scene_state(reference) == before and not pa.scene.marker_objects(scene)


def test_the_person_box_reaches_the_detector_and_is_drawn(reference, posture, pa, op, monkeypatch, person_box):
    stub = stubbed(monkeypatch, op)
    scene = reference.scene
    s = scene.posture
    assert bpy.ops.posture.detect_markers() == {'FINISHED'}
    assert stub.shown == [(ds.HEIGHT, ds.WIDTH)]                # no box: the whole frame
    assert bpy.ops.posture.set_person_box(source='MARKERS') == {'FINISHED'}
    assert s.use_box
    box = np.array([*s.box_min, *s.box_max])
    seen = expected(posture, 0)
    seen = seen[~np.isnan(seen[:, 0])]
    assert np.allclose(box, posture.core.detect.grown([*seen.min(axis=0), *seen.max(axis=0)]), atol=1e-4)
    # drawn on the image plane at its corners
    plane = pa.scene.image_plane(scene)
    lines = pa.draw.box_lines(scene)
    corners = np.array([plane.world_to_pixels(p0) for p0, _ in lines])
    assert np.allclose(corners, [box[[0, 1]], box[[2, 1]], box[[2, 3]], box[[0, 3]]], atol=1e-3)
    stub.shown.clear()
    assert bpy.ops.posture.detect_markers() == {'FINISHED'}     # AUTO: the scene's box
    x0, y0, x1, y1 = posture.core.detect.crop_box(box, ds.WIDTH, ds.HEIGHT)
    assert stub.shown == [(y1 - y0, x1 - x0)]
    stub.shown.clear()
    assert bpy.ops.posture.detect_markers(all_frames=True) == {'FINISHED'}
    assert stub.shown[0] == (y1 - y0, x1 - x0)                  # the first frame in the box, then followed
    check_keyed(posture, scene, FRAMES)
    assert bpy.ops.posture.set_person_box(source='CLEAR') == {'FINISHED'}
    assert not s.use_box and pa.draw.box_lines(scene) == []
    with pytest.raises(RuntimeError, match="needs the 3D View"):      # dragging needs a 3D View
        bpy.ops.posture.set_person_box(source='DRAW')
    assert person_box.box_corners((50, 60), (10, 20)) == ((10, 20), (50, 60))   # dragged up and left
    with pytest.raises(posture.core.errors.BadInput, match="X1 > X0"):
        person_box.box_corners((10, 10), (10, 50))


def test_drawing_the_box_a_drag_or_two_clicks(op, person_box):
    drag = person_box.BoxDrag()
    assert not drag.press((40, 30))
    drag.move((90, 100))
    assert drag.last == (90, 100)                 # shown while dragged
    assert drag.release((120, 110)) and (drag.first, drag.last) == ((40, 30), (120, 110))
    clicks = person_box.BoxDrag()
    assert not clicks.press((120, 110)) and not clicks.release((121, 110))   # a click, not a drag
    assert clicks.press((40, 30))
    assert person_box.box_corners(clicks.first, clicks.last) == ((40, 30), (120, 110))


def stand_in_python(tmp_path):
    """An executable that runs `-m core detect ARGS` with the stubbed model, recording ARGS."""
    path = tmp_path / "python"
    log = tmp_path / "argv.json"
    path.write_text(f"""#!{sys.executable}
import json, sys
sys.path[:0] = [{h.ROOT!r}, {os.path.dirname(__file__)!r}]
import core.cli, core.detect, detect_stub
assert sys.argv[1:4] == ["-m", "core", "detect"]
json.dump(sys.argv[4:], open({str(log)!r}, "w"))
core.detect.load_detector = lambda: detect_stub.Stub(core.detect.Landmarks)
sys.exit(core.cli.main(sys.argv[3:]))
""")
    path.chmod(path.stat().st_mode | stat.S_IXUSR)
    return str(path), log


def test_through_the_detector_python_with_the_box(reference, posture, pa, op, monkeypatch, tmp_path, movie_file):
    python, log = stand_in_python(tmp_path)
    monkeypatch.setattr(op, "detector_importable", lambda: False)
    monkeypatch.setattr(op, "detector_python", lambda context: python)
    scene = reference.scene
    s = scene.posture
    s.box_min, s.box_max, s.use_box = (20, 0), (100, 119), True
    assert bpy.ops.posture.detect_markers(all_frames=True) == {'FINISHED'}
    argv = json.load(open(log))
    assert argv[argv.index("--box") + 1:argv.index("--box") + 5] == ["20", "0", "100", "119"]
    assert argv[0] == movie_file
    check_keyed(posture, scene, FRAMES)
    assert pa.scene.marker_objects(scene)["right_wrist"].posture.confidence == pytest.approx(0.3)
    # a range: the movie's frames up to the last wanted one (the run is stopped there or ends)
    assert bpy.ops.posture.detect_markers(all_frames=True, frame_start=2, frame_end=3, every=1) == {'FINISHED'}
    check_keyed(posture, scene, FRAMES)


def test_through_the_detector_python_on_a_sequence_and_its_cancel(clean, posture, pa, op, monkeypatch, tmp_path):
    python, log = stand_in_python(tmp_path)
    monkeypatch.setattr(op, "detector_importable", lambda: False)
    monkeypatch.setattr(op, "detector_python", lambda context: python)
    pngs = sequence_pngs(tmp_path / "ref", ds.FRAMES, ds.WIDTH, ds.HEIGHT)
    assert bpy.ops.posture.load_image(filepath=pngs[0], sequence=True) == {'FINISHED'}
    scene = clean.scene
    before = h.scene_state(clean)
    run = op.shot_detect(clean, op.ShotFrames(scene, every=2), None)
    run.cancel()                                   # stopped at once: no process left, nothing kept
    assert run._proc.poll() is not None and not os.path.exists(run._folder.name)
    assert h.scene_state(clean) == before and not pa.scene.marker_objects(scene)
    assert bpy.ops.posture.detect_markers(all_frames=True, every=2) == {'FINISHED'}
    assert json.load(open(log))[:3] == [pngs[0], pngs[2], pngs[4]]      # the sequence's images, by name
    check_keyed(posture, scene, [1, 3, 5])


def test_import_figure_folder_takes_what_core_detect_writes_from_a_movie(clean, posture, pa, monkeypatch, tmp_path,
                                                                         movie_file):
    detect = posture.core.detect
    monkeypatch.setattr(detect, "load_detector", lambda: ds.Stub(detect.Landmarks))
    assert detect.detect_files([movie_file], tmp_path / "out") == 0
    stem = os.path.splitext(os.path.basename(movie_file))[0]
    names = sorted(os.listdir(tmp_path / "out"))
    assert names == [f"{stem}_{i:05d}.json" for i in range(ds.FRAMES)]
    assert bpy.ops.posture.import_figure_folder(directory=str(tmp_path / "out")) == {'FINISHED'}
    s = clean.scene.posture
    assert s.image is not None and s.image.source == 'MOVIE' and s.reference_frames == ds.FRAMES
    check_keyed(posture, clean.scene, FRAMES)
    confidence = pa.detected.confidence_at(clean.scene, FRAMES)          # kept per frame
    assert np.allclose(confidence[:, posture.core.body.JOINTS.index("right_wrist")], 0.3)


def test_export_figure_writes_the_confidence(reference, posture, op, monkeypatch, tmp_path):
    stubbed(monkeypatch, op)
    assert bpy.ops.posture.detect_markers() == {'FINISHED'}
    path = str(tmp_path / "out.json")
    assert bpy.ops.posture.export_figure(filepath=path) == {'FINISHED'}
    data = json.load(open(path))
    assert data["confidence"]["right_wrist"] == pytest.approx(0.3)
    assert data["confidence"]["left_wrist"] == pytest.approx(0.9)
    assert posture.core.figure.load_figure(path).confidence.min() == pytest.approx(0.3)


needs_detector = pytest.mark.skipif(
    importlib.util.find_spec("mediapipe") is None or not os.path.isfile(PHOTO),
    reason="the real detector needs `make setup-detect` (Blender 4.5's venv has none) and ../shared's photos")


@needs_detector
def test_the_real_detector_on_every_frame_of_a_sequence(clean, posture, pa, tmp_path):
    # three frames of one photo (in tmp_path, not in the repository)
    for i in range(1, 4):
        shutil.copy(PHOTO, tmp_path / f"shot_{i:04d}.jpg")
    assert bpy.ops.posture.load_image(filepath=str(tmp_path / "shot_0001.jpg"), sequence=True) == {'FINISHED'}
    s = clean.scene.posture
    s.box_min, s.box_max, s.use_box = (6, 0), (186, 313), True   # the basketball player (MHP's labels' box)
    assert bpy.ops.posture.detect_markers(all_frames=True) == {'FINISHED'}
    assert pa.shot.keyed_frames(clean.scene) == [1, 2, 3]
    px = pa.shot.markers_at(clean.scene, [1, 2, 3], pa.scene.image_plane(clean.scene))
    pelvis = px[:, posture.core.body.JOINTS.index("pelvis")]
    assert np.all(np.hypot(*(pelvis - (119.6, 143.5)).T) < 0.06 * 367)


def test_reconstruct_sequence_gets_the_confidence_of_each_frame(reference, posture, pa, op, monkeypatch):
    stubbed(monkeypatch, op)
    scene = reference.scene
    assert bpy.ops.posture.detect_markers(all_frames=True) == {'FINISHED'}
    JOINTS = posture.core.body.JOINTS
    wrist, ankle = JOINTS.index("right_wrist"), JOINTS.index("left_ankle")
    plane = pa.scene.image_plane(scene)
    figures = pa.shot.shot_figures(scene, FRAMES, plane)
    assert [round(f.confidence[wrist], 4) for f in figures] == [0.3] * ds.FRAMES
    assert np.allclose([f.confidence[ankle] for f in figures], [0.9, 0.0] * (ds.FRAMES // 2))   # null: 0
    # the artist moves the wrist on frame 4 and keys it: sure there, the detector's elsewhere
    scene.frame_set(4)
    wrist_marker = pa.scene.marker_objects(scene)["right_wrist"]
    pa.scene.set_marker_pixels(wrist_marker, expected(posture, 3)[wrist] + (0.0, 4.0), plane)
    assert bpy.ops.posture.key_markers() == {'FINISHED'}
    confidence = pa.detected.confidence_at(scene, FRAMES)[:, wrist]
    assert confidence[3] == 1.0 and np.allclose(confidence[[0, 1, 2, 4, 5]], 0.3)
    assert pa.shot.shot_figures(scene, [4], plane)[0].confidence[wrist] == 1.0


def test_each_frame_says_how_far_off_its_detected_markers_are(reference, posture, pa, op, monkeypatch, tmp_path,
                                                             movie_file):
    """The detector's marker_noise_px keyed per frame (0.07 of the person's extent there) reaches each
    frame's figure while most of that frame's markers stay where it put them; moved and keyed on one
    frame, that frame's figure says nothing and the others keep theirs. Import Figure Folder keeps it."""
    stubbed(monkeypatch, op)
    scene = reference.scene
    assert bpy.ops.posture.detect_markers(all_frames=True) == {'FINISHED'}
    detect, plane = posture.core.detect, pa.scene.image_plane(scene)
    want = [detect.marker_noise_px(expected(posture, f - 1)) for f in FRAMES]
    assert len(set(want)) > 1 and all(w > 0 for w in want)          # the person's extent changes
    assert [f.marker_noise_px for f in pa.shot.shot_figures(scene, FRAMES, plane)] == pytest.approx(want)
    scene.frame_set(4)
    markers = list(pa.scene.marker_objects(scene).values())
    shown = [ob for ob in markers if not ob.posture.hidden]
    for ob in shown[:len(shown) // 2 + 1]:                           # most of frame 4's markers moved
        ob.location.x += 0.05
    assert bpy.ops.posture.key_markers() == {'FINISHED'}
    noise = [f.marker_noise_px for f in pa.shot.shot_figures(scene, FRAMES, plane)]
    assert noise[3] is None and noise[:3] + noise[4:] == pytest.approx(want[:3] + want[4:])
    # the folder `core detect` writes from the movie, imported: the same per frame
    monkeypatch.setattr(detect, "load_detector", lambda: ds.Stub(detect.Landmarks))
    assert detect.detect_files([movie_file], tmp_path / "out") == 0
    assert bpy.ops.posture.import_figure_folder(directory=str(tmp_path / "out")) == {'FINISHED'}
    plane = pa.scene.image_plane(scene)
    assert [f.marker_noise_px for f in pa.shot.shot_figures(scene, FRAMES, plane)] == pytest.approx(want)
