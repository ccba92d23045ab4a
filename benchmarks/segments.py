"""Where a split's error comes from: per test clip, per segment and per joint (issue 9's diagnosis).

    .venv/bin/python benchmarks/segments.py ../shared/data/mocap --split CROSS [--no-lengths] [--seed 0]
                                            [--every 10] [--library builtin] [--scale-segments X]
                                            [--test cmu_iclone_cc/001_01.bvh ...]

Per test clip: PA-MPJPE, depth signs, and the whole body's orientation error (the angle of
nRMSE's Kabsch rotation). Per segment: the angle error after that rotation, the length ratio's
(segment over the sum of the nine) signed and absolute relative error, the depth-sign accuracy.
Per joint: the distance after PA-MPJPE's similarity alignment, mm for a person of 1.7 m. --test
replaces the split's test clips (files under the mocap folder), e.g. the same trial on the
library's own skeleton. The figures are the protocol's (core.evaluate), seed for seed.
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from core.blas import one_thread  # noqa: E402

one_thread()                     # as `python -m core` runs, before numpy loads

import numpy as np  # noqa: E402

from benchmarks.accuracy import _spread, library_for  # noqa: E402
from benchmarks.splits import split  # noqa: E402
from core.body import JOINTS, PERSON_HEIGHT, SEGMENT_NAMES, segment_vectors  # noqa: E402
from core.bvh import load_clip  # noqa: E402
from core.evaluate import evaluate, markdown_table  # noqa: E402
from core.metrics import kabsch, similarity_align  # noqa: E402


def figure_measures(estimate, truth, height) -> dict:
    """One figure's per-segment and per-joint measures (arrays), as the module's docstring says."""
    e, t = segment_vectors(estimate), segment_vectors(truth)
    rot = kabsch(e, t)
    rotated, t_len = e @ rot.T, np.linalg.norm(t, axis=1)
    e_len = np.linalg.norm(rotated, axis=1)
    cos = np.sum(rotated * t, axis=1) / np.maximum(e_len * t_len, 1e-12)
    counted = np.abs(t[:, 2]) > 0.1 * t_len
    ratio = (e_len / e_len.sum()) / (t_len / t_len.sum()) - 1.0 if e_len.sum() > 0 else -np.ones(len(t))
    return {"angle": np.degrees(np.arccos(np.clip(np.where(e_len > 0, cos, 0.0), -1.0, 1.0))),
            "ratio": ratio, "counted": counted,
            "correct": counted & (np.sign(e[:, 2]) == np.sign(t[:, 2])) & (e[:, 2] != 0),
            "turn": np.degrees(np.arccos(np.clip((np.trace(rot) - 1.0) / 2.0, -1.0, 1.0))),
            "joint_mm": np.linalg.norm(similarity_align(estimate, truth) - truth, axis=1)
            * PERSON_HEIGHT / height * 1000.0}


def tables(by_clip: dict) -> str:
    """The three tables of the module's docstring from {clip: [(record, measures)]}."""
    every = [m for rows in by_clip.values() for _, m in rows]

    def signs(ms):
        counted = sum(m["counted"].sum() for m in ms)
        return sum(m["correct"].sum() for m in ms) / counted if counted else float("nan")

    clips = [["clip", "figures", "PA-MPJPE mm", "depth signs", "orientation error deg"]]
    for clip, rows in list(by_clip.items()) + [("all", [r for rows in by_clip.values() for r in rows])]:
        ms = [m for _, m in rows]
        clips.append([clip, str(len(rows)), f"{np.mean([r.pa_mpjpe for r, _ in rows]):.1f}", f"{signs(ms):.1%}",
                      f"{np.mean([m['turn'] for m in ms]):.1f}"])
    stack = {k: np.array([m[k] for m in every]) for k in ("angle", "ratio", "counted", "correct")}
    segments = [["segment", "angle error deg", "length ratio error (signed)", "length ratio error", "depth signs"]]
    for j, name in enumerate(SEGMENT_NAMES):
        counted = stack["counted"][:, j].sum()
        segments.append([name, f"{stack['angle'][:, j].mean():.1f}", f"{stack['ratio'][:, j].mean():+.1%}",
                         f"{np.abs(stack['ratio'][:, j]).mean():.1%}",
                         f"{stack['correct'][:, j].sum() / counted:.1%}" if counted else "-"])
    joint_mm = np.mean([m["joint_mm"] for m in every], axis=0)
    joints = [["joint", "error mm"]] + [[n, f"{v:.0f}"] for n, v in zip(JOINTS, joint_mm)]
    return "\n\n".join(markdown_table(t) for t in (clips, segments, joints))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mocap", help="the mocap folder (../shared/data/mocap)")
    parser.add_argument("--split", default="CROSS")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--every", type=int, default=10, help="every N-th frame of each test clip (10: the protocol)")
    parser.add_argument("--library", default="split", help="'split' (the split's own) or 'builtin'")
    parser.add_argument("--cache", help="folder for built libraries (outside the repository)")
    parser.add_argument("--no-lengths", action="store_true", help="figures without segment_lengths (CONTRACT §7.1)")
    parser.add_argument("--scale-segments", type=_spread, metavar="X", help="as benchmarks/accuracy.py's")
    parser.add_argument("--test", nargs="+", help="test clips instead of the split's, relative to the mocap folder")
    args = parser.parse_args(argv)

    library = library_for(args.split, args.mocap, args.library, args.cache)
    files = [Path(args.mocap) / t for t in args.test] if args.test else split(args.split, args.mocap)[1]
    clips = [load_clip(p) for p in files]
    heights = {c.source: c.height for c in clips}
    by_clip = defaultdict(list)
    evaluate(library, clips, seed=args.seed, every=args.every, no_lengths=args.no_lengths,
             scale_segments=args.scale_segments,
             observe=lambda rec, est, truth: by_clip[Path(rec.source).stem].append(
                 (rec, figure_measures(est, truth, heights[rec.source]))))
    print(tables(by_clip))


if __name__ == "__main__":
    main()
