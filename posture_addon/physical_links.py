"""The lines of the drawn skeleton: the nine segments plus the girdles (neck-shoulders, pelvis-hips)."""

from ..core.body import SEGMENTS

LINKS = tuple((p, c) for _, p, c in SEGMENTS) + (
    ("neck", "left_shoulder"), ("neck", "right_shoulder"), ("pelvis", "left_hip"), ("pelvis", "right_hip"))
