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
import tokenize
import zipfile
from pathlib import Path

import numpy as np

from .bvh import iter_bvh_files, load_clip
from .body import GIRDLE_JOINTS, JOINT_INDEX as J, JOINTS, SEGMENT_NAMES as _SEGMENT_NAMES, normalise_facing, \
    segment_vectors
from .errors import BadInput
from .io import save_atomic
from .tables import DEFAULT_BINS, bin_codes

LIBRARY_FORMAT = 1
_FIELDS = ("format_version", "bins", "joints", "codes", "source_names", "source_index", "frame")
BUILTIN = "builtin"          # the name that selects the built-in library (CONTRACT §6)
# An .npz's members declare their sizes: more than this many times the file (np.savez stores
# uncompressed; compressed float data shrinks a few times at most) is a zip bomb, not data.
_MAX_EXPANSION = 64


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

    def save(self, path, inputs=()) -> None:
        def writer(f):
            np.savez(f, format_version=np.int64(LIBRARY_FORMAT), bins=np.int64(self.bins),
                     joints=self.joints, codes=self.codes,
                     source_names=np.array(self.source_names, dtype=str),
                     source_index=self.source_index, frame=self.frame)
        save_atomic(path, writer, inputs)


def _npz_problem(exc: ValueError) -> str:
    """What numpy's ValueError on loading an .npz means for the user."""
    return "holds pickled objects, which are never loaded" if "pickle" in str(exc) else f"corrupt ({exc})"


def _read_npz(path, what: str, fields=None) -> dict:
    """The arrays of an .npz file (allow_pickle=False), after checking what its members declare:
    a regular file, a real .npz (not an .npy renamed), no member that would expand past reason."""
    path = Path(path)
    try:
        if not path.is_file():
            raise BadInput(path, "no such file" if not path.exists() else f"not a regular file: cannot read {what}")
        raw = path.read_bytes()
    except OSError as exc:
        raise BadInput(path, f"cannot read {what} ({exc.strerror or exc})") from None
    if not raw:
        raise BadInput(path, f"the file is empty: not {what}")
    try:
        with zipfile.ZipFile(io.BytesIO(raw)) as z:
            declared = sum(info.file_size for info in z.infolist())
    except (zipfile.BadZipFile, OSError, EOFError, ValueError):
        raise BadInput(path, f"not {what}: not an .npz archive (corrupt, truncated, or another format)") from None
    if declared > _MAX_EXPANSION * len(raw) + 2**20:
        raise BadInput(path, f"not {what}: its members declare {declared / 1e9:.1f} GB in a "
                             f"{len(raw) / 1e6:.1f} MB file")
    try:
        with np.load(io.BytesIO(raw), allow_pickle=False) as npz:
            missing = [k for k in fields or () if k not in npz.files]
            if missing:
                raise BadInput(path, f"not {what}: lacks {', '.join(missing)}")
            return {k: npz[k] for k in (fields or npz.files)}
    except BadInput:
        raise
    except ValueError as exc:
        raise BadInput(path, f"not {what}: {_npz_problem(exc)}") from None
    except (zipfile.BadZipFile, OSError, EOFError, KeyError, SyntaxError, tokenize.TokenError) as exc:
        # a damaged member header: numpy parses it as a Python literal
        raise BadInput(path, f"not {what}: corrupt or truncated ({exc.__class__.__name__})") from None


def _integer(array, path, name) -> int:
    if array.shape != () or array.dtype.kind not in "iu":
        raise BadInput(path, f"not a posture library: {name} must be one integer")
    return int(array)


def load_library(path) -> PostureLibrary:
    """Read a library file; BadInput for anything that is not a sound library of this format."""
    path = Path(path)
    data = _read_npz(path, "a posture library", _FIELDS)
    version = _integer(data["format_version"], path, "format_version")
    if version != LIBRARY_FORMAT:
        raise BadInput(path, f"library format version {version}, this program reads version {LIBRARY_FORMAT} "
                             f"(rebuild it with build-library)")
    joints, codes = data["joints"], data["codes"]
    n = len(joints) if joints.ndim else 0
    bins = _integer(data["bins"], path, "bins")
    if n == 0:
        raise BadInput(path, "the library holds no postures")
    if (joints.shape != (n, len(JOINTS), 3) or joints.dtype.kind != "f" or codes.shape != (9, 8, n)
            or codes.dtype != np.uint8 or data["source_index"].shape != (n,) or data["frame"].shape != (n,)):
        raise BadInput(path, "not a posture library: arrays of inconsistent shapes or types")
    if data["source_index"].dtype.kind not in "iu" or data["frame"].dtype.kind not in "iu":
        raise BadInput(path, "not a posture library: source_index and frame must be integers")
    if data["source_names"].dtype.kind != "U" or data["source_names"].ndim != 1:
        raise BadInput(path, "not a posture library: source_names must be strings")
    if not np.all(np.isfinite(joints)):
        raise BadInput(path, "not a posture library: joints hold NaN or infinity")
    if not 1 <= bins <= 255 or codes.min() < 1 or codes.max() > bins:
        raise BadInput(path, "not a posture library: table codes out of range")
    names = data["source_names"]
    if data["source_index"].min() < 0 or data["source_index"].max() >= max(len(names), 1):
        raise BadInput(path, "not a posture library: source index out of range")
    library = PostureLibrary(joints, names.tolist(), data["source_index"], data["frame"], bins, codes)
    check_postures(library, path)
    return library


