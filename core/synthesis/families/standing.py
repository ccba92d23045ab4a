"""Standing about and using the hands: at ease, contrapposto, idling,
reaching up, forward and down, picking up, arms raised or crossed, hands on
the hips, pointing, carrying, on the phone, leaning, bent over."""

import numpy as np

from ..gait import aim_leg, out_for, walk_with_arms
from ..numerics import sin
from ..pose import Pose
from ..sampling import Draw, free_arm, stand_legs
from ..skeleton import NAME, SIDES, SIGN, STANDING_ANKLE_Y


def stand(rng, n):
    """Standing at ease, weight on both feet, arms at rest or busy."""
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(-3, 3), u(-3, 3)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-6, 8), u(-4, 4), u(-8, 8)
    stand_legs(P, u, width=(1, 9))
    k = u.pick(5, 1, 1, 1)   # own arms / hands clasped in front / behind / looking at a phone
    for s in SIDES:
        sg = SIGN[s]
        free_arm(P, s, u, where=k == 0)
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
    u, P = Draw(rng, n), Pose(n, rng)
    rho = u(3, 9)
    P["roll"], P["pitch"] = -rho, u(-3, 4)
    P["spine_side"] = -(rho + u(1, 6))            # the chest tips over the standing leg
    P["spine_twist"], P["spine_flex"] = u(-10, 10), u(-5, 6)
    P.leg("r", flex=P["pitch"] + u(-3, 3), abd=-(rho + u(0, 4)), rot=u(-5, 15), knee=u(0, 5))
    P.leg("l", flex=P["pitch"] + u(3, 20), abd=u(0, 12) + 0.5 * rho, rot=-u(0, 25), knee=u(10, 30))
    k = u.pick(3, 1)    # arms at rest / a hand on the hip of the standing leg
    free_arm(P, "l", u)
    free_arm(P, "r", u, where=k == 0)
    P.arm("r", e=u(30, 45), p=u(90, 110), where=k == 1)
    P.arm_to("r", (-u(0.14, 0.18), u(0.04, 0.12), u(-0.03, 0.03)), (-1.0, 0.0, -0.6),
             anchor="pelvis", frame="pelvis", where=k == 1)
    return P.build(rng)


def idle(rng, n):
    """Standing about: the weight shifted onto the left leg, looking round, a small step, fidgeting."""
    u, P = Draw(rng, n), Pose(n, rng)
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
        aim_leg(P, s, thigh + 0.4 * knee, 0.0, out_for(x, s), sg * P["yaw"] * u(0.5, 1.0), knee)
    k = u.pick(4, 1, 1, 1, 1)     # own arms / checking a watch / a hand at the head / hands in pockets / clasped
    for s in SIDES:
        free_arm(P, s, u, where=k == 0)
    P.arm("l", e=u(20, 40), p=u(0, 30), r=u(40, 70), elbow=u(90, 120), where=k == 1)     # the watch
    P.arm("r", e=u(20, 40), p=u(0, 30), elbow=u(90, 120), where=k == 1)
    P.arm_to("r", (u(0.0, 0.1), -u(0.2, 0.3), u(0.25, 0.35)), (-0.5, -1.0, 0.0), where=k == 1)
    P.set("spine_flex", u(8, 18), where=k == 1)
    P.arm("r", e=u(100, 140), p=u(40, 80), elbow=u(110, 140), where=k == 2)               # scratching the head
    P.arm_to("r", (-u(0.02, 0.1), u(0.15, 0.25), u(-0.02, 0.08)), (-1.0, 0.5, 0.0), where=k == 2)
    free_arm(P, "l", u, where=k == 2)
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(10, 25), p=u(40, 90), elbow=u(30, 60), where=k >= 3)               # IK start
        P.arm_to(s, (sg * u(0.15, 0.19), u(-0.06, 0.0), u(0.03, 0.08)), (sg, 0.0, -0.4),
                 anchor="pelvis", frame="pelvis", where=k == 3)
        P.arm_to(s, (sg * u(0.01, 0.05), u(-0.04, 0.06), u(0.14, 0.2)), (sg, -0.3, -0.6),
                 anchor="pelvis", frame="pelvis", where=k == 4)
    return P.build(rng)


