"""Dance: social and club dance, and ballet (the five positions, plié,
arabesque, attitude, passé, développé, port de bras, the travelling steps)."""

import numpy as np

from ..numerics import arcsin, arctan2, cos, sin
from ..pose import Pose
from ..sampling import Draw
from ..skeleton import SIDES, SIGN


def dance(rng, n):
    """Social and club dance: disco point, ballroom hold, hip-hop bounce, arms up and swaying."""
    u, P = Draw(rng, n), Pose(n, rng)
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
    """Both feet in the given positions, knees bent by `knee` over turned-out feet; returns the floor."""
    for side_i, s in enumerate(SIDES):
        sg = SIGN[s]
        x = np.choose(position - 1, [_BALLET_FEET[p][side_i][0] for p in range(1, 6)])
        z = np.choose(position - 1, [_BALLET_FEET[p][side_i][1] for p in range(1, 6)])
        if side_i == 0:
            floor = P.floor_for("l", knee, x, z)
        t = np.radians(turnout)
        P.foot_at(s, (x * u(0.9, 1.1), floor, z), (sg * sin(t), 0.0, cos(t)))
    return floor


def _port_de_bras(P, s, u, arm):
    """Ballet arms: 0 bras bas, 1 first, 2 second, 3 fifth (en haut), 4 demi-seconde."""
    sg = SIGN[s]
    P.arm(s, e=u(15, 40), p=u(20, 60), r=u(20, 60), elbow=u(20, 40), where=arm != 2)  # IK start
    P.arm_to(s, (sg * u(0.05, 0.1), u(-0.02, 0.06), u(0.13, 0.19)), (sg, 0.0, 0.0),
             anchor="pelvis", frame="pelvis", where=arm == 0)
    P.arm_to(s, (sg * u(0.06, 0.12), -u(0.22, 0.32), u(0.3, 0.38)), (sg, -0.3, 0.0), where=arm == 1)
    P.arm(s, e=u(65, 85), p=u(75, 95), r=u(20, 50), elbow=u(10, 25), where=arm == 2)
    P.arm_to(s, (sg * u(0.05, 0.12), u(0.45, 0.52), u(0.08, 0.18)), (sg, 0.5, 0.0), where=arm == 3)
    P.arm(s, e=u(35, 50), p=u(60, 90), r=u(20, 50), elbow=u(10, 25), where=arm == 4)


def ballet_position(rng, n):
    """The five positions of the feet, legs straight, with the positions of the arms."""
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(-4, 5), u(-3, 3)
    position = np.choose(u.pick(2, 3, 2, 2), [1, 2, 4, 5])
    # in fourth, the preparation of a pirouette: the chest turned over the front foot
    P["spine_flex"], P["spine_side"] = u(-6, 4), u(-4, 4)
    P["spine_twist"] = np.where(position == 4, u(-25, 25), u(-8, 8))
    grand = u.chance(0.35) & (position == 2)
    knee = np.where(grand, u(85, 115), u(20, 70))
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
    u, P = Draw(rng, n), Pose(n, rng)
    leg = u(35, 100)                           # the working thigh's angle behind the vertical
    lean = np.maximum(leg - 42.0, 0.0) + u(3, 15)
    P["pitch"], P["spine_flex"] = 0.7 * lean, 0.3 * lean
    sideways = u.chance(0.3)                   # the leg out behind to the side, the hips opening
    P["roll"] = np.where(sideways, -u(3, 12), u(-5, 3))
    P["spine_side"], P["spine_twist"] = np.where(sideways, u(0, 12), u(-5, 5)), u(-15, 15)
    fondu = u.chance(0.35)                     # the standing knee bent (arabesque fondue)
    P.leg("l", flex=P["pitch"] + u(-3, 3), abd=u(0, 5) - P["roll"], rot=-u(20, 45),
          knee=np.where(fondu, u(15, 35), u(0, 6)))
    P.leg("r", flex=P["pitch"] - leg, abd=np.where(sideways, u(20, 45), u(0, 10)), rot=-u(20, 45), knee=u(0, 8))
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
    u, P = Draw(rng, n), Pose(n, rng)
    behind = u.chance(0.6)
    leg = u(35, 95)
    lean = np.where(behind, np.maximum(leg - 42.0, 0.0) + u(3, 12), u(-5, 5))
    P["pitch"], P["spine_flex"] = 0.7 * lean, 0.3 * lean
    P["roll"], P["spine_side"], P["spine_twist"] = u(-6, 3), u(-6, 6), u(-15, 15)
    fondu = u.chance(0.2)
    P.leg("l", flex=P["pitch"] + u(-3, 3), abd=u(0, 5) - P["roll"], rot=-u(20, 45),
          knee=np.where(fondu, u(15, 35), u(0, 8)))
    P.leg("r", flex=np.where(behind, P["pitch"] - leg, P["pitch"] + u(40, 90)), abd=u(5, 40),
          rot=-u(20, 50), knee=u(60, 110))
    # the working side's arm in fifth, the other in second
    P.arm("l", e=u(70, 95), p=u(70, 100), r=u(20, 50), elbow=u(10, 25))
    P.arm("r", e=u(150, 170), p=u(20, 50))         # IK start
    P.arm_to("r", (-u(0.05, 0.12), u(0.45, 0.52), u(0.08, 0.18)), (-1.0, 0.5, 0.0))
    return P.build(rng)


