"""The built-in posture library, synthesised from a small kinematic skeleton.

The paper (Sec. 4) builds its library from motion capture; the product ships a
library that is made instead: every family of postures people take and artists
pose (standing about, walking, running, stairs, sitting, lying, picking things
up, ball games, fighting, dancing, yoga, Tai Chi...) is a short function that
draws joint angles around a few key poses, or along a whole motion, and
forward kinematics turns the angles into the 14 joints of CONTRACT §1. Nothing
here is fitted to motion capture: the numbers come from anatomy texts, from the
published normative curves of gait (Winter, Perry; Novacheck for running;
McFadyen & Winter for stairs) and from how people move (the motion capture in
/work/shared/data/mocap is the yardstick the library is measured against,
never its source).

Locomotion is drawn as full cycles: a phase along the cycle, both legs coupled
half a cycle apart, the stance and swing profiles of hip and knee at a speed
(slow, normal, brisk walks; jogging to sprinting), the pelvis turning and
dropping above the legs, the chest and the arms swinging against them. Most
of the library is such everyday motion; the rarer poses have fewer postures
each.

    postures = synthesize(count=28000, seed=0)
    postures.joints        # (N, 14, 3) float64, facing +Z, pelvis at the origin
    postures.family        # (N,) family name of each posture
    postures.mirror_index  # (N,) the index of each posture's left/right mirror
    postures.FAMILIES      # the family names, in order

Every posture is within core.limits.within_limits, facing-normalised (pelvis
at the origin, facing +Z: core.body.normalise_facing, computed in exact
arithmetic by normalise() below), and comes with its mirror image
(core.body.mirror): each family draws half of its postures and mirrors them,
so a right-handed throw has its left-handed twin. Same seed, bit-identical
output, whatever else the process has allocated.

Conventions (core/body.py): Y up, the body faces +Z with its left toward +X.
Angles are in degrees wherever a person reads or writes them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .body import JOINT_INDEX as J, JOINTS, mirror
from .limits import within_limits

# ---------------------------------------------------------------- the skeleton
#
# An average adult of height H = 1.75 m. Segment lengths are joint centre to
# joint centre, from the segment-length ratios of Drillis & Contini (1966) as
# tabulated by Winter ("Biomechanics and Motor Control of Human Movement",
# Fig. 4.1): hip (greater trochanter) 0.530H, shoulder 0.818H, thigh 0.245H,
# shank 0.246H, forearm 0.146H. The skin landmarks sit outside the joint
# centres, so the widths are narrowed: the shoulder joints are about 0.38 m
# apart (biacromial breadth 0.259H = 0.45 m less the deltoids) and the hip
# joints about 0.19 m apart (hip breadth 0.191H is the outer width).
HEIGHT = 1.75
TORSO = 0.50            # pelvis -> neck: shoulder 0.818H - hip 0.530H = 0.288H
SHOULDER_HALF = 0.19    # neck -> shoulder joint, sideways
SHOULDER_DROP = 0.03    # the shoulder joints sit a little below the sternal notch
HIP_HALF = 0.095        # pelvis -> hip joint, sideways
HIP_DROP = 0.05         # the hip joints sit a little below the pelvis root
UPPER_ARM = 0.29        # shoulder -> elbow (0.186H acromion-elbow, less the acromion)
FOREARM = 0.26          # elbow -> wrist, 0.146H
THIGH = 0.43            # hip -> knee, 0.245H
SHANK = 0.43            # knee -> ankle, 0.246H

SEGMENT_LENGTHS = {
    "torso": TORSO,
    "left_upper_arm": UPPER_ARM, "right_upper_arm": UPPER_ARM,
    "left_upper_leg": THIGH, "right_upper_leg": THIGH,
    "left_lower_arm": FOREARM, "right_lower_arm": FOREARM,
    "left_lower_leg": SHANK, "right_lower_leg": SHANK,
}

# The ankle joint with both legs straight and vertical, relative to the pelvis.
STANDING_ANKLE_Y = -(HIP_DROP + THIGH + SHANK)

# Small couplings of real bodies that a chain of independent joints lacks.
GIRDLE_RISE = 0.05      # raising the arm overhead lifts the shoulder joint (scapular upward rotation) ...
GIRDLE_IN = 0.025       # ... and draws it a little toward the neck
SHRUG_RISE = 0.04       # a deliberate shrug (carrying on the shoulder)
PROTRACTION = 0.03      # reaching forward brings the shoulder forward
SPINE_HIP_COUPLING = 0.1  # lumbo-pelvic rhythm: the spine flexes by a tenth of the hips' mean flexion

JITTER_DEG = 2.0        # the variation added to every angle, so no two postures are alike
JITTER_M = 0.01         # ... and to every hand or foot target
MAX_HINGE = 155.0       # keep knees and elbows a little inside the 160 degree limit
MIN_LEFT = 0.2          # facing needs the hip and shoulder lines off the vertical (of 2.0 at most)

SIDES = ("l", "r")
SIGN = {"l": 1.0, "r": -1.0}     # +X is the body's left
NAME = {"l": "left", "r": "right"}

# ---------------------------------------------------------------- numerics
#
# Bit-identical output for a seed. numpy picks between a SIMD and a scalar
# loop for sin, cos, arctan2... by looking at where the arrays sit in memory
# (an overlap check), and the two differ in the last bit: the same call gives
# different bits depending on what was allocated before. So the transcendental
# functions run on padded copies (never next to another array), and the matrix
# products and norms are spelled out in plain multiply-and-add, whose results
# do not depend on the loop.

_PAD = 16


def _stable(ufunc):
    def call(*args):
        args = [np.asarray(a, dtype=np.float64) for a in args]
        shape = np.broadcast_shapes(*(a.shape for a in args))
        size = int(np.prod(shape))

        def padded():
            return np.zeros(size + 2 * _PAD)[_PAD:_PAD + size].reshape(shape)

        ins = []
        for a in args:
            buf = padded()
            buf[...] = a
            ins.append(buf)
        out = padded()
        ufunc(*ins, out=out)
        return out
    call.__name__ = ufunc.__name__
    return call


_sin, _cos, _exp = _stable(np.sin), _stable(np.cos), _stable(np.exp)
_arccos, _arcsin, _arctan2 = _stable(np.arccos), _stable(np.arcsin), _stable(np.arctan2)


def _dot(a, b):
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _norm(v):
    return np.sqrt(_dot(v, v))


def _mm(a, b):
    """Stacked 3x3 matrix products a @ b."""
    return (a[:, :, 0, None] * b[:, None, 0, :] + a[:, :, 1, None] * b[:, None, 1, :]
            + a[:, :, 2, None] * b[:, None, 2, :])


def _apply(r, v):
    """Stacked 3x3 matrices times vectors."""
    return r[:, :, 0] * v[:, 0, None] + r[:, :, 1] * v[:, 1, None] + r[:, :, 2] * v[:, 2, None]


def _transpose(r):
    return np.swapaxes(r, 1, 2)


def _unit(v):
    n = _norm(v)[..., None]
    return v / np.where(n > 1e-12, n, 1.0)


# ---------------------------------------------------------------- rotations


def _rx(a):
    """About +X (the body's left axis): positive tips +Y toward +Z (bends forward)."""
    c, s, z, o = _cos(a), _sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def _ry(a):
    """About +Y (up): positive turns +Z toward +X (turns to the left)."""
    c, s, z, o = _cos(a), _sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def _rz(a):
    """About +Z (forward): positive turns +X toward +Y (lifts the left side)."""
    c, s, z, o = _cos(a), _sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def _axis_angle(axis, angle):
    """Rodrigues: rotations by `angle` about unit `axis` (n, 3)."""
    c, s = _cos(angle)[:, None, None], _sin(angle)[:, None, None]
    x, y, z = axis[:, 0], axis[:, 1], axis[:, 2]
    zero = np.zeros_like(x)
    k = np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], -2)
    outer = axis[:, :, None] * axis[:, None, :]
    return c * np.eye(3) + s * k + (1.0 - c) * outer


def _swing(e, p, sign):
    """The rotation that swings a limb hanging straight down up by `e`, in the
    vertical plane at azimuth `p` (0 forward, 90 outward, 180 backward; radians).

    A swing about a horizontal axis keeps the limb's hinge where a person
    expects it: an arm raised sideways still bends its elbow forward.
    """
    axis = np.stack([-_cos(p), np.zeros_like(p), sign * _sin(p)], -1)
    return _axis_angle(axis, e)


def _flex_abd_to_swing(flex, abd, sign):
    """Flexion (forward) then abduction (outward), in radians, as the swing's (e, p)."""
    d = np.stack([sign * _sin(abd), -_cos(abd) * _cos(flex), _cos(abd) * _sin(flex)], -1)
    e = _arccos(np.clip(-d[:, 1], -1.0, 1.0))
    p = _arctan2(sign * d[:, 0], d[:, 2])
    return e, p


def _two_bone(root, target, pole, l1, l2):
    """Analytic two-bone IK: the middle joint bends toward `pole`.

    The target is pulled in to what the chain can reach, and no nearer than
    the hinge's MAX_HINGE allows: lengths stay exact, hinges stay in range.
    """
    v = target - root
    a = _unit(v)
    d_min = np.sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * _cos(np.radians(MAX_HINGE)))
    d = np.clip(_norm(v), d_min, (l1 + l2) * (1.0 - 1e-9))
    cos_b = np.clip((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d), -1.0, 1.0)
    side = pole - _dot(pole, a)[:, None] * a
    # a pole along the limb says nothing: bend forward (or, failing that, up)
    fallback = np.cross(a, np.array([1.0, 0.0, 0.0]))
    fallback = np.where(_norm(fallback)[:, None] > 1e-3, fallback, np.cross(a, np.array([0.0, 0.0, 1.0])))
    side = np.where(_norm(side)[:, None] > 1e-6, side, fallback)
    side = _unit(side)
    mid = root + l1 * (cos_b[:, None] * a + np.sqrt(1.0 - cos_b * cos_b)[:, None] * side)
    end = mid + l2 * _unit(root + d[:, None] * a - mid)
    return mid, end


# ---------------------------------------------------------------- a batch of poses

_ARM_KEYS = ("sh_e", "sh_p", "sh_r", "elbow")
_LEG_KEYS = ("hip_flex", "hip_abd", "hip_rot", "knee")
ANGLE_KEYS = (("yaw", "pitch", "roll", "spin", "spine_flex", "spine_side", "spine_twist")
              + tuple(f"{s}_{k}" for s in SIDES for k in _ARM_KEYS + _LEG_KEYS))


def _vec(n, xyz):
    return np.stack([np.broadcast_to(np.asarray(c, dtype=np.float64), (n,)) for c in xyz], -1)


class Pose:
    """Joint angles (degrees) and hand/foot targets for n postures at once.

    Root: yaw, pitch (+ tips the pelvis forward), roll (+ lifts the left hip),
    spin (about the body's long axis: rolls a lying body toward its back).
    Spine, chest relative to pelvis: spine_flex (+ forward), spine_side
    (+ toward the left), spine_twist (+ chest turns left).
    Arm {s}_sh_e / {s}_sh_p: the upper arm raised by e from hanging, in the
    plane at azimuth p (0 forward, 90 out to the side, 180 back, < 0 across the
    chest), in the chest frame; {s}_sh_r: humeral internal rotation (turns the
    elbow's bend toward the midline); {s}_elbow: flexion.
    Leg {s}_hip_flex (+ forward), {s}_hip_abd (+ outward), {s}_hip_rot
    (+ internal), {s}_knee (flexion, the shank swings back), in the pelvis frame.

    Setters take a `where` mask so one batch can mix variants; an IK target
    (arm_to / foot_at) overrides the angles of that limb where it applies.
    """

    def __init__(self, n: int):
        self.n = n
        self.a = {k: np.zeros(n) for k in ANGLE_KEYS}
        self.shrug = {s: np.zeros(n) for s in SIDES}
        self.arm_ik = {s: [] for s in SIDES}
        self.leg_ik = {s: [] for s in SIDES}

    def __getitem__(self, key):
        return self.a[key]

    def __setitem__(self, key, value):
        self.set(key, value)

    def _mask(self, where):
        return np.ones(self.n, bool) if where is None else np.broadcast_to(where, (self.n,))

    def set(self, key, value, where=None):
        value = np.broadcast_to(np.asarray(value, dtype=np.float64), (self.n,))
        self.a[key] = np.where(self._mask(where), value, self.a[key])

    def arm(self, s, e, p, r=0.0, elbow=0.0, where=None):
        for k, v in zip(_ARM_KEYS, (e, p, r, elbow)):
            self.set(f"{s}_{k}", v, where)

    def arm_fa(self, s, flex, abd, r=0.0, elbow=0.0, where=None):
        """The arm by flexion (forward, < 0 back) and abduction, like a leg."""
        e, p = _flex_abd_to_swing(np.radians(np.broadcast_to(flex, (self.n,))),
                                  np.radians(np.broadcast_to(abd, (self.n,))), 1.0)
        self.arm(s, np.degrees(e), np.degrees(p), r, elbow, where)

    def leg(self, s, flex, abd=0.0, rot=0.0, knee=0.0, where=None):
        for k, v in zip(_LEG_KEYS, (flex, abd, rot, knee)):
            self.set(f"{s}_{k}", v, where)

    def arm_to(self, s, offset, pole, anchor="neck", frame="chest", pole_frame="chest", where=None):
        """Put the wrist at anchor + offset (in `frame`), the elbow bending toward `pole`."""
        self.arm_ik[s].append((anchor, _vec(self.n, offset), frame, _vec(self.n, pole), pole_frame,
                               self._mask(where)))

    def foot_at(self, s, offset, pole, anchor="pelvis", frame="world", pole_frame="pelvis", where=None):
        """Put the ankle at anchor + offset (in `frame`), the knee bending toward `pole`."""
        self.leg_ik[s].append((anchor, _vec(self.n, offset), frame, _vec(self.n, pole), pole_frame,
                               self._mask(where)))

    # where a hip is before any variation: families need it to put the floor
    def hip(self, s):
        r = _pelvis_rotation({k: np.radians(self.a[k]) for k in ("yaw", "pitch", "roll", "spin")})
        return _apply(r, _vec(self.n, (SIGN[s] * HIP_HALF, -HIP_DROP, 0.0)))

    def floor_for(self, s, knee, foot_x, foot_z):
        """The ankle height that lets leg s reach (foot_x, ?, foot_z) with `knee` flexion."""
        hip = self.hip(s)
        k = np.radians(knee)
        reach2 = THIGH ** 2 + SHANK ** 2 + 2 * THIGH * SHANK * _cos(k)
        horiz2 = (foot_x - hip[:, 0]) ** 2 + (foot_z - hip[:, 2]) ** 2
        return hip[:, 1] - np.sqrt(np.maximum(reach2 - horiz2, 0.0025))

    def build(self, rng) -> np.ndarray:
        return _forward_kinematics(self, rng)


def _pelvis_rotation(a):
    return _mm(_mm(_mm(_ry(a["yaw"]), _rx(a["pitch"])), _rz(a["roll"])), _ry(a["spin"]))


