"""Bone mapping: which bones of an armature carry the nine segments of CONTRACT §1.

A mapping gives every segment a chain of bones (parent first). The segment's
joints are the chain's ends: its parent joint is the head of the first bone,
its child joint the tail of the last bone (a preset may name other bones for
the joints, e.g. Rigify's ORG chain while the FK controls are posed).

Presets are recognised by bone names; anything else is the table on
Object.posture.bone_map, filled in the panel and saved/loaded as JSON.
"""

from __future__ import annotations

import json

import bpy
import numpy as np
from mathutils import Vector

from ..core.body import JOINTS, SEGMENT_NAMES, SEGMENTS
from ..core.bvh import map_joints
from ..core.errors import BadInput
from ..core.retarget import segment_lengths


def _sided(left_fmt, right_fmt, names):
    out = {}
    for seg, bones in names.items():
        out["left_" + seg] = [left_fmt.format(b) for b in bones]
        out["right_" + seg] = [right_fmt.format(b) for b in bones]
    return out


PRESETS = {
    "MANNEQUIN": {
        "segments": {"torso": ["Torso"],
                     **_sided("{}.L", "{}.R", {"upper_arm": ["UpperArm"], "lower_arm": ["LowerArm"],
                                               "upper_leg": ["UpperLeg"], "lower_leg": ["LowerLeg"]})},
    },
    "RIGIFY_META": {
        "segments": {"torso": ["spine", "spine.001", "spine.002", "spine.003"],
                     **_sided("{}.L", "{}.R", {"upper_arm": ["upper_arm"], "lower_arm": ["forearm"],
                                               "upper_leg": ["thigh"], "lower_leg": ["shin"]})},
    },
    "RIGIFY_RIG": {
        # the FK controls are posed; the joints are read from the ORG bones (the metarig's shape)
        "segments": {"torso": ["torso"],
                     **_sided("{}.L", "{}.R", {"upper_arm": ["upper_arm_fk"], "lower_arm": ["forearm_fk"],
                                               "upper_leg": ["thigh_fk"], "lower_leg": ["shin_fk"]})},
        "joints": {"pelvis": ("ORG-spine", "head"), "neck": ("ORG-spine.003", "tail")},
    },
    "MIXAMO": {
        "segments": {"torso": ["{p}Hips", "{p}Spine", "{p}Spine1", "{p}Spine2"],
                     **_sided("{{p}}Left{}", "{{p}}Right{}", {"upper_arm": ["Arm"], "lower_arm": ["ForeArm"],
                                                           "upper_leg": ["UpLeg"], "lower_leg": ["Leg"]})},
    },
}
DETECT_ORDER = ("MANNEQUIN", "RIGIFY_RIG", "RIGIFY_META", "MIXAMO")


class Mapping:
    """segment -> bone chain, and joint -> (bone, 'head' | 'tail')."""

    def __init__(self, segments: dict, joints: dict | None = None, preset: str = "CUSTOM"):
        self.segments = {s: list(segments[s]) for s in SEGMENT_NAMES}
        self.preset = preset
        j = {"pelvis": (self.segments["torso"][0], "head"), "neck": (self.segments["torso"][-1], "tail")}
        for side in ("left", "right"):
            ua, la = self.segments[f"{side}_upper_arm"], self.segments[f"{side}_lower_arm"]
            ul, ll = self.segments[f"{side}_upper_leg"], self.segments[f"{side}_lower_leg"]
            j[f"{side}_shoulder"] = (ua[0], "head")
            j[f"{side}_elbow"] = (ua[-1], "tail")
            j[f"{side}_wrist"] = (la[-1], "tail")
            j[f"{side}_hip"] = (ul[0], "head")
            j[f"{side}_knee"] = (ul[-1], "tail")
            j[f"{side}_ankle"] = (ll[-1], "tail")
        j.update(joints or {})
        self.joints = j

    def bones(self):
        return [b for s in SEGMENT_NAMES for b in self.segments[s]]


