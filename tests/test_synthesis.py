"""The synthesised built-in library (core/synthesis/)."""

import hashlib
import importlib
import inspect
import pathlib
import pkgutil
import subprocess
import sys
import time

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from core import synthesis as S
from core.synthesis import families
from core.body import JOINT_INDEX as J, JOINTS, SEGMENT_NAMES, facing, mirror, normalise_facing, segment_vectors
from core.limits import within_limits


@pytest.fixture(scope="module")
def lib():
    t = time.perf_counter()
    out = S.synthesize()
    return out, time.perf_counter() - t


@pytest.fixture(scope="module")
def postures(lib):
    return lib[0]


def fam(postures, name):
    """A family's postures, each scaled to the mean body's leg length: every posture has its own
    proportions, and the thresholds in metres below are the mean body's."""
    j = postures.joints[postures.family == name]
    lengths = np.linalg.norm(segment_vectors(j), axis=-1)
    legs = [SEGMENT_NAMES.index(n) for n in ("left_upper_leg", "left_lower_leg")]
    mean = S.SEGMENT_LENGTHS["left_upper_leg"] + S.SEGMENT_LENGTHS["left_lower_leg"]
    return j * (mean / lengths[:, legs].sum(axis=1))[:, None, None]


def angle(a, b):
    cos = np.sum(a * b, -1) / np.linalg.norm(a, axis=-1) / np.linalg.norm(b, axis=-1)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def tilt(j):
    """The torso's angle from the vertical, degrees (0 upright, 90 horizontal)."""
    return angle(j[:, J["neck"]] - j[:, J["pelvis"]], np.array([0.0, 1.0, 0.0]))


def knee_bend(j, side):
    return angle(j[:, J[f"{side}_knee"]] - j[:, J[f"{side}_hip"]], j[:, J[f"{side}_ankle"]] - j[:, J[f"{side}_knee"]])


def hip_flexion(j, side):
    """The thigh's angle forward of the torso's downward line (0 standing, 90 sitting)."""
    return 180.0 - angle(j[:, J["neck"]] - j[:, J["pelvis"]], j[:, J[f"{side}_knee"]] - j[:, J[f"{side}_hip"]])


def y(j, name):
    return j[:, J[name], 1]


def thigh_forward(j, side):
    """The thigh's signed angle forward of the vertical (negative behind), degrees."""
    t = j[:, J[f"{side}_knee"]] - j[:, J[f"{side}_hip"]]
    return np.degrees(np.arctan2(t[:, 2], -t[:, 1]))


def lowest_ankle(j):
    return np.minimum(y(j, "left_ankle"), y(j, "right_ankle"))


def corr(a, b):
    return np.corrcoef(a, b)[0, 1]


# ---------------------------------------------------------------- the whole library


def test_fast_and_big_enough(lib):
    postures, seconds = lib
    assert seconds < 10.0
    assert 50000 >= len(postures) == 30000 >= 20000


def test_shapes_and_types(postures):
    n = len(postures)
    assert postures.joints.shape == (n, len(JOINTS), 3)
    assert postures.joints.dtype == np.float64
    assert np.all(np.isfinite(postures.joints))
    assert postures.family.shape == (n,)
    assert postures.mirror_index.shape == (n,)
    assert postures.FAMILIES == S.FAMILIES
    assert set(postures.family) == set(S.FAMILIES)


def test_every_posture_within_the_joint_limits(postures):
    assert within_limits(postures.joints).all()


def test_facing_normalised(postures):
    j = postures.joints
    assert np.all(j[:, J["pelvis"]] == 0.0)
    np.testing.assert_allclose(facing(j), np.broadcast_to([0.0, 0.0, 1.0], (len(j), 3)), atol=1e-9)
    # the facing is well defined: hip and shoulder lines clearly off the vertical (lying on a side too)
    assert S.horizontal_left(j).min() >= S.MIN_LEFT


def _widths(j):
    return (np.linalg.norm(j[:, J["left_shoulder"]] - j[:, J["right_shoulder"]], axis=-1),
            np.linalg.norm(j[:, J["left_hip"]] - j[:, J["right_hip"]], axis=-1))


