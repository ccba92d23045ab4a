"""Tiny stand-ins for the detector's wheels, for the companion's build tests (CI has no network): one
py3-none-any wheel per requirement of the companion's set, each a package of its own holding a
marker file, plus the files given for it. numpy's holds only its metadata, so that a child process
running from the unpacked folder still imports the interpreter's real numpy (core needs it)."""

import os
import re
import zipfile


def module_name(name: str) -> str:
    return re.sub(r"[-_.]+", "_", name).lower()


def make_wheel(folder, name, version, files: dict) -> str:
    """A wheel {name}-{version}-py3-none-any.whl in `folder` with `files` ({path: text}) and its dist-info."""
    dist = f"{module_name(name)}-{version}"
    files = dict(files)
    files[f"{dist}.dist-info/METADATA"] = f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n"
    files[f"{dist}.dist-info/WHEEL"] = "Wheel-Version: 1.0\nRoot-Is-Purelib: true\nTag: py3-none-any\n"
    files[f"{dist}.dist-info/RECORD"] = "".join(f"{p},,\n" for p in files) + f"{dist}.dist-info/RECORD,,\n"
    path = os.path.join(folder, f"{dist}-py3-none-any.whl")
    with zipfile.ZipFile(path, "w") as z:
        for inner, text in files.items():
            z.writestr(inner, text)
    return path


def make_set(folder, requirements, extra=None) -> list:
    """One fake wheel for each requirement line (a pinned version, else a made-up one inside the
    range); `extra`: {requirement name: {path: text}} added to that wheel. Returns the wheels' paths."""
    os.makedirs(folder, exist_ok=True)
    paths = []
    for line in requirements:
        name, pinned = re.match(r"([A-Za-z0-9_.\-]+)\s*(?:==\s*(\S+))?", line).groups()
        version = pinned or {"numpy": "1.26.4"}.get(name, "99.0")
        files = {} if name == "numpy" else {f"{module_name(name)}/__init__.py": f"FAKE = {name!r}\n"}
        files.update((extra or {}).get(name, {}))
        paths.append(make_wheel(folder, name, version, files))
    return paths