def _forward_kinematics(P: Pose, rng) -> np.ndarray:
    n = P.n
    a = {k: np.radians(P.a[k] + rng.normal(0.0, JITTER_DEG, n)) for k in ANGLE_KEYS}
    for s in SIDES:   # the jitter must not bend a hinge the wrong way
        a[f"{s}_elbow"] = np.clip(a[f"{s}_elbow"], 0.0, np.radians(MAX_HINGE))
        a[f"{s}_knee"] = np.clip(a[f"{s}_knee"], np.radians(-5.0), np.radians(MAX_HINGE))
    eye = np.broadcast_to(np.eye(3), (n, 3, 3))
    r_pel = _pelvis_rotation(a)
    frames = {"world": eye, "heading": _ry(a["yaw"]), "pelvis": r_pel}
    pos = {"pelvis": np.zeros((n, 3))}

    def ik(specs, root, l1, l2, mid_old, end_old):
        mid, end = mid_old, end_old
        for anchor, offset, frame, pole, pole_frame, where in specs:
            offset = offset + rng.normal(0.0, JITTER_M, offset.shape)
            target = pos[anchor] + _apply(frames[frame], offset)
            m, e = _two_bone(root, target, _apply(frames[pole_frame], pole), l1, l2)
            mid = np.where(where[:, None], m, mid)
            end = np.where(where[:, None], e, end)
        return mid, end

    # legs: hips hang off the pelvis; angles first, then feet put by IK
    # (which may be anchored to an angle-driven leg, e.g. a kneeling knee)
    thighs = {}
    for s in SIDES:
        sg = SIGN[s]
        hip = _apply(r_pel, _vec(n, (sg * HIP_HALF, -HIP_DROP, 0.0)))
        e, p = _flex_abd_to_swing(a[f"{s}_hip_flex"], a[f"{s}_hip_abd"], sg)
        r_th = _mm(_mm(r_pel, _swing(e, p, sg)), _ry(-sg * a[f"{s}_hip_rot"]))
        k = a[f"{s}_knee"]
        knee = hip + THIGH * _apply(r_th, _vec(n, (0.0, -1.0, 0.0)))
        ankle = knee + SHANK * _apply(r_th, np.stack([np.zeros(n), -_cos(k), -_sin(k)], -1))
        pos[f"{NAME[s]}_hip"], pos[f"{NAME[s]}_knee"], pos[f"{NAME[s]}_ankle"] = hip, knee, ankle
    for s in SIDES:
        hip = pos[f"{NAME[s]}_hip"]
        knee, ankle = ik(P.leg_ik[s], hip, THIGH, SHANK, pos[f"{NAME[s]}_knee"], pos[f"{NAME[s]}_ankle"])
        pos[f"{NAME[s]}_knee"], pos[f"{NAME[s]}_ankle"] = knee, ankle
        thighs[s] = _apply(_transpose(r_pel), _unit(knee - hip))

    # the spine bends a little with the hips (lumbo-pelvic rhythm)
    hip_flex = 0.5 * (_arctan2(thighs["l"][:, 2], -thighs["l"][:, 1]) + _arctan2(thighs["r"][:, 2], -thighs["r"][:, 1]))
    spine_flex = a["spine_flex"] + SPINE_HIP_COUPLING * np.maximum(hip_flex, 0.0)
    r_ch = _mm(_mm(_mm(r_pel, _rx(spine_flex)), _rz(-a["spine_side"])), _ry(a["spine_twist"]))
    frames["chest"] = r_ch
    pos["neck"] = _apply(r_ch, _vec(n, (0.0, TORSO, 0.0)))

    # arms: shoulders hang off the chest and ride up with the arm
    base = {s: pos["neck"] + _apply(r_ch, _vec(n, (SIGN[s] * SHOULDER_HALF, -SHOULDER_DROP, 0.0)))
            for s in SIDES}
    for s in SIDES:
        pos[f"{NAME[s]}_shoulder"] = base[s]

    def girdle(s, e, p):
        sg = SIGN[s]
        g = np.clip((e - np.radians(60.0)) / np.radians(120.0), 0.0, 1.0)
        g = g * g * (3.0 - 2.0 * g)  # smoothstep: most of the shrug comes above the horizontal
        fwd = PROTRACTION * _sin(e) * _cos(p)
        shift = np.stack([-sg * GIRDLE_IN * g,
                          GIRDLE_RISE * g + SHRUG_RISE * np.clip(P.shrug[s], 0.0, 1.0),
                          np.where(fwd > 0, fwd, 0.3 * fwd)], -1)   # retraction (arm back) is smaller
        return base[s] + _apply(r_ch, shift)

    for s in SIDES:
        sg = SIGN[s]
        e, p, f = a[f"{s}_sh_e"], a[f"{s}_sh_p"], a[f"{s}_elbow"]
        shoulder = girdle(s, e, p)
        r_up = _mm(_mm(r_ch, _swing(e, p, sg)), _ry(-sg * a[f"{s}_sh_r"]))
        elbow = shoulder + UPPER_ARM * _apply(r_up, _vec(n, (0.0, -1.0, 0.0)))
        wrist = elbow + FOREARM * _apply(r_up, np.stack([np.zeros(n), -_cos(f), _sin(f)], -1))
        for anchor, offset, frame, pole, pole_frame, where in P.arm_ik[s]:
            offset = offset + rng.normal(0.0, JITTER_M, offset.shape)
            target = pos[anchor] + _apply(frames[frame], offset)
            local = _apply(_transpose(r_ch), target - base[s])   # where the hand goes, seen from the chest
            e_t = _arccos(np.clip(-_unit(local)[:, 1], -1.0, 1.0))
            p_t = _arctan2(sg * local[:, 0], local[:, 2])
            sh = girdle(s, e_t, p_t)
            el, wr = _two_bone(sh, target, _apply(frames[pole_frame], pole), UPPER_ARM, FOREARM)
            shoulder = np.where(where[:, None], sh, shoulder)
            elbow = np.where(where[:, None], el, elbow)
            wrist = np.where(where[:, None], wr, wrist)
        pos[f"{NAME[s]}_shoulder"], pos[f"{NAME[s]}_elbow"], pos[f"{NAME[s]}_wrist"] = shoulder, elbow, wrist

    return np.stack([pos[name] for name in JOINTS], axis=1)


# ---------------------------------------------------------------- drawing helpers

class _Draw:
    """Uniform draws for a batch: u(lo, hi) -> (n,), u.pick(w0, w1, ...) -> variant per posture."""

    def __init__(self, rng, n):
        self.rng, self.n = rng, n

    def __call__(self, lo, hi):
        return self.rng.uniform(lo, hi, self.n)

    def pick(self, *weights):
        w = np.asarray(weights, dtype=np.float64)
        return np.searchsorted(np.cumsum(w / w.sum()), self.rng.random(self.n), side="right").clip(0, len(w) - 1)

    def chance(self, p):
        return self.rng.random(self.n) < p


def _both(where, mask):
    return mask if where is None else (where & mask)


def _bump(phase, centre, width):
    """A smooth bump on the cycle [0, 1): 1 at `centre`, ~0.37 one `width` away."""
    d = (phase - centre + 0.5) % 1.0 - 0.5
    return _exp(-(d / width) ** 2)


def _keys(u, phase, times, ranges):
    """Key poses along a motion: each key's value drawn per posture, linear between keys."""
    values = np.stack([u(lo, hi) for lo, hi in ranges], -1)
    times = np.asarray(times, dtype=np.float64)
    i = np.clip(np.searchsorted(times, phase, side="right") - 1, 0, len(times) - 2)
    w = np.clip((phase - times[i]) / (times[i + 1] - times[i]), 0.0, 1.0)
    rows = np.arange(u.n)
    return values[rows, i] * (1.0 - w) + values[rows, i + 1] * w


def _stand_legs(P, u, where=None, width=(1.0, 7.0)):
    """Both feet down, knees nearly straight, the legs vertical whatever the pelvis's tilt."""
    for s in SIDES:
        P.leg(s, flex=P["pitch"] + u(-3, 5), abd=u(*width) - SIGN[s] * P["roll"],
              rot=u(-10, 15), knee=u(0, 8), where=where)


def _free_arm(P, s, u, where=None):
    """An arm doing nothing in particular: hanging, gesturing, in a pocket, behind the back."""
    sg = SIGN[s]
    k = u.pick(5, 2, 1, 1)
    P.arm(s, e=u(3, 15), p=u(40, 110), r=u(0, 40), elbow=u(5, 25), where=_both(where, k == 0))
    P.arm(s, e=u(10, 35), p=u(0, 60), r=u(0, 50), elbow=u(50, 100), where=_both(where, k == 1))
    P.arm(s, e=u(10, 20), p=u(60, 90), r=0, elbow=u(20, 40), where=_both(where, k >= 2))  # IK start
    P.arm_to(s, (sg * u(0.15, 0.19), u(-0.06, 0.0), u(0.04, 0.08)), (sg, 0.0, -0.4),
             anchor="pelvis", frame="pelvis", where=_both(where, k == 2))
    P.arm_to(s, (sg * u(0.03, 0.09), u(-0.02, 0.08), -u(0.12, 0.16)), (sg, 0.0, -0.6),
             anchor="pelvis", frame="pelvis", where=_both(where, k == 3))


# ---------------------------------------------------------------- gait
#
# Walking after the normative sagittal curves of Winter ("The Biomechanics and
# Motor Control of Human Gait", 1991) and Perry ("Gait Analysis", 1992) at a
# natural ~1.3 m/s: % of the cycle from heel strike -> the thigh's angle
# forward of the vertical (the hip's flexion, +30 at heel strike to -10 at toe
# off, less the pelvis's ~8 degrees of anterior tilt) and the knee's flexion
# (5 at heel strike, the loading-response bend of ~18, nearly straight in
# terminal stance, ~38 at toe off at 60 %, ~62 in mid swing).
_WALK_PCT = np.array([0, 5, 10, 15, 20, 30, 40, 50, 55, 60, 65, 70, 75, 80, 85, 90, 95, 100]) / 100.0
_WALK_THIGH = np.array([22, 21, 19, 16, 12, 4, -4, -11, -13, -10, -3, 6, 14, 20, 24, 25, 24, 22], dtype=float)
_WALK_KNEE = np.array([4, 10, 16, 18, 16, 9, 5, 13, 24, 38, 52, 61, 62, 55, 40, 22, 8, 4], dtype=float)
_WALK_STANCE = 0.60           # toe off in the table above
_WALK_THIGH_MEAN = 8.3        # the table's mean over the cycle

# Stair walking, after McFadyen & Winter (1988): the leading thigh lifted to
# the step above (~60 degrees, knee ~60), pulled up over it; going down, the
# leading leg reaches down nearly straight and the stance knee lowers the body
# to ~90 degrees. Stance is ~62 % of the cycle both ways.
_STAIR_PCT = np.array([0, 10, 20, 30, 40, 50, 60, 65, 70, 80, 90, 100]) / 100.0
_UP_THIGH = np.array([58, 52, 40, 27, 15, 6, 3, 10, 28, 52, 62, 58], dtype=float)
_UP_KNEE = np.array([62, 55, 40, 24, 12, 8, 15, 38, 70, 95, 85, 62], dtype=float)
_DOWN_THIGH = np.array([14, 12, 10, 9, 12, 17, 24, 28, 32, 33, 25, 14], dtype=float)
_DOWN_KNEE = np.array([8, 22, 32, 38, 50, 68, 85, 92, 95, 80, 35, 8], dtype=float)


def _rows_interp(phase, times, values, smooth=False):
    """Per-posture key frames: times and values (n, K), times rising from 0 to 1; the value at `phase`."""
    n, k = values.shape
    rows = np.arange(n)
    i = np.clip((phase[:, None] >= times).sum(1) - 1, 0, k - 2)
    t0, t1 = times[rows, i], times[rows, i + 1]
    w = np.clip((phase - t0) / np.maximum(t1 - t0, 1e-9), 0.0, 1.0)
    if smooth:
        w = w * w * (3.0 - 2.0 * w)
    return values[rows, i] * (1.0 - w) + values[rows, i + 1] * w


def _stance_warp(phase, stance, table_stance):
    """Stretch a table whose toe off is at `table_stance` to toe off at `stance`."""
    return np.where(phase < stance, table_stance * phase / stance,
                    table_stance + (1.0 - table_stance) * (phase - stance) / (1.0 - stance))


def _aim_leg(P, s, thigh, heading=0.0, out=0.0, rot=0.0, knee=0.0, where=None):
    """Leg s with its thigh `thigh` degrees forward of the vertical in the direction `heading`
    (degrees from straight ahead toward the left) and tilted `out` degrees outward across it,
    whatever the pelvis's yaw, pitch and roll: the legs of a gait swing along the direction of
    travel while the pelvis turns and tips above them. Hip rotation and knee flexion as in P.leg;
    set the pelvis first."""
    n, sg = P.n, SIGN[s]
    th, hd, al = (np.radians(np.broadcast_to(np.asarray(v, dtype=np.float64), (n,))) for v in (thigh, heading, out))
    f, o, sh, ch = _sin(th), sg * _sin(al), _sin(hd), _cos(hd)
    hx, hz = f * sh + o * ch, f * ch - o * sh
    d = np.stack([hx, -np.sqrt(np.maximum(1.0 - hx * hx - hz * hz, 0.0)), hz], -1)
    r = _pelvis_rotation({k: np.radians(P.a[k]) for k in ("yaw", "pitch", "roll", "spin")})
    local = _apply(_transpose(r), d)
    abd = np.degrees(_arcsin(np.clip(sg * local[:, 0], -1.0, 1.0)))
    flex = np.degrees(_arctan2(local[:, 2], -local[:, 1]))
    P.leg(s, flex=flex, abd=abd, rot=rot, knee=knee, where=where)


def _out_for(x, s, height=0.84):
    """The outward tilt (degrees) that puts leg s's ankle at x (m, +left) below the pelvis."""
    return np.degrees(_arctan2(SIGN[s] * x - HIP_HALF, np.broadcast_to(height, np.shape(x))))


def _walk_gait(P, u, phase, speed, where=None, lean=None, heading=None, rot=None, rough=None, crouch=0.0,
               backward=False, pelvis=1.0, bank=0.0):
    """Walking legs and pelvis at `speed` m/s; returns each thigh's angle and each leg's swing cue
    for the opposite arm (1 about this leg's heel strike, -1 half a cycle later).

    phase 0 is the right heel strike, the left leg half a cycle behind. Speed is step length times
    cadence, and both grow with it (~0.55 m at ~90 steps/min at 0.8 m/s, ~0.7 m at ~110 at 1.3,
    ~0.85 m at ~125 at 1.9): the hip's excursion widens with the step, the knee bends more in
    loading response and the cycle spends less of itself in stance (65 % slow .. 57 % brisk).
    The pelvis turns toward the leading leg (+-4 degrees at 1.3 m/s), drops on the swing side
    (+-4) and tips forward twice a cycle; the chest turns against it and sways a little over the
    stance leg.

    heading: each leg's direction of travel (degrees, toward the left); backward: the cycle run
    in reverse, as people walk backward, with shorter hip extension and softer knees; crouch:
    extra knee flexion (an athlete's low gait); bank: added to the pelvis's roll, the whole body
    leaning (negative: to the left, into a left turn); pelvis: scales its turn and drop.
    """
    n = P.n
    sf = (np.broadcast_to(speed, (n,)) - 1.3) / 0.6
    stance = _WALK_STANCE - 0.03 * sf + u(-0.02, 0.02)
    a_hip = (1.0 + 0.33 * sf) * u(0.85, 1.15)
    a_load = np.maximum(1.0 + 0.45 * sf, 0.35) * u(0.85, 1.15)
    a_swing = (1.0 + 0.07 * sf) * u(0.92, 1.06)
    mean = u(4, 11) + 0.5 * crouch
    soft = u(-2, 4)                       # some walk with straighter knees than others
    lag = u(-0.03, 0.08)                  # the arm's swing trails the leg's a little
    lean = u(-1, 6) + 2.0 * np.maximum(sf, -0.5) if lean is None else lean
    heading = {s: 0.0 for s in SIDES} if heading is None else heading
    rot = {s: u(-10, 4) for s in SIDES} if rot is None else rot
    rough = np.zeros(n, bool) if rough is None else rough
    # the pelvis and the chest
    turn_a = np.maximum(4.0 + 2.5 * sf, 1.5) * u(0.7, 1.3) * pelvis
    drop_a = np.maximum(4.0 + 1.5 * sf, 1.5) * u(0.7, 1.3) * pelvis
    c1 = _cos(2 * np.pi * phase)
    roll = -drop_a * _sin(2 * np.pi * (phase + 0.08)) * (-1.0 if backward else 1.0) + bank
    P.set("yaw", turn_a * c1, where)
    P.set("pitch", lean + 1.5 * _cos(4 * np.pi * (phase - 0.45)), where)
    P.set("roll", roll, where)
    P.set("spine_twist", -turn_a * u(1.3, 1.8) * c1 + u(-3, 3), where)
    P.set("spine_side", 1.2 * (roll - bank) + u(-2, 2), where)
    P.set("spine_flex", u(-3, 4), where)
    thigh, swing = {}, {}
    for s, off in (("r", 0.0), ("l", 0.5)):
        ph = (phase + off) % 1.0
        t = _stance_warp(1.0 - ph if backward else ph, stance, _WALK_STANCE)
        T, K = np.interp(t, _WALK_PCT, _WALK_THIGH), np.interp(t, _WALK_PCT, _WALK_KNEE)
        # the opposite arm is most forward about this leg's heel strike
        swing[s] = _cos(2 * np.pi * (t - lag))
        th = mean + a_hip * (0.8 if backward else 1.0) * (T - _WALK_THIGH_MEAN)
        kn = 4.0 + (K - 4.0) * np.where(t < 0.42, a_load, a_swing) + soft * (t < _WALK_STANCE)
        if backward:
            th = th + 3.0
            kn = kn + u(2, 10) * (t < _WALK_STANCE)
        # uneven ground: the stance knee softer, the swing foot lifted higher
        kn = kn + rough * (u(0, 6) + u(0, 15) * _bump(t, 0.72, 0.1))
        th = th + rough * u(0, 8) * _bump(t, 0.85, 0.1)
        kn = kn + crouch
        thigh[s] = th
        _aim_leg(P, s, th, heading[s], u(-4, 1), rot[s], kn, where)
    return thigh, swing


def _swing_arms(P, u, swing, amp, where=None, mean=None, elbow=None, bend=None, abd=(3, 18)):
    """Arms swinging with the opposite legs: swing[s] is leg s's (-1 back .. 1 forward). The arm
    swings mostly behind the trunk's line (Murray 1967: ~-20..+8 at a normal walk) and the elbow
    bends more on the forward swing."""
    mean = u(-9, -2) if mean is None else mean
    elbow = u(12, 30) if elbow is None else elbow
    bend = u(10, 25) if bend is None else bend
    for s, other in (("l", "r"), ("r", "l")):
        c = swing[other]
        P.arm_fa(s, flex=mean + amp * c, abd=u(*abd), r=u(0, 30), elbow=elbow + bend * 0.5 * (1.0 + c),
                 where=where)


