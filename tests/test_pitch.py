"""The camera's pitch (core.pitch): given by the figure's camera or estimated from the references."""

import math
from dataclasses import replace

import numpy as np
import pytest

from core.body import JOINT_INDEX as J, SEGMENT_NAMES, pitch_rotation, plane_to_pixels, view_rotation
from core.errors import BadInput
from core.body import facing_angle, yaw_matrices
from core.evaluate import camera_frame_truth
from core.figure import Figure, figure_to_dict, parse_figure
from core.library import PostureLibrary
from core.metrics import depth_sign_counts
from core.pitch import PitchOptions, grid_deg, levelled, most_probable, reference_energy, turned
from core.reconstruct import Options, reconstruct, resolve, result_to_dict
from tests.postures import random_postures, segment_length

LIBRARY = PostureLibrary.from_joints(random_postures(400, seed=3))
LENGTHS = {n: segment_length(n) for n in SEGMENT_NAMES}
LEVEL = replace(Options(), pitch=None)


def _pitched_figure(seed, pitch_deg, camera_pitch=None, feet=False):
    """A library-like posture seen by a camera pitched down by pitch_deg (orthographic, 1 px noise)."""
    rng = np.random.default_rng(seed)
    theta = rng.uniform(-math.pi, math.pi)
    level = random_postures(1, seed=2000 + seed)[0] @ view_rotation(theta).T
    truth = turned(level - level[J["pelvis"]], math.radians(pitch_deg))
    pts = plane_to_pixels(truth[:, :2] * 300.0) + [480.0, 520.0] + rng.normal(0, 1.0, (14, 2))
    fig = Figure(f"fig{seed}", pts, root_direction=int(round(theta / (math.pi / 4))) % 8 + 1,
                 segment_lengths=dict(LENGTHS), feet_on_floor=feet)
    if camera_pitch is not None:
        fig.camera = {"focal_px": 1e6, "principal_point": None, "pitch_deg": float(camera_pitch)}
    return fig, truth


def test_rotation_is_the_protocols_pitched_camera():
    """Up leans toward a camera looking down (CONTRACT §2: z toward the camera), as core.evaluate's
    tilted truth has it, and levelled undoes turned."""
    up = turned(np.array([0.0, 1.0, 0.0]), math.radians(15))
    assert up[2] == pytest.approx(math.sin(math.radians(15))) and up[1] == pytest.approx(math.cos(math.radians(15)))
    joints = random_postures(3, seed=5)
    assert np.allclose(levelled(turned(joints, 0.3), 0.3), joints)
    assert np.allclose(pitch_rotation(0.2) @ pitch_rotation(-0.2), np.eye(3))
    facing = random_postures(1, seed=6)[0]
    level = (facing - facing[J["pelvis"]]) @ yaw_matrices(-facing_angle(facing)).T
    assert np.allclose(camera_frame_truth(facing, 0.0, 0.25), turned(level, 0.25))


def test_most_probable_finds_the_minimum_between_grid_points():
    opts = PitchOptions(prior_sd_deg=1e6)
    grid = grid_deg(opts)
    assert math.degrees(most_probable((grid - 7.0) ** 2, opts)) == pytest.approx(7.0, abs=1e-9)
    # a prior alone (no evidence) gives its mean; evidence that cannot decide gives the prior's mean too
    assert most_probable(np.zeros(len(grid)), PitchOptions(prior_deg=3.0)) == pytest.approx(math.radians(3.0))
    assert most_probable(np.full(len(grid), np.inf), PitchOptions(prior_deg=2.0)) == pytest.approx(math.radians(2.0))


def test_reference_energy_is_lowest_at_the_pitch_that_projects_the_references_onto_the_figure():
    refs = random_postures(4, seed=8)
    vectors = refs[:, 1:] - refs[:, :1]                                   # any vectors will do
    seen = turned(vectors[0], math.radians(10.0))[:, :2] * 250.0
    energy = reference_energy(vectors, np.full(4, 0.25), seen, np.ones(len(seen)), PitchOptions(step_deg=2.5))
    assert grid_deg(PitchOptions(step_deg=2.5))[int(np.argmin(energy))] == pytest.approx(10.0)


def test_a_known_pitch_is_used_and_reported():
    fig, _ = _pitched_figure(1, 12.0, camera_pitch=12.0)
    result = reconstruct(fig, LIBRARY)
    assert result.pitch_deg == 12.0 and result.solve.pitch_deg == 12.0
    assert result_to_dict(result, "f")["camera_pitch_deg"] == 12.0
    # resolve keeps the solve's pitch
    again = resolve(fig, LIBRARY, result.solve)
    assert np.allclose(again.joints3d, result.joints3d) and again.pitch_deg == 12.0


