"""The photo's perspective, undone (beyond the paper).

The paper's camera is scaled orthographic (Sec. 3.2.1). A photo is a
perspective image: a joint at depth z in front of the pelvis (camera frame, z
toward the camera) is seen D / (D - z) times larger than one at the pelvis's
depth, D being the camera's distance from the pelvis. Given depths, that is
undone by shrinking each image point about the principal point; the depths
come from the physical constraint, so the undoing alternates with it
(undo_camera). D comes from the camera's focal length (D = f / s for the
scale s at the pelvis), or, without a camera, from both feet standing on one
floor (distance_from_level_feet).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .body import JOINT_INDEX as J, pixels_to_plane
from .retarget import rotation_between

_EPS = 1e-9
FLOOR_PASSES = 2      # level feet: the second pass's distance is within noise of the first's


@dataclass(frozen=True)
class Undone:
    """How image points were undone (orthographic_points): the points before (14, 2), the depths
    they were undone at (14,), the distance D. The physical constraint sees each depth it tries
    by its own perspective with it, not only by the depths assumed here."""
    points: np.ndarray
    depths: np.ndarray
    distance: float


def camera(fig, use_camera: bool, assumed_focal: float | None):
    """The camera whose perspective is undone, and in how many passes: the figure's own, else a
    typical photo's (a photo is a perspective image, and a moderate perspective assumed and
    undone beats none). Starting from the references' depths, further passes gain nothing
    measurable."""
    if fig.camera and use_camera:
        return fig.camera, 2
    if assumed_focal and fig.width and fig.height:
        return {"focal_px": assumed_focal * max(fig.width, fig.height),
                "principal_point": [fig.width / 2, fig.height / 2]}, 1
    return None, 0


def orthographic_points(points: np.ndarray, joints: np.ndarray, distance: float, centre=None) -> np.ndarray:
    """Image-plane points as a scaled orthographic camera would see them: the perspective of a camera
    `distance` from the pelvis undone about `centre` (the principal point; by default the pelvis,
    where a camera aimed at the person looks)."""
    pelvis = points[J["pelvis"]]
    centre = pelvis if centre is None else np.asarray(centre, dtype=np.float64)
    # a joint at depth z is seen D / (D - z) times larger than at the pelvis's depth
    shrink = ((distance - joints[:, 2]) / distance)[:, None]
    return centre + (points - centre) * shrink


def aimed_at_pelvis(plane: np.ndarray, focal: float, centre) -> np.ndarray:
    """The image points as the same camera would see them turned about its centre to look at the
    pelvis (a rotation, so exact): the person on the optical axis, where the undoing below holds,
    however far off the axis the principal point put them (a crop, a wide lens)."""
    rays = np.column_stack([plane - centre, np.full(len(plane), float(focal))])
    if np.allclose(plane[J["pelvis"]], centre, rtol=0.0, atol=1e-12 * focal):
        return plane
    rotation = rotation_between(rays[J["pelvis"]], [0.0, 0.0, 1.0])    # the pelvis ray -> the axis
    turned = rays @ rotation.T
    # a joint at or behind the camera's plane has no image: keep it just in front (never reached
    # by a photo, whose joints all lie within 90 degrees of the pelvis's ray)
    depth = np.maximum(turned[:, 2], 1e-6 * focal)
    return plane[J["pelvis"]] + focal * turned[:, :2] / depth[:, None]


def undo_camera(plane, cam, passes, depths, scale, solve, refit):
    """Undo a camera's perspective in `passes` rounds, starting from `depths` (14, 3) at scale s:
    the image turned to look at the pelvis, then each round shrinks it about the pelvis, refits
    the scale (refit(points)) and solves the posture again (solve(points, scale, undone) ->
    core.physical.PhysicalResult), whose depths the next round uses. Returns the last round's
    (points, scale, solved, undone). A round whose scale comes out unusable (a camera the figure
    contradicts) keeps the previous one's."""
    if cam.get("principal_point") is not None:
        plane = aimed_at_pelvis(plane, cam["focal_px"], pixels_to_plane(np.array(cam["principal_point"])))
    points, s, solved, undone = plane, scale, None, None
    if not (scale is not None and np.isfinite(scale) and scale > 0):
        return points, None, None, None      # no size to place the camera by: nothing undone
    for _ in range(passes):
        distance = cam["focal_px"] / scale
        shrunk = orthographic_points(plane, depths, distance)
        s_new = refit(shrunk)
        if s_new is not None and not (np.isfinite(s_new) and s_new > 0):
            break
        points, s, undone = shrunk, s_new, Undone(plane, depths[:, 2].copy(), distance)
        solved = solve(points, s, undone)
        depths, scale = solved.joints, solved.scale
    return points, s, solved, undone


def undo_level_feet(plane, solved, scale, solve):
    """Both feet on one floor calibrate the perspective (what no camera, or an assumed one, left):
    undo it about the pelvis and solve again, FLOOR_PASSES times. Returns (points, scale, solved,
    undone), or None where the feet do not tell the distance."""
    out = None
    for _ in range(FLOOR_PASSES):
        distance = distance_from_level_feet(plane, solved.joints)
        if distance is None:
            break
        points = orthographic_points(plane, solved.joints, distance)
        undone = Undone(plane, solved.joints[:, 2].copy(), distance)
        solved = solve(points, scale, undone)
        out = points, scale, solved, undone
    return out


def distance_from_level_feet(points: np.ndarray, joints: np.ndarray, min_ratio: float = 1.5,
                             max_ratio: float = 40.0) -> float | None:
    """The camera distance D implied by two ankles on one floor, or None where the figure does not tell.

    A level camera aimed at the pelvis sees a joint at height y and depth z at
    image height Y = s D y / (D - z) from the pelvis (perspective; s is the
    scale at the pelvis's depth). Both ankles at one height y means
    Y_a (D - z_a) = Y_b (D - z_b), so D = (Y_a z_a - Y_b z_b) / (Y_a - Y_b),
    with the depths z from an orthographic reconstruction. The nearer foot
    looks lower: that is the paper's Table 3 problem, and here its cure.
    D is kept only between min_ratio and max_ratio body heights (the stature
    estimated from the segments), and only where the feet differ in depth.
    """
    a, b = J["left_ankle"], J["right_ankle"]
    y_a, y_b = points[a, 1] - points[J["pelvis"], 1], points[b, 1] - points[J["pelvis"], 1]
    z_a, z_b = joints[a, 2], joints[b, 2]
    stature = np.linalg.norm(joints[J["neck"]] - joints[J["pelvis"]]) + \
        np.linalg.norm(joints[J["left_knee"]] - joints[J["left_hip"]]) + \
        np.linalg.norm(joints[J["left_ankle"]] - joints[J["left_knee"]])
    if abs(y_a - y_b) < _EPS or abs(z_a - z_b) < 0.05 * stature:
        return None
    d = (y_a * z_a - y_b * z_b) / (y_a - y_b)
    if not (min_ratio * stature <= d <= max_ratio * stature) or d <= max(joints[:, 2]) + 0.1 * stature:
        return None
    return float(d)
