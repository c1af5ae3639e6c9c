"""States as fixed-width integer keys (docs/spec.md §4: robot multisets up to translation, and mirror).

A state of ``n`` robots is translated so that its lowest layer's leftmost vertex
is ``(0, 0)`` (the anchor of :func:`verifier.world.grid.normalise`); each robot becomes
one *code* ``pos << abits | attr``: ``pos = h * row + k`` with the half-column
``k = (c + coff - (h & 1)) // 2`` (``row`` a power of two; vertices of a row share the parity of ``c``,
so half the columns suffice, as in :func:`verifier.world.grid.pack`), and ``attr`` the
small integer a model folds into a robot (its frame, the epoch graph's
activated flag, ...). Codes sorted ascending are robots in ``(h, c, attr)``
order, the order of :mod:`verifier.world.configuration`'s groups; ``per_word`` codes
fill each ``uint64`` word, so a key is ``words`` words (two for n <= 13 with no
attribute, two for the epoch graph at n = 12).

Where the mirror image is a second canonical candidate (frames irrelevant and a
mirror-invariant table), the image kept is the one
:func:`verifier.world.configuration.canonical_state` keeps: the smaller tuple of
groups ``(c, h, frame, count)``. So a key decodes to exactly the python engine's
state, the two engines number states in the same order, and the transform of
every edge is the python engine's transform.

Bounds: a connected configuration of ``n`` robots spans at most ``n - 1`` hops,
and one round moves each robot by at most one, so every state the explorer
stores (a successor of a connected state) has ``0 <= h <= 2n + 2`` and
``|c| <= n + 1`` after anchoring; ``coff`` and the row count are chosen for that.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .jit import njit

__all__ = ["Layout", "layout", "encode_groups", "decode_key", "canonical_key", "hash_key", "OUT_OF_BOUNDS"]


class Layout(NamedTuple):
    """The shape of one kind of key; ``array`` is the same as int64 for the kernels."""

    n: int
    abits: int
    coff: int
    row: int
    rows: int
    cbits: int
    per_word: int
    words: int
    row_bits: int

    @property
    def array(self) -> np.ndarray:
        return np.array(self, dtype=np.int64)


def layout(n: int, abits: int = 0) -> Layout:
    """The key layout for ``n`` robots with ``abits`` attribute bits per robot."""
    coff = 2 * ((n + 2) // 2)
    # A power of two, so that decoding a code is shifts and masks.
    row = 1 << coff.bit_length()
    rows = 2 * n + 3
    pbits = max(1, int(rows * row - 1).bit_length())
    cbits = pbits + abits
    if cbits > 64:
        raise ValueError("robot code wider than a word")
    per_word = 64 // cbits
    words = -(-n // per_word)
    return Layout(n, abits, coff, row, rows, cbits, per_word, words, row.bit_length() - 1)


#: The ``dh`` that :func:`canonical_key` returns for robots outside the layout.
OUT_OF_BOUNDS = -(1 << 20)

# Field positions in Layout.array.
_N, _ABITS, _COFF, _ROW, _ROWS, _CBITS, _PER, _WORDS, _ROW_BITS = range(9)


@njit(cache=True)
def robot_code(lay, c, h, attr):
    """The code of a robot at ``(c, h)`` relative to the anchor, or -1 if out of bounds."""
    if h < 0 or h >= lay[_ROWS]:
        return -1
    k = (c + lay[_COFF] - (h & 1)) >> 1
    if k < 0 or k >= lay[_ROW]:
        return -1
    return (((h << lay[_ROW_BITS]) | k) << lay[_ABITS]) | attr


@njit(cache=True)
def code_cell(lay, code):
    """``(c, h, attr)`` of a code."""
    attr = code & ((1 << lay[_ABITS]) - 1)
    pos = code >> lay[_ABITS]
    h = pos >> lay[_ROW_BITS]
    k = pos & (lay[_ROW] - 1)
    return 2 * k - lay[_COFF] + (h & 1), h, attr


@njit(cache=True)
def _sort(codes, n):
    for i in range(1, n):
        x = codes[i]
        j = i - 1
        while j >= 0 and codes[j] > x:
            codes[j + 1] = codes[j]
            j -= 1
        codes[j + 1] = x


@njit(cache=True)
def pack_codes(lay, codes, out):
    """Write sorted ``codes`` of all robots into the key ``out`` (``words`` uint64)."""
    per, cbits = lay[_PER], lay[_CBITS]
    i = 0
    for w in range(lay[_WORDS]):
        word = np.uint64(0)
        shift = 0
        for _ in range(per):
            if i == lay[_N]:
                break
            word |= np.uint64(codes[i]) << np.uint64(shift)
            shift += cbits
            i += 1
        out[w] = word


@njit(cache=True)
def unpack_codes(lay, key, codes):
    """The sorted robot codes of a key."""
    per, cbits = lay[_PER], lay[_CBITS]
    mask = np.uint64((1 << cbits) - 1)
    i = 0
    for w in range(lay[_WORDS]):
        word = key[w]
        for _ in range(per):
            if i == lay[_N]:
                break
            codes[i] = np.int64(word & mask)
            word >>= np.uint64(cbits)
            i += 1


@njit(cache=True)
def _translated(lay, cs, hs, attrs, codes):
    """Sorted codes of the robots translated to their anchor; returns the anchor
    ``(c0, h0)`` and whether the robots fit the layout."""
    n = lay[_N]
    c0, h0 = cs[0], hs[0]
    for i in range(1, n):
        if hs[i] < h0 or (hs[i] == h0 and cs[i] < c0):
            c0, h0 = cs[i], hs[i]
    for i in range(n):
        code = robot_code(lay, cs[i] - c0, hs[i] - h0, attrs[i])
        if code < 0:
            return c0, h0, False
        codes[i] = code
    # The robots of a round come nearly sorted (groups in order, a few moved): insertion
    # sort is close to linear on them.
    _sort(codes, n)
    return c0, h0, True


@njit(cache=True)
def _mirrored(lay, codes, spare):
    """The sorted codes of the mirror image ``c -> cm - c`` of sorted ``codes``, ``cm`` the
    rightmost column of the anchor row (so the image is anchored too); returns ``cm`` and
    whether the image fits the layout. Mirroring reverses each row's vertices and keeps
    the order of the robots on one vertex, so no sort is needed."""
    n = lay[_N]
    row_end = 0
    while row_end < n and (codes[row_end] >> lay[_ABITS]) >> lay[_ROW_BITS] == 0:
        row_end += 1
    cm, _, _ = code_cell(lay, codes[row_end - 1])
    out = 0
    start = 0
    while start < n:
        h = (codes[start] >> lay[_ABITS]) >> lay[_ROW_BITS]
        stop = start
        while stop < n and (codes[stop] >> lay[_ABITS]) >> lay[_ROW_BITS] == h:
            stop += 1
        # Vertex runs of the row from the last to the first.
        v_end = stop
        while v_end > start:
            v_start = v_end - 1
            pos = codes[v_start] >> lay[_ABITS]
            while v_start > start and codes[v_start - 1] >> lay[_ABITS] == pos:
                v_start -= 1
            for i in range(v_start, v_end):
                c, hh, a = code_cell(lay, codes[i])
                code = robot_code(lay, cm - c, hh, a)
                if code < 0:
                    return cm, False
                spare[out] = code
                out += 1
            v_end = v_start
        start = stop
    return cm, True


@njit(cache=True)
def _mirror_smaller(lay, codes):
    """Whether the mirror image of sorted ``codes`` is the smaller tuple of groups
    ``(c, h, attr, count)`` (the order :func:`verifier.world.configuration.canonical_state` keeps
    the smaller image by), decided without building the image: the image's groups
    are generated in their order (rows ascending; a row's vertices right to left; a
    vertex's robots in order), and the comparison usually ends within the first rows."""
    n = lay[_N]
    ab, rb = lay[_ABITS], lay[_ROW_BITS]
    re = 0
    while re < n and (codes[re] >> ab) >> rb == 0:
        re += 1
    cm, _, _ = code_cell(lay, codes[re - 1])
    rs = 0
    ve = re
    vs = ve - 1
    while vs > rs and codes[vs - 1] >> ab == codes[ve - 1] >> ab:
        vs -= 1
    p = vs
    i = 0
    while i < n:
        ki = 1
        while i + ki < n and codes[i + ki] == codes[i]:
            ki += 1
        kj = 1
        while p + kj < ve and codes[p + kj] == codes[p]:
            kj += 1
        ca, ha, fa = code_cell(lay, codes[i])
        c, hb, fb = code_cell(lay, codes[p])
        cb = cm - c
        if cb != ca:
            return cb < ca
        if hb != ha:
            return hb < ha
        if fb != fa:
            return fb < fa
        if kj != ki:
            return kj < ki
        i += ki
        p += kj
        if p == ve:
            ve = vs
            if ve == rs:
                rs = re
                if rs == n:
                    break
                h = (codes[rs] >> ab) >> rb
                re = rs
                while re < n and (codes[re] >> ab) >> rb == h:
                    re += 1
                ve = re
            vs = ve - 1
            while vs > rs and codes[vs - 1] >> ab == codes[ve - 1] >> ab:
                vs -= 1
            p = vs
    return False


@njit(cache=True)
def canonical_key(lay, cs, hs, attrs, mirror, codes, spare, out):
    """Canonicalise robots ``(cs, hs, attrs)`` into the key ``out``.

    Returns the transform from the canonical coordinates back to the given ones
    as ``(mirrored, dc, dh)`` (:data:`verifier.world.configuration.Transform`), with
    ``dh = OUT_OF_BOUNDS`` if the configuration exceeds the layout's bounds.
    ``codes`` and ``spare`` are scratch arrays of ``n`` int64.
    """
    c0, h0, fits = _translated(lay, cs, hs, attrs, codes)
    if not fits:
        return 0, 0, OUT_OF_BOUNDS
    if mirror and _mirror_smaller(lay, codes):
        cm, fits = _mirrored(lay, codes, spare)
        if not fits:
            return 0, 0, OUT_OF_BOUNDS
        pack_codes(lay, spare, out)
        # Real c = c0 + c_rel = c0 + cm - c_image.
        return 1, c0 + cm, h0
    pack_codes(lay, codes, out)
    return 0, c0, h0


@njit(cache=True)
def hash_key(key, words):
    """A 64-bit mix of a key's words (splitmix64 finaliser per word)."""
    x = np.uint64(0x9E3779B97F4A7C15)
    for w in range(words):
        x ^= key[w]
        x ^= x >> np.uint64(30)
        x *= np.uint64(0xBF58476D1CE4E5B9)
        x ^= x >> np.uint64(27)
        x *= np.uint64(0x94D049BB133111EB)
        x ^= x >> np.uint64(31)
    return x


# ---------------------------------------------------------------- python side

def encode_groups(lay: Layout, groups, mirror: bool) -> tuple[np.ndarray, tuple]:
    """The key of a multiset of groups ``(c, h, attr, count)`` and the transform back."""
    cs, hs, attrs = [], [], []
    for c, h, a, k in groups:
        cs += [c] * k
        hs += [h] * k
        attrs += [a] * k
    if len(cs) != lay.n:
        raise ValueError(f"{len(cs)} robots, the layout holds {lay.n}")
    out = np.zeros(lay.words, dtype=np.uint64)
    scratch = np.zeros(lay.n, dtype=np.int64), np.zeros(lay.n, dtype=np.int64)
    m, dc, dh = canonical_key(lay.array, np.array(cs, dtype=np.int64), np.array(hs, dtype=np.int64),
                              np.array(attrs, dtype=np.int64), mirror, *scratch, out)
    if dh == OUT_OF_BOUNDS:
        raise ValueError("configuration outside the key layout's bounds")
    return out, (bool(m), int(dc), int(dh))


def decode_key(lay: Layout, key) -> tuple[tuple[int, int, int, int], ...]:
    """The state of a key as :mod:`verifier.world.configuration` writes it: groups
    ``(c, h, attr, count)`` sorted by ``(h, c, attr)``."""
    codes = np.zeros(lay.n, dtype=np.int64)
    unpack_codes(lay.array, np.asarray(key, dtype=np.uint64), codes)
    groups: list[list[int]] = []
    previous = -1
    for code in codes.tolist():
        if code == previous:
            groups[-1][3] += 1
            continue
        c, h, a = code_cell(lay.array, code)
        groups.append([int(c), int(h), int(a), 1])
        previous = code
    return tuple(tuple(g) for g in groups)
