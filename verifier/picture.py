"""Text pictures of the staggered triangular grid, for people reading a terminal.

Row ``h`` of the picture holds the vertices with that height, top row first; a
vertex sits in text column ``2*(c - c_min)``, so neighbours on one layer are two
columns apart and the picture shows the grid's stagger. Empty vertices in the
window are drawn as ``.``.
"""

from __future__ import annotations

from typing import Mapping

from .grid import DIRECTIONS, MOVE_NAMES, OFFSETS, STAY, view_key

__all__ = ["grid_lines", "view_picture", "side_by_side", "LEGEND"]

LEGEND = "R robot, o occupied neighbour, . empty vertex, * destination (@ if occupied)"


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
