"""The sequence protocol (CONTRACT §7.2) on real motion capture: sequence mode beside per-frame mode.

    .venv/bin/python benchmarks/sequence.py ../shared/data/mocap [--split WALK VARIED] [--seeds 0]
                                            [--clips cmu_iclone_cc/007_12 ...] [--modes sequence per-frame]
                                            [--frames N]

Every test clip of the splits named (benchmarks/splits.py; a clip in two splits once), or the clips
named by --clips (folder/stem under the mocap folder), each one shot at 30 fps seen by one panning
camera, the figures without segment_lengths, the built-in library. Prints per seed a table with a
row per clip and mode (PA-MPJPE, depth signs, acceleration error and the truth's own, spurious depth
flips per second and the truth's own, failed frames, ms per frame), then the overall rows per seed
and their mean. --frames: only each clip's first N frames (quick runs).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from core.blas import one_thread  # noqa: E402

one_thread()                     # as `python -m core` runs, before numpy loads

import numpy as np  # noqa: E402

from benchmarks.splits import split  # noqa: E402
from core.builtin import load_builtin_library  # noqa: E402
from core.bvh import load_clip  # noqa: E402
from core.sequence_protocol import MODES, evaluate_sequences, format_table, summarise  # noqa: E402

OVERALL = (("PA-MPJPE mm", "pa_mpjpe_mm", "{:.1f}"), ("depth signs", "depth_sign_accuracy", "{:.1%}"),
           ("accel err mm/f²", "accel_error_mm", "{:.1f}"), ("truth |a|", "truth_accel_mm", "{:.1f}"),
           ("flips/s", "flips_per_s", "{:.2f}"), ("truth flips/s", "truth_flips_per_s", "{:.2f}"),
           ("failed", "failed_share", "{:.1%}"), ("ms/frame", "ms_per_frame", "{:.1f}"))


def test_files(mocap, splits, clips):
    if clips:
        files = [Path(mocap) / f"{c}.bvh" for c in clips]
        missing = [p for p in files if not p.exists()]
        if missing:
            raise FileNotFoundError(f"{missing[0]} not found")
        return files
    return list(dict.fromkeys(p for name in splits for p in split(name, mocap)[1]))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mocap", help="the mocap folder (../shared/data/mocap)")
    parser.add_argument("--split", nargs="+", default=["WALK", "VARIED"], help="WALK, VARIED, DEV or CROSS")
    parser.add_argument("--clips", nargs="+", metavar="FOLDER/STEM", help="these clips instead of the splits'")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0])
    parser.add_argument("--modes", nargs="+", default=list(MODES), choices=list(MODES))
    parser.add_argument("--frames", type=int, metavar="N", help="only the first N frames of each clip")
    args = parser.parse_args(argv)

    library = load_builtin_library()
    files = test_files(args.mocap, args.split, args.clips)
    clips = [load_clip(p) for p in files]
    names = ", ".join(f"{p.parent.name}/{p.stem}" for p in files)
    overall = {m: [] for m in args.modes}
    for seed in args.seeds:
        t0 = time.perf_counter()
        summary = summarise(evaluate_sequences(library, clips, seed, tuple(args.modes), max_frames=args.frames))
        print(f"\n## seed {seed}: {len(clips)} clips ({names}), built-in library ({len(library)} postures), "
              f"{time.perf_counter() - t0:.0f} s\n")
        print(format_table(summary))
        for mode in args.modes:
            overall[mode].append(summary[mode]["overall"])
    print(f"\n## Overall, seeds {' '.join(map(str, args.seeds))} (mean; each seed in brackets)\n")
    print("| mode | " + " | ".join(label for label, _, _ in OVERALL) + " |")
    print("|---|" + "---|" * len(OVERALL))
    for mode, rows in overall.items():
        cells = []
        for _, key, fmt in OVERALL:
            values = [r[key] for r in rows]
            cell = fmt.format(float(np.mean(values)))
            cells.append(cell if len(values) == 1 else f"{cell} ({' / '.join(fmt.format(v) for v in values)})")
        print(f"| {mode} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
