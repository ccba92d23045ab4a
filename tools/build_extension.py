"""Build the Posture extension zip with Blender's own extension tool (GUIDE.md).

    .venv/bin/python tools/build_extension.py [--output-dir dist] [--no-validate]

Finds blender_ext.py inside the installed bpy (no Blender binary needed), runs
`validate` on the repository root, then `build --source-dir . --output-dir DIST`.
The manifest's [build] paths_exclude_pattern keeps tests, samples, benchmarks,
CI, .venv*, dist and caches out of the zip. Prints the zip's path; exit status 0
on success, 1 on failure.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tomllib

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def blender_ext_path() -> str:
    """blender_ext.py of the bpy in this interpreter (asked in a child process: importing bpy is heavy)."""
    code = ("import bpy, os; print(os.path.join(bpy.utils.system_resource('SCRIPTS'), "
            "'addons_core', 'bl_pkg', 'cli', 'blender_ext.py'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    path = out.stdout.strip().splitlines()[-1] if out.stdout.strip() else ""
    if out.returncode != 0 or not os.path.isfile(path):
        raise SystemExit(f"build_extension: cannot find Blender's blender_ext.py (is bpy installed?)\n{out.stderr}")
    return path


def zip_name(root: str = ROOT) -> str:
    with open(os.path.join(root, "blender_manifest.toml"), "rb") as f:
        manifest = tomllib.load(f)
    return f"{manifest['id']}-{manifest['version']}.zip"


def build(output_dir: str, validate: bool = True, root: str = ROOT) -> str:
    tool = blender_ext_path()
    os.makedirs(output_dir, exist_ok=True)
    if validate:
        subprocess.run([sys.executable, tool, "validate", root], check=True)
    target = os.path.join(os.path.abspath(output_dir), zip_name(root))
    if os.path.exists(target):
        os.remove(target)
    subprocess.run([sys.executable, tool, "build", "--source-dir", root,
                    "--output-filepath", target], check=True)
    return target


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output-dir", default=os.path.join(ROOT, "dist"))
    parser.add_argument("--no-validate", action="store_true")
    args = parser.parse_args(argv)
    try:
        print(build(args.output_dir, validate=not args.no_validate))
    except subprocess.CalledProcessError as exc:
        return failed_step("build_extension", exc)
    return 0


def failed_step(tool: str, exc: subprocess.CalledProcessError) -> int:
    """One line for a build step (Blender's builder, pip) that failed; the exit status 1."""
    print(f"{tool}: {' '.join(map(str, exc.cmd[:3]))} failed with status {exc.returncode}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
