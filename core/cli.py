"""The command line of CONTRACT §6: build-library, reconstruct, reconstruct-sequence, evaluate, detect.

Exit status 0 on success, 2 on bad input (one line on stderr naming the file
and the problem), 1 on an internal failure. Output files are written
atomically, and only once everything they hold is known.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from .bvh import iter_bvh_files
from .errors import BadInput, shown_path
from .figure import read_json_file
from .io import check_output, write_atomic
from .library import BUILTIN, open_library
from .reconstruct import METHODS


def _read_map(path):
    if path is None:
        return None
    data = read_json_file(path, "a joint map")
    if not isinstance(data, dict) or not all(isinstance(k, str) and isinstance(v, str) for k, v in data.items()):
        raise BadInput(path, 'a joint map is an object of joint names to skeleton names: {"left_elbow": "..."}')
    return data


def _unit(value):
    if value is None:
        return None
    try:
        return float(value)
    except ValueError:
        return value  # a unit name, checked by the BVH reader


def _input_files(sources) -> list:
    """The files a run reads (folders expanded), so that no output can replace one of them."""
    files = []
    for source in map(Path, sources):
        if source.is_dir():
            files += iter_bvh_files([source])
        elif source.exists():
            files.append(source)
    return files


class Progress:
    """A counter on standard error, only when it is a terminal (a log or a pipe gets none)."""

    def __init__(self, what: str):
        self.what, self.shown = what, sys.stderr.isatty()

    def __call__(self, done, total, name=""):
        if self.shown:
            end = "\n" if done == total else ""
            print(f"\r{self.what} {done}/{total} {name}"[:100].ljust(100), end=end, file=sys.stderr, flush=True)


def cmd_build_library(args):
    from .builtin import build_builtin_library
    from .library import build_library

    t0 = time.perf_counter()
    inputs = _input_files(args.sources) + ([args.map] if args.map else [])
    check_output(args.output, inputs)
    if list(args.sources) == [BUILTIN]:
        library = build_builtin_library()
    else:
        library = build_library(args.sources, joint_map=_read_map(args.map), step=args.step, unit=_unit(args.unit),
                                progress=Progress("reading"))
    library.save(args.output, inputs)
    print(f"{args.output}: {len(library)} postures from {len(library.source_names)} clips "
          f"in {time.perf_counter() - t0:.2f} s", file=sys.stderr)
    return 0


def _options(args):
    from .reconstruct import Options
    options = Options.named(args.method)
    if args.assumed_focal is not None:
        if not (args.assumed_focal == 0 or 0.1 <= args.assumed_focal <= 100):
            raise BadInput("--assumed-focal", "must be 0 (none) or a focal length of 0.1 to 100 image sizes, "
                                              f"not {args.assumed_focal:g}")
        options = replace(options, assumed_focal=args.assumed_focal or None)
    if getattr(args, "camera_pitch", None) is not None:
        from .pitch import PitchOptions
        options = replace(options, pitch=replace(options.pitch or PitchOptions(), given_deg=args.camera_pitch))
    if getattr(args, "ignore_detector_3d", False):
        options = replace(options, detector_3d=False)
    limit = options.rerank.keep if options.rerank else None     # the re-ranking lists its references
    if limit and getattr(args, "top_k", 0) > limit:
        raise BadInput("--top-k", f"at most {limit} candidates with --method {args.method}")
    return options


def _result_line(path, library, args, options):
    """One figure's posture-result/1 line and its exit status: 0, 2 (bad input) or 1 (our bug).
    A failure of one figure never ends the batch (CONTRACT §4)."""
    from .figure import load_figure
    from .reconstruct import error_dict, reconstruct, result_to_dict

    try:
        fig = load_figure(path)
        result = reconstruct(fig, library, top_k=args.top_k, feet_on_floor=True if args.feet_on_floor else None,
                             options=options)
        return json.dumps(result_to_dict(result, str(path)), allow_nan=False), 0
    except BadInput as exc:
        print(f"error: {exc}", file=sys.stderr)
        return json.dumps(error_dict(str(path), str(exc))), 2
    except Exception as exc:  # a bug of ours, not the user's: that figure's error, and exit 1 at the end
        message = ("internal error: the reconstruction is not finite" if isinstance(exc, ValueError)
                   and "JSON compliant" in str(exc) else f"internal error: {exc.__class__.__name__}: {exc}")
        message = " ".join(message.split())          # one line, whatever the exception says
        print(f"error: {shown_path(path)}: {message} (please report it)", file=sys.stderr)
        return json.dumps(error_dict(str(path), message)), 1


def cmd_reconstruct(args):
    options = _options(args)
    if args.output:
        check_output(args.output, [*args.figures, args.library])
    library = open_library([args.library], allow_build=False)
    lines, status = [], 0
    progress = Progress("figure")
    for n, path in enumerate(args.figures, start=1):
        line, code = _result_line(path, library, args, options)
        lines.append(line + "\n")
        status = max(status, code) if 1 not in (status, code) else 1
        progress(n, len(args.figures))
    text = "".join(lines)
    if args.output:
        write_atomic(args.output, text, [*args.figures, args.library])
    else:
        sys.stdout.write(text)
    return status


MAX_BVH_FRAMES = 100_000        # --bvh: frames from the shot's first to its last (55 minutes at 30 fps, 50 MB)


def _shot_frames(figures) -> list:
    """Each figure's frame number: its own `frame`, else its 0-based position (CONTRACT §6)."""
    return [f.frame if not isinstance(f, str) and f.frame is not None else n for n, f in enumerate(figures)]