def test_proportions_vary_within_the_stated_spread(postures):
    """Every posture has its own body: each segment's length over the mean body's is a factor
    within PROPORTION_TRUNCATE SDs of 1, spread by about the stated SD (no one body baked in)."""
    lengths = np.linalg.norm(segment_vectors(postures.joints), axis=-1)
    mean = np.array([S.SEGMENT_LENGTHS[name] for name in SEGMENT_NAMES])
    factor = lengths / mean
    key = {"torso": "torso", "upper_arm": "upper_arm", "lower_arm": "forearm", "upper_leg": "thigh",
           "lower_leg": "shank"}
    for i, name in enumerate(SEGMENT_NAMES):
        sd = S.PROPORTION_SD[key[name.split("_", 1)[-1] if name != "torso" else "torso"]]
        f = factor[:, i]
        assert np.all(np.abs(f - 1.0) <= S.PROPORTION_TRUNCATE * sd + 1e-9), name
        assert 0.85 * sd < f.std() < 1.1 * sd, name
        assert abs(f.mean() - 1.0) < 0.1 * sd, name
    # the segments vary independently of one another: not one scale for the whole body
    assert abs(corr(factor[:, 0], factor[:, 3])) < 0.1
    # the widths vary too (the shoulders ride up and in with a raised arm: compare arms down)
    shoulders, hips = _widths(postures.joints)
    assert hips.std() / hips.mean() > 0.5 * S.PROPORTION_SD["hip_half"]
    assert abs(hips.mean() / (2 * S.MEAN_BODY["hip_half"]) - 1.0) < 0.01
    down = np.all(postures.joints[:, [J["left_wrist"], J["right_wrist"]], 1] < -0.1, axis=1)
    assert shoulders[down].std() / shoulders[down].mean() > 0.5 * S.PROPORTION_SD["shoulder_half"]


def test_left_and_right_are_one_persons(postures):
    lengths = np.linalg.norm(segment_vectors(postures.joints), axis=-1)
    for seg in ("upper_arm", "lower_arm", "upper_leg", "lower_leg"):
        left, right = lengths[:, SEGMENT_NAMES.index(f"left_{seg}")], lengths[:, SEGMENT_NAMES.index(f"right_{seg}")]
        np.testing.assert_allclose(left, right, rtol=1e-9, err_msg=seg)
    # the hip joints are one pelvis's width from each other, the same on both sides of the root
    j = postures.joints
    np.testing.assert_allclose(np.linalg.norm(j[:, J["left_hip"]], axis=-1),
                               np.linalg.norm(j[:, J["right_hip"]], axis=-1), rtol=1e-9)


def test_a_pose_without_a_generator_has_the_mean_body():
    j = S.Pose(20).build(np.random.default_rng(0))
    lengths = np.linalg.norm(segment_vectors(j), axis=-1)
    np.testing.assert_allclose(lengths, np.broadcast_to([S.SEGMENT_LENGTHS[n] for n in SEGMENT_NAMES],
                                                        lengths.shape), atol=1e-9)


def test_bodies_are_drawn_from_the_seed():
    a = S.draw_bodies(np.random.default_rng(4), 500)
    b = S.draw_bodies(np.random.default_rng(4), 500)
    c = S.draw_bodies(np.random.default_rng(5), 500)
    assert set(a) == set(S.MEAN_BODY)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
        assert not np.allclose(a[k], c[k])


def test_every_family_covered(postures):
    counts = postures.counts()
    assert sum(counts.values()) == len(postures)
    assert min(counts.values()) >= 300, counts
    # the common poses weigh more
    for common in ("stand", "walk", "run", "sit_chair", "walk_turn", "dribble", "idle"):
        assert counts[common] >= 2 * counts["arabesque"], common
    # everyday motion is most of the library: on foot (walking, running, stairs...) or standing about
    everyday = ("stand", "contrapposto", "idle", "walk", "walk_turn", "walk_back", "side_step", "run", "turn",
                "stairs", "dribble")
    assert sum(counts[f] for f in everyday) > 0.4 * len(postures)
    assert counts["walk"] == max(counts.values())


def test_mirror_pairs(postures):
    m = postures.mirror_index
    np.testing.assert_array_equal(m[m], np.arange(len(postures)))
    assert np.all(m != np.arange(len(postures)))
    np.testing.assert_array_equal(postures.family[m], postures.family)
    np.testing.assert_allclose(postures.joints[m], mirror(postures.joints), atol=1e-12)


def test_mirror_of_a_sample_has_a_close_neighbour(postures):
    rng = np.random.default_rng(7)
    flat = postures.joints.reshape(len(postures), -1)
    for i in rng.choice(len(postures), 40, replace=False):
        d = np.linalg.norm(flat - mirror(postures.joints[i]).reshape(-1), axis=1)
        assert d.min() < 1e-9


def test_no_duplicates(postures):
    rounded = np.round(postures.joints.reshape(len(postures), -1), 4)
    assert len(np.unique(rounded, axis=0)) == len(postures)