def reach_up(rng, n):
    """Reaching up to a high shelf: one or both arms overhead, the body stretched."""
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(-5, 3), u(-4, 4)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-15, 0), u(0, 12), u(-10, 10)
    stand_legs(P, u, width=(1, 8))
    P.arm("r", e=u(150, 178), p=u(0, 70), r=u(-20, 20), elbow=u(0, 25))
    both = u.chance(0.4)
    P.arm("l", e=u(140, 178), p=u(0, 70), r=u(-20, 20), elbow=u(0, 30), where=both)
    free_arm(P, "l", u, where=~both)
    return P.build(rng)


def reach_forward(rng, n):
    """Reaching forward for something: the arm out, the shoulder and trunk following, perhaps a step."""
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(0, 15), u(-4, 4)
    P["spine_flex"], P["spine_twist"], P["spine_side"] = u(5, 35), u(5, 25), u(-5, 5)
    P.arm("r", e=u(60, 115), p=u(-25, 40), r=u(-20, 40), elbow=u(0, 30))
    lunge = u.chance(0.5)
    stand_legs(P, u, where=~lunge)
    P.leg("l", flex=P["pitch"] + u(15, 35), abd=u(2, 8), knee=u(10, 45), where=lunge)
    P.leg("r", flex=P["pitch"] - u(5, 20), abd=u(2, 8), knee=u(0, 15), where=lunge)
    k = u.pick(2, 1, 1)    # other arm at rest / back for balance / reaching too
    free_arm(P, "l", u, where=k == 0)
    P.arm("l", e=u(20, 50), p=u(110, 170), r=u(-20, 20), elbow=u(5, 30), where=k == 1)
    P.arm("l", e=u(60, 110), p=u(-25, 40), r=u(-20, 40), elbow=u(0, 40), where=k == 2)
    return P.build(rng)


def reach_down(rng, n):
    """Reaching down to the floor: stooping from the hips, squatting to lift, a golfer's one-leg pick-up,
    or a suitcase at the side (knees bent, trunk leaning over)."""
    u, P = Draw(rng, n), Pose(n, rng)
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
    free_arm(P, "l", u, where=v == 3)
    return P.build(rng)


def pick_up(rng, n):
    """Picking something up from the floor and rising with it, as one motion (phase 0 standing, 0.5
    at the bottom, 1 up again with the object held at the waist): a stoop from the hips with soft
    knees, or a squat lift with the back kept straight; one hand or both."""
    u, P = Draw(rng, n), Pose(n, rng)
    t = u(0, 1)
    squat = u.chance(0.45)
    depth = sin(np.pi * t)                    # 0 upright .. 1 at the bottom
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
    free_arm(P, "l", u, where=one)
    return P.build(rng)


def arms_raised(rng, n):
    """Arms up: straight up, a V, hands up (goal posts), a T, one-arm wave, hands clasped overhead."""
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(-4, 4), u(-4, 4)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-12, 5), u(-5, 5), u(-8, 8)
    stand_legs(P, u, width=(1, 12))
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
    free_arm(P, "l", u, where=v == 4)
    return P.build(rng)


def arms_crossed(rng, n):
    """Arms folded across the chest, each hand by the other elbow."""
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(-4, 3), u(-5, 5)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-10, 5), u(-5, 5), u(-8, 8)
    weight = u.chance(0.4)
    stand_legs(P, u, where=~weight, width=(1, 10))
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
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(-4, 4), u(-6, 6)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-10, 6), u(-6, 6), u(-8, 8)
    stand_legs(P, u, width=(2, 14))
    one = u.chance(0.35)
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(30, 45), p=u(90, 110))        # IK start
        P.arm_to(s, (sg * u(0.14, 0.19), u(0.03, 0.12), u(-0.04, 0.04)), (sg, 0.0, -u(0.2, 0.6)),
                 anchor="pelvis", frame="pelvis", where=(s == "r") | ~one)
    free_arm(P, "l", u, where=one)
    return P.build(rng)


