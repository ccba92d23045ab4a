"""A detector's 3D guess as evidence for the depths (issue 11), in simulation on motion capture.

    .venv/bin/python benchmarks/detector_3d.py ../shared/data/mocap [--split DEV] [--every 20] [--seed 0]
    .venv/bin/python benchmarks/detector_3d.py ../shared/data/mocap --sequence [--split DEV] [--seed 0]

No 3D truth comes with the shared photos, so MediaPipe's own 3D cannot be scored there. Here the
photo protocol's figures (CONTRACT §7.1: the built-in library, no segment_lengths) are given a
simulated detector's guess (the figure's detector_joints3d): the true camera-frame joints plus
Gaussian noise (across the image, and more in depth, in torso lengths) with some limb segments'
depths mirrored (their lower limb carried along), or the joints of another posture altogether.
The first guess is as far off as the issue measured MediaPipe's 3D to be on real photos (17
degrees of mean segment angle error); the others are worse. Prints, per guess, the guess's own
PA-MPJPE, depth signs and segment angle error, and Posture's without and with it.

--sequence: the sequence protocol instead (CONTRACT §7.2, every clip one shot), sequence mode
without a guess and with the MediaPipe-like one on every frame, drawn afresh each frame. MediaPipe's
own errors are not independent from frame to frame as these are (they follow the person), so this
is what the sign path makes of evidence that is right on average, an upper bound of the real gain.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from core.blas import one_thread  # noqa: E402

one_thread()

import numpy as np  # noqa: E402

from benchmarks.splits import split  # noqa: E402
from core import evaluate as protocol  # noqa: E402
from core.body import JOINT_INDEX as J, SEGMENT_CHILD, SEGMENT_PARENT  # noqa: E402
from core.builtin import load_builtin_library  # noqa: E402
from core.bvh import load_clip  # noqa: E402
from core.figure import Figure  # noqa: E402
from core.metrics import depth_sign_counts, pa_mpjpe_mm, segment_angle_error_deg  # noqa: E402
from core.reconstruct import Options, reconstruct  # noqa: E402
from core import sequence_protocol  # noqa: E402
from core.sequence import SequenceOptions  # noqa: E402

# name: (noise across the image, noise in depth, share of limb segments mirrored in depth), or None:
# another posture (a frame of another clip seen from the same side)
GUESSES = {"like MediaPipe's (17 deg)": (0.08, 0.15, 0.05), "worse (22 deg)": (0.10, 0.20, 0.10),
           "much worse (31 deg)": (0.15, 0.30, 0.20), "another posture": None}
DEPTHS_ONLY = Options(detector_lengths=False)     # the guess not heard by the person's lengths
LOWER = {SEGMENT_PARENT[j]: SEGMENT_CHILD[j] for j in range(5, 9)}     # elbow -> wrist, knee -> ankle


def guess(truth, torso, noise, rng, clips, view):
    if noise is None:
        other = clips[rng.integers(len(clips))]
        return protocol.camera_frame_truth(other.joints[rng.integers(len(other.joints))], view.theta, view.pitch)
    across, depth, mirrored = noise
    out = truth + rng.normal(size=truth.shape) * torso * np.array([across, across, depth])
    for j in range(1, 9):
        if rng.random() < mirrored:
            child = SEGMENT_CHILD[j]
            moved = [child] + ([LOWER[child]] if child in LOWER else [])
            out[moved, 2] -= 2 * (out[child, 2] - out[SEGMENT_PARENT[j], 2])
    return out


def scores(estimate, truth, height):
    correct, counted = depth_sign_counts(estimate, truth)
    return pa_mpjpe_mm(estimate, truth, height), correct, counted, segment_angle_error_deg(estimate, truth)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mocap", help="the mocap folder (../shared/data/mocap)")
    parser.add_argument("--split", default="DEV", help="whose test clips (default DEV: choose on it)")
    parser.add_argument("--every", type=int, default=20, help="every N-th frame (default 20)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--sequence", action="store_true", help="the sequence protocol (see above)")
    args = parser.parse_args(argv)
    library = load_builtin_library()
    clips = [load_clip(p) for p in split(args.split, args.mocap)[1]]
    if args.sequence:
        return shots(library, clips, args)
    views, noise_rng = np.random.default_rng(args.seed), np.random.default_rng(args.seed + 1)
    rows = {"without": []}
    for n, clip in enumerate(clips, start=1):
        for i in range(0, len(clip.joints), args.every):
            view = protocol.draw_view(views, clip.height)
            truth = protocol.camera_frame_truth(clip.joints[i], view.theta, view.pitch)
            fig = Figure(name=f"{clip.source}#{i}", points=protocol.project(truth, view, clip.height),
                         root_direction=view.k, width=protocol.IMAGE_SIZE, height=protocol.IMAGE_SIZE)
            rows["without"].append(scores(reconstruct(fig, library).joints3d, truth, clip.height))
            torso = np.linalg.norm(truth[J["neck"]] - truth[J["pelvis"]])
            for name, noise in GUESSES.items():
                seen = guess(truth, torso, noise, noise_rng, clips, view)
                rows.setdefault(("guess", name), []).append(scores(seen, truth, clip.height))
                guessed = replace(fig, detector_joints3d=seen)
                with_it = reconstruct(guessed, library).joints3d
                rows.setdefault(("with", name), []).append(scores(with_it, truth, clip.height))
                depths_only = reconstruct(guessed, library, options=DEPTHS_ONLY).joints3d
                rows.setdefault(("depths", name), []).append(scores(depths_only, truth, clip.height))
        print(f"\r{n}/{len(clips)} clips", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)

    def line(label, recs):
        a = np.array(recs)
        print(f"| {label} | {a[:, 0].mean():.1f} mm | {a[:, 1].sum() / a[:, 2].sum():.1%} | {a[:, 3].mean():.1f} deg |")
    print(f"{args.split}, every {args.every}th frame, seed {args.seed}: {len(rows['without'])} figures, "
          "photo protocol (built-in library, no lengths)\n")
    print("| | PA-MPJPE | depth signs | segment angle |\n|---|---|---|---|")
    line("Posture without a guess", rows["without"])
    for name in GUESSES:
        line(f"the guess {name}", rows[("guess", name)])
        line(f"Posture with it", rows[("with", name)])
        line(f"the same, heard by the depths only (not the lengths)", rows[("depths", name)])


def shots(library, clips, args):
    rng = np.random.default_rng(args.seed + 1)
    noise = GUESSES["like MediaPipe's (17 deg)"]
    scores = []
    for n, clip in enumerate(clips, start=1):
        shot = sequence_protocol.make_shot(clip, args.seed)
        guessed = [replace(fig, detector_joints3d=guess(truth, np.linalg.norm(truth[J["neck"]] - truth[J["pelvis"]]),
                                                        noise, rng, clips, None))
                   for fig, truth in zip(shot.figures, shot.truth)]
        scores.append(sequence_protocol.score_shot(shot, library, SequenceOptions(), mode="sequence mode"))
        scores.append(sequence_protocol.score_shot(replace(shot, figures=guessed), library, SequenceOptions(),
                                                   mode="with the guess like MediaPipe's (17 deg)"))
        print(f"\r{n}/{len(clips)} clips", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    print(f"{args.split}, the sequence protocol, seed {args.seed}, {len(clips)} clips\n")
    print("| | PA-MPJPE | depth signs | accel error | flips/s |\n|---|---|---|---|---|")
    for mode, d in sequence_protocol.summarise(scores).items():
        o = d["overall"]
        print(f"| {mode} | {o['pa_mpjpe_mm']:.1f} mm | {o['depth_sign_accuracy']:.1%} | {o['accel_error_mm']:.2f} "
              f"(truth {o['truth_accel_mm']:.1f}) | {o['flips_per_s']:.2f} |")


if __name__ == "__main__":
    main()
