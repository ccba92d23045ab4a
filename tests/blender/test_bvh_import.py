"""The BVH that core writes for a shot (reconstruct-sequence --bvh) read back through Blender's own
BVH importer: the same joint positions as the JSON Lines' joints3d, to 1e-4."""

import contextlib
import io
import json
import os
import warnings

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import posture_bhelpers as h  # noqa: E402


def shot_files(folder, frames=6, skip=(2,)):
    """A library and the figures of a posture turning in front of the camera, one frame skipped."""
    core = h.core()
    postures = h.mannequin_postures(200, seed=3)
    library = h.library_of(postures)
    library.save(os.path.join(folder, "lib.npz"))
    paths = []
    for t in range(frames):
        turned = postures[5] @ core.body.yaw_matrices(np.array(0.05 * t)).T
        path = h.figure_json(os.path.join(folder, f"f{t}.json"), h.project(turned, 2), 2)
        data = json.load(open(path))
        data["frame"] = t + 1
        if t in skip:
            data = {"format": "posture-figure/1", "joints": {n: None for n in core.body.JOINTS}, "skip": True,
                    "frame": t + 1}
        with open(path, "w") as f:
            json.dump(data, f)
        paths.append(path)
    return os.path.join(folder, "lib.npz"), paths


def test_blenders_importer_reads_the_shots_joints(clean, tmp_path):
    import importlib
    core = h.core()
    cli = importlib.import_module(f"{h.NAME}.core.cli")
    lib, paths = shot_files(str(tmp_path))
    out, bvh = tmp_path / "out.jsonl", tmp_path / "shot.bvh"
    numpy_errors = np.geterr()
    with contextlib.redirect_stderr(io.StringIO()), warnings.catch_warnings():   # main() silences both
        status = cli.main(["reconstruct-sequence", *paths, "--library", lib, "-o", str(out), "--bvh", str(bvh)])
    np.seterr(**numpy_errors)
    assert status == 0
    bpy.ops.import_anim.bvh(filepath=str(bvh), rotate_mode="NATIVE", axis_forward="-Z", axis_up="Y",
                            frame_start=1, update_scene_fps=False)
    armature = next(o for o in clean.scene.objects if o.type == "ARMATURE")
    assert {b.name for b in armature.data.bones} == set(core.body.JOINTS)
    lines = [json.loads(line) for line in out.read_text().splitlines()]
    checked = 0
    for line in lines:
        if "joints3d" not in line:
            continue
        clean.scene.frame_set(line["frame"])
        for name in core.body.JOINTS:
            p = armature.matrix_world @ armature.pose.bones[name].head
            # the importer turns Y up into Blender's Z up: (x, y, z) -> (x, -z, y)
            got = np.array([p.x, p.z, -p.y])
            np.testing.assert_allclose(got, line["joints3d"][name], atol=1e-4)
        checked += 1
    assert checked == len(paths) - 1
    # the skipped frame is there too, between its neighbours, with the shot's bone lengths
    clean.scene.frame_set(3)
    pose = armature.pose.bones
    lengths = [(pose["left_elbow"].head - pose["left_shoulder"].head).length,
               (pose["right_knee"].head - pose["right_hip"].head).length]
    want = [np.linalg.norm(np.subtract(lines[0]["joints3d"][b], lines[0]["joints3d"][a]))
            for a, b in (("left_shoulder", "left_elbow"), ("right_hip", "right_knee"))]
    np.testing.assert_allclose(lengths, want, rtol=1e-4)