def _check_bvh_frames(frames) -> None:
    if any(b <= a for a, b in zip(frames, frames[1:])):
        n = next(i for i, (a, b) in enumerate(zip(frames, frames[1:]), start=1) if b <= a)
        raise BadInput("--bvh", f"the shot's frame numbers must increase (figure {n + 1} has frame {frames[n]} "
                                f"after {frames[n - 1]})")
    if frames and frames[-1] - frames[0] >= MAX_BVH_FRAMES:
        raise BadInput("--bvh", f"frames {frames[0]} to {frames[-1]} are too many for one BVH file "
                                f"(at most {MAX_BVH_FRAMES})")


def _sequence_line(path, frame, outcome):
    """A frame's posture-result/1 line with its frame, and its exit status (as _result_line's)."""
    from .reconstruct import Result, error_dict, result_to_dict
    from .sequence import INTERNAL, SKIPPED

    if isinstance(outcome, Result):
        try:
            return json.dumps({**result_to_dict(outcome, str(path)), "frame": frame}, allow_nan=False), 0
        except ValueError:
            outcome = f"{INTERNAL}: the reconstruction is not finite"
    message = f"{shown_path(path)}: {outcome}"
    if outcome.startswith(INTERNAL):
        print(f"error: {message} (please report it)", file=sys.stderr)
        status = 1
    else:
        status = 0 if outcome == SKIPPED else 2
        if status:
            print(f"error: {message}", file=sys.stderr)
    return json.dumps({**error_dict(str(path), message), "frame": frame}), status


