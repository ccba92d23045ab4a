"""Build the Posture Detector companion extension for one platform (issue 11; README "The Posture Detector").

    .venv/bin/python tools/build_companion.py [--platform linux-x64] [--wheels DIR] [--output-dir dist]

Downloads the detector's pinned wheels (requirements-detect.txt, plus requirements.txt's numpy<2)
for the platform with `pip download --only-binary=:all: --no-deps` (pip's cache keeps them for the
next build), or takes them from --wheels DIR (tests, offline machines), unpacks them into the staging folder's
private site-packages/, writes the companion's blender_manifest.toml (no `wheels`: see
tools/companion_init.py, its __init__.py) and builds the zip with Blender's own extension tool
after validating it: dist/posture_detector-<version>-<platform>.zip. Prints the zip's path;
exit status 0 on success, 1 on failure.
"""

from __future__ import annotations

import argparse
import os
import platform as host
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
import zipfile

from build_extension import blender_ext_path, failed_step

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
ID, NAME = "posture_detector", "Posture Detector"
SITE = "site-packages"                  # a folder name no `import` can reach: a hyphen
INIT = os.path.join(HERE, "companion_init.py")

# Blender's platform -> pip's --platform tags and the wheel platform tags it accepts: these four are
# the platforms mediapipe 0.10.21 has wheels for. pip takes a macOS tag's older versions too (opencv
# 4.11's macOS wheels need macOS 13), but each manylinux one alone (mediapipe needs glibc 2.28, as
# Blender does).
PLATFORMS = {
    "linux-x64": (("manylinux_2_28_x86_64", "manylinux_2_27_x86_64", "manylinux_2_17_x86_64",
                   "manylinux2014_x86_64"), r"(many)?linux.*_x86_64"),
    "windows-x64": (("win_amd64",), r"win_amd64"),
    "macos-arm64": (("macosx_13_0_arm64",), r"macosx_.*_(arm64|universal2)"),
    "macos-x64": (("macosx_13_0_x86_64",), r"macosx_.*_(x86_64|universal2|intel)"),
}
# the wheels' licences (their METADATA), this extension's own code's first; FFmpeg inside OpenCV
# is LGPL, matplotlib's licence is PSF-based
LICENSES = ["GPL-3.0-or-later", "Apache-2.0", "BSD-3-Clause", "MIT", "MIT-CMU", "PSF-2.0",
            "LGPL-2.1-or-later"]


class BuildError(Exception):
    pass


def python_version() -> tuple:
    """The CPython the companion is for, from its __init__.py (one source)."""
    with open(INIT, encoding="utf-8") as f:
        found = re.search(r"^PYTHON = \((\d+), (\d+)\)", f.read(), re.M)
    return int(found[1]), int(found[2])


def host_platform() -> str | None:
    """This machine's Blender platform name, None where mediapipe 0.10.21 has no wheel."""
    system, machine = host.system(), host.machine().lower()
    return {("Linux", "x86_64"): "linux-x64", ("Windows", "amd64"): "windows-x64",
            ("Darwin", "arm64"): "macos-arm64", ("Darwin", "x86_64"): "macos-x64"}.get((system, machine))


def _normal(name: str) -> str:
    return re.sub(r"[-_.]+", "_", name).lower()


def requirements(root: str = ROOT) -> list[str]:
    """requirements-detect.txt's lines, and requirements.txt's numpy (mediapipe's numpy<2)."""
    def lines(name):
        with open(os.path.join(root, name), encoding="utf-8") as f:
            return [line.split("#")[0].strip() for line in f if line.split("#")[0].strip()]
    numpy = [r for r in lines("requirements.txt") if _normal(re.split(r"[<>=!~ ]", r)[0]) == "numpy"]
    return lines("requirements-detect.txt") + numpy


def _requirement(line: str) -> tuple[str, str | None]:
    """(normalised name, the pinned version or None)."""
    name, _, rest = re.match(r"([A-Za-z0-9_.\-]+)\s*(==\s*([^,;\s]+))?", line).groups()
    return _normal(name), rest


def _wheel_tags(filename: str) -> tuple[str, str, str]:
    """(normalised name, version, platform tag) of a wheel's file name (PEP 427)."""
    parts = filename[:-len(".whl")].split("-")
    if len(parts) not in (5, 6):
        raise BuildError(f"{filename}: not a wheel's file name")
    return _normal(parts[0]), parts[1], parts[-1]


def select_wheels(folder: str, platform: str, wanted: list[str]) -> list[str]:
    """One wheel in `folder` for each requirement, of its pinned version, built for the platform."""
    pattern = PLATFORMS[platform][1]
    found = {}
    for filename in sorted(os.listdir(folder)):
        if not filename.endswith(".whl"):
            continue
        name, version, tags = _wheel_tags(filename)
        if any(t == "any" or re.fullmatch(pattern, t) for t in tags.split(".")):
            found.setdefault(name, []).append((version, filename))
    chosen = []
    for line in wanted:
        name, pinned = _requirement(line)
        candidates = [f for v, f in found.get(name, []) if pinned is None or v == pinned]
        if len(candidates) != 1:
            raise BuildError(f"{folder}: {'no' if not candidates else 'more than one'} {platform} wheel "
                             f"for {line}")
        chosen.append(os.path.join(folder, candidates[0]))
    return chosen


def download(platform: str, folder: str, wanted: list[str]) -> list[str]:
    """pip download the pinned wheels for the platform into `folder`."""
    major, minor = python_version()
    command = [sys.executable, "-m", "pip", "download", "--quiet", "--only-binary=:all:", "--no-deps",
               *(f"--platform={tag}" for tag in PLATFORMS[platform][0]), "--python-version", f"{major}.{minor}",
               "--implementation", "cp", "--dest", folder, *wanted]
    print(" ".join(command[2:]), file=sys.stderr)
    if subprocess.run(command).returncode != 0:
        raise BuildError(f"pip download failed for {platform} (network?): or give --wheels DIR")
    return select_wheels(folder, platform, wanted)


