"""The physical constraint (Sec. 3.2.1) and the environmental constraint (Sec. 3.2.2)."""

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, strategies as st

from core.body import JOINT_INDEX as J, SEGMENT_CHILD, SEGMENT_NAMES, SEGMENT_PARENT, plane_to_pixels, segment_vectors, view_rotation
from core.environmental import two_bone_ik
from core.figure import Figure
from core.library import PostureLibrary
from core.limits import knee_flexion, within_limits
from core.reconstruct import METHODS, Options, reconstruct
from tests.postures import random_postures, segment_length

LIBRARY = PostureLibrary.from_joints(random_postures(400, seed=11))
LENGTHS = {n: segment_length(n) for n in SEGMENT_NAMES}


def _figure(truth, scale, root_direction=1, lengths=LENGTHS, noise=None):
    pts = plane_to_pixels(truth[:, :2] * scale) + [480.0, 520.0]
    if noise is not None:
        pts = pts + noise
    return Figure("fig", pts, root_direction=root_direction, segment_lengths=dict(lengths))


@given(seed=st.integers(0, 10_000), theta=st.floats(-math.pi, math.pi), scale=st.floats(100, 600),
       noisy=st.booleans(), method=st.sampled_from(METHODS))
def test_projection_reproduces_the_figure_and_lengths_are_the_given_ones(seed, theta, scale, noisy, method):
    rng = np.random.default_rng(seed)
    truth = random_postures(1, seed=seed)[0] @ view_rotation(theta).T
    k = int(round(theta / (math.pi / 4))) % 8 + 1
    noise = rng.normal(0, 3.0, (14, 2)) if noisy else None
    fig = _figure(truth, scale, k, noise=noise)
    result = reconstruct(fig, LIBRARY, options=Options.named(method))
    est = result.joints3d
    seg = segment_vectors(est)
    lengths = np.linalg.norm(seg, axis=1)
    assert np.allclose(lengths, [LENGTHS[n] for n in SEGMENT_NAMES], rtol=1e-9)
    # the orthographic projection of every segment points where the figure's does
    plane = plane_to_pixels(fig.points)
    d2 = plane[SEGMENT_CHILD] - plane[SEGMENT_PARENT]
    for j, name in enumerate(SEGMENT_NAMES):
        a, b = d2[j], seg[j, :2]
        assert abs(a[0] * b[1] - a[1] * b[0]) <= 1e-9 * np.linalg.norm(a) * np.linalg.norm(b) + 1e-12, name
        # (or, where noise leaves the image length within its spread of zero, straight at the camera)
        assert np.dot(a, b) > 0 or math.isclose(abs(seg[j, 2]), lengths[j], rel_tol=1e-9), name
        # the paper's Eq. (5) keeps the image length of segments not laid flat: s |xy| = l_F
        if method == "paper" and name not in result.flat:
            assert math.isclose(np.linalg.norm(b) * result.scale, np.linalg.norm(a), rel_tol=1e-9)
    assert est[J["pelvis"]].tolist() == [0.0, 0.0, 0.0]


def test_noise_free_orthographic_figure_with_pivotal_itself_is_exact():
    joints = random_postures(1, seed=21)[0]
    library = PostureLibrary.from_joints(joints[None])
    truth = library.joints[0].astype(np.float64) @ view_rotation(math.radians(90)).T
    result = reconstruct(_figure(truth, 250.0, root_direction=3, lengths={}), library, candidate=0,
                         options=Options(proportions=None))      # the library's lengths: exact
    assert np.abs(result.joints3d - truth).max() < 1e-6


def test_coincident_markers_point_straight_at_or_away_from_the_camera():
    truth = LIBRARY.joints[3].astype(np.float64)
    fig = _figure(truth, 300.0)
    fig.points[J["left_wrist"]] = fig.points[J["left_elbow"]]
    result = reconstruct(fig, LIBRARY)
    forearm = result.joints3d[J["left_wrist"]] - result.joints3d[J["left_elbow"]]
    assert np.allclose(forearm[:2], 0.0) and math.isclose(abs(forearm[2]), LENGTHS["left_lower_arm"])
    assert result.depth_signs["left_lower_arm"] in (1, -1)


def test_a_segment_longer_than_it_can_be_is_laid_flat():
    truth = LIBRARY.joints[4].astype(np.float64)
    fig = _figure(truth, 300.0)
    pelvis_to_knee = fig.points[J["right_knee"]] - fig.points[J["right_hip"]]
    fig.points[J["right_knee"]] = fig.points[J["right_hip"]] + 3.0 * pelvis_to_knee
    fig.points[J["right_ankle"]] += 2.0 * pelvis_to_knee
    result = reconstruct(fig, LIBRARY, options=Options.paper())
    assert "right_upper_leg" in result.flat and result.depth_signs["right_upper_leg"] == 0
    thigh = result.joints3d[J["right_knee"]] - result.joints3d[J["right_hip"]]
    assert thigh[2] == 0.0 and math.isclose(np.linalg.norm(thigh), LENGTHS["right_upper_leg"])