def test_a_level_camera_given_is_the_level_solve_exactly():
    fig, _ = _pitched_figure(2, 0.0, camera_pitch=0.0)
    unsaid = {k: v for k, v in fig.camera.items() if k != "pitch_deg"}
    level = reconstruct(replace(fig, camera=unsaid), LIBRARY, options=LEVEL)
    given = reconstruct(fig, LIBRARY)
    assert np.array_equal(level.joints3d, given.joints3d) and given.pitch_deg == 0.0
    assert "camera_pitch_deg" not in result_to_dict(given, "f")


def test_the_known_pitch_turns_the_depth_references():
    """Seen from 25 degrees above, legs and torso lean in depth by sin(25) of their length: with the
    pitch given, more depth signs come out right than with the references left level."""
    right = {True: [0, 0], False: [0, 0]}
    for seed in range(12):
        fig, truth = _pitched_figure(seed, 25.0, camera_pitch=25.0)
        for given in (True, False):
            c, n = depth_sign_counts(reconstruct(fig if given else replace(fig, camera=None), LIBRARY,
                                                 options=Options() if given else LEVEL).joints3d, truth)
            right[given][0] += c
            right[given][1] += n
    assert right[True][0] / right[True][1] > right[False][0] / right[False][1]


def test_the_estimated_pitch_follows_the_camera():
    """No pitch given: the estimate leans the way the camera does (the prior shrinks it toward level)."""
    estimates = {p: np.mean([reconstruct(_pitched_figure(s, p)[0], LIBRARY).pitch_deg for s in range(8)])
                 for p in (-20.0, 0.0, 20.0)}
    assert estimates[-20.0] < estimates[0.0] < estimates[20.0]
    assert abs(estimates[0.0]) < 5.0


def test_feet_on_the_floor_use_the_level_floor_of_a_pitched_camera():
    fig, _ = _pitched_figure(4, 15.0, camera_pitch=15.0, feet=True)
    result = reconstruct(fig, LIBRARY)
    level = levelled(result.joints3d, math.radians(15.0))
    ankles = level[[J["left_ankle"], J["right_ankle"]], 1]
    assert result.floor is not None and np.min(ankles) == pytest.approx(result.floor, abs=1e-6)


@pytest.mark.parametrize("value, message", [("10", "must be a number"), (True, "must be a number"),
                                             (90.5, "outside -80 to 80"), (float("nan"), "finite")])
def test_a_bad_pitch_is_bad_input(value, message):
    data = figure_to_dict(_pitched_figure(5, 0.0)[0])
    data["camera"] = {"focal_px": 1000.0, "principal_point": [500.0, 500.0], "pitch_deg": value}
    with pytest.raises(BadInput, match=message):
        parse_figure(data, "f.json")


def test_a_pitch_round_trips_through_the_figure_format():
    data = figure_to_dict(_pitched_figure(6, 0.0)[0])
    data["camera"] = {"focal_px": 1000.0, "principal_point": [500.0, 500.0], "pitch_deg": -4.5}
    fig = parse_figure(data, "f.json")
    assert fig.camera["pitch_deg"] == -4.5
    assert parse_figure(figure_to_dict(fig), "again.json").camera == fig.camera


def test_the_re_ranking_fits_a_pitched_camera_exactly():
    """A library posture seen by a camera pitched down 20 degrees, no noise: the re-ranking at that
    pitch fits it exactly and gives its camera-frame joints; at a level camera it cannot."""
    from core.reconstruct import figure_angles, segment_lengths_for
    from core.rerank import rerank
    posture, theta, pitch = 17, 0.3, math.radians(20.0)
    level = LIBRARY.joints[posture].astype(float) @ view_rotation(theta).T
    truth = turned(level - level[J["pelvis"]], pitch)
    fig = Figure("f", plane_to_pixels(truth[:, :2] * 300.0) + [480.0, 520.0], root_direction=1,
                 segment_lengths={n: float(l) for n, l in zip(SEGMENT_NAMES, LIBRARY.segment_lengths[posture])})
    plane, _, _ = figure_angles(fig)
    lengths, girdle, _ = segment_lengths_for(fig, LIBRARY.segment_lengths[posture])
    k = int(round(theta / (math.pi / 4))) % 8 + 1
    seen = rerank(LIBRARY, np.array([posture, 3, 5]), plane, fig.visible, k, lengths, girdle, pitch=pitch)
    flat = rerank(LIBRARY, np.array([posture, 3, 5]), plane, fig.visible, k, lengths, girdle)
    assert seen.postures[0] == posture and seen.residual[0] < 1e-6 < flat.residual.min()
    assert seen.theta[0] == pytest.approx(theta, abs=1e-3) and seen.scale[0] == pytest.approx(300.0, rel=1e-4)
    assert np.allclose(seen.joints[0], truth, atol=2e-3)