def test_deterministic():
    a, b = S.synthesize(3000, seed=5), S.synthesize(3000, seed=5)
    np.testing.assert_array_equal(a.joints, b.joints)
    np.testing.assert_array_equal(a.family, b.family)
    c = S.synthesize(3000, seed=6)
    np.testing.assert_array_equal(a.family, c.family)
    assert not np.allclose(a.joints, c.joints)


def test_deterministic_whatever_was_allocated_before():
    """numpy's sin/cos/arctan2 pick their loop by memory layout; the output must not care."""
    ref = S.synthesize(1200, seed=9).joints
    for junk in (7, 1001, 33333):
        clutter = [np.ones(junk + k) for k in range(50)]     # shift what the allocator hands out
        np.testing.assert_array_equal(S.synthesize(1200, seed=9).joints, ref)
        del clutter


def test_deterministic_across_processes():
    code = ("import hashlib; from core.synthesis import synthesize; "
            "print(hashlib.sha256(synthesize(1200, seed=9).joints.tobytes()).hexdigest())")
    here = hashlib.sha256(S.synthesize(1200, seed=9).joints.tobytes()).hexdigest()
    root = pathlib.Path(__file__).resolve().parents[1]
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, check=True)
        assert out.stdout.strip() == here


def test_normalise_is_core_body_normalise_facing():
    for fn in (families.stand, families.lie_side, families.taichi_single_whip, families.kick):
        raw = fn(np.random.default_rng(3), 200)
        np.testing.assert_allclose(S.normalise(raw), normalise_facing(raw), atol=1e-12)


def test_every_family_function_is_in_the_table():
    """The families live in modules by kind; the table is the one list synthesize draws from,
    so a family written in a module but left out of the table (or listed twice) is caught."""
    defined = {}
    for info in pkgutil.iter_modules(families.__path__):
        module = importlib.import_module(f"{families.__name__}.{info.name}")
        defined.update({name: fn for name, fn in vars(module).items()
                        if inspect.isfunction(fn) and fn.__module__ == module.__name__ and not name.startswith("_")})
    table = {name: fn for name, fn, _ in families.FAMILY_TABLE}
    assert len(table) == len(families.FAMILY_TABLE) == len(S.FAMILIES) == 57
    assert table == defined


def test_counts_follow_the_request():
    for count in (0, 2, 100, 1001, 5000):
        out = S.synthesize(count, seed=1)
        assert len(out) == count - count % 2
        assert sum(S.family_counts(count).values()) == count - count % 2


def test_bad_arguments():
    with pytest.raises(ValueError):
        S.synthesize(-1)
    with pytest.raises(ValueError):
        S.synthesize(10, seed=-3)


@settings(max_examples=8)
@given(seed=st.integers(0, 2**31 - 1), count=st.integers(0, 400))
def test_any_seed_gives_a_valid_library(seed, count):
    out = S.synthesize(count, seed=seed)
    assert within_limits(out.joints).all()
    assert np.all(np.isfinite(out.joints))
    np.testing.assert_allclose(facing(out.joints)[:, 2], 1.0, atol=1e-9)


def test_acceptable_rejects_what_the_limits_reject():
    j = families.stand(np.random.default_rng(0), 4)
    bent_back = j.copy()   # swing the left shank forward of the thigh: a knee bent the wrong way
    knee = bent_back[:, J["left_knee"]]
    bent_back[:, J["left_ankle"]] = knee + np.array([0.0, -0.3, 0.3])
    assert S.acceptable(j).all()
    assert not S.acceptable(bent_back).any()


# ---------------------------------------------------------------- the skeleton's couplings


def test_raising_the_arm_lifts_the_shoulder():
    low, high = S.Pose(50), S.Pose(50)
    for P, e in ((low, 20.0), (high, 170.0)):
        for s in S.SIDES:
            P.arm(s, e=e, p=30.0)
    a, b = low.build(np.random.default_rng(1)), high.build(np.random.default_rng(1))
    rise = y(b, "left_shoulder") - y(a, "left_shoulder")
    assert np.all(rise > 0.03)
    assert np.all(np.abs(b[:, J["left_shoulder"], 0]) < np.abs(a[:, J["left_shoulder"], 0]) + 0.005)


def test_spine_flexes_with_the_hips():
    P0, P1 = S.Pose(20), S.Pose(20)
    for s in S.SIDES:
        P1.leg(s, flex=90.0, knee=90.0)
    a, b = P0.build(np.random.default_rng(2)), P1.build(np.random.default_rng(2))
    gained = np.median(tilt(b) - tilt(a))
    assert 5.0 < gained < 15.0     # a tenth of 90 degrees, give or take the jitter


