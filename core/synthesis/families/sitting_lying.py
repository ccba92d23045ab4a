"""Down from standing: sitting on a chair or the floor, kneeling, crouching,
lying on the back, the front or a side."""

import numpy as np

from ..pose import Pose
from ..sampling import Draw, free_arm
from ..skeleton import NAME, SIDES, SIGN


def sit_chair(rng, n):
    """Sitting on a chair: upright, leaning forward on the knees, slouched; legs crossed or not."""
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(-5, 10), u(-4, 4)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-5, 15), u(-5, 5), u(-10, 10)
    thigh = u(-12, 15)        # the kneeling thigh's angle forward of the vertical
    P.leg("r", flex=P["pitch"] + thigh, abd=u(0, 10), rot=u(-10, 10), knee=thigh + 90 + u(1, 12))    # shin on the floor
    # the front ankle: on the floor the kneeling knee rests on (ankle ~3 cm above a knee's floor contact)
    P.leg("l", flex=90, abd=5, knee=90)
    P.foot_at("l", (u(0.12, 0.35), u(0.0, 0.05), u(0.3, 0.55)), (0.2, 0.3, 1.0), anchor="right_knee")
    k = u.pick(3, 2, 1, 1)     # arms at rest / a hand on the front knee / reaching to the front foot / offering
    free_arm(P, "r", u, where=k != 2)
    free_arm(P, "l", u, where=k == 0)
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
    u, P = Draw(rng, n), Pose(n, rng)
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
        free_arm(P, s, u, where=(v != 2) & (k == 0))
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
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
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