def passe(rng, n):
    """Passé (retiré): on the left leg, the right toe at the standing knee, the right knee turned out."""
    u, P = Draw(rng, n), Pose(n, rng)
    P["pitch"], P["roll"] = u(-4, 5), u(-4, 4)
    P["spine_flex"], P["spine_side"], P["spine_twist"] = u(-8, 5), u(-5, 5), u(-15, 15)
    fondu = u.chance(0.2)                      # the standing knee bent (preparing a pirouette)
    P.leg("l", flex=P["pitch"] + u(-3, 3), abd=u(0, 4) - P["roll"], rot=-u(20, 45),
          knee=np.where(fondu, u(15, 35), u(0, 6)))
    t = np.radians(u(20, 70))                  # turnout of the working knee
    P.leg("r", flex=60, abd=40, knee=120)      # IK start
    P.foot_at("r", (-u(0.03, 0.08), u(-0.02, 0.06), u(0.04, 0.1)), (-sin(t), 0.2, cos(t)),
              anchor="left_knee")
    arm = u.pick(1, 1, 2, 1)
    _port_de_bras(P, "l", u, arm)
    _port_de_bras(P, "r", u, np.where(u.chance(0.7), arm, u.pick(0, 1, 1, 1, 0)))
    return P.build(rng)


def developpe(rng, n):
    """The right leg extended, the knee straight or nearly: anywhere from devant (in front) round to
    à la seconde (to the side) and a little behind it, from 40 degrees to above the hip (a
    développé, a grand battement, a rond de jambe en l'air), on a straight or bent standing leg; the
    torso leans away from a high leg."""
    u, P = Draw(rng, n), Pose(n, rng)
    az = np.radians(u(0, 100))                # the leg's way round: 0 in front, 90 to the side
    h = np.radians(u(40, 120))                # its angle from hanging
    high = np.maximum(np.degrees(h) - 70.0, 0.0)
    side, ahead = sin(az), cos(az)
    P["pitch"] = u(-4, 5) - 0.2 * high * np.maximum(ahead, 0.0)
    P["roll"] = -(u(0, 6) + 0.2 * high) * side                        # the working hip rides up
    P["spine_flex"] = u(-8, 5)
    P["spine_side"] = (u(0, 10) + 0.3 * high) * side + u(-4, 4)        # the chest away from the leg
    P["spine_twist"] = u(-12, 12)
    fondu = u.chance(0.3)
    P.leg("l", flex=P["pitch"] + u(-3, 3), abd=u(0, 5) - P["roll"], rot=-u(20, 45),
          knee=np.where(fondu, u(15, 40), u(0, 6)))
    flex = np.degrees(arctan2(sin(h) * ahead, cos(h)))
    abd = np.degrees(arcsin(np.clip(sin(h) * side, -1.0, 1.0)))
    P.leg("r", flex=P["pitch"] + flex, abd=abd + P["roll"], rot=-u(15, 50), knee=u(0, 15))
    arm = u.pick(3, 1, 1)                     # both in second / the working side's in fifth / in first
    _port_de_bras(P, "l", u, np.choose(arm, [2, 2, 1]))
    _port_de_bras(P, "r", u, np.choose(arm, [2, 3, 1]))
    return P.build(rng)


