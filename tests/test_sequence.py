"""A shot in sequence mode (core.sequence) and on the command line (reconstruct-sequence).

Shots are made here: a library posture blending into another while it turns, seen by one camera,
projected with a little labelling noise.
"""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from core.body import (JOINT_INDEX as J, JOINTS, N_VIEWS, SEGMENT_CHILD, SEGMENT_NAMES, SEGMENT_PARENT,
                       plane_to_pixels, view_angle, view_rotation)
from core.bvh import forward_kinematics, read_bvh
from core.figure import Figure, figure_to_dict
from core.library import PostureLibrary
from core.reconstruct import Result, reconstruct
from core.sequence import (SKIPPED, SequenceOptions, reconstruct_sequence, shot_lengths, sign_path, solve_shot,
                           viterbi)
from core.skeleton import Skeleton, bone_lengths, smooth
from tests.cli_run import run_main
from tests.postures import random_postures

LIBRARY = PostureLibrary.from_joints(random_postures(300, seed=7), "random")
K = 2


def shot_truth(frames=12, a=3, b=40, turn=0.02):
    """Camera-frame postures: posture a blending into posture b while turning by `turn` a frame."""
    pa, pb = (LIBRARY.joints[i].astype(float) for i in (a, b))
    out = []
    for t in range(frames):
        w = t / max(frames - 1, 1)
        out.append(((1 - w) * pa + w * pb) @ view_rotation(view_angle(K) + turn * t).T)
    return np.array(out)


def shot_figures(truth, seed=0, noise=1.0):
    rng = np.random.default_rng(seed)
    figs = []
    for t, joints in enumerate(truth):
        pts = plane_to_pixels(joints[:, :2] * 300.0) + 500.0 + rng.normal(0, noise, (14, 2))
        figs.append(Figure(f"frame{t}", pts, root_direction=K, width=1000, height=1000, frame=t))
    return figs


def girdle_lengths(joints):
    return np.array([np.linalg.norm(joints[J[j]] - joints[J[a]]) for a, j in
                     (("neck", "left_shoulder"), ("neck", "right_shoulder"), ("pelvis", "left_hip"),
                      ("pelvis", "right_hip"))])


@pytest.fixture(scope="module")
def solved():
    figs = shot_figures(shot_truth())
    return figs, reconstruct_sequence(figs, LIBRARY)


def test_sequence_mode_gives_one_skeleton_for_the_shot(solved):
    _, outcomes = solved
    assert all(isinstance(o, Result) for o in outcomes)
    joints = np.array([o.joints3d for o in outcomes])
    assert np.isfinite(joints).all()
    lengths = bone_lengths(joints)
    np.testing.assert_allclose(lengths, np.broadcast_to(lengths[0], lengths.shape), rtol=1e-9)
    girdles = np.array([girdle_lengths(j) for j in joints])
    np.testing.assert_allclose(girdles, np.broadcast_to(girdles[0], girdles.shape), rtol=1e-9)
    # the girdles keep their shape too: the hips' line and the torso meet at one angle
    skeleton = Skeleton.fit(joints, lengths[0])
    np.testing.assert_allclose(skeleton.rebuild(skeleton.pose(joints)), joints, atol=1e-9)
    # the depth signs said are the joints' own
    for o in outcomes:
        z = o.joints3d[SEGMENT_CHILD, 2] - o.joints3d[SEGMENT_PARENT, 2]
        assert [o.depth_signs[n] for n in SEGMENT_NAMES] == np.sign(z).astype(int).tolist()


def test_per_frame_mode_is_reconstruct():
    figs = shot_figures(shot_truth(frames=4))
    outcomes = reconstruct_sequence(figs, LIBRARY, sequence=SequenceOptions(per_frame=True))
    for fig, outcome in zip(figs, outcomes):
        alone = reconstruct(fig, LIBRARY)
        np.testing.assert_array_equal(outcome.joints3d, alone.joints3d)
        assert outcome.depth_signs == alone.depth_signs and outcome.pivotal == alone.pivotal


@pytest.mark.parametrize("feet, lengths, pitch", [(False, False, None), (True, False, None), (False, True, None),
                                                  (True, False, 9.0), (False, True, -3.5)])
