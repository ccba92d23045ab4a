"""Random bad input against the command line, counted by outcome (issue: reliability).

Runs N mutated cases (figures, contract-valid figures at odd sizes, places and cameras, libraries,
positions files, BVH text, options, shots through reconstruct-sequence with --bvh; the strategies
of tests/test_fuzz.py) through `core.cli.main` in process and prints how many ended in each outcome:
exit 0 with strict finite JSON, exit 2 with one line per bad input, and the failures the contract
forbids (exit 1, a traceback, a non-finite number, a clobbered path, a message of several lines).

    .venv/bin/python benchmarks/fuzz.py --cases 10000
"""

from __future__ import annotations

import argparse
import collections
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from hypothesis import HealthCheck, Phase, given, seed, settings, strategies as st  # noqa: E402

from tests.test_fuzz import (PREVIOUS, _strict, _finite_numbers, bvh_is_sound, mutated_bvh,  # noqa: E402
                             mutated_figure, mutated_library, plausible_figure, run_main, sequence_options,
                             shot_figure, snapshot, valid_figure, write_case)

KINDS = ("figures", "plausible", "library", "positions", "bvh", "sequence", "plausible sequence")


def outcome(status, stderr, outputs, before, after, n_inputs, bvh=None) -> str:
    if "Traceback" in stderr:
        return "traceback"
    if status not in (0, 2):
        return f"exit {status}"
    lines = stderr.strip().splitlines()
    if status == 2 and not 1 <= len(lines) <= n_inputs:
        return "exit 2, message not one line per bad input"
    for text in outputs:
        for line in text.splitlines():
            try:
                if not _finite_numbers(_strict(line)):
                    return "non-finite output"
            except (AssertionError, ValueError):
                return "non-finite or invalid JSON output"
    if status != 0 and any(after.get(k) != v for k, v in before.items()):
        return "clobbered path"
    if bvh is not None and bvh.read_text() != PREVIOUS:
        try:
            if not bvh_is_sound(bvh):
                return "non-finite BVH output"
        except Exception:
            return "unreadable BVH output"
    return f"exit {status}"


def case(data, *, kind, counts, keep=None):
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        lib, out = d / "lib.npz", d / "out.jsonl"
        n_inputs, bvh = 1, None
        if kind in ("figures", "plausible"):
            lib, paths = write_case(d, data.draw(st.lists(
                mutated_figure() if kind == "figures" else plausible_figure(), min_size=1, max_size=3)))
            # valid figures get valid options, so that their exit 2 counts the figures' own refusals
            top_k, focal = (["1", "10", "32", "33", "0"], [None, "0", "3", "nan", "inf", "1e308"]) \
                if kind == "figures" else (["1", "10", "32"], [None, "0", "3", "1.5"])
            argv = ["reconstruct", *paths, "--library", lib, "-o", out, "--top-k", data.draw(st.sampled_from(top_k))]
            focal = data.draw(st.sampled_from(focal))
            argv += ["--assumed-focal", focal] if focal else []
            argv += ["--feet-on-floor"] if data.draw(st.booleans()) else []
            n_inputs = len(paths)
        elif kind in ("sequence", "plausible sequence"):     # one shot through reconstruct-sequence, --bvh
            lib, paths = write_case(d, data.draw(st.lists(
                shot_figure() if kind == "sequence" else plausible_figure(), min_size=1, max_size=4)))
            bvh = d / "out.bvh"
            bvh.write_text(PREVIOUS)
            argv = ["reconstruct-sequence", *paths, "--library", lib, "-o", out, "--bvh", bvh,
                    *sequence_options(data.draw, hostile=kind == "sequence")]
            n_inputs = len(paths)
        elif kind == "library":
            lib.write_bytes(data.draw(mutated_library()))
            (d / "fig.json").write_text(json.dumps(valid_figure()))
            argv = ["reconstruct", d / "fig.json", "--library", lib, "-o", out]
        elif kind == "positions":
            (d / "pos.npz").write_bytes(data.draw(mutated_library()))
            out = d / "out.npz"
            argv = ["build-library", d / "pos.npz", "-o", out]
        else:
            (d / "clip.bvh").write_text(data.draw(mutated_bvh()))
            out = d / "out.npz"
            unit = data.draw(st.sampled_from([None, "cm", "1e-300", "0", "nan"]))
            argv = ["build-library", d / "clip.bvh", "-o", out] + (["--unit", unit] if unit else [])
        if out.suffix == ".jsonl":
            out.write_text(PREVIOUS)
        before = {k: v for k, v in snapshot(d).items()
                  if (k != out.name or out.suffix != ".jsonl") and (bvh is None or k != bvh.name)}
        status, stdout, stderr = run_main(argv)
        written = [stdout] + ([out.read_text()] if out.suffix == ".jsonl" and out.read_text() != PREVIOUS else [])
        result = outcome(status, stderr, written, before, snapshot(d), n_inputs, bvh)
        counts[(kind, result)] += 1
        if result not in ("exit 0", "exit 2"):
            print(f"  {kind}: {result}: {stderr.strip()[:300]}", file=sys.stderr)
            if keep:
                shutil.copytree(d, Path(keep) / f"{kind}-{sum(counts.values())}")


def _one(kind, counts, keep):
    def one(data):
        case(data, kind=kind, counts=counts, keep=keep)
    return one


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=10000, help="mutations in all, spread over the kinds")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--keep", metavar="DIR", help="copy each forbidden case's files into DIR")
    args = parser.parse_args()
    counts = collections.Counter()
    t0 = time.perf_counter()
    for n, kind in enumerate(KINDS):
        run = seed(args.seed * len(KINDS) + n)(settings(
            max_examples=args.cases // len(KINDS), database=None, deadline=None, phases=[Phase.generate],
            suppress_health_check=list(HealthCheck))(given(data=st.data())(_one(kind, counts, args.keep))))
        run()
    total = sum(counts.values())
    print(f"{total} cases in {time.perf_counter() - t0:.0f} s (seed {args.seed})")
    print("| input | outcome | cases |\n|---|---|---|")
    for (kind, result), n in sorted(counts.items()):
        print(f"| {kind} | {result} | {n} |")
    bad = sum(n for (_, r), n in counts.items() if not (r in ("exit 0", "exit 2")))
    print(f"forbidden outcomes: {bad}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
