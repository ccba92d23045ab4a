"""Blender tests: bpy imported once per process, a temporary BLENDER_USER_RESOURCES,
factory settings between tests, the repository loaded as a package and registered.

Without bpy every test here is skipped (each module calls pytest.importorskip("bpy")).
"""

import os
import sys
import tempfile

import pytest

# before bpy is imported anywhere: installs and caches must not touch the home folder
_USER = tempfile.mkdtemp(prefix="posture-blender-user-")
os.environ.setdefault("BLENDER_USER_RESOURCES", _USER)
os.environ.setdefault("POSTURE_CACHE_DIR", os.path.join(_USER, "cache"))

try:
    import bpy  # noqa: F401
except ImportError:       # the test modules skip themselves
    bpy = None

sys.path.insert(0, os.path.dirname(__file__))


@pytest.fixture(scope="session")
def posture():
    """The repository root as the package `posture_dev`, registered with Blender."""
    import posture_bhelpers as h
    pkg = h.load_package()
    yield pkg
    # bpy 4.5 as a module hangs at interpreter exit while add-on classes are registered
    pkg.unregister()
    sys.modules.pop(h.NAME, None)


@pytest.fixture
def clean(posture):
    """An empty scene with factory settings (our registered classes survive it)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    posture.posture_addon.library.clear_cache()
    yield bpy.context
