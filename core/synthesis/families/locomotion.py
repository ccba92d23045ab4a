"""On foot: walking (straight, round a corner, backward), side-stepping,
running, turning on the spot, stairs and climbing."""

import numpy as np

from ..gait import (DOWN_KNEE, DOWN_THIGH, STAIR_PCT, UP_KNEE, UP_THIGH, aim_leg, run_arms, run_gait, side_gait,
                    swing_arms, walk_arm_carriage, walk_gait)
from ..numerics import cos, sin
from ..pose import Pose
from ..sampling import Draw, free_arm, stand_legs
from ..skeleton import SIDES, SIGN


def walk(rng, n):
    """A full walking cycle, slow (0.6 m/s) to brisk (2.1 m/s), on level or uneven ground, arms swinging
    or busy."""
    u, P = Draw(rng, n), Pose(n, rng)
    pace = u.pick(1, 2, 1)     # slow / normal / brisk
    speed = np.choose(pace, [u(0.6, 1.0), u(1.0, 1.55), u(1.55, 2.1)])
    swing = walk_gait(P, u, u(0, 1), speed, rough=u.chance(0.15))
    walk_arm_carriage(P, u, swing, speed)
    return P.build(rng)


def walk_turn(rng, n):
    """Walking round a corner to the left: a step turn (the left foot opens toward the new way) or
    a spin turn (the right leg crosses over); the chest leads the turn and the body leans into it."""
    u, P = Draw(rng, n), Pose(n, rng)
    speed = u(0.6, 1.6)
    spin = u.chance(0.4)
    big, small = u(20, 55), u(0, 20)
    heading = {"l": np.where(spin, small, big), "r": np.where(spin, big, small)}
    rot = {s: -SIGN[s] * heading[s] * u(0.3, 0.7) + u(-6, 4) for s in SIDES}
    swing = walk_gait(P, u, u(0, 1), speed, heading=heading, rot=rot, bank=-u(0, 6) * speed)
    P["spine_twist"] = P["spine_twist"] + u(5, 30)
    walk_arm_carriage(P, u, swing, speed)
    return P.build(rng)


def walk_back(rng, n):
    """Walking backward: the gait run in reverse, the trunk leaning a little forward, arms swinging less."""
    u, P = Draw(rng, n), Pose(n, rng)
    speed = u(0.5, 1.3)
    swing = walk_gait(P, u, u(0, 1), speed, lean=u(3, 12), backward=True)
    k = u.pick(3, 1)
    swing_arms(P, u, swing, u(5, 15), where=k == 0, mean=u(-5, 5))
    for s in SIDES:
        free_arm(P, s, u, where=k == 1)
    return P.build(rng)


def side_step(rng, n):
    """Side-stepping to the left: step and close, a low defensive slide, or crossing over (carioca)."""
    u, P = Draw(rng, n), Pose(n, rng)
    v = u.pick(3, 2, 1)        # step-close / low slide / crossover
    swing = side_gait(P, u, u(0, 1), low=v == 1, cross=v == 2)
    for s in SIDES:
        P.arm(s, e=u(5, 25) + 8 * swing["r" if s == "l" else "l"], p=u(50, 100), r=u(0, 30), elbow=u(10, 35),
              where=v == 0)
        P.arm(s, e=u(30, 80), p=u(40, 100), r=u(-20, 30), elbow=u(20, 70), where=v == 1)
        P.arm_fa(s, flex=u(-15, 15), abd=u(10, 40), r=u(0, 30), elbow=u(10, 50), where=v == 2)
    return P.build(rng)


def run(rng, n):
    """A full running cycle from a jog (~3 m/s) to a sprint: flight phases, arms bent and pumping."""
    u, P = Draw(rng, n), Pose(n, rng)
    b = np.choose(u.pick(3, 2, 1), [u(0, 0.35), u(0.35, 0.7), u(0.7, 1.0)])     # jog / run / sprint
    swing = run_gait(P, u, u(0, 1), b)
    run_arms(P, u, swing, b)
    return P.build(rng)


def turn(rng, n):
    """Turning on the spot: stepping round (hips lead, feet cross or open) or looking back over the shoulder."""
    u, P = Draw(rng, n), Pose(n, rng)
    step = u.chance(0.65)
    P["pitch"], P["roll"] = u(-2, 8), u(-6, 6)
    P["spine_twist"] = np.where(step, u(10, 40), u(25, 45))
    P["spine_flex"], P["spine_side"] = u(-3, 10), u(-6, 6)
    # stepping: the right leg stands and pivots, the left steps out or across
    P.leg("r", flex=P["pitch"] + u(0, 15), abd=u(-5, 8), rot=u(-30, 10), knee=u(5, 25), where=step)
    P.leg("l", flex=P["pitch"] + u(-20, 35), abd=u(-20, 30), rot=u(-40, 20), knee=u(10, 50), where=step)
    stand_legs(P, u, where=~step, width=(3, 10))
    for s in SIDES:
        P.arm_fa(s, flex=u(-25, 35), abd=u(5, 35), r=u(0, 40), elbow=u(10, 70), where=step)
        free_arm(P, s, u, where=~step)
    return P.build(rng)


def stairs(rng, n):
    """Climbing or going down stairs (or a step, a kerb): a hand on the rail or the arms swinging a little."""
    u, P = Draw(rng, n), Pose(n, rng)
    up = u.chance(0.5)
    phase = u(0, 1)
    P["pitch"] = np.where(up, u(5, 15), u(-2, 6))
    c1 = cos(2 * np.pi * phase)
    turn_a = u(2, 6)
    P["yaw"] = turn_a * c1
    P["roll"] = -u(2, 6) * sin(2 * np.pi * (phase + 0.08))
    P["spine_twist"] = -1.5 * turn_a * c1 + u(-3, 3)
    P["spine_side"], P["spine_flex"] = P["roll"] + u(-2, 2), u(-3, 8)
    swing = {}
    for s, off in (("r", 0.0), ("l", 0.5)):
        ph = (phase + off) % 1.0
        th = np.where(up, np.interp(ph, STAIR_PCT, UP_THIGH), np.interp(ph, STAIR_PCT, DOWN_THIGH))
        kn = np.where(up, np.interp(ph, STAIR_PCT, UP_KNEE), np.interp(ph, STAIR_PCT, DOWN_KNEE))
        swing[s] = np.where(up, (th - 32) / 30, (th - 21) / 12)
        aim_leg(P, s, th * u(0.85, 1.1), 0.0, u(-4, 2), u(-10, 5), kn * u(0.9, 1.08))
    rail = u.chance(0.4)          # the right hand on the rail, the left arm swinging a little
    swing_arms(P, u, swing, np.where(rail, u(3, 10), u(4, 14)))
    P.arm_to("r", (-u(0.3, 0.42), np.where(up, u(0.0, 0.15), u(-0.1, 0.05)), u(0.1, 0.35)), (-1.0, 0.0, -0.6),
             anchor="pelvis", frame="heading", where=rail)
    return P.build(rng)


def climb(rng, n):
    """Climbing: a ladder (hand over hand, knees up in turn), scrambling onto a ledge, or hanging from a bar."""
    u, P = Draw(rng, n), Pose(n, rng)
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
