"""A batch of poses: the joint angles and hand/foot targets a family sets,
built into joints by forward kinematics."""

import numpy as np

from .kinematics import forward_kinematics
from .numerics import apply, cos, vec
from .rotations import flex_abd_to_swing, pelvis_rotation
from .skeleton import ANGLE_KEYS, ARM_KEYS, HIP_DROP, LEG_KEYS, SIDES, SIGN, draw_bodies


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

    def __init__(self, n: int, rng=None):
        """n postures, each with its own body drawn from `rng` (skeleton.draw_bodies; None: the mean)."""
        self.n = n
        self.body = draw_bodies(rng, n)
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
        for k, v in zip(ARM_KEYS, (e, p, r, elbow)):
            self.set(f"{s}_{k}", v, where)

    def arm_fa(self, s, flex, abd, r=0.0, elbow=0.0, where=None):
        """The arm by flexion (forward, < 0 back) and abduction, like a leg."""
        e, p = flex_abd_to_swing(np.radians(np.broadcast_to(flex, (self.n,))),
                                  np.radians(np.broadcast_to(abd, (self.n,))), 1.0)
        self.arm(s, np.degrees(e), np.degrees(p), r, elbow, where)

    def leg(self, s, flex, abd=0.0, rot=0.0, knee=0.0, where=None):
        for k, v in zip(LEG_KEYS, (flex, abd, rot, knee)):
            self.set(f"{s}_{k}", v, where)

    def arm_to(self, s, offset, pole, anchor="neck", frame="chest", pole_frame="chest", where=None):
        """Put the wrist at anchor + offset (in `frame`), the elbow bending toward `pole`."""
        self.arm_ik[s].append((anchor, vec(self.n, offset), frame, vec(self.n, pole), pole_frame,
                               self._mask(where)))

    def foot_at(self, s, offset, pole, anchor="pelvis", frame="world", pole_frame="pelvis", where=None):
        """Put the ankle at anchor + offset (in `frame`), the knee bending toward `pole`."""
        self.leg_ik[s].append((anchor, vec(self.n, offset), frame, vec(self.n, pole), pole_frame,
                               self._mask(where)))

    # where a hip is before any variation: families need it to put the floor
    def hip(self, s):
        r = pelvis_rotation({k: np.radians(self.a[k]) for k in ("yaw", "pitch", "roll", "spin")})
        return apply(r, vec(self.n, (SIGN[s] * self.body["hip_half"], -HIP_DROP, 0.0)))

    def floor_for(self, s, knee, foot_x, foot_z):
        """The ankle height that lets leg s reach (foot_x, ?, foot_z) with `knee` flexion."""
        hip = self.hip(s)
        k = np.radians(knee)
        thigh, shank = self.body["thigh"], self.body["shank"]
        reach2 = thigh ** 2 + shank ** 2 + 2 * thigh * shank * cos(k)
        horiz2 = (foot_x - hip[:, 0]) ** 2 + (foot_z - hip[:, 2]) ** 2
        return hip[:, 1] - np.sqrt(np.maximum(reach2 - horiz2, 0.0025))

    def build(self, rng) -> np.ndarray:
        return forward_kinematics(self, rng)