def test_a_frame_of_sequence_mode_is_solved_as_reconstruct_solves_it(feet, lengths, pitch):
    """Sequence mode runs reconstruct()'s steps itself (to keep each frame's shortlist and
    references, and to re-rank frames together, with the lengths' rounds where the figure lacks
    them): the same result, given its own shortlist again too, at a level camera (the first pass)
    and at the shot's pitch (the second)."""
    from core.pitch import PitchOptions
    from core.reconstruct import Options
    from core.sequence import _pivots, _solved, _tables
    options = Options(pitch=None if pitch is None else PitchOptions(given_deg=pitch))
    figs = shot_figures(shot_truth(frames=3))
    if lengths:
        figs = [replace(f, segment_lengths=dict(zip(SEGMENT_NAMES, LIBRARY.segment_lengths[3].tolist())))
                for f in figs]
    alone = [reconstruct(fig, LIBRARY, feet_on_floor=feet, options=options) for fig in figs]
    fresh = [_tables(fig, LIBRARY, top_k=10, options=options) for fig in figs]
    again = [_tables(fig, LIBRARY, first.pool, top_k=10, options=options) for fig, first in zip(figs, fresh)]
    for firsts in (fresh, again, fresh[1:2]):
        for first in _pivots(firsts, LIBRARY, top_k=10, options=options):
            frame = _solved(first, LIBRARY, feet_on_floor=feet, options=options)
            want = alone[figs.index(next(f for f in figs if f.name == first.fig.name))]
            got = frame.result
            np.testing.assert_array_equal(got.joints3d, want.joints3d)
            assert (got.scale, got.floor, got.depth_signs, got.candidates, got.solve) == \
                (want.scale, want.floor, want.depth_signs, want.candidates, want.solve)
            np.testing.assert_array_equal(frame.references[0], want.pivotal_joints3d)
            assert len(frame.references) == len(frame.weights) == len(want.solve.references)


def test_frames_re_ranked_together_fail_alone(monkeypatch):
    """Should re-ranking frames together fail (a bug of ours), each frame is re-ranked on its own:
    the same shot."""
    import core.sequence
    figs = shot_figures(shot_truth(frames=6))
    want = reconstruct_sequence(figs, LIBRARY)

    def broken(*args, **kwargs):
        raise FloatingPointError("a bug")
    monkeypatch.setattr(core.sequence, "rerank_figures", broken)
    for got, expected in zip(reconstruct_sequence(figs, LIBRARY), want):
        np.testing.assert_array_equal(got.joints3d, expected.joints3d)


def test_a_skipped_frame_and_an_unreadable_file_each_have_their_reason():
    figs = shot_figures(shot_truth(frames=8))
    figs[2] = Figure("skipped", np.full((14, 2), np.nan), skip=True, frame=2)
    figs[4] = "cannot read a figure (no such file)"
    outcomes = reconstruct_sequence(figs, LIBRARY)
    assert outcomes[2] == SKIPPED and outcomes[4] == figs[4]
    good = [o for o in outcomes if isinstance(o, Result)]
    assert len(good) == 6
    lengths = bone_lengths(np.array([o.joints3d for o in good]))
    np.testing.assert_allclose(lengths, np.broadcast_to(lengths[0], lengths.shape), rtol=1e-9)


def test_progress_runs_to_its_total_in_order():
    figs = shot_figures(shot_truth(frames=5))
    steps = list(solve_shot(figs, LIBRARY))
    done = [d for d, _ in steps]
    assert done == sorted(done) and done[-1] == steps[-1][1] and len({t for _, t in steps}) == 1


