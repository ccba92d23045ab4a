"""core.bvh: the BVH reader, forward kinematics, joint mapping, units, clips.

Every BVH text is built here (tests/bvh_text.py); nothing from /work/shared.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from tests.bvh_text import (CMU_HUMANOID, HUMANOID_HEIGHT_CM, HUMANOID_REST_CM, LR_HUMANOID, POS_ROT,
                      ROT_ZYX, channel_count, end_site, joint, joint_names, make_bvh_text)
from core.body import JOINTS, facing
from core.bvh import (HEIGHT_JOINTS, UNITS, Bvh, forward_kinematics, guess_unit, iter_bvh_files,
                      load_clip, map_joints, parse_bvh, parse_unit, read_bvh, rest_positions,
                      skeleton_height)
from core.errors import BadInput

PROPERTY = settings(deadline=None, derandomize=True, max_examples=60)


# ---------------------------------------------------------------- reference FK

def _elementary(axis: str, degrees: float) -> np.ndarray:
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return {"X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def reference_fk(root, motion) -> dict[str, np.ndarray]:
    """Plain per-frame, per-joint FK with 4x4 matrices, straight from the tree
    spec (so it checks the parser's channel layout too): name -> (F, 3)."""
    motion = np.atleast_2d(motion)
    out: dict[str, list] = {}
    for row in motion:
        column = iter(row)

        def walk(node, parent_name, parent_world):
            name, offset, channels, children = node
            name = name if name is not None else f"{parent_name}_end"
            local = np.eye(4)
            local[:3, 3] = offset
            rotation = np.eye(3)
            for ch in channels:
                value = next(column)
                if ch.endswith("position"):
                    local[:3, 3] += value * np.eye(3)["XYZ".index(ch[0])]
                else:
                    rotation = rotation @ _elementary(ch[0], value)
            local[:3, :3] = rotation
            world = parent_world @ local
            out.setdefault(name, []).append(world[:3, 3].copy())
            for child in children:
                walk(child, name, world)

        walk(root, None, np.eye(4))
    return {k: np.array(v) for k, v in out.items()}


# ---------------------------------------------------------------- random skeletons

_ROTATIONS = ["Xrotation", "Yrotation", "Zrotation"]
_POSITIONS = ["Xposition", "Yposition", "Zposition"]


@st.composite
def channel_lists(draw, is_root):
    kind = draw(st.sampled_from(["rot3", "rot3", "pos_rot6", "rot2", "none"] if not is_root
                                else ["pos_rot6", "pos_rot6", "rot3"]))
    if kind == "none":
        return ()
    if kind == "rot2":
        return tuple(draw(st.permutations(_ROTATIONS))[:2])
    if kind == "rot3":
        return tuple(draw(st.permutations(_ROTATIONS)))
    return tuple(draw(st.permutations(_ROTATIONS + _POSITIONS)))   # positions anywhere


@st.composite
def skeletons(draw):
    """(root node, motion) with random shape, offsets, channel orders and angles."""
    n = draw(st.integers(1, 7))
    parents = [-1] + [draw(st.integers(0, i - 1)) for i in range(1, n)]
    # hundredths print exactly with 6 decimals, so the text and the spec agree
    offset = st.tuples(*[st.integers(-5000, 5000).map(lambda k: k / 100)] * 3)
    specs = [(f"J{i}", draw(offset), draw(channel_lists(i == 0))) for i in range(n)]
    end_sites = [draw(st.booleans()) for _ in range(n)]

    def build(i):
        kids = [build(k) for k in range(n) if parents[k] == i]
        if not kids and end_sites[i]:
            kids = [end_site(draw(offset))]
        return joint(*specs[i], kids)

    root = build(0)
    frames = draw(st.integers(1, 4))
    seed = draw(st.integers(0, 2**31))
    motion = np.random.default_rng(seed).uniform(-180, 180, size=(frames, channel_count(root)))
    return root, motion


@PROPERTY
@given(skeletons())
def test_fk_matches_reference(case):
    root, motion = case
    bvh = parse_bvh(make_bvh_text(root, motion, number_format="{:.9f}"), "random.bvh")
    assert bvh.names == joint_names(root)
    expected = reference_fk(root, bvh.motion)
    got = forward_kinematics(bvh)
    assert got.shape == (len(motion), len(bvh.names), 3)
    for j, name in enumerate(bvh.names):
        np.testing.assert_allclose(got[:, j], expected[name], atol=1e-8, rtol=0)


@PROPERTY
@given(skeletons())
def test_fk_frame_and_joint_subsets_agree_with_the_whole(case):
    root, motion = case
    bvh = parse_bvh(make_bvh_text(root, motion), "random.bvh")
    full = forward_kinematics(bvh)
    frames = np.arange(len(motion))[::-1][::2]
    wanted = list(range(len(bvh.names)))[::-1][::2]
    np.testing.assert_allclose(forward_kinematics(bvh, frames, wanted), full[frames][:, wanted], atol=1e-12)
    rest = reference_fk(root, np.zeros(bvh.motion.shape[1]))
    np.testing.assert_allclose(rest_positions(bvh), np.array([rest[n][0] for n in bvh.names]), atol=1e-9)


def test_rotation_convention_is_intrinsic_in_listed_order():
    # Z 90 then X 90: R = Rz @ Rx takes the child offset (0, 1, 0) to (0, 0, 1);
    # the other order (Rx @ Rz) would give (-1, 0, 0).
    def child_position(channels):
        root = joint("A", (0, 0, 0), channels, [joint("B", (0, 1, 0), (), [])])
        return forward_kinematics(parse_bvh(make_bvh_text(root, [[90, 90]]), "t.bvh"))[0, 1]

    np.testing.assert_allclose(child_position(("Zrotation", "Xrotation")), [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(child_position(("Xrotation", "Zrotation")), [-1, 0, 0], atol=1e-12)
    # a positive Z rotation turns +X toward +Y (right-handed)
    root = joint("A", (0, 0, 0), ("Zrotation",), [joint("B", (1, 0, 0), (), [])])
    np.testing.assert_allclose(forward_kinematics(parse_bvh(make_bvh_text(root, [[90]]), "t.bvh"))[0, 1],
                               [0, 1, 0], atol=1e-12)


def test_position_channels_add_to_the_offset_also_below_the_root():
    root = joint("A", (1, 2, 3), POS_ROT, [joint("B", (0, 10, 0), POS_ROT, [end_site((0, 0, 5))])])
    motion = [[10, 20, 30, 0, 0, 0, 1, 1, 1, 0, 0, 90]]      # B turns 90 about X
    pos = forward_kinematics(parse_bvh(make_bvh_text(root, motion), "t.bvh"))[0]
    np.testing.assert_allclose(pos[0], [11, 22, 33])
    np.testing.assert_allclose(pos[1], [12, 33, 34])
    np.testing.assert_allclose(pos[2], [12, 28, 34], atol=1e-12)   # Rx(90) (0,0,5) = (0,-5,0)


# ---------------------------------------------------------------- parsing

def test_parse_humanoid_layout():
    text = make_bvh_text(CMU_HUMANOID, frames=3, frame_time=1 / 120)
    bvh = parse_bvh(text, "h.bvh")
    assert isinstance(bvh, Bvh)
    assert bvh.names[:6] == ["Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "LeftToeBase_end"]
    assert "Head_end" in bvh.names and "LeftHand_end" in bvh.names
    assert bvh.parents[0] == -1 and bvh.parents[1] == 0
    assert bvh.names[bvh.parents[bvh.index("Head_end")]] == "Head"
    assert bvh.offsets.shape == (len(bvh.names), 3) and bvh.offsets.dtype == np.float64
    np.testing.assert_array_equal(bvh.offsets[bvh.index("LeftLeg")], [9 - 9, -43, 0])
    assert bvh.motion.shape == (3, channel_count(CMU_HUMANOID))
    assert bvh.frame_time == pytest.approx(1 / 120, abs=1e-6)
    # root: Xposition Yposition Zposition Zrotation Yrotation Xrotation
    np.testing.assert_array_equal(bvh.position_columns[0], [0, 1, 2])
    np.testing.assert_array_equal(bvh.rotation_columns[0], [5, 4, 3])
    assert bvh.rotation_order[0] == "ZYX"
    np.testing.assert_array_equal(bvh.rotation_columns[1], [8, 7, 6])
    np.testing.assert_array_equal(bvh.position_columns[1], [-1, -1, -1])
    end = bvh.index("LeftToeBase_end")
    assert bvh.channels[end] == () and bvh.rotation_order[end] == ""


def test_rest_positions_of_the_humanoid():
    bvh = parse_bvh(make_bvh_text(CMU_HUMANOID), "h.bvh")
    rest = rest_positions(bvh)
    names = {"pelvis": "Hips", "neck": "Neck", "head": "Head", "left_wrist": "LeftHand",
             "right_knee": "RightLeg", "left_ankle": "LeftFoot"}
    for contract, name in names.items():
        np.testing.assert_allclose(rest[bvh.index(name)], HUMANOID_REST_CM[contract])
    np.testing.assert_allclose(rest[bvh.index("Head_end")], [0, 175, 0])


def test_crlf_tabs_spaces_and_brace_on_the_joint_line_parse_alike():
    rng = np.random.default_rng(1)
    motion = rng.uniform(-90, 90, size=(4, channel_count(LR_HUMANOID)))
    lf = parse_bvh(make_bvh_text(LR_HUMANOID, motion), "a.bvh")
    crlf = parse_bvh(make_bvh_text(LR_HUMANOID, motion, newline="\r\n", indent="  "), "b.bvh")
    assert crlf.names == lf.names
    np.testing.assert_array_equal(crlf.motion, lf.motion)
    np.testing.assert_array_equal(forward_kinematics(crlf), forward_kinematics(lf))
    same_line = make_bvh_text(LR_HUMANOID, motion).replace("\n\t{", " {").replace("Hips\n{", "Hips {")
    np.testing.assert_array_equal(forward_kinematics(parse_bvh(same_line, "c.bvh")), forward_kinematics(lf))
    bom_tabs = "\ufeff" + make_bvh_text(LR_HUMANOID, motion).replace(" ", "\t")
    np.testing.assert_array_equal(parse_bvh(bom_tabs, "d.bvh").motion, lf.motion)


def test_zero_frames_and_lower_case_channel_names():
    root = joint("A", (0, 0, 0), ("xposition", "YPOSITION", "Zposition"), [])
    bvh = parse_bvh(make_bvh_text(root, np.zeros((0, 3))), "t.bvh")
    assert bvh.motion.shape == (0, 3) and forward_kinematics(bvh).shape == (0, 1, 3)
    np.testing.assert_array_equal(bvh.position_columns[0], [0, 1, 2])


def _good_text():
    return make_bvh_text(CMU_HUMANOID, frames=2)


def _motion_start(text):
    lines = text.split("\n")
    return lines.index("MOTION"), lines


def _truncate_motion(text):
    i, lines = _motion_start(text)
    return "\n".join(lines[:-2]) + "\n"          # drop the last frame


def _cut_hierarchy(text):
    return text[: text.index("JOINT LeftForeArm")]


def _replace_motion_value(text, new):
    i, lines = _motion_start(text)
    row = lines[i + 3].split()
    row[5] = new
    lines[i + 3] = " ".join(row)
    return "\n".join(lines)


def _short_row(text):
    i, lines = _motion_start(text)
    lines[i + 3] = " ".join(lines[i + 3].split()[:-1])
    return "\n".join(lines)


def _extra_frame(text):
    i, lines = _motion_start(text)
    return "\n".join(lines[: i + 4] + lines[i + 3:])


MALFORMED = {
    "empty": ("", "empty file"),
    "blank": ("  \n\r\n\t\n", "empty file"),
    "not bvh": ("hello world\n", "line 1: expected HIERARCHY"),
    "truncated motion": (_truncate_motion(_good_text()), "MOTION has 1 frames of 66 values, expected 2"),
    "extra frame": (_extra_frame(_good_text()), "MOTION has 3 frames of 66 values, expected 2"),
    "cut in hierarchy": (_cut_hierarchy(_good_text()), "unexpected end of file in HIERARCHY"),
    "missing close brace": (_good_text().replace("\t\t\t\t}\n", "", 1), "missing '}'"),
    "missing open brace": (_good_text().replace("\t{\n", "", 1), "expected '{'"),
    "extra close brace": (_good_text().replace("\t}\n", "\t}\n\t}\n", 1), "'}'"),
    "non-numeric motion": (_replace_motion_value(_good_text(), "abc"), "not a number: 'abc'"),
    "nan in motion": (_replace_motion_value(_good_text(), "nan"), "not a finite number"),
    "non-numeric offset": (_good_text().replace("OFFSET 9.000000", "OFFSET 9,5", 1), "not a number: '9,5'"),
    "offset of two numbers": (_good_text().replace("OFFSET 0.000000 -43.000000 0.000000",
                                                   "OFFSET 0.000000 -43.000000", 1), "OFFSET needs 3 numbers"),
    "channel count": (_good_text().replace("CHANNELS 3 Zrotation Yrotation Xrotation",
                                           "CHANNELS 3 Zrotation Yrotation", 1), "CHANNELS says 3 but lists 2"),
    "channel count not a number": (_good_text().replace("CHANNELS 3", "CHANNELS three", 1), "CHANNELS needs a count"),
    "unknown channel": (_good_text().replace("Xrotation", "Xrot", 1), "unknown channel Xrot"),
    "duplicate channel": (_good_text().replace("Zrotation Yrotation Xrotation", "Zrotation Zrotation Xrotation", 1),
                          "listed twice"),
    "row missing a value": (_short_row(_good_text()), "frame 1 has 65 values, expected 66"),
    "no motion": (_good_text()[: _good_text().index("MOTION")], "no MOTION section"),
    "frames missing": (_good_text().replace("Frames: 2", "Frame: 2"), "expected 'Frames:'"),
    "frames not a number": (_good_text().replace("Frames: 2", "Frames: two"), "Frames is not a whole number"),
    "frame time missing": (_good_text()[: _good_text().index("Frame Time")], "unexpected end of file in MOTION"),
    "frame time zero": (_good_text().replace("Frame Time: 0.033333", "Frame Time: 0"), "Frame Time must be positive"),
    "end site with channels": (_good_text().replace("End Site\n\t\t\t\t\t{\n", "End Site\n\t\t\t\t\t{\nCHANNELS 1 Xrotation\n", 1),
                               "End Site cannot have CHANNELS"),
    "joint without offset": (_good_text().replace("\t\tOFFSET 0.000000 -43.000000 0.000000\n", "", 1), "has no OFFSET"),
    "unexpected keyword": (_good_text().replace("OFFSET 9.000000", "OFSET 9.000000", 1), "unexpected 'OFSET'"),
    "joint without name": (_good_text().replace("JOINT LeftLeg", "JOINT", 1), "JOINT without a name"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_input_is_bad_input_with_a_one_line_message(case):
    text, expected = MALFORMED[case]
    with pytest.raises(BadInput) as info:
        parse_bvh(text, "clip.bvh")
    message = str(info.value)
    assert message.startswith("clip.bvh: ")
    assert "\n" not in message and "\r" not in message
    assert expected in message


def test_error_names_the_line():
    text = _replace_motion_value(_good_text(), "x1")
    i, _ = _motion_start(text)
    with pytest.raises(BadInput, match=rf"line {i + 4}: not a number: 'x1'"):
        parse_bvh(text, "clip.bvh")
    text = _good_text().replace("Xrotation", "Xrot", 1)
    line = text[: text.index("Xrot")].count("\n") + 1
    with pytest.raises(BadInput, match=rf"clip.bvh: line {line}: unknown channel Xrot$"):
        parse_bvh(text, "clip.bvh")


def test_read_bvh_errors(tmp_path):
    with pytest.raises(BadInput, match="no such file"):
        read_bvh(tmp_path / "missing.bvh")
    with pytest.raises(BadInput, match="folder"):
        read_bvh(tmp_path)
    binary = tmp_path / "binary.bvh"
    binary.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(BadInput) as info:
        read_bvh(binary)
    assert str(info.value).startswith(str(binary)) and "\n" not in str(info.value)
    good = tmp_path / "good.bvh"
    good.write_text(_good_text())
    assert read_bvh(good).motion.shape == (2, 66)


# ---------------------------------------------------------------- joint mapping

def _expect(names, chosen):
    """map_joints on `names` must pick `chosen` (contract order, then head)."""
    mapping = map_joints(names)
    got = {k: names[v] for k, v in mapping.items()}
    assert got == dict(zip(HEIGHT_JOINTS, chosen))


def _sided(pattern_left, pattern_right, parts):
    return [pattern_left.format(p) for p in parts] + [pattern_right.format(p) for p in parts]


def test_map_cmu_cgspeed():
    names = ["Hips", "LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "LeftToeBase_end",
             "RHipJoint", "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase", "LowerBack", "Spine",
             "Spine1", "Neck", "Neck1", "Head", "Head_end", "LeftShoulder", "LeftArm", "LeftForeArm",
             "LeftHand", "LeftFingerBase", "LeftHandIndex1", "LThumb", "RightShoulder", "RightArm",
             "RightForeArm", "RightHand", "RightFingerBase", "RightHandIndex1", "RThumb"]
    _expect(names, ["Hips", "Neck", "LeftArm", "LeftForeArm", "LeftHand", "RightArm", "RightForeArm",
                    "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot",
                    "Head"])


def test_map_mixamo_and_other_namespaces():
    parts = ["Shoulder", "Arm", "ForeArm", "Hand", "UpLeg", "Leg", "Foot", "ToeBase"]
    for ns in ("mixamorig:", "mixamorig1:", "Character1:", "mixamorig_"):
        names = [ns + n for n in ["Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", "HeadTop_End"]]
        names += _sided(ns + "Left{}", ns + "Right{}", parts)
        chosen = [ns + n for n in ["Hips", "Neck", "LeftArm", "LeftForeArm", "LeftHand", "RightArm",
                                   "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot",
                                   "RightUpLeg", "RightLeg", "RightFoot", "Head"]]
        _expect(names, chosen)


def test_map_rigify_metarig_and_deform_bones():
    parts = ["shoulder", "upper_arm", "forearm", "hand", "thigh", "shin", "foot", "toe", "pelvis"]
    base = ["spine", "spine.001", "spine.002", "spine.003", "spine.004", "spine.005", "spine.006"]
    for prefix in ("", "ORG-", "DEF-"):
        names = [prefix + n for n in base + _sided("{}.L", "{}.R", parts)]
        names += ["MCH-thigh_ik.L", "thigh_fk.L", "DEF-thigh.L.001"]          # helpers never chosen
        chosen = [prefix + n for n in ["spine", "spine.004", "upper_arm.L", "forearm.L", "hand.L",
                                       "upper_arm.R", "forearm.R", "hand.R", "thigh.L", "shin.L",
                                       "foot.L", "thigh.R", "shin.R", "foot.R", "spine.006"]]
        _expect(names, chosen)
    # the older metarig with neck and head bones
    names = ["spine", "chest", "neck", "head"] + _sided("{}.L", "{}.R", parts)
    assert {k: names[v] for k, v in map_joints(names).items()}["neck"] == "neck"


def test_map_unreal_and_unity_humanoids():
    unreal = ["root", "pelvis", "spine_01", "spine_02", "spine_03", "neck_01", "head"]
    unreal += _sided("{}_l", "{}_r", ["thigh", "calf", "foot", "ball", "clavicle", "upperarm", "lowerarm",
                                       "hand", "upperarm_twist_01", "lowerarm_twist_01", "calf_twist_01"])
    unreal += ["ik_foot_root", "ik_foot_l", "ik_hand_l"]
    _expect(unreal, ["pelvis", "neck_01", "upperarm_l", "lowerarm_l", "hand_l", "upperarm_r", "lowerarm_r",
                     "hand_r", "thigh_l", "calf_l", "foot_l", "thigh_r", "calf_r", "foot_r", "head"])
    unity = ["Hips", "Spine", "Chest", "UpperChest", "Neck", "Head"]
    unity += _sided("Left{}", "Right{}", ["Shoulder", "UpperArm", "LowerArm", "Hand", "UpperLeg",
                                          "LowerLeg", "Foot", "Toes"])
    _expect(unity, ["Hips", "Neck", "LeftUpperArm", "LeftLowerArm", "LeftHand", "RightUpperArm",
                    "RightLowerArm", "RightHand", "LeftUpperLeg", "LeftLowerLeg", "LeftFoot",
                    "RightUpperLeg", "RightLowerLeg", "RightFoot", "Head"])


def test_map_reallusion_cc_with_wrapper_root_and_helpers():
    cc = ["RL_BoneRoot", "CC_Base_Hip", "CC_Base_Pelvis", "CC_Base_Waist", "CC_Base_Spine01",
          "CC_Base_Spine02", "CC_Base_NeckTwist01", "CC_Base_NeckTwist02", "CC_Base_Head", "CC_Base_FacialBone"]
    cc += _sided("CC_Base_L_{}", "CC_Base_R_{}", [
        "Thigh", "ThighTwist01", "Calf", "CalfTwist01", "KneeShareBone", "Foot", "ToeBase",
        "ToeBaseShareBone", "Clavicle", "Upperarm", "UpperarmTwist01", "Forearm", "ForearmTwist01",
        "ElbowShareBone", "Hand", "RibsTwist", "Breast"])
    _expect(cc, ["CC_Base_Hip", "CC_Base_NeckTwist01", "CC_Base_L_Upperarm", "CC_Base_L_Forearm",
                 "CC_Base_L_Hand", "CC_Base_R_Upperarm", "CC_Base_R_Forearm", "CC_Base_R_Hand",
                 "CC_Base_L_Thigh", "CC_Base_L_Calf", "CC_Base_L_Foot", "CC_Base_R_Thigh", "CC_Base_R_Calf",
                 "CC_Base_R_Foot", "CC_Base_Head"])


def test_map_side_forms():
    parts = ["UpperArm", "LowerArm", "Hand", "UpperLeg", "LowerLeg", "Foot"]
    chosen = lambda l, r: [l.format(p) for p in parts[:3]] + [r.format(p) for p in parts[:3]] + \
        [l.format(p) for p in parts[3:]] + [r.format(p) for p in parts[3:]]
    for left, right in [("{}_L", "{}_R"), ("{}.L", "{}.R"), ("{}_l", "{}_r"), ("L_{}", "R_{}"),
                        ("l_{}", "r_{}"), ("Left{}", "Right{}"), ("{}Left", "{}Right"), ("{} L", "{} R"),
                        ("Bip01 L {}", "Bip01 R {}")]:
        names = ["Pelvis", "Spine", "Neck", "Head"] + _sided(left, right, parts)
        mapping = {k: names[v] for k, v in map_joints(names).items()}
        c = chosen(left, right)
        assert [mapping[j] for j in JOINTS[2:]] == c, (left, right)
        assert mapping["pelvis"] == "Pelvis" and mapping["neck"] == "Neck" and mapping["head"] == "Head"


def test_map_vroid_daz_and_biped():
    vroid = ["J_Bip_C_Hips", "J_Bip_C_Spine", "J_Bip_C_Chest", "J_Bip_C_Neck", "J_Bip_C_Head"] + _sided(
        "J_Bip_L_{}", "J_Bip_R_{}", ["Shoulder", "UpperArm", "LowerArm", "Hand", "UpperLeg", "LowerLeg", "Foot"])
    got = {k: vroid[v] for k, v in map_joints(vroid).items()}
    assert got["pelvis"] == "J_Bip_C_Hips" and got["right_knee"] == "J_Bip_R_LowerLeg"
    assert got["left_shoulder"] == "J_Bip_L_UpperArm" and got["head"] == "J_Bip_C_Head"
    daz = ["hip", "pelvis", "abdomenLower", "chestUpper", "neckLower", "neckUpper", "head"] + _sided(
        "l{}", "r{}", ["Collar", "ShldrBend", "ShldrTwist", "ForearmBend", "ForearmTwist", "Hand",
                       "ThighBend", "ThighTwist", "Shin", "Foot"])
    _expect(daz, ["hip", "neckLower", "lShldrBend", "lForearmBend", "lHand", "rShldrBend", "rForearmBend",
                  "rHand", "lThighBend", "lShin", "lFoot", "rThighBend", "rShin", "rFoot", "head"])
    biped = ["Bip01", "Bip01 Pelvis", "Bip01 Spine", "Bip01 Neck", "Bip01 Head"] + _sided(
        "Bip01 L {}", "Bip01 R {}", ["Clavicle", "UpperArm", "Forearm", "Hand", "Thigh", "Calf", "Foot"])
    _expect(biped, ["Bip01 Pelvis", "Bip01 Neck", "Bip01 L UpperArm", "Bip01 L Forearm", "Bip01 L Hand",
                    "Bip01 R UpperArm", "Bip01 R Forearm", "Bip01 R Hand", "Bip01 L Thigh", "Bip01 L Calf",
                    "Bip01 L Foot", "Bip01 R Thigh", "Bip01 R Calf", "Bip01 R Foot", "Bip01 Head"])


def test_map_test_humanoids_and_kinect_style_names():
    for root in (CMU_HUMANOID, LR_HUMANOID):
        names = joint_names(root)
        mapping = map_joints(names)
        assert set(mapping) == set(HEIGHT_JOINTS)
    kinect = ["SpineBase", "SpineMid", "SpineShoulder", "Neck", "Head"] + _sided(
        "{}Left", "{}Right", ["Shoulder", "Elbow", "Wrist", "Hand", "Hip", "Knee", "Ankle", "Foot"])
    got = {k: kinect[v] for k, v in map_joints(kinect).items()}
    assert got["pelvis"] == "SpineBase" and got["left_shoulder"] == "ShoulderLeft"
    assert got["left_wrist"] == "WristLeft" and got["right_ankle"] == "AnkleRight"


def test_map_overrides_and_errors():
    names = joint_names(LR_HUMANOID)
    custom = map_joints(names, {"left_elbow": "Hand_L", "neck": "Chest"})
    assert names[custom["left_elbow"]] == "Hand_L" and names[custom["neck"]] == "Chest"
    assert names[custom["right_elbow"]] == "LowerArm_R"
    with pytest.raises(BadInput, match=r"^s.bvh: --map names Nope \(for left_elbow\), not in the skeleton$"):
        map_joints(names, {"left_elbow": "Nope"}, "s.bvh")
    with pytest.raises(BadInput, match="unknown joint left_thumb"):
        map_joints(names, {"left_thumb": "Hand_L"}, "s.bvh")
    odd = [n.replace("LowerArm", "Forearmish").replace("Foot_R", "Paw_R") for n in names]
    with pytest.raises(BadInput) as info:
        map_joints(odd, None, "s.bvh")
    assert str(info.value) == ("s.bvh: cannot map joints left_elbow, right_elbow, right_ankle "
                               "to the skeleton (use --map)")
    fixed = map_joints(odd, {"left_elbow": "Forearmish_L", "right_elbow": "Forearmish_R",
                             "right_ankle": "Paw_R"})
    assert odd[fixed["right_ankle"]] == "Paw_R"
    no_head = [n for n in names if not n.startswith("Head")]
    assert "head" not in map_joints(no_head)
    for bad in (["left_elbow", "Hand_L"], {"left_elbow": ["Hand_L"]}):
        with pytest.raises(BadInput, match="^s.bvh: --map"):
            map_joints(names, bad, "s.bvh")


# ---------------------------------------------------------------- height and units

def test_skeleton_height_dict_array_and_batch():
    assert skeleton_height(HUMANOID_REST_CM) == pytest.approx(HUMANOID_HEIGHT_CM)
    array = np.array([HUMANOID_REST_CM[n] for n in HEIGHT_JOINTS], dtype=float)
    assert skeleton_height(array) == pytest.approx(HUMANOID_HEIGHT_CM)
    batch = np.stack([array, 2 * array, array + 7.0])
    np.testing.assert_allclose(skeleton_height(batch), [152, 304, 152])
    # the pelvis term is measured along the torso: a tilted, rotated figure measures the same
    c, s = math.cos(0.7), math.sin(0.7)
    turned = array @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]]).T
    assert skeleton_height(turned) == pytest.approx(HUMANOID_HEIGHT_CM)


@pytest.mark.parametrize("height, unit", [
    (1.7, 1.0), (1.3, 1.0), (2.2, 1.0), (160.0, 0.01), (175.0, 0.01), (120.0, 0.01), (1650.0, 0.001),
    (17.0, 0.1), (64.0, 0.0254), (58.0, 0.0254), (25.0, 0.0254 / 0.45), (24.2, 0.0254 / 0.45),
])
def test_guess_unit_picks_the_closest_common_unit(height, unit):
    assert guess_unit(height) == pytest.approx(unit)


def test_guess_unit_falls_back_to_scaling_to_1_7_m():
    # 5 units: 5 m, 0.5 m, 0.28 m ... none within a factor 1.5 of 1.7 m
    assert guess_unit(5.0) == pytest.approx(1.7 / 5.0)
    assert guess_unit(5e6) == pytest.approx(1.7 / 5e6)
    with pytest.raises(BadInput):
        guess_unit(0.0)


def test_parse_unit():
    assert parse_unit("cm") == 0.01 and parse_unit("M") == 1.0 and parse_unit("in") == 0.0254
    assert parse_unit("ft") == pytest.approx(0.3048) and parse_unit("mm") == 0.001
    assert parse_unit(0.05) == 0.05 and parse_unit("0.5") == 0.5
    for bad in ("parsec", -1, 0, "nan", None):
        with pytest.raises(BadInput, match="^--unit: "):
            parse_unit(bad)
    assert set(UNITS) >= {"m", "cm", "mm", "in", "ft"}


# ---------------------------------------------------------------- clips

def _write(tmp_path, name, root, motion=None, frames=1, **kw):
    path = tmp_path / name
    path.write_text(make_bvh_text(root, motion, frames, **kw))
    return path


def test_load_clip_humanoid_in_metres(tmp_path):
    n_frames = 25
    motion = np.zeros((n_frames, channel_count(CMU_HUMANOID)))
    motion[:, 2] = np.arange(n_frames) * 2.0                 # walks toward +Z, 2 cm per frame
    path = _write(tmp_path, "walk.bvh", CMU_HUMANOID, motion)
    clip = load_clip(path, step=10)
    assert clip.source == "walk.bvh"
    np.testing.assert_array_equal(clip.frames, [0, 10, 20])
    assert clip.joints.shape == (3, 14, 3) and clip.joints.dtype == np.float64
    assert clip.head.shape == (3, 3)
    assert clip.unit == 0.01
    assert clip.height == pytest.approx(HUMANOID_HEIGHT_CM / 100)
    expected = np.array([HUMANOID_REST_CM[n] for n in JOINTS]) / 100
    np.testing.assert_allclose(clip.joints[0], expected, atol=1e-12)
    np.testing.assert_allclose(clip.joints[2, :, 2], 0.4, atol=1e-12)
    np.testing.assert_allclose(clip.head[1], [0, 1.57, 0.2], atol=1e-12)
    # the person's left is +X here, so the figure faces +Z, the way it walks
    np.testing.assert_allclose(facing(clip.joints), np.tile([0, 0, 1.0], (3, 1)), atol=1e-12)


def test_load_clip_lr_naming_unit_override_and_map(tmp_path):
    path = _write(tmp_path, "lr.bvh", LR_HUMANOID, frames=3)
    clip = load_clip(path, unit="in")
    assert clip.unit == 0.0254
    assert clip.height == pytest.approx(1.52 * 2.54)
    clip = load_clip(path, unit=0.001, joint_map={"neck": "Chest"})
    np.testing.assert_allclose(clip.joints[0, 1], [0, 0.130, 0], atol=1e-12)


def test_load_clip_wrapper_root_turning_z_up_into_y_up(tmp_path):
    # As on the CC rig with RL_BoneRoot: the offsets are Z-up (the hip 95 cm
    # up along +Z) and the wrapper's rotation of -90 about X turns Z into Y.
    def z_up(node):
        name, (x, y, z), channels, children = node
        return (name, (x, -z, y), channels, tuple(z_up(c) for c in children))

    body = z_up(CMU_HUMANOID)
    body = (body[0].replace("Hips", "CC_Base_Hip"), body[1], ROT_ZYX, body[3])
    root = joint("RL_BoneRoot", (0, 0, 0), POS_ROT, [body])
    motion = np.zeros((2, channel_count(root)))
    motion[:, 5] = -90.0                                   # Xrotation of the wrapper
    path = _write(tmp_path, "wrapped.bvh", root, motion)
    bvh = read_bvh(path)
    assert bvh.names[map_joints(bvh.names)["pelvis"]] == "CC_Base_Hip"
    clip = load_clip(path)
    expected = np.array([HUMANOID_REST_CM[n] for n in JOINTS]) / 100
    np.testing.assert_allclose(clip.joints[0], expected, atol=1e-12)
    assert clip.height == pytest.approx(1.52)              # the rest pose is Z-up: same distances


def test_clip_without_head_raises_only_when_height_is_asked(tmp_path):
    def drop_head(node):
        name, offset, channels, children = node
        kids = [drop_head(c) for c in children if c[0] != "Head"]
        return (name, offset, channels, tuple(kids))

    path = _write(tmp_path, "nohead.bvh", drop_head(CMU_HUMANOID))
    clip = load_clip(path)
    assert clip.head is None and clip.unit == 0.01 and clip.joints.shape == (1, 14, 3)
    with pytest.raises(BadInput, match="no head joint"):
        clip.height


def test_load_clip_errors(tmp_path):
    with pytest.raises(BadInput, match="no such file"):
        load_clip(tmp_path / "nothing.bvh")
    path = _write(tmp_path, "ok.bvh", CMU_HUMANOID)
    for step in (0, -2, 1.5, "2"):
        with pytest.raises(BadInput, match="^--step: "):
            load_clip(path, step=step)
    with pytest.raises(BadInput, match="^--unit: "):
        load_clip(path, unit="furlong")


def test_iter_bvh_files(tmp_path):
    (tmp_path / "b" / "deep").mkdir(parents=True)
    for rel in ["z.bvh", "a.BVH", "notes.txt", "b/deep/c.Bvh", "b/x.bvh"]:
        (tmp_path / rel).write_text("x")
    single = tmp_path / "notes.txt"
    found = iter_bvh_files([tmp_path, single])
    assert [p.relative_to(tmp_path).as_posix() for p in found] == \
        ["a.BVH", "b/deep/c.Bvh", "b/x.bvh", "z.bvh", "notes.txt"]
    assert iter_bvh_files(str(tmp_path / "z.bvh")) == [tmp_path / "z.bvh"]
    with pytest.raises(BadInput, match="no such file or folder"):
        iter_bvh_files([tmp_path / "missing"])


def test_blank_lines_and_no_final_newline_in_motion_are_fine():
    text = make_bvh_text(CMU_HUMANOID, frames=3)
    i, lines = _motion_start(text)
    lines.insert(i + 3, "")                       # a blank line before the data
    lines.insert(i + 5, "   ")                    # and between rows
    spaced = "\n".join(lines) + "\n\n\n"
    assert parse_bvh(spaced, "t.bvh").motion.shape == (3, 66)
    assert parse_bvh(text.rstrip("\n"), "t.bvh").motion.shape == (3, 66)


def test_fk_in_blocks_of_frames_matches_one_block(monkeypatch):
    import core.bvh as bvh_module
    rng = np.random.default_rng(3)
    motion = rng.uniform(-180, 180, size=(11, channel_count(CMU_HUMANOID)))
    bvh = parse_bvh(make_bvh_text(CMU_HUMANOID, motion), "t.bvh")
    whole = forward_kinematics(bvh)
    monkeypatch.setattr(bvh_module, "_BLOCK", 3)
    np.testing.assert_array_equal(forward_kinematics(bvh), whole)
    np.testing.assert_array_equal(forward_kinematics(bvh, np.arange(1, 11, 2), [5, 0]), whole[1:11:2][:, [5, 0]])
    np.testing.assert_array_equal(forward_kinematics(bvh, 4), whole[4:5])
