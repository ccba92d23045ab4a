"""Helpers of the Blender tests: loading the package, synthetic postures of the mannequin, files."""

import importlib.util
import json
import math
import os
import sys

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
NAME = "posture_dev"


def load_package():
    if NAME in sys.modules:
        return sys.modules[NAME]
    spec = importlib.util.spec_from_file_location(NAME, os.path.join(ROOT, "__init__.py"),
                                                  submodule_search_locations=[ROOT])
    pkg = importlib.util.module_from_spec(spec)
    sys.modules[NAME] = pkg
    spec.loader.exec_module(pkg)
    pkg.register()
    return pkg


def core():
    return load_package().core


def _rot(axis, angle):
    c, s = math.cos(angle), math.sin(angle)
    x, y, z = axis
    return np.array([[c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
                     [y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s],
                     [z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)]])


def _unit(v):
    return v / np.linalg.norm(v)


def rig_rest_yup(bones):
    """Joints of a rig description {bone: (head, tail, ...)} of the mannequin, Y up, facing +Z."""
    def yup(p):
        return np.array([p[0], p[2], -p[1]], dtype=float)
    b = bones
    j = {"pelvis": yup(b["Torso"][0]), "neck": yup(b["Torso"][1])}
    for side, s in (("left", "L"), ("right", "R")):
        j[f"{side}_shoulder"] = yup(b[f"UpperArm.{s}"][0])
        j[f"{side}_elbow"] = yup(b[f"UpperArm.{s}"][1])
        j[f"{side}_wrist"] = yup(b[f"LowerArm.{s}"][1])
        j[f"{side}_hip"] = yup(b[f"UpperLeg.{s}"][0])
        j[f"{side}_knee"] = yup(b[f"UpperLeg.{s}"][1])
        j[f"{side}_ankle"] = yup(b[f"LowerLeg.{s}"][1])
    return j


def mannequin_postures(n, seed=0):
    """n natural postures (within core's joint limits) with the mannequin's proportions, metres, Y up."""
    pkg = load_package()
    body = pkg.core.body
    limits = pkg.core.limits
    rest = rig_rest_yup(pkg.posture_addon.rigs.mannequin_bones())
    J = body.JOINT_INDEX
    length = {}
    for name, p, c in body.SEGMENTS:
        length[name] = float(np.linalg.norm(rest[c] - rest[p]))
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        rt = (_rot((0, 1, 0), rng.uniform(-0.5, 0.5)) @ _rot((1, 0, 0), rng.uniform(0.0, 0.4))
              @ _rot((0, 0, 1), rng.uniform(-0.15, 0.15)))
        j = np.zeros((14, 3))
        j[J["neck"]] = rt @ (rest["neck"] - rest["pelvis"])
        for side in ("left", "right"):
            j[J[f"{side}_shoulder"]] = j[J["neck"]] + rt @ (rest[f"{side}_shoulder"] - rest["neck"])
            j[J[f"{side}_hip"]] = rt @ (rest[f"{side}_hip"] - rest["pelvis"])
            ua = _unit(rng.normal(size=3) + np.array([0, -0.8, 0.6]))
            la = _unit(ua + rng.normal(size=3) * 0.8 + np.array([0, 0.3, 0.5]))
            ul = _unit(np.array([0, -1.0, 0.0]) + rng.normal(size=3) * np.array([0.25, 0.1, 0.5]) + [0, 0, 0.2])
            ll = _unit(np.array([0, -1.0, 0.0]) + rng.normal(size=3) * np.array([0.15, 0.1, 0.5]) - [0, 0, 0.3])
            j[J[f"{side}_elbow"]] = j[J[f"{side}_shoulder"]] + length[f"{side}_upper_arm"] * ua
            j[J[f"{side}_wrist"]] = j[J[f"{side}_elbow"]] + length[f"{side}_lower_arm"] * la
            j[J[f"{side}_knee"]] = j[J[f"{side}_hip"]] + length[f"{side}_upper_leg"] * ul
            j[J[f"{side}_ankle"]] = j[J[f"{side}_knee"]] + length[f"{side}_lower_leg"] * ll
        if bool(limits.within_limits(j[None])[0]):
            out.append(j)
    return np.array(out)


