"""The command line under random bad input (CONTRACT §3-6): every case ends in exit 0 with strict,
finite JSON, or exit 2 with one line per bad input; never exit 1, a traceback or a clobbered file.

Hypothesis mutates figures, libraries, BVH text and options, and runs them in process through
`core.cli.main(argv)`; a few cases also run as a real subprocess.
"""

import io
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from core.body import JOINTS, plane_to_pixels, view_angle, view_rotation
from core.library import PostureLibrary
from tests.bvh_text import CMU_HUMANOID, channel_count, make_bvh_text
from tests.cli_run import run_main
from tests.postures import random_postures

ROOT = Path(__file__).resolve().parents[1]
PREVIOUS = "previous\n"
FUZZ = settings(max_examples=40, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

_POSTURES = random_postures(200, seed=11)
_LIBRARY = PostureLibrary.from_joints(_POSTURES, "fuzz")


def valid_figure(i=3, k=2, scale=300.0, **extra) -> dict:
    truth = _LIBRARY.joints[i].astype(float) @ view_rotation(view_angle(k)).T
    pts = plane_to_pixels(truth[:, :2] * scale) + 500
    return {"format": "posture-figure/1", "image": {"width": 1000, "height": 1000}, "root_direction": k,
            "joints": {n: [float(p[0]), float(p[1])] for n, p in zip(JOINTS, pts)}, **extra}


def _strict(text: str):
    """Parse one JSON line as a strict parser would: NaN and Infinity are not JSON."""
    def refuse(name):
        raise AssertionError(f"non-finite number {name} in the output")
    return json.loads(text, parse_constant=refuse)


def _finite_numbers(value):
    if isinstance(value, dict):
        return all(_finite_numbers(v) for v in value.values())
    if isinstance(value, list):
        return all(_finite_numbers(v) for v in value)
    return not isinstance(value, float) or math.isfinite(value)


def snapshot(folder: Path) -> dict:
    return {p.name: (p.is_symlink(), p.is_file() and p.read_bytes()) for p in sorted(folder.iterdir())}


def assert_contract(status, stdout, stderr, n_inputs=1, out_file=None, before=None, folder=None):
    """The contract's outcome: 0 with finite strict JSON, or 2 with one line per bad input."""
    assert "Traceback" not in stderr, stderr
    assert status in (0, 2), (status, stderr)
    lines = stderr.strip().splitlines()
    if status == 2:
        assert 1 <= len(lines) <= n_inputs and all(line.startswith("error: ") for line in lines), stderr
    else:
        assert not lines, stderr
    text = out_file.read_text() if out_file is not None else stdout
    for line in ([] if text == PREVIOUS else text.splitlines()):
        data = _strict(line)
        assert _finite_numbers(data)
        if "error" not in data:
            assert all(len(p) == 3 for p in data["joints3d"].values())
    if before is not None and status != 0:
        # a failed run changes no path that existed, but the batch's output: it carries the
        # error lines (CONTRACT §4)
        after = snapshot(folder)
        keep = {k for k in before if out_file is None or k != out_file.name}
        assert {k: after.get(k) for k in keep} == {k: before[k] for k in keep}


# ------------------------------------------------------------------ strategies

json_leaf = st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12), st.integers(10**300, 10**420),
                      st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                      st.sampled_from([1e300, -1e300, 5e-324, 1e20, 0.0, -0.0, 1e-6, 2.0, "²", "auto", "left"]))
json_value = st.recursive(json_leaf, lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=6), c,
                                                                                          max_size=3), max_leaves=6)
pixel = st.one_of(st.floats(-2000, 3000), st.sampled_from([-1e5, 4e5, 1e50, 1e300, -1e300, 0.0]))
point = st.one_of(st.none(), st.tuples(pixel, pixel).map(list), json_value)

_FIELDS = ["joint", "root_direction", "image", "camera", "segment_lengths", "person_height", "marker_noise_px",
           "feet_on_floor", "format", "detector_joints3d", "extra"]


