"""The person's segment lengths estimated with the pose (core.proportions): no lengths, a height,
some lengths."""

import math

import numpy as np
import pytest

from core.body import SEGMENT_NAMES, plane_to_pixels, rebuild, segment_vectors, view_angle, view_rotation
from core.errors import BadInput
from core.figure import Figure, figure_to_dict, parse_figure
from core.library import PostureLibrary
from core.body import JOINT_INDEX as J
from core.proportions import (GROUP_OF, MEAN, ProportionsOptions, _girdle_along_torso, standing_height,
                              starting_lengths)
from core.reconstruct import Options, reconstruct
from tests.postures import random_postures, segment_length

LIBRARY = PostureLibrary.from_joints(random_postures(400, seed=3))
LIBRARY_LENGTHS = np.array([segment_length(n) for n in SEGMENT_NAMES])
# the person: each pair of segments longer or shorter than the library's by a known factor
FACTOR = np.array([0.88, 1.12, 1.12, 1.08, 1.08, 0.9, 0.9, 0.94, 0.94])
PERSON = LIBRARY_LENGTHS * FACTOR
FLAT = math.sin(math.radians(20.0))


def _flat_views():
    """(posture, k) of library postures whose every segment lies within 20 degrees of the image plane
    of view k."""
    units = LIBRARY.unit_vectors.astype(np.float64)
    for i in range(len(LIBRARY)):
        for k in range(1, 9):
            z = units[i] @ view_rotation(view_angle(k))[2]
            if np.all(np.abs(z) < FLAT):
                yield i, k


FLAT_VIEWS = list(_flat_views())


def _figure(i, k, **keys):
    """The person in library posture i seen from k, noise-free, scaled orthographic, 250 px a unit."""
    joints = rebuild(LIBRARY.joints[i], LIBRARY.unit_vectors[i].astype(np.float64), PERSON, 1.0)
    camera = joints @ view_rotation(view_angle(k)).T
    return Figure(f"person{i}", plane_to_pixels(camera[:, :2] * 250.0) + [500.0, 500.0], root_direction=k,
                  width=1000.0, height=1000.0, **keys)


def _ratios(lengths):
    return lengths / lengths.sum()


def _lengths(joints):
    return np.linalg.norm(segment_vectors(joints), axis=1)


def test_the_test_person_is_seen_nearly_flat_and_unlike_the_library():
    assert len(FLAT_VIEWS) >= 3
    assert np.abs(_ratios(PERSON) / _ratios(LIBRARY_LENGTHS) - 1).max() > 0.1