def point(rng, n):
    """Pointing with the right arm: ahead, to the side, up or down; the chest turns with it."""
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(-3, 4), u(-4, 4)
    e, p = u(40, 130), u(-30, 90)
    P.arm("r", e=e, p=p, r=u(30, 90), elbow=u(0, 15))
    P["spine_twist"] = -0.3 * (p - 10) + u(-5, 5)
    P["spine_flex"], P["spine_side"] = u(-5, 10), u(-5, 5)
    stand_legs(P, u, width=(1, 10))
    k = u.pick(3, 1)
    free_arm(P, "l", u, where=k == 0)
    P.arm("l", e=u(30, 45), p=u(90, 110), where=k == 1)
    P.arm_to("l", (u(0.14, 0.18), u(0.04, 0.12), u(-0.03, 0.03)), (1.0, 0.0, -0.6),
             anchor="pelvis", frame="pelvis", where=k == 1)
    return P.build(rng)


def carry_front(rng, n):
    """Carrying a box in front with both hands, standing or walking, leaning back against the load."""
    u, P = Draw(rng, n), Pose(n, rng)
    walking = u.chance(0.5)
    P["pitch"], P["roll"] = u(-5, 3), u(-3, 3)
    P["spine_flex"], P["spine_side"] = u(-14, 0), u(-3, 3)
    stand_legs(P, u, where=~walking)
    walk_with_arms(P, u, u(0, 1), u(0.6, 1.3), where=walking)
    height, depth, width = u(0.22, 0.45), u(0.26, 0.42), u(0.13, 0.24)
    for s in SIDES:
        sg = SIGN[s]
        P.arm(s, e=u(20, 40), p=u(0, 30), elbow=u(70, 100))     # IK start
        P.arm_to(s, (sg * width, -height, depth), (sg * 0.6, -1.0, -0.2))
    return P.build(rng)


def carry_shoulder(rng, n):
    """Carrying a load on the right shoulder, the right hand steadying it, the body leaning away."""
    u, P = Draw(rng, n), Pose(n, rng)
    walking = u.chance(0.5)
    P["pitch"], P["roll"] = u(-3, 5), u(-3, 3)
    P["spine_flex"], P["spine_side"] = u(-3, 10), u(2, 10)
    stand_legs(P, u, where=~walking)
    walk_with_arms(P, u, u(0, 1), u(0.6, 1.3), where=walking)
    P.shrug["r"] = u(0.4, 1.0)
    P.arm("r", e=u(100, 140), p=u(30, 70), elbow=u(110, 150))   # IK start
    P.arm_to("r", (u(-0.05, 0.05), u(0.13, 0.2), u(-0.08, 0.06)), (-0.3, -0.2, 1.0), anchor="right_shoulder")
    k = u.pick(2, 1, 1)        # the left arm swinging or at rest / out for balance / helping on the load
    free_arm(P, "l", u, where=(k == 0) & ~walking)
    P.arm("l", e=u(20, 45), p=u(70, 100), r=u(-20, 20), elbow=u(5, 30), where=k == 1)
    P.arm("l", e=u(90, 120), p=u(-20, 10), elbow=u(60, 100), where=k == 2)   # IK start
    P.arm_to("l", (u(-0.15, -0.05), u(0.04, 0.12), u(0.08, 0.16)), (1.0, -0.3, 0.3), anchor="right_shoulder",
             where=k == 2)
    return P.build(rng)


