"""The infinite triangular grid in doubled coordinates, robot frames, canonical forms
and the paper's geometry (Section 4, "Correctness results", definitions of layer,
top most layer, vertical line, edges, width and depth; Section 4.2, bounding polygon).

Coordinates follow docs/spec.md §1: a vertex is ``(c, h)`` with ``c + h`` even, lying at
``x = c*sqrt(3)/2, y = h/2``. The agreed y-axis runs along a grid line, so a
*vertical line* (fixed ``c``) is a grid line and a *layer* (fixed ``h``) is not.
All distances reported by this module are in these integer units: one step
along a vertical line changes ``h`` by 2, a step to a neighbouring vertical line
changes ``c`` by 1.
"""

from __future__ import annotations

from typing import Iterable, Mapping, NamedTuple

__all__ = [
    "DIRECTIONS", "N", "NE", "SE", "S", "SW", "NW", "STAY", "MOVE_NAMES", "OFFSETS",
    "neighbour", "view_of", "view_at", "view_key", "parse_view_key",
    "FRAMES", "AGREEMENT_FRAMES", "frame_view", "frame_move",
    "normalise", "mirror_cells", "canonical_up_to_mirror",
    "pack", "unpack", "bit_of", "mirror_packed", "is_connected",
    "layers", "top_layer", "vertical_lines", "left_edge", "right_edge", "width",
    "depth", "BoundingPolygon", "bounding_polygon",
]

#: Direction indices, clockwise from the agreed "up"; the index is the view bit.
N, NE, SE, S, SW, NW = range(6)
#: A move is a direction index or STAY.
STAY = 6
DIRECTIONS = (N, NE, SE, S, SW, NW)
MOVE_NAMES = ("N", "NE", "SE", "S", "SW", "NW", "stay")
#: ``(dc, dh)`` of each move, STAY last.
OFFSETS = ((0, 2), (1, 1), (1, -1), (0, -2), (-1, -1), (-1, 1), (0, 0))

Cell = tuple[int, int]


def neighbour(cell: Cell, move: int) -> Cell:
    """The vertex reached from ``cell`` by ``move`` (``STAY`` gives ``cell``)."""
    dc, dh = OFFSETS[move]
    return (cell[0] + dc, cell[1] + dh)


def view_of(cell: Cell, occupied: Iterable[Cell] | Mapping[Cell, int]) -> int:
    """The global 6-bit view of a robot on ``cell``: bit ``d`` set iff neighbour ``d`` is occupied.

    A robot sees nothing of its own vertex (no multiplicity detection, docs/spec.md §2).

    >>> view_of((0, 0), {(0, 2), (1, -1)}) == (1 << N) | (1 << SE)
    True
    """
    c, h = cell
    return sum(1 << d for d, (dc, dh) in enumerate(OFFSETS[:6]) if (c + dc, h + dh) in occupied)


def view_at(cell: tuple[int, int], occupied) -> int:
    """The global view of a robot on ``cell`` given the set of occupied vertices."""
    c, h = cell
    view = 0
    for d in range(6):
        dc, dh = OFFSETS[d]
        if (c + dc, h + dh) in occupied:
            view |= 1 << d
    return view


def view_key(view: int) -> str:
    """The rule-table key of a view: six ``0``/``1`` characters for N, NE, SE, S, SW, NW.

    >>> view_key(1 << SE)
    '001000'
    """
    return "".join("1" if view >> d & 1 else "0" for d in DIRECTIONS)


def parse_view_key(key: str) -> int:
    """Inverse of :func:`view_key`; raises ``ValueError`` for anything but six ``0``/``1``."""
    if len(key) != 6 or set(key) - {"0", "1"}:
        raise ValueError(f"view key {key!r} is not six characters 0/1 (bits N NE SE S SW NW)")
    return sum(1 << d for d, ch in enumerate(key) if ch == "1")


