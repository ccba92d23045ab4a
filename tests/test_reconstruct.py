"""Solving a reconstruction again (core.reconstruct.resolve): depth flips and chosen candidates."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from core.body import JOINT_INDEX as J, SEGMENT_NAMES, plane_to_pixels, segment_vectors, view_rotation
from core.errors import BadInput
from core.figure import Figure
from core.library import PostureLibrary
from core.reconstruct import Options, reconstruct, resolve
from core.rerank import lead, rerank
from tests.postures import random_postures, segment_length

LIBRARY = PostureLibrary.from_joints(random_postures(400, seed=3))
LENGTHS = {n: segment_length(n) for n in SEGMENT_NAMES}
PHOTOS = Path(__file__).resolve().parents[2] / "shared" / "data" / "photos"
# the segments whose joint limits are checked at the joint a flipped segment moves
HANGING = {"torso": set(SEGMENT_NAMES[1:]),
           **{f"{side}_upper_{limb}": {f"{side}_lower_{limb}"} for side in ("left", "right") for limb in ("arm", "leg")}}


def _figure(seed, camera=False, feet=False):
    rng = np.random.default_rng(seed)
    theta = rng.uniform(-math.pi, math.pi)
    truth = random_postures(1, seed=1000 + seed)[0] @ view_rotation(theta).T
    pts = plane_to_pixels(truth[:, :2] * 300.0) + [480.0, 520.0] + rng.normal(0, 2.0, (14, 2))
    fig = Figure(f"fig{seed}", pts, root_direction=int(round(theta / (math.pi / 4))) % 8 + 1,
                 segment_lengths=dict(LENGTHS), feet_on_floor=feet)
    if camera:
        fig.camera = {"focal_px": 1500.0, "principal_point": [500.0, 500.0]}
    return fig


def _angles(a, b):
    """Degrees between the segments of two postures."""
    u, v = segment_vectors(a), segment_vectors(b)
    cos = np.sum(u * v, 1) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
    return dict(zip(SEGMENT_NAMES, np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))))


def _check_flips(fig, library, options=Options()):
    """Every flip: that segment mirrored, the others within 2 degrees unless named, and back."""
    base = reconstruct(fig, library, options=options)
    for seg in (n for n in SEGMENT_NAMES if base.depth_signs[n] != 0):
        flipped = resolve(fig, library, base.solve, flip=seg, options=options)
        assert flipped.depth_signs[seg] == -base.depth_signs[seg]
        assert flipped.solve.depth_signs == {seg: -base.depth_signs[seg]}
        assert flipped.pivotal == base.pivotal and flipped.solve.references == base.solve.references
        turned = _angles(flipped.joints3d, base.joints3d)
        for name, angle in turned.items():
            if name != seg and name not in flipped.changed:
                assert angle < 2.0, (seg, name, angle)
        for name in flipped.changed:
            assert turned[name] > 0.0 and name != seg
        back = resolve(fig, library, flipped.solve, flip=seg, options=options)
        assert back.solve.depth_signs == {}
        assert max(_angles(back.joints3d, base.joints3d).values()) < 0.5, seg
        yield seg, base, flipped


@settings(max_examples=12)
@given(seed=st.integers(0, 10_000), camera=st.booleans())
def test_a_flip_mirrors_one_segment_and_names_what_the_limits_change(seed, camera):
    fig = _figure(seed, camera=camera)
    for seg, base, flipped in _check_flips(fig, LIBRARY):
        j = SEGMENT_NAMES.index(seg)
        # the same solve: the flipped segment mirrored in depth ...
        assert np.allclose(segment_vectors(flipped.joints3d)[j], segment_vectors(base.joints3d)[j] * [1, 1, -1],
                           atol=1e-6)
        # ... and only what hangs from it re-chosen by the limits
        assert set(flipped.changed) <= HANGING.get(seg, set())
        for name in set(SEGMENT_NAMES) - set(flipped.changed) - {seg}:
            i = SEGMENT_NAMES.index(name)
            assert np.allclose(segment_vectors(flipped.joints3d)[i], segment_vectors(base.joints3d)[i], atol=1e-6)


def test_a_flip_with_feet_on_the_floor_names_the_legs_the_floor_moved():
    fig = _figure(7, feet=True)
    legs = {n for n in SEGMENT_NAMES if n.endswith("leg")}
    for seg, _, flipped in _check_flips(fig, LIBRARY):
        assert set(flipped.changed) <= HANGING.get(seg, set()) | legs


def test_flips_with_the_papers_method():
    for seed in (1, 2):
        assert len(list(_check_flips(_figure(seed), LIBRARY, Options.paper()))) >= 5


def test_the_limits_force_a_sign_and_say_so():
    """A thigh flipped so far that the shank's old depth bends the knee the wrong way: the shank is
    chosen again, named, and within the knee's limits."""
    from core.limits import segment_within_limits
    found = []
    for seed in range(40):
        fig = _figure(seed)
        base = reconstruct(fig, LIBRARY)
        for side in ("left", "right"):
            thigh, shank = f"{side}_upper_leg", f"{side}_lower_leg"
            if base.depth_signs[thigh] == 0:
                continue
            flipped = resolve(fig, LIBRARY, base.solve, flip=thigh)
            if shank in flipped.changed:
                assert segment_within_limits(flipped.joints3d, shank) or \
                    not segment_within_limits(base.joints3d, shank)
                found.append(flipped.depth_signs[shank] != base.depth_signs[shank])
    assert any(found), "no figure among 40 where a thigh's flip changes its shank's sign"


