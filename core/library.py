"""The posture library Omega (paper Sec. 2.1) and its file.

Each posture omega_i keeps its 14 joints (metres, Y up, pelvis at the origin,
root orientation B_i turned to +Z), from which its nine segment vectors V_ij
and lengths follow, plus the clip and frame it came from. The posture tables
(Sec. 2.2, core.tables) are kept beside the postures and updated with them.

File: one .npz, loaded with allow_pickle=False, written atomically:
    format_version  int            LIBRARY_FORMAT
    bins            int            M of the tables
    joints          (N, 14, 3) float32
    codes           (9, 8, N) uint8  the posture tables
    source_names    (S,) str       clip names
    source_index    (N,) int32     into source_names
    frame           (N,) int32
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

import numpy as np

from .bvh import iter_bvh_files, load_clip
from .body import GIRDLE_JOINTS, JOINT_INDEX as J, JOINTS, normalise_facing, segment_vectors
from .errors import BadInput
from .io import save_atomic
from .tables import DEFAULT_BINS, bin_codes

LIBRARY_FORMAT = 1
_FIELDS = ("format_version", "bins", "joints", "codes", "source_names", "source_index", "frame")


class PostureLibrary:
    """N postures with their posture tables. Postures can be added and removed."""

    def __init__(self, joints, source_names, source_index, frame, bins=DEFAULT_BINS, codes=None):
        self.joints = np.ascontiguousarray(joints, dtype=np.float32)
        self.source_names = [str(s) for s in source_names]
        self.source_index = np.asarray(source_index, dtype=np.int32)
        self.frame = np.asarray(frame, dtype=np.int32)
        self.bins = int(bins)
        self.codes = bin_codes(segment_vectors(self.joints), self.bins) if codes is None else codes
        self._derived = None

    # ------------------------------------------------------------ construction

    @classmethod
    def from_joints(cls, joints, source="", frame=None, bins=DEFAULT_BINS):
        """Postures from joint positions (N, 14, 3) in metres, Y up, any facing."""
        joints = np.asarray(joints, dtype=np.float64)
        n = len(joints)
        if isinstance(source, str):
            names, index = [source], np.zeros(n, dtype=np.int32)
        else:
            names, index = np.unique(np.asarray(source, dtype=str), return_inverse=True)
        frame = np.arange(n) if frame is None else np.asarray(frame)
        return cls(normalise_facing(joints), list(names), index, frame, bins)

    @classmethod
    def empty(cls, bins=DEFAULT_BINS):
        return cls(np.zeros((0, len(JOINTS), 3)), [], [], [], bins)

    def add(self, other: "PostureLibrary") -> None:
        """Append another library's postures: only their table codes are computed (Sec. 2.2)."""
        if other.bins != self.bins:
            other = PostureLibrary(other.joints, other.source_names, other.source_index, other.frame, self.bins)
        offset = len(self.source_names)
        self.joints = np.concatenate([self.joints, other.joints])
        self.source_names += other.source_names
        self.source_index = np.concatenate([self.source_index, other.source_index + offset]).astype(np.int32)
        self.frame = np.concatenate([self.frame, other.frame]).astype(np.int32)
        self.codes = np.concatenate([self.codes, other.codes], axis=2)
        self._derived = None

    def remove(self, indices) -> None:
        """Delete postures by number; the others keep their order (numbers shift down)."""
        keep = np.ones(len(self), dtype=bool)
        keep[np.asarray(indices, dtype=np.int64)] = False
        self.joints = self.joints[keep]
        self.source_index = self.source_index[keep]
        self.frame = self.frame[keep]
        self.codes = np.ascontiguousarray(self.codes[:, :, keep])
        self._derived = None

    # ------------------------------------------------------------ derived data

    def __len__(self) -> int:
        return len(self.joints)

    def _ensure_derived(self):
        if self._derived is None:
            v = segment_vectors(self.joints.astype(np.float64))
            lengths = np.linalg.norm(v, axis=-1)
            unit = v / np.where(lengths > 0, lengths, 1.0)[..., None]
            girdle = np.stack([self.joints[:, J[b]] - self.joints[:, J[a]] for a, b in GIRDLE_JOINTS], axis=1)
            # one array for the 2D fit (core.rerank): the girdle offsets, then the unit segment vectors
            basis = np.concatenate([girdle, unit], axis=1).astype(np.float32)
            self._derived = (basis, lengths.astype(np.float32))
        return self._derived

    @property
    def fit_basis(self) -> np.ndarray:
        """(N, 13, 3) float32: the 4 shoulder and hip offsets (GIRDLE_JOINTS order), then V_ij / |V_ij|."""
        return self._ensure_derived()[0]

    @property
    def unit_vectors(self) -> np.ndarray:
        """V_ij / |V_ij|, (N, 9, 3) float32."""
        return self._ensure_derived()[0][:, len(GIRDLE_JOINTS):]

    @property
    def segment_lengths(self) -> np.ndarray:
        """|V_ij|, (N, 9) float32."""
        return self._ensure_derived()[1]

    def source(self, i: int) -> str:
        return self.source_names[self.source_index[i]] if self.source_names else ""

    # ------------------------------------------------------------ file

    def save(self, path) -> None:
        def writer(f):
            np.savez(f, format_version=np.int64(LIBRARY_FORMAT), bins=np.int64(self.bins),
                     joints=self.joints, codes=self.codes,
                     source_names=np.array(self.source_names, dtype=str),
                     source_index=self.source_index, frame=self.frame)
        save_atomic(path, writer)