def _walk_arm_carriage(P, u, swing, speed, where=None):
    """How people carry their arms walking: swinging, barely swinging, one hand busy (a phone, a bag,
    a pocket), or both (pockets, behind the back, folded)."""
    sf = (speed - 1.3) / 0.6
    amp = np.maximum(14.0 + 8.0 * sf, 5.0) * u(0.6, 1.4)
    k = u.pick(7, 2, 3, 1)     # swing / barely / the right hand busy / both hands busy
    _swing_arms(P, u, swing, amp, where=_both(where, k <= 2), bend=np.maximum(10.0 + 8.0 * sf, 3.0) * u(0.7, 1.4))
    _swing_arms(P, u, swing, amp * u(0.15, 0.4), where=_both(where, k == 1), bend=u(3, 10))
    busy = u.pick(2, 2, 2, 1)  # phone in front / bag in the hand / hand in the pocket / a cup in front
    r_busy = _both(where, k == 2)
    P.arm("r", e=u(20, 40), p=u(10, 40), elbow=u(70, 100), where=r_busy)      # IK start
    P.arm_to("r", (-u(0.05, 0.15), -u(0.25, 0.35), u(0.22, 0.32)), (-0.5, -1.0, 0.0), where=r_busy & (busy == 0))
    P.arm("r", e=u(8, 18), p=u(70, 100), r=u(-10, 10), elbow=u(0, 10), where=r_busy & (busy == 1))
    P.arm_to("r", (-u(0.15, 0.19), u(-0.06, 0.0), u(0.03, 0.08)), (-1.0, 0.0, -0.4),
             anchor="pelvis", frame="pelvis", where=r_busy & (busy == 2))
    P.arm_to("r", (-u(0.12, 0.22), -u(0.3, 0.4), u(0.2, 0.3)), (-1.0, -0.6, -0.2), where=r_busy & (busy == 3))
    both = _both(where, k == 3)
    style = u.pick(2, 1, 1)     # pockets / behind the back / folded
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(10, 25), p=u(40, 90), elbow=u(30, 60), where=both)     # IK start
        P.arm_to(s, (sg * u(0.15, 0.19), u(-0.06, 0.0), u(0.03, 0.08)), (sg, 0.0, -0.4),
                 anchor="pelvis", frame="pelvis", where=both & (style == 0))
        P.arm_to(s, (sg * u(0.01, 0.05), u(-0.02, 0.1), -u(0.14, 0.17)), (sg, 0.0, -0.8),
                 anchor="pelvis", frame="pelvis", where=both & (style == 1))
        P.arm_to(s, (-sg * u(0.04, 0.13), -u(0.24, 0.32), u(0.13, 0.2)), (sg, -0.8, -0.1),
                 where=both & (style == 2))


def _gait(P, u, phase, speed, where=None):
    """Walking legs and pelvis with the arms swinging (families add what the hands hold); the
    family's lean of the trunk (pitch, spine_flex, spine_side: against a load) is kept."""
    pitch, flex, side = P["pitch"].copy(), P["spine_flex"].copy(), P["spine_side"].copy()
    thigh, swing = _walk_gait(P, u, phase, speed, where=where, lean=pitch)
    P.set("spine_flex", flex, where)
    P.set("spine_side", side + 1.2 * P["roll"], where)
    amp = np.maximum(14.0 + 8.0 * (speed - 1.3) / 0.6, 5.0) * u(0.6, 1.4)
    _swing_arms(P, u, swing, amp, where=where)
    return thigh, swing


def _run_gait(P, u, phase, b, where=None, lean=None):
    """Running legs and pelvis, b from a jog (0, ~3 m/s) to a sprint (1); returns the thighs' swing.

    After Novacheck (1998): stance 40 % of the cycle jogging, ~25 % sprinting, with two flight
    phases; the thigh lands ~25 degrees forward, leaves ~10-20 behind and swings up to 40
    (jog) .. 70 (sprint); the knee lands at ~20, bends ~40 in stance, and folds to 90 .. 130 in
    the swing. The trunk leans into the run, more the faster.
    """
    n = P.n
    st = 0.40 - 0.16 * b + u(-0.03, 0.03)
    land, off, top = 22 + 8 * b + u(-4, 4), -(9 + 10 * b) + u(-4, 4), 38 + 32 * b + u(-5, 5)
    k_land, k_mid, k_off = u(12, 24), 40 + u(-6, 6), u(15, 28)
    k_top = np.minimum(88 + 40 * b + u(-10, 10), 148.0)
    lean = u(2, 7) + 6 * b if lean is None else lean
    ones, zeros = np.ones(n), np.zeros(n)
    c1 = _cos(2 * np.pi * phase)
    turn_a, drop_a = u(2, 6), u(3, 7)
    P.set("yaw", turn_a * c1, where)
    P.set("pitch", lean + 1.5 * _cos(4 * np.pi * (phase - 0.2)), where)
    roll = -drop_a * _sin(2 * np.pi * (phase + 0.05))
    P.set("roll", roll, where)
    P.set("spine_twist", -turn_a * u(1.5, 2.5) * c1 + u(-3, 3), where)
    P.set("spine_side", roll + u(-3, 3), where)
    P.set("spine_flex", u(0, 4) + 2 * b, where)
    swing = {}
    for s, ph_off in (("r", 0.0), ("l", 0.5)):
        ph = (phase + ph_off) % 1.0
        th = _rows_interp(ph, np.stack([zeros, st, 0.85 * ones, ones], -1),
                          np.stack([land, off, top, land], -1), smooth=True)
        kn = _rows_interp(ph, np.stack([zeros, 0.45 * st, st, st + 0.42 * (1 - st), 0.93 * ones, ones], -1),
                          np.stack([k_land, k_mid, k_off, k_top, k_land + 8, k_land], -1), smooth=True)
        swing[s] = (th - 0.5 * (top + off)) / (0.5 * (top - off))
        _aim_leg(P, s, th, 0.0, u(-3, 2), u(-8, 6), kn, where)
    return swing


def _run_arms(P, u, swing, b, where=None):
    """Running arms: bent ~90 degrees, pumping with the opposite legs, wider the faster."""
    amp = (25 + 20 * b) * u(0.8, 1.2)
    mean, el = u(-12, 0), u(70, 100) - 5 * b
    for s, other in (("l", "r"), ("r", "l")):
        c = swing[other]
        P.arm_fa(s, flex=mean + amp * c, abd=u(8, 20), r=u(10, 40), elbow=el + 12 * c, where=where)


def _side_gait(P, u, phase, where=None, low=None, cross=None):
    """Side-stepping to the left (the mirror steps right): the left foot steps out, the right closes
    up to it (or crosses over, in front or behind, as in a carioca). Returns the legs' lateral swing."""
    n = P.n
    low = np.zeros(n, bool) if low is None else low
    cross = np.zeros(n, bool) if cross is None else cross
    ones, zeros = np.ones(n), np.zeros(n)
    W, c = np.where(low, u(0.5, 0.8), u(0.3, 0.65)), u(0.12, 0.22)
    knee = np.where(low, u(25, 55), u(5, 20))
    P.set("pitch", np.where(low, u(10, 30), u(0, 8)), where)
    P.set("roll", u(-3, 3), where)
    P.set("spine_flex", u(-3, 6), where)
    P.set("spine_side", u(-4, 4), where)
    # ankles across the body (m, +left), relative to the moving pelvis
    close = np.where(cross, u(0.05, 0.2), -c / 2)          # where the right foot lands
    x_l = _rows_interp(phase, np.stack([zeros, 0.6 * ones, ones], -1),
                       np.stack([W / 2, c / 2 - 0.03, W / 2], -1))
    x_r = _rows_interp(phase, np.stack([zeros, 0.1 * ones, 0.45 * ones, ones], -1),
                       np.stack([-W / 2, -W / 2 - 0.03, close, -W / 2], -1))
    front = u.chance(0.5)                                   # crossing in front or behind
    thigh_r = np.where(cross, np.where(front, 1.0, -1.0) * u(10, 22) * _bump(phase, 0.45, 0.25), 0.0)
    P.set("yaw", np.where(cross, -np.where(front, 1.0, -1.0) * u(8, 20) * _bump(phase, 0.45, 0.3), u(-4, 4)),
          where)
    P.set("spine_twist", -0.8 * P["yaw"] + u(-4, 4), where)
    h = 0.86 - np.radians(knee) * 0.15
    lift_l = u(15, 35) * _bump(phase, 0.8, 0.1)
    lift_r = u(15, 35) * _bump(phase, 0.27, 0.1)
    _aim_leg(P, "l", 0.45 * knee + 0.5 * lift_l + u(-3, 3), 0.0, _out_for(x_l, "l", h), u(-15, 5),
             knee + lift_l, where)
    _aim_leg(P, "r", 0.45 * knee + 0.5 * lift_r + thigh_r, 0.0, _out_for(x_r, "r", h), u(-15, 5),
             knee + lift_r, where)
    return {"l": (x_l - W / 4) / (W / 4), "r": (x_r + W / 4) / (W / 4)}


def _athletic_stance(P, u, where=None):
    """Ready position: feet wide, knees bent, hips back, the trunk leaning forward."""
    P.set("pitch", u(10, 35), where)
    P.set("roll", u(-4, 4), where)
    P.set("yaw", u(-10, 10), where)
    P.set("spine_flex", u(0, 12), where)
    P.set("spine_side", u(-5, 5), where)
    P.set("spine_twist", u(-10, 10), where)
    half, knee = u(0.18, 0.32), u(20, 60)
    stagger = u(-0.12, 0.12)
    for s in SIDES:
        sg = SIGN[s]
        P.foot_at(s, (sg * half, P.floor_for("l", knee, half, stagger), sg * stagger + u(-0.03, 0.03)),
                  (sg * u(0.2, 0.6), 0.2, 1.0), where=where)


# ---------------------------------------------------------------- the families
#
# Each takes (rng, n) and returns n postures (n, 14, 3), in any facing. Sided
# poses are drawn one way round (usually right-handed / right leg working);
# synthesize() adds the mirror image of every posture.


