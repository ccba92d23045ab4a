"""Throughput of a shot: sequence mode against per-frame `reconstruct`, in the same run (issue 10).

    .venv/bin/python benchmarks/sequence_speed.py ../shared/data/mocap [--clips cmu_iclone_cc/003_02 ...]
                                                  [--frames 150] [--repeat 3]

The shots are the sequence protocol's figures (core.sequence_protocol, seed 0) of the clips named
(DEV clips by default), against the built-in library, loaded before any clock starts. Each pass
solves every shot in both modes, the modes alternating so that this shared machine's drift falls
on both; a mode's time is its fastest pass (the one least disturbed). Frames per second count
every frame of the shots; the targets: at least 100 frames per second in sequence mode, and at
least half of per-frame mode's. The process's CPU time per frame is printed too: other work on
the machine slows the wall clock more than it does that.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from core.blas import one_thread  # noqa: E402

one_thread()                     # as `python -m core` runs, before numpy loads

from core.builtin import load_builtin_library  # noqa: E402
from core.bvh import load_clip  # noqa: E402
from core.sequence import SequenceOptions, reconstruct_sequence  # noqa: E402
from core.sequence_protocol import make_shot  # noqa: E402

MODES = {"per-frame": SequenceOptions(per_frame=True), "sequence": SequenceOptions()}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mocap", help="the mocap folder (../shared/data/mocap)")
    parser.add_argument("--clips", nargs="+", default=["cmu_iclone_cc/003_02", "cmu_iclone_cc/005_03"],
                        metavar="FOLDER/STEM")
    parser.add_argument("--frames", type=int, default=150, help="each clip's first N frames (at 30 fps)")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)

    library = load_builtin_library()
    shots = [make_shot(load_clip(Path(args.mocap) / f"{c}.bvh"), 0, args.frames) for c in args.clips]
    frames = sum(len(s.figures) for s in shots)
    reconstruct_sequence(shots[0].figures[:3], library)          # warm: derived arrays, caches
    best = {m: float("inf") for m in MODES}
    cpu = dict(best)
    for _ in range(args.repeat):
        for mode, sequence in MODES.items():
            t0, c0 = time.perf_counter(), time.process_time()
            for shot in shots:
                reconstruct_sequence(shot.figures, library, sequence=sequence)
            best[mode] = min(best[mode], time.perf_counter() - t0)
            cpu[mode] = min(cpu[mode], time.process_time() - c0)
    print(f"{frames} frames ({', '.join(args.clips)}), built-in library ({len(library)} postures), "
          f"fastest of {args.repeat} passes\n")
    print("| mode | frames/s | ms/frame | CPU ms/frame |\n|---|---|---|---|")
    for mode, seconds in best.items():
        print(f"| {mode} | {frames / seconds:.0f} | {seconds / frames * 1e3:.2f} | {cpu[mode] / frames * 1e3:.2f} |")
    print(f"\nsequence / per-frame throughput: {best['per-frame'] / best['sequence']:.2f}x")


if __name__ == "__main__":
    main()
