"""P2 (Lemma 7): no robot leaves the bounding polygon of its initial configuration.

The polygon of docs/spec.md §7 is the set of vertices with ``c_min <= c <= c_max``,
``h <= h_max``, ``h + c >= h_min + c_min`` and ``h - c >= h_min - c_max``, so it
is enough to know, for every state, the extreme values of the five linear
functionals ``c`` (min and max), ``h`` (max), ``h + c`` and ``h - c`` (min) over
every vertex occupied in any state reachable from it, itself included. Those
*reachable extremes* do not depend on which initial configuration led to the
state, so one bottom-up pass over the shared graph serves every initial
configuration.

States are stored up to translation and mirror, so each edge carries the
transform from the successor's coordinates to the state's. Inside a strongly
connected component the transforms around a cycle compose to a *loop*: the
identity, a reflection ``c -> a - c`` (both mirror images are reachable; the
extremes are closed under it), or anything else, which generates a translation
and means the swarm drifts without bound (the extremes are infinite, and every
polygon is left).
"""

from __future__ import annotations

from collections import deque

from ..explore import Graph, strongly_connected_components
from ..world.configuration import IDENTITY, Transform, apply, compose
from ..world.grid import BoundingPolygon

__all__ = ["Extremes", "reachable_extremes", "leaves_polygon", "polygon_of", "inverse", "escape_path",
           "transforms_to_root", "condensation", "placed_search", "walk"]

#: ``(min c, max c, max h, min h+c, min h-c)``, or ``None`` for unbounded.
Extremes = tuple[int, int, int, int, int] | None


def inverse(t: Transform) -> Transform:
    mirrored, dc, dh = t
    return (True, dc, -dh) if mirrored else (False, -dc, -dh)


def _own(state) -> Extremes:
    cs = [g[0] for g in state]
    hs = [g[1] for g in state]
    return (min(cs), max(cs), max(hs), min(c + h for c, h in zip(cs, hs)),
            min(h - c for c, h in zip(cs, hs)))


def _moved(e: Extremes, t: Transform) -> Extremes:
    """The extremes of the image of a vertex set under ``t``."""
    if e is None:
        return None
    lo, hi, top, hpc, hmc = e
    mirrored, dc, dh = t
    if mirrored:
        lo, hi, hpc, hmc = -hi, -lo, hmc, hpc
    return (lo + dc, hi + dc, top + dh, hpc + dh + dc, hmc + dh - dc)


def _join(a: Extremes, b: Extremes) -> Extremes:
    if a is None or b is None:
        return None
    return (min(a[0], b[0]), max(a[1], b[1]), max(a[2], b[2]), min(a[3], b[3]), min(a[4], b[4]))


def _closure(loops: set[Transform]) -> tuple[bool, Transform | None]:
    """Whether the loops of a component stay bounded, and the reflection they contain, if any."""
    reflections = set()
    for mirrored, dc, dh in loops:
        if dh or not mirrored and dc:
            return False, None
        if mirrored:
            reflections.add((True, dc, 0))
    if len(reflections) > 1:
        return False, None
    return True, next(iter(reflections), None)


def transforms_to_root(graph: Graph, component) -> dict[int, Transform]:
    """For each state of a strongly connected component, the transform placing it in the
    coordinates of the component's first state (its root), along a breadth-first tree."""
    members = set(component)
    root = component[0]
    to_root: dict[int, Transform] = {root: IDENTITY}
    queue = deque([root])
    while queue:
        u = queue.popleft()
        for v, (_, t) in graph.edges[u]:
            if v in members and v not in to_root:
                to_root[v] = compose(to_root[u], t)
                queue.append(v)
    return to_root


def condensation(graph: Graph):
    """The strongly connected components, sinks first, each with what a bottom-up pass
    needs: its states (the first is its root), the transform placing each in the root's
    coordinates, its *loops* (the transforms, other than the identity, that cycles through
    the root compose to) and its *exits* (each edge leaving it: the successor, and the
    transform placing the successor in the root's coordinates)."""
    succ = lambda i: (j for j, _ in graph.edges[i])
    for component in strongly_connected_components(range(len(graph.states)), succ):
        members = set(component)
        to_root = transforms_to_root(graph, component)
        loops, exits = set(), []
        for u in component:
            for v, (_, t) in graph.edges[u]:
                placed = compose(to_root[u], t)
                if v in members:
                    loop = compose(placed, inverse(to_root[v]))
                    if loop != IDENTITY:
                        loops.add(loop)
                else:
                    exits.append((v, placed))
        yield component, to_root, loops, exits


def reachable_extremes(graph: Graph) -> list[Extremes]:
    """The reachable extremes of every state, in its own coordinates."""
    result: list[Extremes] = [None] * len(graph.states)
    for component, to_root, loops, exits in condensation(graph):
        total: Extremes = _own(graph.states[component[0]])
        for u in component:
            total = _join(total, _moved(_own(graph.states[u]), to_root[u]))
        for v, placed in exits:
            total = _join(total, _moved(result[v], placed))
        bounded, reflection = _closure(loops)
        if not bounded:
            total = None
        elif reflection is not None:
            total = _join(total, _moved(total, reflection))
        for u in component:
            result[u] = _moved(total, inverse(to_root[u]))
    return result


def polygon_of(state) -> BoundingPolygon:
    """The bounding polygon of an initial state, in its own coordinates."""
    cs = [g[0] for g in state]
    hs = [g[1] for g in state]
    return BoundingPolygon(min(cs), max(cs), min(hs), max(hs))


def leaves_polygon(extremes: Extremes, poly: BoundingPolygon) -> bool:
    """Whether a vertex set with these extremes has a vertex outside ``poly``."""
    if extremes is None:
        return True
    lo, hi, top, hpc, hmc = extremes
    return (lo < poly.c_min or hi > poly.c_max or top > poly.h_max
            or hpc < poly.h_min + poly.c_min or hmc < poly.h_min - poly.c_max)


def placed_search(graph: Graph, start: int, max_depth: int | None = None):
    """Breadth first over ``(state, transform)`` pairs from initial state ``start``, the
    transform placing the state in the start's coordinates, at most ``max_depth``
    rounds deep: yields each pair (before following its edges) and the parent map that
    :func:`walk` reads."""
    begin = (start, IDENTITY)
    parent: dict = {begin: None}
    frontier = [begin]
    depth = 0
    while frontier:
        following = []
        for node in frontier:
            yield node, parent
            if max_depth is not None and depth >= max_depth:
                continue
            i, t = node
            for j, label in graph.edges[i]:
                child = (j, compose(t, label[1]))
                if child not in parent:
                    parent[child] = (node, label)
                    following.append(child)
        frontier = following
        depth += 1


def walk(parent, node) -> list:
    """The path from the search's start to ``node``, as ``(state, label)`` pairs
    (:func:`verifier.explore.path_to`'s form)."""
    path = []
    while parent[node] is not None:
        prev, label = parent[node]
        path.append((node[0], label))
        node = prev
    path.append((node[0], None))
    return path[::-1]


def escape_path(graph: Graph, start: int, max_depth: int | None = None):
    """A shortest path from initial state ``start`` to a state with a robot outside its polygon.

    Returns the path (``(state, label)`` pairs, :func:`verifier.explore.path_to`'s form),
    or ``None`` if none is found within ``max_depth`` steps.
    """
    poly = polygon_of(graph.states[start])
    for node, parent in placed_search(graph, start, max_depth):
        i, t = node
        if any(not poly.contains(apply(t, g[0], g[1])) for g in graph.states[i]):
            return walk(parent, node)
    return None