# Frames (docs/spec.md §2) as permutations of the six directions. Each is an involution,
# so the same permutation maps global to local and back.
FRAMES = {
    "identity": (N, NE, SE, S, SW, NW),
    "mirror": (N, NW, SW, S, SE, NE),
    "flip-y": (S, SE, NE, N, NW, SW),
    "rotate-180": (S, SW, NW, N, NE, SE),
}
AGREEMENT_FRAMES = {
    "one-axis": ("identity", "mirror"),
    "two-axis": ("identity",),
    "direction-only": ("identity", "mirror", "flip-y", "rotate-180"),
}


def _permuted(perm, view: int) -> int:
    return sum(1 << perm[d] for d in DIRECTIONS if view >> d & 1)


# Every frame's image of every view, computed once: models and tables look views up
# millions of times (a synthesis builds a model per candidate and n).
_FRAME_VIEWS = {frame: tuple(_permuted(perm, v) for v in range(64)) for frame, perm in FRAMES.items()}


def frame_view(frame: str, view: int) -> int:
    """Translate a view between the global frame and ``frame``.

    >>> view_key(frame_view("mirror", parse_view_key("011000")))
    '000011'
    """
    return _FRAME_VIEWS[frame][view]


def frame_move(frame: str, move: int) -> int:
    """Translate a move between the global frame and ``frame``; ``STAY`` is fixed."""
    return move if move == STAY else FRAMES[frame][move]


# ---------------------------------------------------------------- canonical forms

def normalise(cells: Iterable[Cell]) -> tuple[Cell, ...]:
    """Translate so that the lowest layer's leftmost vertex is ``(0, 0)``; sorted by ``(h, c)``.

    The anchor ``(c0, h0)`` has ``c0 + h0`` even, so the translation maps the grid
    onto itself. Two configurations are translates iff their normal forms agree.

    >>> normalise([(3, 5), (4, 4)])
    ((0, 0), (-1, 1))
    """
    cells = sorted(set(cells), key=lambda x: (x[1], x[0]))
    c0, h0 = cells[0]
    return tuple((c - c0, h - h0) for c, h in cells)


def mirror_cells(cells: Iterable[Cell]) -> list[Cell]:
    """The mirror image in the vertical line ``c = 0`` (the one-axis frame ``mirror``)."""
    return [(-c, h) for c, h in cells]


# A packed configuration is an int with one bit per occupied vertex, after
# normalise(): bit h*_STRIDE + (c + _OFFSET)//2. Rows hold only vertices with
# c ≡ h (mod 2), so half-columns suffice. Packing is injective on normal forms,
# so the int is itself the canonical form up to translation; it hashes and
# compares fast, which is why the enumerator and the explorer pass it around.
_STRIDE = 32
_OFFSET = 32


