"""Gaits as full cycles: walking (forward, backward, turning), running and
side-stepping, and the stair curves.

A phase runs along the cycle, both legs coupled half a cycle apart; the
stance and swing profiles of hip and knee change with the speed (slow,
normal, brisk walks; jogging to sprinting), the pelvis turns and drops above
the legs, and the chest and the arms swing against them.
"""

import numpy as np

from .numerics import apply, arcsin, arctan2, cos, sin, transpose
from .rotations import pelvis_rotation
from .sampling import bump, within
from .skeleton import HIP_HALF, SIDES, SIGN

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
STAIR_PCT = np.array([0, 10, 20, 30, 40, 50, 60, 65, 70, 80, 90, 100]) / 100.0
UP_THIGH = np.array([58, 52, 40, 27, 15, 6, 3, 10, 28, 52, 62, 58], dtype=float)
UP_KNEE = np.array([62, 55, 40, 24, 12, 8, 15, 38, 70, 95, 85, 62], dtype=float)
DOWN_THIGH = np.array([14, 12, 10, 9, 12, 17, 24, 28, 32, 33, 25, 14], dtype=float)
DOWN_KNEE = np.array([8, 22, 32, 38, 50, 68, 85, 92, 95, 80, 35, 8], dtype=float)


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


def aim_leg(P, s, thigh, heading=0.0, out=0.0, rot=0.0, knee=0.0, where=None):
    """Leg s with its thigh `thigh` degrees forward of the vertical in the direction `heading`
    (degrees from straight ahead toward the left) and tilted `out` degrees outward across it,
    whatever the pelvis's yaw, pitch and roll: the legs of a gait swing along the direction of
    travel while the pelvis turns and tips above them. Hip rotation and knee flexion as in P.leg;
    set the pelvis first."""
    n, sg = P.n, SIGN[s]
    th, hd, al = (np.radians(np.broadcast_to(np.asarray(v, dtype=np.float64), (n,))) for v in (thigh, heading, out))
    f, o, sh, ch = sin(th), sg * sin(al), sin(hd), cos(hd)
    hx, hz = f * sh + o * ch, f * ch - o * sh
    d = np.stack([hx, -np.sqrt(np.maximum(1.0 - hx * hx - hz * hz, 0.0)), hz], -1)
    r = pelvis_rotation({k: np.radians(P.a[k]) for k in ("yaw", "pitch", "roll", "spin")})
    local = apply(transpose(r), d)
    abd = np.degrees(arcsin(np.clip(sg * local[:, 0], -1.0, 1.0)))
    flex = np.degrees(arctan2(local[:, 2], -local[:, 1]))
    P.leg(s, flex=flex, abd=abd, rot=rot, knee=knee, where=where)


def out_for(x, s, height=0.84):
    """The outward tilt (degrees) that puts leg s's ankle at x (m, +left) below the pelvis."""
    return np.degrees(arctan2(SIGN[s] * x - HIP_HALF, np.broadcast_to(height, np.shape(x))))


