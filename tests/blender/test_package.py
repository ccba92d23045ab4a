"""Packaging: the zip built with Blender's extension tool is clean and installs headless."""

import os
import subprocess
import sys
import zipfile

import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402

HERE = os.path.dirname(__file__)


@pytest.fixture(scope="module")
def built_zip(tmp_path_factory):
    sys.path.insert(0, os.path.join(h.ROOT, "tools"))
    import build_extension
    out = tmp_path_factory.mktemp("dist")
    return build_extension.build(str(out))


def test_zip_contents(built_zip):
    names = zipfile.ZipFile(built_zip).namelist()
    assert "blender_manifest.toml" in names and "__init__.py" in names
    assert "posture_addon/__init__.py" in names and "core/reconstruct.py" in names
    assert "posture_addon/operators/reconstruct.py" in names
    banned = ("tests/", "sample_scenes/", "benchmarks/", ".ci/", ".venv", "dist/", "__pycache__",
              ".pytest_cache", ".hypothesis", "tools/", ".git", "Makefile", "pyproject.toml", ".whl")
    bad = [n for n in names if any(b in n for b in banned)]
    assert not bad, bad
    assert sum(zipfile.ZipFile(built_zip).getinfo(n).file_size for n in names) < 2_000_000


def test_install_enable_disable_uninstall(built_zip, tmp_path):
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"))
    proc = subprocess.run([sys.executable, os.path.join(HERE, "install_check.py"), built_zip],
                          env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "OK" in proc.stdout
