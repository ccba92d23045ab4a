"""The Posture Detector companion's build (tools/build_companion.py), from tiny fake wheels (no
network): the staging layout, the manifest (Blender's own validator), every wheel's files in the
private site-packages/, nothing in the manifest's `wheels`, and the zip Blender's builder makes."""

import importlib.util
import os
import subprocess
import sys
import tomllib
import zipfile

import pytest

from tests import fake_wheels

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import build_companion as bc  # noqa: E402

needs_bpy = pytest.mark.skipif(importlib.util.find_spec("bpy") is None,
                               reason="Blender's extension tool comes with bpy (make setup)")
# a wheel's data that is not for an import, and one that is (PEP 427's .data folders); a macOS
# wheel's libraries in a dot-folder
EXTRA = {"fonttools": {"fonttools-4.69.1.data/data/share/man/man1/ttx.1": "a man page\n",
                       "fonttools-4.69.1.data/scripts/ttx": "#!python\n",
                       "fonttools-4.69.1.data/purelib/fontTools_extra.py": "X = 1\n"},
         "pillow": {"pillow/.dylibs/libz.1.dylib": "a library\n"}}


@pytest.fixture(scope="module")
def wheels(tmp_path_factory):
    folder = tmp_path_factory.mktemp("wheels")
    fake_wheels.make_set(folder, bc.requirements(), EXTRA)
    return str(folder)


def test_the_set_is_the_pinned_detector_plus_numpy_below_2():
    names = [bc._requirement(r)[0] for r in bc.requirements()]
    assert names[0] == "mediapipe" and "protobuf" in names and "opencv_python_headless" in names
    assert names[-1] == "numpy" and "<2" in bc.requirements()[-1]
    assert len(set(names)) == len(names)


def test_staging_layout(wheels, tmp_path):
    folder = bc.stage("linux-x64", bc.select_wheels(wheels, "linux-x64", bc.requirements()),
                      str(tmp_path / bc.ID))
    assert sorted(os.listdir(folder)) == ["__init__.py", "blender_manifest.toml", bc.SITE]
    site = os.path.join(folder, bc.SITE)
    for line in bc.requirements():
        name, pinned = bc._requirement(line)
        assert any(d.lower().startswith(f"{name}-") and d.endswith(".dist-info") for d in os.listdir(site)), name
        if name != "numpy":
            with open(os.path.join(site, name, "__init__.py")) as f:
                assert "FAKE" in f.read()
    assert os.path.isfile(os.path.join(site, "fontTools_extra.py"))           # .data/purelib: installed
    left = [os.path.relpath(os.path.join(d, f), site) for d, _, fs in os.walk(site) for f in fs]
    assert not [p for p in left if ".data" in p or p.endswith(".whl") or "ttx" in p], left
    with open(os.path.join(folder, "blender_manifest.toml"), "rb") as f:
        manifest = tomllib.load(f)
    with open(os.path.join(ROOT, "blender_manifest.toml"), "rb") as f:
        main = tomllib.load(f)
    assert manifest["id"] == "posture_detector" and manifest["version"] == main["version"]
    assert manifest["platforms"] == ["linux-x64"] and "wheels" not in manifest
    assert {"SPDX:Apache-2.0", "SPDX:BSD-3-Clause", "SPDX:MIT"} <= set(manifest["license"])
    assert not any(p.startswith(".") for p in manifest["build"]["paths_exclude_pattern"])  # macOS .dylibs/
    spec = importlib.util.spec_from_file_location("companion_under_test", os.path.join(folder, "__init__.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.site_packages() == site and module.PYTHON == bc.python_version()


def test_wheels_picked_by_pin_and_platform(wheels, tmp_path):
    fake_wheels.make_wheel(wheels, "protobuf", "5.29.0", {"google/protobuf/__init__.py": ""})  # not the pin
    chosen = bc.select_wheels(wheels, "windows-x64", bc.requirements())
    assert [os.path.basename(w) for w in chosen if "protobuf" in w] == ["protobuf-4.25.9-py3-none-any.whl"]
    os.rename(os.path.join(wheels, "mediapipe-0.10.21-py3-none-any.whl"),
              os.path.join(wheels, "mediapipe-0.10.21-cp311-cp311-win_amd64.whl"))
    try:
        assert any("win_amd64" in w for w in bc.select_wheels(wheels, "windows-x64", bc.requirements()))
        with pytest.raises(bc.BuildError, match="no linux-x64 wheel for mediapipe==0.10.21"):
            bc.select_wheels(wheels, "linux-x64", bc.requirements())
    finally:
        os.rename(os.path.join(wheels, "mediapipe-0.10.21-cp311-cp311-win_amd64.whl"),
                  os.path.join(wheels, "mediapipe-0.10.21-py3-none-any.whl"))
    os.remove(os.path.join(wheels, "protobuf-5.29.0-py3-none-any.whl"))


def test_a_file_from_two_wheels_is_refused(tmp_path):
    a = fake_wheels.make_wheel(str(tmp_path), "one", "1.0", {"shared/x.py": ""})
    b = fake_wheels.make_wheel(str(tmp_path), "two", "1.0", {"shared/x.py": ""})
    bc.unpack(a, str(tmp_path / "site"))
    with pytest.raises(bc.BuildError, match="shared/x.py is already there"):
        bc.unpack(b, str(tmp_path / "site"))


@needs_bpy
def test_validated_and_built_by_blenders_tool(wheels, tmp_path):
    out = tmp_path / "dist"
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "build_companion.py"), "--platform",
                           "macos-arm64", "--wheels", wheels, "--output-dir", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    target = proc.stdout.strip().splitlines()[-1]
    assert os.path.basename(target) == bc.zip_name("macos-arm64") and target.endswith("-macos_arm64.zip")
    names = zipfile.ZipFile(target).namelist()
    assert "blender_manifest.toml" in names and "__init__.py" in names
    assert f"{bc.SITE}/mediapipe/__init__.py" in names and f"{bc.SITE}/numpy-1.26.4.dist-info/METADATA" in names
    assert f"{bc.SITE}/pillow/.dylibs/libz.1.dylib" in names
    assert not [n for n in names if n.startswith("wheels/") or n.endswith(".whl")]
    # Blender's validator on the zip too, as Install from Disk reads it
    assert subprocess.run([sys.executable, bc.blender_ext_path(), "validate", target],
                          capture_output=True).returncode == 0


def test_no_wheels_for_a_platform_is_one_line(tmp_path):
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "build_companion.py"), "--platform",
                           "linux-x64", "--wheels", str(tmp_path), "--output-dir", str(tmp_path / "dist")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1
    assert proc.stderr.strip().count("\n") == 0 and "no linux-x64 wheel for mediapipe==0.10.21" in proc.stderr
