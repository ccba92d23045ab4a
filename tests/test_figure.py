"""posture-figure/1: what CONTRACT §3 accepts and what it calls bad input."""

import json
import math
import re

import numpy as np
import pytest

from core.body import JOINTS
from core.errors import BadInput
from core.figure import figure_to_dict, load_figure, parse_figure, save_figure


def good_figure():
    rng = np.random.default_rng(1)
    joints = {n: [float(x) for x in rng.uniform(100, 900, 2)] for n in JOINTS}
    return {"format": "posture-figure/1", "image": {"width": 1000, "height": 1000}, "root_direction": 2,
            "joints": joints, "segment_lengths": {"torso": 0.5, "upper_arm": 0.3, "left_upper_arm": 0.31}}


def test_good_figure_round_trip(tmp_path):
    fig = parse_figure(good_figure(), "f.json")
    assert fig.root_direction == 2 and fig.width == 1000
    assert fig.segment_lengths == {"torso": 0.5, "left_upper_arm": 0.31, "right_upper_arm": 0.3}
    save_figure(fig, tmp_path / "f.json")
    back = load_figure(tmp_path / "f.json")
    assert np.array_equal(back.points, fig.points) and back.segment_lengths == fig.segment_lengths


@pytest.mark.parametrize("value, expected", [(1, 1), (8, 8), ("left", 3), ("Front-Right", 8), ("auto", "auto"),
                                             ("back", 5)])
def test_root_direction_forms(value, expected):
    data = good_figure()
    data["root_direction"] = value
    assert parse_figure(data, "f").root_direction == expected


def test_hidden_joints_are_normal():
    data = good_figure()
    data["joints"]["left_wrist"] = None
    data["joints"]["right_knee"] = None
    fig = parse_figure(data, "f")
    assert math.isnan(fig.points[JOINTS.index("left_wrist"), 0]) and fig.visible.sum() == 12


def _mutations():
    def hidden(n):
        return lambda d: d["joints"].__setitem__(n, None)

    def only_limbs(count):
        def f(d):
            for n in JOINTS[2:]:
                d["joints"][n] = None
            if count >= 1:
                d["joints"]["left_shoulder"], d["joints"]["left_elbow"] = [1, 2], [3, 4]
        return f

    return {
        "pelvis hidden": hidden("pelvis"),
        "neck hidden": hidden("neck"),
        "pelvis and neck coincide": lambda d: d["joints"].__setitem__("neck", list(d["joints"]["pelvis"])),
        "one limb segment": only_limbs(1),
        "no limb segment": only_limbs(0),
        "unknown joint": lambda d: d["joints"].__setitem__("left_toe", [1, 2]),
        "missing joint": lambda d: d["joints"].pop("right_ankle"),
        "not a number": lambda d: d["joints"].__setitem__("left_knee", ["1", 2]),
        "nan": lambda d: d["joints"].__setitem__("left_knee", [float("nan"), 2]),
        "three numbers": lambda d: d["joints"].__setitem__("left_knee", [1, 2, 3]),
        "bool": lambda d: d["joints"].__setitem__("left_knee", [True, 2]),
        "root 0": lambda d: d.__setitem__("root_direction", 0),
        "root 9": lambda d: d.__setitem__("root_direction", 9),
        "root name": lambda d: d.__setitem__("root_direction", "upward"),
        "length 0": lambda d: d["segment_lengths"].__setitem__("torso", 0),
        "length negative": lambda d: d["segment_lengths"].__setitem__("lower_leg", -1),
        "unknown segment": lambda d: d["segment_lengths"].__setitem__("tail", 1),
        "wrong format": lambda d: d.__setitem__("format", "posture-figure/2"),
        "joints not object": lambda d: d.__setitem__("joints", [1, 2]),
        "feet not bool": lambda d: d.__setitem__("feet_on_floor", "yes"),
        "detector 3d not object": lambda d: d.__setitem__("detector_joints3d", [0, 0, 0]),
        "detector 3d lacks a joint": lambda d: d.__setitem__("detector_joints3d", {n: [0, 0, 0] for n in JOINTS[1:]}),
        "detector 3d two numbers": lambda d: d.__setitem__("detector_joints3d", {n: [0, 0] for n in JOINTS}),
        "detector 3d nan": lambda d: d.__setitem__("detector_joints3d", {n: [0, float("nan"), 0] for n in JOINTS}),
    }


