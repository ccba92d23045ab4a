"""Small BVH texts for tests (no files from /work/shared needed).

A skeleton is a tree of nodes made with `joint(...)` and `end_site(...)`;
`make_bvh_text(root, motion)` writes it as a BVH file. Two ready humanoids
share one geometry (centimetres, Y up, facing +Z, the person's left toward +X,
standing on the floor) and differ in naming:

    CMU_HUMANOID   CMU/cgspeed names (Hips, Spine, Spine1, Neck, Head, LeftShoulder,
                   LeftArm, LeftForeArm, LeftHand, LeftUpLeg, LeftLeg, LeftFoot, ...)
    LR_HUMANOID    "_L"/"_R" names (Hips, Spine, Chest, Neck, Head, Shoulder_L,
                   UpperArm_L, LowerArm_L, Hand_L, UpperLeg_L, LowerLeg_L, Foot_L, ...)

HUMANOID_HEIGHT_CM is their CONTRACT §7 height; HUMANOID_REST_CM the rest
positions of the 14 contract joints and the head, by contract name.
"""

from __future__ import annotations

import numpy as np

ROT_ZXY = ("Zrotation", "Xrotation", "Yrotation")
ROT_ZYX = ("Zrotation", "Yrotation", "Xrotation")
POS_ROT = ("Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation")


def joint(name, offset, channels=ROT_ZYX, children=()):
    """A JOINT (or the ROOT, when it is the top of the tree)."""
    return (name, tuple(float(v) for v in offset), tuple(channels), tuple(children))


def end_site(offset):
    return (None, tuple(float(v) for v in offset), (), ())


def iter_nodes(root, parent_name=None):
    """(name, node) depth-first in file order; End Sites as '<parent>_end'."""
    name = root[0] if root[0] is not None else f"{parent_name}_end"
    yield name, root
    for child in root[3]:
        yield from iter_nodes(child, name)


def joint_names(root) -> list[str]:
    return [n for n, _ in iter_nodes(root)]


def channel_count(root) -> int:
    return sum(len(node[2]) for _, node in iter_nodes(root))


def make_bvh_text(root, motion=None, frames: int = 1, frame_time: float = 1 / 30,
                  newline: str = "\n", indent: str = "\t", number_format: str = "{:.6f}") -> str:
    """The BVH text of skeleton `root` with `motion` ((F, C) values, default zeros)."""
    c = channel_count(root)
    motion = np.zeros((frames, c)) if motion is None else np.asarray(motion, dtype=float).reshape(-1, c)
    out = ["HIERARCHY"]

    def write(node, depth, is_root):
        pad = indent * depth
        name, offset, channels, children = node
        if name is None:
            out.append(f"{pad}End Site")
        else:
            out.append(f"{pad}{'ROOT' if is_root else 'JOINT'} {name}")
        out.append(pad + "{")
        out.append(f"{pad}{indent}OFFSET " + " ".join(number_format.format(v) for v in offset))
        if name is not None:
            out.append(f"{pad}{indent}CHANNELS {len(channels)}" + "".join(" " + ch for ch in channels))
        for child in children:
            write(child, depth + 1, False)
        out.append(pad + "}")

    write(root, 0, True)
    out.append("MOTION")
    out.append(f"Frames: {len(motion)}")
    out.append(f"Frame Time: {frame_time:.6f}")
    for row in motion:
        out.append(" ".join(number_format.format(v) for v in row))
    return newline.join(out) + newline


def humanoid(names: dict[str, str], root_channels=POS_ROT, channels=ROT_ZYX):
    """The test humanoid with file joint names given by role (see the module doc)."""
    n = names

    def side(s):
        x = 1.0 if s == "left" else -1.0     # the person's left is +X when facing +Z
        arm = joint(n[f"{s}_clavicle"], (2 * x, 13, 0), channels, [
            joint(n[f"{s}_shoulder"], (15 * x, 2, 0), channels, [
                joint(n[f"{s}_elbow"], (28 * x, 0, 0), channels, [
                    joint(n[f"{s}_wrist"], (25 * x, 0, 0), channels, [end_site((8 * x, 0, 0))])])])])
        leg = joint(n[f"{s}_hip"], (9 * x, -5, 0), channels, [
            joint(n[f"{s}_knee"], (0, -43, 0), channels, [
                joint(n[f"{s}_ankle"], (0, -42, 0), channels, [
                    joint(n[f"{s}_toe"], (0, -5, 12), channels, [end_site((0, 0, 5))])])])])
        return arm, leg

    (l_arm, l_leg), (r_arm, r_leg) = side("left"), side("right")
    return joint(n["pelvis"], (0, 95, 0), root_channels, [
        l_leg, r_leg,
        joint(n["spine"], (0, 10, 0), channels, [
            joint(n["chest"], (0, 25, 0), channels, [
                joint(n["neck"], (0, 15, 0), channels, [
                    joint(n["head"], (0, 12, 0), channels, [end_site((0, 18, 0))])]),
                l_arm, r_arm])])])


CMU_NAMES = {
    "pelvis": "Hips", "spine": "Spine", "chest": "Spine1", "neck": "Neck", "head": "Head",
    "left_clavicle": "LeftShoulder", "left_shoulder": "LeftArm", "left_elbow": "LeftForeArm",
    "left_wrist": "LeftHand", "left_hip": "LeftUpLeg", "left_knee": "LeftLeg",
    "left_ankle": "LeftFoot", "left_toe": "LeftToeBase",
    "right_clavicle": "RightShoulder", "right_shoulder": "RightArm", "right_elbow": "RightForeArm",
    "right_wrist": "RightHand", "right_hip": "RightUpLeg", "right_knee": "RightLeg",
    "right_ankle": "RightFoot", "right_toe": "RightToeBase",
}
LR_NAMES = {
    "pelvis": "Hips", "spine": "Spine", "chest": "Chest", "neck": "Neck", "head": "Head",
    **{f"{s}_{role}": f"{bone}_{s[0].upper()}" for s in ("left", "right") for role, bone in (
        ("clavicle", "Shoulder"), ("shoulder", "UpperArm"), ("elbow", "LowerArm"), ("wrist", "Hand"),
        ("hip", "UpperLeg"), ("knee", "LowerLeg"), ("ankle", "Foot"), ("toe", "Toes"))},
}

CMU_HUMANOID = humanoid(CMU_NAMES)
LR_HUMANOID = humanoid(LR_NAMES)

# Rest positions in cm of the contract joints + head (sums of the offsets above).
HUMANOID_REST_CM = {
    "pelvis": (0, 95, 0), "neck": (0, 145, 0), "head": (0, 157, 0),
    "left_shoulder": (17, 145, 0), "left_elbow": (45, 145, 0), "left_wrist": (70, 145, 0),
    "right_shoulder": (-17, 145, 0), "right_elbow": (-45, 145, 0), "right_wrist": (-70, 145, 0),
    "left_hip": (9, 90, 0), "left_knee": (9, 47, 0), "left_ankle": (9, 5, 0),
    "right_hip": (-9, 90, 0), "right_knee": (-9, 47, 0), "right_ankle": (-9, 5, 0),
}
# |head - neck| 12 + |neck - pelvis| 50 + pelvis above the hips 5 + legs 43 + 42
HUMANOID_HEIGHT_CM = 152.0