@st.composite
def mutated_figure(draw):
    """A valid figure with a few of its fields replaced by plausible or hostile values."""
    fig = valid_figure(i=draw(st.integers(0, 199)), k=draw(st.integers(1, 8)),
                       scale=draw(st.sampled_from([300.0, 30.0, 3.0, 1e-3])))
    for field in draw(st.lists(st.sampled_from(_FIELDS), min_size=1, max_size=3)):
        if field == "joint":
            fig["joints"][draw(st.sampled_from(JOINTS))] = draw(point)
        elif field == "root_direction":
            fig["root_direction"] = draw(st.one_of(st.integers(-2, 10), json_value))
        elif field == "image":
            side = st.one_of(st.floats(0.5, 5000), st.sampled_from([1, 2, 1e308, 0, -5]), json_leaf)
            fig["image"] = draw(st.one_of(st.fixed_dictionaries({"width": side, "height": side}), json_value))
        elif field == "camera":
            focal = st.one_of(st.floats(0.1, 1e5), st.sampled_from([5e-324, 1, 10, 300, 1e308]), json_leaf)
            pp = st.one_of(st.tuples(pixel, pixel).map(list), st.just([0.0, 0.0]), json_value)
            pitch = st.one_of(st.floats(-90, 90), st.sampled_from([1e308, -1e-300, 80.0, -80.0]), json_leaf)
            fig["camera"] = draw(st.one_of(st.fixed_dictionaries({"focal_px": focal, "principal_point": pp}),
                                           st.fixed_dictionaries({"focal_px": focal, "principal_point": pp,
                                                                  "pitch_deg": pitch}),
                                           json_value))
        elif field == "segment_lengths":
            length = st.one_of(st.floats(1e-3, 10), st.sampled_from([1e20, 1e-300, 0, -1]), json_leaf)
            fig["segment_lengths"] = draw(st.one_of(
                st.dictionaries(st.sampled_from(["torso", "upper_arm", "left_lower_leg", "tail"]), length,
                                max_size=3), json_value))
        elif field == "person_height":
            fig["person_height"] = draw(st.one_of(st.floats(1e-3, 300), st.sampled_from([1e20, 1e-300, 0, -1.7]),
                                                  json_leaf))
        elif field == "marker_noise_px":
            fig["marker_noise_px"] = draw(st.one_of(st.floats(1e-3, 500), st.sampled_from([1e20, 5e-324, 0, -2.0, 1e6]),
                                                    json_leaf))
        elif field == "feet_on_floor":
            fig["feet_on_floor"] = draw(st.one_of(st.booleans(), json_leaf))
        elif field == "detector_joints3d":
            coordinate = st.one_of(st.floats(-3, 3), st.sampled_from([1e20, -1e300, 0.0]), json_leaf)
            guess = st.one_of(st.none(), st.tuples(coordinate, coordinate, coordinate).map(list), json_value)
            names = st.sampled_from(JOINTS + ("head_top", "tail"))
            fig["detector_joints3d"] = draw(st.one_of(
                st.fixed_dictionaries({n: guess for n in JOINTS}), st.dictionaries(names, guess, max_size=3),
                json_value))
        elif field == "format":
            fig["format"] = draw(json_leaf)
        else:
            fig[draw(st.text(min_size=1, max_size=6))] = draw(json_value)
    text = json.dumps(fig)
    damage = draw(st.sampled_from(["none"] * 6 + ["truncate", "bytes", "duplicate", "deep"]))
    if damage == "truncate":
        return text[:draw(st.integers(0, len(text) - 1))].encode()
    if damage == "bytes":
        return draw(st.binary(min_size=1, max_size=64)) + text.encode()
    if damage == "duplicate":
        return text.replace('"joints"', '"format": "posture-figure/1", "joints"', 1).replace(
            '{"format"', '{"format": 1, "format"', 1).encode()
    if damage == "deep":
        return ("[" * 50000 + "]" * 50000).encode()
    return text.encode()


