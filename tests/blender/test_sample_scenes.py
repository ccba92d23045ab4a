"""The sample scenes (sample_scenes/build.py): two samples at a small size, checked against the contract.

Skipped without bpy. About 5 s: two Workbench renders at 128 x 128, two .blend files.
"""

import json
import os
import tempfile

import numpy as np
import pytest

# before bpy is imported anywhere: nothing may write into the home folder
os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="posture-blender-user-"))

bpy = pytest.importorskip("bpy")

from core import body  # noqa: E402
from core.figure import load_figure  # noqa: E402

SIZE = 128
NAMES = ("guard", "kick")          # a three-quarter view (k = 2) and a profile (k = 7)


@pytest.fixture(scope="module")
def samples(tmp_path_factory):
    from sample_scenes import build
    out = tmp_path_factory.mktemp("samples")
    entries = build.build_samples(out, SIZE, only=list(NAMES), log=None)
    yield out, {e["name"]: e for e in entries}
    bpy.ops.wm.read_factory_settings(use_empty=True)
    build.unload_posture()        # only if this module registered the add-on


def _load(out, entry):
    figure = json.loads((out / entry["figure"]).read_text())
    truth = json.loads((out / entry["truth"]).read_text())
    markers = np.array([figure["joints"][n] for n in body.JOINTS], dtype=float)
    return figure, truth, markers


def test_index_lists_the_samples(samples):
    out, entries = samples
    index = json.loads((out / "index.json").read_text())
    assert sorted(e["name"] for e in index["samples"]) == sorted(NAMES)
    assert len({e["root_direction"] for e in entries.values()}) == len(NAMES)
    for e in entries.values():
        for key in ("image", "figure", "truth", "blend"):
            assert (out / e[key]).is_file(), (e["name"], key)


@pytest.mark.parametrize("name", NAMES)
def test_figure_validates_and_markers_lie_in_the_image(samples, name):
    out, entries = samples
    entry = entries[name]
    fig = load_figure(out / entry["figure"])
    figure, truth, markers = _load(out, entry)
    assert figure["format"] == "posture-figure/1"
    assert fig.root_direction == entry["root_direction"] == truth["root_direction"]
    assert (fig.width, fig.height) == (SIZE, SIZE)
    assert fig.visible.all()
    assert np.all(markers >= 0) and np.all(markers <= SIZE)
    # the segment lengths are the mannequin's, and the (rigidly posed) truth has them
    assert set(fig.segment_lengths) == set(body.SEGMENT_NAMES)
    j3 = np.array([truth["joints3d"][n] for n in body.JOINTS])
    lengths = np.linalg.norm(body.segment_vectors(j3), axis=1)
    assert np.allclose(lengths, [fig.segment_lengths[n] for n in body.SEGMENT_NAMES], atol=1e-4)
    # the reference image is the render, at the figure's size
    img = bpy.data.images.load(str(out / entry["image"]))
    assert tuple(img.size) == (SIZE, SIZE)
    bpy.data.images.remove(img)


@pytest.mark.parametrize("name", NAMES)
def test_truth_projects_onto_the_markers(samples, name):
    """joints3d is CONTRACT §2's camera frame: orthographically projected it gives the noise-free
    pixels, and the markers are those plus labelling noise of about 1.5 px."""
    out, entries = samples
    figure, truth, markers = _load(out, entries[name])
    j3 = np.array([truth["joints3d"][n] for n in body.JOINTS])
    exact = np.array([truth["pixels"][n] for n in body.JOINTS])
    assert np.allclose(j3[body.JOINT_INDEX["pelvis"]], 0.0)
    s = SIZE / truth["camera"]["ortho_scale"]           # pixels per metre
    projected = exact[body.JOINT_INDEX["pelvis"]] + s * np.stack([j3[:, 0], -j3[:, 1]], axis=1)
    assert np.allclose(projected, exact, atol=1e-2)
    # the same through the camera's own matrix (world joints -> camera local -> pixels)
    m = np.array(truth["camera"]["matrix_world"])
    rot = m[:3, :3] / np.linalg.norm(m[:3, :3], axis=0)
    world = np.array([truth["world_joints"][n] for n in body.JOINTS])
    local = (world - m[:3, 3]) @ rot
    via_camera = np.stack([SIZE / 2 + s * local[:, 0], SIZE / 2 - s * local[:, 1]], axis=1)
    assert np.allclose(via_camera, exact, atol=1e-2)
    assert np.all(local[:, 2] < 0)                      # in front of the camera
    noise = markers - exact
    sigma = truth["noise"]["sigma_px"]
    assert np.max(np.abs(noise)) < 5 * sigma
    assert 0.5 * sigma < np.std(noise) < 1.6 * sigma


@pytest.mark.parametrize("name", NAMES)
def test_truth_faces_as_its_root_direction_says(samples, name):
    """The person's facing (CONTRACT §1) in the camera frame is the root direction's (§2)."""
    out, entries = samples
    _, truth, _ = _load(out, entries[name])
    j3 = np.array([truth["joints3d"][n] for n in body.JOINTS])
    k = truth["root_direction"]
    want = body.view_rotation(body.view_angle(k)) @ np.array([0.0, 0.0, 1.0])
    assert float(body.facing(j3) @ want) > np.cos(np.radians(3.0))


def test_blend_reopens_with_the_markers(samples):
    from sample_scenes import build
    out, entries = samples
    pkg = build.load_posture()
    entry = entries[NAMES[0]]
    _, truth, markers = _load(out, entry)
    bpy.ops.wm.open_mainfile(filepath=str(out / entry["blend"]))
    scene = bpy.context.scene
    s = scene.posture
    assert s.camera is not None and s.camera.data.type == 'ORTHO'
    assert (s.image_width, s.image_height) == (SIZE, SIZE)
    assert s.image is not None and s.image.packed_file is not None
    assert int(s.root_direction) == entry["root_direction"]
    got = pkg.posture_addon.scene.read_markers(scene)
    assert np.allclose(got, markers, atol=1e-3)
    # the reference camera is the render camera, and the armature to pose is a rest mannequin
    assert np.allclose(np.array(s.camera.matrix_world), np.array(truth["camera"]["matrix_world"]), atol=1e-5)
    assert s.armature is not None and s.armature.type == 'ARMATURE'
    assert "Sample Truth" in bpy.data.objects
    bpy.ops.wm.read_factory_settings(use_empty=True)


def test_same_arguments_same_figures(samples, tmp_path):
    from sample_scenes import build
    out, entries = samples
    again = build.build_samples(tmp_path, SIZE, only=[NAMES[1]], blend=False, log=None)
    e = again[0]
    for key in ("figure", "truth", "image"):
        assert (tmp_path / e[key]).read_bytes() == (out / entries[NAMES[1]][key]).read_bytes(), key


def test_contact_sheet_png_round_trip(tmp_path):
    """tools/demo.py's PNG writer (numpy + zlib, every PNG filter) reads back exactly in Blender."""
    from sample_scenes import build, sheet
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (23, 37, 3)).astype(np.uint8)
    img[8:14] = img[7]                       # flat rows and ramps favour different filters
    img[:, 20:] = np.arange(17, dtype=np.uint8)[None, :, None] * 9
    path = sheet.write_png(tmp_path / "t.png", img)
    read = build.read_image(path)                # bpy's reader
    got = np.round(read[..., :3] * 255).astype(int)
    assert read.shape == (23, 37, 4)
    assert np.array_equal(got, img.astype(int))