def _mixamo_prefix(names):
    for n in names:
        if n.endswith("Hips"):
            p = n[:-4]
            if p + "LeftArm" in names and p + "RightUpLeg" in names:
                return p
    return None


def preset_mapping(preset: str, bone_names) -> Mapping | None:
    """The preset's mapping if every bone it needs exists, else None."""
    names = set(bone_names)
    spec = PRESETS[preset]
    prefix = ""
    if preset == "MIXAMO":
        prefix = _mixamo_prefix(names)
        if prefix is None:
            return None
    segments = {s: [b.format(p=prefix) for b in bones] for s, bones in spec["segments"].items()}
    joints = spec.get("joints", {})
    needed = {b for chain in segments.values() for b in chain} | {b for b, _ in joints.values()}
    if not needed <= names:
        return None
    return Mapping(segments, joints, preset)


def detect_preset(bone_names) -> str | None:
    for preset in DETECT_ORDER:
        if preset_mapping(preset, bone_names) is not None:
            return preset
    return None


def name_table_mapping(ob) -> Mapping | None:
    """A rig no preset knows, mapped by core's BVH name table (core.bvh.map_joints: CMU, Mixamo,
    Unity/Unreal, CC and the _L/.R forms): a joint is the head of its bone, and a segment the chain
    of bones from its parent joint's bone down to its child joint's. None where a joint is not
    found or a child bone does not hang below its parent's."""
    bones = ob.data.bones
    names = [b.name for b in bones]
    try:
        index = map_joints(names)
    except BadInput:
        return None
    joint_bone = {j: names[index[j]] for j in JOINTS}
    segments = {}
    for segment, parent, child in SEGMENTS:
        chain, b = [], bones[joint_bone[child]].parent
        while b is not None and b.name != joint_bone[parent]:
            chain.append(b.name)
            b = b.parent
        if b is None:
            return None
        segments[segment] = [joint_bone[parent]] + chain[::-1]
    return Mapping(segments, {j: (joint_bone[j], "head") for j in JOINTS}, "NAMES")


def table_mapping(ob) -> dict:
    rows = {row.name: [b.strip() for b in row.bones.split(",") if b.strip()] for row in ob.posture.bone_map}
    return {s: rows.get(s, []) for s in SEGMENT_NAMES}


def fill_table(ob, mapping: Mapping):
    table = ob.posture.bone_map
    table.clear()
    for s in SEGMENT_NAMES:
        row = table.add()
        row.name = s
        row.bones = ", ".join(mapping.segments[s])


def ensure_table_rows(ob):
    have = {row.name for row in ob.posture.bone_map}
    for s in SEGMENT_NAMES:
        if s not in have:
            row = ob.posture.bone_map.add()
            row.name = s


def resolve_mapping(ob) -> Mapping:
    """The mapping to use for armature `ob`; BadInput naming what is unmapped."""
    where = f"Armature {ob.name!r}" if ob is not None else "Armature"
    if ob is None or ob.type != 'ARMATURE':
        raise BadInput("Armature", "no armature: select one, set it in the panel, or create the mannequin")
    names = [b.name for b in ob.data.bones]
    preset = ob.posture.rig_preset
    if preset not in ('AUTO', 'CUSTOM'):
        m = preset_mapping(preset, names)
        if m is None:
            raise BadInput(where, f"the bones of the {preset.replace('_', ' ').title()} preset are not all there")
        return m
    if preset == 'AUTO':
        found = detect_preset(names)
        if found is not None:
            return preset_mapping(found, names)
        by_names = name_table_mapping(ob) if not any(r.bones.strip() for r in ob.posture.bone_map) else None
        if by_names is not None:
            return by_names
    segments = table_mapping(ob)
    unmapped = [s for s in SEGMENT_NAMES if not segments[s]]
    if unmapped:
        raise BadInput(where, f"unmapped segments: {', '.join(unmapped)} "
                              "(bone names not recognised; fill in the bone mapping table)")
    missing = sorted({b for chain in segments.values() for b in chain} - set(names))
    if missing:
        raise BadInput(where, f"the mapping names bones that do not exist: {', '.join(missing)}")
    return Mapping(segments, preset="CUSTOM")


