"""The command line of CONTRACT §6: build-library, reconstruct, evaluate.

Exit status 0 on success, 2 on bad input (one line on stderr naming the file
and the problem), 1 on an internal failure. Output files are written
atomically, and only once everything they hold is known.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from .errors import BadInput
from .io import write_atomic
from .reconstruct import METHODS

BUILTIN = "builtin"


def _read_map(path):
    if path is None:
        return None
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise BadInput(path, f"cannot read the joint map ({exc.strerror or exc})") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise BadInput(path, f"malformed JSON ({exc})") from None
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


def open_library(sources, joint_map=None, step=1, unit=None, allow_build=True):
    """`builtin`, a library file, or (allow_build) motion capture to build a library from."""
    from .builtin import load_builtin_library
    from .library import build_library, load_library

    if list(map(str, sources)) == [BUILTIN]:
        return load_builtin_library()
    if len(sources) == 1 and Path(sources[0]).suffix.lower() == ".npz" and _is_library(sources[0]):
        return load_library(sources[0])
    if not allow_build:
        raise BadInput(sources[0], "not a posture library file (build one with build-library)")
    return build_library(sources, joint_map=joint_map, step=step, unit=unit)


def _is_library(path) -> bool:
    """A library file holds format_version; a posture-positions/1 file does not."""
    import zipfile
    try:
        with zipfile.ZipFile(path) as z:
            return "format_version.npy" in z.namelist()
    except (OSError, zipfile.BadZipFile):
        return True  # let load_library say what is wrong with it


def cmd_build_library(args):
    from .builtin import build_builtin_library
    from .library import build_library

    t0 = time.perf_counter()
    if list(args.sources) == [BUILTIN]:
        library = build_builtin_library()
    else:
        library = build_library(args.sources, joint_map=_read_map(args.map), step=args.step, unit=_unit(args.unit))
    library.save(args.output)
    print(f"{args.output}: {len(library)} postures from {len(library.source_names)} clips "
          f"in {time.perf_counter() - t0:.2f} s", file=sys.stderr)
    return 0


def _options(args):
    from .reconstruct import Options
    options = Options.named(args.method)
    if args.assumed_focal is not None:
        if args.assumed_focal < 0:
            raise BadInput("--assumed-focal", "must be 0 (none) or a focal length > 0 in image sizes")
        options = replace(options, assumed_focal=args.assumed_focal or None)
    return options


def cmd_reconstruct(args):
    from .figure import load_figure
    from .reconstruct import error_dict, reconstruct, result_to_dict

    options = _options(args)
    library = open_library([args.library], allow_build=False)
    lines, status = [], 0
    for path in args.figures:
        try:
            fig = load_figure(path)
            result = reconstruct(fig, library, top_k=args.top_k, feet_on_floor=True if args.feet_on_floor else None,
                                 options=options)
            lines.append(result_to_dict(result, str(path)))
        except BadInput as exc:
            print(f"error: {exc}", file=sys.stderr)
            lines.append(error_dict(str(path), str(exc)))
            status = 2
    text = "".join(json.dumps(line) + "\n" for line in lines)
    if args.output:
        write_atomic(args.output, text)
    else:
        sys.stdout.write(text)
    return status


def cmd_evaluate(args):
    from .bvh import iter_bvh_files, load_clip
    from .evaluate import evaluate, format_table, summarise, write_report

    options = _options(args)
    library = open_library(args.library, step=args.step)
    test_files = iter_bvh_files(args.test)
    shared = {p.name for p in test_files} & set(library.source_names)
    if shared:
        raise BadInput(sorted(shared)[0], "is both in the library and in the test set (CONTRACT §7)")
    clips = [load_clip(p) for p in test_files]
    t0 = time.perf_counter()
    records = evaluate(library, clips, seed=args.seed, every=args.every, feet_on_floor=args.feet_on_floor,
                       options=options, with_camera=args.with_camera)
    summary = summarise(records)
    print(f"library: {len(library)} postures; test: {len(records)} figures from {len(clips)} clips; "
          f"seed {args.seed}; method {args.method}; {time.perf_counter() - t0:.1f} s")
    print(format_table(summary))
    if args.json:
        meta = {"library": list(map(str, args.library)), "test": list(map(str, args.test)), "seed": args.seed,
                "every": args.every, "step": args.step, "feet_on_floor": args.feet_on_floor,
                "library_postures": len(library), "method": args.method,
                "with_camera": args.with_camera}
        write_report(args.json, summary, records, meta)
    return 0


def cmd_demo(args):
    """Reconstruct a small figure made on the spot against the built-in library (the quick check)."""
    from .builtin import load_builtin_library
    from .figure import parse_figure
    from .reconstruct import reconstruct, result_to_dict

    library = load_builtin_library()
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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m core",
                                     description="Posture: 3D human posture from a single image (Chiu et al.).")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("build-library", help="build a posture library from motion capture")
    p.add_argument("sources", nargs="+", metavar="SRC",
                   help="BVH files or folders, posture-positions/1 .npz files, or 'builtin'")
    p.add_argument("-o", "--output", required=True, metavar="LIB.npz")
    p.add_argument("--map", metavar="MAP.json", help="joint names of an unusual skeleton")
    p.add_argument("--step", type=int, default=1, help="keep every N-th frame (default 1)")
    p.add_argument("--unit", help="metres per BVH unit, or m, cm, mm, in, ft (default: guessed from the height)")
    p.set_defaults(run=cmd_build_library)

    p = sub.add_parser("reconstruct", help="reconstruct figures (posture-figure/1) into posture-result/1 lines")
    p.add_argument("figures", nargs="+", metavar="FIGURE.json")
    p.add_argument("--library", required=True, metavar="LIB.npz", help="a library file or 'builtin'")
    p.add_argument("-o", "--output", metavar="OUT.jsonl", help="default: standard output")
    p.add_argument("--top-k", type=int, default=10, help="candidates listed per figure (default 10)")
    p.add_argument("--feet-on-floor", action="store_true", help="apply the feet-floor constraint to every figure")
    p.add_argument("--method", choices=METHODS, default="posture",
                   help="posture (default: re-ranked retrieval, probabilistic depths) or paper (as printed)")
    p.add_argument("--assumed-focal", type=float, metavar="F",
                   help="a figure without a camera: assume a focal length of F image sizes (posture: 3; 0: none)")
    p.set_defaults(run=cmd_reconstruct)

    p = sub.add_parser("evaluate", help="the evaluation protocol of CONTRACT §7 on motion capture")
    p.add_argument("--library", nargs="+", required=True, metavar="SRC",
                   help="a library file, 'builtin', or BVH files/folders to build one from")
    p.add_argument("--test", nargs="+", required=True, metavar="SRC", help="BVH files or folders to test on")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", metavar="OUT", help="write the summary and every figure's scores")
    p.add_argument("--step", type=int, default=1, help="library: keep every N-th frame")
    p.add_argument("--every", type=int, default=10, help="test: every N-th frame (default 10)")
    p.add_argument("--feet-on-floor", action="store_true")
    p.add_argument("--method", choices=METHODS, default="posture", help="posture (default) or paper")
    p.add_argument("--with-camera", action="store_true",
                   help="beyond the protocol: give each figure its true focal length and principal point")
    p.add_argument("--assumed-focal", type=float, metavar="F",
                   help="a figure without a camera: assume a focal length of F image sizes (posture: 3; 0: none)")
    p.set_defaults(run=cmd_evaluate)

    p = sub.add_parser("demo", help="reconstruct a sample figure against the built-in library")
    p.set_defaults(run=cmd_demo)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    for name in ("step", "every", "top_k"):
        if getattr(args, name, 1) < 1:
            print(f"error: --{name.replace('_', '-')} must be at least 1", file=sys.stderr)
            return 2
    try:
        return args.run(args)
    except BadInput as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except Exception as exc:  # an internal failure, not the user's: say so, briefly
        print(f"internal error: {exc.__class__.__name__}: {exc} (please report it)", file=sys.stderr)
        return 1
