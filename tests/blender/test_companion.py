"""Detect Markers through the Posture Detector companion (posture_addon/detection.py): a companion
built by tools/build_companion.py from fake wheels and installed the way Blender installs an
extension, whose private site-packages/ holds stand-ins for MediaPipe and OpenCV (their person at
fixed fractions of the image). The route runs `core detect` in an isolated child of Blender's
Python with that folder first: the stand-ins are found (also where the real detector is installed
in the interpreter), no PYTHONPATH reaches it, and nothing of the companion reaches Blender. It
comes before the Detector Python; without any route one line says to install it; only the pinned
mediapipe, with no protobuf 5 loaded, runs in Blender's process. With
POSTURE_COMPANION_ZIP naming a real build (make companion) and ../shared's photos, the real
detector runs through it."""

import json
import os
import sys
from types import SimpleNamespace

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402

sys.path.insert(0, os.path.join(h.ROOT, "tools"))
import build_companion as bc  # noqa: E402
from tests import fake_wheels  # noqa: E402

MODULE = f"bl_ext.user_default.{bc.ID}"
PHOTO = os.path.join(h.ROOT, "..", "shared", "data", "photos", "mhp", "10084.jpg")
REAL_ZIP = os.environ.get("POSTURE_COMPANION_ZIP", "")
MARKS = [(0.3 + 0.01 * i, 0.1 + 0.025 * i) for i in range(33)]     # the stand-in's landmarks, image fractions

STAND_INS = {
    "opencv-python-headless": {"cv2/__init__.py": '''
"""OpenCV's stand-in: any PNG's size, black."""
import struct
import numpy as np
IMREAD_COLOR, IMREAD_IGNORE_ORIENTATION = 1, 128
def imdecode(data, flags):
    width, height = struct.unpack(">II", bytes(data[16:24]))
    return np.zeros((height, width, 3), np.uint8)
'''},
    "mediapipe": {"mediapipe/__init__.py": '__version__ = "0.10.21"\nfrom . import solutions\n',
                  "mediapipe/solutions/__init__.py": "from . import pose\n",
                  "mediapipe/solutions/pose.py": f'''
"""MediaPipe Pose's stand-in: one person at MARKS; what its process sees goes to $POSTURE_COMPANION_PROBE."""
import json, os, sys
from types import SimpleNamespace as NS
MARKS = {MARKS!r}
class Pose:
    def __init__(self, **options):
        with open(os.environ["POSTURE_COMPANION_PROBE"], "w") as f:
            json.dump({{"path": sys.path, "isolated": sys.flags.isolated, "pose": __file__}}, f)
    def process(self, rgb):
        marks = [NS(x=x, y=y, z=0.0, visibility=0.9) for x, y in MARKS]
        return NS(pose_landmarks=NS(landmark=marks), pose_world_landmarks=None)
    def close(self):
        pass
'''}}


def install(zip_path):
    assert bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default",
                                                    enable_on_install=True) == {'FINISHED'}
    assert MODULE in {a.module for a in bpy.context.preferences.addons}


def installed_folder():
    return os.path.join(bpy.utils.user_resource('EXTENSIONS'), "user_default", bc.ID)


def uninstall():
    repos = [r.module for r in bpy.context.preferences.extensions.repos]
    bpy.ops.extensions.package_uninstall(repo_index=repos.index("user_default"), pkg_id=bc.ID)


@pytest.fixture(scope="module")
def fake_zip(posture, tmp_path_factory):
    platform = bc.host_platform()
    if platform is None:
        pytest.skip("Blender installs a companion only for its own platform: none built for this machine's")
    wheels = tmp_path_factory.mktemp("wheels")
    fake_wheels.make_set(wheels, bc.requirements(), STAND_INS)
    yield bc.build(platform, str(tmp_path_factory.mktemp("dist")), str(wheels))
    if os.path.isdir(installed_folder()):
        uninstall()


@pytest.fixture
def op(posture):
    return posture.posture_addon.detection


@pytest.fixture
def reference(clean, tmp_path, monkeypatch, op):
    """A 600 x 600 reference, no detector in Blender's process, none in the preference."""
    h.png(str(tmp_path / "ref.png"))
    assert bpy.ops.posture.load_image(filepath=str(tmp_path / "ref.png")) == {'FINISHED'}
    monkeypatch.setattr(op, "detector_importable", lambda: False)
    monkeypatch.setenv("POSTURE_COMPANION_PROBE", str(tmp_path / "probe.json"))
    yield clean
    if MODULE in {a.module for a in bpy.context.preferences.addons}:
        import addon_utils
        addon_utils.disable(MODULE, default_set=True)


@pytest.fixture
def companion(reference, fake_zip):
    install(fake_zip)
    return reference


def expected_pixels(posture):
    detect, JOINTS = posture.core.detect, posture.core.body.JOINTS
    marks = np.array(MARKS) * 600
    out = np.zeros((14, 2))
    for name, k in detect.LANDMARK.items():
        out[JOINTS.index(name)] = marks[k]
    for name, (a, b) in detect.MIDPOINTS.items():
        out[JOINTS.index(name)] = (out[JOINTS.index(a)] + out[JOINTS.index(b)]) / 2
    return out