def check_postures(library: PostureLibrary, where) -> None:
    """BadInput naming the first posture with a segment of no length (a degenerate skeleton: a
    bad unit, a map sending joints to one bone) or joints beyond float32: nothing to reconstruct
    from, and its tables would be noise. Every posture is kept, so none is silently dropped."""
    lengths = library.segment_lengths
    size = lengths.max(axis=1) if len(library) else lengths
    bad = ~np.isfinite(lengths).all(axis=1) | (lengths.min(axis=1) <= 1e-6 * size) | (size < 1e-12)
    if bad.any():
        i = int(np.argmax(bad))
        segment = _SEGMENT_NAMES[int(np.argmin(lengths[i]))]
        clip = f"clip {library.source(i)}, " if library.source(i) else ""
        raise BadInput(where, f"posture {i} ({clip}frame {int(library.frame[i])}) is degenerate: its {segment} "
                              "has no length (check the unit and the joint map)")


# ---------------------------------------------------------------- building

def load_positions(path) -> PostureLibrary:
    """A posture-positions/1 file (CONTRACT §5): joints (N, 14, 3), optional source and frame."""
    path = Path(path)
    data = _read_npz(path, "a posture-positions file")
    if "joints" not in data:
        raise BadInput(path, "posture-positions file lacks 'joints'")
    joints, source, frame = data["joints"], data.get("source"), data.get("frame")
    if joints.ndim != 3 or joints.shape[1:] != (len(JOINTS), 3) or joints.dtype.kind not in "iuf":
        raise BadInput(path, f"joints must be numbers of shape N x 14 x 3, not {joints.dtype} "
                             f"{' x '.join(map(str, joints.shape))}")
    joints = joints.astype(np.float64)
    if not np.all(np.isfinite(joints)):
        raise BadInput(path, "joints hold NaN or infinity")
    n = len(joints)
    if source is not None and (source.shape != (n,) or source.dtype.kind not in "US"):
        raise BadInput(path, "source must hold one string per posture")
    if frame is not None and (np.shape(frame) != (n,) or frame.dtype.kind not in "iu"):
        raise BadInput(path, "frame must hold one integer per posture")
    library = PostureLibrary.from_joints(joints, path.name if source is None else source.astype(str), frame)
    check_postures(library, path)
    return library


def build_library(paths, joint_map=None, step=1, unit=None, bins=DEFAULT_BINS, progress=None) -> PostureLibrary:
    """A library from BVH files and folders and posture-positions/1 .npz files (every step-th frame).

    progress(done, total, name), if given, is called after each file.
    """
    files = []
    for path in map(Path, paths):
        files += [path] if path.suffix.lower() == ".npz" else iter_bvh_files([path])
    library = PostureLibrary.empty(bins)
    for n, path in enumerate(files, start=1):
        if path.suffix.lower() == ".npz":
            library.add(load_positions(path))
        else:
            clip = load_clip(path, joint_map=joint_map, unit=unit, step=step)
            part = PostureLibrary.from_joints(clip.joints, clip.source, clip.frames, bins)
            check_postures(part, path)
            library.add(part)
        if progress:
            progress(n, len(files), path.name)
    if len(library) == 0:
        raise BadInput(", ".join(map(str, paths)) or "library", "no postures found")
    return library


def is_library_file(path) -> bool:
    """A library file holds format_version; a posture-positions/1 file does not."""
    try:
        with zipfile.ZipFile(path) as z:
            return "format_version.npy" in z.namelist()
    except (OSError, zipfile.BadZipFile):
        return True  # let load_library say what is wrong with it


def open_library(sources, joint_map=None, step=1, unit=None, allow_build=True, progress=None,
                 cache_dir=None) -> PostureLibrary:
    """The one way to a library, for the command line and the add-on: `builtin`, a library file,
    or (allow_build) BVH files, folders and posture-positions/1 files to build one from."""
    sources = list(map(str, sources))
    if sources == [BUILTIN]:
        from .builtin import load_builtin_library
        return load_builtin_library(cache_dir)
    if len(sources) == 1 and Path(sources[0]).suffix.lower() == ".npz" and is_library_file(sources[0]):
        return load_library(sources[0])
    if not allow_build:
        raise BadInput(sources[0] if sources else "library", "not a posture library file (build one with build-library)")
    return build_library(sources, joint_map=joint_map, step=step, unit=unit, progress=progress)
