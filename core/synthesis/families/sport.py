"""Sport: basketball (dribbling, shooting, passing), jumping, throwing,
kicking, boxing and the guard stances."""

import numpy as np

from ..gait import run_gait, side_gait, walk_gait
from ..pose import Pose
from ..sampling import Draw, keyframes
from ..skeleton import NAME, SIDES, SIGN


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


def _dribble_hand(P, u, s, low, ahead):
    """The hand bouncing a ball beside the foot on side s: from the top of the bounce (about the
    waist, the elbow bent) down to the end of the push (the arm nearly straight), the ball pushed
    out ahead (by up to `ahead` m) when moving forward; or, where `low`, low across the front (a
    crossover)."""
    sg = SIGN[s]
    bounce = u(0, 1)
    # from the shoulder, in the heading frame: the hand drops from 0.12-0.3 m below it to ~0.45
    drop = (1.0 - bounce) * u(0.12, 0.3) + bounce * u(0.38, 0.52)
    x = np.where(low, -sg * u(0.1, 0.35), sg * u(0.03, 0.2))
    # a speed dribble pushes the ball out ahead; a control dribble keeps it by the hip, away from a defender
    control = u.chance(0.5)
    z = np.where(low, u(0.2, 0.4), np.where(control, u(-0.15, 0.1), u(0.05, 0.15) + u(0, 1) * ahead))
    P.arm(s, e=u(20, 45), p=u(20, 70), elbow=u(40, 90))             # IK start
    # the elbow kept in by the side, pointing back: the forearm angles out to the ball
    P.arm_to(s, (x, -np.where(low, u(0.4, 0.52), drop), z), (sg * u(0.0, 0.4), -0.1, -1.0),
             anchor=f"{NAME[s]}_shoulder", frame="heading")


def dribble(rng, n):
    """Dribbling a basketball with the right hand: standing ready, walking or jogging forward, backing
    up, sliding sideways, or crossing over in front; the free arm out to shield the ball."""
    u, P = Draw(rng, n), Pose(n, rng)
    v = u.pick(2, 3, 2, 2, 2)     # ready stance / walk / jog / backward / sideways
    phase = u(0, 1)
    low = u.chance(0.35)          # low and protective, or a casual, upright dribble
    crouch = np.where(low, u(10, 25), u(0, 10))
    lean = np.where(low, u(12, 25), u(3, 12))
    swing = {s: np.zeros(n) for s in SIDES}
    _athletic_stance(P, u, where=v == 0)
    walk_swing = walk_gait(P, u, phase, u(0.7, 1.6), where=v == 1, lean=lean, crouch=crouch)
    run_swing = run_gait(P, u, phase, u(0, 0.3), where=v == 2, lean=lean)
    back_swing = walk_gait(P, u, phase, u(0.5, 1.2), where=v == 3, lean=lean + 3, crouch=crouch,
                           backward=True)
    side_swing = side_gait(P, u, phase, where=v == 4, low=low)
    for s in SIDES:
        swing[s] = np.choose(v, [swing[s], walk_swing[s], run_swing[s], back_swing[s], side_swing[s]])
    P["spine_flex"] = P["spine_flex"] + np.where(low, u(0, 10), u(0, 5))
    _dribble_hand(P, u, "r", low=u.chance(0.2), ahead=np.choose(v, [0.3, 0.5, 0.55, 0.25, 0.3]))
    k = u.pick(3, 2)   # the free arm shielding / swinging with the legs
    P.arm_fa("l", flex=u(25, 70), abd=u(15, 45), r=u(-10, 30), elbow=u(40, 100), where=k == 0)
    P.arm_fa("l", flex=u(-10, 5) + u(10, 25) * swing["r"], abd=u(8, 20), r=u(0, 30),
             elbow=u(20, 60), where=k == 1)
    return P.build(rng)


def shoot(rng, n):
    """A basketball shot and its passes: the triple-threat hold, the dip, the set point above the
    forehead, the release and follow-through (often in the air), a chest pass, an overhead catch."""
    u, P = Draw(rng, n), Pose(n, rng)
    v = u.pick(2, 2, 3, 3, 2, 1)  # hold / dip / set / release / chest pass / overhead
    air = u.chance(0.5) & ((v == 2) | (v == 3) | (v == 5))
    P["pitch"] = np.choose(v, [u(15, 35), u(10, 30), u(-5, 8), u(-8, 5), u(5, 20), u(-5, 5)])
    P["roll"], P["spine_side"], P["spine_twist"] = u(-4, 4), u(-5, 5), u(-10, 10)
    P["spine_flex"] = np.choose(v, [u(5, 20), u(0, 15), u(-8, 5), u(-10, 5), u(0, 15), u(-10, 5)])
    knee = np.choose(v, [u(30, 65), u(40, 85), u(10, 45), u(0, 25), u(15, 40), u(5, 35)])
    stand = ~air
    _athletic_stance(P, u, where=stand & (v <= 1))
    for s in SIDES:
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


