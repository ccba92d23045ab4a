"""Output files: checked before the work, written atomically after it (CONTRACT §6).

A failed or interrupted run never leaves half a file, and never replaces what it must not:
an input of the same run, a folder, a FIFO or a device. A symlink is written through, so
the link stays and its target gets the new content.
"""

from __future__ import annotations

import errno
import os
import re
import stat
import tempfile
from pathlib import Path

from .errors import BadInput

# Temporaries carry their writer's process id, so a later run can tell a killed writer's
# leftover (removed) from a concurrent writer's file in progress (kept).
_TEMP = re.compile(r"^\.(?P<name>.+)\.posture-(?P<pid>\d+)-[^.]+\.tmp$")


def _target(path) -> Path:
    """Where writing `path` lands: through symlinks to their target."""
    return Path(os.path.realpath(path))


def check_output(path, inputs=()) -> Path:
    """BadInput unless `path` can take a new regular file without clobbering anything.

    Refused: an input of this run (after resolving symlinks), an existing path that is not a
    regular file (a folder, a FIFO, a device, a dangling symlink's odd target), a missing or
    read-only folder. Returns the path that will be replaced.
    """
    target = _target(path)
    if any(target == _target(p) for p in inputs):
        raise BadInput(path, "is also an input of this run: refusing to overwrite it")
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise BadInput(path, f"cannot write here ({exc.strerror})") from None
    if mode is not None and not stat.S_ISREG(mode):
        kind = "a folder" if stat.S_ISDIR(mode) else "not a regular file"
        raise BadInput(path, f"is {kind}: give the path of a file to write")
    folder = target.parent
    if not folder.is_dir():
        raise BadInput(path, f"the folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise BadInput(path, f"the folder {str(folder)!r} is not writable")
    return target


def _writer_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _remove_leftovers(target: Path) -> None:
    """Delete temporaries of `target` left by writers that were killed (their process is gone)."""
    try:
        names = os.listdir(target.parent)
    except OSError:
        return
    for name in names:
        m = _TEMP.match(name)
        if m and m["name"] == target.name and int(m["pid"]) != os.getpid() and not _writer_alive(int(m["pid"])):
            try:
                os.unlink(target.parent / name)
            except OSError:
                pass


def save_atomic(path, writer, inputs=()) -> None:
    """Call writer(binary_file) on a temporary file beside the target, then rename it into place.

    OS failures the user can fix (a full disk, a read-only folder) are BadInput naming `path`.
    """
    target = check_output(path, inputs)
    _remove_leftovers(target)
    try:
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.posture-{os.getpid()}-",
                                   suffix=".tmp")
    except OSError as exc:
        raise BadInput(path, f"cannot write here ({exc.strerror})") from None
    try:
        with os.fdopen(fd, "wb") as f:
            writer(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)       # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, target)
    except BaseException as exc:
        os.unlink(tmp)
        if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EACCES, errno.EROFS,
                                                       errno.EPERM, errno.EFBIG):
            raise BadInput(path, f"cannot write the file ({exc.strerror})") from None
        raise


def write_atomic(path, text: str, inputs=()) -> None:
    save_atomic(path, lambda f: f.write(text.encode("utf-8")), inputs)