def phone(rng, n):
    """On the phone, standing or strolling: talking (the hand at the ear), texting or reading (the
    phone at the chest, the head and chest bent over it), a selfie (the arm out in front and up),
    or taking a photo (both hands up before the face, elbows out)."""
    u, P = Draw(rng, n), Pose(n, rng)
    v = u.pick(2, 2, 2, 1)          # talking / texting / selfie / taking a photo
    P["pitch"], P["roll"] = u(-3, 5), u(-4, 4)
    P["spine_flex"] = np.choose(v, [u(-5, 8), u(10, 28), u(-12, 5), u(-5, 8)])
    P["spine_side"], P["spine_twist"] = u(-6, 6), u(-12, 12)
    walking = u.chance(0.3)
    stand_legs(P, u, where=~walking, width=(1, 10))
    walk_with_arms(P, u, u(0, 1), u(0.6, 1.3), where=walking)
    one = u.chance(0.5)             # texting with one hand, the other arm free
    for s in SIDES:
        sg = SIGN[s]
        mine = (s == "r") | (((v == 1) & ~one) | (v == 3))
        free_arm(P, s, u, where=~mine & ~walking)
        P.arm(s, e=u(20, 50), p=u(20, 60), elbow=u(80, 120), where=mine & (v != 2))       # IK start
        P.arm_to(s, (sg * u(0.03, 0.1), -u(0.2, 0.32), u(0.22, 0.34)), (sg * 0.5, -1.0, 0.0),
                 where=mine & (v == 1))
        P.arm_to(s, (sg * u(0.03, 0.1), u(0.1, 0.22), u(0.2, 0.34)), (sg, -0.5, -0.2), where=mine & (v == 3))
    # talking: the right hand at the ear, the elbow down and out
    P.arm_to("r", (-u(0.05, 0.1), u(0.18, 0.26), u(-0.02, 0.08)), (-1.0, -0.8, 0.2), where=v == 0)
    # a selfie: the right arm reaching up and forward, nearly straight
    P.arm("r", e=u(95, 150), p=u(-15, 45), r=u(-20, 40), elbow=u(0, 35), where=v == 2)
    return P.build(rng)


def lean(rng, n):
    """Leaning: the back against a wall (the feet a step out from it, the ankles crossed or one
    foot flat on the wall behind), a shoulder against a wall, or forward on the forearms on a
    railing or a counter."""
    u, P = Draw(rng, n), Pose(n, rng)
    v = u.pick(2, 2, 2)             # back to the wall / right shoulder to the wall / on the forearms
    P["pitch"] = np.choose(v, [-u(4, 14), u(-3, 4), u(20, 50)])
    P["roll"] = np.where(v == 1, u(5, 16), u(-3, 3))     # (+: the body tilts toward its right)
    P["spine_flex"] = np.choose(v, [u(-3, 12), u(-5, 8), u(5, 25)])
    P["spine_side"] = np.where(v == 1, -0.5 * P["roll"] + u(-4, 4), u(-5, 5))
    P["spine_twist"] = u(-12, 12)
    cross = u.chance(0.4)           # the left ankle crossed over the right
    wall_foot = (v == 0) & ~cross & u.chance(0.4)
    out = np.choose(v, [u(5, 15), u(-3, 5), u(-8, 3)])   # the legs' angle forward of the vertical
    shift = np.where(v == 1, u(3, 10), 0.0)              # the feet out from the wall beside
    for s in SIDES:
        sg = SIGN[s]
        P.leg(s, flex=P["pitch"] + out + u(-3, 3), abd=u(1, 7) - sg * P["roll"] + sg * shift, rot=u(-10, 15),
              knee=u(0, 12))
    P.leg("l", flex=P["pitch"] + out + u(0, 8), abd=-u(4, 12) - P["roll"] + shift, rot=u(-15, 5), knee=u(0, 15),
          where=cross)
    P.leg("r", flex=P["pitch"] + u(20, 45), abd=u(0, 12), rot=u(-10, 20), knee=u(70, 110), where=wall_foot)
    k = u.pick(2, 2, 1, 1)          # arms at rest / folded / in the pockets / behind the back (or on the rail)
    for s in SIDES:
        sg = SIGN[s]
        free_arm(P, s, u, where=(k == 0) & (v != 2))
        P.arm(s, e=u(20, 40), p=u(20, 60), elbow=u(60, 100), where=(k > 0) | (v == 2))           # IK start
        P.arm_to(s, (-sg * u(0.06, 0.13), -u(0.24, 0.32), u(0.13, 0.2)), (sg, -0.8, -0.1),
                 where=(k == 1) & (v != 2))
        P.arm_to(s, (sg * u(0.15, 0.19), u(-0.06, 0.0), u(0.03, 0.08)), (sg, 0.0, -0.4),
                 anchor="pelvis", frame="pelvis", where=(k == 2) & (v != 2))
        P.arm_to(s, (sg * u(0.01, 0.05), u(-0.02, 0.1), -u(0.14, 0.17)), (sg, 0.0, -0.8),
                 anchor="pelvis", frame="pelvis", where=(k == 3) & (v != 2))
        # on a railing at waist to chest height: the forearms along it, the hands ahead
        P.arm_to(s, (sg * u(0.0, 0.15), u(0.08, 0.3), u(0.35, 0.55)), (sg * 0.6, -1.0, 0.0),
                 anchor="pelvis", frame="heading", pole_frame="heading", where=v == 2)
    # against a wall on the right: the right hand up on it, or the arms folded
    P.arm("r", e=u(90, 140), p=u(60, 110), r=u(-20, 20), elbow=u(60, 120), where=(v == 1) & (k == 0))
    return P.build(rng)