def test_hidden_segment_takes_the_pivotal_direction():
    truth = LIBRARY.joints[5].astype(np.float64)
    fig = _figure(truth, 300.0)
    fig.points[J["right_wrist"]] = np.nan
    result = reconstruct(fig, LIBRARY)
    est = result.joints3d[J["right_wrist"]] - result.joints3d[J["right_elbow"]]
    piv = result.pivotal_joints3d[J["right_wrist"]] - result.pivotal_joints3d[J["right_elbow"]]
    assert np.allclose(est, piv)


def _bent_knee_posture(flexion_deg):
    p = np.zeros((14, 3))
    p[J["neck"]] = [0, 0.5, 0]
    for side, x in (("left", 1), ("right", -1)):
        p[J[f"{side}_shoulder"]] = [0.18 * x, 0.47, 0]
        p[J[f"{side}_elbow"]] = [0.2 * x, 0.18, 0.02]
        p[J[f"{side}_wrist"]] = [0.21 * x, -0.06, 0.08]
        p[J[f"{side}_hip"]] = [0.1 * x, -0.02, 0]
        p[J[f"{side}_knee"]] = [0.1 * x, -0.46, 0.0]
        f = math.radians(flexion_deg if side == "left" else 5)
        p[J[f"{side}_ankle"]] = p[J[f"{side}_knee"]] + 0.42 * np.array([0, -math.cos(f), -math.sin(f)])
    return p


def test_joint_limits_override_the_pivotal_posture():
    """The knee bends backward only: the pivotal's forward lean of the shank must not win."""
    truth = _bent_knee_posture(60)
    pivotal = _bent_knee_posture(-8)               # slight hyperextension: valid, but on the other side
    assert within_limits(truth) and within_limits(pivotal)
    library = PostureLibrary.from_joints(pivotal[None])
    lengths = {n: float(l) for n, l in zip(SEGMENT_NAMES, np.linalg.norm(segment_vectors(truth), axis=1))}
    paper = reconstruct(_figure(truth, 300.0, lengths=lengths), library, candidate=0, options=Options.paper())
    assert paper.depth_signs["left_lower_leg"] == -1          # the ankle is farther from the camera
    assert math.isclose(knee_flexion(paper.joints3d, "left"), 60.0, abs_tol=1e-6)
    # Posture's method weighs the image against the pivotal's depth, within the same limits
    ours = reconstruct(_figure(truth, 300.0, lengths=lengths), library, candidate=0)
    assert ours.depth_signs["left_lower_leg"] == -1 and 0 < knee_flexion(ours.joints3d, "left") <= 60.0 + 1e-6


@pytest.mark.parametrize("method", METHODS)
def test_forced_depth_sign_flips_one_segment(method):
    truth = LIBRARY.joints[7].astype(np.float64)
    fig = _figure(truth, 300.0)
    base = reconstruct(fig, LIBRARY, options=Options.named(method))
    name = next(n for n in SEGMENT_NAMES[5:] if base.depth_signs[n] != 0)
    flipped = reconstruct(fig, LIBRARY, depth_signs={name: -base.depth_signs[name]}, options=Options.named(method))
    assert flipped.depth_signs[name] == -base.depth_signs[name]
    changed = [n for n in SEGMENT_NAMES if flipped.depth_signs[n] != base.depth_signs[n]]
    assert changed == [name]
    j = SEGMENT_NAMES.index(name)
    before, after = segment_vectors(base.joints3d)[j], segment_vectors(flipped.joints3d)[j]
    assert np.allclose(after, before * [1, 1, -1])             # mirrored in depth, nothing else


# ------------------------------------------------------------------ environmental constraint

def test_ik_keeps_the_knee_in_its_bending_plane():
    hip, knee, ankle = np.array([0, 1.0, 0]), np.array([0, 0.55, 0.1]), np.array([0, 0.1, 0.0])
    new_knee, new_ankle = two_bone_ik(hip, knee, ankle, np.array([0, 0.3, 0.05]), np.array([0, 0, 1.0]))
    assert math.isclose(new_knee[0], 0.0, abs_tol=1e-12) and new_knee[2] > 0  # still bends forward, in x = 0
    assert np.allclose(new_ankle, [0, 0.3, 0.05])