@st.composite
def plausible_figure(draw):
    """A contract-valid figure at an odd size, place, camera or set of hidden joints: it must be
    reconstructed (exit 0), or refused with a reason (too few limbs visible)."""
    width, height = draw(st.floats(16, 6000)), draw(st.floats(16, 6000))
    i, k = draw(st.integers(0, 199)), draw(st.integers(1, 8))
    truth = _LIBRARY.joints[i].astype(float) @ view_rotation(view_angle(k) + draw(st.floats(-0.4, 0.4))).T
    pts = plane_to_pixels(truth[:, :2])
    pts -= pts.min(axis=0)
    size = draw(st.floats(0.05, 1.0)) * min(width, height) / max(np.ptp(pts, axis=0).max(), 1e-9)
    pts = pts * size + [draw(st.floats(0, 1)) * (width - np.ptp(pts[:, 0]) * size),
                        draw(st.floats(0, 1)) * (height - np.ptp(pts[:, 1]) * size)]
    pts += draw(st.floats(0, 3)) * np.random.default_rng(draw(st.integers(0, 99))).normal(size=pts.shape)
    joints = {n: [float(p[0]), float(p[1])] for n, p in zip(JOINTS, pts)}
    for name in draw(st.lists(st.sampled_from(JOINTS[2:]), max_size=4)):
        joints[name] = None
    fig = {"format": "posture-figure/1", "image": {"width": width, "height": height},
           "root_direction": draw(st.one_of(st.integers(1, 8), st.just("auto"))), "joints": joints,
           "feet_on_floor": draw(st.booleans())}
    if draw(st.booleans()):
        extent = float(np.ptp(pts, axis=0).max())
        fig["camera"] = {"focal_px": draw(st.floats(0.25, 50)) * max(extent, width, height),
                         "principal_point": [draw(st.floats(0, width)), draw(st.floats(0, height))]}
        if draw(st.booleans()):
            fig["camera"]["pitch_deg"] = draw(st.floats(-80, 80))
    if draw(st.booleans()):
        fig["segment_lengths"] = {n: draw(st.floats(0.1, 0.6)) * 10 ** draw(st.integers(-3, 6))
                                  for n in draw(st.lists(st.sampled_from(["torso", "upper_arm", "lower_leg",
                                                                          "left_upper_leg"]), min_size=1,
                                                         max_size=4, unique=True))}
    if draw(st.booleans()):
        fig["person_height"] = draw(st.floats(0.5, 2.2)) * 10 ** draw(st.integers(-3, 6))
    if draw(st.booleans()):
        fig["marker_noise_px"] = draw(st.floats(0.5, 80.0))
    if draw(st.booleans()):      # a detector's 3D guess: the truth at any scale, noisy, a few joints unguessed
        noise = draw(st.floats(0, 0.3)) * np.random.default_rng(draw(st.integers(0, 99))).normal(size=truth.shape)
        guess = (truth + noise) * 10 ** draw(st.integers(-3, 3))
        unknown = draw(st.lists(st.sampled_from(JOINTS), max_size=3))
        fig["detector_joints3d"] = {n: None if n in unknown else [float(v) for v in p] for n, p in zip(JOINTS, guess)}
    return json.dumps(fig).encode()


@st.composite
def mutated_library(draw):
    """A library file whose arrays or bytes were tampered with."""
    buf = io.BytesIO()
    arrays = {"format_version": np.int64(1), "bins": np.int64(_LIBRARY.bins), "joints": _LIBRARY.joints,
              "codes": _LIBRARY.codes, "source_names": np.array(_LIBRARY.source_names),
              "source_index": _LIBRARY.source_index, "frame": _LIBRARY.frame}
    how = draw(st.sampled_from(["field", "drop", "truncate", "flip", "degenerate", "npy"]))
    if how == "field":
        name = draw(st.sampled_from(sorted(arrays)))
        arrays[name] = draw(st.sampled_from([np.array("x"), np.arange(3), np.float64(2.5), np.zeros((2, 2)),
                                             np.array(["a", "b"]), np.int64(0), np.int64(10**12)]))
    elif how == "drop":
        arrays.pop(draw(st.sampled_from(sorted(arrays))))
    elif how == "degenerate":
        arrays["joints"] = np.zeros_like(_LIBRARY.joints)
    if how == "npy":
        np.save(buf, _LIBRARY.joints)
    else:
        np.savez(buf, **arrays)
    raw = bytearray(buf.getvalue())
    if how == "truncate":
        raw = raw[:draw(st.integers(0, len(raw) - 1))]
    elif how == "flip":
        for _ in range(draw(st.integers(1, 8))):
            raw[draw(st.integers(0, len(raw) - 1))] = draw(st.integers(0, 255))
    return bytes(raw)


