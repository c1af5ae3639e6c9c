"""P4 compiled: exact worst-case epochs on the reduced epoch graph, and FSYNC rounds.

:func:`epoch_values` is :func:`verifier.epochs.epoch_values` on CSR arrays (the
soundness of the reduced graph is argued in :mod:`verifier.epochs`): components
in reverse topological order share the best value over the rounds leaving them,
1 for a round into a gathered state, plus 1 for a round that ends the epoch; a
round that ends the epoch inside a component is a fair livelock, and the values
are unbounded.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .rounds import EXPANDED, FSYNC, GATHERED, state_rounds

__all__ = ["epoch_values", "fsync_rounds"]


@njit(cache=True)
def epoch_values(indptr, indices, labels, flags, comp, order, start):
    """Worst-case remaining epochs of every epoch state; ``ok`` is False when a round that
    ends an epoch lies inside a component (unbounded)."""
    n = len(indptr) - 1
    value = np.zeros(n, dtype=np.int64)
    for k in range(len(start) - 1):
        best = 0
        for q in range(start[k], start[k + 1]):
            u = order[q]
            for e in range(indptr[u], indptr[u + 1]):
                v = indices[e]
                full = labels[e] & 1
                if comp[v] == k:
                    if full:
                        return value, False
                    continue
                if not flags[v] & EXPANDED:
                    gain = 1  # the round gathers the robots in the current epoch
                else:
                    gain = value[v] + full
                if gain > best:
                    best = gain
        for q in range(start[k], start[k + 1]):
            value[order[q]] = best
    return value, True


@njit(cache=True, parallel=True)
def fsync_rounds(lay, keys, mirror, gmove, frame_shift, l3bad, l6, limit):
    """Rounds until gathered when everybody is activated every round, per state; -1 if
    the run repeats a configuration first, or exceeds ``limit`` rounds
    (:func:`verifier.epochs.fsync_rounds`)."""
    n = lay[0]
    words = lay[7]
    out = np.full(len(keys), -1, dtype=np.int64)
    blocks = 64
    size = max(1, -(-len(keys) // blocks))
    for b in prange(blocks):
        ints = np.zeros((20, max(n + 1, 2)), dtype=np.int64)
        occ = np.zeros((lay[4] + 4) * (2 * lay[2] + 5), dtype=np.uint8)
        tmp = np.zeros(words, dtype=np.uint64)
        near = np.zeros(max(n, 1) * max(n, 1), dtype=np.int64)
        bad = np.zeros(3, dtype=np.int64)
        seen = np.zeros((limit + 1, words), dtype=np.uint64)
        succ = np.zeros((1, words), dtype=np.uint64)
        labels = np.zeros(1, dtype=np.int16)
        for i in range(b * size, min(len(keys), (b + 1) * size)):
            for w in range(words):
                seen[0, w] = keys[i, w]
            rounds = 0
            while True:
                count, f = state_rounds(lay, seen[rounds], FSYNC, mirror, gmove, frame_shift, l3bad, l6,
                                        ints, occ, tmp, near, succ, labels, 0, bad)
                if f & GATHERED:
                    out[i] = rounds
                    break
                if count <= 0 or rounds >= limit:
                    break
                repeated = False
                for r in range(rounds + 1):
                    same = True
                    for w in range(words):
                        if seen[r, w] != succ[0, w]:
                            same = False
                            break
                    if same:
                        repeated = True
                        break
                if repeated:
                    break
                rounds += 1
                for w in range(words):
                    seen[rounds, w] = succ[0, w]
    return out
