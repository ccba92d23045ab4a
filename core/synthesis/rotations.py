"""Rotations of the skeleton's frames (stacked, n at a time; angles in radians).

A limb is raised by a swing: up by e from hanging straight down, in the
vertical plane at azimuth p. The pelvis turns by yaw, pitch, roll, then spin.
"""

import numpy as np

from .numerics import arccos, arctan2, cos, mm, sin


def rx(a):
    """About +X (the body's left axis): positive tips +Y toward +Z (bends forward)."""
    c, s, z, o = cos(a), sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def ry(a):
    """About +Y (up): positive turns +Z toward +X (turns to the left)."""
    c, s, z, o = cos(a), sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def rz(a):
    """About +Z (forward): positive turns +X toward +Y (lifts the left side)."""
    c, s, z, o = cos(a), sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def axis_angle(axis, angle):
    """Rodrigues: rotations by `angle` about unit `axis` (n, 3)."""
    c, s = cos(angle)[:, None, None], sin(angle)[:, None, None]
    x, y, z = axis[:, 0], axis[:, 1], axis[:, 2]
    zero = np.zeros_like(x)
    k = np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], -2)
    outer = axis[:, :, None] * axis[:, None, :]
    return c * np.eye(3) + s * k + (1.0 - c) * outer


def swing_rotation(e, p, sign):
    """The rotation that swings a limb hanging straight down up by `e`, in the
    vertical plane at azimuth `p` (0 forward, 90 outward, 180 backward; radians).

    A swing about a horizontal axis keeps the limb's hinge where a person
    expects it: an arm raised sideways still bends its elbow forward.
    """
    axis = np.stack([-cos(p), np.zeros_like(p), sign * sin(p)], -1)
    return axis_angle(axis, e)


def flex_abd_to_swing(flex, abd, sign):
    """Flexion (forward) then abduction (outward), in radians, as the swing's (e, p)."""
    d = np.stack([sign * sin(abd), -cos(abd) * cos(flex), cos(abd) * sin(flex)], -1)
    e = arccos(np.clip(-d[:, 1], -1.0, 1.0))
    p = arctan2(sign * d[:, 0], d[:, 2])
    return e, p


def pelvis_rotation(a):
    return mm(mm(mm(ry(a["yaw"]), rx(a["pitch"])), rz(a["roll"])), ry(a["spin"]))
