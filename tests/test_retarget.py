"""core.retarget without Blender: segment and chain rotations, the torso frame, the slerp, the frames."""

import math

import numpy as np
import pytest

from core import retarget as rt
from core.body import JOINT_INDEX as J, SEGMENTS

# a rig's rest joints the way Blender's mannequin has them: Z up, facing -Y, left at +X, arms
# straight out, legs straight down
REST_ZUP = np.zeros((14, 3))
for _name, _p in {"pelvis": (0, 0, 1.0), "neck": (0, 0, 1.5),
                  "left_shoulder": (0.17, 0, 1.46), "left_elbow": (0.45, 0, 1.46), "left_wrist": (0.71, 0, 1.46),
                  "left_hip": (0.1, 0, 0.95), "left_knee": (0.1, -0.01, 0.52),
                  "left_ankle": (0.1, 0, 0.09)}.items():
    REST_ZUP[J[_name]] = _p
    if _name.startswith("left_"):
        REST_ZUP[J[_name.replace("left_", "right_")]] = (-_p[0], _p[1], _p[2])


def random_rotation(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return quaternion_matrix(w, x, y, z)


def quaternion_matrix(w, x, y, z):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def random_target(rest, rng):
    """A posture with the rest's segment lengths and girdle, every segment turned at random."""
    out = np.zeros_like(rest)
    torso = random_rotation(rng)
    out[J["pelvis"]] = rng.normal(size=3)
    for j in ("neck", "left_hip", "right_hip"):
        out[J[j]] = out[J["pelvis"]] + torso @ (rest[J[j]] - rest[J["pelvis"]])
    for j in ("left_shoulder", "right_shoulder"):
        out[J[j]] = out[J["neck"]] + torso @ (rest[J[j]] - rest[J["neck"]])
    for _, p, c in SEGMENTS[1:]:
        d = rng.normal(size=3)
        out[J[c]] = out[J[p]] + np.linalg.norm(rest[J[c]] - rest[J[p]]) * d / np.linalg.norm(d)
    return out


def assert_rotation(r, atol=1e-9):
    assert np.allclose(r.T @ r, np.eye(3), atol=atol) and np.linalg.det(r) == pytest.approx(1.0, abs=atol)


@pytest.mark.parametrize("seed", range(5))
def test_segment_rotations_reproduce_the_target_directions(seed):
    rng = np.random.default_rng(seed)
    rest = REST_ZUP @ random_rotation(rng).T          # any armature space
    target = random_target(rest, rng)
    rots = rt.segment_rotations(rest, target)
    assert set(rots) == {s for s, _, _ in SEGMENTS}
    for name, p, c in SEGMENTS:
        assert_rotation(rots[name])
        want = rt.unit(target[J[c]] - target[J[p]])
        assert np.allclose(rots[name] @ rt.unit(rest[J[c]] - rest[J[p]]), want, atol=1e-9), name
    # the torso turns as a rigid body: its lateral line follows too
    lateral = rt.torso_frame(target)[:, 0]
    assert np.allclose(rots["torso"] @ rt.torso_frame(rest)[:, 0], lateral, atol=1e-9)


@pytest.mark.parametrize("seed", range(5))
def test_torso_frame_is_orthonormal_and_upright(seed):
    rng = np.random.default_rng(seed)
    joints = random_target(REST_ZUP, rng) + rng.normal(scale=0.02, size=(14, 3))   # not rigid
    f = rt.torso_frame(joints)
    assert_rotation(f)
    assert np.allclose(f[:, 1], rt.unit(joints[J["neck"]] - joints[J["pelvis"]]))
    left = joints[J["left_shoulder"]] - joints[J["right_shoulder"]]
    assert np.dot(f[:, 0], left) > 0


def reference_slerp(axis, angle, t):
    """slerp(1, q, t) of q = (cos a/2, sin a/2 axis): (cos ta/2, sin ta/2 axis), as a matrix."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    h = t * angle / 2.0
    return quaternion_matrix(math.cos(h), *(math.sin(h) * axis))


@pytest.mark.parametrize("angle", [1e-7, 0.3, 1.5, 3.0, math.pi - 1e-9])
@pytest.mark.parametrize("seed", range(3))
def test_slerp_matches_the_quaternion_reference(angle, seed):
    axis = np.random.default_rng(seed).normal(size=3)
    r = reference_slerp(axis, angle, 1.0)
    assert np.allclose(rt.slerp_identity(r, 0.0), np.eye(3), atol=1e-9)
    assert np.allclose(rt.slerp_identity(r, 1.0), r, atol=1e-7)
    for t in (0.25, 0.5, 0.75):
        half = rt.slerp_identity(r, t)
        assert_rotation(half)
        assert np.allclose(half, reference_slerp(axis, angle, t), atol=1e-6), t
    h = rt.slerp_identity(r, 0.5)
    assert np.allclose(h @ h, r, atol=1e-6)


def test_slerp_takes_the_shortest_arc():
    axis = np.array([0.0, 0.0, 1.0])
    r = reference_slerp(axis, 1.5 * math.pi, 1.0)      # 270 degrees one way = 90 the other
    assert np.allclose(rt.slerp_identity(r, 0.5), reference_slerp(-axis, 0.5 * math.pi, 0.5), atol=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_even_chain_puts_its_end_on_the_segment(seed):
    rng = np.random.default_rng(seed)
    vectors = [np.array([0.0, 0.02, 0.1]), np.array([0, 0.0, 0.14]), np.array([0, 0.01, 0.13]),
               np.array([0, -0.01, 0.13])]                 # a bent spine
    r = random_rotation(rng)
    rigid = rt.chain_rotations(r, vectors, 'RIGID')
    assert all(np.array_equal(q, r) for q in rigid)
    even = rt.chain_rotations(r, vectors, 'EVEN')
    for q in even:
        assert_rotation(q, 1e-7)
    end = sum(q @ v for q, v in zip(even, vectors))
    assert np.allclose(rt.unit(end), rt.unit(r @ sum(vectors)), atol=1e-9)
    # spread: a moderate turn grows bone by bone
    r = rt.axis_rotation(rng.normal(size=3), 1.2)
    even = rt.chain_rotations(r, vectors, 'EVEN')
    angles = [math.acos(np.clip((np.trace(q) - 1) / 2, -1, 1)) for q in even]
    assert angles == sorted(angles) and angles[-1] - angles[0] > 0.5


RIGS = {"blender (Z up, facing -Y)": np.eye(3),
        "fbx (Y up, facing +Z)": rt.ZUP_TO_YUP,
        "lying (X up, facing -Z)": np.array([[0.0, 0, 1], [1, 0, 0], [0, 1, 0]])}


@pytest.mark.parametrize("rig", RIGS)
def test_armature_canonical_camera_round_trip(rig):
    to_arm = RIGS[rig]
    rest = REST_ZUP @ to_arm.T
    a2c = rt.armature_to_canonical(rest)
    assert_rotation(a2c)
    # the rest's left, back and up are canonical x, y, z
    f = rt.torso_frame(rest)
    assert np.allclose(a2c @ f[:, 0], [1, 0, 0], atol=0.05)
    assert np.allclose(a2c @ f[:, 1], [0, 0, 1], atol=0.05)
    # before the camera: up is up, left is image right, the rig faces the camera
    to_cam = rt.armature_to_camera(rest)
    assert np.allclose(to_cam @ f[:, 1], [0, 1, 0], atol=0.05)
    assert np.allclose(to_cam @ f[:, 0], [1, 0, 0], atol=0.05)
    assert np.allclose(to_cam @ f[:, 2], [0, 0, 1], atol=0.05)
    assert np.allclose(rt.camera_to_armature(rest) @ to_cam, np.eye(3))
    cam = random_rotation(np.random.default_rng(1))
    obj = rt.object_rotation(cam, rest)
    assert np.allclose(obj.T @ cam, rt.camera_to_armature(rest))


@pytest.mark.parametrize("seed", range(4))
def test_a_bent_limb_keeps_its_hinge(seed):
    rng = np.random.default_rng(seed)
    rest = REST_ZUP.copy()
    rest[J["left_elbow"]] += [0, -0.05, 0]                # the rig's own elbow bend
    target = random_target(rest, rng)
    rots = rt.segment_rotations(rest, target)
    for side, limb in rt.LIMBS:
        forward = rt.torso_frame(rest)[:, 2]
        h_rest = rt.rest_hinge(rest, side, limb, forward)
        a, b, c = rt.limb_joints(target, side, limb)
        h_target = rt.unit(np.cross(b - a, c - b))
        upper, lower = f"{side}_upper_{limb}", f"{side}_lower_{limb}"
        # the upper and the lower bone carry the rest hinge onto the target's bending plane
        assert np.allclose(rots[upper] @ h_rest, h_target, atol=1e-9), (side, limb)
        assert np.allclose(rots[lower] @ h_rest, h_target, atol=1e-9), (side, limb)


def test_rest_hinge_natural_bend_and_straight_limb_keeps_rest_twist():
    rest = REST_ZUP
    f = rt.torso_frame(rest)
    forward = f[:, 2]
    assert np.allclose(forward, [0, -1, 0], atol=1e-6)         # facing -Y
    # straight rest limbs: elbows bend forward, knees backward
    a = rt.unit(rest[J["left_elbow"]] - rest[J["left_shoulder"]])
    h = rt.rest_hinge(rest, "left", "arm", forward)
    assert np.dot(np.cross(h, a), forward) > 0.99                # a x ... : the forearm folds forward
    # a straight target limb: the rest twist carried by the torso
    turn = rt.axis_rotation([0, 0, 1], 0.7)
    target = rest @ turn.T
    rots = rt.segment_rotations(rest, target)
    for name in ("left_upper_arm", "right_lower_leg"):
        assert np.allclose(rots[name], turn, atol=1e-9), name


def test_bone_rotations_and_object_matrix():
    rng = np.random.default_rng(7)
    r, rest, parent_pose, parent_rest = (random_rotation(rng) for _ in range(4))
    pose, basis = rt.bone_rotations(r, rest)
    assert np.allclose(pose, r @ rest) and np.allclose(rest @ basis, pose)
    pose, basis = rt.bone_rotations(r, rest, parent_pose, parent_rest)
    assert np.allclose(parent_pose @ parent_rest.T @ rest @ basis, pose)      # Blender's bone chain
    m = rt.object_matrix(r, 2.5, [1.0, 2, 3], [0.1, -0.2, 0.3])
    assert np.allclose(m[:3, :3] @ [0.1, -0.2, 0.3] + m[:3, 3], [1, 2, 3])
    assert np.allclose(m[:3, :3], 2.5 * r) and np.array_equal(m[3], [0, 0, 0, 1])


def test_segment_lengths_are_the_rig_proportions():
    lengths = rt.segment_lengths(REST_ZUP)
    assert list(lengths) == [s for s, _, _ in SEGMENTS]
    assert lengths["torso"] == pytest.approx(0.5) and lengths["left_upper_arm"] == pytest.approx(0.28)
    assert lengths["left_lower_leg"] == pytest.approx(math.hypot(0.01, 0.43))


@pytest.mark.parametrize("seed", range(3))
def test_fit_to_markers_recovers_the_placement_and_fits_another_body_best(seed):
    rng = np.random.default_rng(seed)
    joints = rng.normal(size=(14, 3))
    s, pelvis = 180.0 + 40 * rng.random(), np.array([300.0, 320.0]) + rng.normal(size=2) * 20
    flip = np.array([1.0, -1.0])
    markers = pelvis + s * (joints[:, :2] - joints[J["pelvis"], :2]) * flip
    markers[[5, 9]] = np.nan                                # hidden joints take no part
    got_s, got_pelvis = rt.fit_to_markers(joints + [0.3, -0.2, 5.0], markers)
    assert got_s == pytest.approx(s, rel=1e-9) and np.allclose(got_pelvis, pelvis, atol=1e-9)
    # another body on the same markers: no exact fit, but no nearby placement fits better
    other = joints * rng.uniform(0.8, 1.2, size=(14, 1))
    got_s, got_pelvis = rt.fit_to_markers(other, markers)

    def cost(scale, at):
        px = at + scale * (other[:, :2] - other[J["pelvis"], :2]) * flip
        return float(np.nansum((px - markers) ** 2))
    best = cost(got_s, got_pelvis)
    assert best > 1e-6
    for ds, dp in ((1.0, (0, 0)), (-1.0, (0, 0)), (0.0, (0.5, 0)), (0.0, (0, -0.5))):
        assert cost(got_s + ds, got_pelvis + np.array(dp)) > best


def test_marker_distances_are_per_joint_and_nan_where_hidden():
    markers = np.zeros((14, 2))
    markers[3] = np.nan
    pixels = np.zeros((14, 2))
    pixels[5] = [3.0, 4.0]
    d = rt.marker_distances(pixels, markers)
    assert d[5] == 5.0 and np.isnan(d[3]) and np.count_nonzero(np.nan_to_num(d)) == 1


# ------------------------------------------------------------------ a pitched reference camera

@pytest.mark.parametrize("pitch", [-20.0, 0.0, 7.5, 40.0])
@pytest.mark.parametrize("heading", [0.0, 1.1, -2.5])
def test_a_pitched_cameras_level_frame_and_pitch(pitch, heading):
    """Blender's world (Z up): a camera heading anywhere, pitched down by `pitch`: its level frame
    has the world's up as y, and camera = level @ pitch_rotation(pitch).T, as core's frames are."""
    from core.body import pitch_rotation
    from core.retarget import camera_pitch_deg, level_camera, pitched_camera
    level = np.array([[math.cos(heading), 0.0, math.sin(heading)], [math.sin(heading), 0.0, -math.cos(heading)],
                      [0.0, 1.0, 0.0]])                      # core's (right, up, toward) in the world
    camera = pitched_camera(level, pitch)
    assert math.isclose(camera_pitch_deg(camera), pitch, abs_tol=1e-9)
    assert np.allclose(level_camera(camera), level, atol=1e-12)
    assert np.allclose(camera, level @ pitch_rotation(math.radians(pitch)).T, atol=1e-12)
    # a person upright in the world, seen by that camera, is core's pitched truth
    upright = np.array([0.0, 0.0, 1.0])
    assert np.allclose(camera.T @ upright, pitch_rotation(math.radians(pitch)) @ [0.0, 1.0, 0.0], atol=1e-12)
