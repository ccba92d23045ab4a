"""The kinematic skeleton: an average adult's proportions, the couplings real
bodies have, and the joint angles (degrees of freedom) a posture is drawn in.

An average adult of height H = 1.75 m. Segment lengths are joint centre to
joint centre, from the segment-length ratios of Drillis & Contini (1966) as
tabulated by Winter ("Biomechanics and Motor Control of Human Movement",
Fig. 4.1): hip (greater trochanter) 0.530H, shoulder 0.818H, thigh 0.245H,
shank 0.246H, forearm 0.146H. The skin landmarks sit outside the joint
centres, so the widths are narrowed: the shoulder joints are about 0.38 m
apart (biacromial breadth 0.259H = 0.45 m less the deltoids) and the hip
joints about 0.19 m apart (hip breadth 0.191H is the outer width).

Conventions (core/body.py): Y up, the body faces +Z with its left toward +X.
"""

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