def port_de_bras(rng, n):
    """Bending the body with the arms: back (cambré, the arms in fifth or in second), to the side
    (the right arm arcing over the head) or forward from the hips, the feet in first or fifth, or
    the right foot in a pointe tendue (in front, to the side or behind)."""
    u, P = Draw(rng, n), Pose(n, rng)
    v = u.pick(3, 2, 1)                       # back / to the side / forward
    P["pitch"] = np.choose(v, [-u(0, 12), u(-3, 3), u(40, 80)])
    P["spine_flex"] = np.choose(v, [-u(12, 35), u(-5, 5), u(10, 35)])
    P["spine_side"] = np.where(v == 1, u(15, 35), u(-5, 5))
    P["roll"], P["spine_twist"] = u(-3, 3), u(-15, 15)
    floor = _ballet_feet(P, u, np.where(u.chance(0.5), 1, 5), u(0, 6), u(45, 70))
    way = u.pick(1, 1, 1)                     # the tendue in front / to the side / behind
    reach = u(0.3, 0.45)
    tendue = u.chance(0.3)
    P.foot_at("r", (np.choose(way, [-0.02, -reach, -0.02]), floor + u(0.04, 0.08), np.choose(way, [reach, 0.0, -reach])),
              (-0.3, 0.2, 1.0), where=tendue)
    up = u.chance(0.6)
    fifth_or = np.where(up, 3, np.where(v == 2, 0, 2))    # fifth, else second (bras bas bending forward)
    _port_de_bras(P, "l", u, np.where(v == 1, np.where(up, 0, 4), fifth_or))
    _port_de_bras(P, "r", u, np.where(v == 1, 3, fifth_or))
    return P.build(rng)


def ballet_step(rng, n):
    """Ballet's travelling steps and small jumps: a jeté or a sissonne in the air (the legs apart in
    front and behind, or to the sides), a glissade, chassé or pas de bourrée on the floor; the knees
    soft to well bent, the legs turned out, the arms mostly in second."""
    u, P = Draw(rng, n), Pose(n, rng)
    v = u.pick(2, 1, 2)                       # jeté (front/back) / to the side / on the floor
    P["pitch"] = np.where(v == 0, u(-5, 15), u(-5, 8))
    P["roll"], P["spine_side"], P["spine_twist"] = u(-6, 6), u(-8, 8), u(-20, 20)
    P["spine_flex"] = u(-12, 8)
    front, back = u(15, 80), u(5, 40)
    P.leg("r", flex=P["pitch"] + front, abd=u(0, 15), rot=-u(15, 45), knee=u(0, 60), where=v == 0)
    P.leg("l", flex=P["pitch"] - back, abd=u(0, 15), rot=-u(15, 45), knee=u(5, 70), where=v == 0)
    for s in SIDES:
        sg = SIGN[s]
        P.leg(s, flex=P["pitch"] + u(-10, 15), abd=u(20, 50) - sg * P["roll"], rot=-u(15, 45), knee=u(0, 50),
              where=v == 1)
        P.leg(s, flex=P["pitch"] + u(-15, 30), abd=u(2, 25) - sg * P["roll"], rot=-u(15, 45), knee=u(10, 55),
              where=v == 2)
    arm = u.pick(4, 1, 1, 1)                  # second / first / demi-seconde / one in fifth
    _port_de_bras(P, "l", u, np.choose(arm, [2, 1, 4, 2]))
    _port_de_bras(P, "r", u, np.choose(arm, [2, 1, 4, 3]))
    return P.build(rng)