def stand(rng, n):
    """Standing at ease, weight on both feet, arms at rest or busy."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(-3, 3), u(-3, 3)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-6, 8), u(-4, 4), u(-8, 8)
    _stand_legs(P, u, width=(1, 9))
    k = u.pick(5, 1, 1, 1)   # own arms / hands clasped in front / behind / looking at a phone
    for s in SIDES:
        sg = SIGN[s]
        _free_arm(P, s, u, where=k == 0)
        P.arm(s, e=u(10, 20), p=u(20, 60), where=k > 0)
        P.arm_to(s, (sg * u(0.01, 0.05), u(-0.04, 0.06), u(0.14, 0.2)), (sg, -0.3, -0.6),
                 anchor="pelvis", frame="pelvis", where=k == 1)
        P.arm_to(s, (sg * u(0.01, 0.05), u(-0.02, 0.1), -u(0.14, 0.17)), (sg, 0.0, -0.8),
                 anchor="pelvis", frame="pelvis", where=k == 2)
        P.arm_to(s, (sg * u(0.03, 0.1), -u(0.22, 0.32), u(0.24, 0.34)), (sg * 0.4, -1.0, 0.0),
                 where=k == 3)
    P.set("spine_flex", u(8, 20), where=k == 3)   # looking down at the phone
    return P.build(rng)


def contrapposto(rng, n):
    """Weight on the right leg: right hip up, left knee eased, shoulders tilted the other way."""
    u, P = _Draw(rng, n), Pose(n)
    rho = u(3, 9)
    P["roll"], P["pitch"] = -rho, u(-3, 4)
    P["spine_side"] = -(rho + u(1, 6))            # the chest tips over the standing leg
    P["spine_twist"], P["spine_flex"] = u(-10, 10), u(-5, 6)
    P.leg("r", flex=P["pitch"] + u(-3, 3), abd=-(rho + u(0, 4)), rot=u(-5, 15), knee=u(0, 5))
    P.leg("l", flex=P["pitch"] + u(3, 20), abd=u(0, 12) + 0.5 * rho, rot=-u(0, 25), knee=u(10, 30))
    k = u.pick(3, 1)    # arms at rest / a hand on the hip of the standing leg
    _free_arm(P, "l", u)
    _free_arm(P, "r", u, where=k == 0)
    P.arm("r", e=u(30, 45), p=u(90, 110), where=k == 1)
    P.arm_to("r", (-u(0.14, 0.18), u(0.04, 0.12), u(-0.03, 0.03)), (-1.0, 0.0, -0.6),
             anchor="pelvis", frame="pelvis", where=k == 1)
    return P.build(rng)


def idle(rng, n):
    """Standing about: the weight shifted onto the left leg, looking round, a small step, fidgeting."""
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(3, 3, 2)           # weight shift / looking round (feet stay, the body turns) / a small step
    P["pitch"], P["spine_flex"], P["spine_side"] = u(-3, 4), u(-5, 8), u(-4, 4)
    # weight over the left foot: the pelvis shifted left, the unloaded right hip lower, its knee easy
    shift = np.where(v == 0, u(0.03, 0.12), u(-0.03, 0.03))
    half = u(0.06, 0.16)
    P["roll"] = np.where(v == 0, u(1, 5), u(-3, 3))
    P["yaw"] = np.where(v == 1, u(5, 25), u(-5, 5))
    P["spine_twist"] = np.where(v == 1, u(10, 40), u(-8, 8))
    step = u.pick(1, 1, 1)        # the right foot forward / back / out to the side
    for s in SIDES:
        sg = SIGN[s]
        free = s == "r"
        knee = np.where(free & (v == 0), u(5, 25), u(0, 8))
        thigh = np.where((v == 2) & free, np.choose(step, [u(10, 25), -u(8, 18), u(-3, 3)]), u(-3, 4))
        x = sg * half - shift + np.where((v == 2) & free & (step == 2), -u(0.1, 0.2), 0.0)
        _aim_leg(P, s, thigh + 0.4 * knee, 0.0, _out_for(x, s), sg * P["yaw"] * u(0.5, 1.0), knee)
    k = u.pick(4, 1, 1, 1, 1)     # own arms / checking a watch / a hand at the head / hands in pockets / clasped
    for s in SIDES:
        _free_arm(P, s, u, where=k == 0)
    P.arm("l", e=u(20, 40), p=u(0, 30), r=u(40, 70), elbow=u(90, 120), where=k == 1)     # the watch
    P.arm("r", e=u(20, 40), p=u(0, 30), elbow=u(90, 120), where=k == 1)
    P.arm_to("r", (u(0.0, 0.1), -u(0.2, 0.3), u(0.25, 0.35)), (-0.5, -1.0, 0.0), where=k == 1)
    P.set("spine_flex", u(8, 18), where=k == 1)
    P.arm("r", e=u(100, 140), p=u(40, 80), elbow=u(110, 140), where=k == 2)               # scratching the head
    P.arm_to("r", (-u(0.02, 0.1), u(0.15, 0.25), u(-0.02, 0.08)), (-1.0, 0.5, 0.0), where=k == 2)
    _free_arm(P, "l", u, where=k == 2)
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(10, 25), p=u(40, 90), elbow=u(30, 60), where=k >= 3)               # IK start
        P.arm_to(s, (sg * u(0.15, 0.19), u(-0.06, 0.0), u(0.03, 0.08)), (sg, 0.0, -0.4),
                 anchor="pelvis", frame="pelvis", where=k == 3)
        P.arm_to(s, (sg * u(0.01, 0.05), u(-0.04, 0.06), u(0.14, 0.2)), (sg, -0.3, -0.6),
                 anchor="pelvis", frame="pelvis", where=k == 4)
    return P.build(rng)


def walk(rng, n):
    """A full walking cycle, slow (0.6 m/s) to brisk (2.1 m/s), on level or uneven ground, arms swinging
    or busy."""
    u, P = _Draw(rng, n), Pose(n)
    pace = u.pick(1, 2, 1)     # slow / normal / brisk
    speed = np.choose(pace, [u(0.6, 1.0), u(1.0, 1.55), u(1.55, 2.1)])
    _, swing = _walk_gait(P, u, u(0, 1), speed, rough=u.chance(0.15))
    _walk_arm_carriage(P, u, swing, speed)
    return P.build(rng)


def walk_turn(rng, n):
    """Walking round a corner to the left: a step turn (the left foot opens toward the new way) or
    a spin turn (the right leg crosses over); the chest leads the turn and the body leans into it."""
    u, P = _Draw(rng, n), Pose(n)
    speed = u(0.6, 1.6)
    spin = u.chance(0.4)
    big, small = u(20, 55), u(0, 20)
    heading = {"l": np.where(spin, small, big), "r": np.where(spin, big, small)}
    rot = {s: -SIGN[s] * heading[s] * u(0.3, 0.7) + u(-6, 4) for s in SIDES}
    _, swing = _walk_gait(P, u, u(0, 1), speed, heading=heading, rot=rot, bank=-u(0, 6) * speed)
    P["spine_twist"] = P["spine_twist"] + u(5, 30)
    _walk_arm_carriage(P, u, swing, speed)
    return P.build(rng)


def walk_back(rng, n):
    """Walking backward: the gait run in reverse, the trunk leaning a little forward, arms swinging less."""
    u, P = _Draw(rng, n), Pose(n)
    speed = u(0.5, 1.3)
    _, swing = _walk_gait(P, u, u(0, 1), speed, lean=u(3, 12), backward=True)
    k = u.pick(3, 1)
    _swing_arms(P, u, swing, u(5, 15), where=k == 0, mean=u(-5, 5))
    for s in SIDES:
        _free_arm(P, s, u, where=k == 1)
    return P.build(rng)


def side_step(rng, n):
    """Side-stepping to the left: step and close, a low defensive slide, or crossing over (carioca)."""
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(3, 2, 1)        # step-close / low slide / crossover
    swing = _side_gait(P, u, u(0, 1), low=v == 1, cross=v == 2)
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(5, 25) + 8 * swing["r" if s == "l" else "l"], p=u(50, 100), r=u(0, 30), elbow=u(10, 35),
              where=v == 0)
        P.arm(s, e=u(30, 80), p=u(40, 100), r=u(-20, 30), elbow=u(20, 70), where=v == 1)
        P.arm_fa(s, flex=u(-15, 15), abd=u(10, 40), r=u(0, 30), elbow=u(10, 50), where=v == 2)
    return P.build(rng)


def run(rng, n):
    """A full running cycle from a jog (~3 m/s) to a sprint: flight phases, arms bent and pumping."""
    u, P = _Draw(rng, n), Pose(n)
    b = np.choose(u.pick(3, 2, 1), [u(0, 0.35), u(0.35, 0.7), u(0.7, 1.0)])     # jog / run / sprint
    swing = _run_gait(P, u, u(0, 1), b)
    _run_arms(P, u, swing, b)
    return P.build(rng)


def turn(rng, n):
    """Turning on the spot: stepping round (hips lead, feet cross or open) or looking back over the shoulder."""
    u, P = _Draw(rng, n), Pose(n)
    step = u.chance(0.65)
    P["pitch"], P["roll"] = u(-2, 8), u(-6, 6)
    P["spine_twist"] = np.where(step, u(10, 40), u(25, 45))
    P["spine_flex"], P["spine_side"] = u(-3, 10), u(-6, 6)
    # stepping: the right leg stands and pivots, the left steps out or across
    P.leg("r", flex=P["pitch"] + u(0, 15), abd=u(-5, 8), rot=u(-30, 10), knee=u(5, 25), where=step)
    P.leg("l", flex=P["pitch"] + u(-20, 35), abd=u(-20, 30), rot=u(-40, 20), knee=u(10, 50), where=step)
    _stand_legs(P, u, where=~step, width=(3, 10))
    for s in SIDES:
        P.arm_fa(s, flex=u(-25, 35), abd=u(5, 35), r=u(0, 40), elbow=u(10, 70), where=step)
        _free_arm(P, s, u, where=~step)
    return P.build(rng)


def stairs(rng, n):
    """Climbing or going down stairs (or a step, a kerb): a hand on the rail or the arms swinging a little."""
    u, P = _Draw(rng, n), Pose(n)
    up = u.chance(0.5)
    phase = u(0, 1)
    P["pitch"] = np.where(up, u(5, 15), u(-2, 6))
    c1 = _cos(2 * np.pi * phase)
    turn_a = u(2, 6)
    P["yaw"] = turn_a * c1
    P["roll"] = -u(2, 6) * _sin(2 * np.pi * (phase + 0.08))
    P["spine_twist"] = -1.5 * turn_a * c1 + u(-3, 3)
    P["spine_side"], P["spine_flex"] = P["roll"] + u(-2, 2), u(-3, 8)
    swing = {}
    for s, off in (("r", 0.0), ("l", 0.5)):
        ph = (phase + off) % 1.0
        th = np.where(up, np.interp(ph, _STAIR_PCT, _UP_THIGH), np.interp(ph, _STAIR_PCT, _DOWN_THIGH))
        kn = np.where(up, np.interp(ph, _STAIR_PCT, _UP_KNEE), np.interp(ph, _STAIR_PCT, _DOWN_KNEE))
        swing[s] = np.where(up, (th - 32) / 30, (th - 21) / 12)
        _aim_leg(P, s, th * u(0.85, 1.1), 0.0, u(-4, 2), u(-10, 5), kn * u(0.9, 1.08))
    rail = u.chance(0.4)          # the right hand on the rail, the left arm swinging a little
    _swing_arms(P, u, swing, np.where(rail, u(3, 10), u(4, 14)))
    P.arm_to("r", (-u(0.3, 0.42), np.where(up, u(0.0, 0.15), u(-0.1, 0.05)), u(0.1, 0.35)), (-1.0, 0.0, -0.6),
             anchor="pelvis", frame="heading", where=rail)
    return P.build(rng)


def climb(rng, n):
    """Climbing: a ladder (hand over hand, knees up in turn), scrambling onto a ledge, or hanging from a bar."""
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(3, 2, 2)          # ladder / onto a ledge / hanging
    P["pitch"] = np.choose(v, [u(-5, 10), u(30, 60), u(-10, 10)])
    P["roll"], P["spine_twist"], P["spine_side"] = u(-4, 4), u(-8, 8), u(-5, 5)
    P["spine_flex"] = np.choose(v, [u(-5, 10), u(10, 30), u(-10, 10)])
    ladder, ledge, hang = v == 0, v == 1, v == 2
    same = u.chance(0.3)         # mostly the opposite hand and foot go up together
    # ladder: the left knee up on a higher rung, the right leg lower; the right hand high
    P.leg("l", flex=P["pitch"] + u(50, 95), abd=u(5, 20), rot=u(-10, 10), knee=u(70, 115), where=ladder)
    P.leg("r", flex=P["pitch"] + u(0, 25), abd=u(5, 15), rot=u(-10, 10), knee=u(5, 45), where=ladder)
    for s in SIDES:
        sg = SIGN[s]
        high = (s == "r") ^ same
        P.arm(s, e=u(100, 160), p=u(0, 40), elbow=u(30, 90), where=ladder)              # IK start
        P.arm_to(s, (sg * u(0.12, 0.25), np.where(high, u(0.3, 0.6), u(-0.1, 0.25)), u(0.22, 0.4)),
                 (sg, -0.5, -0.5), anchor="neck", frame="heading", pole_frame="heading", where=ladder)
        # onto a ledge: both hands on it, the left knee coming up onto it
        P.arm(s, e=u(60, 100), p=u(0, 30), elbow=u(10, 40), where=ledge)                # IK start
        P.arm_to(s, (sg * u(0.15, 0.3), u(0.0, 0.3), u(0.35, 0.55)), (sg, 0.0, -1.0), anchor="pelvis",
                 frame="heading", pole_frame="heading", where=ledge)
        # hanging: both hands on the bar, perhaps pulling up
        P.arm(s, e=u(150, 178), p=u(0, 50), r=u(-20, 20), elbow=np.where(u.chance(0.4), u(40, 120), u(0, 25)),
              where=hang)
        tuck = u.chance(0.3)
        P.leg(s, flex=P["pitch"] + np.where(tuck, u(60, 100), u(-5, 25)), abd=u(0, 12), rot=u(-10, 10),
              knee=np.where(tuck, u(60, 110), u(0, 45)), where=hang)
    P.leg("l", flex=P["pitch"] + u(70, 110) - P["pitch"] * 0.5, abd=u(5, 25), knee=u(90, 140), where=ledge)
    P.leg("r", flex=P["pitch"] - u(20, 45), abd=u(0, 10), knee=u(0, 30), where=ledge)
    return P.build(rng)


def _dribble_hand(P, u, s, where, low=None, ahead=None):
    """The hand bouncing a ball beside the foot on side s: from the top of the bounce (about the
    waist, the elbow bent) down to the end of the push (the arm nearly straight), the ball pushed
    out ahead (by up to `ahead` m) when moving forward; or low across the front (a crossover)."""
    sg = SIGN[s]
    low = np.zeros(P.n, bool) if low is None else low
    ahead = 0.35 if ahead is None else ahead
    bounce = u(0, 1)
    # from the shoulder, in the heading frame: the hand drops from 0.12-0.3 m below it to ~0.45
    drop = (1.0 - bounce) * u(0.12, 0.3) + bounce * u(0.38, 0.52)
    x = np.where(low, -sg * u(0.1, 0.35), sg * u(0.03, 0.2))
    # a speed dribble pushes the ball out ahead; a control dribble keeps it by the hip, away from a defender
    control = u.chance(0.5)
    z = np.where(low, u(0.2, 0.4), np.where(control, u(-0.15, 0.1), u(0.05, 0.15) + u(0, 1) * ahead))
    P.arm(s, e=u(20, 45), p=u(20, 70), elbow=u(40, 90), where=where)             # IK start
    # the elbow kept in by the side, pointing back: the forearm angles out to the ball
    P.arm_to(s, (x, -np.where(low, u(0.4, 0.52), drop), z), (sg * u(0.0, 0.4), -0.1, -1.0),
             anchor=f"{NAME[s]}_shoulder", frame="heading", where=where)


def dribble(rng, n):
    """Dribbling a basketball with the right hand: standing ready, walking or jogging forward, backing
    up, sliding sideways, or crossing over in front; the free arm out to shield the ball."""
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(2, 3, 2, 2, 2)     # ready stance / walk / jog / backward / sideways
    phase = u(0, 1)
    low = u.chance(0.35)          # low and protective, or a casual, upright dribble
    crouch = np.where(low, u(10, 25), u(0, 10))
    lean = np.where(low, u(12, 25), u(3, 12))
    swing = {s: np.zeros(n) for s in SIDES}
    _athletic_stance(P, u, where=v == 0)
    _, walk_swing = _walk_gait(P, u, phase, u(0.7, 1.6), where=v == 1, lean=lean, crouch=crouch)
    run_swing = _run_gait(P, u, phase, u(0, 0.3), where=v == 2, lean=lean)
    _, back_swing = _walk_gait(P, u, phase, u(0.5, 1.2), where=v == 3, lean=lean + 3, crouch=crouch,
                               backward=True)
    side_swing = _side_gait(P, u, phase, where=v == 4, low=low)
    for s in SIDES:
        swing[s] = np.choose(v, [swing[s], walk_swing[s], run_swing[s], back_swing[s], side_swing[s]])
    P["spine_flex"] = P["spine_flex"] + np.where(low, u(0, 10), u(0, 5))
    _dribble_hand(P, u, "r", None, low=u.chance(0.2), ahead=np.choose(v, [0.3, 0.5, 0.55, 0.25, 0.3]))
    k = u.pick(3, 2)   # the free arm shielding / swinging with the legs
    P.arm_fa("l", flex=u(25, 70), abd=u(15, 45), r=u(-10, 30), elbow=u(40, 100), where=k == 0)
    P.arm_fa("l", flex=u(-10, 5) + u(10, 25) * swing["r"], abd=u(8, 20), r=u(0, 30),
             elbow=u(20, 60), where=k == 1)
    return P.build(rng)


def shoot(rng, n):
    """A basketball shot and its passes: the triple-threat hold, the dip, the set point above the
    forehead, the release and follow-through (often in the air), a chest pass, an overhead catch."""
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(2, 2, 3, 3, 2, 1)  # hold / dip / set / release / chest pass / overhead
    air = u.chance(0.5) & ((v == 2) | (v == 3) | (v == 5))
    P["pitch"] = np.choose(v, [u(15, 35), u(10, 30), u(-5, 8), u(-8, 5), u(5, 20), u(-5, 5)])
    P["roll"], P["spine_side"], P["spine_twist"] = u(-4, 4), u(-5, 5), u(-10, 10)
    P["spine_flex"] = np.choose(v, [u(5, 20), u(0, 15), u(-8, 5), u(-10, 5), u(0, 15), u(-10, 5)])
    knee = np.choose(v, [u(30, 65), u(40, 85), u(10, 45), u(0, 25), u(15, 40), u(5, 35)])
    stand = ~air
    _athletic_stance(P, u, where=stand & (v <= 1))
    for s in SIDES:
        sg = SIGN[s]
        P.leg(s, flex=P["pitch"] + 0.5 * knee + u(-5, 5), abd=u(2, 8), rot=u(-10, 10), knee=knee,
              where=stand & (v >= 2))
        # in the air: the legs hang below, knees a little bent, the feet pointing down
        P.leg(s, flex=P["pitch"] + u(5, 30), abd=u(2, 10), rot=u(-10, 10), knee=u(20, 60), where=air)
    # a pass steps in with the left foot
    P.leg("l", flex=P["pitch"] + u(20, 40), abd=u(2, 8), knee=u(15, 40), where=v == 4)
    P.leg("r", flex=P["pitch"] - u(5, 20), abd=u(2, 8), knee=u(10, 30), where=v == 4)
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(30, 60), p=u(0, 40), elbow=u(70, 110))                       # IK start
        # hold: the ball at the right hip, both hands on it
        P.arm_to(s, (-u(0.1, 0.2) + sg * u(0.08, 0.12), u(0.0, 0.15), u(0.15, 0.3)), (sg * 0.6, -0.5, -1.0),
                 anchor="pelvis", frame="heading", where=v == 0)
        # dip: the ball at the chest
        P.arm_to(s, (sg * u(0.08, 0.12), -u(0.05, 0.25), u(0.25, 0.35)), (sg, -1.0, -0.2), where=v == 1)
        # chest pass: pushed out from the chest
        P.arm_to(s, (sg * u(0.08, 0.13), -u(0.1, 0.25), u(0.3, 0.55)), (sg, -0.8, -0.2), where=v == 4)
        # overhead: both hands up on the ball
        P.arm_to(s, (sg * u(0.08, 0.12), u(0.45, 0.6), u(0.05, 0.3)), (sg, 0.3, 0.0), where=v == 5)
    # set point: the ball above the forehead on the right hand, the elbow under it, the left hand at its side
    P.arm("r", e=u(100, 140), p=u(0, 40), elbow=u(90, 130), where=v == 2)
    P.arm_to("r", (-u(0.02, 0.12), u(0.28, 0.42), u(0.08, 0.25)), (-0.3, -1.0, 0.2), where=v == 2)
    P.arm("l", e=u(90, 130), p=u(30, 60), elbow=u(70, 110), where=v == 2)
    P.arm_to("l", (u(0.05, 0.14), u(0.28, 0.42), u(0.08, 0.22)), (1.0, -0.5, 0.0), where=v == 2)
    # release and follow-through: the shooting arm up and out, the guide hand off the ball
    P.arm("r", e=u(130, 165), p=u(-10, 30), r=u(20, 60), elbow=u(0, 25), where=v == 3)
    P.arm("l", e=u(100, 145), p=u(20, 60), r=u(-10, 30), elbow=u(20, 60), where=v == 3)
    return P.build(rng)


def sit_chair(rng, n):
    """Sitting on a chair: upright, leaning forward on the knees, slouched; legs crossed or not."""
    u, P = _Draw(rng, n), Pose(n)
    trunk = u.pick(4, 2, 1)          # upright / leaning forward / slouched back
    P["pitch"] = np.choose(trunk, [u(-8, 6), u(0, 10), u(-25, -12)])
    P["spine_flex"] = np.choose(trunk, [u(-8, 8), u(15, 40), u(5, 20)])
    P["spine_twist"], P["spine_side"] = u(-10, 10), u(-5, 5)
    floor = -u(0.45, 0.57)           # ankles of a seat 0.40..0.50 m high
    legs = u.pick(5, 2, 1)           # feet on the floor / left knee over right / ankles crossed out front
    for s in SIDES:
        sg = SIGN[s]
        P.leg(s, flex=u(80, 100), abd=u(0, 15), knee=u(80, 100))   # fallback, replaced below
        P.foot_at(s, (sg * u(0.06, 0.25), floor, u(0.2, 0.6)), (sg * u(0.0, 0.4), 0.4, 1.0), where=legs == 0)
        P.foot_at(s, (-sg * u(0.0, 0.04), floor + u(0.0, 0.05), u(0.5, 0.68)), (sg * 0.1, 0.4, 1.0),
                  where=legs == 2)
    P.foot_at("r", (-u(0.0, 0.15), floor, u(0.25, 0.5)), (-0.2, 0.4, 1.0), where=legs == 1)
    P.leg("l", flex=u(95, 115), abd=-u(15, 30), rot=u(-10, 10), knee=u(70, 100), where=legs == 1)
    # arms: on the thighs / on armrests / in the lap / typing / elbows on the knees
    k = np.where(trunk == 1, 4, u.pick(3, 2, 2, 1))
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(10, 30), p=u(40, 90), r=u(0, 30), elbow=u(60, 90))   # IK start
        P.arm_to(s, (-sg * u(0.0, 0.06), u(0.05, 0.1), -u(0.08, 0.2)), (sg, 0.0, -0.5),
                 anchor=f"{NAME[s]}_knee", frame="world", pole_frame="chest", where=k == 0)
        P.arm(s, e=u(5, 25), p=u(60, 110), r=u(-10, 10), elbow=u(75, 100), where=k == 1)
        P.arm_to(s, (sg * u(0.0, 0.08), -u(0.0, 0.05), u(0.18, 0.26)), (sg, -0.2, -0.4),
                 anchor="pelvis", frame="pelvis", where=k == 2)
        P.arm_to(s, (sg * u(0.1, 0.2), -u(0.25, 0.35), u(0.35, 0.45)), (sg * 0.5, -1.0, 0.0), where=k == 3)
        P.arm_to(s, (-sg * u(0.0, 0.1), u(0.02, 0.1), u(-0.05, 0.1)), (sg * 0.5, -1.0, -0.3),
                 anchor=f"{NAME[s]}_knee", frame="world", where=k == 4)
    return P.build(rng)


def sit_floor(rng, n):
    """Sitting on the floor: legs out, knees hugged, loosely cross-legged, or lounging to one side."""
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(3, 3, 3, 2)     # long sit / knees up / cross-legged / side-sit (leaning on the right hand)
    floor = -u(0.02, 0.06)     # the ankles a few cm below a pelvis 0.1 m off the floor
    P["pitch"] = np.choose(v, [u(-25, -5), u(-20, 0), u(-8, 8), u(-5, 8)])
    P["spine_flex"] = np.choose(v, [u(-5, 20), u(0, 30), u(-5, 25), u(-5, 10)])
    P["spine_side"] = np.where(v == 3, -u(5, 20), u(-5, 5))
    P["spine_twist"] = u(-10, 10)
    for s in SIDES:
        sg = SIGN[s]
        P.leg(s, flex=90 + P["pitch"], abd=8, knee=10, where=v == 0)     # IK start
        P.foot_at(s, (sg * u(0.1, 0.3), floor, u(0.72, 0.86)), (sg * 0.2, 1.0, 0.3), frame="heading",
                  pole_frame="heading", where=v == 0)
        P.foot_at(s, (sg * u(0.06, 0.2), floor, u(0.25, 0.45)), (sg * 0.1, 1.0, 0.4), where=v == 1)
        # cross-legged, loosely: ankles crossed in front, knees out and up. (core.limits measures
        # the knee about the hip line, so knees dropped to the floor, with the hips turned out
        # 90 degrees, read as bent backward past 160: tailor, lotus and butterfly are out.)
        P.leg(s, flex=70, abd=45, knee=120, where=v >= 2)      # IK start
        P.foot_at(s, (-sg * u(-0.03, 0.1), floor, u(0.3, 0.45)), (sg, u(0.3, 0.8), u(0.2, 0.6)),
                  frame="heading", where=v == 2)
    # side-sit, lounging on the right hand: left knee up, right leg out to the side. (A mermaid
    # sit, both shins folded to one side, fails core.limits' knee test in the same way.)
    P.foot_at("l", (-u(-0.05, 0.15), floor, u(0.35, 0.5)), (1.0, u(0.3, 0.8), 0.8), frame="heading", where=v == 3)
    P.foot_at("r", (-u(0.6, 0.75), floor, u(-0.35, 0.1)), (-0.5, -u(0.0, 0.5), 1.0), frame="heading",
              where=v == 3)
    # arms: propped behind / round the shins / on the knees / hands in the lap
    k = np.choose(v, [3 * u.pick(3, 0, 0, 1), 1 + u.pick(2, 1), u.pick(1, 0, 2, 2), u.pick(1, 0, 1, 1)])
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(15, 40), p=u(40, 120), r=u(0, 30), elbow=u(30, 80))   # IK start
        P.arm_to(s, (sg * u(0.15, 0.28), -u(0.08, 0.1), -u(0.15, 0.3)), (sg * 0.3, 0.0, -1.0),
                 anchor="pelvis", frame="heading", where=k == 0)
        P.arm_to(s, (-sg * u(0.02, 0.08), -u(0.08, 0.2), u(0.06, 0.12)), (sg, -0.3, -0.3),
                 anchor=f"{NAME[s]}_knee", frame="world", where=k == 1)
        P.arm_to(s, (-sg * u(0.0, 0.05), u(0.03, 0.08), u(-0.05, 0.05)), (sg, -0.5, -0.3),
                 anchor=f"{NAME[s]}_knee", frame="world", where=k == 2)
        P.arm_to(s, (sg * u(0.0, 0.06), u(-0.02, 0.05), u(0.18, 0.26)), (sg, -0.3, -0.3),
                 anchor="pelvis", frame="pelvis", where=k == 3)
    # side-sitting leans on the right hand
    P.arm_to("r", (-u(0.3, 0.45), -u(0.08, 0.1), u(-0.05, 0.15)), (-0.5, 0.0, -1.0),
             anchor="pelvis", frame="heading", where=v == 3)
    return P.build(rng)


def kneel_one(rng, n):
    """On the right knee, left foot planted in front (taking a knee, tying a shoe, proposing)."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(-5, 10), u(-4, 4)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-5, 15), u(-5, 5), u(-10, 10)
    thigh = u(-12, 15)        # the kneeling thigh's angle forward of the vertical
    P.leg("r", flex=P["pitch"] + thigh, abd=u(0, 10), rot=u(-10, 10), knee=thigh + 90 + u(1, 12))    # shin on the floor
    # the front ankle: on the floor the kneeling knee rests on (ankle ~3 cm above a knee's floor contact)
    P.leg("l", flex=90, abd=5, knee=90)
    P.foot_at("l", (u(0.12, 0.35), u(0.0, 0.05), u(0.3, 0.55)), (0.2, 0.3, 1.0), anchor="right_knee")
    k = u.pick(3, 2, 1, 1)     # arms at rest / a hand on the front knee / reaching to the front foot / offering
    _free_arm(P, "r", u, where=k != 2)
    _free_arm(P, "l", u, where=k == 0)
    P.arm("l", e=u(20, 40), p=u(20, 60), elbow=u(40, 80), where=k > 0)
    P.arm_to("l", (u(-0.05, 0.05), u(0.03, 0.08), u(-0.05, 0.05)), (1.0, -0.3, -0.3),
             anchor="left_knee", frame="world", where=k == 1)
    P.set("spine_flex", u(25, 50), where=k == 2)
    for s in SIDES:
        P.arm_to(s, (SIGN[s] * u(0.02, 0.1), u(0.04, 0.1), u(0.0, 0.12)), (SIGN[s], 0.0, -0.5),
                 anchor="left_ankle", frame="world", where=k == 2)
    P.arm_fa("l", flex=u(50, 80), abd=u(0, 20), r=u(-20, 10), elbow=u(20, 70), where=k == 3)
    return P.build(rng)