def test_level_feet_reveal_the_camera_distance():
    from core.perspective import distance_from_level_feet, orthographic_points
    truth = random_postures(1, seed=8)[0]
    for side in ("left", "right"):                       # both feet on one floor, one foot forward
        truth[J[f"{side}_ankle"], 1] = -0.9
    truth[J["left_ankle"], 2] += 0.3
    distance, focal = 3.0, 900.0
    depth = distance - truth[:, 2]
    pts = np.stack([focal * truth[:, 0] / depth, focal * truth[:, 1] / depth], axis=1)  # image plane, V up
    assert math.isclose(distance_from_level_feet(pts, truth), distance, rel_tol=1e-9)
    ortho = orthographic_points(pts, truth, distance)
    assert np.allclose(ortho, truth[:, :2] * focal / distance)
    flat = truth.copy()
    flat[:, 2] = 0                                        # feet at one depth: nothing to learn
    assert distance_from_level_feet(pts, flat) is None


def test_a_known_camera_undoes_the_perspective():
    """With the figure's focal length a close-up perspective photo is reconstructed far better
    (not exactly: the candidates' turns and depths were fitted to the perspective image)."""
    truth = LIBRARY.joints[9].astype(np.float64) @ view_rotation(math.radians(45)).T
    distance, focal, centre = 2.5, 800.0, np.array([510.0, 490.0])
    depth = distance - truth[:, 2]
    pts = np.stack([centre[0] + focal * truth[:, 0] / depth, centre[1] - focal * truth[:, 1] / depth], axis=1)
    lengths = {n: float(l) for n, l in zip(SEGMENT_NAMES, np.linalg.norm(segment_vectors(truth), axis=1))}
    # the camera aimed at the pelvis: the principal point is where the pelvis projects
    fig = Figure("persp", pts, root_direction=2, segment_lengths=lengths)
    without = reconstruct(fig, LIBRARY, candidate=9).joints3d
    fig.camera = {"focal_px": focal, "principal_point": centre.tolist()}
    with_camera = reconstruct(fig, LIBRARY, candidate=9).joints3d
    err = lambda est: np.abs(est - truth).max()
    # 0.17 of it since each depth is seen by its own perspective (0.13 before; DEV, with the camera
    # given, gained 2.6 mm: BENCHMARKS.md section 0)
    assert err(with_camera) < 0.2 * err(without) and err(with_camera) < 0.02


def _perspective_image(truth, distance, focal, centre):
    depth = distance - truth[:, 2]
    return np.stack([centre[0] + focal * truth[:, 0] / depth, centre[1] - focal * truth[:, 1] / depth], axis=1)


def test_each_depth_tried_is_seen_by_its_own_perspective():
    """Points undone at wrong depths: the MAP depths' image length of a segment at its true depth,
    its parent at its true depth, is the true posture's orthographic one, exactly."""
    from core.perspective import Undone, orthographic_points
    from core.physical import PhysicalOptions, _MapTerms
    truth = random_postures(1, seed=3)[0] @ view_rotation(math.radians(30)).T
    distance, focal = 2.5, 800.0
    plane = _perspective_image(truth, distance, focal, [0.0, 0.0]) * [1.0, -1.0]     # U right, V up
    s = focal / distance
    guessed = truth[:, 2] + np.random.default_rng(0).normal(0.0, 0.1, 14)
    guessed[J["pelvis"]] = 0.0
    undone = orthographic_points(plane, np.column_stack([np.zeros((14, 2)), guessed]), distance)
    segments = [(n, SEGMENT_PARENT[j], SEGMENT_CHILD[j]) for j, n in enumerate(SEGMENT_NAMES)]
    lengths = np.linalg.norm(segment_vectors(truth), axis=1)
    terms = _MapTerms.of(segments, undone[SEGMENT_CHILD] - undone[SEGMENT_PARENT], lengths, s, truth[None],
                         np.ones(1), PhysicalOptions(depth="map"), undone=Undone(plane, guessed, distance))
    z = (truth[SEGMENT_CHILD, 2] - truth[SEGMENT_PARENT, 2])[:, None]
    seen = terms.seen(z, truth[SEGMENT_PARENT, 2][:, None])[:, 0]
    orthographic = np.linalg.norm(segment_vectors(truth)[:, :2], axis=1)
    assert np.allclose(seen, orthographic, rtol=0.0, atol=1e-12)
    assert not np.allclose(terms.observed[:, 0], orthographic, rtol=0.0, atol=1e-3)    # as undone, it is not