def test_detect_markers_through_the_companion(companion, posture, op, tmp_path, monkeypatch):
    elsewhere = tmp_path / "elsewhere"                       # on PYTHONPATH: must not reach the child
    elsewhere.mkdir()
    monkeypatch.setenv("PYTHONPATH", str(elsewhere))
    assert op.companion(companion).site_packages() == os.path.join(installed_folder(), bc.SITE)
    assert bpy.ops.posture.detect_markers() == {'FINISHED'}
    px = posture.posture_addon.scene.read_markers(companion.scene, require_all=False)
    assert np.allclose(px, expected_pixels(posture), atol=1e-3)
    probe = json.load(open(tmp_path / "probe.json"))
    site = os.path.join(installed_folder(), bc.SITE)
    assert probe["isolated"] == 1 and probe["path"][:2] == [site, op._core_root()]
    assert probe["pose"].startswith(site)                    # the companion's, not the interpreter's
    assert str(elsewhere) not in probe["path"]
    # nothing of the companion in Blender's process
    assert not any(p.startswith(installed_folder()) for p in sys.path)
    assert not any(getattr(m, "__file__", None) and m.__file__.startswith(site) for m in list(sys.modules.values()))


def test_a_sequence_through_the_companion(companion, posture, op):
    from test_sequence_shot import sequence_pngs
    folder = os.path.join(os.path.dirname(bpy.path.abspath(companion.scene.posture.image.filepath)), "seq")
    pngs = sequence_pngs(folder, 3)
    assert bpy.ops.posture.load_image(filepath=pngs[0], sequence=True) == {'FINISHED'}
    run = op.shot_detect(companion, op.ShotFrames(companion.scene), None)
    assert isinstance(run, op.Through) and run.run().keys() == {1, 2, 3}
    assert bpy.ops.posture.detect_markers(all_frames=True) == {'FINISHED'}
    pa = posture.posture_addon
    assert pa.shot.keyed_frames(companion.scene) == [1, 2, 3]
    got = pa.shot.markers_at(companion.scene, [1, 2, 3], pa.scene.image_plane(companion.scene))
    assert np.allclose(got, expected_pixels(posture), atol=1e-3)


def test_the_companion_comes_before_the_detector_python(companion, op, monkeypatch):
    monkeypatch.setattr(op, "detector_python", lambda context: "/no/such/python")
    assert op.detector_route(companion).name == op.COMPANION_NAME
    assert bpy.ops.posture.detect_markers() == {'FINISHED'}


def test_a_companion_for_another_python_or_broken_says_so(companion, op, monkeypatch):
    before = h.scene_state(companion)
    module = op.companion(companion)
    monkeypatch.setattr(module, "site_packages", lambda: os.path.join(installed_folder(), "gone"))
    with pytest.raises(RuntimeError, match="Posture Detector: its site-packages folder is missing"):
        bpy.ops.posture.detect_markers()
    monkeypatch.setattr(module, "PYTHON", (3, 99))
    with pytest.raises(RuntimeError, match=r"Posture Detector: its packages are built for Python 3\.99"):
        bpy.ops.posture.detect_markers()
    assert h.scene_state(companion) == before


def test_without_any_route_one_line_and_the_scene_unchanged(reference, op):
    assert op.companion(reference) is None
    before = h.scene_state(reference)
    with pytest.raises(RuntimeError) as failed:
        bpy.ops.posture.detect_markers()
    message = str(failed.value).strip()
    assert "install and enable the Posture Detector extension" in message and "Detector Python" in message
    assert len(message.splitlines()) == 1
    assert h.scene_state(reference) == before


def test_only_the_pinned_mediapipe_runs_in_process(op, monkeypatch):
    """Another add-on's mediapipe in Blender's shared site-packages (a newer one ships no model), or its
    protobuf 5 loaded: then the companion's route, not Blender's process."""
    monkeypatch.setattr(op.importlib.util, "find_spec", lambda name: object())
    versions = {"mediapipe": "0.10.21"}
    monkeypatch.setattr(op.importlib.metadata, "version", lambda name: versions[name])
    protobuf = SimpleNamespace(__version__="4.25.9")
    monkeypatch.setitem(sys.modules, "google.protobuf", protobuf)
    assert op.detector_importable()
    versions["mediapipe"] = "0.10.30"
    assert not op.detector_importable()
    versions["mediapipe"], protobuf.__version__ = "0.10.21", "5.29.0"
    assert not op.detector_importable()


@pytest.mark.skipif(not (os.path.isfile(REAL_ZIP) and os.path.isfile(PHOTO)),
                    reason="the real companion needs POSTURE_COMPANION_ZIP=dist/posture_detector-*.zip "
                           "(make companion) and ../shared's photos")
def test_the_real_detector_through_the_companion(clean, posture, op, monkeypatch):
    monkeypatch.setattr(op, "detector_importable", lambda: False)
    install(REAL_ZIP)
    try:
        assert bpy.ops.posture.load_image(filepath=PHOTO) == {'FINISHED'}
        # the basketball player: MHP's labels' box grown by 25% per side
        assert bpy.ops.posture.detect_markers(person='BOX', box=(6, -54, 186, 313)) == {'FINISHED'}
        px = posture.posture_addon.scene.read_markers(clean.scene, require_all=False)
        assert not np.isnan(px).any()
        # MHP's pelvis label, within 6% of the box's height
        assert np.hypot(*(px[posture.core.body.JOINTS.index("pelvis")] - (119.6, 143.5))) < 0.06 * 367
    finally:
        uninstall()