def kneel_both(rng, n):
    """Both knees down: kneeling upright, sitting back on the heels, or on hands and knees.

    Sitting on the heels (seiza) bends the knees some 165 degrees; core.limits
    allows 160 and MAX_HINGE keeps 155, so the pelvis sits a little high.
    """
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(3, 3, 2)       # upright / sitting back on the heels / all fours
    P["pitch"] = np.choose(v, [u(-5, 8), u(-5, 10), u(75, 95)])
    P["roll"] = u(-4, 4)
    P["spine_flex"] = np.choose(v, [u(-8, 10), u(-5, 15), u(-15, 10)])
    P["spine_twist"], P["spine_side"] = u(-8, 8), u(-5, 5)
    both = np.where(v == 1, u(50, 60), u(-10, 15))    # the thighs' tilt: both knees on one floor
    for s in SIDES:
        sg = SIGN[s]
        # the shins along the floor: the knee bends 90 degrees past the thigh's tilt
        thigh = both + u(-2, 2)
        knee = np.where(v == 1, thigh + 90 + u(0, 3), thigh + 90 + u(-3, 10))
        P.leg(s, flex=P["pitch"] + thigh, abd=np.where(v == 1, u(3, 12), u(2, 10)), rot=u(-10, 10), knee=knee)
        # arms: at rest / palms together / raised / hands on the thighs; on all fours, on the floor
        k = u.pick(3, 1, 1, 2)
        _free_arm(P, s, u, where=(v != 2) & (k == 0))
        P.arm(s, e=u(20, 60), p=u(20, 60), elbow=u(60, 100), where=(v == 2) | (k > 0))   # IK start
        P.arm_to(s, (sg * u(0.0, 0.02), -u(0.12, 0.25), u(0.18, 0.26)), (sg, -1.0, -0.2),
                 where=(v != 2) & (k == 1))
        P.arm(s, e=u(140, 175), p=u(10, 60), r=u(-20, 20), elbow=u(0, 30), where=(v != 2) & (k == 2))
        P.arm_to(s, (-sg * u(0.0, 0.05), u(0.04, 0.1), -u(0.08, 0.2)), (sg, 0.0, -0.5),
                 anchor=f"{NAME[s]}_knee", frame="world", where=(v != 2) & (k == 3))
        P.arm_to(s, (sg * u(0.05, 0.15), u(0.0, 0.03), u(0.35, 0.55)), (0.0, 0.0, -1.0),
                 anchor=f"{NAME[s]}_knee", frame="heading", pole_frame="heading", where=v == 2)
    return P.build(rng)


def crouch(rng, n):
    """Crouching and squatting, feet flat or on the toes, from a half squat to a deep one."""
    u, P = _Draw(rng, n), Pose(n)
    h = u(0.3, 0.75)                   # the pelvis above the ankles
    depth = (0.75 - h) / 0.45          # 0 half squat .. 1 deep
    P["pitch"] = u(5, 15) + 20 * depth
    P["spine_flex"], P["roll"], P["spine_twist"] = u(0, 20) + 10 * depth, u(-5, 5), u(-10, 10)
    heel = np.where(u.chance(0.3), u(0.03, 0.08), 0.0)   # on the toes: the ankle off the floor
    fwd = u(0.0, 0.1) + 0.15 * depth                    # the feet in front of a deep-sitting pelvis
    for s in SIDES:
        sg = SIGN[s]
        P.foot_at(s, (sg * u(0.1, 0.25), -h + heel, fwd + u(-0.05, 0.05)), (sg * u(0.2, 0.7), 0.3, 1.0))
    k = u.pick(2, 2, 1, 1)   # arms forward for balance / forearms on the knees / palms together / hanging
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(50, 90), p=u(-10, 30), r=u(0, 30), elbow=u(10, 40), where=k == 0)
        P.arm(s, e=u(20, 40), p=u(20, 50), elbow=u(60, 100), where=k > 0)      # IK start
        P.arm_to(s, (-sg * u(0.0, 0.12), u(0.0, 0.08), u(0.0, 0.15)), (sg, -0.3, -0.3),
                 anchor=f"{NAME[s]}_knee", frame="world", where=k == 1)
        P.arm_to(s, (sg * u(0.0, 0.02), -u(0.15, 0.3), u(0.25, 0.35)), (sg, -1.0, 0.0), where=k == 2)
        P.arm(s, e=u(10, 30), p=u(0, 40), r=u(0, 30), elbow=u(5, 20), where=k == 3)
    return P.build(rng)


def lie_supine(rng, n):
    """On the back: legs out or knees up, arms by the sides, out, overhead or behind the head."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["spin"] = -90 + u(-5, 5), u(-15, 15)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-5, 10), u(-8, 8), u(-8, 8)
    knees_up = u.pick(3, 2, 1)    # flat / both knees up / one knee up
    for s in SIDES:
        sg = SIGN[s]
        P.leg(s, flex=u(0, 12), abd=u(2, 20), rot=-u(0, 30), knee=u(0, 15))
        up = (knees_up == 1) | ((knees_up == 2) & (s == "l"))
        # the feet flat on the floor: ankles a little below the pelvis, toward the feet (+Z here)
        P.foot_at(s, (sg * u(0.08, 0.25), -u(0.0, 0.04), u(0.45, 0.65)), (sg * 0.2, 1.0, 0.3),
                  frame="world", pole_frame="world", where=up)
        k = u.pick(3, 2, 2, 2, 1)   # by the side / out / overhead / behind the head / up holding something
        P.arm(s, e=u(5, 30), p=u(60, 110), r=u(0, 40), elbow=u(0, 30), where=k == 0)
        P.arm(s, e=u(60, 110), p=u(70, 110), r=u(-40, 40), elbow=u(0, 60), where=k == 1)
        P.arm(s, e=u(140, 175), p=u(30, 90), r=u(-20, 20), elbow=u(0, 40), where=k == 2)
        P.arm(s, e=u(120, 150), p=u(60, 100), where=k == 3)                   # IK start
        P.arm_to(s, (sg * u(0.02, 0.08), u(0.1, 0.16), -u(0.04, 0.1)), (sg, 0.5, 0.0), where=k == 3)
        P.arm(s, e=u(70, 100), p=u(0, 30), r=u(20, 60), elbow=u(40, 100), where=k == 4)
    return P.build(rng)


def lie_prone(rng, n):
    """Face down: arms by the sides, overhead, folded under the head, or up on the elbows (sphinx)."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["spin"] = 90 + u(-5, 5), u(-15, 15)
    k = u.pick(2, 2, 3, 2)      # by the sides / overhead / under the head / sphinx
    P["spine_flex"] = np.where(k == 3, -u(18, 32), u(-12, 3))   # extension lifts the chest
    P["spine_side"], P["spine_twist"] = u(-8, 8), u(-8, 8)
    for s in SIDES:
        sg = SIGN[s]
        P.leg(s, flex=u(-4, 4), abd=u(2, 18), rot=-u(0, 30), knee=np.where(u.chance(0.35), u(30, 100), u(0, 15)))
        P.arm(s, e=u(5, 30), p=u(70, 110), r=u(-40, 0), elbow=u(0, 20), where=k == 0)
        P.arm(s, e=u(140, 175), p=u(20, 80), r=u(-20, 20), elbow=u(0, 40), where=k == 1)
        P.arm(s, e=u(120, 150), p=u(40, 90), where=k >= 2)                     # IK start
        # forearms on the floor in front of the face (chest frame: +Y headward, +Z down)
        P.arm_to(s, (-sg * u(0.0, 0.1), u(0.2, 0.3), u(0.06, 0.12)), (sg, 0.3, 0.3), where=k == 2)
        # the sphinx: elbows under the shoulders, forearms flat ahead (+Z is headward here)
        P.arm_to(s, (sg * u(-0.03, 0.05), -u(0.24, 0.3), u(0.2, 0.3)), (0.0, -1.0, -0.6),
                 anchor=f"{NAME[s]}_shoulder", frame="heading", pole_frame="heading", where=k == 3)
    return P.build(rng)


def lie_side(rng, n):
    """On the right side: fetal, recovery position, or propped on an elbow.

    Rolled 12-35 degrees toward the back or the front: lying exactly on the
    side puts both the hip and the shoulder line vertical, and CONTRACT §1's
    facing (taken from those lines on the floor plane) would be undefined.
    """
    u, P = _Draw(rng, n), Pose(n)
    P["roll"] = 90 + u(-4, 4)
    P["spin"] = np.where(u.chance(0.5), 1.0, -1.0) * u(12, 35)
    # a little lateral bend: the shoulders are broader than the hips, the chest rests higher
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-5, 25), u(3, 15), u(-10, 10)
    curl = u(0, 1)
    P.leg("r", flex=10 + 60 * curl + u(-10, 10), abd=u(0, 10), rot=u(-10, 10), knee=20 + 80 * curl + u(-10, 10))
    P.leg("l", flex=20 + 70 * curl + u(-10, 10), abd=-u(0, 25), rot=u(-10, 20), knee=20 + 80 * curl + u(-10, 20))
    # the lower arm lies on the floor: its plane turns with the roll (outward is down here)
    k = u.pick(2, 2, 1)   # lower arm forward / under the head / propped on the elbow
    P.set("spine_side", u(15, 30), where=k == 2)    # propped up: the chest off the floor
    P.arm("r", e=u(70, 100), p=P["spin"] + u(-10, 10), r=u(-20, 40), elbow=u(10, 90), where=k == 0)
    P.arm("r", e=u(150, 175), p=u(-10, 30), r=u(-20, 20), elbow=u(100, 140), where=k == 1)
    P.arm("r", e=90 - P["spine_side"] + u(-5, 5), p=90 + P["spin"], r=u(-10, 10), elbow=u(80, 110), where=k == 2)
    j = u.pick(2, 2, 1)   # upper arm along the side / in front on the floor / on the hip
    P.arm("l", e=u(5, 25), p=u(60, 110), r=u(-10, 30), elbow=u(0, 30), where=j == 0)
    P.arm("l", e=u(50, 90), p=-u(10, 40), r=u(0, 40), elbow=u(30, 90), where=j == 1)
    P.arm("l", e=u(30, 45), p=u(90, 110), where=j == 2)
    P.arm_to("l", (u(0.12, 0.18), u(0.03, 0.1), u(-0.03, 0.05)), (1.0, 0.0, -0.6),
             anchor="pelvis", frame="pelvis", where=j == 2)
    return P.build(rng)


def jump_takeoff(rng, n):
    """The jump's takeoff: the countermovement crouch (arms back) or the push-off (arms swinging up)."""
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(2, 2, 1)    # crouch / push-off / one-leg takeoff (right knee driving up)
    P["pitch"] = np.choose(v, [u(20, 40), u(5, 20), u(0, 10)])
    P["spine_flex"] = np.choose(v, [u(10, 30), u(0, 15), u(-5, 10)])
    P["roll"], P["spine_twist"] = u(-4, 4), u(-8, 8)
    h = u(0.5, 0.7)
    for s in SIDES:
        sg = SIGN[s]
        P.leg(s, flex=P["pitch"] + u(-10, 10), abd=u(2, 8), rot=u(-5, 10), knee=u(5, 30))
        P.foot_at(s, (sg * u(0.1, 0.2), -h, u(0.05, 0.2)), (sg * u(0.1, 0.4), 0.3, 1.0), where=v == 0)
        P.arm_fa(s, flex=-u(35, 60), abd=u(5, 20), r=u(0, 30), elbow=u(5, 30), where=v == 0)
        P.arm_fa(s, flex=u(90, 170), abd=u(5, 25), r=u(-10, 20), elbow=u(5, 30), where=v == 1)
    P.leg("r", flex=u(70, 100), abd=u(0, 10), knee=u(70, 110), where=v == 2)
    P.arm_fa("l", flex=u(120, 170), abd=u(5, 25), elbow=u(10, 40), where=v == 2)
    P.arm_fa("r", flex=u(-30, 10), abd=u(10, 30), elbow=u(30, 80), where=v == 2)
    return P.build(rng)