def _npz_problem(exc: ValueError) -> str:
    """What numpy's ValueError on loading an .npz means for the user."""
    return "holds pickled objects, which are never loaded" if "pickle" in str(exc) else f"corrupt ({exc})"


def load_library(path) -> PostureLibrary:
    """Read a library file; BadInput for anything that is not a sound library of this format."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise BadInput(path, f"cannot read the library ({exc.strerror or exc})") from None
    if not raw:
        raise BadInput(path, "the library file is empty")
    try:
        with np.load(io.BytesIO(raw), allow_pickle=False) as npz:
            missing = [k for k in _FIELDS if k not in npz.files]
            if missing:
                raise BadInput(path, f"not a posture library: lacks {', '.join(missing)}")
            data = {k: npz[k] for k in _FIELDS}
    except BadInput:
        raise
    except ValueError as exc:
        raise BadInput(path, f"not a posture library: {_npz_problem(exc)}") from None
    except (zipfile.BadZipFile, OSError, EOFError, KeyError) as exc:
        raise BadInput(path, f"not a posture library: corrupt or truncated ({exc.__class__.__name__})") from None

    version = int(data["format_version"])
    if version != LIBRARY_FORMAT:
        raise BadInput(path, f"library format version {version}, this program reads version {LIBRARY_FORMAT} "
                             f"(rebuild it with build-library)")
    joints, codes = data["joints"], data["codes"]
    n = len(joints)
    bins = int(data["bins"])
    if n == 0:
        raise BadInput(path, "the library holds no postures")
    if (joints.shape != (n, len(JOINTS), 3) or codes.shape != (9, 8, n) or codes.dtype != np.uint8
            or data["source_index"].shape != (n,) or data["frame"].shape != (n,)):
        raise BadInput(path, "not a posture library: arrays of inconsistent shapes")
    if not np.all(np.isfinite(joints)):
        raise BadInput(path, "not a posture library: joints hold NaN or infinity")
    if not 1 <= bins <= 255 or codes.min() < 1 or codes.max() > bins:
        raise BadInput(path, "not a posture library: table codes out of range")
    names = data["source_names"]
    if n and (data["source_index"].min() < 0 or data["source_index"].max() >= max(len(names), 1)):
        raise BadInput(path, "not a posture library: source index out of range")
    return PostureLibrary(joints, names.tolist(), data["source_index"], data["frame"], bins, codes)


# ---------------------------------------------------------------- building

def load_positions(path) -> PostureLibrary:
    """A posture-positions/1 file (CONTRACT §5): joints (N, 14, 3), optional source and frame."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as npz:
            if "joints" not in npz.files:
                raise BadInput(path, "posture-positions file lacks 'joints'")
            joints = np.asarray(npz["joints"], dtype=np.float64)
            source = npz["source"].astype(str) if "source" in npz.files else None
            frame = npz["frame"] if "frame" in npz.files else None
    except BadInput:
        raise
    except ValueError as exc:
        raise BadInput(path, _npz_problem(exc)) from None
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        raise BadInput(path, f"cannot read posture positions ({exc.__class__.__name__})") from None
    if joints.ndim != 3 or joints.shape[1:] != (len(JOINTS), 3):
        raise BadInput(path, f"joints must have shape N x 14 x 3, not {' x '.join(map(str, joints.shape))}")
    if not np.all(np.isfinite(joints)):
        raise BadInput(path, "joints hold NaN or infinity")
    n = len(joints)
    if source is not None and source.shape != (n,):
        raise BadInput(path, "source must hold one string per posture")
    if frame is not None and np.shape(frame) != (n,):
        raise BadInput(path, "frame must hold one integer per posture")
    return PostureLibrary.from_joints(joints, path.name if source is None else source, frame)


def build_library(paths, joint_map=None, step=1, unit=None, bins=DEFAULT_BINS) -> PostureLibrary:
    """A library from BVH files and folders and posture-positions/1 .npz files (every step-th frame)."""
    library = PostureLibrary.empty(bins)
    for path in paths:
        path = Path(path)
        if path.suffix.lower() == ".npz":
            library.add(load_positions(path))
            continue
        for bvh in iter_bvh_files([path]):
            clip = load_clip(bvh, joint_map=joint_map, unit=unit, step=step)
            library.add(PostureLibrary.from_joints(clip.joints, clip.source, clip.frames, bins))
    if len(library) == 0:
        raise BadInput(", ".join(map(str, paths)) or "library", "no postures found")
    return library
