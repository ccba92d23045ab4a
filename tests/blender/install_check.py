"""Run in a child process by test_package.py: install the built zip, enable, disable, uninstall.

    python install_check.py ZIP        (BLENDER_USER_RESOURCES must point to a temporary folder)
Prints one line "OK ..." on success; any failure raises (non-zero exit).
"""

import os
import sys

import bpy

zip_path = sys.argv[1]
assert os.environ.get("BLENDER_USER_RESOURCES"), "refusing to install into the real user folder"
module = "bl_ext.user_default.posture"

bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default", enable_on_install=True)
import addon_utils  # noqa: E402,F811
assert module in {a.module for a in bpy.context.preferences.addons}, "not enabled after install"
assert hasattr(bpy.types, "POSTURE_PT_main"), "panel not registered"
assert hasattr(bpy.types.Scene, "posture") and hasattr(bpy.ops.posture, "reconstruct")
installed = os.path.join(bpy.utils.user_resource('EXTENSIONS'), "user_default", "posture")
assert os.path.isfile(os.path.join(installed, "posture_addon", "__init__.py"))
assert os.path.isfile(os.path.join(installed, "core", "reconstruct.py"))
# the add-on works from the installed copy: the mannequin and its mapping
bpy.ops.posture.create_mannequin()
assert bpy.context.scene.posture.armature is not None

addon_utils.disable(module, default_set=True)
assert not hasattr(bpy.types, "POSTURE_PT_main"), "panel still registered after disable"
addon_utils.enable(module, default_set=True)
assert hasattr(bpy.types, "POSTURE_PT_main"), "panel not registered after re-enable"

repo_index = [r.module for r in bpy.context.preferences.extensions.repos].index("user_default")
bpy.ops.extensions.package_uninstall(repo_index=repo_index, pkg_id="posture")
assert not os.path.exists(installed), "files left after uninstall"
assert not hasattr(bpy.types, "POSTURE_PT_main"), "panel still registered after uninstall"
print("OK", bpy.app.version_string)
sys.stdout.flush()
