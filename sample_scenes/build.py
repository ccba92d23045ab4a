#!/usr/bin/env python
"""Build Posture's sample scenes headless with bpy.

    .venv/bin/python sample_scenes/build.py [--out out/samples] [--size 512] [--only walk,kick]

The add-on's mannequin is posed in a few postures of different families of the
built-in synthesiser (core.synthesis), each seen from another of the eight root
directions (CONTRACT §2), rendered with Workbench through a level orthographic
camera, and marked: the 14 markers are the rendered mannequin's true joints
projected into pixels (bpy_extras.object_utils.world_to_camera_view; v points
down from the top-left) plus Gaussian labelling noise (sigma 1.5 px, seeded).
For every sample NAME the folder gets

    NAME.png           the reference image
    NAME.figure.json   posture-figure/1: the markers, root_direction k, the mannequin's segment_lengths
    NAME.truth.json    the truth: joints3d in the contract's camera frame (x image right, y up,
                       z toward the camera, pelvis at the origin, metres), the noise-free pixels,
                       the person's height (CONTRACT §7), the camera, where the posture came from
    NAME.blend         for an artist: the image loaded with Load Reference Image (its camera is the
                       render camera, so the photo, the markers and the true pose line up), the
                       figure imported as markers, a rest mannequin ready for Reconstruct, and the
                       true pose in the collection "Sample Truth" (hidden; show it to compare)

and index.json lists them. Same arguments, same figures and truths: the posture
choice, the camera and the noise are all fixed by the seeds.

The postures come from core.synthesis.synthesize with --posture-seed (default 1).
The built-in library is synthesize(seed=0): with the default the samples are
postures the library has never seen (an honest demo); --posture-seed 0 takes
them from the library itself, so the retrieval can find each one exactly.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import importlib.util
import json
import math
import os
import sys
import tempfile
import time
import zlib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "posture_dev"        # the name tests/blender loads the repository under: one copy per process

# (name, family of core.synthesis, root direction k, rank): six families, six of the eight root
# directions. rank picks the family's posture: the one at that quantile of the distance from the
# family's mean posture (0 = the most typical, 1 = the most unusual), chosen by eye so that the
# walk strides, the kick kicks and the sitter sits upright.
SAMPLES = (
    ("walk", "walk", 3, 0.85),               # left profile
    ("sit_chair", "sit_chair", 8, 0.7),      # front-right
    ("reach_up", "reach_up", 1, 0.85),       # front
    ("kick", "kick", 7, 0.5),                # right profile
    ("guard", "guard", 2, 0.85),             # front-left
    ("arabesque", "arabesque", 4, 0.85),     # back-left
)
POSTURE_SEED = 1
NOISE_SEED = 0
NOISE_PX = 1.5
SIZE = 512
CAMERA_DISTANCE = 10.0     # camera to the pelvis along the view axis (metres); image distance = twice that
MARGIN = 1.22              # ortho scale = the body's larger extent in the image times this

LEFT_COLOUR = (0.30, 0.52, 0.92, 1.0)     # the add-on's marker colours, a little softer
RIGHT_COLOUR = (0.92, 0.38, 0.32, 1.0)
CENTRE_COLOUR = (0.80, 0.80, 0.78, 1.0)
BACKGROUND = (0.86, 0.87, 0.89)
TRUTH_FORMAT = "posture-sample-truth/1"


# ------------------------------------------------------------------ the add-on

_MODULES = ("core.body", "core.builtin", "core.bvh", "core.figure", "core.io", "core.metrics", "core.reconstruct",
            "core.synthesis", "posture_addon.pose", "posture_addon.reconstruction", "posture_addon.rigs",
            "posture_addon.scene", "posture_addon.library", "posture_addon.physical_links")

_registered_here = False


def load_posture():
    """The repository root as the package `posture_dev`, registered with Blender (once per process).

    When this call registers it, it is unregistered again at exit (unload_posture): bpy 4.5 as a
    module hangs at interpreter exit while add-on classes are registered."""
    global _registered_here
    import bpy  # noqa: F401  (fails here, clearly, without bpy)
    if PACKAGE in sys.modules:
        pkg = sys.modules[PACKAGE]
    else:
        spec = importlib.util.spec_from_file_location(PACKAGE, ROOT / "__init__.py",
                                                      submodule_search_locations=[str(ROOT)])
        pkg = importlib.util.module_from_spec(spec)
        sys.modules[PACKAGE] = pkg
        spec.loader.exec_module(pkg)
    if not hasattr(bpy.types.Scene, "posture"):
        pkg.register()
        if not _registered_here:
            atexit.register(unload_posture)
        _registered_here = True
    for module in _MODULES:
        importlib.import_module(f"{PACKAGE}.{module}")
    return pkg


def unload_posture():
    """Unregister what load_posture registered (nothing if someone else registered it)."""
    global _registered_here
    if not _registered_here:
        return
    _registered_here = False
    pkg = sys.modules.get(PACKAGE)
    if pkg is not None:
        try:
            pkg.unregister()
        except Exception as exc:    # already unregistered: nothing left to do at exit
            print(f"posture: unregister: {exc}", file=sys.stderr)
    for name in [m for m in sys.modules if m == PACKAGE or m.startswith(PACKAGE + ".")]:
        del sys.modules[name]      # a later load imports (and registers) the package afresh


@contextlib.contextmanager
def quiet(enabled=True):
    """Blender's own chatter (operator reports, "Saved: ...", GPU notes) off the terminal: file
    descriptors 1 and 2 go to a temporary file, shown only if the block raises."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as log:
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)
        try:
            yield
        except BaseException:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            log.seek(0)
            sys.stderr.write(log.read().decode("utf-8", "replace")[-4000:])
            raise
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])


