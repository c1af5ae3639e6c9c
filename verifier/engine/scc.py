"""Strongly connected components of a CSR graph, compiled (Tarjan's algorithm, iterative).

Components are numbered in the order Tarjan completes them, which is reverse
topological: every component gets a larger number than every component it can
reach, so a pass in increasing number sees successors first (as
:func:`verifier.explore.strongly_connected_components` lists them).
"""

from __future__ import annotations

import numpy as np

from .jit import njit

__all__ = ["tarjan", "members_by_component", "self_looped"]


@njit(cache=True)
def tarjan(indptr, indices, allowed):
    """Component number of every node (-1 where ``allowed`` is 0; edges to such nodes are
    ignored) and the number of components."""
    n = len(indptr) - 1
    # int32 node numbers (and int64 edge positions): 25 bytes a node.
    index = np.full(n, -1, dtype=np.int32)
    low = np.zeros(n, dtype=np.int32)
    comp = np.full(n, -1, dtype=np.int32)
    on_stack = np.zeros(n, dtype=np.uint8)
    stack = np.empty(n, dtype=np.int32)
    work_node = np.empty(n, dtype=np.int32)
    work_edge = np.empty(n, dtype=np.int64)
    sp = 0
    counter = 0
    ncomp = 0
    for root in range(n):
        if index[root] >= 0 or not allowed[root]:
            continue
        wp = 0
        work_node[0] = root
        work_edge[0] = indptr[root]
        wp = 1
        index[root] = low[root] = counter
        counter += 1
        stack[sp] = root
        sp += 1
        on_stack[root] = 1
        while wp:
            v = work_node[wp - 1]
            e = work_edge[wp - 1]
            advanced = False
            while e < indptr[v + 1]:
                w = indices[e]
                e += 1
                if not allowed[w]:
                    continue
                if index[w] < 0:
                    work_edge[wp - 1] = e
                    index[w] = low[w] = counter
                    counter += 1
                    stack[sp] = w
                    sp += 1
                    on_stack[w] = 1
                    work_node[wp] = w
                    work_edge[wp] = indptr[w]
                    wp += 1
                    advanced = True
                    break
                if on_stack[w] and index[w] < low[v]:
                    low[v] = index[w]
            if advanced:
                continue
            work_edge[wp - 1] = e
            wp -= 1
            if wp:
                u = work_node[wp - 1]
                if low[v] < low[u]:
                    low[u] = low[v]
            if low[v] == index[v]:
                while True:
                    sp -= 1
                    w = stack[sp]
                    on_stack[w] = 0
                    comp[w] = ncomp
                    if w == v:
                        break
                ncomp += 1
    return comp, ncomp


@njit(cache=True)
def self_looped(indptr, indices, allowed):
    """Whether each node (where ``allowed``) has an edge to itself."""
    n = len(indptr) - 1
    out = np.zeros(n, dtype=np.bool_)
    for v in range(n):
        if allowed[v]:
            for e in range(indptr[v], indptr[v + 1]):
                if indices[e] == v:
                    out[v] = True
                    break
    return out


@njit(cache=True)
def _bucket(comp, ncomp):
    start = np.zeros(ncomp + 1, dtype=np.int64)
    for v in range(len(comp)):
        if comp[v] >= 0:
            start[comp[v] + 1] += 1
    for k in range(ncomp):
        start[k + 1] += start[k]
    fill = start[:-1].copy()
    order = np.empty(start[ncomp], dtype=np.int64)
    for v in range(len(comp)):
        k = comp[v]
        if k >= 0:
            order[fill[k]] = v
            fill[k] += 1
    return order, start


def members_by_component(comp: np.ndarray, ncomp: int) -> tuple[np.ndarray, np.ndarray]:
    """``(order, start)``: the nodes of component ``k`` are ``order[start[k]:start[k+1]]``,
    in increasing index (a counting sort)."""
    return _bucket(comp, ncomp)