def test_standing_pose_of_the_bare_skeleton():
    j = S.Pose(1).build(np.random.default_rng(0))
    # all angles ~0: legs straight down, ankles at the standing height
    assert abs(y(j, "left_ankle")[0] - S.STANDING_ANKLE_Y) < 0.03
    assert 0.85 <= -S.STANDING_ANKLE_Y <= 0.95


# ---------------------------------------------------------------- plausibility per family

STANDING = ("stand", "contrapposto", "reach_up", "arms_raised", "arms_crossed", "hands_on_hips",
            "point", "ballet_position")


@pytest.mark.parametrize("name", STANDING)
def test_standing_feet_down(postures, name):
    j = fam(postures, name)
    for side in ("left", "right"):
        ankle = y(j, f"{side}_ankle")
        assert np.all((ankle > -0.95) & (ankle < -0.8)), name     # 0.8-0.95 m below the pelvis
    assert np.all(np.abs(y(j, "left_ankle") - y(j, "right_ankle")) < 0.1)    # a heel may lift
    assert np.all(tilt(j) < 30.0)
    # the feet under the body, not in front of or behind it (a free foot may be set forward)
    assert np.all(np.abs(j[:, [J["left_ankle"], J["right_ankle"]], 2]) < 0.35)


def test_walking(postures):
    j = fam(postures, "walk")
    lowest = lowest_ankle(j)
    # always a foot on the ground: 0.8-0.9 m below the pelvis, a little less in a brisk walk's
    # long double-support step (the pelvis is lowest there) or on rough ground
    assert np.all((lowest > -0.95) & (lowest < -0.75)) and np.median(lowest) < -0.85
    # arm swing coupled to the legs: the left arm goes forward with the right leg
    arms = j[:, J["left_wrist"], 2] - j[:, J["right_wrist"], 2]
    legs = j[:, J["right_ankle"], 2] - j[:, J["left_ankle"], 2]
    assert corr(arms, legs) > 0.6
    # a stride, not a shuffle
    assert np.percentile(np.abs(legs), 90) > 0.45


def test_walking_is_a_gait_cycle(postures):
    """Winter's and Perry's normative curves: the thigh from ~20-30 forward at heel strike to ~10-20
    behind at toe off, the knee to ~60 in the swing and nearly straight in stance; the feet under
    the body, a hand's breadth apart; the pelvis turns with the leading leg, the chest against it."""
    j = fam(postures, "walk")
    thighs = np.concatenate([thigh_forward(j, s) for s in ("left", "right")])
    assert np.percentile(thighs, 2) < -10 and 20 < np.percentile(thighs, 98) < 40
    assert np.all((thighs > -40) & (thighs < 50))
    knees = np.concatenate([knee_bend(j, s) for s in ("left", "right")])
    assert 50 < np.percentile(knees, 95) < 75 and np.all(knees < 90)
    stance = np.minimum(knee_bend(j, "left"), knee_bend(j, "right"))
    assert np.percentile(stance, 90) < 25                     # one leg nearly straight under the body
    ankles_z = j[:, [J["left_ankle"], J["right_ankle"]], 2].mean(axis=1)
    assert abs(np.median(ankles_z)) < 0.1
    width = np.abs(j[:, J["left_ankle"], 0] - j[:, J["right_ankle"], 0])
    assert np.median(width) < 0.2 and np.percentile(width, 99) < 0.35
    legs = j[:, J["left_ankle"], 2] - j[:, J["right_ankle"], 2]
    assert corr(j[:, J["left_hip"], 2] - j[:, J["right_hip"], 2], legs) > 0.5
    assert corr(j[:, J["left_shoulder"], 2] - j[:, J["right_shoulder"], 2], legs) < -0.3
    assert np.median(tilt(j)) < 12                            # upright, leaning a little into the walk


def test_walking_speeds(postures):
    """Slow walks take short steps, brisk ones long (speed = step length x cadence: ~0.55 m at
    0.8 m/s, ~0.7 at 1.3, ~0.85 at 1.9, heel to heel): not one walk but a spread of them."""
    j = fam(postures, "walk")
    legs = np.abs(j[:, J["left_ankle"], 2] - j[:, J["right_ankle"], 2])
    assert np.percentile(legs, 97) > 0.7 and np.percentile(legs, 99) < 1.0
    assert np.median(legs) < 0.5


