"""Speed and memory: time per figure against library size, the tables against a brute-force scan,
library build rates and load time.

    .venv/bin/python benchmarks/speed.py ../shared/data/mocap [--sizes 20000 100000 1000000] [--figures 100]

The large libraries are grown from the VARIED split's library (real clips,
every 2nd frame) by resampling its postures with 1 cm of Gaussian noise per
joint coordinate, so that no two postures are equal; every posture stays
searchable. Figures: the VARIED test figures of the contract's protocol,
seed 0. All times in one run, so ratios compare like with like.
"""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.splits import split  # noqa: E402
from core.bvh import load_clip  # noqa: E402
from core.evaluate import camera_frame_truth, draw_view, median_segment_lengths, project  # noqa: E402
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
            out.append((Figure("f", project(truth, view, clip.height), root_direction=view.k,
                               segment_lengths=lengths), truth, clip.height))
    step = max(1, len(out) // count)
    return out[::step][:count]


def grow(base: PostureLibrary, size: int, seed=1) -> PostureLibrary:
    rng = np.random.default_rng(seed)
    pick = rng.integers(0, len(base), size)
    joints = base.joints[pick].astype(np.float64) + rng.normal(0, 0.01, (size, 14, 3))
    return PostureLibrary.from_joints(joints, "resampled", pick)


def time_per_figure(library, figs, options, repeat=1):
    reconstruct(figs[0][0], library, options=options)          # warm: derived arrays, caches
    errors, t0 = [], time.perf_counter()
    for _ in range(repeat):
        for fig, truth, height in figs:
            errors.append(pa_mpjpe_mm(reconstruct(fig, library, options=options).joints3d, truth, height))
    return (time.perf_counter() - t0) / (len(figs) * repeat) * 1e3, float(np.mean(errors))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mocap")
    parser.add_argument("--sizes", nargs="+", type=int, default=[20_000, 100_000, 1_000_000])
    parser.add_argument("--figures", type=int, default=100)
    parser.add_argument("--brute-figures", type=int, default=20)
    args = parser.parse_args(argv)
    print(f"machine: {platform.machine()}, {platform.processor() or 'cpu'}, numpy {np.__version__}, "
          f"python {platform.python_version()}")

    lib_files, test_files = split("VARIED", args.mocap)
    t0 = time.perf_counter()
    base = build_library(lib_files, step=2)
    t_bvh = time.perf_counter() - t0
    frames = sum(len(load_clip(p).frames) for p in lib_files[:3])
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

        print("\n| postures | posture ms/figure | paper ms/figure | tables bytes/posture | load s |")
        print("|---|---|---|---|---|")
        rows = []
        for size in args.sizes:
            lib = grow(base, size)
            path = Path(tmp) / f"lib{size}.npz"
            lib.save(path)
            t0 = time.perf_counter()
            lib = load_library(path)
            t_load = time.perf_counter() - t0
            ms_posture, pa_posture = time_per_figure(lib, figs, Options())
            ms_paper, pa_paper = time_per_figure(lib, figs, Options.paper())
            print(f"| {size:,} | {ms_posture:.2f} | {ms_paper:.2f} | {lib.codes.nbytes / len(lib):.0f} | "
                  f"{t_load:.2f} |", flush=True)
            rows.append((size, lib, ms_posture, pa_posture))

        print("\nTables against brute force (the 2D fit over every posture), same figures:")
        print("\n| postures | tables ms | brute force ms | time ratio | PA-MPJPE tables | PA-MPJPE brute force |")
        print("|---|---|---|---|---|---|")
        brute = replace(Options(), rerank=RerankOptions(pool=10 ** 9))
        few = figs[:: max(1, len(figs) // args.brute_figures)][: args.brute_figures]
        for size, lib, _, _ in rows:
            ms_t, pa_t = time_per_figure(lib, few, Options())
            ms_b, pa_b = time_per_figure(lib, few, brute)
            print(f"| {size:,} | {ms_t:.1f} | {ms_b:.1f} | {ms_b / ms_t:.1f} | {pa_t:.1f} | {pa_b:.1f} |", flush=True)


if __name__ == "__main__":
    main()