@st.composite
def mutated_bvh(draw):
    rng = np.random.default_rng(draw(st.integers(0, 1000)))
    motion = rng.uniform(-15, 15, (6, channel_count(CMU_HUMANOID)))
    motion[:, :3] = [0, 95, 0]
    lines = make_bvh_text(CMU_HUMANOID, motion).splitlines()
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(lines) - 1))
        how = draw(st.sampled_from(["delete", "token", "root"]))
        if how == "delete":
            del lines[i]
        elif how == "token":
            words = lines[i].split() or [""]
            words[draw(st.integers(0, len(words) - 1))] = draw(st.sampled_from(
                ["nan", "inf", "1e30", "-1e308", "0", "x", "{", "}", "JOINT", "End", "-3"]))
            lines[i] = " ".join(words)
        else:
            j = next(n for n, line in enumerate(lines) if line.strip().startswith("Frame Time")) + 1
            vals = lines[j].split()
            vals[draw(st.integers(0, 2))] = draw(st.sampled_from(["1e30", "1e300", "-1e30"]))
            lines[j] = " ".join(vals)
    return "\n".join(lines) + "\n"


@st.composite
def shot_figure(draw):
    """A figure of a shot: mutated_figure's, with a frame number and a skip mark now and then."""
    raw = draw(mutated_figure())
    try:
        data = json.loads(raw)
    except (ValueError, RecursionError):
        return raw
    if isinstance(data, dict):
        if draw(st.booleans()):
            data["frame"] = draw(st.one_of(st.integers(-3, 40), st.sampled_from([10**9, 10**10]), json_leaf))
        if draw(st.integers(0, 3)) == 0:
            data["skip"] = draw(st.one_of(st.booleans(), json_leaf))
    return json.dumps(data).encode()


def sequence_options(draw, hostile=True):
    """reconstruct-sequence's own options, plausible (and hostile)."""
    argv = []
    if draw(st.booleans()):
        argv += ["--fps", draw(st.sampled_from(["24", "0.5"] + (["0", "-1", "nan", "1e9", "x"] if hostile else [])))]
    if draw(st.booleans()):
        argv += ["--smoothing", draw(st.sampled_from(["0", "2.5", "100"] + (["-1", "inf", "1e300"] if hostile else [])))]
    for flag in ("--per-frame", "--feet-on-floor") if hostile else ("--feet-on-floor",):   # --per-frame: no --bvh
        if draw(st.integers(0, 3)) == 0:
            argv.append(flag)
    return argv


def bvh_is_sound(path: Path, frames: int | None = None) -> bool:
    """A written BVH reads back through core's reader with finite numbers only."""
    from core.bvh import forward_kinematics, parse_bvh
    motion = parse_bvh(path.read_text(), str(path))
    return np.isfinite(forward_kinematics(motion)).all() and (frames is None or motion.n_frames == frames)


# ------------------------------------------------------------------ properties

def write_case(folder: Path, figures) -> tuple:
    """The test library and the figures' bytes as files in `folder`: (library path, figure paths)."""
    lib = folder / "lib.npz"
    _LIBRARY.save(lib)
    paths = [folder / f"fig{n}.json" for n in range(len(figures))]
    for path, raw in zip(paths, figures):
        path.write_bytes(raw)
    return lib, paths


@FUZZ
@given(figures=st.lists(mutated_figure(), min_size=1, max_size=3),
       top_k=st.sampled_from(["1", "10", "32", "33", "0", "1e20"]),
       focal=st.sampled_from([None, "0", "3", "nan", "inf", "1e308", "-1"]),
       feet=st.booleans())
def test_reconstruct_fuzzed_figures(figures, top_k, focal, feet):
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        lib, paths = write_case(d, figures)
        out = d / "out.jsonl"
        out.write_text(PREVIOUS)
        before = snapshot(d)
        argv = ["reconstruct", *paths, "--library", lib, "-o", out, "--top-k", top_k]
        argv += ["--assumed-focal", focal] if focal is not None else []
        argv += ["--feet-on-floor"] if feet else []
        status, stdout, stderr = run_main(argv)
        assert_contract(status, stdout, stderr, len(paths), out_file=out, before=before, folder=d)
        if out.read_text() != PREVIOUS:      # written: one line per figure, in order
            lines = out.read_text().splitlines()
            assert [_strict(line)["figure"] for line in lines] == list(map(str, paths))


@settings(FUZZ, max_examples=60)
@given(figures=st.lists(plausible_figure(), min_size=1, max_size=2), method=st.sampled_from(["posture", "paper"]))
def test_reconstruct_plausible_figures(figures, method):
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        lib, paths = write_case(d, figures)
        status, stdout, stderr = run_main(["reconstruct", *paths, "--library", lib, "--method", method])
        assert_contract(status, stdout, stderr, len(paths))
        assert status == 0 or "fewer than two limb segments" in stderr, stderr