def cmd_reconstruct_sequence(args):
    from .bvh_write import bvh_text
    from .figure import load_figure
    from .reconstruct import Result
    from .sequence import SequenceOptions, reconstruct_sequence
    from .skeleton import Skeleton, bone_lengths

    options = _options(args)
    inputs = [*args.figures, args.library]
    outputs = [p for p in (args.output, args.bvh) if p]
    for path in outputs:
        check_output(path, inputs)
    if args.output and args.bvh and Path(args.output).resolve() == Path(args.bvh).resolve():
        raise BadInput(args.bvh, "is also the JSON Lines output (-o): give two files")
    if args.bvh and args.per_frame:
        raise BadInput("--bvh", "needs one skeleton for the shot: it cannot be written with --per-frame")
    figures = []
    for path in args.figures:
        try:
            figures.append(load_figure(path))
        except BadInput as exc:
            figures.append(exc.problem)
    frames = _shot_frames(figures)
    if args.bvh:
        _check_bvh_frames(frames)
    library = open_library([args.library], allow_build=False)
    outcomes = reconstruct_sequence(figures, library, progress=Progress("solving"), top_k=args.top_k,
                                    feet_on_floor=True if args.feet_on_floor else None, options=options,
                                    sequence=SequenceOptions(per_frame=args.per_frame, **(
                                        {} if args.smoothing is None else {"smoothing": args.smoothing})))
    lines, status = [], 0
    for path, frame, outcome in zip(args.figures, frames, outcomes):
        line, code = _sequence_line(path, frame, outcome)
        lines.append(line + "\n")
        status = max(status, code) if 1 not in (status, code) else 1
    if args.output:
        write_atomic(args.output, "".join(lines), inputs)
    else:
        sys.stdout.write("".join(lines))
    if args.bvh:
        posed = {f: o.joints3d for f, o in zip(frames, outcomes) if isinstance(o, Result)}
        if not posed:       # the bad figures said why; a shot of skipped frames alone says it here
            if status:
                return status
            raise BadInput(args.bvh, "no frame of the shot was reconstructed: no motion to write")
        span = np.arange(frames[0], frames[-1] + 1)
        joints = np.array([posed.get(int(f), np.zeros((14, 3))) for f in span])
        have = np.array([int(f) in posed for f in span])
        shot = np.array(list(posed.values()))
        skeleton = Skeleton.fit(shot, np.median(bone_lengths(shot), axis=0))
        write_atomic(args.bvh, bvh_text(skeleton, joints, have, args.fps), inputs)
    return status


def cmd_evaluate(args):
    from .bvh import load_clip
    from .evaluate import evaluate, format_table, summarise, write_report

    options = _options(args)
    if args.sequence and args.pitch_max is not None:
        raise BadInput("--pitch-max", "does not apply with --sequence (its camera is level, CONTRACT 7.2)")
    if not args.sequence and (args.per_frame or args.frames is not None):
        raise BadInput("--per-frame" if args.per_frame else "--frames", "applies only with --sequence")
    if args.json:
        check_output(args.json, _input_files(args.library) + _input_files(args.test))
    test_files = iter_bvh_files(args.test)
    if not test_files:
        raise BadInput(", ".join(map(str, args.test)), "no BVH files to test on")
    library = open_library(args.library, step=args.step, progress=Progress("reading"))
    shared = {p.name for p in test_files} & set(library.source_names)
    if shared:
        raise BadInput(sorted(shared)[0], "is both in the library and in the test set (CONTRACT §7)")
    clips = [load_clip(p) for p in test_files]
    if args.sequence:
        return _evaluate_sequence(args, library, clips, options)
    t0 = time.perf_counter()
    records = evaluate(library, clips, seed=args.seed, every=args.every, feet_on_floor=args.feet_on_floor,
                       options=options, with_camera=args.with_camera, progress=Progress("clip"),
                       no_lengths=args.no_lengths, pitch_max=args.pitch_max)
    summary = summarise(records)
    print(f"library: {len(library)} postures; test: {len(records)} figures from {len(clips)} clips; "
          f"seed {args.seed}; method {args.method}; {time.perf_counter() - t0:.1f} s")
    print(format_table(summary))
    if args.json:
        meta = _report_meta(args, library, every=args.every, no_lengths=args.no_lengths, pitch_max=args.pitch_max)
        write_report(args.json, summary, records, meta, _input_files(args.library) + _input_files(args.test))
    return 0


def _report_meta(args, library, **mode) -> dict:
    """What an evaluation report records of its run: the inputs and options, then the mode's own."""
    return {"library": list(map(str, args.library)), "test": list(map(str, args.test)), "seed": args.seed,
            "step": args.step, "feet_on_floor": args.feet_on_floor, "library_postures": len(library),
            "method": args.method, "with_camera": args.with_camera, **mode}


