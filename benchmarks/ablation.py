"""Ablation: from the paper's method to Posture's, one change at a time, on WALK and VARIED.

    .venv/bin/python benchmarks/ablation.py ../shared/data/mocap [--seeds 0 1 2] [--cache DIR]

Each row adds one change to the row above it (the last row is Posture's
default); the rows after the line are variants that were tried and not kept.
FEET rows: the leg segments of the level-feet WALK and VARIED figures (Table
3), with each feet-floor variant.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.accuracy import library_for  # noqa: E402
from benchmarks.splits import split  # noqa: E402
from core.bvh import load_clip  # noqa: E402
from core.evaluate import evaluate, summarise  # noqa: E402
from core.physical import PhysicalOptions  # noqa: E402
from core.reconstruct import Options  # noqa: E402
from core.rerank import RerankOptions  # noqa: E402
from core.retrieval import RetrievalOptions  # noqa: E402

PAPER = Options.paper()
R16 = dict(keep=16, temperature=1.0)                     # the references before they were tuned on DEV
BARE = replace(Options(), rerank=RerankOptions(**R16), assumed_focal=None)
STEPS = [
    ("the paper's method", PAPER),
    ("+ ties broken by exact angles", replace(PAPER, retrieval=RetrievalOptions())),
    ("+ shoulders and hips from the figure",
     replace(PAPER, retrieval=RetrievalOptions(), physical=PhysicalOptions(girdle="figure", depth="paper"))),
    ("+ re-rank by 2D fit of joints, continuous turn",
     replace(PAPER, retrieval=RetrievalOptions(), rerank=RerankOptions(pool=256, fit_on="joints", scale="torso", **R16),
             physical=PhysicalOptions(girdle="figure", depth="paper"))),
    ("+ fit on segment vectors", replace(PAPER, retrieval=RetrievalOptions(),
                                         rerank=RerankOptions(pool=256, scale="torso", **R16),
                                         physical=PhysicalOptions(girdle="figure", depth="paper"))),
    ("+ probabilistic depths (image length vs 16 candidates)",
     replace(PAPER, retrieval=RetrievalOptions(), rerank=RerankOptions(pool=256, scale="torso", **R16),
             physical=PhysicalOptions(girdle="figure", depth="map"))),
    ("+ scale s from the fits, not the torso's beta_1", replace(BARE, rerank=RerankOptions(pool=256, **R16))),
    ("+ 4096 table candidates fitted, not 256", BARE),
    ("+ 32 references at temperature 0.5, not 16 at 1", replace(Options(), assumed_focal=None)),
    ("+ a photo's perspective assumed (f = 3 image sizes) = Posture", Options()),
]
TRIED = [
    ("Posture, beta_1 from the 32 candidates", replace(Options(), rerank=RerankOptions(scale="torso"))),
    ("Posture, 4 candidates instead of 32", replace(Options(), rerank=RerankOptions(keep=4))),
    ("Posture, assumed f = 2 image sizes", replace(Options(), assumed_focal=2.0)),
    ("Posture, assumed f = 4.5 image sizes", replace(Options(), assumed_focal=4.5)),
    ("Posture, brute-force fit of every posture", replace(Options(), rerank=RerankOptions(pool=10 ** 9))),
]
FEET = [
    ("paper method, paper's feet (fulcrum, IK)", PAPER),
    ("Posture without the assumed camera, paper's feet", replace(Options(), assumed_focal=None, feet_perspective=False,
                                                                 floor="fulcrum")),
    ("... the feet in contact to the floor", replace(Options(), assumed_focal=None, feet_perspective=False)),
    ("... + perspective from the feet", replace(Options(), assumed_focal=None)),
    ("Posture, paper's feet (fulcrum, IK)", replace(Options(), feet_perspective=False, floor="fulcrum")),
    ("Posture, the feet in contact to the floor", replace(Options(), feet_perspective=False)),
    ("Posture, + perspective from the feet = Posture", Options()),
]


def run(rows, libraries, tests, seeds, feet=False):
    out = []
    for label, options in rows:
        cells = []
        for name in libraries:
            stats = [summarise(evaluate(libraries[name], tests[name], seed=s, options=options))["overall"]
                     for s in seeds]
            if feet:
                off = np.mean([np.mean(list(s["legs_physical"].values())) for s in stats])
                on = np.mean([np.mean(list(s["legs_environmental"].values())) for s in stats])
                per_seg = {k: np.mean([s["legs_environmental"][k] for s in stats]) for k in stats[0]["legs_environmental"]}
                cells.append(f"{off:.2%} -> {on:.2%} ({' '.join(f'{v:.2%}' for v in per_seg.values())})")
            else:
                m = {k: np.mean([s[k] for s in stats]) for k in
                     ("pivotal_nrmse", "nrmse", "pa_mpjpe_mm", "depth_sign_accuracy", "ms_per_figure")}
                cells.append(f"{m['pivotal_nrmse']:.2%} / {m['nrmse']:.2%} / {m['pa_mpjpe_mm']:.1f} / "
                             f"{m['depth_sign_accuracy']:.1%} / {m['ms_per_figure']:.1f}")
        out.append(f"| {label} | " + " | ".join(cells) + " |")
        print(out[-1], flush=True)
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mocap")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--cache")
    parser.add_argument("--feet-only", action="store_true", help="only the FEET rows")
    args = parser.parse_args(argv)
    names = ("WALK", "VARIED")
    libraries = {n: library_for(n, args.mocap, "split", args.cache) for n in names}
    tests = {n: [load_clip(p) for p in split(n, args.mocap)[1]] for n in names}
    if not args.feet_only:
        print(f"seeds {args.seeds}; cells: pivotal nRMSE / reconstructed nRMSE / PA-MPJPE mm / depth-sign "
              f"accuracy / ms per figure\n\n| change | WALK | VARIED |\n|---|---|---|")
        run(STEPS, libraries, tests, args.seeds)
        print("| *tried, not kept:* | | |")
        run(TRIED, libraries, tests, args.seeds)
    print("\nFEET (level-feet figures of each split; mean leg-segment error without -> with the constraint, "
          "then LLL LUL RLL RUL with it)\n\n| feet-floor variant | WALK | VARIED |\n|---|---|---|")
    run(FEET, libraries, tests, args.seeds, feet=True)


if __name__ == "__main__":
    main()