def test_smoothing_keeps_bone_lengths_and_calms_jitter():
    truth = shot_truth(frames=30, turn=0.01)
    rng = np.random.default_rng(1)
    noisy = truth + rng.normal(0, 0.01, truth.shape)
    lengths = np.median(bone_lengths(noisy), axis=0)
    skeleton = Skeleton.fit(noisy, lengths)
    rough = skeleton.rebuild(skeleton.pose(noisy))
    calm = skeleton.rebuild(smooth(skeleton.pose(noisy), 2.0))
    np.testing.assert_allclose(bone_lengths(calm), np.broadcast_to(lengths, (30, 9)), rtol=1e-9)

    def jitter(x):
        return np.abs(x[2:] - 2 * x[1:-1] + x[:-2]).mean()
    assert jitter(calm) < 0.5 * jitter(rough)
    # no smoothing is no change
    np.testing.assert_allclose(skeleton.rebuild(smooth(skeleton.pose(noisy), 0.0)), rough, atol=1e-12)


def test_a_lone_wrong_sign_is_corrected_and_a_flip_through_flat_kept():
    frames = 12
    share = np.full(frames, 0.6)
    unary = np.tile([0.0, 2.0], (frames, 1))        # +1 preferred ...
    unary[6] = [1.5, 0.0]                           # ... but frame 6 alone prefers -1, deep out of the image
    assert (sign_path(unary, share, switch=10.0) == 1).all()
    # a real flip: the segment passes through flat at frame 6, and the frames after prefer -1
    share = np.abs(np.linspace(-0.6, 0.6, frames))
    unary[6:] = [1.5, 0.0]
    path = sign_path(unary, share, switch=10.0)
    assert (path[:6] == 1).all() and (path[6:] == -1).all()


def test_a_flat_frame_does_not_let_its_references_alone_flip_the_segment():
    frames = 12
    share = np.full(frames, 0.6)
    share[5:8] = 0.0                                # laid flat there (its image as long as the segment)
    unary = np.tile([0.0, 2.0], (frames, 1))
    unary[6] = [0.5, 0.0]                           # the flat frame's references lean to -1
    assert (sign_path(unary, share, switch=10.0)[6] == -1)       # a change costs nothing there ...
    assert (sign_path(unary, share, switch=10.0, change=1.0) == 1).all()   # ... unless any change costs
    # a real flip through flat is still taken: the frames after it agree
    unary[6:] = [1.5, 0.0]
    path = sign_path(unary, share, switch=10.0, change=1.0)
    assert (path[:6] == 1).all() and (path[6:] == -1).all()


def test_viterbi_finds_the_cheapest_path():
    rng = np.random.default_rng(3)
    unary, transition = rng.uniform(0, 1, (5, 3)), rng.uniform(0, 1, (4, 3, 3))
    path = viterbi(unary, transition)

    def cost(p):
        return unary[np.arange(5), p].sum() + sum(transition[t, p[t], p[t + 1]] for t in range(4))
    every = np.array(np.meshgrid(*[range(3)] * 5, indexing="ij")).reshape(5, -1).T
    assert np.isclose(cost(path), min(cost(p) for p in every))


def test_a_root_direction_track_does_not_jump_for_a_slightly_better_bin():
    views = np.arange(N_VIEWS)
    unary = np.tile(np.minimum(np.abs(views - 2), N_VIEWS - np.abs(views - 2)) * 0.5, (10, 1))
    unary[4] = 0.3 * (views != 6)                   # one frame's tables prefer the view opposite
    turn = np.abs(views[:, None] - views[None, :])
    step = np.broadcast_to(np.minimum(turn, N_VIEWS - turn) * 1.0, (9, N_VIEWS, N_VIEWS))
    assert (viterbi(unary, step) == 2).all()


