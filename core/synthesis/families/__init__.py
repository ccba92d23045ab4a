"""The 57 posture families, grouped by kind.

Each family is a function (rng, n) -> n postures (n, 14, 3), in any facing,
that draws joint angles around a few key poses or along a whole motion. Sided
poses are drawn one way round (usually right-handed / right leg working);
synthesize() adds the mirror image of every posture.
"""

from .dance import (arabesque, attitude, ballet_position, ballet_step, dance, developpe, passe, plie,
                    port_de_bras)
from .locomotion import climb, run, side_step, stairs, turn, walk, walk_back, walk_turn
from .sitting_lying import crouch, kneel_both, kneel_one, lie_prone, lie_side, lie_supine, sit_chair, sit_floor
from .sport import dribble, guard, jump_air, jump_land, jump_takeoff, kick, punch, shoot, throw
from .standing import (arms_crossed, arms_raised, bend_over, carry_front, carry_shoulder, contrapposto, hands_on_hips,
                       idle, lean, phone, pick_up, point, reach_down, reach_forward, reach_up, stand)
from .yoga_taichi import (taichi_bow, taichi_horse, taichi_single_whip, yoga_tree, yoga_warrior1, yoga_warrior2,
                          yoga_warrior3)

# (name, function, weight): the common poses weigh more. The order is part of the
# output: each family draws from a random stream seeded by its index here.
FAMILY_TABLE = (
    ("stand", stand, 2.0),
    ("contrapposto", contrapposto, 1.0),
    ("idle", idle, 1.5),
    ("walk", walk, 7.0),
    ("walk_turn", walk_turn, 2.0),
    ("walk_back", walk_back, 1.0),
    ("side_step", side_step, 1.0),
    ("run", run, 3.5),
    ("turn", turn, 0.7),
    ("stairs", stairs, 1.2),
    ("climb", climb, 0.6),
    ("dribble", dribble, 2.5),
    ("shoot", shoot, 1.0),
    ("sit_chair", sit_chair, 1.8),
    ("sit_floor", sit_floor, 1.0),
    ("kneel_one", kneel_one, 0.7),
    ("kneel_both", kneel_both, 0.7),
    ("crouch", crouch, 1.0),
    ("lie_supine", lie_supine, 0.6),
    ("lie_prone", lie_prone, 0.6),
    ("lie_side", lie_side, 0.6),
    ("jump_takeoff", jump_takeoff, 0.7),
    ("jump_air", jump_air, 0.7),
    ("jump_land", jump_land, 0.7),
    ("reach_up", reach_up, 0.6),
    ("reach_forward", reach_forward, 0.6),
    ("reach_down", reach_down, 0.8),
    ("pick_up", pick_up, 0.8),
    ("arms_raised", arms_raised, 0.6),
    ("arms_crossed", arms_crossed, 0.6),
    ("hands_on_hips", hands_on_hips, 0.6),
    ("point", point, 0.6),
    ("carry_front", carry_front, 0.8),
    ("carry_shoulder", carry_shoulder, 0.6),
    ("throw", throw, 0.6),
    ("kick", kick, 0.6),
    ("punch", punch, 0.6),
    ("guard", guard, 0.6),
    ("dance", dance, 0.7),
    ("ballet_position", ballet_position, 0.6),
    ("plie", plie, 0.6),
    ("arabesque", arabesque, 0.6),
    ("attitude", attitude, 0.6),
    ("passe", passe, 0.6),
    ("yoga_tree", yoga_tree, 0.6),
    ("yoga_warrior1", yoga_warrior1, 0.6),
    ("yoga_warrior2", yoga_warrior2, 0.6),
    ("yoga_warrior3", yoga_warrior3, 0.6),
    ("taichi_horse", taichi_horse, 0.6),
    ("taichi_bow", taichi_bow, 0.6),
    ("taichi_single_whip", taichi_single_whip, 0.6),
    ("phone", phone, 1.0),
    ("lean", lean, 0.8),
    ("bend_over", bend_over, 0.7),
    ("developpe", developpe, 0.6),
    ("port_de_bras", port_de_bras, 0.6),
    ("ballet_step", ballet_step, 0.8),
)
FAMILIES = tuple(name for name, _, _ in FAMILY_TABLE)
