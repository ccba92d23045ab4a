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
