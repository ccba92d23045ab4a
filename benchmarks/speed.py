"""Speed and memory: time per figure against library size, the tables against a brute-force scan,
library build rates and load time.

    .venv/bin/python benchmarks/speed.py ../shared/data/mocap [--sizes 20000 ... 1000000] [--figures 100]
                                         [--brute-sizes 20000 100000 1000000] [--plot docs/images/speed.svg]

The large libraries are grown from the VARIED split's library (real clips,
every 2nd frame) by resampling its postures with 1 cm of Gaussian noise per
joint coordinate, so that no two postures are equal; every posture stays
searchable. Figures: the VARIED test figures of the contract's protocol,
seed 0, with their image size (so a photo's perspective is assumed, as for
the evaluation's figures). All times in one run, so ratios compare like with like; BLAS runs
on one thread, as the command line sets it.
"""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from core.blas import one_thread  # noqa: E402

one_thread()                     # as `python -m core` runs, before numpy loads

import numpy as np  # noqa: E402

from benchmarks.splits import split  # noqa: E402
from core.bvh import load_clip  # noqa: E402
from core.evaluate import IMAGE_SIZE, camera_frame_truth, draw_view, median_segment_lengths, project  # noqa: E402
from core.figure import Figure  # noqa: E402
from core.library import PostureLibrary, build_library, load_library  # noqa: E402
from core.metrics import pa_mpjpe_mm  # noqa: E402
from core.reconstruct import Options, reconstruct  # noqa: E402
from core.rerank import RerankOptions  # noqa: E402


def figures(clips, count, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for clip in clips:
        lengths = median_segment_lengths(clip.joints)
        for i in range(0, len(clip.joints), 10):
            view = draw_view(rng, clip.height)
            truth = camera_frame_truth(clip.joints[i], view.theta)
            out.append((Figure("f", project(truth, view, clip.height), root_direction=view.k, width=IMAGE_SIZE,
                               height=IMAGE_SIZE, segment_lengths=lengths), truth, clip.height))
    step = max(1, len(out) // count)
    return out[::step][:count]


def grow(base: PostureLibrary, size: int, seed=1) -> PostureLibrary:
    rng = np.random.default_rng(seed)
    pick = rng.integers(0, len(base), size)
    joints = base.joints[pick].astype(np.float64) + rng.normal(0, 0.01, (size, 14, 3))
    return PostureLibrary.from_joints(joints, "resampled", pick)


def time_per_figure(library, figs, options, repeat=3):
    """(ms per figure, mean PA-MPJPE, mean ms of each stage: tables, re-ranking, depths and feet),
    from the fastest of `repeat` passes over the figures: this shared machine's speed drifts, and
    the fastest pass is the one least disturbed."""
    reconstruct(figs[0][0], library, options=options)          # warm: derived arrays, caches
    best = None
    for _ in range(repeat):
        errors, stages, t0 = [], [], time.perf_counter()
        for fig, truth, height in figs:
            result = reconstruct(fig, library, options=options)
            errors.append(pa_mpjpe_mm(result.joints3d, truth, height))
            t = result.timings_ms
            stages.append((t["tables"], t["retrieve"] - t["tables"], t["reconstruct"]))
        ms = (time.perf_counter() - t0) / len(figs) * 1e3
        if best is None or ms < best[0]:
            best = (ms, float(np.mean(errors)), np.mean(stages, axis=0))
    return best


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mocap")
    parser.add_argument("--sizes", nargs="+", type=int,
                        default=[20_000, 50_000, 100_000, 200_000, 500_000, 1_000_000])
    parser.add_argument("--brute-sizes", nargs="+", type=int, default=[20_000, 100_000, 1_000_000])
    parser.add_argument("--figures", type=int, default=100)
    parser.add_argument("--brute-figures", type=int, default=20)
    parser.add_argument("--plot", help="write the time-per-figure plot here (SVG)")
    args = parser.parse_args(argv)
    print(f"machine: {platform.machine()}, {platform.processor() or 'cpu'}, numpy {np.__version__}, "
          f"python {platform.python_version()}")

    lib_files, test_files = split("VARIED", args.mocap)
    t0 = time.perf_counter()
    base = build_library(lib_files, step=2)
    t_bvh = time.perf_counter() - t0
    print(f"\nbuild from BVH: {len(base)} postures from {len(lib_files)} files in {t_bvh:.2f} s "
          f"= {len(base) / t_bvh:,.0f} postures/s (every 2nd frame read)")
    clips = [load_clip(p) for p in test_files]
    figs = figures(clips, args.figures)

    with tempfile.TemporaryDirectory() as tmp:
        positions = Path(tmp) / "positions.npz"
        big = grow(base, 100_000)
        np.savez(positions, joints=big.joints)
        t0 = time.perf_counter()
        from core.library import load_positions
        load_positions(positions)
        t = time.perf_counter() - t0
        print(f"build from posture-positions/1: 100,000 postures in {t:.2f} s = {100_000 / t:,.0f} postures/s")

        print("\n| postures | posture ms/figure | tables | re-ranking | depths, feet | paper ms/figure | "
              "posture / paper | tables bytes/posture | load s |")
        print("|---|---|---|---|---|---|---|---|---|")
        rows = []
        for size in args.sizes:
            lib = grow(base, size)
            path = Path(tmp) / f"lib{size}.npz"
            lib.save(path)
            t0 = time.perf_counter()
            lib = load_library(path)
            t_load = time.perf_counter() - t0
            ms_posture, pa_posture, stages = time_per_figure(lib, figs, Options())
            ms_paper, _, _ = time_per_figure(lib, figs, Options.paper())
            print(f"| {size:,} | {ms_posture:.2f} | {stages[0]:.2f} | {stages[1]:.2f} | {stages[2]:.2f} | "
                  f"{ms_paper:.2f} | {ms_posture / ms_paper:.1f} | {lib.codes.nbytes / len(lib):.0f} | "
                  f"{t_load:.2f} |", flush=True)
            rows.append((size, lib if size in args.brute_sizes else None, ms_posture, ms_paper))
        derived = base.fit_basis.nbytes + base.segment_lengths.nbytes
        print(f"\nbytes per posture: tables {base.codes.nbytes / len(base):.0f}, joints "
              f"{base.joints.nbytes / len(base):.0f}, derived for the fit {derived / len(base):.0f}")
        if args.plot:
            from benchmarks.plot import save_log_log_svg
            save_log_log_svg(args.plot, {"Posture": [(r[0], r[2]) for r in rows],
                                         "the paper's method": [(r[0], r[3]) for r in rows]},
                             "postures in the library", "ms per figure", "Time per figure against library size")
            print(f"plot: {args.plot}")

        print("\nTables against brute force (the 2D fit over every posture), same figures:")
        print("\n| postures | tables ms | brute force ms | time ratio | PA-MPJPE tables | PA-MPJPE brute force |")
        print("|---|---|---|---|---|---|")
        brute = replace(Options(), rerank=RerankOptions(pool=10 ** 9))
        few = figs[:: max(1, len(figs) // args.brute_figures)][: args.brute_figures]
        for size, lib, _, _ in rows:
            if lib is None:
                continue
            ms_t, pa_t, _ = time_per_figure(lib, few, Options())
            ms_b, pa_b, _ = time_per_figure(lib, few, brute, repeat=1)
            print(f"| {size:,} | {ms_t:.1f} | {ms_b:.1f} | {ms_b / ms_t:.1f} | {pa_t:.1f} | {pa_b:.1f} |", flush=True)


if __name__ == "__main__":
    main()