def library_of(postures, source="test"):
    return core().library.PostureLibrary.from_joints(postures, source)


def project(joints_facing_z, k, scale=180.0, pelvis_px=(300.0, 330.0)):
    """Pixels (u right, v down) of a facing-+Z posture seen from root direction k (orthographic)."""
    body = core().body
    cam = joints_facing_z @ body.view_rotation(body.view_angle(k)).T
    cam = cam - cam[body.JOINT_INDEX["pelvis"]]
    return np.stack([pelvis_px[0] + scale * cam[:, 0], pelvis_px[1] - scale * cam[:, 1]], axis=-1)


def figure_json(path, points, k, width=600, height=600, hidden=()):
    body = core().body
    joints = {n: (None if n in hidden else [float(p[0]), float(p[1])]) for n, p in zip(body.JOINTS, points)}
    data = {"format": "posture-figure/1", "image": {"width": width, "height": height},
            "root_direction": int(k), "joints": joints}
    with open(path, "w") as f:
        json.dump(data, f)
    return path


def png(path, width=600, height=600):
    import bpy
    img = bpy.data.images.new("test_reference", width, height)
    img.generated_color = (0.5, 0.5, 0.5, 1.0)
    img.filepath_raw = path
    img.file_format = 'PNG'
    img.save()
    bpy.data.images.remove(img)
    return path


def make_armature(context, name, bones, rotation=(0.0, 0.0, 0.0), scale=1.0):
    """An armature from {bone: (head, tail, parent)} (edit mode, headless)."""
    import bpy
    arm = bpy.data.armatures.new(name)
    ob = bpy.data.objects.new(name, arm)
    context.scene.collection.objects.link(ob)
    context.view_layer.objects.active = ob
    with context.temp_override(active_object=ob, object=ob):
        bpy.ops.object.mode_set(mode='EDIT')
        ebs = {}
        for bname, (head, tail, parent) in bones.items():
            eb = arm.edit_bones.new(bname)
            eb.head, eb.tail = head, tail
            ebs[bname] = eb
        for bname, (head, tail, parent) in bones.items():
            if parent:
                ebs[bname].parent = ebs[parent]
                ebs[bname].use_connect = tuple(ebs[parent].tail) == tuple(head)
        bpy.ops.object.mode_set(mode='OBJECT')
    ob.rotation_euler = rotation
    ob.scale = (scale, scale, scale)
    return ob


def rigify_bones():
    """Metarig names, Z up, facing -Y, A-pose with slightly bent limbs."""
    b = {
        "spine": ((0, 0.02, 1.0), (0, 0.01, 1.1), None),
        "spine.001": ((0, 0.01, 1.1), (0, 0.0, 1.24), "spine"),
        "spine.002": ((0, 0.0, 1.24), (0, 0.01, 1.37), "spine.001"),
        "spine.003": ((0, 0.01, 1.37), (0, 0.02, 1.5), "spine.002"),
        "spine.004": ((0, 0.02, 1.5), (0, 0.0, 1.6), "spine.003"),
    }
    for s, x in (("L", 1), ("R", -1)):
        b[f"shoulder.{s}"] = ((x * 0.02, -0.03, 1.45), (x * 0.17, 0.02, 1.46), "spine.003")
        b[f"upper_arm.{s}"] = ((x * 0.18, 0.03, 1.45), (x * 0.33, 0.06, 1.21), f"shoulder.{s}")
        b[f"forearm.{s}"] = ((x * 0.33, 0.06, 1.21), (x * 0.45, 0.0, 1.0), f"upper_arm.{s}")
        b[f"hand.{s}"] = ((x * 0.45, 0.0, 1.0), (x * 0.5, -0.01, 0.92), f"forearm.{s}")
        b[f"thigh.{s}"] = ((x * 0.1, 0.01, 0.96), (x * 0.11, -0.02, 0.53), "spine")
        b[f"shin.{s}"] = ((x * 0.11, -0.02, 0.53), (x * 0.11, 0.03, 0.09), f"thigh.{s}")
        b[f"foot.{s}"] = ((x * 0.11, 0.03, 0.09), (x * 0.11, -0.1, 0.02), f"shin.{s}")
    return b