def jump_air(rng, n):
    """In the air: tuck, star jump, split leap, a jump with the knees eased, or a one-knee-up layup.

    Seen from the pelvis, a straight-legged body in the air is a standing one;
    the knees and hips are bent as a jumper's are in photographs.
    """
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(3, 2, 2, 2, 1)   # tuck / star / split leap / straight / layup
    P["pitch"] = np.choose(v, [u(0, 20), u(-5, 5), u(5, 20), u(-5, 5), u(-5, 5)])
    P["spine_flex"] = np.choose(v, [u(10, 30), u(-10, 5), u(-5, 10), u(-5, 5), u(-5, 10)])
    P["roll"], P["spine_twist"], P["spine_side"] = u(-5, 5), u(-8, 8), u(-5, 5)
    for s in SIDES:
        sg = SIGN[s]
        P.leg(s, flex=u(70, 120), abd=u(5, 20), rot=u(-20, 10), knee=u(90, 140), where=v == 0)
        P.leg(s, flex=u(0, 15) + P["pitch"], abd=u(30, 45), rot=u(-20, 0), knee=u(10, 30), where=v == 1)
        P.leg(s, flex=u(15, 35) + P["pitch"], abd=u(2, 8), rot=u(-5, 10), knee=u(45, 80), where=v == 3)
        P.arm(s, e=u(40, 90), p=u(-20, 30), r=u(20, 60), elbow=u(30, 100), where=v == 0)
        P.arm(s, e=u(130, 165), p=u(50, 85), r=u(-20, 20), elbow=u(0, 20), where=v == 1)
        P.arm(s, e=u(70, 110), p=u(40, 100), r=u(-20, 20), elbow=u(0, 30), where=v == 2)
        P.arm_fa(s, flex=u(100, 175), abd=u(0, 30), elbow=u(0, 30), where=v == 3)
    # split leap: right leg forward, left leg back (the torso leans into the leap)
    P.leg("r", flex=u(50, 90) + P["pitch"], abd=u(0, 10), knee=u(0, 30), where=v == 2)
    P.leg("l", flex=-u(10, 35) + P["pitch"], abd=u(0, 10), rot=-u(0, 20), knee=u(30, 80), where=v == 2)
    P.leg("r", flex=u(70, 100), abd=u(0, 10), knee=u(70, 110), where=v == 4)
    P.leg("l", flex=u(5, 25), abd=u(0, 8), knee=u(50, 90), where=v == 4)
    P.arm_fa("r", flex=u(140, 175), abd=u(0, 20), elbow=u(5, 40), where=v == 4)
    P.arm_fa("l", flex=u(20, 70), abd=u(10, 40), elbow=u(30, 90), where=v == 4)
    return P.build(rng)


def jump_land(rng, n):
    """Landing: legs reaching for the floor, then the absorbing crouch, arms out for balance."""
    u, P = _Draw(rng, n), Pose(n)
    crouched = u.chance(0.7)
    P["pitch"] = np.where(crouched, u(15, 35), u(0, 15))
    P["spine_flex"] = np.where(crouched, u(10, 30), u(0, 10))
    P["roll"], P["spine_twist"] = u(-5, 5), u(-8, 8)
    h = u(0.5, 0.8)
    for s in SIDES:
        sg = SIGN[s]
        P.leg(s, flex=P["pitch"] + u(10, 30), abd=u(2, 10), rot=u(-5, 10), knee=u(10, 35))
        P.foot_at(s, (sg * u(0.1, 0.22), -h, u(0.05, 0.25)), (sg * u(0.1, 0.5), 0.3, 1.0), where=crouched)
        P.arm(s, e=u(40, 110), p=u(0, 90), r=u(-20, 30), elbow=u(10, 50))
    return P.build(rng)


def reach_up(rng, n):
    """Reaching up to a high shelf: one or both arms overhead, the body stretched."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(-5, 3), u(-4, 4)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-15, 0), u(0, 12), u(-10, 10)
    _stand_legs(P, u, width=(1, 8))
    P.arm("r", e=u(150, 178), p=u(0, 70), r=u(-20, 20), elbow=u(0, 25))
    both = u.chance(0.4)
    P.arm("l", e=u(140, 178), p=u(0, 70), r=u(-20, 20), elbow=u(0, 30), where=both)
    _free_arm(P, "l", u, where=~both)
    return P.build(rng)


def reach_forward(rng, n):
    """Reaching forward for something: the arm out, the shoulder and trunk following, perhaps a step."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(0, 15), u(-4, 4)
    P["spine_flex"], P["spine_twist"], P["spine_side"] = u(5, 35), u(5, 25), u(-5, 5)
    P.arm("r", e=u(60, 115), p=u(-25, 40), r=u(-20, 40), elbow=u(0, 30))
    lunge = u.chance(0.5)
    _stand_legs(P, u, where=~lunge)
    P.leg("l", flex=P["pitch"] + u(15, 35), abd=u(2, 8), knee=u(10, 45), where=lunge)
    P.leg("r", flex=P["pitch"] - u(5, 20), abd=u(2, 8), knee=u(0, 15), where=lunge)
    k = u.pick(2, 1, 1)    # other arm at rest / back for balance / reaching too
    _free_arm(P, "l", u, where=k == 0)
    P.arm("l", e=u(20, 50), p=u(110, 170), r=u(-20, 20), elbow=u(5, 30), where=k == 1)
    P.arm("l", e=u(60, 110), p=u(-25, 40), r=u(-20, 40), elbow=u(0, 40), where=k == 2)
    return P.build(rng)


def reach_down(rng, n):
    """Reaching down to the floor: stooping from the hips, squatting to lift, a golfer's one-leg pick-up,
    or a suitcase at the side (knees bent, trunk leaning over)."""
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(3, 2, 1, 1)      # stoop / squat-lift / golfer's lift (left leg back) / sideways
    P["pitch"] = np.choose(v, [u(45, 80), u(25, 45), u(55, 80), u(15, 35)])
    P["spine_flex"] = np.choose(v, [u(20, 45), u(10, 35), u(5, 20), u(0, 20)])
    P["spine_side"] = np.where(v == 3, -u(20, 35), u(-5, 5))
    P["spine_twist"], P["roll"] = u(-10, 10), u(-4, 4)
    h = u(0.4, 0.65)
    # the floor (ankle level) below the pelvis, and the hands going for it, or for the shins
    floor = np.choose(v, [STANDING_ANKLE_Y + 0.02, -h, STANDING_ANKLE_Y + 0.02, -0.62])
    reach = floor + u(0.0, 0.3)
    for s in SIDES:
        sg = SIGN[s]
        P.leg(s, flex=P["pitch"] + u(-5, 8), abd=u(2, 10), rot=u(-10, 10), knee=u(0, 25))
        P.foot_at(s, (sg * u(0.12, 0.25), -h, u(0.1, 0.3)), (sg * u(0.2, 0.6), 0.3, 1.0), where=v == 1)
        # the hands go for the floor (pulled in to what the arms reach)
        P.arm(s, e=u(40, 90), p=u(-10, 30), elbow=u(0, 20))   # IK start
        P.arm_to(s, (sg * u(0.0, 0.2), reach, u(0.25, 0.5)), (sg * 0.5, 0.0, -1.0),
                 anchor="pelvis", frame="heading", where=v != 3)
    P.leg("l", flex=P["pitch"] - u(60, 85), abd=u(0, 10), knee=u(0, 20), where=v == 2)   # the leg rises behind
    for s in SIDES:   # sideways (a suitcase): the knees bend deep, the trunk leans over
        P.leg(s, flex=P["pitch"] + u(45, 70), abd=u(4, 14), rot=u(-10, 10), knee=u(70, 100), where=v == 3)
    P.arm_to("r", (-u(0.3, 0.45), reach, u(-0.05, 0.15)), (-0.3, 0.0, -1.0),
             anchor="pelvis", frame="heading", where=v == 3)
    _free_arm(P, "l", u, where=v == 3)
    return P.build(rng)


def pick_up(rng, n):
    """Picking something up from the floor and rising with it, as one motion (phase 0 standing, 0.5
    at the bottom, 1 up again with the object held at the waist): a stoop from the hips with soft
    knees, or a squat lift with the back kept straight; one hand or both."""
    u, P = _Draw(rng, n), Pose(n)
    t = u(0, 1)
    squat = u.chance(0.45)
    depth = _sin(np.pi * t)                    # 0 upright .. 1 at the bottom
    # stooping takes the trunk toward the horizontal over soft knees (to reach the floor it must);
    # squatting keeps the back straighter and bends the knees deep
    P["pitch"] = np.where(squat, u(0, 5) + depth * u(20, 45), u(0, 5) + depth * u(55, 80))
    P["spine_flex"] = np.where(squat, u(-3, 5) + depth * u(5, 25), u(0, 5) + depth * u(10, 28))
    P["roll"], P["spine_side"], P["spine_twist"] = u(-4, 4), u(-5, 5), u(-10, 10)
    knee = np.where(squat, u(0, 8) + depth * u(70, 110), u(0, 8) + depth * u(10, 40))
    half = u(0.08, 0.2)
    fwd = np.where(squat, u(-0.05, 0.12), u(-0.12, 0.02))     # the feet under the knees / under the hips
    floor = P.floor_for("l", knee, half, fwd)
    for s in SIDES:
        sg = SIGN[s]
        P.foot_at(s, (sg * half, floor, fwd + u(-0.03, 0.03)), (sg * u(0.1, 0.5), 0.3, 1.0))
    # the hands: down at the thighs, reaching for the floor at the bottom, then holding the
    # object at the waist on the way up
    one = u.chance(0.4)
    going_up = t > 0.5
    reach = (floor + u(0.0, 0.15)) * depth + u(-0.1, 0.0) * (1 - depth)
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(20, 60), p=u(-10, 30), elbow=u(0, 30))       # IK start
        hold = going_up & (depth < 0.6)
        P.arm_to(s, (sg * u(0.05, 0.2), reach, u(0.2, 0.45)), (sg * 0.5, 0.0, -1.0), anchor="pelvis",
                 frame="heading", where=~hold & ((s == "r") | ~one))
        P.arm_to(s, (sg * u(0.08, 0.15), u(-0.05, 0.15), u(0.25, 0.4)), (sg * 0.6, -1.0, -0.2),
                 anchor="pelvis", frame="heading", where=hold & ((s == "r") | ~one))
    _free_arm(P, "l", u, where=one)
    return P.build(rng)


def arms_raised(rng, n):
    """Arms up: straight up, a V, hands up (goal posts), a T, one-arm wave, hands clasped overhead."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(-4, 4), u(-4, 4)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-12, 5), u(-5, 5), u(-8, 8)
    _stand_legs(P, u, width=(1, 12))
    v = u.pick(2, 2, 2, 1, 2, 1)
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(160, 178), p=u(0, 40), r=u(-20, 20), elbow=u(0, 15), where=v == 0)
        P.arm(s, e=u(130, 160), p=u(40, 85), r=u(-20, 20), elbow=u(0, 20), where=v == 1)
        P.arm(s, e=u(80, 100), p=u(60, 100), r=-u(70, 100), elbow=u(75, 100), where=v == 2)
        P.arm(s, e=u(80, 100), p=u(80, 105), r=u(-20, 20), elbow=u(0, 12), where=v == 3)
        P.arm(s, e=u(150, 175), p=u(20, 50), where=v == 5)                       # IK start
        P.arm_to(s, (-sg * u(0.0, 0.04), u(0.52, 0.6), u(0.0, 0.12)), (sg, 0.3, 0.0), where=v == 5)
    P.arm("r", e=u(110, 170), p=u(20, 90), r=-u(20, 80), elbow=u(20, 80), where=v == 4)
    _free_arm(P, "l", u, where=v == 4)
    return P.build(rng)


def arms_crossed(rng, n):
    """Arms folded across the chest, each hand by the other elbow."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(-4, 3), u(-5, 5)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-10, 5), u(-5, 5), u(-8, 8)
    weight = u.chance(0.4)
    _stand_legs(P, u, where=~weight, width=(1, 10))
    P.set("roll", -u(3, 7), where=weight)         # weight on the right leg
    P.leg("r", flex=P["pitch"] + u(-3, 3), abd=-u(3, 9), knee=u(0, 5), where=weight)
    P.leg("l", flex=P["pitch"] + u(5, 20), abd=u(2, 12), rot=-u(0, 20), knee=u(10, 30), where=weight)
    top = u.chance(0.5)          # which forearm lies on top (nearer the front)
    for s in SIDES:
        sg = SIGN[s]
        depth = np.where(top == (s == "l"), u(0.17, 0.22), u(0.12, 0.16))
        P.arm(s, e=u(20, 40), p=u(0, 40), elbow=u(80, 110))      # IK start
        P.arm_to(s, (-sg * u(0.06, 0.13), -u(0.24, 0.32), depth), (sg, -0.8, -0.1))
    return P.build(rng)


def hands_on_hips(rng, n):
    """Hands on the hips, elbows out (both, or one with the other arm free)."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(-4, 4), u(-6, 6)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-10, 6), u(-6, 6), u(-8, 8)
    _stand_legs(P, u, width=(2, 14))
    one = u.chance(0.35)
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(30, 45), p=u(90, 110))        # IK start
        P.arm_to(s, (sg * u(0.14, 0.19), u(0.03, 0.12), u(-0.04, 0.04)), (sg, 0.0, -u(0.2, 0.6)),
                 anchor="pelvis", frame="pelvis", where=(s == "r") | ~one)
    _free_arm(P, "l", u, where=one)
    return P.build(rng)


def point(rng, n):
    """Pointing with the right arm: ahead, to the side, up or down; the chest turns with it."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(-3, 4), u(-4, 4)
    e, p = u(40, 130), u(-30, 90)
    P.arm("r", e=e, p=p, r=u(30, 90), elbow=u(0, 15))
    P["spine_twist"] = -0.3 * (p - 10) + u(-5, 5)
    P["spine_flex"], P["spine_side"] = u(-5, 10), u(-5, 5)
    _stand_legs(P, u, width=(1, 10))
    k = u.pick(3, 1)
    _free_arm(P, "l", u, where=k == 0)
    P.arm("l", e=u(30, 45), p=u(90, 110), where=k == 1)
    P.arm_to("l", (u(0.14, 0.18), u(0.04, 0.12), u(-0.03, 0.03)), (1.0, 0.0, -0.6),
             anchor="pelvis", frame="pelvis", where=k == 1)
    return P.build(rng)


def carry_front(rng, n):
    """Carrying a box in front with both hands, standing or walking, leaning back against the load."""
    u, P = _Draw(rng, n), Pose(n)
    walking = u.chance(0.5)
    P["pitch"], P["roll"] = u(-5, 3), u(-3, 3)
    P["spine_flex"], P["spine_side"] = u(-14, 0), u(-3, 3)
    _stand_legs(P, u, where=~walking)
    _gait(P, u, u(0, 1), u(0.6, 1.3), where=walking)
    height, depth, width = u(0.22, 0.45), u(0.26, 0.42), u(0.13, 0.24)
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(20, 40), p=u(0, 30), elbow=u(70, 100))     # IK start
        P.arm_to(s, (sg * width, -height, depth), (sg * 0.6, -1.0, -0.2))
    return P.build(rng)


def carry_shoulder(rng, n):
    """Carrying a load on the right shoulder, the right hand steadying it, the body leaning away."""
    u, P = _Draw(rng, n), Pose(n)
    walking = u.chance(0.5)
    P["pitch"], P["roll"] = u(-3, 5), u(-3, 3)
    P["spine_flex"], P["spine_side"] = u(-3, 10), u(2, 10)
    _stand_legs(P, u, where=~walking)
    _gait(P, u, u(0, 1), u(0.6, 1.3), where=walking)
    P.shrug["r"] = u(0.4, 1.0)
    P.arm("r", e=u(100, 140), p=u(30, 70), elbow=u(110, 150))   # IK start
    P.arm_to("r", (u(-0.05, 0.05), u(0.13, 0.2), u(-0.08, 0.06)), (-0.3, -0.2, 1.0), anchor="right_shoulder")
    k = u.pick(2, 1, 1)        # the left arm swinging or at rest / out for balance / helping on the load
    _free_arm(P, "l", u, where=(k == 0) & ~walking)
    P.arm("l", e=u(20, 45), p=u(70, 100), r=u(-20, 20), elbow=u(5, 30), where=k == 1)
    P.arm("l", e=u(90, 120), p=u(-20, 10), elbow=u(60, 100), where=k == 2)   # IK start
    P.arm_to("l", (u(-0.15, -0.05), u(0.04, 0.12), u(0.08, 0.16)), (1.0, -0.3, 0.3), anchor="right_shoulder",
             where=k == 2)
    return P.build(rng)


