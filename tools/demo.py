#!/usr/bin/env python
"""Posture's demo (`make demo`): sample photos in, posed mannequins out, headless.

    .venv/bin/python tools/demo.py [--samples out/samples] [--out out/demo] [--rebuild] [--docs]

1. the built-in posture library (core.builtin.load_builtin_library), built if needed;
2. the sample scenes (sample_scenes/build.py), built if missing;
3. per sample, the product path in Blender: a new scene, Load Reference Image, Import Figure,
   Create Mannequin, Reconstruct (bpy.ops.posture.*), and the same figure through core directly;
4. per sample a contact sheet out/demo/NAME.png: the reference image with its markers and
   skeleton, the reconstruction seen from the reference camera, and seen from the side (the
   camera turned 90 degrees toward the person's left), the true pose as a grey ghost;
5. the error against the known truth (CONTRACT §7: PA-MPJPE in mm, nRMSE) and the time.

Workbench only: no GPU and no display needed. --docs also writes the README's pictures
(docs/images/demo-*.png, downscaled).
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

DOCS_SAMPLES = ("walk", "sit_chair", "arabesque")    # the README's pictures
DOCS_WIDTH = 1040
GHOST_COLOUR = (0.30, 0.30, 0.33, 1.0)
GHOST_ALPHA = 0.45
REC_ALPHA = 0.88
SIDE_TURN = math.pi / 2.0       # the side camera: turned 90 degrees about the vertical, toward the person's left


def samples_ready(folder: Path, size: int) -> bool:
    index = folder / "index.json"
    if not index.exists():
        return False
    try:
        data = json.loads(index.read_text())
    except (OSError, json.JSONDecodeError):
        return False
    if data.get("size") != size or not data.get("samples"):
        return False
    return all((folder / e[key]).exists() for e in data["samples"] for key in ("image", "figure", "truth"))


def _place_pose(pkg, ob, joints_cam, plane, scale, pelvis_world, view_layer):
    """Pose mannequin `ob` with joints in the reference camera's frame (CONTRACT §2), pelvis at pelvis_world."""
    from mathutils import Matrix
    pa = pkg.posture_addon
    mapping = pa.rigs.resolve_mapping(ob)
    rest = pa.rigs.rest_joints(ob, mapping)
    to_arm = pkg.core.retarget.camera_to_armature(rest)
    pa.pose.apply_pose(ob, mapping, np.asarray(joints_cam) @ to_arm.T, 'RIGID', view_layer)
    bone, end = mapping.joints["pelvis"]
    pb = ob.pose.bones[bone]
    pelvis_pose = np.array(pb.head if end == "head" else pb.tail)
    rot = pkg.core.retarget.object_rotation(plane.rotation(), rest)
    m = np.eye(4)
    m[:3, :3] = rot * scale
    m[:3, 3] = np.asarray(pelvis_world) - scale * rot @ pelvis_pose
    ob.matrix_world = Matrix(m.tolist())
    view_layer.update()


def _side_camera(scene, ref, pivot, bodies_vertices, B):
    """A copy of the reference camera turned about the vertical through `pivot`, recentred on the bodies."""
    import bpy
    from mathutils import Matrix
    data = ref.data.copy()
    data.name = "Side Camera"
    cam = bpy.data.objects.new("Side Camera", data)
    scene.collection.objects.link(cam)
    c, s = math.cos(SIDE_TURN), math.sin(SIDE_TURN)
    turn = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    to, back = np.eye(4), np.eye(4)
    to[:3, 3], back[:3, 3] = pivot, -np.asarray(pivot)
    m = to @ turn @ back @ np.array(ref.matrix_world)
    rot = m[:3, :3] / np.linalg.norm(m[:3, :3], axis=0)
    local = (bodies_vertices - m[:3, 3]) @ rot
    lo, hi = local[:, :2].min(axis=0), local[:, :2].max(axis=0)
    m[:3, 3] += rot[:, :2] @ (0.5 * (lo + hi))
    extent = float(np.max(hi - lo)) * 1.08
    if extent > data.ortho_scale:
        data.ortho_scale = extent
    cam.matrix_world = Matrix(m.tolist())
    bpy.context.view_layer.update()
    return cam