def bend_over(rng, n):
    """Bent over: hands on the knees (catching one's breath, a fielder watching the ball), touching
    the toes, or bowing."""
    u, P = Draw(rng, n), Pose(n, rng)
    v = u.pick(3, 2, 2)             # hands on the knees / touching the toes / a bow
    P["pitch"] = np.choose(v, [u(25, 55), u(60, 88), u(15, 45)])
    P["spine_flex"] = np.choose(v, [u(10, 30), u(20, 40), u(0, 15)])
    P["roll"], P["spine_side"], P["spine_twist"] = u(-4, 4), u(-6, 6), u(-10, 10)
    knee = np.choose(v, [u(15, 50), u(0, 12), u(0, 8)])
    for s in SIDES:
        sg = SIGN[s]
        # the legs a little forward of the vertical as the knees bend (the hips go back)
        P.leg(s, flex=P["pitch"] + 0.4 * knee + u(-4, 6), abd=u(2, 12) - sg * P["roll"], rot=u(-10, 15), knee=knee)
        P.arm(s, e=u(40, 80), p=u(0, 40), elbow=u(10, 40))                          # IK start
        P.arm_to(s, (-sg * u(0.0, 0.06), u(0.02, 0.1), u(-0.02, 0.06)), (sg, 0.0, -0.5),
                 anchor=f"{NAME[s]}_knee", frame="world", where=v == 0)
        P.arm_to(s, (sg * u(-0.05, 0.08), u(0.03, 0.25), u(0.0, 0.15)), (sg * 0.5, 0.0, -1.0),
                 anchor=f"{NAME[s]}_ankle", frame="heading", where=v == 1)
    b = u.pick(2, 1)                # a bow: the arms at the sides, or the right hand at the chest
    for s in SIDES:
        P.arm(s, e=u(5, 25), p=u(40, 110), r=u(0, 30), elbow=u(0, 25), where=v == 2)
    P.arm("r", e=u(20, 40), p=u(0, 30), elbow=u(100, 130), where=(v == 2) & (b == 1))
    P.arm_to("r", (u(-0.05, 0.05), -u(0.12, 0.22), u(0.12, 0.18)), (-1.0, -0.6, 0.0), where=(v == 2) & (b == 1))
    return P.build(rng)