def test_resolve_without_changes_repeats_the_reconstruction():
    for seed in range(4):
        fig = _figure(seed, camera=seed % 2 == 1)
        base = reconstruct(fig, LIBRARY)
        again = resolve(fig, LIBRARY, base.solve)
        assert again.pivotal == base.pivotal and set(again.solve.references) == set(base.solve.references)
        assert np.abs(again.joints3d - base.joints3d).max() < 1e-6


def test_choosing_the_best_changes_nothing_and_another_leads_the_same_references():
    fig = _figure(11)
    base = reconstruct(fig, LIBRARY)
    best = base.candidates[0][0]
    assert np.array_equal(reconstruct(fig, LIBRARY, candidate=best).joints3d, base.joints3d)
    assert max(_angles(resolve(fig, LIBRARY, base.solve, candidate=best).joints3d, base.joints3d).values()) < 0.5
    other = base.candidates[3][0]
    chosen = resolve(fig, LIBRARY, base.solve, candidate=other)
    assert chosen.pivotal == other and chosen.solve.pivotal == other
    assert set(chosen.solve.references) == set(base.solve.references)
    assert max(_angles(chosen.joints3d, base.joints3d).values()) > 0.5      # it is another solve
    direct = reconstruct(fig, LIBRARY, candidate=other)
    assert np.abs(direct.joints3d - chosen.joints3d).max() < 1e-6
    # and back: the best row again is the first solve
    back = resolve(fig, LIBRARY, chosen.solve, candidate=best)
    assert max(_angles(back.joints3d, base.joints3d).values()) < 0.5
    # flips are kept across a choice
    seg = next(n for n in SEGMENT_NAMES[1:] if base.depth_signs[n])
    flipped = resolve(fig, LIBRARY, base.solve, flip=seg)
    moved = resolve(fig, LIBRARY, flipped.solve, candidate=other)
    assert moved.solve.depth_signs == flipped.solve.depth_signs and moved.depth_signs[seg] == flipped.depth_signs[seg]


def test_lead_swaps_the_chosen_fit_with_the_best_and_keeps_the_weights():
    fig = _figure(5)
    base = reconstruct(fig, LIBRARY)
    fit = rerank(LIBRARY, np.array(base.solve.references), pixels_plane(fig), fig.visible, base.root_direction,
                 np.array([LENGTHS[n] for n in SEGMENT_NAMES]), 1.0)
    led = lead(fit, 4)
    assert np.array_equal(led.weights, fit.weights) and led.weights[0] > led.weights[4]
    assert led.postures[0] == fit.postures[4] and led.postures[4] == fit.postures[0]
    assert np.array_equal(led.postures[5:], fit.postures[5:]) and np.array_equal(led.joints[0], fit.joints[4])
    outside = next(p for p in range(len(LIBRARY)) if p not in set(fit.postures.tolist()))
    own = rerank(LIBRARY, np.array([outside]), pixels_plane(fig), fig.visible, base.root_direction,
                 np.array([LENGTHS[n] for n in SEGMENT_NAMES]), 1.0)
    led = lead(fit, len(fit.postures) - 1, own)
    assert led.postures[0] == outside and led.postures[-1] == fit.postures[0]
    assert np.array_equal(led.postures[1:-1], fit.postures[1:-1])


def pixels_plane(fig):
    from core.body import pixels_to_plane
    return pixels_to_plane(fig.points)


def test_bad_re_solves_are_refused():
    fig = _figure(2)
    base = reconstruct(fig, LIBRARY)
    with pytest.raises(BadInput, match="unknown segment"):
        resolve(fig, LIBRARY, base.solve, flip="tail")
    small = PostureLibrary.from_joints(LIBRARY.joints[:5].astype(np.float64))
    with pytest.raises(BadInput, match="library changed"):
        resolve(fig, small, base.solve)
    fig.points[J["left_wrist"]] = fig.points[J["left_elbow"]] + [200.0, 0.0]     # longer than it can be
    flat = reconstruct(fig, LIBRARY, options=Options.paper())        # Eq. (5) lays it flat
    assert flat.depth_signs["left_lower_arm"] == 0
    with pytest.raises(BadInput, match="no depth to flip"):
        resolve(fig, LIBRARY, flat.solve, flip="left_lower_arm", options=Options.paper())


