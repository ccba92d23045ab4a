"""One regression case per bad input the fuzzing campaign found (reliability issue): each gets its
own one-line message and exit 2, or is reconstructed; a batch of good + bad + good still yields
three lines; no number written is NaN."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from core.library import PostureLibrary
from tests.bvh_text import CMU_HUMANOID, channel_count, make_bvh_text
from tests.test_fuzz import _LIBRARY, _strict, run_main, valid_figure

ROOT = Path(__file__).resolve().parents[1]
GOOD = json.dumps(valid_figure())


def _with(**changes):
    fig = valid_figure()
    for key, value in changes.items():
        if key.startswith("joint_"):
            fig["joints"][key[6:]] = value
        else:
            fig[key] = value
    return json.dumps(fig)


def _scaled(factor):
    fig = valid_figure()
    fig["joints"] = {n: [p[0] * factor, p[1] * factor] for n, p in fig["joints"].items()}
    return json.dumps(fig)


# (figure text, what the one-line message must say); None: it must be reconstructed
FIGURES = {
    "not UTF-8": (bytes(range(256)), "must be UTF-8"),
    "nested 100,000 deep": ("[" * 100000 + "]" * 100000, "nested too deeply"),
    "a 400-digit integer": (GOOD.replace(GOOD[GOOD.index("[", GOOD.index('"pelvis"')) + 1:].split(",")[0],
                                         "9" * 400, 1), "finite number"),
    "a 5000-digit integer": (GOOD.replace('"root_direction": 2', '"root_direction": ' + "9" * 5000), "digits"),
    "root_direction NaN": (GOOD.replace('"root_direction": 2', '"root_direction": NaN'), "root_direction"),
    "root_direction Infinity": (GOOD.replace('"root_direction": 2', '"root_direction": Infinity'),
                                "root_direction"),
    "root_direction a superscript": (_with(root_direction="\u00b2"), "root_direction"),
    "a 1 x 1 image": (_with(image={"width": 1, "height": 1}), "outside the 1 x 1 image"),
    "a 2 x 2 image": (_with(image={"width": 2, "height": 2}), "outside the 2 x 2 image"),
    "focal 10 px": (_with(camera={"focal_px": 10, "principal_point": [500, 500]}), "camera.focal_px"),
    "focal 5e-324": (_with(camera={"focal_px": 5e-324, "principal_point": [500, 500]}), "camera.focal_px"),
    "principal point outside": (_with(camera={"focal_px": 2000, "principal_point": [5000, -3000]}),
                                "camera.principal_point at"),
    "principal point 1e308": (_with(camera={"focal_px": 2000, "principal_point": [1e308, 1e308]}),
                              "camera.principal_point"),
    "principal point not a point": (_with(camera={"focal_px": 2000, "principal_point": [1]}),
                                    "camera.principal_point must be [u, v]"),
    "a joint at (-1e5, -1e5)": (_with(joint_left_wrist=[-1e5, -1e5]), "joint left_wrist"),
    "a stray joint without an image": (json.dumps({**json.loads(_with(joint_left_wrist=[-1e5, -1e5])),
                                                   "image": {}}), "torso lengths from the pelvis"),
    "coordinates of 1e50": (_scaled(1e50), "outside"),
    "segment lengths of 1e20": (_with(segment_lengths={"torso": 1e20}), "segment_lengths.torso"),
    "image size 1e308": (_with(image={"width": 1e308, "height": 1e308}), "image.width"),
    "image []": (_with(image=[]), "image must be an object"),
    "image 0": (_with(image=0), "image must be an object"),
    'image ""': (_with(image=""), "image must be an object"),
    "duplicate keys": (GOOD.replace('"root_direction": 2', '"root_direction": 2, "root_direction": 3'),
                       "given twice"),
    "feet_on_floor null": (_with(feet_on_floor=None), None),
    "focal 300 at the corner": (_with(camera={"focal_px": 300, "principal_point": [0, 0]}), None),
    "a valid figure far off the axis": (json.dumps({
        "format": "posture-figure/1", "image": {"width": 68.0, "height": 1718.0}, "root_direction": "auto",
        "joints": {"pelvis": [11.2, 1675.1], "neck": [11.5, 1650.0], "left_shoulder": [21.3, 1651.8],
                   "left_elbow": [17.8, 1664.1], "left_wrist": [15.6, 1675.7], "right_shoulder": [2.0, 1651.2],
                   "right_elbow": [0.6, 1665.5], "right_wrist": [1.1, 1678.2], "left_hip": [16.7, 1677.0],
                   "left_knee": [10.9, 1698.6], "left_ankle": [5.7, 1718.0], "right_hip": [6.0, 1675.7],
                   "right_knee": [1.8, 1697.3], "right_ankle": [0.0, 1715.4]},
        "camera": {"focal_px": 429.5, "principal_point": [0.0, 0.0]}}), None),
}


@pytest.fixture
def library(tmp_path):
    path = tmp_path / "lib.npz"
    _LIBRARY.save(path)
    return path


@pytest.mark.parametrize("case", sorted(FIGURES))
def test_figure(tmp_path, library, case):
    text, message = FIGURES[case]
    fig = tmp_path / "fig.json"
    fig.write_bytes(text if isinstance(text, bytes) else text.encode())
    status, out, err = run_main(["reconstruct", fig, "--library", library])
    assert "Traceback" not in err
    if message is None:
        assert status == 0, err
        assert "joints3d" in _strict(out)
    else:
        assert status == 2 and err.count("\n") == 1 and message in err and str(fig) in err, err
        assert _strict(out)["error"]


def test_a_batch_of_good_bad_good_yields_three_lines(tmp_path, library):
    good, bad, out = tmp_path / "good.json", tmp_path / "bad.json", tmp_path / "out.jsonl"
    good.write_text(GOOD)
    bad.write_bytes(bytes(range(256)))
    proc = subprocess.run([sys.executable, "-m", "core", "reconstruct", str(good), str(bad), str(good),
                           "--library", str(library), "-o", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    lines = [_strict(line) for line in out.read_text().splitlines()]
    assert ["error" in line for line in lines] == [False, True, False]


def test_an_internal_failure_is_that_figures_line_and_exit_1(tmp_path, library, monkeypatch):
    """A bug of ours (not bad input) must not end the batch: its own error line, exit 1 at the end."""
    import core.reconstruct
    real = core.reconstruct.reconstruct
    calls = []

    def flaky(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise ZeroDivisionError("float division by zero")
        return real(*args, **kwargs)
    monkeypatch.setattr(core.reconstruct, "reconstruct", flaky)
    good, out = tmp_path / "good.json", tmp_path / "out.jsonl"
    good.write_text(GOOD)
    status, _, err = run_main(["reconstruct", good, good, good, "--library", library, "-o", out])
    assert status == 1 and "internal error: ZeroDivisionError" in err and err.count("\n") == 1
    lines = [_strict(line) for line in out.read_text().splitlines()]
    assert ["error" in line for line in lines] == [False, True, False]


def test_a_non_finite_result_is_an_error_line_never_nan(tmp_path, library, monkeypatch):
    import core.reconstruct
    real = core.reconstruct.reconstruct

    def broken(*args, **kwargs):
        result = real(*args, **kwargs)
        result.joints3d[3, 1] = np.nan
        return result
    monkeypatch.setattr(core.reconstruct, "reconstruct", broken)
    good = tmp_path / "good.json"
    good.write_text(GOOD)
    status, out, err = run_main(["reconstruct", good, "--library", library])
    assert status == 1 and "not finite" in _strict(out)["error"] and "NaN" not in out


def test_a_tiny_scale_is_written_exactly(tmp_path, library):
    """Six digits of rounding would write a micrometre-scale person as zeros: the shortest repr
    round-trips, so the result is the metre-scale one times 1e-6."""
    joints = []
    for unit in (1.0, 1e-6):
        path = tmp_path / "fig.json"
        path.write_text(_with(segment_lengths={"torso": 0.5 * unit, "upper_leg": 0.45 * unit}))
        status, out, err = run_main(["reconstruct", path, "--library", library])
        assert status == 0, err
        joints.append(np.array(list(_strict(out)["joints3d"].values())))
    # to 1e-7 of the person's size: the re-ranking's float32 fits agree across units to about 1e-8
    assert np.allclose(joints[1], joints[0] * 1e-6, rtol=1e-6, atol=1e-7 * 1e-6)


@pytest.mark.parametrize("case", ["npy renamed", "bins a string", "format_version an array", "frame floats",
                                  "all zeros", "zip bomb"])
def test_library_file(tmp_path, case):
    path = tmp_path / "lib.npz"
    arrays = {"format_version": np.int64(1), "bins": np.int64(_LIBRARY.bins), "joints": _LIBRARY.joints,
              "codes": _LIBRARY.codes, "source_names": np.array(_LIBRARY.source_names),
              "source_index": _LIBRARY.source_index, "frame": _LIBRARY.frame}
    if case == "npy renamed":
        with open(path, "wb") as f:
            np.save(f, _LIBRARY.joints)
    elif case == "zip bomb":
        import zipfile
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
            with z.open("joints.npy", "w", force_zip64=True) as f:
                header = b"{'descr': '<f8', 'fortran_order': False, 'shape': (4000000, 14, 3), }".ljust(117)
                f.write(b"\x93NUMPY\x01\x00v\x00" + header + b"\n")
                for _ in range(1024):
                    f.write(bytes(1 << 20))
    else:
        if case == "bins a string":
            arrays["bins"] = np.array("seven")
        elif case == "format_version an array":
            arrays["format_version"] = np.arange(3)
        elif case == "frame floats":
            arrays["frame"] = _LIBRARY.frame.astype(float) + 0.5
        else:
            arrays["joints"] = np.zeros_like(_LIBRARY.joints)
        np.savez(path, **arrays)
    fig = tmp_path / "fig.json"
    fig.write_text(GOOD)
    runs = [["reconstruct", fig, "--library", path]]
    if case in ("npy renamed", "zip bomb", "all zeros", "frame floats"):    # also bad as positions
        runs.append(["build-library", path, "-o", tmp_path / "out.npz"])
    for argv in runs:
        status, _, err = run_main(argv)
        assert status == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert not (tmp_path / "out.npz").exists()


@pytest.mark.parametrize("case", ["unit 1e-300", "every joint on Hips", "root at 1e30", "positions of zeros"])
def test_build_library_refuses_degenerate_postures(tmp_path, case):
    motion = np.zeros((4, channel_count(CMU_HUMANOID)))
    motion[:, 1] = 95
    bvh = tmp_path / "clip.bvh"
    argv = ["build-library", bvh, "-o", tmp_path / "out.npz"]
    if case == "positions of zeros":
        bvh = tmp_path / "pos.npz"
        np.savez(bvh, joints=np.zeros((5, 14, 3)))
        argv[1] = bvh
    else:
        if case == "root at 1e30":
            motion[:, :3] = 1e30
        bvh.write_text(make_bvh_text(CMU_HUMANOID, motion))
        if case == "unit 1e-300":
            argv += ["--unit", "1e-300"]
        elif case == "every joint on Hips":
            names = ["pelvis", "neck", "left_shoulder", "left_elbow", "left_wrist", "right_shoulder",
                     "right_elbow", "right_wrist", "left_hip", "left_knee", "left_ankle", "right_hip",
                     "right_knee", "right_ankle"]
            (tmp_path / "map.json").write_text(json.dumps({n: "Hips" for n in names}))
            argv += ["--map", tmp_path / "map.json"]
    status, _, err = run_main(argv)
    assert status == 2 and err.count("\n") == 1 and "degenerate" in err and "frame 0" in err, err
    assert not (tmp_path / "out.npz").exists()


@pytest.mark.parametrize("argv, message", [
    (["--step", "100000000000000000000"], "--step"),
    (["--step", "1e20"], "--step"),
])
def test_build_library_options(tmp_path, argv, message):
    src = tmp_path / "pos.npz"
    np.savez(src, joints=_LIBRARY.joints)
    status, _, err = run_main(["build-library", src, "-o", tmp_path / "out.npz", *argv])
    assert status == 2 and err.count("\n") == 1 and message in err


@pytest.mark.parametrize("argv, message", [
    (["--assumed-focal", "nan"], "--assumed-focal"),
    (["--assumed-focal", "inf"], "--assumed-focal"),
    (["--assumed-focal", "1e308"], "--assumed-focal"),
    (["--top-k", "33"], "at most 32"),
    (["--top-k", "0"], "--top-k"),
])
def test_reconstruct_options(tmp_path, library, argv, message):
    fig = tmp_path / "fig.json"
    fig.write_text(GOOD)
    status, out, err = run_main(["reconstruct", fig, "--library", library, *argv])
    assert status == 2 and err.count("\n") == 1 and message in err and not out


def test_evaluate_on_a_folder_without_bvh(tmp_path, library):
    (tmp_path / "empty").mkdir()
    status, out, err = run_main(["evaluate", "--library", library, "--test", tmp_path / "empty"])
    assert status == 2 and "no BVH files" in err and "nan" not in out.lower()


def test_a_top_k_within_the_limit_is_honoured(tmp_path, library):
    fig = tmp_path / "fig.json"
    fig.write_text(GOOD)
    status, out, _ = run_main(["reconstruct", fig, "--library", library, "--top-k", "32"])
    assert status == 0 and len(_strict(out)["candidates"]) == 32


def test_a_name_with_a_newline_stays_on_one_line(tmp_path, library):
    fig = tmp_path / "two\nlines.json"
    fig.write_text("{")
    status, _, err = run_main(["reconstruct", fig, "--library", library])
    assert status == 2 and err.count("\n") == 1 and "\\n" in err


def test_positions_library_keeps_every_posture(tmp_path):
    src, out = tmp_path / "pos.npz", tmp_path / "lib.npz"
    np.savez(src, joints=_LIBRARY.joints, frame=np.arange(len(_LIBRARY)))
    assert run_main(["build-library", src, "-o", out])[0] == 0
    assert len(PostureLibrary.from_joints(_LIBRARY.joints)) == len(np.load(out)["joints"])
