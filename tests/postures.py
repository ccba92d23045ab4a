"""Small random postures for tests: a fixed skeleton, random limb directions within the joint limits."""

import numpy as np

from core.body import JOINT_INDEX as J, SEGMENTS
from core.limits import within_limits

LENGTHS = {"torso": 0.5, "upper_arm": 0.3, "lower_arm": 0.26, "upper_leg": 0.44, "lower_leg": 0.42}
GIRDLE = {"left_shoulder": ("neck", [0.18, -0.03, 0.0]), "right_shoulder": ("neck", [-0.18, -0.03, 0.0]),
          "left_hip": ("pelvis", [0.1, -0.02, 0.0]), "right_hip": ("pelvis", [-0.1, -0.02, 0.0])}


def segment_length(name):
    return LENGTHS[name.split("_", 1)[1] if name != "torso" else "torso"]


def _unit(v):
    return v / np.linalg.norm(v)


def random_posture(rng, spread=0.6):
    """A posture facing roughly +Z, limbs hanging with random deviations of about `spread` radians."""
    while True:
        p = np.zeros((14, 3))
        p[J["neck"]] = _unit([rng.normal(0, 0.1), 1.0, rng.normal(0, 0.15)]) * LENGTHS["torso"]
        for joint, (anchor, offset) in GIRDLE.items():
            p[J[joint]] = p[J[anchor]] + np.array(offset) + rng.normal(0, 0.01, 3)
        for name, parent, child in SEGMENTS[1:]:
            down = np.array([0.0, -1.0, 0.0])
            if "lower_leg" in name:  # shank: behind the thigh's line (knees bend backward)
                thigh = _unit(p[J[parent]] - p[J[parent.replace("knee", "hip")]])
                d = thigh + np.array([0, 0, -abs(rng.normal(0, spread))]) + rng.normal(0, 0.1, 3)
            else:
                d = down + rng.normal(0, spread, 3)
            p[J[child]] = p[J[parent]] + _unit(d) * segment_length(name)
        if within_limits(p):
            return p


def random_postures(n, seed=0, spread=0.6):
    rng = np.random.default_rng(seed)
    return np.array([random_posture(rng, spread) for _ in range(n)])