@pytest.mark.parametrize("name", ["walk_turn", "walk_back", "stairs", "side_step", "dribble", "idle"])
def test_on_foot_a_foot_down(postures, name):
    j = fam(postures, name)
    lowest = lowest_ankle(j)
    assert np.all((lowest > -0.95) & (lowest < -0.7)), name
    assert np.median(tilt(j)) < 25, name


def test_walking_round_a_corner(postures):
    j = fam(postures, "walk_turn")
    walk = fam(postures, "walk")

    def twist(k):   # the shoulder line's turn from the hip line, degrees
        sh = k[:, J["left_shoulder"]] - k[:, J["right_shoulder"]]
        hp = k[:, J["left_hip"]] - k[:, J["right_hip"]]
        return np.degrees(np.arctan2(sh[:, 2], sh[:, 0]) - np.arctan2(hp[:, 2], hp[:, 0]))
    assert np.median(np.abs(twist(j))) > 2 * np.median(np.abs(twist(walk)))   # the chest leads the turn
    # the legs step off the straight line: wider apart than in a straight walk
    width = lambda k: np.abs(k[:, J["left_ankle"], 0] - k[:, J["right_ankle"], 0])
    assert np.percentile(width(j), 90) > np.percentile(width(walk), 90) + 0.05


def test_walking_backward(postures):
    j = fam(postures, "walk_back")
    arms = j[:, J["left_wrist"], 2] - j[:, J["right_wrist"], 2]
    legs = j[:, J["right_ankle"], 2] - j[:, J["left_ankle"], 2]
    assert corr(arms, legs) > 0.3
    assert np.median(tilt(j)) > 5                             # leaning a little forward
    thighs = np.concatenate([thigh_forward(j, s) for s in ("left", "right")])
    assert np.percentile(thighs, 2) > -15                     # less hip extension than walking forward


def test_side_stepping(postures):
    j = fam(postures, "side_step")
    width = np.abs(j[:, J["left_ankle"], 0] - j[:, J["right_ankle"], 0])
    along = np.abs(j[:, J["left_ankle"], 2] - j[:, J["right_ankle"], 2])
    assert np.percentile(width, 90) > 0.45 and np.median(along) < 0.15


def test_stairs(postures):
    j = fam(postures, "stairs")
    step = np.abs(y(j, "left_ankle") - y(j, "right_ankle"))
    assert np.median(step) > 0.1                              # the feet a step apart in height
    lead = np.maximum(thigh_forward(j, "left"), thigh_forward(j, "right"))
    assert np.percentile(lead, 90) > 45                       # the leading thigh lifted to the step


def test_running(postures):
    j = fam(postures, "run")
    both_up = np.minimum(y(j, "left_ankle"), y(j, "right_ankle")) > S.STANDING_ANKLE_Y + 0.06
    assert 0.1 < both_up.mean() < 0.9                     # flight phases, and stance too
    elbows = np.concatenate([angle(j[:, J[f"{s}_wrist"]] - j[:, J[f"{s}_elbow"]],
                                   j[:, J[f"{s}_elbow"]] - j[:, J[f"{s}_shoulder"]]) for s in ("left", "right")])
    assert np.median(elbows) > 65                         # arms bent and pumping
    arms = j[:, J["left_wrist"], 2] - j[:, J["right_wrist"], 2]
    legs = j[:, J["right_knee"], 2] - j[:, J["left_knee"], 2]
    assert np.corrcoef(arms, legs)[0, 1] > 0.6
    assert 5 < np.median(tilt(j)) < 20                    # leaning into the run
    knees = np.concatenate([knee_bend(j, s) for s in ("left", "right")])
    assert np.percentile(knees, 95) > 90                  # the swing leg folds
    thighs = np.concatenate([thigh_forward(j, s) for s in ("left", "right")])
    assert np.percentile(thighs, 98) > 40                 # ... and drives forward


def test_climbing(postures):
    j = fam(postures, "climb")
    top = np.maximum(y(j, "left_wrist"), y(j, "right_wrist")) - y(j, "neck")
    assert np.mean(top > 0) > 0.55                        # a hand above the head on the ladder or the bar


def test_dribbling(postures):
    j = fam(postures, "dribble")
    # the ball hand by the hip, below the shoulder, ahead of or beside the body; the trunk leans in
    hand = np.minimum(y(j, "left_wrist") - y(j, "left_shoulder"), y(j, "right_wrist") - y(j, "right_shoulder"))
    assert np.all(hand < -0.05) and np.median(hand) < -0.2
    assert np.median(tilt(j)) > 8


