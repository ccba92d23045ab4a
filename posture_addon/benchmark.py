"""Headless timing of the Reconstruct click (issue 4: under 100 ms with 20,000 postures loaded).

    from <package>.posture_addon.benchmark import bench_reconstruct
    bench_reconstruct(library=None, n_postures=20000, repeats=20) -> dict

Builds a scene (orthographic reference camera 1000 x 1000 px, the 14 markers of
a figure projected from one of the library's postures, the mannequin), installs
`library` (or a synthetic one of `n_postures` random postures) as the cached
library, then times `bpy.ops.posture.reconstruct()` (the whole click: gather,
retrieve, reconstruct, pose, place, depsgraph update). The add-on must be
registered. Returns milliseconds: min, median, max, plus core's own timings.
"""

from __future__ import annotations

import statistics
import time

import bpy
import numpy as np

from ..core.body import JOINTS, view_angle, view_rotation
from ..core.library import PostureLibrary
from . import library as lib_mod
from . import scene as sc


def synthetic_library(n, seed=0):
    """n rough random postures (not natural ones: for timing only)."""
    rng = np.random.default_rng(seed)
    base = np.array([[0, 0, 0], [0, .5, 0], [.17, .46, 0], [.3, .25, .05], [.35, .03, .12],
                     [-.17, .46, 0], [-.3, .25, .05], [-.35, .03, .12], [.1, -.05, 0], [.12, -.48, .05],
                     [.1, -.9, 0], [-.1, -.05, 0], [-.12, -.48, .05], [-.1, -.9, 0]], dtype=float)
    return PostureLibrary.from_joints(base[None] + rng.normal(scale=0.08, size=(n, 14, 3)), "synthetic")


def bench_reconstruct(library=None, n_postures=20000, repeats=20, figure_posture=0):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    context = bpy.context
    scene = context.scene
    lib = library if library is not None else synthetic_library(n_postures)
    lib_mod.set_library(lib, "benchmark")
    sc.configure_camera(scene, 1000, 1000)
    cam = lib.joints[figure_posture].astype(float) @ view_rotation(view_angle(2)).T
    points = np.stack([500 + 350 * cam[:, 0], 550 - 350 * cam[:, 1]], axis=-1)
    sc.write_markers(scene, points)
    scene.posture.root_direction = '2'
    bpy.ops.posture.create_mannequin()
    bpy.ops.posture.reconstruct()            # warm-up (first call compiles numpy paths, builds caches)
    times, core_ms = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        bpy.ops.posture.reconstruct()
        times.append((time.perf_counter() - t0) * 1e3)
        core_ms.append(context.scene.posture.result.core_ms)
    lib_mod.clear_cache()
    return {"postures": len(lib), "repeats": repeats, "joints": len(JOINTS),
            "ms_min": min(times), "ms_median": statistics.median(times), "ms_max": max(times),
            "core_ms_median": statistics.median(core_ms)}