def pack(cells: Iterable[Cell]) -> int:
    """The canonical packed form up to translation of a set of vertices.

    >>> unpack(pack([(5, 1), (6, 2)]))
    ((0, 0), (1, 1))
    """
    mask = 0
    for c, h in normalise(cells):
        if not -_OFFSET <= c < _OFFSET:
            raise ValueError(f"configuration too wide to pack (column {c})")
        mask |= 1 << (h * _STRIDE + (c + _OFFSET) // 2)
    return mask


def _cell_of_bit(i: int) -> Cell:
    h, k = divmod(i, _STRIDE)
    c = 2 * k - _OFFSET + (h & 1)
    return (c, h)


def unpack(mask: int) -> tuple[Cell, ...]:
    """The normal form (see :func:`normalise`) of a packed configuration, sorted by ``(h, c)``."""
    cells = []
    while mask:
        low = mask & -mask
        cells.append(_cell_of_bit(low.bit_length() - 1))
        mask ^= low
    return tuple(cells)


def bit_of(cell: Cell) -> int:
    """The bit index of a vertex of a normal form in the packed encoding."""
    c, h = cell
    return h * _STRIDE + (c + _OFFSET) // 2


def mirror_packed(mask: int) -> int:
    """The packed form of the mirror image of a packed configuration.

    Mirroring keeps every row; the anchor row 0 (even) is reversed, and its
    rightmost vertex, half-column ``k_max``, becomes the new anchor. In closed
    form bit ``(h, k)`` goes to ``(h, k_max + 16 - k)`` on even rows and
    ``(h, k_max + 15 - k)`` on odd rows (``_STRIDE = _OFFSET = 32``).

    >>> mirror_packed(pack([(0, 0), (1, 1)])) == pack([(0, 0), (-1, 1)])
    True
    """
    k_max = (mask & 0xFFFFFFFF).bit_length() - 1
    out = 0
    while mask:
        low = mask & -mask
        mask ^= low
        i = low.bit_length() - 1
        h = i >> 5
        out |= 1 << ((h << 5) + k_max + 16 - (h & 1) - (i & 31))
    return out


def canonical_up_to_mirror(cells: Iterable[Cell]) -> int:
    """Canonical form up to translation and mirror: the smaller packed form of the two images."""
    cells = list(cells)
    return min(pack(cells), pack(mirror_cells(cells)))


def is_connected(cells: Iterable[Cell]) -> bool:
    """Whether the visibility graph (docs/spec.md §4: vertices at distance 1 joined) is connected."""
    cells = set(cells)
    if not cells:
        return True
    start = next(iter(cells))
    seen, todo = {start}, [start]
    while todo:
        cell = todo.pop()
        for d in DIRECTIONS:
            nb = neighbour(cell, d)
            if nb in cells and nb not in seen:
                seen.add(nb)
                todo.append(nb)
    return len(seen) == len(cells)


# ---------------------------------------------------------------- the paper's geometry

def layers(cells: Iterable[Cell]) -> list[int]:
    """The layers (Definition "Layer"): the heights ``h`` holding a robot, lowest first."""
    return sorted({h for _, h in cells})


def top_layer(cells: Iterable[Cell]) -> int:
    """``H_t`` (Definition "Top most layer"): the highest occupied layer."""
    return max(h for _, h in cells)


def vertical_lines(cells: Iterable[Cell]) -> list[int]:
    """The vertical lines (Definition "Vertical line"): the columns ``c`` holding a robot."""
    return sorted({c for c, _ in cells})


def left_edge(cells: Iterable[Cell]) -> int:
    """``e_l`` (Definition "Left edge"): the leftmost vertical line."""
    return min(c for c, _ in cells)


def right_edge(cells: Iterable[Cell]) -> int:
    """``e_r`` (Definition "Right edge"): the rightmost vertical line."""
    return max(c for c, _ in cells)


def width(cells: Iterable[Cell]) -> int:
    """``w(C)`` (Definition "Width"): the distance between ``e_l`` and ``e_r``, in columns."""
    cells = list(cells)
    return right_edge(cells) - left_edge(cells)


def depth(cells: Iterable[Cell], line: int) -> int:
    """``d(L)`` (Definition "Depth"): ``H_t`` minus the lowest height occupied on line ``c = line``."""
    cells = list(cells)
    return top_layer(cells) - min(h for c, h in cells if c == line)


class BoundingPolygon(NamedTuple):
    """The tight bounding polygon of docs/spec.md §7 P2 (inside the paper's ABPCD, Lemma 7).

    A vertex ``(c, h)`` is inside iff ``c_min <= c <= c_max``, ``h <= h_max``,
    ``h >= h_min - (c - c_min)`` and ``h >= h_min - (c_max - c)``: the smallest
    enclosing rectangle with the two lower sides of slope ±30° meeting below it.
    """

    c_min: int
    c_max: int
    h_min: int
    h_max: int

    def contains(self, cell: Cell) -> bool:
        c, h = cell
        return (self.c_min <= c <= self.c_max and h <= self.h_max
                and h >= self.h_min - (c - self.c_min) and h >= self.h_min - (self.c_max - c))


def bounding_polygon(cells: Iterable[Cell]) -> BoundingPolygon:
    """The bounding polygon of an initial configuration (Definition "Bounding Polygon")."""
    cells = list(cells)
    cs = [c for c, _ in cells]
    hs = [h for _, h in cells]
    return BoundingPolygon(min(cs), max(cs), min(hs), max(hs))