@pytest.mark.parametrize("n", range(3))
def test_a_persons_proportions_come_back_within_5_percent(n):
    i, k = FLAT_VIEWS[n * (len(FLAT_VIEWS) // 3)]
    got = _lengths(reconstruct(_figure(i, k), LIBRARY).joints3d)
    error = np.abs(_ratios(got) / _ratios(PERSON) - 1)
    assert error.max() < 0.05, dict(zip(SEGMENT_NAMES, error.round(3)))
    assert np.allclose(got[GROUP_OF == 1][0], got[GROUP_OF == 1][1])   # left = right


def _rig_with_a_short_torso(i, k, up=0.25, down=0.15):
    """(figure, true lengths) of library posture i seen from k, on a rig whose pelvis sits `up` of
    the torso higher and whose neck `down` lower (as CMU's "Hips" and "Neck" do against the CC
    rig's): shoulders, hips and limbs where they were."""
    joints = rebuild(LIBRARY.joints[i], LIBRARY.unit_vectors[i].astype(np.float64), LIBRARY_LENGTHS, 1.0)
    torso = joints[J["neck"]] - joints[J["pelvis"]]
    joints[J["pelvis"]] += up * torso
    joints[J["neck"]] -= down * torso
    camera = joints @ view_rotation(view_angle(k)).T
    fig = Figure(f"rig{i}", plane_to_pixels(camera[:, :2] * 250.0) + [500.0, 500.0], root_direction=k,
                 width=1000.0, height=1000.0)
    return fig, _lengths(joints)


@pytest.mark.parametrize("n", range(3))
def test_a_rig_placing_pelvis_and_neck_elsewhere_keeps_its_torso(n):
    """The torso's prior is on the shoulder-to-hip span, which the figure's girdle joints show."""
    fig, truth = _rig_with_a_short_torso(*FLAT_VIEWS[n * (len(FLAT_VIEWS) // 3)])
    errors = []
    for span_prior in (True, False):
        options = Options(proportions=ProportionsOptions(span_prior=span_prior))
        got = _lengths(reconstruct(fig, LIBRARY, options=options).joints3d)
        errors.append(abs(_ratios(got)[0] / _ratios(truth)[0] - 1))
    assert errors[0] < 0.02 and errors[0] <= errors[1]


def test_the_girdle_along_the_torso_is_the_span_less_the_torso():
    i, k = FLAT_VIEWS[0]
    joints = rebuild(LIBRARY.joints[i], LIBRARY.unit_vectors[i].astype(np.float64), LIBRARY_LENGTHS, 1.0)
    camera = joints @ view_rotation(view_angle(k)).T
    torso = camera[J["neck"]] - camera[J["pelvis"]]
    span = 0.5 * (camera[J["left_shoulder"]] + camera[J["right_shoulder"]] - camera[J["left_hip"]]
                  - camera[J["right_hip"]])
    visible = np.ones(14, dtype=bool)
    along = _girdle_along_torso(camera[:, :2] * 250.0, visible, 250.0, camera[None], np.ones(1))
    assert along == pytest.approx(np.dot(span, torso) / np.linalg.norm(torso) - np.linalg.norm(torso))
    visible[J["right_hip"]] = False
    assert _girdle_along_torso(camera[:, :2] * 250.0, visible, 250.0, camera[None], np.ones(1)) == 0.0


def test_a_person_height_sets_the_unit_and_changes_nothing_else():
    i, k = FLAT_VIEWS[0]
    metres = reconstruct(_figure(i, k, person_height=1.8), LIBRARY).joints3d
    assert standing_height(_lengths(metres)) == pytest.approx(1.8, rel=1e-9)
    centimetres = reconstruct(_figure(i, k, person_height=180.0), LIBRARY).joints3d
    assert np.allclose(centimetres, metres * 100.0, rtol=1e-5, atol=1e-5)
    # the shape is the one estimated without the height
    free = _lengths(reconstruct(_figure(i, k), LIBRARY).joints3d)
    assert np.abs(_ratios(_lengths(metres)) / _ratios(free) - 1).max() < 0.02


def test_given_lengths_are_kept_their_mirrors_shared_and_the_rest_estimated_in_their_unit():
    i, k = FLAT_VIEWS[0]
    given = {"torso": PERSON[0] * 100.0, "left_upper_leg": PERSON[3] * 100.0}    # in cm
    got = _lengths(reconstruct(_figure(i, k, segment_lengths=given), LIBRARY).joints3d)
    assert got[0] == pytest.approx(given["torso"], rel=1e-9)
    assert got[3] == pytest.approx(given["left_upper_leg"], rel=1e-9)
    assert got[4] == pytest.approx(given["left_upper_leg"], rel=1e-9)          # right = left
    assert np.abs(got / (PERSON * 100.0) - 1).max() < 0.05                       # the rest, in cm


def test_starting_lengths_size_the_means_by_what_is_known():
    lengths, known = starting_lengths({}, None, 3.0)
    assert lengths.sum() == pytest.approx(3.0) and not known.any()
    assert np.allclose(_ratios(lengths), _ratios(MEAN))
    lengths, known = starting_lengths({}, 170.0, 3.0)
    assert standing_height(lengths) == pytest.approx(170.0)
    lengths, known = starting_lengths({"right_lower_arm": 0.3}, None, 3.0)
    assert known.tolist() == [n.endswith("lower_arm") for n in SEGMENT_NAMES]
    assert lengths[SEGMENT_NAMES.index("left_lower_arm")] == 0.3
    assert np.allclose(lengths[~known], 0.3 / MEAN[known][0] * MEAN[~known])


def _figure_dict(**keys):
    fig = figure_to_dict(_figure(*FLAT_VIEWS[0]))
    fig.update(keys)
    return fig


def test_person_height_is_read_written_and_checked():
    fig = parse_figure(_figure_dict(person_height=172.5), "f.json")
    assert fig.person_height == 172.5
    assert figure_to_dict(fig)["person_height"] == 172.5
    assert parse_figure(_figure_dict(), "f.json").person_height is None
    assert "person_height" not in figure_to_dict(parse_figure(_figure_dict(), "f.json"))
    for bad in (0, -1.7, float("inf"), "tall", True, 1e12, [1.7]):
        with pytest.raises(BadInput, match="person_height"):
            parse_figure(_figure_dict(person_height=bad), "f.json")


def test_marker_noise_is_read_written_and_checked():
    fig = parse_figure(_figure_dict(marker_noise_px=24.5), "f.json")
    assert fig.marker_noise_px == 24.5
    assert figure_to_dict(fig)["marker_noise_px"] == 24.5
    assert "marker_noise_px" not in figure_to_dict(parse_figure(_figure_dict(), "f.json"))
    for bad in (0, -3, float("nan"), "noisy", True, 1e7, [2.0]):
        with pytest.raises(BadInput, match="marker_noise_px"):
            parse_figure(_figure_dict(marker_noise_px=bad), "f.json")



def _leaning_postures(n):
    """n (camera-frame joints, k) of the person in postures outside the library, each seen from a k
    in which at least three segments lean out of the image plane by more than half their length:
    there an image length says little of l_j, and the references know the lean only roughly."""
    out = []
    for i, joints in enumerate(random_postures(200, seed=11)):
        k = 1 + i % 8
        units = segment_vectors(joints) / np.linalg.norm(segment_vectors(joints), axis=1, keepdims=True)
        camera = rebuild(joints, units, PERSON, 1.0) @ view_rotation(view_angle(k)).T
        if np.sum(np.abs(units @ view_rotation(view_angle(k))[2]) > 0.5) >= 3:
            out.append((camera - camera[J["pelvis"]], k))
    return out[:n]


def test_a_detectors_3d_leans_tell_the_lengths_but_its_own_lengths_do_not():
    """The guess (the person's true camera-frame joints, at another size) tells each segment's lean,
    which the lengths hear; its lengths are not heard, so a guess of another size gives the same
    reconstruction."""
    errors = {True: [], False: []}
    for camera, k in _leaning_postures(12):
        def figure(guess):
            return Figure("person", plane_to_pixels(camera[:, :2] * 250.0) + [500.0, 500.0], root_direction=k,
                          width=1000.0, height=1000.0, detector_joints3d=guess)
        for heard in (True, False):
            got = reconstruct(figure(camera), LIBRARY, options=Options(detector_lengths=heard)).joints3d
            errors[heard].append(np.abs(_ratios(_lengths(got)) / _ratios(PERSON) - 1).mean())
        assert np.allclose(reconstruct(figure(0.6 * camera), LIBRARY).joints3d,
                           reconstruct(figure(camera), LIBRARY).joints3d, atol=1e-9)
    assert len(errors[True]) == 12
    assert np.mean(errors[True]) < 0.8 * np.mean(errors[False]), (np.mean(errors[True]), np.mean(errors[False]))



@pytest.mark.parametrize("n", range(3))
def test_given_arms_size_the_rest_as_the_image_shows_them(n):
    """A person with long arms (15% longer than PERSON's, some 20% off the population's means), the
    arms given in cm: the other lengths come out as the image shows them. The given lengths set the
    unit, while the scale s was fitted at the means' guesses of the rest; held at that s, the rest
    came out 12% off."""
    i, k = FLAT_VIEWS[n * (len(FLAT_VIEWS) // 3)]
    person = PERSON * np.where(GROUP_OF == GROUP_OF[1], 1.15, 1.0) * np.where(GROUP_OF == GROUP_OF[5], 1.15, 1.0)
    joints = rebuild(LIBRARY.joints[i], LIBRARY.unit_vectors[i].astype(np.float64), person, 1.0)
    camera = joints @ view_rotation(view_angle(k)).T
    arms = {"left_upper_arm": person[1] * 100.0, "left_lower_arm": person[5] * 100.0}
    fig = Figure("long arms", plane_to_pixels(camera[:, :2] * 250.0) + [500.0, 500.0], root_direction=k,
                 width=1000.0, height=1000.0, segment_lengths=arms)
    got = _lengths(reconstruct(fig, LIBRARY).joints3d)
    assert got[1] == pytest.approx(arms["left_upper_arm"], rel=1e-9)
    error = np.abs(got / (person * 100.0) - 1)
    assert error.max() < 0.05, dict(zip(SEGMENT_NAMES, error.round(3)))