# ------------------------------------------------------------------ labelled photos (../shared/data/photos)

def photo_figures(folder=PHOTOS):
    """The people of the photos' COCO-style labels with both shoulders and hips labelled, as figures."""
    figures = []
    for path in sorted(folder.glob("*/*.json")):
        data = json.loads(path.read_text())
        if not isinstance(data, dict) or not data.get("categories"):
            continue
        names = [n.lower().replace("-", "_").replace(" ", "_") for n in data["categories"][0]["keypoints"]]
        sizes = {im["id"]: (im["width"], im["height"]) for im in data["images"]}
        for ann in data["annotations"]:
            kp = np.array(ann["keypoints"], dtype=np.float64).reshape(-1, 3)
            labelled = {n: p[:2] for n, p in zip(names, kp) if p[2] > 0}
            if not all(f"{s}_{j}" in labelled for s in ("left", "right") for j in ("shoulder", "hip")):
                continue
            pts = np.full((14, 2), np.nan)
            for name, i in J.items():
                if name in labelled:
                    pts[i] = labelled[name]
            if "neck" not in labelled:
                pts[J["neck"]] = (labelled["left_shoulder"] + labelled["right_shoulder"]) / 2
            if "pelvis" not in labelled:
                pts[J["pelvis"]] = (labelled["left_hip"] + labelled["right_hip"]) / 2
            width, height = sizes[ann["image_id"]]
            figures.append(Figure(f"{path.parent.name}-{ann['id']}", pts, root_direction="auto",
                                  width=width, height=height))
    return figures


@pytest.mark.skipif(not PHOTOS.is_dir(), reason="no labelled photos in ../shared/data/photos")
def test_flips_hold_on_labelled_photos():
    figures = photo_figures()
    assert len(figures) >= 10
    library = PostureLibrary.from_joints(random_postures(1500, seed=4, spread=0.9))
    flips = sum(1 for fig in figures[::2] for _ in _check_flips(fig, library))
    assert flips >= 5 * len(figures[::2])


def test_a_badly_fitting_library_widens_the_lengths_spread_and_nothing_else():
    """The references' spread (core.rerank.spread_factor) widens the lengths' reference_spread by
    the best fit's misfit, not below a good fit; a figure with all nine lengths, whose lengths are not
    estimated, is solved exactly as with the narrow spread."""
    from dataclasses import replace

    from core.reconstruct import proportions_options
    from core.rerank import RerankOptions

    fig = _figure(5)
    narrow = replace(Options(), rerank=replace(Options().rerank, spread_growth=0.0))
    assert np.array_equal(reconstruct(fig, LIBRARY).joints3d, reconstruct(fig, LIBRARY, options=narrow).joints3d)
    stranger = replace(fig, segment_lengths={})
    assert not np.array_equal(reconstruct(stranger, LIBRARY).joints3d,
                              reconstruct(stranger, LIBRARY, options=narrow).joints3d)
    fit = rerank(LIBRARY, np.arange(len(LIBRARY)), fig.points, fig.visible, fig.root_direction,
                 np.array([LENGTHS[n] for n in SEGMENT_NAMES]), 1.0, RerankOptions(keep=4))
    bad, good = replace(fit, residual=np.full(4, 0.1)), replace(fit, residual=np.zeros(4))
    assert math.isclose(proportions_options(bad, Options(), fig).reference_spread,
                        Options().proportions.reference_spread * 5.0)
    assert proportions_options(good, Options(), fig) == Options().proportions
    assert proportions_options(bad, narrow, fig) == Options().proportions


def test_a_figure_that_says_how_far_off_its_markers_are_is_solved_with_that_noise():
    """marker_noise_px n is the image lengths' noise sqrt(2) n, in the depths and in the person's
    lengths, exactly as options saying so; below the options' own it changes nothing."""
    from dataclasses import replace

    stranger = replace(_figure(5), segment_lengths={})
    noisy = replace(stranger, marker_noise_px=25.0)
    told = Options()
    told = replace(told, physical=replace(told.physical, length_noise_px=math.sqrt(2) * 25.0),
                   proportions=replace(told.proportions, length_noise_px=math.sqrt(2) * 25.0))
    assert np.array_equal(reconstruct(noisy, LIBRARY).joints3d, reconstruct(stranger, LIBRARY, options=told).joints3d)
    assert not np.array_equal(reconstruct(noisy, LIBRARY).joints3d, reconstruct(stranger, LIBRARY).joints3d)
    assert np.array_equal(reconstruct(replace(stranger, marker_noise_px=1.0), LIBRARY).joints3d,
                          reconstruct(stranger, LIBRARY).joints3d)