def call(op, **kwargs):
    """Run a bpy.ops operator; raise with the operator's own report when it does not finish."""
    result = op(**kwargs)
    if result != {'FINISHED'}:
        raise RuntimeError(f"{op.idname_py()} returned {result} (see its report above)")
    return result


# ------------------------------------------------------------------ postures

def choose_postures(core, posture_seed=POSTURE_SEED, samples=SAMPLES):
    """{name: (index, joints (14, 3) Y up facing +Z, metres)}, from core.synthesis.synthesize(seed=...):
    per sample, among its family's drawn postures (the first half; the second half mirrors them),
    the one at the sample's rank of the distance from the family's mean posture."""
    postures = core.synthesis.synthesize(seed=posture_seed)
    out = {}
    for name, family, _, rank in samples:
        idx = np.flatnonzero(postures.family == family)
        if idx.size == 0:
            raise ValueError(f"no family {family!r} in core.synthesis")
        drawn = idx[: max(1, idx.size // 2)]
        joints = postures.joints[drawn]
        spread = np.linalg.norm(joints - joints.mean(axis=0), axis=-1).sum(axis=-1)
        order = np.argsort(spread, kind="stable")
        i = int(drawn[order[int(round(rank * (len(order) - 1)))]])
        out[name] = (i, postures.joints[i].copy())
    return out


def yup_to_blender(p):
    """Core's Y-up frame (facing +Z, left +X) -> Blender's Z-up (facing -Y, left +X): (x, y, z) -> (x, -z, y)."""
    p = np.asarray(p, dtype=np.float64)
    return np.stack([p[..., 0], -p[..., 2], p[..., 1]], axis=-1)


# ------------------------------------------------------------------ scene helpers (shared with tools/demo.py)

def setup_render(scene, size, transparent=False):
    """Workbench, studio light, material colours, Standard view transform (colours as written)."""
    import bpy
    r = scene.render
    r.engine = 'BLENDER_WORKBENCH'
    r.resolution_x = r.resolution_y = int(size)
    r.resolution_percentage = 100
    r.film_transparent = transparent
    r.image_settings.file_format = 'PNG'
    r.image_settings.color_mode = 'RGBA' if transparent else 'RGB'
    r.image_settings.color_depth = '8'
    for attr in dir(r):                 # no date, time or render time in the PNG: same scene, same bytes
        if attr.startswith("use_stamp"):
            setattr(r, attr, False)
    sh = scene.display.shading
    sh.light = 'STUDIO'
    sh.color_type = 'MATERIAL'
    sh.show_object_outline = True
    sh.object_outline_color = (0.12, 0.12, 0.14)
    sh.show_cavity = False
    sh.show_shadows = False
    scene.display.render_aa = '8'
    scene.view_settings.view_transform = 'Standard'
    scene.view_settings.look = 'None'
    if scene.world is None:
        scene.world = bpy.data.worlds.new("Sample World")
    scene.world.color = BACKGROUND


def render(scene, camera, path):
    """Render `scene` through `camera` into the PNG `path` (returns the path)."""
    import bpy
    scene.camera = camera
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    return Path(path)


def read_image(path):
    """A PNG as (h, w, 4) float, row 0 at the top (bpy reads it; pixels come bottom row first)."""
    import bpy
    img = bpy.data.images.load(str(path))
    try:
        w, h = img.size
        buf = np.empty(w * h * 4, dtype=np.float32)
        img.pixels.foreach_get(buf)
    finally:
        bpy.data.images.remove(img)
    return buf.reshape(h, w, 4)[::-1].astype(np.float64)


def body_of(armature):
    for child in armature.children:
        if child.type == 'MESH':
            return child
    raise RuntimeError(f"{armature.name} has no body mesh")


def colour_body(body, sided=True, colour=None, name="Sample"):
    """Materials on the mannequin's boxes: left limbs blue, right limbs red, the rest grey
    (or one colour for all)."""
    import bpy
    mesh = body.data
    mesh.materials.clear()
    cols = {"L": LEFT_COLOUR, "R": RIGHT_COLOUR, "C": CENTRE_COLOUR} if sided else {"C": colour or CENTRE_COLOUR}
    slot = {}
    for key, rgba in cols.items():
        mat = bpy.data.materials.new(f"{name} {key}")
        mat.diffuse_color = rgba
        slot[key] = len(mesh.materials)
        mesh.materials.append(mat)
    groups = {vg.index: vg.name for vg in body.vertex_groups}
    side = []
    for v in mesh.vertices:
        g = groups[v.groups[0].group] if len(v.groups) else ""
        side.append("L" if g.endswith(".L") else "R" if g.endswith(".R") else "C")
    for poly in mesh.polygons:
        key = side[poly.vertices[0]] if sided else "C"
        poly.material_index = slot[key]


def body_vertices(body, depsgraph):
    """(n, 3) world positions of the posed body's vertices."""
    ev = body.evaluated_get(depsgraph)
    mesh = ev.to_mesh()
    try:
        co = np.empty(len(mesh.vertices) * 3)
        mesh.vertices.foreach_get("co", co)
        co = co.reshape(-1, 3)
        m = np.array(ev.matrix_world)
        return co @ m[:3, :3].T + m[:3, 3]
    finally:
        ev.to_mesh_clear()


def project_pixels(scene, camera, points):
    """World points -> pixels (u right, v down from the top-left) through the scene's render camera."""
    from bpy_extras.object_utils import world_to_camera_view
    from mathutils import Vector
    w, h = scene.render.resolution_x, scene.render.resolution_y
    out = []
    for p in points:
        ndc = world_to_camera_view(scene, camera, Vector(tuple(float(x) for x in p)))
        out.append((ndc.x * w, (1.0 - ndc.y) * h))
    return np.array(out)


def camera_frame(camera, points, origin):
    """World points -> CONTRACT §2's camera frame (the camera's local axes), `origin` at 0."""
    m = np.array(camera.matrix_world)
    rot = m[:3, :3] / np.linalg.norm(m[:3, :3], axis=0)
    return (np.asarray(points) - np.asarray(origin)) @ rot


def joints_dict(names, values, digits=6):
    return {n: [round(float(x), digits) for x in v] for n, v in zip(names, values)}


def _noise_rng(name, seed):
    return np.random.default_rng([int(seed), zlib.crc32(name.encode())])


# ------------------------------------------------------------------ one sample

def build_sample(pkg, out: Path, name: str, family: str, k: int, posture_index: int, joints_yup,
                 posture_seed: int, size: int = SIZE, noise_px: float = NOISE_PX,
                 noise_seed: int = NOISE_SEED, blend: bool = True) -> dict:
    import bpy
    core, pa = pkg.core, pkg.posture_addon
    J = core.body.JOINTS
    bpy.ops.wm.read_factory_settings(use_empty=True)
    context = bpy.context
    scene = context.scene
    setup_render(scene, size)

    # the true pose: the add-on's mannequin posed with the synthesised posture's segment directions
    call(bpy.ops.posture.create_mannequin)
    truth = scene.posture.armature
    truth.name, truth.data.name = "Sample Truth", "Sample Truth"
    body = body_of(truth)
    body.name = "Sample Truth Body"
    mapping = pa.rigs.resolve_mapping(truth)
    pa.pose.apply_pose(truth, mapping, yup_to_blender(joints_yup), 'RIGID', context.view_layer)
    colour_body(body, name="Sample Truth")
    depsgraph = context.evaluated_depsgraph_get()
    truth.location.z -= float(body_vertices(body, depsgraph)[:, 2].min())    # lowest point on the floor z = 0
    context.view_layer.update()
    depsgraph = context.evaluated_depsgraph_get()
    world = pa.pose.posed_joints(truth, mapping)
    verts = body_vertices(body, depsgraph)
    pelvis = world[core.body.JOINT_INDEX["pelvis"]]

    # a level orthographic camera at root direction k, framing the body
    theta = core.body.view_angle(k)
    toward = np.array([math.sin(theta), -math.cos(theta), 0.0])      # person -> camera (CONTRACT §2 in Z up)
    right = np.array([math.cos(theta), math.sin(theta), 0.0])        # image right
    up = np.array([0.0, 0.0, 1.0])
    a, b = (verts - pelvis) @ right, (verts - pelvis) @ up
    cu, cv = 0.5 * (a.min() + a.max()), 0.5 * (b.min() + b.max())
    ortho = MARGIN * float(max(a.max() - a.min(), b.max() - b.min()))
    cam_data = bpy.data.cameras.new("Sample Camera")
    cam_data.type = 'ORTHO'
    cam_data.ortho_scale = ortho
    cam_data.clip_start, cam_data.clip_end = 0.01, 4.0 * CAMERA_DISTANCE
    cam = bpy.data.objects.new("Sample Camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = tuple(pelvis + cu * right + cv * up + CAMERA_DISTANCE * toward)
    cam.rotation_euler = (math.pi / 2.0, 0.0, theta)
    context.view_layer.update()

    png = out / f"{name}.png"
    render(scene, cam, png)

    exact = project_pixels(scene, cam, world)
    noisy = exact + _noise_rng(name, noise_seed).normal(0.0, noise_px, exact.shape)
    if not (np.all(noisy >= 0) and np.all(noisy[:, 0] <= size) and np.all(noisy[:, 1] <= size)):
        raise RuntimeError(f"{name}: a marker falls outside the image")
    lengths = pa.rigs.rest_segment_lengths(truth, mapping)
    figure = {
        "format": core.figure.FORMAT,
        "image": {"width": size, "height": size, "path": png.name},
        "root_direction": int(k),
        "joints": {n: [round(float(u), 3), round(float(v), 3)] for n, (u, v) in zip(J, noisy)},
        "segment_lengths": {n: round(float(lengths[n]), 6) for n in core.body.SEGMENT_NAMES},
        "feet_on_floor": False,
    }
    fig_path = out / f"{name}.figure.json"
    core.io.write_atomic(fig_path, json.dumps(figure, indent=2) + "\n")
    core.figure.load_figure(fig_path)          # validates (BadInput if not)

    rest = pa.rigs.rest_joints(truth, mapping)
    head = np.array(truth.data.bones["Head"].head_local)
    height = float(core.bvh.skeleton_height(np.vstack([rest, head])))
    joints3d = camera_frame(cam, world, pelvis)
    truth_data = {
        "format": TRUTH_FORMAT,
        "name": name,
        "family": family,
        "posture": {"synthesis_seed": int(posture_seed), "index": int(posture_index),
                    "in_builtin_library": int(posture_seed) == core.builtin.SEED},
        "root_direction": int(k),
        "root_direction_name": core.body.root_direction_label(int(k)),
        "units": "m",
        "height": round(height, 6),
        "joints3d": joints_dict(J, joints3d),
        "pixels": joints_dict(J, exact, 3),
        "noise": {"sigma_px": noise_px, "seed": int(noise_seed)},
        "camera": {"type": "ORTHO", "ortho_scale": round(ortho, 6), "distance": CAMERA_DISTANCE,
                   "matrix_world": [[round(float(x), 6) for x in row] for row in cam.matrix_world],
                   "width": size, "height": size},
        "world_joints": joints_dict(J, world),
        "image": png.name,
        "figure": fig_path.name,
    }
    truth_path = out / f"{name}.truth.json"
    core.io.write_atomic(truth_path, json.dumps(truth_data, indent=2) + "\n")

    blend_path = None
    if blend:
        blend_path = out / f"{name}.blend"
        _artist_file(pkg, scene, cam, truth, png, fig_path, blend_path, ortho)
    return {"name": name, "family": family, "root_direction": int(k), "image": png.name,
            "figure": fig_path.name, "truth": truth_path.name,
            "blend": blend_path.name if blend_path else None}


def _artist_file(pkg, scene, cam, truth, png, fig_path, blend_path, ortho):
    """The .blend: reference camera = render camera, markers imported, a rest mannequin, truth hidden."""
    import bpy
    context = bpy.context
    s = scene.posture
    s.projection = 'ORTHO'
    s.plane_size = ortho
    s.image_distance = 2.0 * CAMERA_DISTANCE        # Reconstruct puts the pelvis at half of it: the true depth
    call(bpy.ops.posture.load_image, filepath=str(png), projection='ORTHO')
    ref = s.camera
    ref.matrix_world = cam.matrix_world.copy()     # the photo and the markers are parented to it
    context.view_layer.update()
    scene.camera = ref
    bpy.data.objects.remove(cam, do_unlink=True)
    call(bpy.ops.posture.import_figure, filepath=str(fig_path))
    # the true pose, kept for comparison in a hidden collection
    coll = bpy.data.collections.new("Sample Truth")
    scene.collection.children.link(coll)
    for ob in (truth, *truth.children):
        for c in list(ob.users_collection):
            c.objects.unlink(ob)
        coll.objects.link(ob)
    coll.hide_render = True
    context.view_layer.layer_collection.children[coll.name].hide_viewport = True
    # a rest mannequin at the origin, the armature Reconstruct poses
    context.view_layer.active_layer_collection = context.view_layer.layer_collection
    call(bpy.ops.posture.create_mannequin)
    colour_body(body_of(s.armature), name="Mannequin")
    image = s.image
    image.pack()
    image.filepath = "//" + png.name
    bpy.ops.wm.save_as_mainfile(filepath=str(blend_path), compress=True)
    for leftover in (blend_path.with_suffix(".blend1"),):
        if leftover.exists():
            leftover.unlink()


# ------------------------------------------------------------------ all of them

def build_samples(out=None, size=SIZE, only=None, posture_seed=POSTURE_SEED, noise_px=NOISE_PX,
                  noise_seed=NOISE_SEED, blend=True, log=print, verbose=False) -> list[dict]:
    pkg = load_posture()
    out = Path(out or ROOT / "out" / "samples")
    out.mkdir(parents=True, exist_ok=True)
    chosen = [s for s in SAMPLES if not only or s[0] in only]
    unknown = set(only or ()) - {s[0] for s in SAMPLES}
    if unknown:
        raise ValueError(f"no sample {sorted(unknown)[0]!r} (samples: {', '.join(s[0] for s in SAMPLES)})")
    postures = choose_postures(pkg.core, posture_seed, chosen)
    entries = []
    for name, family, k, _ in chosen:
        t = time.perf_counter()
        index, joints = postures[name]
        with quiet(not verbose):
            entries.append(build_sample(pkg, out, name, family, k, index, joints, posture_seed, size, noise_px,
                                        noise_seed, blend))
        if log:
            log(f"  {name:<10} {family:<10} k={k} ({pkg.core.body.root_direction_label(k)}): "
                f"{time.perf_counter() - t:.1f} s")
    index = {"format": "posture-samples/1", "size": size, "posture_seed": posture_seed,
             "noise_sigma_px": noise_px, "noise_seed": noise_seed, "samples": entries}
    pkg.core.io.write_atomic(out / "index.json", json.dumps(index, indent=2) + "\n")
    return entries


def main(argv=None):
    ap = argparse.ArgumentParser(description="Build Posture's sample scenes (headless Blender, Workbench).")
    ap.add_argument("--out", default=str(ROOT / "out" / "samples"), help="output folder (default out/samples/)")
    ap.add_argument("--size", type=int, default=SIZE, help="image width and height in pixels (default 512)")
    ap.add_argument("--only", default="", help="comma-separated sample names (default: all)")
    ap.add_argument("--posture-seed", type=int, default=POSTURE_SEED,
                    help="core.synthesis seed the postures come from (default 1; the built-in library is seed 0)")
    ap.add_argument("--noise", type=float, default=NOISE_PX, help="labelling noise sigma in pixels (default 1.5)")
    ap.add_argument("--noise-seed", type=int, default=NOISE_SEED)
    ap.add_argument("--no-blend", action="store_true", help="skip the .blend files")
    ap.add_argument("--verbose", action="store_true", help="show Blender's own output")
    args = ap.parse_args(argv)
    if args.size < 64:
        ap.error("--size must be at least 64")
    only = [s.strip() for s in args.only.split(",") if s.strip()] or None
    t = time.perf_counter()
    print(f"Building sample scenes into {args.out}")
    try:
        entries = build_samples(args.out, args.size, only, args.posture_seed, args.noise, args.noise_seed,
                                not args.no_blend, verbose=args.verbose)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{len(entries)} samples in {time.perf_counter() - t:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