def throw(rng, n):
    """A right-handed overhand throw: wind-up, release, follow-through (phase 0 .. 1)."""
    u, P = _Draw(rng, n), Pose(n)
    t = u(0, 1)
    key = (0.0, 0.5, 1.0)
    P["spine_twist"] = _keys(u, t, key, [(-50, -30), (10, 25), (25, 40)])   # chest turned away, then through
    P["spine_flex"] = _keys(u, t, key, [(-10, 0), (10, 25), (30, 45)])
    P["spine_side"] = _keys(u, t, key, [(-12, -4), (-5, 5), (5, 15)])
    P["pitch"] = _keys(u, t, key, [(-5, 5), (0, 10), (10, 20)])
    P["roll"] = u(-5, 5)
    # the left leg strides toward the target; the right leg pushes off and comes through
    P.leg("l", flex=P["pitch"] + _keys(u, t, key, [(25, 50), (30, 45), (35, 55)]), abd=u(2, 12),
          rot=u(-10, 10), knee=_keys(u, t, key, [(15, 40), (25, 45), (25, 50)]))
    P.leg("r", flex=P["pitch"] + _keys(u, t, key, [(-10, 5), (-25, -10), (-25, -10)]), abd=u(2, 12),
          rot=u(-30, 0), knee=_keys(u, t, key, [(10, 25), (25, 50), (50, 90)]))
    # throwing arm: cocked back and up, then high, then across the body
    P.arm("r", e=_keys(u, t, key, [(80, 100), (100, 130), (50, 80)]),
          p=_keys(u, t, key, [(110, 140), (60, 90), (-40, -15)]),
          r=_keys(u, t, key, [(-100, -70), (-20, 20), (20, 50)]),
          elbow=_keys(u, t, key, [(80, 110), (15, 40), (20, 45)]))
    # glove arm: pointed at the target, then tucked in
    P.arm("l", e=_keys(u, t, key, [(70, 95), (30, 60), (15, 35)]),
          p=_keys(u, t, key, [(10, 40), (60, 100), (90, 140)]),
          r=u(0, 40), elbow=_keys(u, t, key, [(10, 35), (60, 100), (60, 100)]))
    return P.build(rng)


def kick(rng, n):
    """Right-leg kicks: front kick (chamber or extended), side kick, roundhouse, a football kick."""
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(2, 1, 1, 2)      # front / side / roundhouse / football
    P["pitch"] = np.choose(v, [u(-15, 0), u(0, 10), u(-5, 10), u(-10, 5)])
    P["roll"] = np.choose(v, [u(-4, 4), -u(10, 25), -u(5, 15), u(-5, 5)])
    P["spine_flex"] = np.choose(v, [u(-10, 5), u(-5, 10), u(-5, 10), u(-10, 10)])
    P["spine_side"] = np.choose(v, [u(-5, 5), u(15, 35), u(5, 20), u(-5, 10)])
    P["spine_twist"] = np.choose(v, [u(-8, 8), u(-10, 10), u(-20, 5), u(-10, 20)])
    # the standing (left) leg: knee soft, vertical whatever the pelvis does
    P.leg("l", flex=P["pitch"] + u(0, 12), abd=u(0, 6) - P["roll"], rot=u(-20, 10), knee=u(8, 25))
    chamber = u.chance(0.35)
    P.leg("r", flex=np.where(chamber, u(75, 100), u(60, 100)), abd=u(0, 12), rot=u(-10, 10),
          knee=np.where(chamber, u(95, 130), u(0, 20)), where=v == 0)
    P.leg("r", flex=u(0, 25), abd=np.where(chamber, u(35, 50), u(50, 75)), rot=u(0, 30),
          knee=np.where(chamber, u(100, 130), u(0, 15)), where=v == 1)
    P.leg("r", flex=u(50, 80), abd=u(30, 55), rot=u(25, 55), knee=u(20, 90), where=v == 2)
    back = u.chance(0.5)       # football: backswing or contact
    P.leg("r", flex=np.where(back, P["pitch"] - u(15, 35), u(20, 50)), abd=u(0, 10), rot=-u(0, 30),
          knee=np.where(back, u(80, 110), u(10, 40)), where=v == 3)
    # arms: a guard for the martial kicks, out for balance for the football
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(30, 60), p=u(10, 60), elbow=u(80, 120), where=v != 3)   # IK start
        P.arm_to(s, (sg * u(0.05, 0.15), u(-0.05, 0.12), u(0.15, 0.3)), (sg * 0.3, -1.0, 0.0), where=v != 3)
        P.arm(s, e=u(30, 75), p=u(40, 110), r=u(-20, 20), elbow=u(10, 50), where=v == 3)
    return P.build(rng)


def _fight_stance(P, u, front_knee=(10, 30), length=(0.45, 0.7), width=(0.2, 0.35), yaw=(-40, -20),
                  back=(0.45, 0.6), where=None):
    """Left foot forward, right foot back, hips turned toward the back foot; knees soft."""
    P.set("yaw", u(*yaw), where)
    L, W, b = u(*length), u(*width), u(*back)     # b: the share of the stance behind the pelvis
    fx, fz, bx, bz = W / 2, L * (1 - b), -W / 2, -L * b
    floor = P.floor_for("l", u(*front_knee), fx, fz)
    P.foot_at("l", (fx, floor, fz), (0.2, 0.2, 1.0), where=where)
    P.foot_at("r", (bx, floor + u(0.0, 0.04), bz), (-0.3, 0.2, 1.0), where=where)


def _guard_hand(P, s, u, where=None):
    sg = SIGN[s]
    P.arm(s, e=u(30, 60), p=u(10, 60), elbow=u(100, 140), where=where)        # IK start
    P.arm_to(s, (sg * u(0.05, 0.13), u(0.02, 0.15), u(0.15, 0.26)), (sg * 0.3, -1.0, 0.0), where=where)


def punch(rng, n):
    """Boxing: jab (left), cross (right), hook, uppercut; the other hand keeps guard."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(0, 10), u(-3, 3)
    _fight_stance(P, u)
    P["spine_flex"], P["spine_side"] = u(0, 12), u(-5, 5)
    v = u.pick(2, 2, 1, 1)      # jab / cross / left hook / right uppercut
    P["spine_twist"] = np.choose(v, [u(0, 15), u(25, 45), u(-10, 10), u(10, 30)])
    P.arm("l", e=u(78, 98), p=u(-10, 15), r=u(60, 90), elbow=u(0, 20), where=v == 0)
    P.arm("r", e=u(78, 98), p=u(-25, 0), r=u(60, 90), elbow=u(0, 15), where=v == 1)
    P.arm("l", e=u(78, 95), p=u(55, 80), r=u(-10, 20), elbow=u(80, 105), where=v == 2)
    P.arm("r", e=u(25, 50), p=u(-10, 20), r=u(-10, 20), elbow=u(80, 115), where=v == 3)
    _guard_hand(P, "r", u, where=(v == 0) | (v == 2))
    _guard_hand(P, "l", u, where=(v == 1) | (v == 3))
    return P.build(rng)


def guard(rng, n):
    """Guard stances: boxing guard, karate front stance with a low block, fencing en garde."""
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(3, 2, 1)
    box, karate, fence = v == 0, v == 1, v == 2
    P["pitch"], P["roll"] = u(0, 10), u(-3, 3)
    _fight_stance(P, u, where=box)
    # karate zenkutsu-dachi: long and low, hips nearly square; fencing: sideways, knees over the toes
    _fight_stance(P, u, front_knee=(55, 85), length=(0.8, 1.0), width=(0.25, 0.4), yaw=(-25, -5),
                  back=(0.4, 0.5), where=karate)
    _fight_stance(P, u, front_knee=(40, 70), length=(0.6, 0.85), width=(0.05, 0.15), yaw=(-80, -60),
                  back=(0.4, 0.5), where=fence)
    P["spine_flex"] = np.where(karate, u(-5, 5), u(0, 12))
    P["spine_twist"] = np.where(fence, u(-10, 5), u(-5, 15))
    P["spine_side"] = u(-5, 5)
    for s in SIDES:
        _guard_hand(P, s, u, where=box)
    # karate: the left arm sweeps down in a low block, the right fist pulled back to the hip
    P.arm("l", e=u(30, 50), p=u(20, 60), r=u(30, 70), elbow=u(0, 15), where=karate)
    P.arm("r", e=u(20, 40), p=u(120, 160), elbow=u(90, 120), where=karate)
    P.arm_to("r", (-u(0.13, 0.17), u(0.06, 0.14), u(-0.02, 0.05)), (-0.3, 0.0, -1.0),
             anchor="pelvis", frame="pelvis", where=karate)
    # fencing: sword arm forward, the back arm raised behind
    P.arm("l", e=u(55, 85), p=u(-10, 20), r=u(0, 40), elbow=u(15, 45), where=fence)
    P.arm("r", e=u(100, 130), p=u(110, 150), r=-u(40, 80), elbow=u(80, 110), where=fence)
    return P.build(rng)


def dance(rng, n):
    """Social and club dance: disco point, ballroom hold, hip-hop bounce, arms up and swaying."""
    u, P = _Draw(rng, n), Pose(n)
    v = u.pick(1, 1, 1, 1)
    P["pitch"] = np.where(v == 2, u(5, 15), u(-5, 5))
    P["roll"] = u(-10, 10)                    # the hips sway
    P["spine_side"] = -0.6 * P["roll"] + u(-8, 8)
    P["spine_flex"] = np.where(v == 2, u(10, 25), u(-10, 8))
    P["spine_twist"] = u(-20, 20)
    for s in SIDES:
        sg = SIGN[s]
        knee = np.where(v == 2, u(20, 50), u(0, 30))
        P.leg(s, flex=P["pitch"] + u(-10, 25) + 0.5 * knee, abd=u(2, 14) - sg * P["roll"], rot=u(-15, 20),
              knee=knee)
        P.arm(s, e=u(20, 70), p=u(-20, 80), r=u(0, 60), elbow=u(60, 120), where=v == 2)    # hip-hop
        P.arm(s, e=u(100, 170), p=u(10, 90), r=u(-30, 30), elbow=u(0, 50), where=v == 3)   # arms up
    # disco: right arm up on the diagonal, left hand on the hip
    P.arm("r", e=u(130, 165), p=u(30, 70), r=u(-10, 30), elbow=u(0, 15), where=v == 0)
    P.arm("l", e=u(30, 45), p=u(90, 110), where=v == 0)
    P.arm_to("l", (u(0.14, 0.18), u(0.04, 0.12), u(-0.03, 0.03)), (1.0, 0.0, -0.6),
             anchor="pelvis", frame="pelvis", where=v == 0)
    # ballroom hold: left hand up holding the partner's, right hand round the partner's back
    P.arm("l", e=u(75, 95), p=u(50, 80), r=-u(60, 90), elbow=u(80, 110), where=v == 1)
    P.arm("r", e=u(50, 75), p=u(20, 50), r=u(40, 70), elbow=u(70, 100), where=v == 1)
    return P.build(rng)


# ---- ballet

_BALLET_FEET = {  # the five positions: (left ankle x, z), (right ankle x, z), metres; heels, turned out
    1: ((0.035, 0.0), (-0.035, 0.0)),
    2: ((0.2, 0.0), (-0.2, 0.0)),
    3: ((0.02, 0.06), (-0.02, -0.02)),
    4: ((0.0, 0.22), (-0.02, -0.06)),
    5: ((-0.01, 0.07), (0.01, -0.03)),
}


def _ballet_feet(P, u, position, knee, turnout):
    """Both feet in the given positions, knees bent by `knee` over turned-out feet."""
    for side_i, s in enumerate(SIDES):
        sg = SIGN[s]
        x = np.choose(position - 1, [_BALLET_FEET[p][side_i][0] for p in range(1, 6)])
        z = np.choose(position - 1, [_BALLET_FEET[p][side_i][1] for p in range(1, 6)])
        if side_i == 0:
            floor = P.floor_for("l", knee, x, z)
        t = np.radians(turnout)
        P.foot_at(s, (x * u(0.9, 1.1), floor, z), (sg * _sin(t), 0.0, _cos(t)))


def _port_de_bras(P, s, u, arm, where=None):
    """Ballet arms: 0 bras bas, 1 first, 2 second, 3 fifth (en haut), 4 demi-seconde."""
    sg = SIGN[s]
    m = lambda i: _both(where, arm == i)
    P.arm(s, e=u(15, 40), p=u(20, 60), r=u(20, 60), elbow=u(20, 40), where=_both(where, arm != 2))  # IK start
    P.arm_to(s, (sg * u(0.05, 0.1), u(-0.02, 0.06), u(0.13, 0.19)), (sg, 0.0, 0.0),
             anchor="pelvis", frame="pelvis", where=m(0))
    P.arm_to(s, (sg * u(0.06, 0.12), -u(0.22, 0.32), u(0.3, 0.38)), (sg, -0.3, 0.0), where=m(1))
    P.arm(s, e=u(65, 85), p=u(75, 95), r=u(20, 50), elbow=u(10, 25), where=m(2))
    P.arm_to(s, (sg * u(0.05, 0.12), u(0.45, 0.52), u(0.08, 0.18)), (sg, 0.5, 0.0), where=m(3))
    P.arm(s, e=u(35, 50), p=u(60, 90), r=u(20, 50), elbow=u(10, 25), where=m(4))


def ballet_position(rng, n):
    """The five positions of the feet, legs straight, with the positions of the arms."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(-2, 2), u(-2, 2)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-6, 2), u(-3, 3), u(-6, 6)
    position = 1 + u.pick(1, 1, 1, 1, 1)
    _ballet_feet(P, u, position, u(0, 6), u(45, 75))
    # arms: both alike, or one in fifth and the other in first or second (third/fourth)
    arm_l = u.pick(2, 2, 2, 2, 1)
    arm_r = np.where(u.chance(0.6), arm_l, u.pick(0, 1, 1, 1, 0))
    _port_de_bras(P, "l", u, arm_l)
    _port_de_bras(P, "r", u, arm_r)
    return P.build(rng)


def plie(rng, n):
    """Demi and grand plié in first, second, fourth and fifth: knees open over turned-out toes."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(-3, 3), u(-2, 2)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-5, 3), u(-3, 3), u(-6, 6)
    position = np.choose(u.pick(2, 3, 1, 2), [1, 2, 4, 5])
    grand = u.chance(0.35) & (position == 2)
    knee = np.where(grand, u(85, 115), u(30, 70))
    _ballet_feet(P, u, position, knee, u(45, 70))
    arm = u.pick(1, 2, 2, 1, 1)
    _port_de_bras(P, "l", u, arm)
    _port_de_bras(P, "r", u, np.where(u.chance(0.7), arm, u.pick(0, 1, 1, 1, 0)))
    return P.build(rng)


def arabesque(rng, n):
    """Standing on the left leg, the right leg stretched behind, the body leaning forward over it.

    A dancer's leg goes to 90 degrees and more behind with the torso fairly
    upright, by tilting the pelvis and arching the back; core.limits measures
    hip extension against the pelvis->neck line and allows only 45 degrees, so
    here the torso leans forward by (leg angle - 45) and more.
    """
    u, P = _Draw(rng, n), Pose(n)
    leg = u(50, 95)                            # the working thigh's angle behind the vertical
    lean = np.maximum(leg - 42.0, 0.0) + u(3, 15)
    P["pitch"], P["spine_flex"] = 0.7 * lean, 0.3 * lean
    P["roll"], P["spine_side"], P["spine_twist"] = u(-5, 3), u(-5, 5), u(-8, 8)
    fondu = u.chance(0.25)                     # the standing knee bent (arabesque fondue)
    P.leg("l", flex=P["pitch"] + u(-3, 3), abd=u(0, 5), rot=-u(20, 45), knee=np.where(fondu, u(15, 30), u(0, 6)))
    P.leg("r", flex=P["pitch"] - leg, abd=u(0, 10), rot=-u(20, 45), knee=u(0, 8))
    # first arabesque: left arm forward, right arm to the side; second: the other way; third: both forward
    k = u.pick(2, 2, 1)
    fwd = dict(e=u(90, 125), p=u(-10, 20), r=u(20, 60), elbow=u(0, 15))
    side = dict(e=u(75, 100), p=u(90, 120), r=u(20, 50), elbow=u(0, 15))
    P.arm("l", **fwd, where=k != 1)
    P.arm("l", **side, where=k == 1)
    P.arm("r", **side, where=k == 0)
    P.arm("r", e=u(90, 125), p=u(-10, 20), r=u(20, 60), elbow=u(0, 15), where=k != 0)
    return P.build(rng)


def attitude(rng, n):
    """Attitude: the right leg raised behind (derrière) or in front (devant), the knee bent and turned out."""
    u, P = _Draw(rng, n), Pose(n)
    behind = u.chance(0.6)
    leg = u(45, 85)
    lean = np.where(behind, np.maximum(leg - 42.0, 0.0) + u(3, 12), u(-5, 5))
    P["pitch"], P["spine_flex"] = 0.7 * lean, 0.3 * lean
    P["roll"], P["spine_side"], P["spine_twist"] = u(-5, 3), u(-5, 5), u(-8, 8)
    P.leg("l", flex=P["pitch"] + u(-3, 3), abd=u(0, 5), rot=-u(20, 45), knee=u(0, 8))
    P.leg("r", flex=np.where(behind, P["pitch"] - leg, P["pitch"] + u(50, 85)), abd=u(10, 30),
          rot=-u(20, 50), knee=u(70, 105))
    # the working side's arm in fifth, the other in second
    P.arm("l", e=u(70, 95), p=u(70, 100), r=u(20, 50), elbow=u(10, 25))
    P.arm("r", e=u(150, 170), p=u(20, 50))         # IK start
    P.arm_to("r", (-u(0.05, 0.12), u(0.45, 0.52), u(0.08, 0.18)), (-1.0, 0.5, 0.0))
    return P.build(rng)


def passe(rng, n):
    """Passé (retiré): on the left leg, the right toe at the standing knee, the right knee turned out."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(-3, 3), u(-3, 3)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-6, 3), u(-4, 4), u(-6, 6)
    P.leg("l", flex=P["pitch"] + u(-3, 3), abd=u(0, 4) - P["roll"], rot=-u(20, 45), knee=u(0, 6))
    t = np.radians(u(35, 65))                  # turnout of the working knee
    P.leg("r", flex=60, abd=40, knee=120)      # IK start
    P.foot_at("r", (-u(0.03, 0.08), u(-0.02, 0.06), u(0.04, 0.1)), (-_sin(t), 0.2, _cos(t)),
              anchor="left_knee")
    arm = u.pick(1, 1, 2, 1)
    _port_de_bras(P, "l", u, arm)
    _port_de_bras(P, "r", u, np.where(u.chance(0.7), arm, u.pick(0, 1, 1, 1, 0)))
    return P.build(rng)


