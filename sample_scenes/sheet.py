"""Contact sheets in plain numpy: lines, discs, a 5x7 bitmap font, panels, and a small PNG writer.

No PIL and no bpy: images are float arrays (height, width, 3) in [0, 1], row 0
at the top (the usual image convention, like the figure's pixels).
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

LEFT = (0.16, 0.45, 0.95)      # the add-on's marker colours (posture_addon/scene.py), left blue ...
RIGHT = (0.95, 0.25, 0.20)     # ... right red ...
CENTRE = (1.0, 0.80, 0.10)     # ... and the pelvis and neck yellow
INK = (0.10, 0.10, 0.12)
PAPER = (0.97, 0.97, 0.96)


# ------------------------------------------------------------------ PNG

def _filtered_rows(a: np.ndarray) -> bytes:
    """PNG scanlines with the filter (None, Sub, Up, Average, Paeth) that is smallest per row."""
    h, w, c = a.shape
    x = a.reshape(h, w * c).astype(np.int16)
    left = np.zeros_like(x)
    left[:, c:] = x[:, :-c]
    up = np.zeros_like(x)
    up[1:] = x[:-1]
    upleft = np.zeros_like(x)
    upleft[1:, c:] = x[:-1, :-c]
    p = left + up - upleft
    pa, pb, pc = np.abs(p - left), np.abs(p - up), np.abs(p - upleft)
    paeth = np.where((pa <= pb) & (pa <= pc), left, np.where(pb <= pc, up, upleft))
    candidates = np.stack([x, x - left, x - up, x - (left + up) // 2, x - paeth]) % 256
    cost = np.where(candidates > 127, 256 - candidates, candidates).sum(axis=2)   # sum of |signed bytes|
    best = np.argmin(cost, axis=0)
    rows = candidates[best, np.arange(h)].astype(np.uint8)
    return np.concatenate([best.astype(np.uint8)[:, None], rows], axis=1).tobytes()


def write_png(path, image) -> Path:
    """Save an (h, w, 3) float [0, 1] or uint8 image as an 8-bit RGB PNG (atomically)."""
    a = np.asarray(image)
    if a.dtype != np.uint8:
        a = (np.clip(a, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    h, w = a.shape[:2]

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(_filtered_rows(a[:, :, :3]), 9)) + chunk(b"IEND", b""))
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    tmp.replace(path)
    return path


# ------------------------------------------------------------------ drawing

def _blend(img, y0, x0, cover, colour, alpha):
    a = (np.clip(cover, 0.0, 1.0) * alpha)[..., None]
    h, w = cover.shape
    img[y0:y0 + h, x0:x0 + w] = img[y0:y0 + h, x0:x0 + w] * (1.0 - a) + np.asarray(colour) * a


def _box(img, xs, ys, pad):
    h, w = img.shape[:2]
    x0, x1 = int(max(0, np.floor(min(xs) - pad))), int(min(w, np.ceil(max(xs) + pad) + 1))
    y0, y1 = int(max(0, np.floor(min(ys) - pad))), int(min(h, np.ceil(max(ys) + pad) + 1))
    return x0, x1, y0, y1


def line(img, p0, p1, colour, width=2.0, alpha=1.0):
    """An anti-aliased line between pixel positions p0 and p1 (u right, v down)."""
    (u0, v0), (u1, v1) = p0, p1
    if not np.all(np.isfinite([u0, v0, u1, v1])):
        return
    x0, x1, y0, y1 = _box(img, (u0, u1), (v0, v1), width + 2)
    if x1 <= x0 or y1 <= y0:
        return
    yy, xx = np.mgrid[y0:y1, x0:x1] + 0.5
    d = np.array([u1 - u0, v1 - v0])
    n2 = float(d @ d)
    t = np.clip(((xx - u0) * d[0] + (yy - v0) * d[1]) / n2, 0.0, 1.0) if n2 > 0 else np.zeros_like(xx)
    dist = np.hypot(xx - (u0 + t * d[0]), yy - (v0 + t * d[1]))
    _blend(img, y0, x0, width / 2.0 + 0.5 - dist, colour, alpha)


def disc(img, centre, radius, colour, outline=None, alpha=1.0):
    """A filled anti-aliased disc, with an optional 1.5 px outline."""
    u, v = centre
    if not np.all(np.isfinite([u, v])):
        return
    r_out = radius + (1.5 if outline is not None else 0.0)
    x0, x1, y0, y1 = _box(img, (u,), (v,), r_out + 2)
    if x1 <= x0 or y1 <= y0:
        return
    yy, xx = np.mgrid[y0:y1, x0:x1] + 0.5
    dist = np.hypot(xx - u, yy - v)
    if outline is not None:
        _blend(img, y0, x0, r_out + 0.5 - dist, outline, alpha)
    _blend(img, y0, x0, radius + 0.5 - dist, colour, alpha)


def to_srgb(linear):
    """Linear RGB -> sRGB (what Blender's Standard view transform writes into a PNG)."""
    c = np.clip(np.asarray(linear, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1.0 / 2.4) - 0.055)


def over(img, rgba, alpha=1.0):
    """Composite an (h, w, 4) straight-alpha image over img, its alpha scaled by `alpha`."""
    a = np.clip(rgba[..., 3:4], 0.0, 1.0) * alpha
    return img * (1.0 - a) + rgba[..., :3] * a


def downscale(img, factor: int):
    """Box filter by an integer factor."""
    if factor <= 1:
        return img
    h, w = (img.shape[0] // factor) * factor, (img.shape[1] // factor) * factor
    a = img[:h, :w].reshape(h // factor, factor, w // factor, factor, -1)
    return a.mean(axis=(1, 3))


def resize(img, width: int, height: int):
    """Bilinear resize (for shrinking by a non-integer factor, box-filter first)."""
    h, w = img.shape[:2]
    f = int(min(w / width, h / height))
    if f >= 2:
        img = downscale(img, f)
        h, w = img.shape[:2]
    ys = np.clip((np.arange(height) + 0.5) * h / height - 0.5, 0, h - 1)
    xs = np.clip((np.arange(width) + 0.5) * w / width - 0.5, 0, w - 1)
    y0, x0 = np.floor(ys).astype(int), np.floor(xs).astype(int)
    y1, x1 = np.minimum(y0 + 1, h - 1), np.minimum(x0 + 1, w - 1)
    fy, fx = (ys - y0)[:, None, None], (xs - x0)[None, :, None]
    top = img[y0][:, x0] * (1 - fx) + img[y0][:, x1] * fx
    bottom = img[y1][:, x0] * (1 - fx) + img[y1][:, x1] * fx
    return top * (1 - fy) + bottom * fy


# ------------------------------------------------------------------ text

_GLYPHS = {
    " ": ".....|.....|.....|.....|.....|.....|.....",
    "A": ".###.|#...#|#...#|#####|#...#|#...#|#...#",
    "B": "####.|#...#|#...#|####.|#...#|#...#|####.",
    "C": ".###.|#...#|#....|#....|#....|#...#|.###.",
    "D": "####.|#...#|#...#|#...#|#...#|#...#|####.",
    "E": "#####|#....|#....|####.|#....|#....|#####",
    "F": "#####|#....|#....|####.|#....|#....|#....",
    "G": ".###.|#...#|#....|#.###|#...#|#...#|.####",
    "H": "#...#|#...#|#...#|#####|#...#|#...#|#...#",
    "I": ".###.|..#..|..#..|..#..|..#..|..#..|.###.",
    "J": "..###|...#.|...#.|...#.|...#.|#..#.|.##..",
    "K": "#...#|#..#.|#.#..|##...|#.#..|#..#.|#...#",
    "L": "#....|#....|#....|#....|#....|#....|#####",
    "M": "#...#|##.##|#.#.#|#.#.#|#...#|#...#|#...#",
    "N": "#...#|#...#|##..#|#.#.#|#..##|#...#|#...#",
    "O": ".###.|#...#|#...#|#...#|#...#|#...#|.###.",
    "P": "####.|#...#|#...#|####.|#....|#....|#....",
    "Q": ".###.|#...#|#...#|#...#|#.#.#|#..#.|.##.#",
    "R": "####.|#...#|#...#|####.|#.#..|#..#.|#...#",
    "S": ".####|#....|#....|.###.|....#|....#|####.",
    "T": "#####|..#..|..#..|..#..|..#..|..#..|..#..",
    "U": "#...#|#...#|#...#|#...#|#...#|#...#|.###.",
    "V": "#...#|#...#|#...#|#...#|#...#|.#.#.|..#..",
    "W": "#...#|#...#|#...#|#.#.#|#.#.#|#.#.#|.#.#.",
    "X": "#...#|#...#|.#.#.|..#..|.#.#.|#...#|#...#",
    "Y": "#...#|#...#|.#.#.|..#..|..#..|..#..|..#..",
    "Z": "#####|....#|...#.|..#..|.#...|#....|#####",
    "0": ".###.|#...#|#..##|#.#.#|##..#|#...#|.###.",
    "1": "..#..|.##..|..#..|..#..|..#..|..#..|.###.",
    "2": ".###.|#...#|....#|...#.|..#..|.#...|#####",
    "3": "#####|...#.|..#..|...#.|....#|#...#|.###.",
    "4": "...#.|..##.|.#.#.|#..#.|#####|...#.|...#.",
    "5": "#####|#....|####.|....#|....#|#...#|.###.",
    "6": "..##.|.#...|#....|####.|#...#|#...#|.###.",
    "7": "#####|....#|...#.|..#..|.#...|.#...|.#...",
    "8": ".###.|#...#|#...#|.###.|#...#|#...#|.###.",
    "9": ".###.|#...#|#...#|.####|....#|...#.|.##..",
    ".": ".....|.....|.....|.....|.....|.##..|.##..",
    ",": ".....|.....|.....|.....|.##..|..#..|.#...",
    ":": ".....|.##..|.##..|.....|.##..|.##..|.....",
    ";": ".....|.##..|.##..|.....|.##..|..#..|.#...",
    "-": ".....|.....|.....|#####|.....|.....|.....",
    "+": ".....|..#..|..#..|#####|..#..|..#..|.....",
    "=": ".....|.....|#####|.....|#####|.....|.....",
    "(": "...#.|..#..|.#...|.#...|.#...|..#..|...#.",
    ")": ".#...|..#..|...#.|...#.|...#.|..#..|.#...",
    "/": "....#|....#|...#.|..#..|.#...|#....|#....",
    "%": "##...|##..#|...#.|..#..|.#...|#..##|...##",
    "'": "..#..|..#..|.#...|.....|.....|.....|.....",
    "_": ".....|.....|.....|.....|.....|.....|#####",
    "|": "..#..|..#..|..#..|..#..|..#..|..#..|..#..",
    "*": ".....|..#..|#.#.#|.###.|#.#.#|..#..|.....",
    "<": "...#.|..#..|.#...|#....|.#...|..#..|...#.",
    ">": ".#...|..#..|...#.|....#|...#.|..#..|.#...",
}
_BITMAPS = {ch: np.array([[c == "#" for c in row] for row in g.split("|")], dtype=np.float64)
            for ch, g in _GLYPHS.items()}


def text_width(text: str, scale: int = 2) -> int:
    return len(text) * 6 * scale - scale


def text(img, x, y, s: str, colour=INK, scale: int = 2):
    """Draw `s` (upper-cased) with its top-left corner at pixel (x, y)."""
    h, w = img.shape[:2]
    for i, ch in enumerate(s.upper()):
        bm = _BITMAPS.get(ch, _BITMAPS["*"])
        big = np.kron(bm, np.ones((scale, scale)))
        gx, gy = int(x + i * 6 * scale), int(y)
        x0, y0 = max(gx, 0), max(gy, 0)
        x1, y1 = min(gx + big.shape[1], w), min(gy + big.shape[0], h)
        if x1 <= x0 or y1 <= y0:
            continue
        _blend(img, y0, x0, big[y0 - gy:y1 - gy, x0 - gx:x1 - gx], colour, 1.0)


# ------------------------------------------------------------------ the figure drawn on a panel

def side_colour(joint: str):
    return LEFT if joint.startswith("left_") else RIGHT if joint.startswith("right_") else CENTRE


def skeleton(img, points: dict, links, width=2.5, radius=4.5, alpha=1.0, colours=None, markers=True):
    """The figure: lines between linked joints (coloured by the child's side) and a disc per joint."""
    for a, b in links:
        pa, pb = points.get(a), points.get(b)
        if pa is None or pb is None:
            continue
        side = b if not b.startswith(("pelvis", "neck")) else a
        col = colours or side_colour(side)
        line(img, pa, pb, (1.0, 1.0, 1.0), width + 2.0, alpha * 0.8)
        line(img, pa, pb, col, width, alpha)
    if markers:
        for name, p in points.items():
            if p is not None:
                disc(img, p, radius, colours or side_colour(name), outline=(1.0, 1.0, 1.0), alpha=alpha)


def panel(image, title: str, band: int = 26, scale: int = 2):
    """An image with a title band above it."""
    h, w = image.shape[:2]
    out = np.empty((h + band, w, 3))
    out[:band] = PAPER
    out[band:] = image[..., :3]
    text(out, 8, (band - 7 * scale) // 2, title, INK, scale)
    return out


def sheet(panels, footer_lines=(), gap: int = 6, scale: int = 2):
    """Panels side by side on paper, with footer lines of text below."""
    h = max(p.shape[0] for p in panels)
    w = sum(p.shape[1] for p in panels) + gap * (len(panels) + 1)
    line_h = 7 * scale + 8
    foot = (len(footer_lines) * line_h + 8) if footer_lines else 0
    out = np.empty((h + 2 * gap + foot, w, 3))
    out[:] = PAPER
    x = gap
    for p in panels:
        out[gap:gap + p.shape[0], x:x + p.shape[1]] = p
        x += p.shape[1] + gap
    for i, s in enumerate(footer_lines):
        text(out, gap + 4, h + 2 * gap + i * line_h + 4, s, INK, scale)
    return out
