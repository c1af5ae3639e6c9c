"""Compiled enumeration of the initial configurations (docs/spec.md §4): the site animals of the
triangular lattice up to translation (fixed polyhexes, OEIS A001207) and their classes
up to mirror, as one array of cells.

The kernel is Redelmeier's algorithm [1] exactly as :func:`verifier.world.enumerate.fixed_configurations`
runs it, step for step, so the animals come out in the same order: the same anchor
``(0, 0)`` and window of vertices after it (:func:`verifier.world.enumerate.lattice_window`,
whose neighbour order is reused as is), the same *untried* list popped from its end
with a child's list being the parent's remainder followed by the freshly marked
neighbours, and the same short cut on the level before the leaves (the leaves are the
remaining untried vertices in list order, then the unmarked neighbours of the vertex
just taken, unmarked). The mirror filter reproduces ``mask <= mirror_packed(mask)``
on the Python ints (:func:`verifier.world.grid.mirror_packed`) without building them: the
packed ints need more than 64 bits from three rows on, so the kernel works with bit
indices and compares the two images' index sets from the highest index down.

References
----------
.. [1] D. H. Redelmeier, "Counting polyominoes: yet another attack",
   Discrete Mathematics 36 (1981) 191-203.
"""

from __future__ import annotations

import numpy as np

from ..world.enumerate import lattice_window
from ..world.grid import bit_of
from . import MAX_ROBOTS
from .jit import njit

__all__ = ["animal_cells"]

_STRIDE_SHIFT = 5  # _STRIDE = 32 in verifier.world.grid


@njit(cache=True, inline="always")
def _insert_sorted(src, m, x, dst):
    """Write the ``m`` ascending indices ``src[:m]`` with ``x`` inserted into ``dst[:m + 1]``."""
    j = 0
    while j < m and src[j] < x:
        dst[j] = src[j]
        j += 1
    dst[j] = x
    while j < m:
        dst[j + 1] = src[j]
        j += 1


@njit(cache=True)
def _not_above_mirror(b, n):
    """Whether ``mask <= mirror_packed(mask)`` for the mask with ascending bit indices ``b[:n]``.

    Both images have ``n`` bits and the same number in every row, so comparing the
    Python ints is comparing their index lists from the highest index down. Within
    row ``h`` the mirror sends half-column ``k`` to ``K - k`` with
    ``K = k_max + 16 - (h & 1)`` (``k_max`` the highest half-column of row 0), which
    reverses the row: the ``j``-th highest index of the mirror's row is ``K`` minus the
    ``j``-th lowest half-column of the row.
    """
    i0 = 0
    while i0 < n and (b[i0] >> _STRIDE_SHIFT) == 0:
        i0 += 1
    k_max = b[i0 - 1] & 31
    e = n
    while e > 0:
        h = b[e - 1] >> _STRIDE_SHIFT
        s = e - 1
        while s > 0 and (b[s - 1] >> _STRIDE_SHIFT) == h:
            s -= 1
        big_k = k_max + 16 - (h & 1)
        for j in range(e - s):
            o = b[e - 1 - j] & 31
            m = big_k - (b[s + j] & 31)
            if o != m:
                return o < m
        e = s
    return True


