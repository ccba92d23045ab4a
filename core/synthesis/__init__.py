"""The built-in posture library, synthesised from a small kinematic skeleton.

The paper (Sec. 4) builds its library from motion capture; the product ships a
library that is made instead: every family of postures people take and artists
pose (standing about, walking, running, stairs, sitting, lying, picking things
up, ball games, fighting, dancing, yoga, Tai Chi...) is a short function that
draws joint angles around a few key poses, or along a whole motion, and
forward kinematics turns the angles into the 14 joints of CONTRACT §1. Nothing
here is fitted to motion capture: the numbers come from anatomy texts, from the
published normative curves of gait (Winter, Perry; Novacheck for running;
McFadyen & Winter for stairs) and from how people move. Real motion capture is
the yardstick the library is measured against (benchmarks/accuracy.py), never
its source.

Locomotion is drawn as full cycles (gait.py). Most of the library is such
everyday motion; the rarer poses have fewer postures each.

    postures = synthesize(count=30000, seed=0)
    postures.joints        # (N, 14, 3) float64, facing +Z, pelvis at the origin
    postures.family        # (N,) family name of each posture
    postures.mirror_index  # (N,) the index of each posture's left/right mirror
    postures.FAMILIES      # the family names, in order

Every posture is within core.limits.within_limits, facing-normalised (pelvis
at the origin, facing +Z: core.body.normalise_facing, computed in exact
arithmetic by normalise()), has its own body (segment lengths drawn within
the population's spread, skeleton.py), and comes with its mirror image (core.body.mirror):
each family draws half of its postures and mirrors them, so a right-handed
throw has its left-handed twin. Same seed, bit-identical output, whatever else
the process has allocated (numerics.py says how).

The modules, from the bottom up:

    skeleton     proportions and their spread over people, couplings, joint angles
    numerics     loop-independent sin, cos, products and norms
    rotations    the frames' rotations and a limb's swing
    kinematics   two-bone IK and the forward kinematics
    pose         Pose: a batch of joint angles and hand/foot targets
    sampling     random draws and the building blocks every family uses
    gait         walking, running and side-stepping cycles; stair curves
    families     the 57 families, by kind, and their weights
    library      acceptance, normalising, mirroring: synthesize()

Conventions (core/body.py): Y up, the body faces +Z with its left toward +X.
Angles are in degrees wherever a person reads or writes them.
"""

from .library import (MIN_LEFT, SyntheticPostures, acceptable, family_counts, horizontal_left, normalise,
                      synthesize)
from .families import FAMILIES
from .pose import Pose
from .skeleton import MEAN_BODY, PROPORTION_SD, PROPORTION_TRUNCATE, SEGMENT_LENGTHS, SIDES, STANDING_ANKLE_Y, \
    draw_bodies

__all__ = ["synthesize", "SyntheticPostures", "FAMILIES", "family_counts", "acceptable", "horizontal_left",
           "normalise", "MIN_LEFT", "Pose", "SEGMENT_LENGTHS", "SIDES", "STANDING_ANKLE_Y", "MEAN_BODY",
           "PROPORTION_SD", "PROPORTION_TRUNCATE", "draw_bodies"]