def save_table(ob, path):
    from ..core.io import write_atomic
    data = {"format": "posture-bone-map/1", "segments": table_mapping(ob)}
    write_atomic(path, json.dumps(data, indent=2) + "\n")


def load_table(path) -> dict:
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise BadInput(path, f"cannot read the bone map ({exc})") from None
    seg = data.get("segments") if isinstance(data, dict) else None
    if not isinstance(seg, dict):
        raise BadInput(path, "a bone map is {\"format\": \"posture-bone-map/1\", \"segments\": {...}}")
    unknown = set(seg) - set(SEGMENT_NAMES)
    if unknown:
        raise BadInput(path, f"unknown segment {sorted(unknown)[0]!r}")
    out = {}
    for s in SEGMENT_NAMES:
        v = seg.get(s, [])
        if isinstance(v, str):
            v = [b.strip() for b in v.split(",") if b.strip()]
        if not isinstance(v, list) or not all(isinstance(b, str) for b in v):
            raise BadInput(path, f"segment {s!r} must be a list of bone names")
        out[s] = v
    return out


# ------------------------------------------------------------------ rest data

def rest_joints(ob, mapping: Mapping) -> np.ndarray:
    """(14, 3) joint positions of the rest pose, armature space."""
    out = np.zeros((len(JOINTS), 3))
    bones = ob.data.bones
    for i, name in enumerate(JOINTS):
        bone, end = mapping.joints[name]
        out[i] = bones[bone].head_local if end == "head" else bones[bone].tail_local
    return out


def rest_segment_lengths(ob, mapping: Mapping) -> dict:
    """The rig's own segment lengths (armature units): the figure's segment_lengths."""
    out = segment_lengths(rest_joints(ob, mapping))
    for name, length in out.items():
        if length <= 1e-9:
            raise BadInput(f"Armature {ob.name!r}", f"the {name} has no length in the rest pose")
    return out


# ------------------------------------------------------------------ Rigify's IK/FK switch

def rigify_switches(ob, mapping: Mapping) -> list:
    """The pose bones holding the IK_FK switch of the mapped limbs: a generated Rigify rig keeps it
    on '<limb>_parent' beside the FK control '<limb>_fk'."""
    out = []
    for s in SEGMENT_NAMES:
        first = mapping.segments[s][0]
        if "_upper_" in s and "_fk" in first:
            pb = ob.pose.bones.get(first.replace("_fk", "_parent"))
            if pb is not None and "IK_FK" in pb:
                out.append(pb)
    return out


def use_fk_limbs(ob, mapping: Mapping):
    """Let the posed FK controls move the limbs: a generated Rigify rig starts with them in IK (0)."""
    for pb in rigify_switches(ob, mapping):
        pb["IK_FK"] = 1.0


def posing_note(ob) -> str:
    """What the pose did beyond the mapped bones, for the operator's report."""
    return "; Rigify limbs switched to FK" if rigify_switches(ob, resolve_mapping(ob)) else ""


# ------------------------------------------------------------------ the mannequin