def test_shot_lengths_are_the_frames_shares_at_their_median_size_and_the_image_bounds_them():
    from core.body import SEGMENT_INDEX as S
    truth = shot_truth(frames=9)
    figs = shot_figures(truth, noise=0.0)
    sizes = np.linspace(0.8, 1.2, 9)                  # each frame's own estimate at its own size
    body = LIBRARY.joints[3].astype(float)
    own = bone_lengths(body)
    estimates, scales = own * sizes[:, None], 300.0 / sizes
    pairs = np.array([own[[S[n], S[n.replace("left", "right")]]].mean() if "left" in n else
                      own[[S[n], S[n.replace("right", "left")]]].mean() if "right" in n else own[S[n]]
                      for n in SEGMENT_NAMES])
    # one length per mirror pair, the frames' shares at their median size
    np.testing.assert_allclose(shot_lengths(figs, estimates, scales, percentile=0.0), pairs * np.median(sizes),
                               rtol=1e-9)
    # a segment the image shows longer than its estimate is at least its high percentile there
    # (image length over the frame's scale, at the frame's size)
    wide = scales / 3
    torso_px = np.array([np.linalg.norm(f.points[J["neck"]] - f.points[J["pelvis"]]) for f in figs])
    seen = torso_px / wide * np.median(sizes) / sizes
    np.testing.assert_allclose(shot_lengths(figs, estimates, wide, percentile=90.0)[S["torso"]],
                               np.percentile(seen, 90))
    # frames that say how far off their markers are (n px per axis): their image lengths are first
    # lowered by the 90th percentile's share of the lengths' noise, 1.2816 sqrt(2) n
    noisy = [replace(f, marker_noise_px=10.0) for f in figs]
    lowered = (torso_px - 1.2816 * np.sqrt(2.0) * 10.0) / wide * np.median(sizes) / sizes
    np.testing.assert_allclose(shot_lengths(noisy, estimates, wide, percentile=90.0)[S["torso"]],
                               np.percentile(lowered, 90), rtol=1e-4)
    # lengths the figures give are kept exactly
    given = [replace(f, segment_lengths={"torso": 0.61}) for f in figs]
    assert shot_lengths(given, estimates, scales)[S["torso"]] == 0.61


# ------------------------------------------------------------------ the command line

def write_shot(folder: Path, frames=8, own_frames=True, skip=(), bad=()):
    lib = folder / "lib.npz"
    LIBRARY.save(lib)
    paths = []
    for t, fig in enumerate(shot_figures(shot_truth(frames=frames))):
        data = figure_to_dict(fig)
        if not own_frames:
            data.pop("frame")
        else:
            data["frame"] = 10 + 2 * t
        if t in skip:
            data = {"format": "posture-figure/1", "joints": {n: None for n in JOINTS}, "skip": True,
                    **({"frame": 10 + 2 * t} if own_frames else {})}
        if t in bad:
            data["joints"]["neck"] = None
        paths.append(folder / f"f{t}.json")
        paths[-1].write_text(json.dumps(data))
    return lib, paths


def test_the_command_writes_one_line_per_figure_with_its_frame(tmp_path):
    lib, paths = write_shot(tmp_path, skip=(3,))
    out = tmp_path / "out.jsonl"
    status, _, err = run_main(["reconstruct-sequence", *paths, "--library", lib, "-o", out])
    assert status == 0 and err == ""          # a skipped frame is no bad input
    lines = [json.loads(line) for line in out.read_text().splitlines()]
    assert [line["frame"] for line in lines] == [10 + 2 * t for t in range(8)]
    assert [line["figure"] for line in lines] == list(map(str, paths))
    assert "error" in lines[3] and "joints3d" not in lines[3]
    assert all("joints3d" in line for n, line in enumerate(lines) if n != 3)


def test_a_bad_figure_is_an_error_line_and_the_shot_goes_on(tmp_path):
    lib, paths = write_shot(tmp_path, own_frames=False, bad=(5,))
    paths.insert(2, tmp_path / "missing.json")
    status, stdout, err = run_main(["reconstruct-sequence", *paths, "--library", lib])
    assert status == 2 and len(err.strip().splitlines()) == 2 and "Traceback" not in err
    lines = [json.loads(line) for line in stdout.splitlines()]
    assert [line["frame"] for line in lines] == list(range(9))   # positions, without their own frames
    assert {n for n, line in enumerate(lines) if "error" in line} == {2, 6}
    assert "neck" in lines[6]["error"] and str(paths[6]) in lines[6]["error"]


