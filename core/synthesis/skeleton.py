"""The kinematic skeleton: an adult's proportions and their spread over
people, the couplings real bodies have, and the joint angles (degrees of
freedom) a posture is drawn in.

The mean: an average adult of height H = 1.75 m. Segment lengths are joint centre to
joint centre, from the segment-length ratios of Drillis & Contini (1966) as
tabulated by Winter ("Biomechanics and Motor Control of Human Movement",
Fig. 4.1): hip (greater trochanter) 0.530H, shoulder 0.818H, thigh 0.245H,
shank 0.246H, forearm 0.146H. The skin landmarks sit outside the joint
centres, so the widths are narrowed: the shoulder joints are about 0.38 m
apart (biacromial breadth 0.259H = 0.45 m less the deltoids) and the hip
joints about 0.19 m apart (hip breadth 0.191H is the outer width).

Conventions (core/body.py): Y up, the body faces +Z with its left toward +X.
"""

import numpy as np

TORSO = 0.50            # pelvis -> neck: shoulder 0.818H - hip 0.530H = 0.288H
SHOULDER_HALF = 0.19    # neck -> shoulder joint, sideways
SHOULDER_DROP = 0.03    # the shoulder joints sit a little below the sternal notch
HIP_HALF = 0.095        # pelvis -> hip joint, sideways
HIP_DROP = 0.05         # the hip joints sit a little below the pelvis root
UPPER_ARM = 0.29        # shoulder -> elbow (0.186H acromion-elbow, less the acromion)
FOREARM = 0.26          # elbow -> wrist, 0.146H
THIGH = 0.43            # hip -> knee, 0.245H
SHANK = 0.43            # knee -> ankle, 0.246H

SEGMENT_LENGTHS = {
    "torso": TORSO,
    "left_upper_arm": UPPER_ARM, "right_upper_arm": UPPER_ARM,
    "left_upper_leg": THIGH, "right_upper_leg": THIGH,
    "left_lower_arm": FOREARM, "right_lower_arm": FOREARM,
    "left_lower_leg": SHANK, "right_lower_leg": SHANK,
}

# How much people differ: each posture gets its own body, every segment (and the shoulder and hip
# widths) scaled by a factor drawn around 1 with the spread of that segment's ratio to stature, so
# that no one body shape is baked into the library. The stature itself is not drawn: the library is
# compared by directions and a fitted scale, where only the proportions count. The SDs (as a share
# of the mean ratio) are rounded estimates from the ANSUR II survey's summary statistics (Gordon et
# al. 2014, US Army men and women: acromion-radiale, radiale-stylion, trochanterion and knee
# heights, sitting height, biacromial and hip breadth): each length's own CV of 4-6 %, less the
# part that follows the stature (r ~ 0.7-0.8), leaves 3-4 % for the limbs and the trunk and more
# for the widths, hip breadth most (it differs most between the sexes). Left and right are one
# person's: the same factor (real asymmetry, ~1 %, is below the jitter of the joint centres).
PROPORTION_SD = {
    "torso": 0.035, "upper_arm": 0.04, "forearm": 0.04, "thigh": 0.035, "shank": 0.04,
    "shoulder_half": 0.05, "hip_half": 0.07,
}
PROPORTION_TRUNCATE = 2.5   # factors beyond 2.5 SD are redrawn: within the population, not its outliers
MEAN_BODY = {"torso": TORSO, "upper_arm": UPPER_ARM, "forearm": FOREARM, "thigh": THIGH, "shank": SHANK,
             "shoulder_half": SHOULDER_HALF, "hip_half": HIP_HALF}

# The ankle joint with both legs straight and vertical, relative to the pelvis.
STANDING_ANKLE_Y = -(HIP_DROP + THIGH + SHANK)

# Small couplings of real bodies that a chain of independent joints lacks.
GIRDLE_RISE = 0.05      # raising the arm overhead lifts the shoulder joint (scapular upward rotation) ...
GIRDLE_IN = 0.025       # ... and draws it a little toward the neck
SHRUG_RISE = 0.04       # a deliberate shrug (carrying on the shoulder)
PROTRACTION = 0.03      # reaching forward brings the shoulder forward
SPINE_HIP_COUPLING = 0.1  # lumbo-pelvic rhythm: the spine flexes by a tenth of the hips' mean flexion

JITTER_DEG = 2.0        # the variation added to every angle, so no two postures are alike
JITTER_M = 0.01         # ... and to every hand or foot target
MAX_HINGE = 155.0       # keep knees and elbows a little inside the 160 degree limit

SIDES = ("l", "r")
SIGN = {"l": 1.0, "r": -1.0}     # +X is the body's left
NAME = {"l": "left", "r": "right"}

# The joint angles a posture is drawn in (degrees; pose.Pose says what each turns).
ARM_KEYS = ("sh_e", "sh_p", "sh_r", "elbow")
LEG_KEYS = ("hip_flex", "hip_abd", "hip_rot", "knee")
ANGLE_KEYS = (("yaw", "pitch", "roll", "spin", "spine_flex", "spine_side", "spine_twist")
              + tuple(f"{s}_{k}" for s in SIDES for k in ARM_KEYS + LEG_KEYS))


def draw_bodies(rng, n: int) -> dict:
    """n people's segment lengths (m): the mean body's, each scaled by its own factor from
    PROPORTION_SD (a normal truncated at PROPORTION_TRUNCATE SDs); `rng` None: the mean body."""
    if rng is None:
        return {k: np.full(n, v) for k, v in MEAN_BODY.items()}
    body = {}
    for key, mean in MEAN_BODY.items():
        z = rng.standard_normal(n)
        for _ in range(20):      # redraw the tails
            out = np.abs(z) > PROPORTION_TRUNCATE
            if not out.any():
                break
            z[out] = rng.standard_normal(int(out.sum()))
        body[key] = mean * (1.0 + PROPORTION_SD[key] * np.clip(z, -PROPORTION_TRUNCATE, PROPORTION_TRUNCATE))
    return body
