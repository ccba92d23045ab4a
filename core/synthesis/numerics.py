"""Numerics that give bit-identical output for a seed.

numpy picks between a SIMD and a scalar loop for sin, cos, arctan2... by
looking at where the arrays sit in memory (an overlap check), and the two
differ in the last bit: the same call gives different bits depending on what
was allocated before. So the transcendental functions run on padded copies
(never next to another array), and the matrix products and norms are spelled
out in plain multiply-and-add, whose results do not depend on the loop.
"""

import numpy as np

_PAD = 16


def _stable(ufunc):
    """`ufunc` run on padded copies, so numpy picks the same loop whatever the inputs sit next to."""
    def call(*args):
        args = [np.asarray(a, dtype=np.float64) for a in args]
        shape = np.broadcast_shapes(*(a.shape for a in args))
        size = int(np.prod(shape))

        def padded():
            return np.zeros(size + 2 * _PAD)[_PAD:_PAD + size].reshape(shape)

        ins = []
        for a in args:
            buf = padded()
            buf[...] = a
            ins.append(buf)
        out = padded()
        ufunc(*ins, out=out)
        return out
    call.__name__ = ufunc.__name__
    return call


sin, cos, exp = _stable(np.sin), _stable(np.cos), _stable(np.exp)
arccos, arcsin, arctan2 = _stable(np.arccos), _stable(np.arcsin), _stable(np.arctan2)


def dot(a, b):
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def norm(v):
    return np.sqrt(dot(v, v))


def mm(a, b):
    """Stacked 3x3 matrix products a @ b."""
    return (a[:, :, 0, None] * b[:, None, 0, :] + a[:, :, 1, None] * b[:, None, 1, :]
            + a[:, :, 2, None] * b[:, None, 2, :])


def apply(r, v):
    """Stacked 3x3 matrices times vectors."""
    return r[:, :, 0] * v[:, 0, None] + r[:, :, 1] * v[:, 1, None] + r[:, :, 2] * v[:, 2, None]


def transpose(r):
    return np.swapaxes(r, 1, 2)


def unit(v):
    n = norm(v)[..., None]
    return v / np.where(n > 1e-12, n, 1.0)


def vec(n, xyz):
    return np.stack([np.broadcast_to(np.asarray(c, dtype=np.float64), (n,)) for c in xyz], -1)