def unpack(wheel: str, site: str):
    """Install a wheel by extracting it (PEP 427): its .data's purelib and platlib go beside the
    rest; its scripts, headers and data (a console script, fonttools' man page) are for a shell,
    not an import, and are left out. No file may come from two wheels."""
    with zipfile.ZipFile(wheel) as z:
        for info in z.infolist():
            top, _, rest = info.filename.partition("/")
            name = info.filename
            if top.endswith(".data"):
                kind, _, name = rest.partition("/")
                if kind not in ("purelib", "platlib"):
                    continue
            parts = name.split("/")
            if name.startswith("/") or ".." in parts or ":" in parts[0]:
                raise BuildError(f"{os.path.basename(wheel)}: unsafe path {info.filename}")
            target = os.path.join(site, *parts)
            if info.is_dir():
                os.makedirs(target, exist_ok=True)
                continue
            if os.path.exists(target):
                raise BuildError(f"{os.path.basename(wheel)}: {name} is already there from another wheel")
            os.makedirs(os.path.dirname(target), exist_ok=True)
            with z.open(info) as src, open(target, "wb") as dst:
                shutil.copyfileobj(src, dst)


def _toml(value) -> str:
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return '"' + str(value).replace("\\", "\\\\").replace('"', '\\"') + '"'


def manifest(platform: str, root: str = ROOT) -> str:
    """The companion's blender_manifest.toml: the main extension's version, one platform, no wheels."""
    with open(os.path.join(root, "blender_manifest.toml"), "rb") as f:
        main = tomllib.load(f)
    fields = {"schema_version": "1.0.0", "id": ID, "version": main["version"], "name": NAME,
              "tagline": "The 2D pose detector for Posture's Detect Markers",
              "maintainer": main["maintainer"], "type": "add-on", "tags": main.get("tags", []),
              "blender_version_min": main["blender_version_min"],
              "license": [f"SPDX:{x}" for x in LICENSES], "copyright": main["copyright"],
              "platforms": [platform]}
    lines = [f"{key} = {_toml(value)}" for key, value in fields.items()]
    return ("# Built by tools/build_companion.py. The detector's packages lie unpacked in site-packages/,\n"
            "# not in `wheels` (which Blender shares among all extensions): see __init__.py.\n"
            + "\n".join(lines) + "\n\n[build]\n"
            # Blender's default would leave out dot-files: macOS wheels keep their libraries in .dylibs/
            + 'paths_exclude_pattern = ["__pycache__/", "*.pyc"]\n')


def stage(platform: str, wheels: list[str], folder: str, root: str = ROOT) -> str:
    """The companion's files in `folder` (created): manifest, __init__.py and the unpacked wheels."""
    os.makedirs(os.path.join(folder, SITE))
    for wheel in wheels:
        unpack(wheel, os.path.join(folder, SITE))
    with open(os.path.join(folder, "blender_manifest.toml"), "w", encoding="utf-8") as f:
        f.write(manifest(platform, root))
    shutil.copyfile(INIT, os.path.join(folder, "__init__.py"))
    return folder


def zip_name(platform: str, root: str = ROOT) -> str:
    """Blender's name for a platform's build: <id>-<version>-<platform with _>.zip."""
    with open(os.path.join(root, "blender_manifest.toml"), "rb") as f:
        version = tomllib.load(f)["version"]
    return f"{ID}-{version}-{platform.replace('-', '_')}.zip"


def package(folder: str, target: str, validate: bool = True):
    """Blender's validate and build of a staged companion into the zip `target`."""
    tool = blender_ext_path()
    if validate:
        subprocess.run([sys.executable, tool, "validate", folder], check=True)
    if os.path.exists(target):
        os.remove(target)
    subprocess.run([sys.executable, tool, "build", "--source-dir", folder, "--output-filepath", target],
                   check=True, stdout=subprocess.DEVNULL)


def build(platform: str, output_dir: str, wheels_dir: str | None = None, root: str = ROOT) -> str:
    if platform not in PLATFORMS:
        raise BuildError(f"no mediapipe 0.10.21 wheels for {platform}: one of {', '.join(PLATFORMS)}")
    wanted = requirements(root)
    os.makedirs(output_dir, exist_ok=True)
    target = os.path.join(os.path.abspath(output_dir), zip_name(platform, root))
    with tempfile.TemporaryDirectory(prefix="posture-companion-") as tmp:
        wheels = (download(platform, os.path.join(tmp, "wheels"), wanted) if wheels_dir is None else
                  select_wheels(wheels_dir, platform, wanted))
        package(stage(platform, wheels, os.path.join(tmp, ID), root), target)
    return target


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--platform", default=host_platform(), choices=sorted(PLATFORMS),
                        help="Blender's platform name (default: this machine's)")
    parser.add_argument("--wheels", metavar="DIR", help="take the wheels from DIR instead of downloading them")
    parser.add_argument("--output-dir", default=os.path.join(ROOT, "dist"))
    args = parser.parse_args(argv)
    if args.platform is None:
        parser.error("this machine has no mediapipe 0.10.21 wheels: give --platform")
    try:
        print(build(args.platform, args.output_dir, args.wheels))
    except BuildError as exc:
        print(f"build_companion: {exc}", file=sys.stderr)
        return 1
    except subprocess.CalledProcessError as exc:
        return failed_step("build_companion", exc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
