"""Pictures of the staggered triangular grid: text for people reading a terminal, and
small SVGs of one robot's view for pages and notebooks; and the width rule for the
text of every SVG the tool draws (:func:`text_width`).

Row ``h`` of a text picture holds the vertices with that height, top row first; a
vertex sits in text column ``2*(c - c_min)``, so neighbours on one layer are two
columns apart and the picture shows the grid's stagger. Empty vertices in the
window are drawn as ``.``. :func:`view_svg` draws the same neighbourhood as
:func:`view_picture`, with the move as an arrow.
"""

from __future__ import annotations

import math
from html import escape
from typing import Mapping

from .grid import DIRECTIONS, MOVE_NAMES, OFFSETS, STAY, view_key

__all__ = ["grid_lines", "view_picture", "view_svg", "side_by_side", "text_width", "wrap", "LEGEND",
           "SVG_LEGEND"]

LEGEND = "R robot, o occupied neighbour, . empty vertex, * destination (@ if occupied)"
SVG_LEGEND = ("dark disc: the robot; blue disc: an occupied neighbour; grey ring: an empty one; "
              "red arrow and ring: the move and where it goes (none: it stays)")

#: Advance per character as a fraction of the font size, regular and bold: above the
#: average of DejaVu Sans (the usual sans-serif on Linux, the widest of the common ones)
#: over digits, capitals, punctuation and letters, so that estimates err wide (Chromium
#: draws every text of tests/test_pictures.py's pictures at most 0.96 as wide, a
#: property id such as "P3" the widest, long lowercase text about 0.8).
CHAR_WIDTH, BOLD_CHAR_WIDTH = 0.64, 0.7

#: The view picture: pixels from the robot to a neighbour, the discs' radii, the caption's size.
HOP, ROBOT, CAPTION_SIZE = 26.0, 6.0, 10


def text_width(text: str, size: float, bold: bool = False) -> float:
    """The estimated width in pixels of ``text`` at font size ``size`` (see :data:`CHAR_WIDTH`)."""
    return len(text) * size * (BOLD_CHAR_WIDTH if bold else CHAR_WIDTH)


def wrap(text: str, size: float, width: float, bold: bool = False) -> list[str]:
    """``text`` broken at spaces into lines of at most ``width`` pixels (a word wider than
    that gets a line of its own)."""
    lines: list[str] = []
    for word in text.split(" "):
        if lines and text_width(f"{lines[-1]} {word}", size, bold) <= width:
            lines[-1] += f" {word}"
        else:
            lines.append(word)
    return lines


def grid_lines(marks: Mapping[tuple[int, int], str], margin: int = 0) -> list[str]:
    """Draw ``marks`` (vertex -> one character) over their bounding window plus ``margin``."""
    cs = [c for c, _ in marks]
    hs = [h for _, h in marks]
    c_lo, c_hi = min(cs) - margin, max(cs) + margin
    h_lo, h_hi = min(hs) - 2 * margin, max(hs) + 2 * margin
    lines = []
    for h in range(h_hi, h_lo - 1, -1):
        row = [marks.get((c, h), ".") if (c + h) % 2 == 0 else " " for c in range(c_lo, c_hi + 1)]
        lines.append(" ".join(row).rstrip())
    return lines


def view_picture(view: int, move: int) -> list[str]:
    """The 1-hop neighbourhood of a robot with ``view``, its destination marked, and a caption."""
    marks = {(0, 0): "R"}
    for d in DIRECTIONS:
        marks[OFFSETS[d]] = "o" if view >> d & 1 else "."
    if move != STAY:
        marks[OFFSETS[move]] = "@" if view >> move & 1 else "*"
    caption = f"{view_key(view)} -> {MOVE_NAMES[move]}"
    return [caption] + ["  " + line for line in grid_lines(marks)]


def side_by_side(blocks: list[list[str]], per_row: int = 5, gap: int = 4) -> list[str]:
    """Text blocks laid out ``per_row`` to a row, ``gap`` spaces apart."""
    out = []
    for i in range(0, len(blocks), per_row):
        row = blocks[i:i + per_row]
        widths = [max(len(line) for line in block) for block in row]
        for j in range(max(len(block) for block in row)):
            cells = [(block[j] if j < len(block) else "").ljust(w) for block, w in zip(row, widths)]
            out.append((" " * gap).join(cells).rstrip())
        out.append("")
    return out


def view_svg(view: int, move: int) -> str:
    """The 1-hop neighbourhood of a robot with ``view`` (in its own frame, N up) as a small
    SVG: the robot, its six neighbours filled where occupied, an arrow to where it moves,
    and ``view -> MOVE`` below."""
    caption = f"{view_key(view)} → {MOVE_NAMES[move]}"
    width = max(2 * (HOP * math.sqrt(3) / 2 + ROBOT) + 8, text_width(caption, CAPTION_SIZE) + 8)
    cx, cy = width / 2, HOP + ROBOT + 4
    height = cy + HOP + ROBOT + 6 + CAPTION_SIZE + 2
    xy = lambda d, t=1.0: (cx + t * OFFSETS[d][0] * HOP * math.sqrt(3) / 2, cy - t * OFFSETS[d][1] * HOP / 2)
    occupied = [MOVE_NAMES[d] for d in DIRECTIONS if view >> d & 1]
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
           f'viewBox="0 0 {width:.0f} {height:.0f}" font-family="sans-serif">',
           f"<title>view {view_key(view)} (occupied: {', '.join(occupied) or 'none'}): "
           f"{'stays' if move == STAY else 'moves ' + MOVE_NAMES[move]}</title>"]
    for d in DIRECTIONS:
        x, y = xy(d)
        style = 'fill="#5d8fc9"' if view >> d & 1 else 'fill="none" stroke="#aaa" stroke-width="1.2"'
        out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{ROBOT - 1:.1f}" {style}/>')
    out.append(f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="{ROBOT:.1f}" fill="#34495e"/>')
    if move != STAY:
        x, y = xy(move)
        out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{ROBOT + 2:.1f}" fill="none" stroke="#c0392b" '
                   f'stroke-width="1.5"/>')
        (x0, y0), (x1, y1) = xy(move, 0.3), xy(move, 0.72)
        ux, uy = (x1 - x0) / math.hypot(x1 - x0, y1 - y0), (y1 - y0) / math.hypot(x1 - x0, y1 - y0)
        # The head drawn as a triangle (no marker: many of these share one page, ids would clash).
        bx, by = x1 - 6 * ux, y1 - 6 * uy
        head = f"{x1:.1f},{y1:.1f} {bx - 3.5 * uy:.1f},{by + 3.5 * ux:.1f} {bx + 3.5 * uy:.1f},{by - 3.5 * ux:.1f}"
        out.append(f'<line x1="{x0:.1f}" y1="{y0:.1f}" x2="{bx:.1f}" y2="{by:.1f}" stroke="#c0392b" '
                   f'stroke-width="2"/><polygon points="{head}" fill="#c0392b"/>')
    out.append(f'<text x="{cx:.1f}" y="{height - 4:.1f}" font-size="{CAPTION_SIZE}" '
               f'text-anchor="middle">{escape(caption)}</text>')
    out.append("</svg>")
    return "".join(out)