def test_shooting(postures):
    j = fam(postures, "shoot")
    top = np.maximum(y(j, "left_wrist"), y(j, "right_wrist")) - y(j, "neck")
    assert np.mean(top > 0) > 0.4                         # set point, release, overhead
    hands = np.linalg.norm(j[:, J["left_wrist"]] - j[:, J["right_wrist"]], axis=-1)
    assert np.mean(hands < 0.35) > 0.5                    # both hands on the ball


def test_idle_standing(postures):
    j = fam(postures, "idle")
    lowest = lowest_ankle(j)
    assert np.all((lowest > -0.95) & (lowest < -0.8))
    step = np.abs(y(j, "left_ankle") - y(j, "right_ankle"))
    assert np.all(step < 0.15) and np.mean(step < 0.08) > 0.9      # a foot lifted only for a small step
    assert np.all(tilt(j) < 30)


def test_picking_up(postures):
    j = fam(postures, "pick_up")
    floor = lowest_ankle(j)
    hand = np.minimum(y(j, "left_wrist"), y(j, "right_wrist")) - floor
    assert np.mean(hand < 0.4) > 0.25 and np.percentile(hand, 5) < 0.25  # down at the floor for a while
    assert np.all(tilt(j) < 125)                          # the trunk no further than a deep stoop
    assert np.mean(tilt(j) > 40) > 0.3


def test_sitting_on_a_chair(postures):
    j = fam(postures, "sit_chair")
    hips = np.concatenate([hip_flexion(j, s) for s in ("left", "right")])
    knees = np.concatenate([knee_bend(j, s) for s in ("left", "right")])
    assert 80 < np.median(hips) < 110 and 75 < np.median(knees) < 105
    assert np.mean((hips > 55) & (hips < 130)) > 0.85     # crossed legs and leaning forward go past 130
    assert np.mean((knees > 40) & (knees < 130)) > 0.9
    # feet on the floor of a chair 0.4-0.5 m high: ankles about half a metre below the pelvis
    lowest = np.minimum(y(j, "left_ankle"), y(j, "right_ankle"))
    assert np.all((lowest > -0.62) & (lowest < -0.4))


def test_sitting_on_the_floor(postures):
    j = fam(postures, "sit_floor")
    lowest = np.minimum(y(j, "left_ankle"), y(j, "right_ankle"))
    assert np.all(lowest > -0.35)                         # no leg hangs below the floor
    assert np.median(np.maximum(hip_flexion(j, "left"), hip_flexion(j, "right"))) > 70


def test_kneeling_on_one_knee(postures):
    j = fam(postures, "kneel_one")
    floor = j[:, :, 1].min(axis=1)
    low_knee = np.minimum(y(j, "left_knee"), y(j, "right_knee"))
    high_knee = np.maximum(y(j, "left_knee"), y(j, "right_knee"))
    assert np.all(low_knee - floor < 0.08)                # one knee on the floor
    assert np.all(high_knee - low_knee > 0.25)            # the other up, its foot planted
    assert np.all(np.abs(np.maximum(y(j, "left_ankle"), y(j, "right_ankle")) - low_knee) < 0.2)


def test_kneeling_on_both_knees(postures):
    j = fam(postures, "kneel_both")
    floor = j[:, :, 1].min(axis=1)
    for side in ("left", "right"):
        assert np.all(y(j, f"{side}_knee") - floor < 0.12)


def test_crouching(postures):
    j = fam(postures, "crouch")
    lowest = np.minimum(y(j, "left_ankle"), y(j, "right_ankle"))
    assert np.all(-lowest < 0.8)                          # the pelvis well down
    assert np.all(np.minimum(knee_bend(j, "left"), knee_bend(j, "right")) > 50)


@pytest.mark.parametrize("name", ["lie_supine", "lie_prone", "lie_side"])
def test_lying(postures, name):
    j = fam(postures, name)
    t = tilt(j)
    assert np.all(t > 40) and np.median(np.abs(90 - t)) < 12      # torso near horizontal (propped up: 40+)
    # nothing stands up off the floor: every joint within a body's thickness or a raised limb's reach
    assert np.all(j[:, :, 1].max(axis=1) - j[:, :, 1].min(axis=1) < 1.0)


def test_lying_faces(postures):
    """Supine bodies face up, prone ones down: the chest normal (shoulder line x torso) says so."""
    for name, sign in (("lie_supine", 1.0), ("lie_prone", -1.0)):
        j = fam(postures, name)
        left = j[:, J["left_shoulder"]] - j[:, J["right_shoulder"]]
        front = np.cross(left, j[:, J["neck"]] - j[:, J["pelvis"]])   # left x up = forward
        assert np.all(sign * front[:, 1] > 0), name


