"""The whole reconstruction (paper Fig. 1) and its result, posture-result/1 (CONTRACT §4).

figure -> angles and visibility -> pivotal posture retrieval (Sec. 3.1) ->
pivotal posture turned to the root direction and given the figure's segment
lengths -> physical constraint (Sec. 3.2.1) -> optional environmental
constraint (Sec. 3.2.2).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from .body import (JOINT_INDEX as J, JOINTS, SEGMENT_CHILD, SEGMENT_NAMES, SEGMENT_PARENT, image_angle,
                   pixels_to_plane, rebuild, view_angle, view_rotation)
from .environmental import distance_from_level_feet, feet_on_floor as apply_feet_on_floor, orthographic_points
from .errors import BadInput
from .figure import Figure
from .physical import PhysicalOptions, reconstruct_physical
from .rerank import RerankOptions, refit_scale, rerank
from .retrieval import RetrievalOptions, retrieve, scores, shortlist

RESULT_FORMAT = "posture-result/1"


@dataclass(frozen=True)
class Options:
    """How to reconstruct. The defaults are Posture's method; Options.paper() is the paper's."""
    retrieval: RetrievalOptions = RetrievalOptions()
    rerank: RerankOptions | None = RerankOptions()    # None: the best table score is the pivotal posture
    physical: PhysicalOptions = PhysicalOptions(depth="map", beta1="references")
    feet_perspective: bool = True   # feet on the floor: first undo the perspective they reveal
    floor: str = "contact"          # feet on the floor: the feet in "contact" (Posture) or the paper's "fulcrum"
    use_camera: bool = True         # a figure's camera (focal length): undo its perspective
    assumed_focal: float | None = 3.0  # no camera given: a typical photo's focal length, in image sizes
                                       # (of the larger side), centred; None: no perspective assumed

    @classmethod
    def paper(cls) -> "Options":
        """The paper as printed: table retrieval with ties to the lowest posture number, beta_1 from
        the pivotal torso, Eq. (5) depths, signs by joint limits then the pivotal posture, and
        shoulders and hips at the pivotal posture's offsets."""
        return cls(RetrievalOptions(tie_break="index"), None,
                   PhysicalOptions(girdle="pivotal", depth="paper", beta1="pivotal"),
                   feet_perspective=False, floor="fulcrum", use_camera=False, assumed_focal=None)

    @classmethod
    def named(cls, method: str) -> "Options":
        return cls.paper() if method == "paper" else cls()


METHODS = ("posture", "paper")


@dataclass
class Result:
    joints3d: np.ndarray            # (14, 3) camera frame, pelvis at the origin
    root_direction: int
    pivotal: int
    pivotal_score: float
    pivotal_source: str
    pivotal_frame: int
    pivotal_joints3d: np.ndarray
    candidates: list                # [(posture, score)], best first
    depth_signs: dict
    scale: float                    # pixels per output unit (scaled orthographic s)
    pelvis_px: np.ndarray           # the figure's pelvis in pixels: joint j ~ pelvis_px + s (x_j, -y_j)
    timings_ms: dict
    floor: float | None = None      # floor height when feet were put on the floor
    flat: list = field(default_factory=list)


def figure_angles(fig: Figure):
    """Image-plane points, image angles alpha_Fj (Eq. 1) and which segments vote in the retrieval."""
    plane = pixels_to_plane(fig.points)
    d = plane[SEGMENT_CHILD] - plane[SEGMENT_PARENT]
    length = np.hypot(d[:, 0], d[:, 1])
    voting = fig.visible_segments & (length > 0)     # a segment seen end-on has no angle
    alpha = np.where(voting, image_angle(np.nan_to_num(d)), 0.0)
    return plane, alpha, voting


def segment_lengths_for(fig: Figure, library_lengths: np.ndarray):
    """The person's l_j: the figure's where given, the rest from the library's proportions
    scaled to best match the given ones (least squares). Returns (lengths, scale)."""
    given = np.array([n in fig.segment_lengths for n in SEGMENT_NAMES])
    if not given.any():
        return library_lengths.astype(np.float64), 1.0
    g = np.array([fig.segment_lengths.get(n, 0.0) for n in SEGMENT_NAMES])
    ref = library_lengths.astype(np.float64)
    c = float(np.dot(ref[given], g[given]) / np.dot(ref[given], ref[given]))
    return np.where(given, g, c * ref), c


def _camera(fig: Figure, options: Options):
    """The camera whose perspective is undone, and in how many passes: the figure's own, else a
    typical photo's (beyond the paper: a photo is a perspective image, and a moderate
    perspective assumed and undone beats none). Starting from the references' depths, further
    passes gain nothing measurable."""
    if fig.camera and options.use_camera:
        return fig.camera, 2
    if options.assumed_focal and fig.width and fig.height:
        return {"focal_px": options.assumed_focal * max(fig.width, fig.height),
                "principal_point": [fig.width / 2, fig.height / 2]}, 1
    return None, 0