def _evaluate_sequence(args, library, clips, options):
    """evaluate --sequence: the sequence protocol (CONTRACT 7.2), each test clip one shot."""
    from .evaluate import write_report
    from .sequence_protocol import evaluate_sequences, format_table, summarise

    modes = ("sequence", "per-frame") if args.per_frame else ("sequence",)
    t0 = time.perf_counter()
    scores = evaluate_sequences(library, clips, seed=args.seed, modes=modes, max_frames=args.frames,
                                with_camera=args.with_camera, options=options,
                                feet_on_floor=True if args.feet_on_floor else None, progress=Progress("clip"))
    for score in scores:
        if score.error:
            print(f"error: {score.source} ({score.mode}): the shot failed: {score.error}", file=sys.stderr)
    summary = summarise(scores)
    print(f"library: {len(library)} postures; test: {summary[modes[0]]['overall']['frames']} frames at 30 fps "
          f"from {len(clips)} clips; seed {args.seed}; method {args.method}; {time.perf_counter() - t0:.1f} s")
    print(format_table(summary))
    if args.json:
        meta = _report_meta(args, library, sequence=True, modes=list(modes), frames=args.frames)
        write_report(args.json, summary, [f for s in scores for f in s.frame_scores], meta,
                     _input_files(args.library) + _input_files(args.test))
    return 0


def cmd_detect(args):
    """Joint markers found by the optional 2D pose detector (core.detect), one figure per image or frame."""
    from .detect import detect_files

    return detect_files(args.inputs, args.output, box=args.box, every=args.every, progress=Progress("detect"))


