"""Detect Markers (posture_addon/detection.py, operators/detect.py): the detector's figure becomes the 14 markers,
null joints hidden markers, doubtful ones flagged until moved; a failure leaves the scene as it was.
A stubbed landmark model drives the operator everywhere; the real detector (in Blender's process,
and through the Detector Python preference) runs where it is installed and ../shared has photos:
not under Blender 4.5's venv, which has no detector."""

import importlib.util
import os
import sys

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402

PHOTO = os.path.join(h.ROOT, "..", "shared", "data", "photos", "mhp", "10084.jpg")
# the stub's person: the 33 landmarks at fixed pixels of a 600 x 600 image, the ankles below it
POINTS = np.array([(300.0, 80.0)] * 33)
POINTS[11:17] = [(350, 150), (250, 150), (380, 250), (220, 250), (390, 340), (210, 340)]
POINTS[23:29] = [(330, 330), (270, 330), (335, 460), (265, 460), (340, 640), (260, 650)]
VISIBILITY = np.full(33, 0.9)
VISIBILITY[26] = 0.3                                                # the right knee: doubtful


class Stub:
    def __init__(self, person=True):
        self.person, self.shown = person, []

    def read_image(self, path):
        return np.zeros((600, 600, 3), np.uint8)

    def landmarks(self, rgb, expected=False):
        self.shown.append(rgb.shape[:2])
        if not self.person:
            return None
        world = np.zeros((33, 3))
        world[[11, 23]], world[[12, 24]] = (0.2, 0, 0), (-0.2, 0, 0)  # left to image right: front (1)
        return h.core().detect.Landmarks(POINTS.copy(), VISIBILITY, world)

    def close(self):
        pass


@pytest.fixture
def reference(clean, tmp_path):
    h.png(str(tmp_path / "ref.png"))
    assert bpy.ops.posture.load_image(filepath=str(tmp_path / "ref.png")) == {'FINISHED'}
    return clean


@pytest.fixture
def op(posture, monkeypatch):
    return posture.posture_addon.detection


def stubbed(monkeypatch, op, stub):
    monkeypatch.setattr(op, "detector_importable", lambda: True)
    monkeypatch.setattr(op.core_detect, "load_detector", lambda: stub)
    return stub


def refused(match, **kwargs):
    """The operator reports an error (a RuntimeError for a Python caller) and cancels."""
    with pytest.raises(RuntimeError, match=match):
        bpy.ops.posture.detect_markers(**kwargs)


def marker_pixels(ctx, posture):
    return posture.posture_addon.scene.read_markers(ctx.scene, require_all=False)


def test_detected_markers_hidden_and_flagged(reference, posture, op, monkeypatch):
    stubbed(monkeypatch, op, Stub())
    assert bpy.ops.posture.detect_markers() == {'FINISHED'}
    pa, JOINTS = posture.posture_addon, posture.core.body.JOINTS
    px = marker_pixels(reference, posture)
    landmark = posture.core.detect.LANDMARK
    for name, i in landmark.items():
        if "ankle" in name:
            continue
        assert np.allclose(px[JOINTS.index(name)], POINTS[i], atol=1e-3), name
    assert np.allclose(px[JOINTS.index("pelvis")], (POINTS[23] + POINTS[24]) / 2, atol=1e-3)
    markers = pa.scene.marker_objects(reference.scene)
    assert len(markers) == 14
    assert {n for n, ob in markers.items() if ob.posture.hidden} == {"left_ankle", "right_ankle"}
    assert [ob.posture.joint for ob in pa.draw.flagged_markers(reference.scene)] == ["right_knee"]
    assert len(pa.draw.flag_rings(reference.scene)) == 16
    assert reference.scene.posture.root_direction == '1'
    markers["right_knee"].location.x += 0.05                       # the artist checked it
    assert pa.draw.flagged_markers(reference.scene) == []


def test_the_person_in_a_box_or_around_the_markers(reference, posture, op, monkeypatch):
    stub = stubbed(monkeypatch, op, Stub())
    assert bpy.ops.posture.detect_markers(person='BOX', box=(100, 50, 500, 550)) == {'FINISHED'}
    assert stub.shown[0] == (500, 400)                                  # the box, first
    looks = len(stub.shown)
    assert bpy.ops.posture.detect_markers(person='MARKERS') == {'FINISHED'}
    # first, the visible markers' box (210..390 x 150..460) grown by 25% per side (the stub's person,
    # at fixed pixels of whatever it is shown, then lies outside that box: the box is grown again)
    assert np.allclose(stub.shown[looks], (460 - 150 + 2 * 0.25 * 310, 390 - 210 + 2 * 0.25 * 180), atol=2)
    refused("X1 > X0", person='BOX', box=(100, 50, 50, 550))


def test_no_person_or_no_detector_leaves_the_scene_as_it_was(reference, op, monkeypatch):
    before = h.scene_state(reference)
    stubbed(monkeypatch, op, Stub(person=False))
    refused("no person found")
    monkeypatch.setattr(op, "detector_importable", lambda: False)
    refused("Detector Python")                                          # no preference either
    monkeypatch.setattr(op, "detector_python", lambda context: "/no/such/python")
    refused("no such file")
    assert h.scene_state(reference) == before


def test_no_reference_image(clean, op, monkeypatch):
    stubbed(monkeypatch, op, Stub())
    refused("load the reference image first")


needs_detector = pytest.mark.skipif(
    importlib.util.find_spec("mediapipe") is None or not os.path.isfile(PHOTO),
    reason="the real detector needs `make setup-detect` (Blender 4.5's venv has none) and ../shared's photos")


@needs_detector
@pytest.mark.parametrize("how", ["in process", "through the Detector Python"])
def test_the_real_detector_on_a_photo(clean, posture, op, monkeypatch, how):
    assert bpy.ops.posture.load_image(filepath=PHOTO) == {'FINISHED'}
    if how != "in process":
        monkeypatch.setattr(op, "detector_importable", lambda: False)
        monkeypatch.setattr(op, "detector_python", lambda context: sys.executable)
    # the basketball player: MHP's labels' box grown by 25% per side
    assert bpy.ops.posture.detect_markers(person='BOX', box=(6, -54, 186, 313)) == {'FINISHED'}
    px = marker_pixels(clean, posture)
    JOINTS = posture.core.body.JOINTS
    assert not np.isnan(px).any()
    # MHP's pelvis label, within 6% of the box's height
    assert np.hypot(*(px[JOINTS.index("pelvis")] - (119.6, 143.5))) < 0.06 * 367