def test_the_bvh_reads_back_as_the_json_lines(tmp_path):
    lib, paths = write_shot(tmp_path, frames=6, skip=(0, 3))
    out, bvh = tmp_path / "out.jsonl", tmp_path / "shot.bvh"
    status, _, err = run_main(["reconstruct-sequence", *paths, "--library", lib, "-o", out, "--bvh", bvh,
                               "--fps", "24"])
    assert status == 0, err
    motion = read_bvh(bvh)
    assert np.isclose(motion.frame_time, 1 / 24) and motion.n_frames == 11     # frames 10 to 20
    positions = forward_kinematics(motion)[:, [motion.names.index(n) for n in JOINTS]]
    for line in map(json.loads, out.read_text().splitlines()):
        if "joints3d" in line:
            got = positions[line["frame"] - 10]
            np.testing.assert_allclose(got, [line["joints3d"][n] for n in JOINTS], atol=1e-6)
    # every frame, the skipped and the ones between figures too, has the shot's bone lengths
    lengths = bone_lengths(positions)
    np.testing.assert_allclose(lengths, np.broadcast_to(lengths[0], lengths.shape), rtol=1e-6)
    assert np.isfinite(positions).all()


@pytest.mark.parametrize("case", ["frames go back", "too many frames", "per-frame", "same file twice"])
def test_a_bvh_that_cannot_be_written_stops_the_run_before_any_output(tmp_path, case):
    lib, paths = write_shot(tmp_path, frames=4)
    out, bvh = tmp_path / "out.jsonl", tmp_path / "shot.bvh"
    argv = ["reconstruct-sequence", *paths, "--library", lib, "-o", out, "--bvh", bvh]
    if case == "frames go back":
        argv[1:5] = [paths[1], paths[0], paths[2], paths[3]]
    elif case == "too many frames":
        data = json.loads(paths[3].read_text())
        data["frame"] = 10**6
        paths[3].write_text(json.dumps(data))
    elif case == "per-frame":
        argv.append("--per-frame")
    else:
        argv[-1] = out
    status, _, err = run_main(argv)
    assert status == 2 and len(err.strip().splitlines()) == 1, err
    assert not out.exists() and not bvh.exists()


def test_per_frame_on_the_command_line_is_reconstruct(tmp_path):
    lib, paths = write_shot(tmp_path, frames=3)
    _, seq, _ = run_main(["reconstruct-sequence", *paths, "--library", lib, "--per-frame"])
    _, alone, _ = run_main(["reconstruct", *paths, "--library", lib])
    for a, b in zip(seq.splitlines(), alone.splitlines()):
        a, b = json.loads(a), json.loads(b)
        assert a["joints3d"] == b["joints3d"] and a["depth_signs"] == b["depth_signs"]


@pytest.mark.parametrize("pitch", [None, 3.0])
def test_feet_on_the_floor_of_the_shot_share_one_floor(pitch):
    from core.pitch import PitchOptions
    from core.reconstruct import Options
    figs = shot_figures(shot_truth(frames=8))
    outcomes = reconstruct_sequence(figs, LIBRARY, feet_on_floor=True,
                                    options=Options(pitch=None if pitch is None else PitchOptions(given_deg=pitch)))
    # one floor: its height below the camera's level is the same in every frame
    below = [o.floor - o.pelvis_px[1] / o.scale for o in outcomes]
    np.testing.assert_allclose(below, below[0], atol=1e-9)
    # a foot on it in most frames (a foot the image shows more than 10 px off it stays where it is),
    # the floor level in the world: heights along the up of the shot's one camera pitch
    from core.pitch import levelled
    assert {o.pitch_deg for o in outcomes} == {pitch or 0.0}
    level = [levelled(o.joints3d, np.radians(o.pitch_deg)) for o in outcomes]
    on = [min(abs(j[J[a], 1] - o.floor) for a in ("left_ankle", "right_ankle")) < 1e-6 for j, o in zip(level, outcomes)]
    assert sum(on) >= len(on) / 2
    lengths = bone_lengths(np.array([o.joints3d for o in outcomes]))
    np.testing.assert_allclose(lengths, np.broadcast_to(lengths[0], lengths.shape), rtol=1e-9)