@FUZZ
@given(raw=mutated_library())
def test_reconstruct_with_fuzzed_library(raw):
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        lib, fig = d / "lib.npz", d / "fig.json"
        lib.write_bytes(raw)
        fig.write_text(json.dumps(valid_figure()))
        status, stdout, stderr = run_main(["reconstruct", fig, "--library", lib])
        assert_contract(status, stdout, stderr)


@FUZZ
@given(raw=mutated_library())
def test_build_library_from_fuzzed_positions(raw):
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        src, out = d / "pos.npz", d / "out.npz"
        src.write_bytes(raw)
        status, stdout, stderr = run_main(["build-library", src, "-o", out])
        assert "Traceback" not in stderr and status in (0, 2), (status, stderr)
        if status == 2:
            assert len(stderr.strip().splitlines()) == 1 and not out.exists()


@FUZZ
@given(text=mutated_bvh(), unit=st.sampled_from([None, "cm", "1e-300", "0", "nan", "1e300"]))
def test_build_library_from_fuzzed_bvh(text, unit):
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        src, out = d / "clip.bvh", d / "out.npz"
        src.write_text(text)
        argv = ["build-library", src, "-o", out] + (["--unit", unit] if unit else [])
        status, stdout, stderr = run_main(argv)
        assert "Traceback" not in stderr and status in (0, 2), (status, stderr)
        if status == 2:
            assert len(stderr.strip().splitlines()) == 1 and not out.exists()
        else:   # what was written is a sound library: it loads, and every posture is finite
            lib = np.load(out, allow_pickle=False)
            assert np.isfinite(lib["joints"]).all() and len(lib["joints"]) == 6


@FUZZ
@given(figures=st.lists(shot_figure(), min_size=1, max_size=4), data=st.data())
def test_reconstruct_sequence_fuzzed_figures(figures, data):
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        lib, paths = write_case(d, figures)
        out, bvh = d / "out.jsonl", d / "out.bvh"
        out.write_text(PREVIOUS)
        bvh.write_text(PREVIOUS)
        before = snapshot(d)
        argv = ["reconstruct-sequence", *paths, "--library", lib, "-o", out, "--bvh", bvh, *sequence_options(data.draw)]
        status, stdout, stderr = run_main(argv)
        assert_contract(status, stdout, stderr, len(paths), out_file=out)
        after = snapshot(d)
        assert {k: after[k] for k in before if k not in (out.name, bvh.name)} == \
            {k: v for k, v in before.items() if k not in (out.name, bvh.name)}
        if out.read_text() != PREVIOUS:      # written: one line per figure, in order, each with its frame
            lines = [_strict(line) for line in out.read_text().splitlines()]
            assert [line["figure"] for line in lines] == list(map(str, paths))
            assert all(isinstance(line["frame"], int) for line in lines)
        if bvh.read_text() != PREVIOUS:
            assert bvh_is_sound(bvh)


@settings(FUZZ, max_examples=20)
@given(n=st.integers(1, 6), skip=st.sets(st.integers(0, 5)), hidden=st.lists(st.sampled_from(JOINTS[2:]), max_size=3),
       turn=st.floats(-0.3, 0.3), smoothing=st.sampled_from(["0", "1", "3"]))
def test_reconstruct_sequence_plausible_shots(n, skip, hidden, turn, smoothing):
    """A shot of valid figures (some skipped, some joints hidden) is reconstructed, and its BVH holds
    the JSON Lines' joints."""
    from core.bvh import forward_kinematics, read_bvh
    figures = []
    for t in range(n):
        fig = valid_figure(i=3, k=2, scale=300.0, frame=t)
        truth = _LIBRARY.joints[3].astype(float) @ view_rotation(view_angle(2) + turn * t).T
        fig["joints"] = {name: [float(p[0]), float(p[1])] for name, p in
                         zip(JOINTS, plane_to_pixels(truth[:, :2] * 300.0) + 500)}
        for name in hidden:
            fig["joints"][name] = None
        if t in skip:
            fig = {"format": "posture-figure/1", "joints": {name: None for name in JOINTS}, "skip": True, "frame": t}
        figures.append(json.dumps(fig).encode())
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        lib, paths = write_case(d, figures)
        out, bvh = d / "out.jsonl", d / "out.bvh"
        status, stdout, stderr = run_main(["reconstruct-sequence", *paths, "--library", lib, "-o", out, "--bvh", bvh,
                                           "--smoothing", smoothing])
        assert_contract(status, stdout, stderr, len(paths), out_file=out if out.exists() else None)
        good = [t for t in range(n) if t not in skip]
        assert status == (0 if good else 2) or "fewer than two limb segments" in stderr, stderr
        if status == 0:
            lines = [_strict(line) for line in out.read_text().splitlines()]
            motion = read_bvh(bvh)
            positions = forward_kinematics(motion)[:, [motion.names.index(name) for name in JOINTS]]
            for line in lines:
                if "joints3d" in line:
                    np.testing.assert_allclose(positions[line["frame"]], [line["joints3d"][m] for m in JOINTS],
                                               atol=1e-6)
            assert np.isfinite(positions).all() and motion.n_frames == n