# ---- yoga

def _prayer(P, s, u, overhead, where=None):
    """Palms together in front of the chest, or above the head."""
    sg = SIGN[s]
    P.arm(s, e=u(30, 60), p=u(10, 40), elbow=u(90, 130), where=where)      # IK start
    P.arm_to(s, (sg * u(0.01, 0.03), -u(0.12, 0.22), u(0.2, 0.26)), (sg, -1.0, -0.2),
             where=_both(where, ~overhead))
    P.arm_to(s, (sg * u(0.01, 0.04), u(0.5, 0.58), u(0.0, 0.08)), (sg, 0.3, 0.0), where=_both(where, overhead))


def yoga_tree(rng, n):
    """Tree: on the left leg, the right sole on the inner thigh or calf, knee wide; palms together."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(-3, 4), u(-4, 2)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-6, 4), u(-4, 4), u(-6, 6)
    P.leg("l", flex=P["pitch"] + u(-3, 3), abd=u(0, 4) - P["roll"], rot=u(-15, 5), knee=u(0, 6))
    high = u.chance(0.7)
    P.leg("r", flex=40, abd=50, knee=130)      # IK start
    t = np.radians(u(40, 70))
    P.foot_at("r", (-u(0.04, 0.08), np.where(high, u(0.08, 0.25), -u(0.1, 0.2)), u(-0.01, 0.05)),
              (-_sin(t), 0.2, _cos(t)), anchor="left_knee")
    arms = u.pick(2, 2, 1)       # prayer at the chest / palms together overhead / arms open in a V
    for s in SIDES:
        _prayer(P, s, u, overhead=arms == 1, where=arms < 2)
        P.arm(s, e=u(130, 165), p=u(40, 80), r=u(-20, 20), elbow=u(0, 15), where=arms == 2)
    return P.build(rng)


def _lunge(P, u, knee, back_knee, front, width, yaw=(0.0, 0.0)):
    """Left foot `front` m ahead with `knee` bent, the right leg long behind with `back_knee`
    bent: the back foot goes where that leg reaches the same floor. Feet along +Z (the mat)."""
    P["yaw"] = u(*yaw)
    W = u(*width)
    fx, fz = W / 2, u(*front)
    floor = P.floor_for("l", u(*knee), fx, fz)
    hip = P.hip("r")
    k = np.radians(u(*back_knee))
    reach2 = THIGH ** 2 + SHANK ** 2 + 2 * THIGH * SHANK * _cos(k)
    behind = np.sqrt(np.maximum(reach2 - (hip[:, 1] - floor) ** 2 - (W / 2 + hip[:, 0]) ** 2, 0.01))
    P.foot_at("l", (fx, floor, fz), (0.1, 0.2, 1.0))
    P.foot_at("r", (-W / 2, floor, hip[:, 2] - behind), (-0.3, 0.2, 1.0))


def yoga_warrior1(rng, n):
    """Warrior I: deep front knee, back leg long, hips toward the front, arms overhead.

    As taught (front thigh level, back leg straight, torso upright) the back
    thigh is 50-55 degrees behind the pelvis->neck line, past core.limits' 45
    degrees of hip extension: the torso leans up to ~15 degrees forward and
    the front knee is a little higher, and the limits redraw the rest.
    """
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(0, 10), u(-3, 3)
    _lunge(P, u, knee=(60, 95), back_knee=(5, 25), front=(0.4, 0.6), width=(0.1, 0.25), yaw=(-15, 0))
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-5, 5), u(-4, 4), u(0, 15)
    overhead = u.chance(0.75)
    for s in SIDES:
        P.arm(s, e=u(160, 178), p=u(0, 35), r=u(-20, 20), elbow=u(0, 15), where=overhead)
        _prayer(P, s, u, overhead=np.ones(P.n, bool), where=~overhead)
    return P.build(rng)


def yoga_warrior2(rng, n):
    """Warrior II: wide stance, front knee over the ankle, hips open, arms out along the legs' line."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(0, 8), u(-3, 3)
    g = np.radians(u(18, 35))          # the legs' line, ahead of the hips' left-right line
    S = u(1.0, 1.3)
    fx, fz = _cos(g) * S * 0.5, _sin(g) * S * 0.5
    floor = P.floor_for("l", u(75, 100), fx, fz)
    P.foot_at("l", (fx, floor, fz), (_cos(g), 0.2, _sin(g) + 0.3))
    P.foot_at("r", (-fx, floor, -fz), (-0.3, 0.2, 1.0))
    P["spine_flex"], P["spine_side"] = u(-4, 4), u(-4, 4)
    P["spine_twist"] = -np.degrees(g) * u(0.4, 0.9)      # the chest opens further than the hips
    for s in SIDES:
        P.arm(s, e=u(82, 98), p=u(82, 100), r=u(-10, 20), elbow=u(0, 10))
    return P.build(rng)


def yoga_warrior3(rng, n):
    """Warrior III: on the left leg, torso and right leg in one horizontal line."""
    u, P = _Draw(rng, n), Pose(n)
    tilt = u(68, 90)
    P["pitch"], P["roll"] = tilt, u(-4, 4)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-6, 8), u(-4, 4), u(-6, 6)
    P.leg("l", flex=tilt + u(-5, 5), abd=u(0, 6), rot=u(-10, 10), knee=u(0, 15))
    P.leg("r", flex=u(-10, 8), abd=u(0, 8), rot=u(-10, 10), knee=u(0, 8))
    arms = u.pick(2, 1, 1, 1)   # forward / back along the body / out like wings / prayer
    for s in SIDES:
        P.arm(s, e=u(155, 178), p=u(0, 25), r=u(-20, 20), elbow=u(0, 12), where=arms == 0)
        P.arm(s, e=u(10, 35), p=u(120, 170), r=u(-20, 20), elbow=u(0, 12), where=arms == 1)
        P.arm(s, e=u(80, 100), p=u(75, 110), r=u(-20, 20), elbow=u(0, 12), where=arms == 2)
        _prayer(P, s, u, overhead=np.zeros(P.n, bool), where=arms == 3)
    return P.build(rng)


# ---- Tai Chi

def taichi_horse(rng, n):
    """Horse stance: feet two shoulder-widths apart, knees bent out over the toes, torso upright."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(-3, 8), u(-3, 3)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-5, 5), u(-4, 4), u(-15, 15)
    half = u(0.28, 0.45)
    z = u(-0.05, 0.08)
    floor = P.floor_for("l", u(40, 95), half, z)
    for s in SIDES:
        P.foot_at(s, (SIGN[s] * half * u(0.95, 1.05), floor, z + u(-0.03, 0.03)), (SIGN[s] * u(0.3, 0.7), 0.0, 1.0))
    k = u.pick(2, 1, 1, 1)      # holding the ball / fists at the waist / pushing / arms rising (commencement)
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(30, 60), p=u(20, 60), elbow=u(60, 110), where=(k == 0) | (k == 1))   # IK start
        P.arm_to(s, (sg * u(0.08, 0.2), -u(0.08, 0.3), u(0.3, 0.42)), (sg, -0.6, -0.3), where=k == 0)
        P.arm_to(s, (sg * u(0.13, 0.17), u(0.08, 0.16), u(0.0, 0.06)), (sg * 0.3, 0.0, -1.0),
                 anchor="pelvis", frame="pelvis", where=k == 1)
        P.arm(s, e=u(70, 95), p=u(0, 25), r=u(40, 80), elbow=u(10, 35), where=k == 2)
        P.arm(s, e=u(50, 95), p=u(0, 20), r=u(60, 90), elbow=u(0, 25), where=k == 3)
    return P.build(rng)


def taichi_bow(rng, n):
    """Bow stance: front (left) knee bent over the foot, back leg nearly straight; push, brush knee, ward off."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(0, 8), u(-3, 3)
    _lunge(P, u, knee=(45, 80), back_knee=(10, 30), front=(0.3, 0.45), width=(0.2, 0.35), yaw=(-35, 0))
    P["spine_flex"], P["spine_side"] = u(-3, 8), u(-4, 4)
    P["spine_twist"] = -P["yaw"] * u(0.3, 1.0)         # the chest turns back toward the front foot
    k = u.pick(1, 1, 1)      # double push / brush knee and push / ward off
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(40, 70), p=u(0, 40), elbow=u(40, 90))                            # IK start
        P.arm_to(s, (sg * u(0.1, 0.2), -u(0.05, 0.2), u(0.38, 0.48)), (sg * 0.5, -1.0, 0.0), where=k == 0)
    P.arm("l", e=u(20, 35), p=u(40, 80), r=u(0, 40), elbow=u(10, 30), where=k == 1)
    P.arm_to("r", (u(-0.05, 0.1), -u(0.0, 0.15), u(0.4, 0.5)), (-0.5, -1.0, 0.0), where=k == 1)
    P.arm_to("l", (u(-0.05, 0.08), -u(0.08, 0.2), u(0.35, 0.45)), (1.0, 0.0, 0.2), where=k == 2)
    P.arm("r", e=u(20, 35), p=u(20, 40), r=u(0, 30), elbow=u(20, 45), where=k == 2)
    return P.build(rng)


def taichi_single_whip(rng, n):
    """Single whip: bow stance to the left, left palm pushing out, right arm long behind in a hook."""
    u, P = _Draw(rng, n), Pose(n)
    P["pitch"], P["roll"] = u(0, 8), u(-3, 3)
    _lunge(P, u, knee=(40, 75), back_knee=(10, 30), front=(0.3, 0.45), width=(0.2, 0.4), yaw=(-50, -25))
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-3, 6), u(-4, 4), u(10, 35)
    P.arm("l", e=u(70, 95), p=u(5, 40), r=u(20, 60), elbow=u(10, 35))
    P.arm("r", e=u(75, 95), p=u(110, 140), r=u(20, 60), elbow=u(0, 15))
    return P.build(rng)


# ---------------------------------------------------------------- the library

# (name, function, weight): the common poses weigh more.
_FAMILY_TABLE = (
    ("stand", stand, 2.0),
    ("contrapposto", contrapposto, 1.0),
    ("idle", idle, 1.5),
    ("walk", walk, 7.0),
    ("walk_turn", walk_turn, 2.0),
    ("walk_back", walk_back, 1.0),
    ("side_step", side_step, 1.0),
    ("run", run, 3.5),
    ("turn", turn, 0.7),
    ("stairs", stairs, 1.2),
    ("climb", climb, 0.6),
    ("dribble", dribble, 2.5),
    ("shoot", shoot, 1.0),
    ("sit_chair", sit_chair, 1.8),
    ("sit_floor", sit_floor, 1.0),
    ("kneel_one", kneel_one, 0.7),
    ("kneel_both", kneel_both, 0.7),
    ("crouch", crouch, 1.0),
    ("lie_supine", lie_supine, 0.6),
    ("lie_prone", lie_prone, 0.6),
    ("lie_side", lie_side, 0.6),
    ("jump_takeoff", jump_takeoff, 0.7),
    ("jump_air", jump_air, 0.7),
    ("jump_land", jump_land, 0.7),
    ("reach_up", reach_up, 0.6),
    ("reach_forward", reach_forward, 0.6),
    ("reach_down", reach_down, 0.8),
    ("pick_up", pick_up, 0.8),
    ("arms_raised", arms_raised, 0.6),
    ("arms_crossed", arms_crossed, 0.6),
    ("hands_on_hips", hands_on_hips, 0.6),
    ("point", point, 0.6),
    ("carry_front", carry_front, 0.8),
    ("carry_shoulder", carry_shoulder, 0.6),
    ("throw", throw, 0.6),
    ("kick", kick, 0.6),
    ("punch", punch, 0.6),
    ("guard", guard, 0.6),
    ("dance", dance, 0.7),
    ("ballet_position", ballet_position, 0.6),
    ("plie", plie, 0.6),
    ("arabesque", arabesque, 0.6),
    ("attitude", attitude, 0.6),
    ("passe", passe, 0.6),
    ("yoga_tree", yoga_tree, 0.6),
    ("yoga_warrior1", yoga_warrior1, 0.6),
    ("yoga_warrior2", yoga_warrior2, 0.6),
    ("yoga_warrior3", yoga_warrior3, 0.6),
    ("taichi_horse", taichi_horse, 0.6),
    ("taichi_bow", taichi_bow, 0.6),
    ("taichi_single_whip", taichi_single_whip, 0.6),
)
FAMILIES = tuple(name for name, _, _ in _FAMILY_TABLE)
MAX_ROUNDS = 60     # redraws of postures that break a limit, before giving up


def acceptable(joints: np.ndarray) -> np.ndarray:
    """The postures the library keeps: finite, within core.limits, facing defined."""
    joints = np.asarray(joints)
    ok = np.all(np.isfinite(joints), axis=(-2, -1))
    ok &= within_limits(joints)
    return ok & (horizontal_left(joints) >= MIN_LEFT)


def _left(joints):
    """CONTRACT §1's left before it is made horizontal: unit hip line + unit shoulder line."""
    def unit(v):
        return v / np.maximum(_norm(v), 1e-12)[..., None]
    return (unit(joints[..., J["left_hip"], :] - joints[..., J["right_hip"], :])
            + unit(joints[..., J["left_shoulder"], :] - joints[..., J["right_shoulder"], :]))


def horizontal_left(joints: np.ndarray) -> np.ndarray:
    """|left| on the floor plane before normalising (CONTRACT §1); 0 would leave facing undefined."""
    left = _left(np.asarray(joints, dtype=np.float64))
    return np.sqrt(left[..., 0] ** 2 + left[..., 2] ** 2)


def normalise(joints: np.ndarray) -> np.ndarray:
    """core.body.normalise_facing (pelvis to the origin, facing +Z) in exact arithmetic.

    The same definition, but the yaw's cosine and sine are the facing
    direction's own z and x, so no trigonometry (and no einsum) is needed and
    the bits do not depend on numpy's choice of loop.
    """
    centred = joints - joints[:, J["pelvis"]:J["pelvis"] + 1, :]
    left = _left(centred)
    h = np.sqrt(left[:, 0] ** 2 + left[:, 2] ** 2)
    lx, lz = left[:, 0] / h, left[:, 2] / h
    fx, fz = (-lz)[:, None], lx[:, None]                       # forward = left x up
    x, z = centred[:, :, 0], centred[:, :, 2]
    return np.stack([fz * x - fx * z, centred[:, :, 1], fx * x + fz * z], axis=-1)


def family_counts(count: int) -> dict:
    """How many postures each family gets: proportional to its weight, in mirrored pairs."""
    w = np.array([weight for _, _, weight in _FAMILY_TABLE])
    pairs = count // 2
    exact = pairs * w / w.sum()
    n = np.floor(exact).astype(int)
    for i in np.argsort(-(exact - n), kind="stable")[: pairs - n.sum()]:   # largest remainders
        n[i] += 1
    return {name: 2 * int(k) for name, k in zip(FAMILIES, n)}


def _draw_family(index: int, fn, n: int, seed: int) -> np.ndarray:
    """n valid postures of one family (its own random stream: families are independent)."""
    rng = np.random.default_rng([seed, index])
    joints = fn(rng, n)
    ok = acceptable(joints)
    for _ in range(MAX_ROUNDS):
        bad = np.flatnonzero(~ok)
        if bad.size == 0:
            return joints
        joints[bad] = fn(rng, bad.size)
        ok[bad] = acceptable(joints[bad])
    raise RuntimeError(f"synthesis: family {FAMILIES[index]!r} keeps breaking the joint limits")


@dataclass(frozen=True)
class SyntheticPostures:
    """The synthesised library: joints (N, 14, 3) facing +Z, pelvis at the origin."""

    joints: np.ndarray
    family: np.ndarray
    mirror_index: np.ndarray
    FAMILIES: ClassVar[tuple] = FAMILIES

    def __len__(self) -> int:
        return len(self.joints)

    def counts(self) -> dict:
        return {name: int(np.sum(self.family == name)) for name in self.FAMILIES}


def synthesize(count: int = 28000, seed: int = 0) -> SyntheticPostures:
    """The built-in posture library: `count` postures (even), `seed` >= 0, deterministic."""
    if count < 0 or seed < 0:
        raise ValueError("count and seed must be non-negative")
    joints, family, mirror_of = [], [], []
    start = 0
    for index, ((name, fn, _), n) in enumerate(zip(_FAMILY_TABLE, family_counts(count).values())):
        if n == 0:
            continue
        half = n // 2
        drawn = normalise(_draw_family(index, fn, half, seed))
        joints += [drawn, mirror(drawn)]
        family.append(np.full(n, name))
        mirror_of.append(start + np.concatenate([np.arange(half) + half, np.arange(half)]))
        start += n
    if not joints:
        return SyntheticPostures(np.zeros((0, len(JOINTS), 3)), np.zeros(0, dtype="<U1"), np.zeros(0, int))
    return SyntheticPostures(np.concatenate(joints), np.concatenate(family), np.concatenate(mirror_of))