def test_a_sign_changed_by_the_path_mirrors_the_segment_in_depth_and_carries_what_hangs_from_it():
    from core.sequence import with_signs
    result = reconstruct(shot_figures(shot_truth(frames=1))[0], LIBRARY)
    signs = dict(result.depth_signs)
    name = next(n for n in ("left_upper_leg", "right_upper_leg", "left_upper_arm") if signs[n])
    signs[name] = -signs[name]
    flipped = with_signs(result, signs)
    before, after = (r.joints3d[SEGMENT_CHILD] - r.joints3d[SEGMENT_PARENT] for r in (result, flipped))
    j = SEGMENT_NAMES.index(name)
    np.testing.assert_allclose(after[j], before[j] * [1, 1, -1])
    others = [i for i in range(9) if i != j]
    np.testing.assert_allclose(after[others], before[others])      # every other segment as it was
    assert flipped.depth_signs[name] == signs[name] and flipped.solve.depth_signs == signs
    assert with_signs(result, result.depth_signs) is result


def test_auto_root_directions_follow_one_track():
    figs = [replace(f, root_direction="auto") for f in shot_figures(shot_truth(frames=10))]
    views = [o.root_direction for o in reconstruct_sequence(figs, LIBRARY)]
    # the track turns at most once a frame by one view, and changes at most twice over the shot
    turns = [min(abs(a - b), N_VIEWS - abs(a - b)) for a, b in zip(views, views[1:])]
    assert all(isinstance(k, int) and 1 <= k <= N_VIEWS for k in views)
    assert max(turns) <= 1 and sum(t > 0 for t in turns) <= 2


def test_a_shot_is_seen_by_one_camera_pitch_from_its_frames_evidence_together():
    """One camera films the shot: every frame gets the same pitch, the most probable given all the
    sample frames' evidence (a figure's own camera.pitch_deg is kept)."""
    from core.pitch import PitchOptions
    from core.reconstruct import Options, pitch_evidence, rounded_pitch
    from core.sequence import shot_pitch, _pivots, _tables
    figs = shot_figures(shot_truth(frames=6))
    outcomes = reconstruct_sequence(figs, LIBRARY)
    firsts = _pivots([_tables(f, LIBRARY, top_k=10, options=Options()) for f in figs], LIBRARY, top_k=10,
                     options=Options())
    shot = shot_pitch(firsts, Options()).pitch.given_deg
    assert {o.pitch_deg for o in outcomes} == {shot}
    # the evidence summed, the prior once: not the mean of each frame's own estimate
    evidence = sum(pitch_evidence(f.fig, f.plane, f.pivot, Options()) for f in firsts)
    assert shot == rounded_pitch(evidence, Options()) and shot * 64 == int(shot * 64)
    assert shot_pitch(firsts, Options(pitch=PitchOptions(given_deg=4.0))).pitch.given_deg == 4.0
    assert shot_pitch(firsts, Options(pitch=None)).pitch is None


def test_a_detectors_3d_guess_chooses_the_shots_depth_signs_the_image_leaves_open():
    """Two postures, one a limb's depth mirror of the other, look alike to an orthographic camera
    through a shot: the detector's guess on each frame picks the one it saw, through the sign path."""
    from core.limits import within_limits
    from core.reconstruct import Options
    from tests.test_physical import _mirrored
    name = "left_upper_leg"
    j = SEGMENT_NAMES.index(name)
    for first in random_postures(200, seed=5).astype(np.float64):
        second = _mirrored(first, name)
        d = first[SEGMENT_CHILD[j]] - first[SEGMENT_PARENT[j]]
        if abs(d[2]) > 0.6 * np.linalg.norm(d) and within_limits(first) and within_limits(second):
            break
    library = PostureLibrary.from_joints(np.stack([first, second]))
    orthographic = Options(assumed_focal=None, pitch=None)
    truth = np.array([first @ view_rotation(0.01 * t).T for t in range(8)])
    figs = shot_figures(truth, noise=2.0)
    for seen in (first, second):
        guessed = [replace(f, root_direction=1, detector_joints3d=seen @ view_rotation(0.01 * t).T)
                   for t, f in enumerate(figs)]
        out = reconstruct_sequence(guessed, library, options=orthographic)
        want = int(np.sign(seen[SEGMENT_CHILD[j], 2] - seen[SEGMENT_PARENT[j], 2]))
        assert [r.depth_signs[name] for r in out] == [want] * len(out)
