"""The synthesised library: draw every family, keep what the joint limits
accept, normalise the facing and add each posture's mirror image."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..body import JOINT_INDEX as J, JOINTS, mirror
from ..limits import within_limits
from .families import FAMILIES, FAMILY_TABLE
from .numerics import norm

MIN_LEFT = 0.2      # facing needs the hip and shoulder lines off the vertical (of 2.0 at most)
MAX_ROUNDS = 60     # redraws of postures that break a limit, before giving up


def acceptable(joints: np.ndarray) -> np.ndarray:
    """The postures the library keeps: finite, within core.limits, facing defined."""
    joints = np.asarray(joints)
    ok = np.all(np.isfinite(joints), axis=(-2, -1))
    ok &= within_limits(joints)
    return ok & (horizontal_left(joints) >= MIN_LEFT)


def _left(joints):
    """CONTRACT §1's left before it is made horizontal: unit hip line + unit shoulder line."""
    def unit(v):
        return v / np.maximum(norm(v), 1e-12)[..., None]
    return (unit(joints[..., J["left_hip"], :] - joints[..., J["right_hip"], :])
            + unit(joints[..., J["left_shoulder"], :] - joints[..., J["right_shoulder"], :]))


def horizontal_left(joints: np.ndarray) -> np.ndarray:
    """|left| on the floor plane before normalising (CONTRACT §1); 0 would leave facing undefined."""
    left = _left(np.asarray(joints, dtype=np.float64))
    return np.sqrt(left[..., 0] ** 2 + left[..., 2] ** 2)


def normalise(joints: np.ndarray) -> np.ndarray:
    """core.body.normalise_facing (pelvis to the origin, facing +Z) in exact arithmetic.

    The same definition, but the yaw's cosine and sine are the facing
    direction's own z and x, so no trigonometry (and no einsum) is needed and
    the bits do not depend on numpy's choice of loop.
    """
    centred = joints - joints[:, J["pelvis"]:J["pelvis"] + 1, :]
    left = _left(centred)
    h = np.sqrt(left[:, 0] ** 2 + left[:, 2] ** 2)
    lx, lz = left[:, 0] / h, left[:, 2] / h
    fx, fz = (-lz)[:, None], lx[:, None]                       # forward = left x up
    x, z = centred[:, :, 0], centred[:, :, 2]
    return np.stack([fz * x - fx * z, centred[:, :, 1], fx * x + fz * z], axis=-1)


def family_counts(count: int) -> dict:
    """How many postures each family gets: proportional to its weight, in mirrored pairs."""
    w = np.array([weight for _, _, weight in FAMILY_TABLE])
    pairs = count // 2
    exact = pairs * w / w.sum()
    n = np.floor(exact).astype(int)
    for i in np.argsort(-(exact - n), kind="stable")[: pairs - n.sum()]:   # largest remainders
        n[i] += 1
    return {name: 2 * int(k) for name, k in zip(FAMILIES, n)}


def _draw_family(index: int, fn, n: int, seed: int) -> np.ndarray:
    """n valid postures of one family (its own random stream: families are independent)."""
    rng = np.random.default_rng([seed, index])
    joints = fn(rng, n)
    ok = acceptable(joints)
    for _ in range(MAX_ROUNDS):
        bad = np.flatnonzero(~ok)
        if bad.size == 0:
            return joints
        joints[bad] = fn(rng, bad.size)
        ok[bad] = acceptable(joints[bad])
    raise RuntimeError(f"synthesis: family {FAMILIES[index]!r} keeps breaking the joint limits")


@dataclass(frozen=True)
class SyntheticPostures:
    """The synthesised library: joints (N, 14, 3) facing +Z, pelvis at the origin."""

    joints: np.ndarray
    family: np.ndarray
    mirror_index: np.ndarray
    FAMILIES: ClassVar[tuple] = FAMILIES

    def __len__(self) -> int:
        return len(self.joints)

    def counts(self) -> dict:
        return {name: int(np.sum(self.family == name)) for name in self.FAMILIES}


def synthesize(count: int = 30000, seed: int = 0) -> SyntheticPostures:
    """The built-in posture library: `count` postures (even), `seed` >= 0, deterministic."""
    if count < 0 or seed < 0:
        raise ValueError("count and seed must be non-negative")
    joints, family, mirror_of = [], [], []
    start = 0
    for index, ((name, fn, _), n) in enumerate(zip(FAMILY_TABLE, family_counts(count).values())):
        if n == 0:
            continue
        half = n // 2
        drawn = normalise(_draw_family(index, fn, half, seed))
        joints += [drawn, mirror(drawn)]
        family.append(np.full(n, name))
        mirror_of.append(start + np.concatenate([np.arange(half) + half, np.arange(half)]))
        start += n
    if not joints:
        return SyntheticPostures(np.zeros((0, len(JOINTS), 3)), np.zeros(0, dtype="<U1"), np.zeros(0, int))
    return SyntheticPostures(np.concatenate(joints), np.concatenate(family), np.concatenate(mirror_of))