@njit(cache=True)
def _redelmeier(n, mirror, nbr, nbr_len, cell_c, cell_h, origin, out, fill):
    """Run the enumeration for ``n >= 2``; count the animals kept and, if ``fill``, write them.

    ``nbr[i, :nbr_len[i]]`` are the window neighbours of bit index ``i`` in
    ``lattice_window`` order; ``cell_c``/``cell_h`` decode a bit index.
    """
    size = nbr.shape[0]
    cap = 6 * n + 6
    seen = np.zeros(size, np.uint8)
    seen[origin] = 1
    untried = np.empty((n, cap), np.int32)
    ulen = np.zeros(n, np.int32)
    marked = np.empty((n, 6), np.int32)
    mlen = np.zeros(n, np.int32)
    cells = np.empty((n, n), np.int32)  # cells[f, :f]: ascending indices of frame f's mask
    parent = np.empty(n, np.int32)
    leaf = np.empty(n, np.int32)
    untried[0, 0] = origin
    ulen[0] = 1
    mlen[0] = 0
    top = 1
    leaf_parent = n - 1
    count = 0
    while top > 0:
        f = top - 1
        if ulen[f] == 0:
            for j in range(mlen[f]):
                seen[marked[f, j]] = 0
            top -= 1
            continue
        ulen[f] -= 1
        cell = untried[f, ulen[f]]
        if top == leaf_parent:
            _insert_sorted(cells[f], f, cell, parent)
            rest = ulen[f]
            k = nbr_len[cell]
            for t in range(rest + k):
                if t < rest:
                    x = untried[f, t]
                else:
                    x = nbr[cell, t - rest]
                    if seen[x]:
                        continue
                if not mirror and not fill:
                    count += 1
                    continue
                _insert_sorted(parent, n - 1, x, leaf)
                if mirror and not _not_above_mirror(leaf, n):
                    continue
                if fill:
                    for j in range(n):
                        out[count, j, 0] = cell_c[leaf[j]]
                        out[count, j, 1] = cell_h[leaf[j]]
                count += 1
            continue
        _insert_sorted(cells[f], f, cell, cells[top])
        rest = ulen[f]
        for j in range(rest):
            untried[top, j] = untried[f, j]
        m = 0
        for t in range(nbr_len[cell]):
            x = nbr[cell, t]
            if not seen[x]:
                seen[x] = 1
                marked[top, m] = x
                untried[top, rest + m] = x
                m += 1
        mlen[top] = m
        ulen[top] = rest + m
        top += 1
    return count


def _tables(n: int):
    """The neighbour table of the window for ``n`` cells and the decoding of bit indices."""
    neighbours = lattice_window(n)
    size = max(neighbours) + 1
    nbr = np.zeros((size, 6), np.int32)
    nbr_len = np.zeros(size, np.int32)
    for i, nbs in neighbours.items():
        nbr[i, :len(nbs)] = nbs
        nbr_len[i] = len(nbs)
    idx = np.arange(size, dtype=np.int32)
    h = idx >> _STRIDE_SHIFT
    cell_c = (2 * (idx & 31) - 32 + (h & 1)).astype(np.int8)
    return nbr, nbr_len, cell_c, h.astype(np.int8)


def animal_cells(n: int, mirror: bool) -> np.ndarray:
    """Every connected set of ``n`` vertices up to translation, as cells, in generator order.

    Parameters
    ----------
    n : int
        Number of vertices, ``1 <= n <= 14``.
    mirror : bool
        If true, keep only the representatives that
        :func:`verifier.world.enumerate.mirror_classes` yields (``mask <= mirror_packed(mask)``),
        one per class up to translation and mirror.

    Returns
    -------
    numpy.ndarray
        Shape ``(count, n, 2)``, dtype ``int8``: row ``r`` holds the cells ``(c, h)`` of
        ``verifier.world.grid.unpack(mask)`` for the ``r``-th mask of
        :func:`verifier.world.enumerate.fixed_configurations` (or of
        :func:`verifier.world.enumerate.mirror_classes` if ``mirror``), sorted by ``(h, c)``
        with the anchor ``(0, 0)`` first.

    Raises
    ------
    ValueError
        If ``n`` is outside ``1..14``.

    Examples
    --------
    >>> animal_cells(2, False).tolist()
    [[[0, 0], [0, 2]], [[0, 0], [1, 1]], [[0, 0], [-1, 1]]]
    >>> [len(animal_cells(n, True)) for n in range(1, 6)]
    [1, 2, 7, 24, 99]
    """
    n = int(n)
    if not 1 <= n <= MAX_ROBOTS:
        raise ValueError(f"animal_cells supports 1 <= n <= {MAX_ROBOTS}, got {n}")
    if n == 1:
        return np.zeros((1, 1, 2), np.int8)
    nbr, nbr_len, cell_c, cell_h = _tables(n)
    origin = bit_of((0, 0))
    mirror = bool(mirror)
    dummy = np.empty((0, n, 2), np.int8)
    count = _redelmeier(n, mirror, nbr, nbr_len, cell_c, cell_h, origin, dummy, False)
    out = np.empty((count, n, 2), np.int8)
    filled = _redelmeier(n, mirror, nbr, nbr_len, cell_c, cell_h, origin, out, True)
    assert filled == count
    return out