def jump_takeoff(rng, n):
    """The jump's takeoff: the countermovement crouch (arms back) or the push-off (arms swinging up)."""
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
    v = u.pick(3, 2, 2, 2, 1)   # tuck / star / split leap / straight / layup
    P["pitch"] = np.choose(v, [u(0, 20), u(-5, 5), u(5, 20), u(-5, 5), u(-5, 5)])
    P["spine_flex"] = np.choose(v, [u(10, 30), u(-10, 5), u(-5, 10), u(-5, 5), u(-5, 10)])
    P["roll"], P["spine_twist"], P["spine_side"] = u(-5, 5), u(-8, 8), u(-5, 5)
    for s in SIDES:
        P.leg(s, flex=u(70, 120), abd=u(5, 20), rot=u(-20, 10), knee=u(90, 140), where=v == 0)
        P.leg(s, flex=u(0, 15) + P["pitch"], abd=u(30, 45), rot=u(-20, 0), knee=u(10, 30), where=v == 1)
        P.leg(s, flex=u(15, 35) + P["pitch"], abd=u(2, 8), rot=u(-5, 10), knee=u(45, 80), where=v == 3)
        P.arm(s, e=u(40, 90), p=u(-20, 30), r=u(20, 60), elbow=u(30, 100), where=v == 0)
        P.arm(s, e=u(130, 165), p=u(50, 85), r=u(-20, 20), elbow=u(0, 20), where=v == 1)
        P.arm(s, e=u(70, 110), p=u(40, 100), r=u(-20, 20), elbow=u(0, 30), where=v == 2)
        P.arm_fa(s, flex=u(100, 175), abd=u(0, 30), elbow=u(0, 30), where=v == 3)
    # split leap: right leg forward, left leg back (the torso leans into the leap)
    P.leg("r", flex=u(45, 100) + P["pitch"], abd=u(0, 20), rot=-u(0, 30), knee=u(0, 40), where=v == 2)
    P.leg("l", flex=-u(5, 40) + P["pitch"], abd=u(0, 20), rot=-u(0, 30), knee=u(0, 90), where=v == 2)
    P.leg("r", flex=u(70, 100), abd=u(0, 10), knee=u(70, 110), where=v == 4)
    P.leg("l", flex=u(5, 25), abd=u(0, 8), knee=u(50, 90), where=v == 4)
    P.arm_fa("r", flex=u(140, 175), abd=u(0, 20), elbow=u(5, 40), where=v == 4)
    P.arm_fa("l", flex=u(20, 70), abd=u(10, 40), elbow=u(30, 90), where=v == 4)
    return P.build(rng)


def jump_land(rng, n):
    """Landing: legs reaching for the floor, then the absorbing crouch, arms out for balance."""
    u, P = Draw(rng, n), Pose(n, rng)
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


def throw(rng, n):
    """A right-handed overhand throw: wind-up, release, follow-through (phase 0 .. 1)."""
    u, P = Draw(rng, n), Pose(n, rng)
    t = u(0, 1)
    key = (0.0, 0.5, 1.0)
    P["spine_twist"] = keyframes(u, t, key, [(-50, -30), (10, 25), (25, 40)])   # chest turned away, then through
    P["spine_flex"] = keyframes(u, t, key, [(-10, 0), (10, 25), (30, 45)])
    P["spine_side"] = keyframes(u, t, key, [(-12, -4), (-5, 5), (5, 15)])
    P["pitch"] = keyframes(u, t, key, [(-5, 5), (0, 10), (10, 20)])
    P["roll"] = u(-5, 5)
    # the left leg strides toward the target; the right leg pushes off and comes through
    P.leg("l", flex=P["pitch"] + keyframes(u, t, key, [(25, 50), (30, 45), (35, 55)]), abd=u(2, 12),
          rot=u(-10, 10), knee=keyframes(u, t, key, [(15, 40), (25, 45), (25, 50)]))
    P.leg("r", flex=P["pitch"] + keyframes(u, t, key, [(-10, 5), (-25, -10), (-25, -10)]), abd=u(2, 12),
          rot=u(-30, 0), knee=keyframes(u, t, key, [(10, 25), (25, 50), (50, 90)]))
    # throwing arm: cocked back and up, then high, then across the body
    P.arm("r", e=keyframes(u, t, key, [(80, 100), (100, 130), (50, 80)]),
          p=keyframes(u, t, key, [(110, 140), (60, 90), (-40, -15)]),
          r=keyframes(u, t, key, [(-100, -70), (-20, 20), (20, 50)]),
          elbow=keyframes(u, t, key, [(80, 110), (15, 40), (20, 45)]))
    # glove arm: pointed at the target, then tucked in
    P.arm("l", e=keyframes(u, t, key, [(70, 95), (30, 60), (15, 35)]),
          p=keyframes(u, t, key, [(10, 40), (60, 100), (90, 140)]),
          r=u(0, 40), elbow=keyframes(u, t, key, [(10, 35), (60, 100), (60, 100)]))
    return P.build(rng)


def kick(rng, n):
    """Right-leg kicks: front kick (chamber or extended), side kick, roundhouse, a football kick."""
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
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
    u, P = Draw(rng, n), Pose(n, rng)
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