def test_depths_seen_by_their_own_perspective_lean_as_the_person_does():
    """Close-up perspective photos with their camera: the segments' leans out of the image come out
    nearer the truth when each depth is seen by its own perspective than by the one undone."""
    def lean_error(own_perspective):
        errors = []
        for seed in range(30):
            theta = (seed % 8) * math.pi / 4 + 0.1
            truth = random_postures(1, seed=100 + seed)[0] @ view_rotation(theta).T
            pts = _perspective_image(truth, 3.0, 900.0, [500.0, 500.0])
            lengths = {n: float(v) for n, v in zip(SEGMENT_NAMES, np.linalg.norm(segment_vectors(truth), axis=1))}
            fig = Figure("close", pts, root_direction=seed % 8 + 1, segment_lengths=lengths,
                         camera={"focal_px": 900.0, "principal_point": [500.0, 500.0]})
            options = Options()
            options = replace(options, physical=replace(options.physical, perspective_depths=own_perspective))
            est, true = (segment_vectors(x) for x in (reconstruct(fig, LIBRARY, options=options).joints3d, truth))
            lean = lambda v: np.abs(v[:, 2]) / np.linalg.norm(v, axis=1)
            errors.append(np.abs(lean(est) - lean(true)))
        return float(np.mean(errors))
    assert lean_error(True) < 0.9 * lean_error(False)


@pytest.mark.parametrize("segment", SEGMENT_NAMES)
def test_limits_at_other_child_positions_are_those_of_the_moved_posture(segment):
    """segment_within_limits(joints, s, child) tests each child position as if the posture had it."""
    from core.limits import segment_within_limits
    joints = random_postures(1, seed=5)[0]
    child = SEGMENT_CHILD[SEGMENT_NAMES.index(segment)]
    positions = joints[child] + np.random.default_rng(1).normal(0, 0.3, (200, 3))
    moved = np.repeat(joints[None], len(positions), axis=0)
    moved[:, child] = positions
    got = segment_within_limits(joints, segment, positions)
    assert got.shape == (200,) and np.array_equal(got, segment_within_limits(moved, segment))
    assert 0 < got.sum() < 200 or segment == "torso"


# ------------------------------------------------------------------ a detector's 3D guess

def _mirrored(joints, name):
    """The posture with segment `name` mirrored in depth about its parent joint (its children along)."""
    j = SEGMENT_NAMES.index(name)
    out = joints.copy()
    moved = [SEGMENT_CHILD[j]] + [SEGMENT_CHILD[k] for k in range(9) if SEGMENT_PARENT[k] == SEGMENT_CHILD[j]]
    out[moved, 2] -= 2 * (joints[SEGMENT_CHILD[j], 2] - joints[SEGMENT_PARENT[j], 2])
    return out


@pytest.mark.parametrize("name", ["left_upper_arm", "right_lower_arm", "left_upper_leg"])
def test_a_detectors_3d_chooses_between_the_depth_signs_the_image_leaves_open(name):
    """Two postures, one a limb's depth mirror of the other, look the same to an orthographic
    camera (the markers a little noisy): the detector's guess (at its own scale, a little noisy) picks the one it saw; at
    confidence 0, or with the option off, it has no say."""
    orthographic = Options(assumed_focal=None, pitch=None)
    rng = np.random.default_rng(3)
    j = SEGMENT_NAMES.index(name)
    for first in random_postures(200, seed=5).astype(np.float64):
        second = _mirrored(first, name)
        d = segment_vectors(first)[j]
        if abs(d[2]) > 0.6 * np.linalg.norm(d) and within_limits(first) and within_limits(second):
            break
    library = PostureLibrary.from_joints(np.stack([first, second]))
    lengths = {n: float(l) for n, l in zip(SEGMENT_NAMES, np.linalg.norm(segment_vectors(first), axis=1))}
    fig = _figure(first, 300.0, lengths=lengths, noise=rng.normal(0, 2.0, (14, 2)))   # a residual to weigh by
    for seen in (first, second):
        detector = seen * rng.uniform(0.8, 1.2) + rng.normal(0, 0.01, seen.shape)
        guided = reconstruct(replace(fig, detector_joints3d=detector), library, options=orthographic)
        assert guided.depth_signs[name] == int(np.sign(segment_vectors(seen)[j][2]))
    plain = reconstruct(fig, library, options=orthographic)
    unsure = replace(fig, detector_joints3d=detector, confidence=np.where(np.arange(14) == SEGMENT_CHILD[j], 0.0, 1.0))
    assert reconstruct(unsure, library, options=orthographic).depth_signs[name] == \
        reconstruct(replace(unsure, detector_joints3d=None), library, options=orthographic).depth_signs[name]
    off = reconstruct(replace(fig, detector_joints3d=detector), library,
                      options=replace(orthographic, detector_3d=False))
    assert np.array_equal(off.joints3d, plain.joints3d)
