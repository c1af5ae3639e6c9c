"""Initial configurations (docs/spec.md §4): every connected set of n vertices of the triangular
grid up to translation (site animals of the triangular lattice = fixed polyhexes,
OEIS A001207), the classes up to mirror, and the multiplicity family.

The generator is Redelmeier's algorithm [1] on the 6-neighbour lattice. Every
animal is grown from its *anchor*, its lowest layer's leftmost vertex, placed at
``(0, 0)``; only vertices after the anchor in ``(h, c)`` order may be added. The
search keeps an *untried* list and marks every vertex that has ever entered it;
a vertex taken from the list is never offered again in that branch. That makes
each animal appear exactly once with no global set of seen animals, and since
the anchor is the vertex :func:`verifier.world.grid.normalise` puts at the origin,
each is born in canonical packed form (:func:`verifier.world.grid.pack`).

References
----------
.. [1] D. H. Redelmeier, "Counting polyominoes: yet another attack",
   Discrete Mathematics 36 (1981) 191-203.
"""

from __future__ import annotations

from itertools import combinations
from math import comb
from typing import Iterator

from .grid import DIRECTIONS, OFFSETS, bit_of, mirror_packed

__all__ = ["fixed_configurations", "mirror_classes", "multiplicity_configurations",
           "count_with_multiplicity", "compositions"]


def lattice_window(n: int):
    """Neighbour lists, restricted to the vertices after the anchor, of every vertex an
    animal of ``n`` cells grown from ``(0, 0)`` can reach, keyed by packed bit index."""
    reach = n - 1
    cells = [(c, h) for h in range(0, 2 * reach + 1) for c in range(-reach, reach + 1)
             if (c + h) % 2 == 0 and (h > 0 or c >= 0) and abs(c) + max(h - abs(c), 0) // 2 <= reach]
    inside = {bit_of(cell) for cell in cells}
    neighbours = {}
    for c, h in cells:
        nbs = []
        for d in DIRECTIONS:
            dc, dh = OFFSETS[d]
            b = bit_of((c + dc, h + dh)) if (h + dh > 0 or (h + dh == 0 and c + dc >= 0)) else None
            if b is not None and b in inside:
                nbs.append(b)
        neighbours[bit_of((c, h))] = tuple(nbs)
    return neighbours


def fixed_configurations(n: int) -> Iterator[int]:
    """Every connected set of ``n`` vertices up to translation, each exactly once, packed.

    Parameters
    ----------
    n : int
        Number of vertices (``n >= 1``).

    Yields
    ------
    int
        The canonical packed form (:func:`verifier.world.grid.pack`); decode it with
        :func:`verifier.world.grid.unpack`.

    Examples
    --------
    >>> [sum(1 for _ in fixed_configurations(n)) for n in range(1, 6)]
    [1, 3, 11, 44, 186]
    """
    if n < 1:
        return
    origin = bit_of((0, 0))
    if n == 1:
        yield 1 << origin
        return
    neighbours = lattice_window(n)
    size = max(neighbours) + 1
    bits = [1 << i for i in range(size)]
    nbrs = [neighbours.get(i, ()) for i in range(size)]
    seen = bytearray(size)
    seen[origin] = 1
    # Explicit stack, one generator frame: frames are [untried, mask-before, marked].
    untried_stack = [[origin]]
    mask_stack = [0]
    marked_stack = [()]
    leaf_parent = n - 1
    while untried_stack:
        untried = untried_stack[-1]
        if not untried:
            untried_stack.pop()
            mask_stack.pop()
            for b in marked_stack.pop():
                seen[b] = 0
            continue
        cell = untried.pop()
        mask = mask_stack[-1] | bits[cell]
        if len(untried_stack) == leaf_parent:
            # The children of this animal are the leaves: emit them without
            # marking, since no deeper branch will read the marks.
            for other in untried:
                yield mask | bits[other]
            for nb in nbrs[cell]:
                if not seen[nb]:
                    yield mask | bits[nb]
            continue
        fresh = tuple(nb for nb in nbrs[cell] if not seen[nb])
        for nb in fresh:
            seen[nb] = 1
        untried_stack.append(untried + list(fresh))
        mask_stack.append(mask)
        marked_stack.append(fresh)


def mirror_classes(n: int) -> Iterator[int]:
    """One representative (the smaller packed form) of each class up to translation and mirror."""
    for mask in fixed_configurations(n):
        if mask <= mirror_packed(mask):
            yield mask


def compositions(n: int, k: int) -> Iterator[tuple[int, ...]]:
    """Every way to write ``n`` as an ordered sum of ``k`` positive parts."""
    for cuts in combinations(range(1, n), k - 1):
        bounds = (0,) + cuts + (n,)
        yield tuple(bounds[i + 1] - bounds[i] for i in range(k))


def multiplicity_configurations(n: int, up_to_mirror: bool = False) -> Iterator[tuple[int, tuple[int, ...]]]:
    """``n`` robots on every connected set of ``k <= n`` vertices, each vertex holding one or more.

    Yields ``(mask, counts)``: ``counts[i]`` robots on the ``i``-th vertex of
    ``unpack(mask)``. With ``up_to_mirror`` only the vertex sets up to mirror are
    used (their symmetric members still get every composition, so some classes
    then appear twice; the explorer's mirror-reduced memo absorbs that).
    """
    source = mirror_classes if up_to_mirror else fixed_configurations
    for k in range(1, n + 1):
        parts = list(compositions(n, k))
        for mask in source(k):
            for counts in parts:
                yield mask, counts


def count_with_multiplicity(fixed_counts: dict[int, int], n: int) -> int:
    """Number of multiplicity configurations of ``n`` robots up to translation."""
    return sum(fixed_counts[k] * comb(n - 1, k - 1) for k in range(1, n + 1))
