"""Yoga (tree, the three warriors) and Tai Chi (horse and bow stances,
single whip)."""

import numpy as np

from ..numerics import cos, sin
from ..pose import Pose
from ..sampling import Draw
from ..skeleton import SIDES, SIGN


# ---- yoga

def _prayer(P, s, u, overhead, where):
    """Palms together in front of the chest, or above the head."""
    sg = SIGN[s]
    P.arm(s, e=u(30, 60), p=u(10, 40), elbow=u(90, 130), where=where)      # IK start
    P.arm_to(s, (sg * u(0.01, 0.03), -u(0.12, 0.22), u(0.2, 0.26)), (sg, -1.0, -0.2),
             where=where & ~overhead)
    P.arm_to(s, (sg * u(0.01, 0.04), u(0.5, 0.58), u(0.0, 0.08)), (sg, 0.3, 0.0), where=where & overhead)


def yoga_tree(rng, n):
    """Tree: on the left leg, the right sole on the inner thigh or calf, knee wide; palms together."""
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(-3, 4), u(-4, 2)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-6, 4), u(-4, 4), u(-6, 6)
    P.leg("l", flex=P["pitch"] + u(-3, 3), abd=u(0, 4) - P["roll"], rot=u(-15, 5), knee=u(0, 6))
    high = u.chance(0.7)
    P.leg("r", flex=40, abd=50, knee=130)      # IK start
    t = np.radians(u(40, 70))
    P.foot_at("r", (-u(0.04, 0.08), np.where(high, u(0.08, 0.25), -u(0.1, 0.2)), u(-0.01, 0.05)),
              (-sin(t), 0.2, cos(t)), anchor="left_knee")
    arms = u.pick(2, 2, 1)       # prayer at the chest / palms together overhead / arms open in a V
    for s in SIDES:
        _prayer(P, s, u, overhead=arms == 1, where=arms < 2)
        P.arm(s, e=u(130, 165), p=u(40, 80), r=u(-20, 20), elbow=u(0, 15), where=arms == 2)
    return P.build(rng)


def _lunge(P, u, knee, back_knee, front, width, yaw):
    """Left foot `front` m ahead with `knee` bent, the right leg long behind with `back_knee`
    bent: the back foot goes where that leg reaches the same floor. Feet along +Z (the mat)."""
    P["yaw"] = u(*yaw)
    W = u(*width)
    fx, fz = W / 2, u(*front)
    floor = P.floor_for("l", u(*knee), fx, fz)
    hip = P.hip("r")
    k = np.radians(u(*back_knee))
    thigh, shank = P.body["thigh"], P.body["shank"]
    reach2 = thigh ** 2 + shank ** 2 + 2 * thigh * shank * cos(k)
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
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(0, 8), u(-3, 3)
    g = np.radians(u(18, 35))          # the legs' line, ahead of the hips' left-right line
    S = u(1.0, 1.3)
    fx, fz = cos(g) * S * 0.5, sin(g) * S * 0.5
    floor = P.floor_for("l", u(75, 100), fx, fz)
    P.foot_at("l", (fx, floor, fz), (cos(g), 0.2, sin(g) + 0.3))
    P.foot_at("r", (-fx, floor, -fz), (-0.3, 0.2, 1.0))
    P["spine_flex"], P["spine_side"] = u(-4, 4), u(-4, 4)
    P["spine_twist"] = -np.degrees(g) * u(0.4, 0.9)      # the chest opens further than the hips
    for s in SIDES:
        P.arm(s, e=u(82, 98), p=u(82, 100), r=u(-10, 20), elbow=u(0, 10))
    return P.build(rng)


def yoga_warrior3(rng, n):
    """Warrior III: on the left leg, torso and right leg in one horizontal line."""
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(0, 8), u(-3, 3)
    _lunge(P, u, knee=(40, 75), back_knee=(10, 30), front=(0.3, 0.45), width=(0.2, 0.4), yaw=(-50, -25))
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-3, 6), u(-4, 4), u(10, 35)
    P.arm("l", e=u(70, 95), p=u(5, 40), r=u(20, 60), elbow=u(10, 35))
    P.arm("r", e=u(75, 95), p=u(110, 140), r=u(20, 60), elbow=u(0, 15))
    return P.build(rng)
