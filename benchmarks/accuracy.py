"""Accuracy on real motion capture: the benchmark splits, as the paper's Tables 2 and 3.

    .venv/bin/python benchmarks/accuracy.py ../shared/data/mocap [--split WALK VARIED] [--seeds 0 1 2]
                                            [--methods paper posture] [--library builtin]
                                            [--no-lengths] [--pitch-max DEG] [--scale-segments X]
                                            [--every N]

Prints, per split, method and seed, a table with one column per test group
and one overall (pivotal and reconstructed nRMSE, PA-MPJPE, segment angle
error, length ratio error, depth-sign accuracy, failures, ms per figure) and
the FEET rows (leg segments of the level-feet figures, with the feet-floor
constraint off and on). Splits: WALK, VARIED, DEV, CROSS (benchmarks/splits.py);
--no-lengths and --pitch-max as `evaluate`'s (CONTRACT §7.1); --scale-segments 0.15 is
issue 9's +-15% row (each test segment scaled by its own factor in U[0.85, 1.15],
core.evaluate). The libraries
are built from the mocap folder on the fly; nothing derived from it is saved
unless --cache names a folder outside the repository.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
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
from core.evaluate import evaluate, format_table, summarise  # noqa: E402
from core.library import build_library, load_library  # noqa: E402
from core.pitch import PitchOptions  # noqa: E402
from core.reconstruct import METHODS, Options  # noqa: E402

ROWS = ("pivotal_nrmse", "nrmse", "pa_mpjpe_mm", "segment_angle_deg", "length_ratio_error", "depth_sign_accuracy",
        "failures", "ms_per_figure")


def library_for(name, mocap, library, cache):
    if library == "builtin":
        return load_builtin_library()
    files, _ = split(name, mocap)
    path = Path(cache) / f"{name.lower()}-step2.npz" if cache else None
    if path and path.exists():
        return load_library(path)
    lib = build_library(files, step=2)
    if path:
        path.parent.mkdir(parents=True, exist_ok=True)
        lib.save(path)
    return lib


def _spread(text):
    value = float(text)
    if not 0.0 <= value < 1.0:
        raise argparse.ArgumentTypeError(f"the spread must be in [0, 1), not {text}")
    return value


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mocap", help="the mocap folder (../shared/data/mocap)")
    parser.add_argument("--split", nargs="+", default=["WALK", "VARIED"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--every", type=int, default=10, help="every N-th frame of each test clip (10: the protocol)")
    parser.add_argument("--methods", nargs="+", default=["paper", "posture"], choices=METHODS)
    parser.add_argument("--library", default="split", help="'split' (the split's own) or 'builtin'")
    parser.add_argument("--cache", help="folder for built libraries (outside the repository)")
    parser.add_argument("--quiet", action="store_true", help="only the summary lines")
    parser.add_argument("--no-lengths", action="store_true", help="figures without segment_lengths (CONTRACT §7.1)")
    parser.add_argument("--pitch-max", type=float, metavar="DEG", help="tilt the camera by [-min(5, DEG), DEG] degrees (15: the tilted case)")
    parser.add_argument("--scale-segments", type=_spread, metavar="X",
                        help="scale each test segment by a factor drawn in [1 - X, 1 + X] (0.15: the +-15%% row)")
    parser.add_argument("--camera-pitch", type=float, metavar="DEG",
                        help="tell every figure the camera's pitch (0: level; default: estimated)")
    args = parser.parse_args(argv)

    summary_lines = []
    for name in args.split:
        library = library_for(name, args.mocap, args.library, args.cache)
        clips = [load_clip(p) for p in split(name, args.mocap)[1]]
        for method in args.methods:
            per_seed = []
            for seed in args.seeds:
                t0 = time.perf_counter()
                options = Options.named(method)
                if args.camera_pitch is not None:
                    options = replace(options, pitch=PitchOptions(given_deg=args.camera_pitch))
                summary = summarise(evaluate(library, clips, seed=seed, every=args.every, options=options,
                                             no_lengths=args.no_lengths, pitch_max=args.pitch_max,
                                             scale_segments=args.scale_segments))
                per_seed.append(summary["overall"])
                if not args.quiet:
                    print(f"\n## {name}, library {args.library} ({len(library)} postures), method {method}, "
                          f"seed {seed} ({time.perf_counter() - t0:.0f} s)\n")
                    print(format_table(summary))
            mean = {k: float(np.mean([s[k] for s in per_seed])) for k in ROWS}
            seeds_pa = "/".join(f"{s['pa_mpjpe_mm']:.1f}" for s in per_seed)
            seeds_sign = "/".join(f"{s['depth_sign_accuracy']:.1%}" for s in per_seed)
            summary_lines.append(
                f"| {name} | {args.library} | {method} | {mean['pivotal_nrmse']:.2%} | {mean['nrmse']:.2%} | "
                f"{mean['pa_mpjpe_mm']:.1f} ({seeds_pa}) | {mean['segment_angle_deg']:.1f} | "
                f"{mean['length_ratio_error']:.1%} | "
                f"{mean['depth_sign_accuracy']:.1%} "
                f"({seeds_sign}) | {mean['failures']:.0f} | {mean['ms_per_figure']:.1f} |")
    print(f"\n## Mean over seeds {' '.join(map(str, args.seeds))}\n")
    print("| split | library | method | pivotal nRMSE | reconstructed nRMSE | PA-MPJPE mm (per seed) "
          "| segment angle deg | length ratio error | depth-sign accuracy (per seed) | failures | ms/figure |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(summary_lines))


if __name__ == "__main__":
    main()