# ------------------------------------------------------------------ output paths

@pytest.mark.parametrize("kind", ["fifo", "folder", "input", "symlink to input", "missing folder", "read-only"])
def test_outputs_that_would_clobber_are_refused(tmp_path, kind):
    lib, fig = tmp_path / "lib.npz", tmp_path / "fig.json"
    _LIBRARY.save(lib)
    fig.write_text(json.dumps(valid_figure()))
    out = tmp_path / "out.jsonl"
    if kind == "fifo":
        os.mkfifo(out)
    elif kind == "folder":
        out.mkdir()
    elif kind == "input":
        out = fig
    elif kind == "symlink to input":
        out.symlink_to(lib)
    elif kind == "missing folder":
        out = tmp_path / "nowhere" / "out.jsonl"
    else:
        ro = tmp_path / "ro"
        ro.mkdir()
        out = ro / "out.jsonl"
        ro.chmod(0o500)
        if os.access(ro, os.W_OK):           # root writes anywhere: nothing to test
            pytest.skip("running as a user who can write to read-only folders")
    before = snapshot(tmp_path)
    status, stdout, stderr = run_main(["reconstruct", fig, "--library", lib, "-o", out])
    assert status == 2 and len(stderr.strip().splitlines()) == 1, stderr
    assert snapshot(tmp_path) == before


def test_a_symlink_output_is_written_through(tmp_path):
    lib, fig, target = tmp_path / "lib.npz", tmp_path / "fig.json", tmp_path / "real.jsonl"
    _LIBRARY.save(lib)
    fig.write_text(json.dumps(valid_figure()))
    target.write_text("old\n")
    link = tmp_path / "link.jsonl"
    link.symlink_to(target)
    assert run_main(["reconstruct", fig, "--library", lib, "-o", link])[0] == 0
    assert link.is_symlink() and "joints3d" in target.read_text()


def test_a_killed_writers_temporary_is_removed_and_a_live_ones_kept(tmp_path):
    lib, fig, out = tmp_path / "lib.npz", tmp_path / "fig.json", tmp_path / "out.jsonl"
    _LIBRARY.save(lib)
    fig.write_text(json.dumps(valid_figure()))
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    stale = tmp_path / f".out.jsonl.posture-{int(dead.stdout)}-abc.tmp"
    live = tmp_path / f".out.jsonl.posture-{os.getppid()}-def.tmp"
    stale.write_text("half")
    live.write_text("in progress")
    assert run_main(["reconstruct", fig, "--library", lib, "-o", out])[0] == 0
    assert not stale.exists() and live.exists() and out.exists()


# ------------------------------------------------------------------ a few real processes

@pytest.mark.parametrize("argv", [
    ["reconstruct", "{bad}", "--library", "{lib}"],
    ["reconstruct", "{good}", "--library", "{lib}", "--top-k", "x"],
    ["build-library", "{bad}", "-o", "{bad}"],
    ["evaluate", "--library", "{lib}", "--test", "{dir}/empty"],
])
def test_subprocess_one_line_exit_2(tmp_path, argv):
    lib, good, bad = tmp_path / "lib.npz", tmp_path / "good.json", tmp_path / "bad\nname.json"
    _LIBRARY.save(lib)
    good.write_text(json.dumps(valid_figure()))
    bad.write_bytes(b"\xff\xfe not a figure")
    (tmp_path / "empty").mkdir()
    args = [a.format(lib=lib, good=good, bad=bad, dir=tmp_path) for a in argv]
    proc = subprocess.run([sys.executable, "-m", "core", *args], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr, proc.stderr