@pytest.mark.parametrize("case", sorted(_mutations()))
def test_bad_figures(case):
    data = good_figure()
    _mutations()[case](data)
    with pytest.raises(BadInput) as err:
        parse_figure(data, "fig.json")
    assert str(err.value).startswith("fig.json: ") and "\n" not in str(err.value)


@pytest.mark.parametrize("text", ["", "{", '{"format": "posture-figure/1", "joints": {', "[1, 2", "nul"])
def test_malformed_json(tmp_path, text):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(BadInput) as err:
        load_figure(path)
    assert str(err.value).startswith(str(path)) and "\n" not in str(err.value)


def test_coincident_limb_markers_are_allowed():
    data = good_figure()
    data["joints"]["left_wrist"] = list(data["joints"]["left_elbow"])
    parse_figure(data, "f")


def test_figure_to_dict_keeps_hidden_as_null():
    data = good_figure()
    data["joints"]["left_wrist"] = None
    out = figure_to_dict(parse_figure(data, "f"))
    assert out["joints"]["left_wrist"] is None and json.dumps(out)


def _shot_figure(**extra):
    data = {"format": "posture-figure/1", "root_direction": 2,
            "joints": {n: [500.0 + 10 * i, 300.0 + 40 * i] for i, n in enumerate(JOINTS)}}
    data.update(extra)
    return data


def test_frame_skip_and_confidence_are_read_and_written_back():
    fig = parse_figure(_shot_figure(frame=12, confidence={"left_wrist": 0.25, "pelvis": 1}), "f.json")
    assert fig.frame == 12 and not fig.skip
    assert fig.confidence[JOINTS.index("left_wrist")] == 0.25 and fig.confidence.sum() == 13.25
    again = parse_figure(figure_to_dict(fig), "again")
    assert again.frame == 12 and np.array_equal(again.confidence, fig.confidence)
    assert "confidence" not in figure_to_dict(parse_figure(_shot_figure(), "g.json"))


def test_a_detectors_3d_guess_is_read_and_written_back_with_its_unguessed_joints():
    guess = {n: [0.1 * i, 0.2, -0.3] for i, n in enumerate(JOINTS)}
    guess["left_wrist"] = None
    fig = parse_figure(_shot_figure(detector_joints3d=guess), "f.json")
    assert fig.detector_joints3d.shape == (14, 3) and np.isnan(fig.detector_joints3d[JOINTS.index("left_wrist")]).all()
    assert fig.detector_joints3d[JOINTS.index("neck")].tolist() == [0.1, 0.2, -0.3]
    assert figure_to_dict(fig)["detector_joints3d"] == guess
    assert "detector_joints3d" not in figure_to_dict(parse_figure(_shot_figure(), "g.json"))


def test_a_skipped_frame_may_have_no_joints():
    fig = parse_figure(_shot_figure(frame=3, skip=True, joints={n: None for n in JOINTS}), "s.json")
    assert fig.skip and fig.frame == 3 and np.isnan(fig.points).all()
    assert figure_to_dict(fig)["skip"] is True


@pytest.mark.parametrize("extra, problem", [
    ({"frame": 1.5}, "frame must be an integer"), ({"frame": True}, "frame must be an integer"),
    ({"skip": "yes"}, "skip must be true or false"),
    ({"confidence": {"left_wrist": 1.5}}, "confidence.left_wrist must be in [0, 1]"),
    ({"confidence": {"tail": 0.5}}, "unknown joint name 'tail' in confidence"),
    ({"confidence": [0.5]}, "confidence must be an object"),
])
def test_bad_shot_keys_are_bad_input(extra, problem):
    with pytest.raises(BadInput, match=re.escape(problem)):
        parse_figure(_shot_figure(**extra), "bad.json")