_L = {  # bone: (head, tail, parent, connected, radius); left side, Z up, facing -Y, metres
    "Torso": ((0, 0, 1.00), (0, 0, 1.50), None, False, 0.13),
    "Neck": ((0, 0, 1.50), (0, 0, 1.60), "Torso", True, 0.05),
    "Head": ((0, 0, 1.60), (0, 0, 1.80), "Neck", True, 0.10),
    "Clavicle.L": ((0, 0, 1.50), (0.17, 0, 1.46), "Torso", True, 0.0),
    "UpperArm.L": ((0.17, 0, 1.46), (0.45, 0.0, 1.46), "Clavicle.L", True, 0.05),
    "LowerArm.L": ((0.45, 0.0, 1.46), (0.71, 0, 1.46), "UpperArm.L", True, 0.04),
    "Hand.L": ((0.71, 0, 1.46), (0.80, 0, 1.46), "LowerArm.L", True, 0.035),
    "Hip.L": ((0, 0, 1.00), (0.10, 0, 0.95), "Torso", False, 0.0),
    "UpperLeg.L": ((0.10, 0, 0.95), (0.10, -0.01, 0.52), "Hip.L", True, 0.075),
    "LowerLeg.L": ((0.10, -0.01, 0.52), (0.10, 0, 0.09), "UpperLeg.L", True, 0.055),
    "Foot.L": ((0.10, 0, 0.09), (0.10, -0.15, 0.02), "LowerLeg.L", True, 0.04),
}


def mannequin_bones():
    out = {}
    for name, (h, t, parent, conn, r) in _L.items():
        out[name] = (h, t, parent, conn, r)
        if name.endswith(".L"):
            mirror = lambda p: (-p[0], p[1], p[2])  # noqa: E731
            out[name[:-2] + ".R"] = (mirror(h), mirror(t), parent[:-2] + ".R" if parent and parent.endswith(".L")
                                     else parent, conn, r)
    return out


def _box(head, tail, radius):
    head, tail = Vector(head), Vector(tail)
    axis = (tail - head).normalized()
    u = axis.cross(Vector((0, 0, 1)) if abs(axis.z) < 0.9 else Vector((1, 0, 0))).normalized()
    v = axis.cross(u)
    verts = []
    for end, shrink in ((head, 1.0), (tail, 0.8)):
        for a, b in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
            verts.append(end + radius * shrink * (a * u + b * v))
    faces = [(0, 1, 2, 3), (7, 6, 5, 4), (0, 4, 5, 1), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 4, 0)]
    return verts, faces


def create_mannequin(context, name="Posture Mannequin"):
    """A clean armature (one bone per segment, plus neck, head, hands, feet) with a boxy body."""
    scene = context.scene
    arm = bpy.data.armatures.new(name)
    ob = bpy.data.objects.new(name, arm)
    context.collection.objects.link(ob)
    ob.location = scene.cursor.location
    ob.show_in_front = True
    for other in context.view_layer.objects:
        other.select_set(False)
    context.view_layer.objects.active = ob
    ob.select_set(True)
    bones = mannequin_bones()
    with context.temp_override(active_object=ob, object=ob, selected_objects=[ob]):
        bpy.ops.object.mode_set(mode='EDIT')
        try:
            ebs = {}
            for bname, (h, t, parent, conn, r) in bones.items():
                eb = arm.edit_bones.new(bname)
                eb.head, eb.tail = h, t
                eb.roll = 0.0
                ebs[bname] = eb
            for bname, (h, t, parent, conn, r) in bones.items():
                if parent:
                    ebs[bname].parent = ebs[parent]
                    ebs[bname].use_connect = conn
                ebs[bname].use_deform = r > 0
        finally:
            bpy.ops.object.mode_set(mode='OBJECT')
    ob.posture.rig_preset = 'MANNEQUIN'
    # the body: one box per deforming bone, rigidly skinned
    verts, faces, groups = [], [], []
    for bname, (h, t, parent, conn, r) in bones.items():
        if r <= 0:
            continue
        v, f = _box(h, t, r)
        base = len(verts)
        verts += [tuple(p) for p in v]
        faces += [tuple(base + i for i in face) for face in f]
        groups.append((bname, list(range(base, base + len(v)))))
    mesh = bpy.data.meshes.new(name + " Body")
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    body = bpy.data.objects.new(name + " Body", mesh)
    context.collection.objects.link(body)
    body.parent = ob
    for bname, idx in groups:
        vg = body.vertex_groups.new(name=bname)
        vg.add(idx, 1.0, 'REPLACE')
    mod = body.modifiers.new("Armature", 'ARMATURE')
    mod.object = ob
    body.hide_select = True
    return ob
