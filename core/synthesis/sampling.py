"""What every family draws with: uniform draws for a batch, smooth bumps and
key poses along a motion, standing legs and an arm at rest."""

import numpy as np

from .numerics import exp
from .skeleton import SIDES, SIGN


class Draw:
    """Uniform draws for a batch: u(lo, hi) -> (n,), u.pick(w0, w1, ...) -> variant per posture."""

    def __init__(self, rng, n):
        self.rng, self.n = rng, n

    def __call__(self, lo, hi):
        return self.rng.uniform(lo, hi, self.n)

    def pick(self, *weights):
        w = np.asarray(weights, dtype=np.float64)
        return np.searchsorted(np.cumsum(w / w.sum()), self.rng.random(self.n), side="right").clip(0, len(w) - 1)

    def chance(self, p):
        return self.rng.random(self.n) < p


def within(where, mask):
    """`mask` where `where` holds (everywhere if `where` is None)."""
    return mask if where is None else (where & mask)


def bump(phase, centre, width):
    """A smooth bump on the cycle [0, 1): 1 at `centre`, ~0.37 one `width` away."""
    d = (phase - centre + 0.5) % 1.0 - 0.5
    return exp(-(d / width) ** 2)


def keyframes(u, phase, times, ranges):
    """Key poses along a motion: each key's value drawn per posture, linear between keys."""
    values = np.stack([u(lo, hi) for lo, hi in ranges], -1)
    times = np.asarray(times, dtype=np.float64)
    i = np.clip(np.searchsorted(times, phase, side="right") - 1, 0, len(times) - 2)
    w = np.clip((phase - times[i]) / (times[i + 1] - times[i]), 0.0, 1.0)
    rows = np.arange(u.n)
    return values[rows, i] * (1.0 - w) + values[rows, i + 1] * w


def stand_legs(P, u, where=None, width=(1.0, 7.0)):
    """Both feet down, knees nearly straight, the legs vertical whatever the pelvis's tilt."""
    for s in SIDES:
        P.leg(s, flex=P["pitch"] + u(-3, 5), abd=u(*width) - SIGN[s] * P["roll"],
              rot=u(-10, 15), knee=u(0, 8), where=where)


def free_arm(P, s, u, where=None):
    """An arm doing nothing in particular: hanging, gesturing, in a pocket, behind the back."""
    sg = SIGN[s]
    k = u.pick(5, 2, 1, 1)
    P.arm(s, e=u(3, 15), p=u(40, 110), r=u(0, 40), elbow=u(5, 25), where=within(where, k == 0))
    P.arm(s, e=u(10, 35), p=u(0, 60), r=u(0, 50), elbow=u(50, 100), where=within(where, k == 1))
    P.arm(s, e=u(10, 20), p=u(60, 90), r=0, elbow=u(20, 40), where=within(where, k >= 2))  # IK start
    P.arm_to(s, (sg * u(0.15, 0.19), u(-0.06, 0.0), u(0.04, 0.08)), (sg, 0.0, -0.4),
             anchor="pelvis", frame="pelvis", where=within(where, k == 2))
    P.arm_to(s, (sg * u(0.03, 0.09), u(-0.02, 0.08), -u(0.12, 0.16)), (sg, 0.0, -0.6),
             anchor="pelvis", frame="pelvis", where=within(where, k == 3))
