"""A small log-log line plot as SVG text, for BENCHMARKS.md (no plotting library needed)."""

from __future__ import annotations

import math
from pathlib import Path

from core.io import write_atomic

WIDTH, HEIGHT, MARGIN = 560, 340, 60
COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd")


def _ticks(lo: float, hi: float):
    """1-2-5 ticks spanning [lo, hi]."""
    out, e = [], math.floor(math.log10(lo))
    while 10 ** e <= hi * 1.0001:
        out += [m * 10 ** e for m in (1, 2, 5) if lo / 1.0001 <= m * 10 ** e <= hi * 1.0001]
        e += 1
    return out


def log_log_svg(series: dict, x_label: str, y_label: str, title: str) -> str:
    """series: {name: [(x, y), ...]} -> an SVG document."""
    xs = [x for pts in series.values() for x, _ in pts]
    ys = [y for pts in series.values() for _, y in pts]
    x0, x1 = min(xs) / 1.2, max(xs) * 1.2
    y0, y1 = min(ys) / 1.5, max(ys) * 1.5

    def px(x):
        return MARGIN + (math.log(x) - math.log(x0)) / (math.log(x1) - math.log(x0)) * (WIDTH - 1.5 * MARGIN)

    def py(y):
        return HEIGHT - MARGIN + (math.log(y0) - math.log(y)) / (math.log(y1) - math.log(y0)) * (HEIGHT - 1.6 * MARGIN)

    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" '
             f'font-family="sans-serif" font-size="12">',
             f'<rect width="{WIDTH}" height="{HEIGHT}" fill="white"/>',
             f'<text x="{WIDTH / 2}" y="20" text-anchor="middle" font-size="14">{title}</text>']
    for t in _ticks(x0, x1):
        parts.append(f'<line x1="{px(t):.1f}" y1="{py(y0):.1f}" x2="{px(t):.1f}" y2="{py(y1):.1f}" stroke="#ddd"/>')
        parts.append(f'<text x="{px(t):.1f}" y="{HEIGHT - MARGIN + 16}" text-anchor="middle">{t:,.0f}</text>')
    for t in _ticks(y0, y1):
        parts.append(f'<line x1="{px(x0):.1f}" y1="{py(t):.1f}" x2="{px(x1):.1f}" y2="{py(t):.1f}" stroke="#ddd"/>')
        parts.append(f'<text x="{MARGIN - 6}" y="{py(t) + 4:.1f}" text-anchor="end">{t:g}</text>')
    parts.append(f'<text x="{WIDTH / 2}" y="{HEIGHT - 18}" text-anchor="middle">{x_label}</text>')
    parts.append(f'<text x="16" y="{HEIGHT / 2}" text-anchor="middle" '
                 f'transform="rotate(-90 16 {HEIGHT / 2})">{y_label}</text>')
    for i, (name, pts) in enumerate(series.items()):
        colour = COLOURS[i % len(COLOURS)]
        path = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in sorted(pts))
        parts.append(f'<polyline points="{path}" fill="none" stroke="{colour}" stroke-width="2"/>')
        parts += [f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{colour}"/>' for x, y in pts]
        parts.append(f'<text x="{MARGIN + 10}" y="{40 + 16 * i}" fill="{colour}">{name}</text>')
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def save_log_log_svg(path, series: dict, x_label: str, y_label: str, title: str) -> None:
    write_atomic(Path(path), log_log_svg(series, x_label, y_label, title))