def mixamo_bones(prefix="mixamorig:"):
    """Mixamo names in centimetres, Y up (as an FBX import leaves them), facing +Z."""
    p = prefix
    b = {
        f"{p}Hips": ((0, 100, 0), (0, 110, 0), None),
        f"{p}Spine": ((0, 110, 0), (0, 122, 1), f"{p}Hips"),
        f"{p}Spine1": ((0, 122, 1), (0, 136, 1), f"{p}Spine"),
        f"{p}Spine2": ((0, 136, 1), (0, 150, 0), f"{p}Spine1"),
        f"{p}Neck": ((0, 150, 0), (0, 160, 1), f"{p}Spine2"),
    }
    for side, x in (("Left", 1), ("Right", -1)):
        b[f"{p}{side}Shoulder"] = ((x * 3, 146, 2), (x * 16, 146, 0), f"{p}Spine2")
        b[f"{p}{side}Arm"] = ((x * 16, 146, 0), (x * 42, 140, -1), f"{p}{side}Shoulder")
        b[f"{p}{side}ForeArm"] = ((x * 42, 140, -1), (x * 66, 136, 1), f"{p}{side}Arm")
        b[f"{p}{side}UpLeg"] = ((x * 9, 96, 0), (x * 10, 54, 1), f"{p}Hips")
        b[f"{p}{side}Leg"] = ((x * 10, 54, 1), (x * 10, 10, -2), f"{p}{side}UpLeg")
        b[f"{p}{side}Foot"] = ((x * 10, 10, -2), (x * 10, 2, 12), f"{p}{side}Leg")
    return b


def scene_state(context):
    """Everything a failed operator must leave as it was."""
    import bpy
    state = {"objects": sorted(o.name for o in bpy.data.objects),
             "images": sorted(i.name for i in bpy.data.images),
             "actions": sorted(a.name for a in bpy.data.actions)}
    for ob in bpy.data.objects:
        state[ob.name] = [round(v, 6) for row in ob.matrix_world for v in row]
        if ob.type == 'ARMATURE':
            for pb in ob.pose.bones:
                state[ob.name + "/" + pb.name] = [round(v, 6) for row in pb.matrix_basis for v in row]
                state[ob.name + "/" + pb.name + "/c"] = len(pb.constraints)
    return state


def figure_folder(folder, postures, k, frames=None, hidden=None, skip=()):
    """One figure file per posture (seen from root direction k) in `folder`: shot_NNN.json with
    `frame` keys from `frames` (None: no frame key), hidden joints per index ({i: names}), and the
    indices in `skip` written as skipped frames with no markers."""
    os.makedirs(folder, exist_ok=True)
    body = core().body
    paths = []
    for i, joints in enumerate(postures):
        path = os.path.join(str(folder), f"shot_{i:03d}.json")
        points = project(np.asarray(joints, dtype=float), k)
        figure_json(path, points, k, hidden=(hidden or {}).get(i, ()))
        with open(path) as f:
            data = json.load(f)
        if frames is not None:
            data["frame"] = int(frames[i])
        if i in skip:
            data["skip"] = True
            data["joints"] = {n: None for n in body.JOINTS}
        with open(path, "w") as f:
            json.dump(data, f)
        paths.append(path)
    return paths


def key_frames(ob, data_path=None):
    """{(data_path, index): [frames]} of the keys animating `ob` (its Action, both Blender versions)."""
    fcurves = load_package().posture_addon.keying.fcurves_of(ob)
    out = {}
    for fc in fcurves or ():
        if data_path is None or fc.data_path == data_path:
            out[(fc.data_path, fc.array_index)] = [round(k.co[0], 6) for k in fc.keyframe_points]
    return out


def action_state(ob):
    """The keys of `ob`'s Action as plain numbers, to compare before and after."""
    fcurves = load_package().posture_addon.keying.fcurves_of(ob)
    ad = ob.animation_data
    return {"action": None if ad is None or ad.action is None else ad.action.name,
            "keys": sorted((fc.data_path, fc.array_index, tuple(round(v, 6) for k in fc.keyframe_points for v in k.co))
                           for fc in (fcurves or ()))}
