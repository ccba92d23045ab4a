"""The evaluation splits of the benchmark issue, as lists of BVH files under a mocap folder.

The mocap data itself is never copied here: pass its folder (../shared/data/mocap).
"""

from __future__ import annotations

from pathlib import Path

WALK_TEST_OTHERS = ("002_01", "003_01", "005_01", "006_01")
CROSS_SAME_TRIALS = ("001_01", "002_01", "005_06")   # the cgspeed clips' trials on the CC rig


def _cc(root: Path, pattern: str) -> list[Path]:
    return sorted((root / "cmu_iclone_cc").glob(pattern))


def split(name: str, root) -> tuple[list[Path], list[Path]]:
    """(library files, test files) of split WALK, VARIED, DEV or CROSS (the library at step 2)."""
    root = Path(root)
    if name == "WALK":
        library = [root / "cmu_iclone_cc" / f"007_{i:02d}.bvh" for i in range(1, 12)]
        test = [root / "cmu_iclone_cc" / "007_12.bvh"] + [root / "cmu_iclone_cc" / f"{c}.bvh" for c in WALK_TEST_OTHERS]
    elif name == "VARIED":
        library = [p for s in ("001", "002", "005") for p in _cc(root, f"{s}_*.bvh") if p.stem != "002_01"]
        test = [p for s in ("006", "007") for p in _cc(root, f"{s}_*.bvh")] + [root / "cmu_cgspeed" / "02_01.bvh"]
    elif name == "DEV":
        # for choosing parameters: never a test clip of WALK or VARIED (subjects 6 and 7, 02_01, and
        # the walks 003_01 and 005_01)
        library = [p for s in ("001", "002") for p in _cc(root, f"{s}_*.bvh") if p.stem != "002_01"]
        test = [p for p in _cc(root, "003_*.bvh") + _cc(root, "005_*.bvh") if p.stem not in WALK_TEST_OTHERS]
    elif name == "CROSS":
        # CONTRACT §7.1: a library from one skeleton, a person from another
        library = [p for p in _cc(root, "*.bvh") if p.stem not in CROSS_SAME_TRIALS]
        test = sorted((root / "cmu_cgspeed").glob("*.bvh"))
    else:
        raise ValueError(f"unknown split {name!r} (WALK, VARIED, DEV or CROSS)")
    missing = [p for p in library + test if not p.exists()]
    if missing:
        raise FileNotFoundError(f"{missing[0]} not found: pass the mocap folder (../shared/data/mocap)")
    return library, test
