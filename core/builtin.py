"""The built-in posture library: synthesised by core.synthesis, cached on disk.

It is not committed (it is a few megabytes and fully determined by the
synthesiser and its seed); `make setup` builds it, and any first use builds
it where it is missing. Cache folder: the argument, else $POSTURE_CACHE_DIR,
else ~/.cache/posture. Inside Blender the add-on passes the extension's user
folder.
"""

from __future__ import annotations

import os
from pathlib import Path

from .errors import BadInput
from .library import PostureLibrary, load_library

SEED = 0
VERSION = 4          # bump when the synthesiser changes, so old caches are rebuilt


def default_cache_dir() -> Path:
    env = os.environ.get("POSTURE_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "posture"


def builtin_path(cache_dir=None) -> Path:
    return Path(cache_dir or default_cache_dir()) / f"builtin-v{VERSION}-seed{SEED}.npz"


def build_builtin_library() -> PostureLibrary:
    from .synthesis import synthesize  # only needed when (re)building

    postures = synthesize(seed=SEED)
    return PostureLibrary.from_joints(postures.joints, [f"builtin:{f}" for f in postures.family])


def load_builtin_library(cache_dir=None, rebuild: bool = False) -> PostureLibrary:
    path = builtin_path(cache_dir)
    if path.exists() and not rebuild:
        try:
            return load_library(path)
        except BadInput:
            pass  # a stale or damaged cache: build it again
    library = build_builtin_library()
    path.parent.mkdir(parents=True, exist_ok=True)
    library.save(path)
    return library
