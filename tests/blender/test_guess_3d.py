"""A detector's 3D guess on the markers (issue 11): kept on each marker while it stays where the
detector put it, exported as the figure's detector_joints3d, dropped for a marker the artist moved."""

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402


@pytest.fixture
def reference(clean, tmp_path):
    h.png(str(tmp_path / "ref.png"))
    assert bpy.ops.posture.load_image(filepath=str(tmp_path / "ref.png")) == {'FINISHED'}
    return clean


def test_the_guess_goes_with_the_markers_until_one_is_moved(reference, posture):
    pa, JOINTS = posture.posture_addon, posture.core.body.JOINTS
    k = 2
    truth = h.mannequin_postures(1, seed=4)[0]
    points = h.project(truth, k)
    guess = np.asarray(truth, dtype=float) @ posture.core.body.view_rotation(posture.core.body.view_angle(k)).T
    guess[JOINTS.index("right_ankle")] = np.nan                        # one joint it has no guess for
    pa.scene.write_markers(reference.scene, points, confidence=np.full(14, 0.9), guess_3d=guess)
    data = pa.scene.figure_dict_from_scene(reference.scene)
    sent = data["detector_joints3d"]
    assert sent["right_ankle"] is None
    assert np.allclose(sent["left_wrist"], guess[JOINTS.index("left_wrist")], atol=1e-5)
    fig = posture.core.figure.parse_figure(data, "markers")
    assert np.isnan(fig.detector_joints3d[JOINTS.index("right_ankle")]).all()
    markers = pa.scene.marker_objects(reference.scene)
    markers["left_wrist"].location.x += 0.05                            # the artist corrects it
    assert pa.scene.figure_dict_from_scene(reference.scene)["detector_joints3d"]["left_wrist"] is None
    # markers placed by hand carry no guess
    pa.scene.write_markers(reference.scene, points, confidence=np.ones(14))
    assert "detector_joints3d" not in pa.scene.figure_dict_from_scene(reference.scene)


def test_detect_markers_keeps_the_guess_on_a_still_and_on_a_shots_frames(clean, posture, tmp_path, monkeypatch):
    """The stub's 3D (detect_stub.py): shoulders and hips at x = +-0.2 m, the rest at 0."""
    import detect_stub as ds
    from test_detect_shot import FRAMES, expected, movie
    pa, JOINTS = posture.posture_addon, posture.core.body.JOINTS
    op = pa.detection
    stub = ds.Stub(op.core_detect.Landmarks)
    monkeypatch.setattr(op, "detector_importable", lambda: True)
    monkeypatch.setattr(op.core_detect, "load_detector", lambda: stub)
    assert bpy.ops.posture.load_image(filepath=movie(tmp_path, ds.FRAMES, ds.WIDTH, ds.HEIGHT)) == {'FINISHED'}
    scene = clean.scene
    shoulder, wrist = JOINTS.index("left_shoulder"), JOINTS.index("right_wrist")
    assert bpy.ops.posture.detect_markers() == {'FINISHED'}                         # the frame shown
    sent = pa.scene.figure_dict_from_scene(scene)["detector_joints3d"]
    assert np.allclose(sent["left_shoulder"], [0.2, 0.0, 0.0]) and np.allclose(sent["neck"], [0.0, 0.0, 0.0])
    assert bpy.ops.posture.detect_markers(all_frames=True) == {'FINISHED'}          # every frame, keyed
    plane = pa.scene.image_plane(scene)
    figures = pa.shot.shot_figures(scene, FRAMES, plane)
    assert all(np.allclose(f.detector_joints3d[shoulder], [0.2, 0.0, 0.0]) for f in figures)
    # the artist moves the wrist on frame 4 and keys it: no guess for it there, the detector's elsewhere
    scene.frame_set(4)
    pa.scene.set_marker_pixels(pa.scene.marker_objects(scene)["right_wrist"],
                               expected(posture, 3)[wrist] + (0.0, 4.0), plane)
    assert bpy.ops.posture.key_markers() == {'FINISHED'}
    guesses = pa.detected.guess_3d_at(scene, FRAMES)
    assert guesses[3]["right_wrist"] is None and all(g["right_wrist"] is not None for g in guesses[:3] + guesses[4:])
    assert np.isnan(pa.shot.shot_figures(scene, [4], plane)[0].detector_joints3d[wrist]).all()


def test_the_markers_noise_goes_with_them_until_most_are_moved(reference, posture):
    """A detector's marker_noise_px rides on its markers; the figure says it while at least half of
    the markers shown stay where the detector put them, and markers placed by hand say nothing."""
    pa = posture.posture_addon
    points = h.project(h.mannequin_postures(1, seed=4)[0], 2)
    pa.scene.write_markers(reference.scene, points, confidence=np.full(14, 0.9), noise=24.0)
    data = pa.scene.figure_dict_from_scene(reference.scene)
    assert data["marker_noise_px"] == 24.0
    assert posture.core.figure.parse_figure(data, "markers").marker_noise_px == 24.0
    markers = list(pa.scene.marker_objects(reference.scene).values())
    for ob in markers[:7]:                                              # the artist corrects half
        ob.location.x += 0.05
    assert pa.scene.figure_dict_from_scene(reference.scene)["marker_noise_px"] == 24.0
    markers[7].location.x += 0.05                                       # ... and then most
    assert "marker_noise_px" not in pa.scene.figure_dict_from_scene(reference.scene)
    pa.scene.write_markers(reference.scene, points, confidence=np.ones(14))
    assert "marker_noise_px" not in pa.scene.figure_dict_from_scene(reference.scene)