def demo_sample(pkg, lib, folder: Path, entry: dict, out: Path, tmp: Path, size: int) -> dict:
    import bpy
    from sample_scenes import build as B
    from sample_scenes import sheet
    core, pa = pkg.core, pkg.posture_addon
    J, JI = core.body.JOINTS, core.body.JOINT_INDEX
    name = entry["name"]
    png, fig_path = folder / entry["image"], folder / entry["figure"]
    truth = json.loads((folder / entry["truth"]).read_text())
    true3d = np.array([truth["joints3d"][n] for n in J])
    height = float(truth["height"])
    k = int(truth["root_direction"])

    # the product path: a new scene, the image, the figure, the mannequin, Reconstruct
    bpy.ops.wm.read_factory_settings(use_empty=True)
    context = bpy.context
    scene = context.scene
    B.setup_render(scene, size, transparent=True)
    B.call(bpy.ops.posture.load_image, filepath=str(png), projection='ORTHO')
    B.call(bpy.ops.posture.import_figure, filepath=str(fig_path))
    B.call(bpy.ops.posture.create_mannequin)            # the ghost of the true pose (posed below)
    ghost = scene.posture.armature
    ghost.name = "True Pose"
    B.colour_body(B.body_of(ghost), sided=False, colour=GHOST_COLOUR, name="Ghost")
    B.call(bpy.ops.posture.create_mannequin)            # the armature Reconstruct poses
    ob = scene.posture.armature
    B.colour_body(B.body_of(ob), name="Mannequin")
    t = time.perf_counter()
    B.call(bpy.ops.posture.reconstruct)
    t_addon = time.perf_counter() - t
    result = pa.reconstruction.run_again(context, "demo")     # the same solve, as core's Result

    # the same figure through core directly, with the add-on's options (its reference camera is
    # orthographic: no photo perspective assumed) and, as the add-on solves it, without the
    # person's lengths (the mannequin is not taken for the person: "Rig Is the Person" is off)
    figure = core.figure.load_figure(fig_path)
    figure.segment_lengths = {}
    t = time.perf_counter()
    direct = core.reconstruct.reconstruct(figure, lib, top_k=scene.posture.top_k, options=pa.reconstruction.OPTIONS)
    t_core = time.perf_counter() - t

    # what is on the mannequin now, back in the camera frame (pelvis at the origin, metres)
    plane = pa.scene.image_plane(scene)
    mapping = pa.rigs.resolve_mapping(ob)
    posed = pa.pose.posed_joints(ob, mapping)
    scale = float(np.mean(ob.matrix_world.to_scale()))
    posed3d = B.camera_frame(plane.camera, posed, posed[JI["pelvis"]]) / scale

    m = core.metrics
    scores = {
        "pa_mpjpe_mm": m.pa_mpjpe_mm(result.joints3d, true3d, height),
        "nrmse": m.nrmse(result.joints3d, true3d, height),
        "nrmse_pivotal": m.nrmse(result.pivotal_joints3d, true3d, height),
        "pa_mpjpe_mm_core": m.pa_mpjpe_mm(direct.joints3d, true3d, height),
        "nrmse_core": m.nrmse(direct.joints3d, true3d, height),
        "pa_mpjpe_mm_mannequin": m.pa_mpjpe_mm(posed3d, true3d, height),
        "nrmse_mannequin": m.nrmse(posed3d, true3d, height),
        "depth_signs": m.depth_sign_counts(result.joints3d, true3d),
        "core_vs_addon": float(np.max(np.abs(direct.joints3d - result.joints3d))),
        "pivotal": int(result.pivotal), "pivotal_source": result.pivotal_source,
        "same_pivotal": int(direct.pivotal) == int(result.pivotal),
        "ms_addon": t_addon * 1e3, "ms_core": t_core * 1e3,
    }

    # the ghost: the true pose at the reconstruction's scale, pelvis on the reconstructed pelvis
    pelvis_world = posed[JI["pelvis"]]
    _place_pose(pkg, ghost, true3d, plane, scale, pelvis_world, context.view_layer)
    depsgraph = context.evaluated_depsgraph_get()
    body_rec, body_ghost = B.body_of(ob), B.body_of(ghost)
    verts = np.vstack([B.body_vertices(body_rec, depsgraph), B.body_vertices(body_ghost, depsgraph)])
    side = _side_camera(scene, plane.camera, pelvis_world, verts, B)

    layers = {}
    for view, cam in (("ref", plane.camera), ("side", side)):
        for who, show in (("rec", body_rec), ("ghost", body_ghost)):
            body_rec.hide_render, body_ghost.hide_render = show is not body_rec, show is not body_ghost
            layers[view, who] = B.read_image(B.render(scene, cam, tmp / f"{name}-{view}-{who}.png"))

    # the panels
    reference = B.read_image(png)[..., :3]
    fig = json.loads(fig_path.read_text())
    markers = {n: (tuple(p) if p is not None else None) for n, p in fig["joints"].items()}
    links = pa.physical_links.LINKS
    p1 = reference.copy()
    sheet.skeleton(p1, markers, links)

    def view_panel(view):
        img = np.empty(layers[view, "rec"].shape[:2] + (3,))
        img[:] = sheet.to_srgb(B.BACKGROUND)
        img = sheet.over(img, layers[view, "ghost"], GHOST_ALPHA)
        return sheet.over(img, layers[view, "rec"], REC_ALPHA)

    label = core.body.root_direction_label
    turned = (k + 1) % 8 + 1        # +90 degrees toward the person's left: two root directions on
    panels = [sheet.panel(p1, f"reference, root direction {k} ({label(k)})"),
              sheet.panel(view_panel("ref"), "reconstruction, reference camera"),
              sheet.panel(view_panel("side"), f"side view (camera 90 deg on): {label(turned)}")]
    footer = [f"{name.replace('_', ' ')}: PA-MPJPE {scores['pa_mpjpe_mm']:.0f} mm, nRMSE {scores['nrmse']:.3f} "
              f"(pivotal {scores['nrmse_pivotal']:.3f}), depth signs {scores['depth_signs'][0]}/"
              f"{scores['depth_signs'][1]}; pivotal posture {result.pivotal} of {len(lib)} "
              f"({result.pivotal_source.replace('builtin:', '')})",
              "markers: truth + 1.5 px noise. left = blue, right = red. grey ghost = the true pose "
              "(pelvis on pelvis)"]
    img = sheet.sheet(panels, footer)
    path = sheet.write_png(out / f"{name}.png", img)
    return {"name": name, "family": truth["family"], "root_direction": k, "sheet": str(path),
            "image": img, "result": core.reconstruct.result_to_dict(direct, str(fig_path)), **scores}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Posture's demo: reconstruct the sample scenes and draw contact sheets.")
    ap.add_argument("--samples", default=str(ROOT / "out" / "samples"), help="sample scenes (default out/samples/)")
    ap.add_argument("--out", default=str(ROOT / "out" / "demo"), help="contact sheets (default out/demo/)")
    ap.add_argument("--size", type=int, default=512, help="sample image size in pixels (default 512)")
    ap.add_argument("--rebuild", action="store_true", help="build the sample scenes again")
    ap.add_argument("--docs", action="store_true", help="also write docs/images/demo-*.png (downscaled)")
    ap.add_argument("--verbose", action="store_true", help="show Blender's own output")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    try:
        import bpy  # noqa: F401
    except ImportError:
        print("error: the demo needs Blender as a Python module (bpy): run `make setup` and use .venv/bin/python",
              file=sys.stderr)
        return 2
    from sample_scenes import build as B
    from sample_scenes import sheet
    pkg = B.load_posture()
    core = pkg.core

    t = time.perf_counter()
    had = core.builtin.builtin_path().exists()
    lib = core.builtin.load_builtin_library()
    print(f"Built-in library: {len(lib)} postures ({'loaded' if had else 'built'} in "
          f"{time.perf_counter() - t:.1f} s, {core.builtin.builtin_path()})")

    folder, out = Path(args.samples), Path(args.out)
    if not args.rebuild and samples_ready(folder, args.size):
        print(f"Sample scenes: {folder} (already built; --rebuild builds them again)")
    else:
        t = time.perf_counter()
        print(f"Building the sample scenes into {folder}")
        B.build_samples(folder, args.size, log=print, verbose=args.verbose)
        print(f"  ... in {time.perf_counter() - t:.1f} s")
    entries = json.loads((folder / "index.json").read_text())["samples"]
    out.mkdir(parents=True, exist_ok=True)

    print(f"Reconstructing {len(entries)} samples (Blender operators and core) into {out}")
    print("  (PA-MPJPE and nRMSE of the reconstruction against the truth; 'pivotal': the nRMSE of the retrieved\n"
          "   posture alone; 'mannequin': PA-MPJPE of the pose read back from the posed armature; 'core=addon':\n"
          "   the operators and core.reconstruct gave the same joints)")
    print(f"  {'sample':<10} {'k':>2}  {'PA-MPJPE':>8}  {'nRMSE':>6}  {'pivotal':>7}  "
          f"{'mannequin':>9}  {'core=addon':>10}  time")
    rows = []
    tmp = Path(tempfile.mkdtemp(prefix="posture-demo-"))
    try:
        for entry in entries:
            t = time.perf_counter()
            with B.quiet(not args.verbose):
                r = demo_sample(pkg, lib, folder, entry, out, tmp, args.size)
            r["seconds"] = time.perf_counter() - t
            rows.append(r)
            # the scene keeps the markers in float32: joints within 1e-5 are the same
            agree = "yes" if r["same_pivotal"] and r["core_vs_addon"] < 1e-5 else f"{r['core_vs_addon']:.1e}"
            print(f"  {r['name']:<10} {r['root_direction']:>2}  {r['pa_mpjpe_mm']:>5.0f} mm  {r['nrmse']:>6.3f}  "
                  f"{r['nrmse_pivotal']:>7.3f}  {r['pa_mpjpe_mm_mannequin']:>6.0f} mm  {agree:>10}  "
                  f"{r['seconds']:.1f} s  -> {r['sheet']}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    summary = {"format": "posture-demo/1", "library": len(lib), "samples": [
        {k: v for k, v in r.items() if k not in ("image", "result")} for r in rows]}
    core.io.write_atomic(out / "results.json", json.dumps(summary, indent=2) + "\n")
    core.io.write_atomic(out / "results.jsonl", "".join(json.dumps(r["result"]) + "\n" for r in rows))
    if rows:
        print(f"  mean PA-MPJPE {np.mean([r['pa_mpjpe_mm'] for r in rows]):.0f} mm, "
              f"mean nRMSE {np.mean([r['nrmse'] for r in rows]):.3f} "
              f"(PA-MPJPE with the person scaled to 1.7 m; nRMSE over the nine segments / height)")
    if args.docs:
        docs = ROOT / "docs" / "images"
        docs.mkdir(parents=True, exist_ok=True)
        for r in rows:
            if r["name"] in DOCS_SAMPLES:
                img = r["image"]
                small = sheet.resize(img, DOCS_WIDTH, int(round(img.shape[0] * DOCS_WIDTH / img.shape[1])))
                p = sheet.write_png(docs / f"demo-{r['name']}.png", small)
                print(f"  README picture: {p.relative_to(ROOT)} ({p.stat().st_size // 1024} KB)")
    print(f"Contact sheets: {out}/*.png; results: {out}/results.json, results.jsonl; "
          f"total {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
