"""Kinematics of the skeleton: two-bone IK for a limb, and the forward
kinematics that turns a Pose's joint angles and targets into the 14 joints."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..body import JOINTS
from .numerics import apply, arccos, arctan2, cos, dot, mm, norm, sin, transpose, unit, vec
from .rotations import flex_abd_to_swing, pelvis_rotation, rx, ry, rz, swing_rotation
from .skeleton import (ANGLE_KEYS, GIRDLE_IN, GIRDLE_RISE, HIP_DROP, JITTER_DEG, JITTER_M, MAX_HINGE, NAME,
                       PROTRACTION, SHOULDER_DROP, SHRUG_RISE, SIDES, SIGN, SPINE_HIP_COUPLING)

if TYPE_CHECKING:
    from .pose import Pose


def two_bone(root, target, pole, l1, l2):
    """Analytic two-bone IK: the middle joint bends toward `pole`; l1, l2 the bones' lengths (n,).

    The target is pulled in to what the chain can reach, and no nearer than
    the hinge's MAX_HINGE allows: lengths stay exact, hinges stay in range.
    """
    v = target - root
    a = unit(v)
    d_min = np.sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * cos(np.radians(MAX_HINGE)))
    d = np.clip(norm(v), d_min, (l1 + l2) * (1.0 - 1e-9))
    cos_b = np.clip((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d), -1.0, 1.0)
    side = pole - dot(pole, a)[:, None] * a
    # a pole along the limb says nothing: bend forward (or, failing that, up)
    fallback = np.cross(a, np.array([1.0, 0.0, 0.0]))
    fallback = np.where(norm(fallback)[:, None] > 1e-3, fallback, np.cross(a, np.array([0.0, 0.0, 1.0])))
    side = np.where(norm(side)[:, None] > 1e-6, side, fallback)
    side = unit(side)
    mid = root + l1[:, None] * (cos_b[:, None] * a + np.sqrt(1.0 - cos_b * cos_b)[:, None] * side)
    end = mid + l2[:, None] * unit(root + d[:, None] * a - mid)
    return mid, end


def forward_kinematics(P: Pose, rng) -> np.ndarray:
    """P's postures as joints (n, 14, 3), every angle and target jittered
    (JITTER_DEG, JITTER_M), with each posture's own body (P.body): the legs hang off the pelvis, the chest off the
    pelvis and the hips' flexion, the arms off the chest; a limb's IK targets
    override its angles where they apply."""
    n, body = P.n, P.body
    a = {k: np.radians(P.a[k] + rng.normal(0.0, JITTER_DEG, n)) for k in ANGLE_KEYS}
    for s in SIDES:   # the jitter must not bend a hinge the wrong way
        a[f"{s}_elbow"] = np.clip(a[f"{s}_elbow"], 0.0, np.radians(MAX_HINGE))
        a[f"{s}_knee"] = np.clip(a[f"{s}_knee"], np.radians(-5.0), np.radians(MAX_HINGE))
    eye = np.broadcast_to(np.eye(3), (n, 3, 3))
    r_pel = pelvis_rotation(a)
    frames = {"world": eye, "heading": ry(a["yaw"]), "pelvis": r_pel}
    pos = {"pelvis": np.zeros((n, 3))}

    def ik(specs, root, l1, l2, mid_old, end_old):
        mid, end = mid_old, end_old
        for anchor, offset, frame, pole, pole_frame, where in specs:
            offset = offset + rng.normal(0.0, JITTER_M, offset.shape)
            target = pos[anchor] + apply(frames[frame], offset)
            m, e = two_bone(root, target, apply(frames[pole_frame], pole), l1, l2)
            mid = np.where(where[:, None], m, mid)
            end = np.where(where[:, None], e, end)
        return mid, end

    # legs: hips hang off the pelvis; angles first, then feet put by IK
    # (which may be anchored to an angle-driven leg, e.g. a kneeling knee)
    thighs = {}
    for s in SIDES:
        sg = SIGN[s]
        hip = apply(r_pel, vec(n, (sg * body["hip_half"], -HIP_DROP, 0.0)))
        e, p = flex_abd_to_swing(a[f"{s}_hip_flex"], a[f"{s}_hip_abd"], sg)
        r_th = mm(mm(r_pel, swing_rotation(e, p, sg)), ry(-sg * a[f"{s}_hip_rot"]))
        k = a[f"{s}_knee"]
        knee = hip + body["thigh"][:, None] * apply(r_th, vec(n, (0.0, -1.0, 0.0)))
        ankle = knee + body["shank"][:, None] * apply(r_th, np.stack([np.zeros(n), -cos(k), -sin(k)], -1))
        pos[f"{NAME[s]}_hip"], pos[f"{NAME[s]}_knee"], pos[f"{NAME[s]}_ankle"] = hip, knee, ankle
    for s in SIDES:
        hip = pos[f"{NAME[s]}_hip"]
        knee, ankle = ik(P.leg_ik[s], hip, body["thigh"], body["shank"], pos[f"{NAME[s]}_knee"], pos[f"{NAME[s]}_ankle"])
        pos[f"{NAME[s]}_knee"], pos[f"{NAME[s]}_ankle"] = knee, ankle
        thighs[s] = apply(transpose(r_pel), unit(knee - hip))

    # the spine bends a little with the hips (lumbo-pelvic rhythm)
    hip_flex = 0.5 * (arctan2(thighs["l"][:, 2], -thighs["l"][:, 1]) + arctan2(thighs["r"][:, 2], -thighs["r"][:, 1]))
    spine_flex = a["spine_flex"] + SPINE_HIP_COUPLING * np.maximum(hip_flex, 0.0)
    r_ch = mm(mm(mm(r_pel, rx(spine_flex)), rz(-a["spine_side"])), ry(a["spine_twist"]))
    frames["chest"] = r_ch
    pos["neck"] = apply(r_ch, vec(n, (0.0, body["torso"], 0.0)))

    # arms: shoulders hang off the chest and ride up with the arm
    base = {s: pos["neck"] + apply(r_ch, vec(n, (SIGN[s] * body["shoulder_half"], -SHOULDER_DROP, 0.0)))
            for s in SIDES}
    for s in SIDES:
        pos[f"{NAME[s]}_shoulder"] = base[s]

    def girdle(s, e, p):
        sg = SIGN[s]
        g = np.clip((e - np.radians(60.0)) / np.radians(120.0), 0.0, 1.0)
        g = g * g * (3.0 - 2.0 * g)  # smoothstep: most of the shrug comes above the horizontal
        fwd = PROTRACTION * sin(e) * cos(p)
        shift = np.stack([-sg * GIRDLE_IN * g,
                          GIRDLE_RISE * g + SHRUG_RISE * np.clip(P.shrug[s], 0.0, 1.0),
                          np.where(fwd > 0, fwd, 0.3 * fwd)], -1)   # retraction (arm back) is smaller
        return base[s] + apply(r_ch, shift)

    for s in SIDES:
        sg = SIGN[s]
        e, p, f = a[f"{s}_sh_e"], a[f"{s}_sh_p"], a[f"{s}_elbow"]
        shoulder = girdle(s, e, p)
        r_up = mm(mm(r_ch, swing_rotation(e, p, sg)), ry(-sg * a[f"{s}_sh_r"]))
        elbow = shoulder + body["upper_arm"][:, None] * apply(r_up, vec(n, (0.0, -1.0, 0.0)))
        wrist = elbow + body["forearm"][:, None] * apply(r_up, np.stack([np.zeros(n), -cos(f), sin(f)], -1))
        for anchor, offset, frame, pole, pole_frame, where in P.arm_ik[s]:
            offset = offset + rng.normal(0.0, JITTER_M, offset.shape)
            target = pos[anchor] + apply(frames[frame], offset)
            local = apply(transpose(r_ch), target - base[s])   # where the hand goes, seen from the chest
            e_t = arccos(np.clip(-unit(local)[:, 1], -1.0, 1.0))
            p_t = arctan2(sg * local[:, 0], local[:, 2])
            sh = girdle(s, e_t, p_t)
            el, wr = two_bone(sh, target, apply(frames[pole_frame], pole), body["upper_arm"], body["forearm"])
            shoulder = np.where(where[:, None], sh, shoulder)
            elbow = np.where(where[:, None], el, elbow)
            wrist = np.where(where[:, None], wr, wrist)
        pos[f"{NAME[s]}_shoulder"], pos[f"{NAME[s]}_elbow"], pos[f"{NAME[s]}_wrist"] = shoulder, elbow, wrist

    return np.stack([pos[name] for name in JOINTS], axis=1)