def cmd_demo(args):
    """Reconstruct a small figure made on the spot against the built-in library (the quick check)."""
    from .figure import parse_figure
    from .reconstruct import reconstruct, result_to_dict

    library = open_library([BUILTIN])
    figure = {
        "format": "posture-figure/1", "image": {"width": 1000, "height": 1000}, "root_direction": "front-left",
        "joints": {"pelvis": [500, 560], "neck": [505, 300], "left_shoulder": [570, 320],
                   "left_elbow": [640, 420], "left_wrist": [700, 330], "right_shoulder": [445, 315],
                   "right_elbow": [410, 430], "right_wrist": [430, 540], "left_hip": [545, 565],
                   "left_knee": [560, 730], "left_ankle": [565, 900], "right_hip": [460, 555],
                   "right_knee": [430, 720], "right_ankle": [420, 890]},
    }
    result = reconstruct(parse_figure(figure, "demo figure"), library)
    print(json.dumps(result_to_dict(result, "demo figure"), indent=1))
    print(f"built-in library: {len(library)} postures; pivotal {result.pivotal} ({result.pivotal_source}); "
          f"{sum(result.timings_ms.values()):.1f} ms", file=sys.stderr)
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors on one line (the contract's bad-input message), exit 2."""

    def error(self, message):
        self.exit(2, f"error: {self.prog}: {' '.join(message.split())} (see --help)\n")


def _count(text: str) -> int:
    """A whole number from 1 to 10^9 (--step, --every, --top-k)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if not 1 <= value <= 10**9:
        raise argparse.ArgumentTypeError(f"must be from 1 to 1000000000, not {text}")
    return value


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not np.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, not {text}")
    return value


def _within(lo: float, hi: float, what: str):
    """An argparse type: a finite number from lo to hi, `what` naming the range in the message."""
    def parse(text: str) -> float:
        value = _finite(text)
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"must be from {what}, not {text}")
        return value
    return parse


_pitch = _within(0.0, 80.0, "0 to 80 degrees")   # a camera looking down by more sees no person's posture
_pitch_either_way = _within(-80.0, 80.0, "-80 to 80 degrees")
_fps = _within(0.001, 1000.0, "0.001 to 1000 frames per second")
_smoothing = _within(0.0, 100.0, "0 (none) to 100 frames")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m core",
                                     description="Posture: 3D human posture from a single image (Chiu et al.).")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("build-library", help="build a posture library from motion capture")
    p.add_argument("sources", nargs="+", metavar="SRC",
                   help="BVH files or folders, posture-positions/1 .npz files, or 'builtin'")
    p.add_argument("-o", "--output", required=True, metavar="LIB.npz")
    p.add_argument("--map", metavar="MAP.json", help="joint names of an unusual skeleton")
    p.add_argument("--step", type=_count, default=1, help="keep every N-th frame (default 1)")
    p.add_argument("--unit", help="metres per BVH unit, or m, cm, mm, in, ft (default: guessed from the height)")
    p.set_defaults(run=cmd_build_library)

    p = sub.add_parser("reconstruct", help="reconstruct figures (posture-figure/1) into posture-result/1 lines")
    p.add_argument("figures", nargs="+", metavar="FIGURE.json")
    p.add_argument("--library", required=True, metavar="LIB.npz", help="a library file or 'builtin'")
    p.add_argument("-o", "--output", metavar="OUT.jsonl", help="default: standard output")
    p.add_argument("--top-k", type=_count, default=10, help="candidates listed per figure (default 10)")
    p.add_argument("--feet-on-floor", action="store_true", help="apply the feet-floor constraint to every figure")
    p.add_argument("--method", choices=METHODS, default="posture",
                   help="posture (default: re-ranked retrieval, probabilistic depths) or paper (as printed)")
    p.add_argument("--assumed-focal", type=_finite, metavar="F",
                   help="a figure without a camera: assume a focal length of F image sizes (posture: 3; 0: none)")
    p.add_argument("--camera-pitch", type=_pitch_either_way, metavar="DEG",
                   help="the camera's pitch in degrees, positive looking down (0: a level camera), for figures "
                        "whose camera gives none (default: estimated)")
    p.add_argument("--ignore-detector-3d", action="store_true",
                   help="leave out the figures' detector_joints3d (a detector's own 3D guess, which otherwise "
                        "weighs on the depths)")
    p.set_defaults(run=cmd_reconstruct)

    p = sub.add_parser("reconstruct-sequence",
                       help="reconstruct the figures of one shot, in frame order, coherent in time")
    p.add_argument("figures", nargs="+", metavar="FIGURE.json")
    p.add_argument("--library", required=True, metavar="LIB.npz", help="a library file or 'builtin'")
    p.add_argument("-o", "--output", metavar="OUT.jsonl", help="default: standard output")
    p.add_argument("--bvh", metavar="OUT.bvh", help="also write the shot as a BVH file (frames from the first "
                                                    "figure's frame number to the last's)")
    p.add_argument("--fps", type=_fps, default=30.0, help="the BVH's frames per second (default 30)")
    p.add_argument("--feet-on-floor", action="store_true", help="apply the feet-floor constraint to every frame")
    p.add_argument("--smoothing", type=_smoothing, metavar="S",
                   help="smooth rotations over a Gaussian of S frames (default: sequence mode's, 1.5; 0: none)")
    p.add_argument("--per-frame", action="store_true", help="every frame on its own, as reconstruct does")
    p.add_argument("--top-k", type=_count, default=10, help="candidates listed per frame (default 10)")
    p.add_argument("--method", choices=METHODS, default="posture", help="posture (default) or paper")
    p.add_argument("--assumed-focal", type=_finite, metavar="F",
                   help="a figure without a camera: assume a focal length of F image sizes (posture: 3; 0: none)")
    p.add_argument("--camera-pitch", type=_pitch_either_way, metavar="DEG",
                   help="the camera's pitch in degrees, positive looking down (0: a level camera), for figures "
                        "whose camera gives none (default: estimated)")
    p.add_argument("--ignore-detector-3d", action="store_true",
                   help="leave out the figures' detector_joints3d (a detector's own 3D guess)")
    p.set_defaults(run=cmd_reconstruct_sequence)

    p = sub.add_parser("evaluate", help="the evaluation protocol of CONTRACT §7 on motion capture")
    p.add_argument("--library", nargs="+", required=True, metavar="SRC",
                   help="a library file, 'builtin', or BVH files/folders to build one from")
    p.add_argument("--test", nargs="+", required=True, metavar="SRC", help="BVH files or folders to test on")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", metavar="OUT", help="write the summary and every figure's scores")
    p.add_argument("--step", type=_count, default=1, help="library: keep every N-th frame")
    p.add_argument("--every", type=_count, default=10,
                   help="test: every N-th frame (default 10; not with --sequence)")
    p.add_argument("--feet-on-floor", action="store_true")
    p.add_argument("--method", choices=METHODS, default="posture", help="posture (default) or paper")
    p.add_argument("--with-camera", action="store_true",
                   help="beyond the protocol: give each figure its true focal length and principal point")
    p.add_argument("--assumed-focal", type=_finite, metavar="F",
                   help="a figure without a camera: assume a focal length of F image sizes (posture: 3; 0: none)")
    p.add_argument("--no-lengths", action="store_true",
                   help="figures without segment_lengths (the photo protocol); nRMSE after a least-squares scale")
    p.add_argument("--camera-pitch", type=_pitch_either_way, metavar="DEG",
                   help="the camera's pitch in degrees, positive looking down (0: a level camera), for figures "
                        "whose camera gives none (default: estimated)")
    p.add_argument("--pitch-max", type=_pitch, metavar="DEG",
                   help="tilt each camera by a pitch drawn in [-min(5, DEG), DEG] degrees, positive looking down "
                        "(15: the tilted case of CONTRACT 7.1)")
    p.add_argument("--sequence", action="store_true",
                   help="the sequence protocol (CONTRACT 7.2): each test clip one shot at 30 fps (every fps/30-th "
                        "frame, so --every does not apply) seen by one panning camera, without segment_lengths; "
                        "a table per clip: PA-MPJPE, depth signs, acceleration error, flips per second")
    p.add_argument("--per-frame", action="store_true",
                   help="with --sequence: also per-frame reconstruct on the same figures, side by side")
    p.add_argument("--frames", type=_count, metavar="N",
                   help="with --sequence: only the first N frames (at 30 fps) of each clip, for quick runs")
    p.set_defaults(run=cmd_evaluate)

    p = sub.add_parser("detect", help="find the 14 joint markers on images and movie frames "
                                      "(the optional 2D pose detector: make setup-detect)")
    p.add_argument("inputs", nargs="+", metavar="IMAGE_OR_MOVIE", help="images, movies, or folders of them")
    p.add_argument("-o", "--output", required=True, metavar="OUT_DIR",
                   help="the folder for the posture-figure/1 files (created if missing)")
    p.add_argument("--box", nargs=4, type=_finite, metavar=("X0", "Y0", "X1", "Y1"),
                   help="the person inside this pixel box (default: the most prominent person); in a movie, "
                        "on the first frame, then the person of the previous frame")
    p.add_argument("--every", type=_count, default=1, help="a movie's every N-th frame (default 1)")
    p.set_defaults(run=cmd_detect)

    p = sub.add_parser("demo", help="reconstruct a sample figure against the built-in library")
    p.set_defaults(run=cmd_demo)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    # degenerate input is refused or reported per figure, and every output is checked finite:
    # numpy's warnings on the way would only be noise on standard error
    warnings.simplefilter("ignore", RuntimeWarning)
    np.seterr(all="ignore")
    try:
        return args.run(args)
    except BadInput as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except Exception as exc:  # an internal failure, not the user's: say so, briefly
        print(" ".join(f"internal error: {exc.__class__.__name__}: {exc} (please report it)".split()), file=sys.stderr)
        return 1
