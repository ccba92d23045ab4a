"""The command line of CONTRACT §6, run as a user runs it: exit statuses, messages, atomic output."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from core.body import JOINTS, plane_to_pixels, view_angle, view_rotation
from core.library import PostureLibrary
from core.pitch import levelled
from tests.bvh_text import CMU_HUMANOID, channel_count, make_bvh_text
from tests.postures import random_postures

ROOT = Path(__file__).resolve().parents[1]


def run(*args, cwd=ROOT):
    proc = subprocess.run([sys.executable, "-m", "core", *map(str, args)], cwd=cwd, capture_output=True, text=True)
    return proc.returncode, proc.stdout, proc.stderr


def walking_bvh(path, frames=40, seed=0):
    """A humanoid clip with random small joint rotations: the arms lowered, the legs swinging."""
    rng = np.random.default_rng(seed)
    motion = rng.uniform(-15, 15, (frames, channel_count(CMU_HUMANOID)))
    motion[:, :3] = [0, 95, 0]
    path.write_text(make_bvh_text(CMU_HUMANOID, motion))
    return path


@pytest.fixture(scope="module")
def library_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("lib") / "lib.npz"
    PostureLibrary.from_joints(random_postures(300, seed=7), "random").save(path)
    return path


def figure_file(path, library_file, i=3, k=2, **extra):
    lib = PostureLibrary.from_joints(random_postures(300, seed=7), "random")
    truth = lib.joints[i].astype(float) @ view_rotation(view_angle(k)).T
    pts = plane_to_pixels(truth[:, :2] * 300) + 500
    data = {"format": "posture-figure/1", "root_direction": k,
            "joints": {n: [float(p[0]), float(p[1])] for n, p in zip(JOINTS, pts)}, **extra}
    path.write_text(json.dumps(data))
    return path


def test_a_detectors_3d_weighs_unless_ignored(tmp_path, library_file):
    lib = PostureLibrary.from_joints(random_postures(300, seed=7), "random")
    truth = lib.joints[3].astype(float) @ view_rotation(view_angle(2)).T
    mirrored = truth * [1, 1, -1]                    # a guess that sees every depth the other way
    plain = figure_file(tmp_path / "plain.json", library_file)
    guessed = figure_file(tmp_path / "guessed.json", library_file,
                          detector_joints3d={n: [float(v) for v in p] for n, p in zip(JOINTS, mirrored)})
    without = json.loads(run("reconstruct", plain, "--library", library_file)[1])
    ignored = json.loads(run("reconstruct", guessed, "--library", library_file, "--ignore-detector-3d")[1])
    heard = json.loads(run("reconstruct", guessed, "--library", library_file)[1])
    assert ignored["joints3d"] == without["joints3d"] and heard["joints3d"] != without["joints3d"]


def test_build_library_from_bvh(tmp_path):
    bvh = walking_bvh(tmp_path / "walk.bvh")
    code, _, err = run("build-library", bvh, "-o", tmp_path / "lib.npz", "--step", "2")
    assert code == 0, err
    lib = np.load(tmp_path / "lib.npz", allow_pickle=False)
    assert lib["joints"].shape == (20, 14, 3)


def test_reconstruct_batch_goes_on_after_a_bad_figure(tmp_path, library_file):
    good = figure_file(tmp_path / "good.json", library_file)
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "posture-figure/1", "joints": {')
    out = tmp_path / "out.jsonl"
    code, _, err = run("reconstruct", good, bad, good, "--library", library_file, "-o", out, "--top-k", "3")
    assert code == 2 and str(bad) in err and "Traceback" not in err
    lines = [json.loads(line) for line in out.read_text().splitlines()]
    assert [("error" in line) for line in lines] == [False, True, False]
    first = lines[0]
    assert first["format"] == "posture-result/1" and first["root_direction"] == 2
    assert set(first["joints3d"]) == set(JOINTS) and first["joints3d"]["pelvis"] == [0, 0, 0]
    assert first["pivotal"]["posture"] == 3 and len(first["candidates"]) == 3
    assert set(first["depth_signs"]) and {"retrieve", "reconstruct"} <= set(first["timings_ms"])   # + optional "tables"


def test_reconstruct_to_stdout_and_feet_on_floor(tmp_path, library_file):
    good = figure_file(tmp_path / "good.json", library_file)
    code, out, err = run("reconstruct", good, "--library", library_file, "--feet-on-floor")
    assert code == 0, err
    result = json.loads(out)
    # the floor is level in the world: the ankles' heights along its up (the camera's pitch undone)
    up = levelled(np.eye(3), math.radians(result.get("camera_pitch_deg", 0.0)))[:, 1]
    ankles = [np.dot(result["joints3d"][n], up) for n in ("left_ankle", "right_ankle")]
    assert abs(ankles[0] - ankles[1]) < 1e-5 and ankles[0] == pytest.approx(result["floor_height"], abs=1e-6)


@pytest.mark.parametrize("case", ["truncated json", "no torso", "missing figure", "corrupt library",
                                  "pickled library", "empty library", "bad bvh", "unmapped bvh", "bad map",
                                  "missing bvh"])
def test_bad_input_exits_2_with_one_line_and_no_file(tmp_path, library_file, case):
    out = tmp_path / "out.npz"
    good = figure_file(tmp_path / "good.json", library_file)
    if case in ("truncated json", "no torso", "missing figure"):
        fig = tmp_path / "fig.json"
        if case == "truncated json":
            fig.write_text(good.read_text()[:40])
        elif case == "no torso":
            data = json.loads(good.read_text())
            data["joints"]["neck"] = None
            fig.write_text(json.dumps(data))
        args = ["reconstruct", fig, "--library", library_file, "-o", out]
    elif case.endswith("library"):
        lib = tmp_path / "lib.npz"
        if case == "corrupt library":
            lib.write_bytes(library_file.read_bytes()[:500])
        elif case == "pickled library":
            np.save(lib, np.array([{"a": 1}], dtype=object), allow_pickle=True)
        else:
            lib.write_bytes(b"")
        args = ["reconstruct", good, "--library", lib, "-o", out]
    else:
        bvh = tmp_path / "x.bvh"
        mapping = []
        if case == "bad bvh":
            bvh.write_text(walking_bvh(tmp_path / "w.bvh").read_text()[:-200])
        elif case == "unmapped bvh":
            bvh.write_text(walking_bvh(tmp_path / "w.bvh").read_text().replace("LeftForeArm", "Bone7"))
        elif case == "bad map":
            walking_bvh(bvh)
            (tmp_path / "map.json").write_text('{"left_elbow": ')
            mapping = ["--map", tmp_path / "map.json"]
        else:
            bvh = tmp_path / "nowhere.bvh"
        args = ["build-library", bvh, "-o", out, *mapping]
    code, stdout, err = run(*args)
    assert code == 2, (code, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err
    if case not in ("truncated json", "no torso", "missing figure"):   # a figure error still writes its line
        assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out")]


def test_evaluate_end_to_end(tmp_path):
    lib_clip = walking_bvh(tmp_path / "a_01.bvh", frames=60, seed=1)
    test_clip = walking_bvh(tmp_path / "b_01.bvh", frames=30, seed=2)
    report = tmp_path / "report.json"
    code, out, err = run("evaluate", "--library", lib_clip, "--test", test_clip, "--seed", "1", "--every", "5",
                         "--json", report)
    assert code == 0, err
    assert "reconstructed nRMSE" in out and "PA-MPJPE" in out
    data = json.loads(report.read_text())
    assert data["summary"]["overall"]["figures"] == 6 and data["summary"]["overall"]["failures"] == 0
    assert 0 < data["summary"]["overall"]["nrmse"] < 0.2


def test_evaluate_without_lengths_and_tilted(tmp_path):
    lib_clip = walking_bvh(tmp_path / "a_01.bvh", frames=60, seed=1)
    test_clip = walking_bvh(tmp_path / "b_01.bvh", frames=30, seed=2)
    report = tmp_path / "report.json"
    code, out, err = run("evaluate", "--library", lib_clip, "--test", test_clip, "--every", "5", "--no-lengths",
                         "--pitch-max", "15", "--json", report)
    assert code == 0, err
    assert "segment angle error" in out
    data = json.loads(report.read_text())
    assert data["meta"]["no_lengths"] is True and data["meta"]["pitch_max"] == 15.0
    assert data["summary"]["overall"]["figures"] == 6 and data["summary"]["overall"]["failures"] == 0
    for bad in ("-1", "90", "nan", "steep"):
        code, _, err = run("evaluate", "--library", lib_clip, "--test", test_clip, "--pitch-max", bad)
        assert code == 2 and "--pitch-max" in err and "Traceback" not in err


def test_evaluate_refuses_a_shared_clip(tmp_path):
    clip = walking_bvh(tmp_path / "a_01.bvh")
    code, _, err = run("evaluate", "--library", clip, "--test", clip)
    assert code == 2 and "both in the library and in the test set" in err


def test_help_on_every_command():
    for command in ("build-library", "reconstruct", "evaluate"):
        code, out, _ = run(command, "--help")
        assert code == 0 and "usage" in out


def test_assumed_focal_is_an_option_and_a_bad_one_is_refused(tmp_path, library_file):
    fig = figure_file(tmp_path / "fig.json", library_file, image={"width": 1000, "height": 1000})
    outs = []
    for focal in ("0", "3", "1.5"):
        out = tmp_path / f"out{focal}.jsonl"
        assert run("reconstruct", fig, "--library", library_file, "--assumed-focal", focal, "-o", out)[0] == 0
        outs.append(json.loads(out.read_text())["joints3d"])
    assert outs[0] != outs[1] and outs[1] != outs[2]      # a perspective assumed, or none
    bad = tmp_path / "bad.jsonl"
    code, _, err = run("reconstruct", fig, "--library", library_file, "--assumed-focal", "-2", "-o", bad)
    assert code == 2 and not bad.exists() and err.count("\n") == 1 and "--assumed-focal" in err


def test_the_camera_pitch_is_told_or_estimated(tmp_path, library_file):
    good = figure_file(tmp_path / "good.json", library_file)
    told = json.loads(run("reconstruct", good, "--library", library_file, "--camera-pitch", "10")[1])
    assert told["camera_pitch_deg"] == 10.0
    level = json.loads(run("reconstruct", good, "--library", library_file, "--camera-pitch", "0")[1])
    assert "camera_pitch_deg" not in level and level["joints3d"] != told["joints3d"]
    code, out, err = run("reconstruct", good, "--library", library_file, "--camera-pitch", "95")
    assert code == 2 and "--camera-pitch" in err and "-80 to 80" in err and not out
