"""Atomic file writing: a failed or interrupted run never leaves half a file (CONTRACT §6)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def save_atomic(path, writer) -> None:
    """Call writer(binary_file) on a temporary file beside `path`, then rename it into place."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            writer(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)       # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def write_atomic(path, text: str) -> None:
    save_atomic(path, lambda f: f.write(text.encode("utf-8")))