def test_jumping_airborne(postures):
    j = fam(postures, "jump_air")
    for side in ("left", "right"):
        assert np.all(y(j, f"{side}_ankle") > S.STANDING_ANKLE_Y + 0.04)


def test_jumping_takeoff_and_landing_bend(postures):
    for name in ("jump_takeoff", "jump_land"):
        j = fam(postures, name)
        bend = np.maximum(knee_bend(j, "left"), knee_bend(j, "right"))
        assert np.median(bend) > 25, name


def test_reaching_up(postures):
    j = fam(postures, "reach_up")
    top = np.maximum(y(j, "left_wrist"), y(j, "right_wrist")) - y(j, "neck")
    assert np.all(top > 0.35)


def test_arms_raised(postures):
    j = fam(postures, "arms_raised")
    top = np.maximum(y(j, "left_wrist"), y(j, "right_wrist"))
    shoulders = np.maximum(y(j, "left_shoulder"), y(j, "right_shoulder"))
    assert np.all(top > shoulders - 0.15)                 # (a T may droop a little)


def test_reaching_down(postures):
    j = fam(postures, "reach_down")
    hand = np.minimum(y(j, "left_wrist"), y(j, "right_wrist"))
    floor = np.minimum(y(j, "left_ankle"), y(j, "right_ankle"))
    assert np.all(hand < -0.1)                                # below the pelvis ...
    above = hand - floor                                      # ... and near the floor (short arms, long legs: higher)
    assert np.all(above < 0.6) and np.median(above) < 0.3


def test_arms_crossed(postures):
    j = fam(postures, "arms_crossed")
    assert np.all(j[:, J["left_wrist"], 0] < 0.05) and np.all(j[:, J["right_wrist"], 0] > -0.05)
    assert np.all(j[:, [J["left_wrist"], J["right_wrist"]], 2] > 0.03)       # in front of the chest


def test_hands_on_hips(postures):
    j = fam(postures, "hands_on_hips")
    near = [np.linalg.norm(j[:, J[f"{s}_wrist"]] - j[:, J[f"{s}_hip"]], axis=-1) < 0.25 for s in ("left", "right")]
    assert np.all(near[0] | near[1])
    assert np.mean(near[0] & near[1]) > 0.5
    # elbows out to the side
    for s, sign in (("left", 1.0), ("right", -1.0)):
        on = near[0 if s == "left" else 1]
        out = sign * (j[on, J[f"{s}_elbow"], 0] - j[on, J[f"{s}_shoulder"], 0])
        # (a free arm hanging by the hip counts as near it too: nearly all elbows are out)
        assert np.mean(out > -0.02) > 0.97 and np.median(out) > 0.04


def test_pointing(postures):
    j = fam(postures, "point")
    lengths = np.linalg.norm(segment_vectors(j), axis=-1)
    reach = [np.linalg.norm(j[:, J[f"{s}_wrist"]] - j[:, J[f"{s}_shoulder"]], axis=-1)
             / (lengths[:, SEGMENT_NAMES.index(f"{s}_upper_arm")] + lengths[:, SEGMENT_NAMES.index(f"{s}_lower_arm")])
             for s in ("left", "right")]
    assert np.all(np.maximum(*reach) > 0.9)               # one arm out straight


def test_carrying(postures):
    j = fam(postures, "carry_front")
    for s in ("left", "right"):
        assert np.all(j[:, J[f"{s}_wrist"], 2] > 0.15)   # both hands in front
    j = fam(postures, "carry_shoulder")
    up = np.maximum(y(j, "left_wrist") - y(j, "left_shoulder"), y(j, "right_wrist") - y(j, "right_shoulder"))
    assert np.all(up > 0.0)                               # a hand up at the shoulder


def test_arabesque(postures):
    j = fam(postures, "arabesque")
    ankles = j[:, [J["left_ankle"], J["right_ankle"]]]
    high = np.argmax(ankles[:, :, 1], axis=1)
    foot = ankles[np.arange(len(j)), high]
    stance = ankles[np.arange(len(j)), 1 - high]
    # the working foot behind (or behind to the side, in a sideways arabesque), well off the floor
    assert np.all(foot[:, 2] < -0.2) and np.all(np.hypot(foot[:, 0], foot[:, 2]) > 0.4)
    assert np.median(foot[:, 2]) < -0.5
    assert np.all(foot[:, 1] > stance[:, 1] + 0.1) and np.median(foot[:, 1]) > -0.5
    assert np.all(stance[:, 1] < -0.8)