def walk_gait(P, u, phase, speed, where=None, lean=None, heading=None, rot=None, rough=None, crouch=0.0,
              backward=False, bank=0.0):
    """Walking legs and pelvis at `speed` m/s; returns each leg's swing cue for the opposite arm
    (1 about this leg's heel strike, -1 half a cycle later).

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
    leaning (negative: to the left, into a left turn).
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
    turn_a = np.maximum(4.0 + 2.5 * sf, 1.5) * u(0.7, 1.3)
    drop_a = np.maximum(4.0 + 1.5 * sf, 1.5) * u(0.7, 1.3)
    c1 = cos(2 * np.pi * phase)
    roll = -drop_a * sin(2 * np.pi * (phase + 0.08)) * (-1.0 if backward else 1.0) + bank
    P.set("yaw", turn_a * c1, where)
    P.set("pitch", lean + 1.5 * cos(4 * np.pi * (phase - 0.45)), where)
    P.set("roll", roll, where)
    P.set("spine_twist", -turn_a * u(1.3, 1.8) * c1 + u(-3, 3), where)
    P.set("spine_side", 1.2 * (roll - bank) + u(-2, 2), where)
    P.set("spine_flex", u(-3, 4), where)
    swing = {}
    for s, off in (("r", 0.0), ("l", 0.5)):
        ph = (phase + off) % 1.0
        t = _stance_warp(1.0 - ph if backward else ph, stance, _WALK_STANCE)
        T, K = np.interp(t, _WALK_PCT, _WALK_THIGH), np.interp(t, _WALK_PCT, _WALK_KNEE)
        # the opposite arm is most forward about this leg's heel strike
        swing[s] = cos(2 * np.pi * (t - lag))
        th = mean + a_hip * (0.8 if backward else 1.0) * (T - _WALK_THIGH_MEAN)
        kn = 4.0 + (K - 4.0) * np.where(t < 0.42, a_load, a_swing) + soft * (t < _WALK_STANCE)
        if backward:
            th = th + 3.0
            kn = kn + u(2, 10) * (t < _WALK_STANCE)
        # uneven ground: the stance knee softer, the swing foot lifted higher
        kn = kn + rough * (u(0, 6) + u(0, 15) * bump(t, 0.72, 0.1))
        th = th + rough * u(0, 8) * bump(t, 0.85, 0.1)
        kn = kn + crouch
        aim_leg(P, s, th, heading[s], u(-4, 1), rot[s], kn, where)
    return swing


def swing_arms(P, u, swing, amp, where=None, mean=None, bend=None):
    """Arms swinging with the opposite legs: swing[s] is leg s's (-1 back .. 1 forward). The arm
    swings mostly behind the trunk's line (Murray 1967: ~-20..+8 at a normal walk) and the elbow
    bends more on the forward swing."""
    mean = u(-9, -2) if mean is None else mean
    elbow = u(12, 30)
    bend = u(10, 25) if bend is None else bend
    for s, other in (("l", "r"), ("r", "l")):
        c = swing[other]
        P.arm_fa(s, flex=mean + amp * c, abd=u(3, 18), r=u(0, 30), elbow=elbow + bend * 0.5 * (1.0 + c),
                 where=where)


def walk_arm_carriage(P, u, swing, speed, where=None):
    """How people carry their arms walking: swinging, barely swinging, one hand busy (a phone, a bag,
    a pocket), or both (pockets, behind the back, folded)."""
    sf = (speed - 1.3) / 0.6
    amp = np.maximum(14.0 + 8.0 * sf, 5.0) * u(0.6, 1.4)
    k = u.pick(7, 2, 3, 1)     # swing / barely / the right hand busy / both hands busy
    swing_arms(P, u, swing, amp, where=within(where, k <= 2), bend=np.maximum(10.0 + 8.0 * sf, 3.0) * u(0.7, 1.4))
    swing_arms(P, u, swing, amp * u(0.15, 0.4), where=within(where, k == 1), bend=u(3, 10))
    busy = u.pick(2, 2, 2, 1)  # phone in front / bag in the hand / hand in the pocket / a cup in front
    r_busy = within(where, k == 2)
    P.arm("r", e=u(20, 40), p=u(10, 40), elbow=u(70, 100), where=r_busy)      # IK start
    P.arm_to("r", (-u(0.05, 0.15), -u(0.25, 0.35), u(0.22, 0.32)), (-0.5, -1.0, 0.0), where=r_busy & (busy == 0))
    P.arm("r", e=u(8, 18), p=u(70, 100), r=u(-10, 10), elbow=u(0, 10), where=r_busy & (busy == 1))
    P.arm_to("r", (-u(0.15, 0.19), u(-0.06, 0.0), u(0.03, 0.08)), (-1.0, 0.0, -0.4),
             anchor="pelvis", frame="pelvis", where=r_busy & (busy == 2))
    P.arm_to("r", (-u(0.12, 0.22), -u(0.3, 0.4), u(0.2, 0.3)), (-1.0, -0.6, -0.2), where=r_busy & (busy == 3))
    both = within(where, k == 3)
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


def walk_with_arms(P, u, phase, speed, where=None):
    """Walking legs and pelvis with the arms swinging (families add what the hands hold); the
    family's lean of the trunk (pitch, spine_flex, spine_side: against a load) is kept."""
    pitch, flex, side = P["pitch"].copy(), P["spine_flex"].copy(), P["spine_side"].copy()
    swing = walk_gait(P, u, phase, speed, where=where, lean=pitch)
    P.set("spine_flex", flex, where)
    P.set("spine_side", side + 1.2 * P["roll"], where)
    amp = np.maximum(14.0 + 8.0 * (speed - 1.3) / 0.6, 5.0) * u(0.6, 1.4)
    swing_arms(P, u, swing, amp, where=where)


def run_gait(P, u, phase, b, where=None, lean=None):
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
    c1 = cos(2 * np.pi * phase)
    turn_a, drop_a = u(2, 6), u(3, 7)
    P.set("yaw", turn_a * c1, where)
    P.set("pitch", lean + 1.5 * cos(4 * np.pi * (phase - 0.2)), where)
    roll = -drop_a * sin(2 * np.pi * (phase + 0.05))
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
        aim_leg(P, s, th, 0.0, u(-3, 2), u(-8, 6), kn, where)
    return swing


def run_arms(P, u, swing, b, where=None):
    """Running arms: bent ~90 degrees, pumping with the opposite legs, wider the faster."""
    amp = (25 + 20 * b) * u(0.8, 1.2)
    mean, el = u(-12, 0), u(70, 100) - 5 * b
    for s, other in (("l", "r"), ("r", "l")):
        c = swing[other]
        P.arm_fa(s, flex=mean + amp * c, abd=u(8, 20), r=u(10, 40), elbow=el + 12 * c, where=where)


def side_gait(P, u, phase, where=None, low=None, cross=None):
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
    thigh_r = np.where(cross, np.where(front, 1.0, -1.0) * u(10, 22) * bump(phase, 0.45, 0.25), 0.0)
    P.set("yaw", np.where(cross, -np.where(front, 1.0, -1.0) * u(8, 20) * bump(phase, 0.45, 0.3), u(-4, 4)),
          where)
    P.set("spine_twist", -0.8 * P["yaw"] + u(-4, 4), where)
    h = 0.86 - np.radians(knee) * 0.15
    lift_l = u(15, 35) * bump(phase, 0.8, 0.1)
    lift_r = u(15, 35) * bump(phase, 0.27, 0.1)
    aim_leg(P, "l", 0.45 * knee + 0.5 * lift_l + u(-3, 3), 0.0, out_for(x_l, "l", h), u(-15, 5),
             knee + lift_l, where)
    aim_leg(P, "r", 0.45 * knee + 0.5 * lift_r + thigh_r, 0.0, out_for(x_r, "r", h), u(-15, 5),
             knee + lift_r, where)
    return {"l": (x_l - W / 4) / (W / 4), "r": (x_r + W / 4) / (W / 4)}