def reconstruct(fig: Figure, library, *, top_k: int = 10, feet_on_floor: bool | None = None,
                candidate: int | None = None, depth_signs: dict | None = None,
                options: Options = Options()) -> Result:
    """Reconstruct one figure against a posture library.

    candidate: a library posture to use as the pivotal posture instead of the best one.
    depth_signs: {segment: +1 or -1} forcing those segments' depth signs.
    """
    if len(library) == 0:
        raise BadInput("library", "the library holds no postures")
    unknown = set(depth_signs or {}) - set(SEGMENT_NAMES)
    if unknown:
        raise BadInput("depth_signs", f"unknown segment {sorted(unknown)[0]!r}")
    if candidate is not None and not 0 <= candidate < len(library):
        raise BadInput("candidate", f"posture {candidate} is not in the library of {len(library)}")
    t0 = time.perf_counter()
    plane, alpha, voting = figure_angles(fig)
    rr = options.rerank
    if rr is None:
        found = retrieve(library, alpha, voting, fig.root_direction, top_k, options.retrieval)
        k, pool = found.root_direction, found.postures
    else:
        # the fit orders the candidates: the table only has to shortlist them
        k = fig.root_direction if fig.root_direction != "auto" else \
            retrieve(library, alpha, voting, "auto", 1, options.retrieval).root_direction
        pool = shortlist(library, alpha, voting, k, rr.pool, options.retrieval)
    t_tables = time.perf_counter()
    lengths, girdle_scale = segment_lengths_for(fig, library.segment_lengths[pool[0]])

    scale = references = weights = None
    if rr is None:
        ranked = pool[:top_k].tolist()
        pivotal = ranked[0] if candidate is None else int(candidate)
        piv = rebuild(library.joints[pivotal], library.unit_vectors[pivotal].astype(np.float64),
                      lengths, girdle_scale) @ view_rotation(view_angle(k)).T
    else:
        fit = rerank(library, pool, plane, fig.visible, k, lengths, girdle_scale, rr)
        ranked = fit.postures.tolist()[:top_k]
        references, weights = fit.joints, fit.weights
        scale = float(np.dot(fit.weights, fit.scale))
        if candidate is not None:
            # the artist's choice, fitted on its own, is the only reference: its depths are wanted
            fit = rerank(library, np.array([candidate]), plane, fig.visible, k, lengths, girdle_scale, rr)
            references, weights, scale = fit.joints, np.ones(1), float(fit.scale[0])
        pivotal, piv = int(fit.postures[0]), fit.joints[0]
        if rr.scale != "fit":
            scale = None
    t1 = time.perf_counter()

    physical = replace(options.physical, depth_signs=dict(depth_signs or {}))

    def rebuild_from(points, scale=scale):
        return reconstruct_physical(points, fig.visible, lengths, piv, physical, scale=scale,
                                    references=references, weights=weights)

    feet = fig.feet_on_floor if feet_on_floor is None else feet_on_floor
    camera, passes = _camera(fig, options)
    if camera and rr is not None:
        # the depths and scale to undo the perspective by, first: the references' (weighted means)
        depths, s = np.tensordot(fit.weights, fit.joints, 1), float(np.dot(fit.weights, fit.scale))
    else:
        phys = rebuild_from(plane)
        depths, s = phys.joints, phys.scale
    if camera:
        # the pelvis is f / s away: undo the perspective about the principal point
        centre = None if camera.get("principal_point") is None else \
            pixels_to_plane(np.array(camera["principal_point"]))
        for _ in range(passes):
            points = orthographic_points(plane, depths, camera["focal_px"] / s, centre)
            phys = rebuild_from(points, refit_scale(fit, points, fig.visible, rr.fit_on) if rr else None)
            depths, s = phys.joints, phys.scale
    if feet and options.feet_perspective and not (fig.camera and options.use_camera):
        # both feet on one floor calibrate the perspective (what an assumed camera left): undo it
        # and reconstruct again
        for _ in range(2):
            distance = distance_from_level_feet(plane, phys.joints)
            if distance is None:
                break
            phys = rebuild_from(orthographic_points(plane, phys.joints, distance))
    joints, floor = phys.joints, None
    if feet:
        joints, floor = apply_feet_on_floor(joints, options.floor, 1.0 / phys.scale if phys.scale > 0 else None)
    t2 = time.perf_counter()

    shown = np.array(ranked + [pivotal])
    table_score = dict(zip(shown.tolist(), scores(library.codes[:, :, shown], library.bins, alpha, voting, k,
                                                  options.retrieval).tolist()))
    return Result(
        joints3d=joints, root_direction=k, pivotal=pivotal, pivotal_score=table_score[pivotal],
        pivotal_source=library.source(pivotal), pivotal_frame=int(library.frame[pivotal]),
        pivotal_joints3d=piv, candidates=[(i, table_score[i]) for i in ranked],
        depth_signs=phys.depth_signs, scale=phys.scale, pelvis_px=fig.points[J["pelvis"]].copy(),
        timings_ms={"retrieve": (t1 - t0) * 1e3, "reconstruct": (t2 - t1) * 1e3, "tables": (t_tables - t0) * 1e3},
        floor=floor, flat=phys.flat)


def _joints_dict(joints):
    return {n: [round(float(x), 6) for x in p] for n, p in zip(JOINTS, joints)}


def result_to_dict(result: Result, figure_name: str) -> dict:
    out = {
        "format": RESULT_FORMAT,
        "figure": figure_name,
        "root_direction": result.root_direction,
        "joints3d": _joints_dict(result.joints3d),
        "pivotal": {"posture": result.pivotal, "source": result.pivotal_source, "frame": result.pivotal_frame,
                    "score": round(result.pivotal_score, 6), "joints3d": _joints_dict(result.pivotal_joints3d)},
        "candidates": [{"posture": int(i), "score": round(float(s), 6)} for i, s in result.candidates],
        "depth_signs": dict(result.depth_signs),
        "timings_ms": {k: round(v, 3) for k, v in result.timings_ms.items()},
        "scale_px": round(result.scale, 6),
    }
    if result.floor is not None:
        out["floor_height"] = round(result.floor, 6)
    return out


def error_dict(figure_name: str, message: str) -> dict:
    return {"format": RESULT_FORMAT, "figure": figure_name, "error": message}