def test_passe_and_tree_foot_at_the_other_leg(postures):
    for name in ("passe", "yoga_tree"):
        j = fam(postures, name)
        d = np.minimum(np.linalg.norm(j[:, J["left_ankle"]] - j[:, J["right_knee"]], axis=-1),
                       np.linalg.norm(j[:, J["right_ankle"]] - j[:, J["left_knee"]], axis=-1))
        assert np.all(d < 0.35), name


def test_warrior_three_is_a_t(postures):
    j = fam(postures, "yoga_warrior3")
    assert np.all(tilt(j) > 60)
    assert np.all(np.minimum(y(j, "left_ankle"), y(j, "right_ankle")) < -0.75)


@pytest.mark.parametrize("name", ["yoga_warrior1", "yoga_warrior2", "taichi_bow", "taichi_single_whip", "plie",
                                  "taichi_horse", "guard", "punch"])
def test_stances_feet_on_one_floor(postures, name):
    j = fam(postures, name)
    assert np.all(np.abs(y(j, "left_ankle") - y(j, "right_ankle")) < 0.1), name   # the back heel may lift
    assert np.median(np.maximum(knee_bend(j, "left"), knee_bend(j, "right"))) > 20, name


def test_horse_stance_is_wide(postures):
    j = fam(postures, "taichi_horse")
    assert np.all(np.abs(j[:, J["left_ankle"], 0] - j[:, J["right_ankle"], 0]) > 0.45)


# ---------------------------------------------------------------- the everyday postures of photos


def test_on_the_phone(postures):
    j = fam(postures, "phone")
    assert np.all((lowest_ankle(j) > -0.97) & (lowest_ankle(j) < -0.75))
    top = np.maximum(y(j, "left_wrist"), y(j, "right_wrist")) - y(j, "neck")
    assert 0.3 < np.mean(top > 0.05) < 0.8                  # at the ear, a selfie, a photo
    reach = np.linalg.norm(j[:, J["right_wrist"]] - j[:, J["right_shoulder"]], axis=-1)
    assert np.mean(reach > 0.45) > 0.15                     # the selfie arm out straight
    assert np.all(tilt(j) < 45)


def test_leaning(postures):
    j = fam(postures, "lean")
    assert np.all((lowest_ankle(j) > -0.97) & (lowest_ankle(j) < -0.75))
    back = j[:, J["neck"], 2] < -0.05                       # against a wall behind
    forward = tilt(j) > 25                                  # on the forearms on a railing
    assert np.mean(back) > 0.15 and np.mean(forward) > 0.15
    wrists = j[forward][:, [J["left_wrist"], J["right_wrist"]]]
    assert np.median(wrists[:, :, 2]) > 0.3 and np.median(wrists[:, :, 1]) > -0.1   # ahead, at waist height up
    side = np.abs(j[:, J["neck"], 0]) > 0.06                # a shoulder against a wall beside
    assert np.mean(side) > 0.1


def test_bent_over(postures):
    j = fam(postures, "bend_over")
    t = tilt(j)
    assert np.all(t > 15) and np.median(t) > 40
    assert np.all((lowest_ankle(j) > -0.97) & (lowest_ankle(j) < -0.7))
    hands = np.minimum(y(j, "left_wrist"), y(j, "right_wrist"))
    assert np.mean(hands < -0.3) > 0.4                      # at the knees or the toes


def test_developpe(postures):
    j = fam(postures, "developpe")
    raised = np.maximum(y(j, "left_ankle"), y(j, "right_ankle"))
    stance = np.minimum(y(j, "left_ankle"), y(j, "right_ankle"))
    assert np.all(stance < -0.75) and np.all(raised > stance + 0.1) and np.median(raised) > -0.3
    ankles = j[:, [J["left_ankle"], J["right_ankle"]]]
    high = ankles[np.arange(len(j)), np.argmax(ankles[:, :, 1], axis=1)]
    assert np.mean(np.abs(high[:, 0]) > np.abs(high[:, 2])) > 0.35    # to the side (à la seconde)
    assert np.mean(high[:, 2] > np.abs(high[:, 0])) > 0.25            # in front (devant)


def test_port_de_bras(postures):
    j = fam(postures, "port_de_bras")
    assert np.all(lowest_ankle(j) < -0.8)
    assert np.mean(j[:, J["neck"], 2] < -0.08) > 0.25       # bending back
    assert np.mean(np.abs(j[:, J["neck"], 0]) > 0.12) > 0.15   # to the side
    assert np.mean(tilt(j) > 40) > 0.1                      # forward from the hips
