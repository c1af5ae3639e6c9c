"""P5 (Gupta & Kulkarni, EDCC 2024): the gathering point is determined by the initial configuration.

The follow-up paper argues that Algorithm 1 is lattice-linear, so every schedule
from one initial configuration that gathers gathers on the same vertex. A
violation is two schedules from one start that reach gathered configurations
on different vertices (in the start's coordinates). A schedule *gathers on* the
vertex of every gathered configuration it reaches; when gathering is permanent
(P3) that is the vertex it ends on. With explicit frames the frames are part of
the initial configuration: the adversary fixes them once (docs/spec.md §2), and P5 asks
about the scheduler's choices after that.

States are stored up to translation (and mirror), so the vertex is tracked
relative to each state's own coordinates: every state gets its *reachable
gathering points*, the vertices (in its own coordinates) of the gathered states
reachable from it, itself included. Like P2's reachable extremes
(:mod:`verifier.properties.polygon`) they do not depend on which start led to the state,
so one bottom-up pass over the condensation serves every start, along the
transforms the edges carry. Only "none, one, or two or more" matters, so a set
keeps at most two points: the image of a set of two or more points under a
transform (injective) has two or more. Inside a strongly connected component
the transforms around a cycle compose to a *loop*, and the component's points
are closed under every loop (the same state, placed by the loop, reaches them
again): a loop that moves a point, a translation or a reflection off the
point, gives a second point.
"""

from __future__ import annotations

from ..explore import Graph
from ..world.configuration import Transform, apply
from .polygon import condensation, inverse, placed_search, walk

__all__ = ["Points", "reachable_points", "scattered", "gathering_pair", "gathering_vertex"]

#: At most two distinct gathering points, sorted; two stands for "two or more".
Points = tuple[tuple[int, int], ...]


def _image(points: Points, t: Transform) -> Points:
    return tuple(sorted(apply(t, c, h) for c, h in points))


def _union(a: Points, b: Points) -> Points:
    return tuple(sorted(set(a) | set(b))[:2])


def gathering_vertex(state) -> tuple[int, int]:
    """The vertex of a gathered state, in its own coordinates."""
    return state[0][0], state[0][1]


def reachable_points(graph: Graph, gathered) -> list[Points]:
    """The reachable gathering points of every state, in its own coordinates; ``gathered``
    is the model's test of a gathered state."""
    result: list[Points] = [()] * len(graph.states)
    for component, to_root, loops, exits in condensation(graph):
        total: Points = ()
        for u in component:
            if gathered(graph.states[u]):
                total = _union(total, _image((gathering_vertex(graph.states[u]),), to_root[u]))
        for v, placed in exits:
            total = _union(total, _image(result[v], placed))
        for loop in sorted(loops):
            total = _union(total, _image(total, loop))
        for u in component:
            result[u] = _image(total, inverse(to_root[u]))
    return result


def scattered(graph: Graph, points: list[Points]) -> list[int]:
    """The initial states, in order, from which schedules gather on two or more vertices."""
    return [i for i in graph.initial if len(points[i]) > 1]


def gathering_pair(graph: Graph, start: int, gathered, max_depth: int | None = None):
    """Two schedules from initial state ``start`` that gather on different vertices: the
    shortest that gathers at all, and the shortest that gathers elsewhere.

    A breadth-first search over ``(state, transform)`` pairs
    (:func:`verifier.properties.polygon.placed_search`). Returns two paths (``(state, label)``
    lists as :func:`verifier.explore.path_to` gives) and the two vertices, or ``None``
    if no such pair is found within ``max_depth`` rounds.
    """
    first = None
    for node, parent in placed_search(graph, start, max_depth):
        i, t = node
        if gathered(graph.states[i]):
            point = apply(t, *gathering_vertex(graph.states[i]))
            if first is None:
                first = (walk(parent, node), point)
            elif point != first[1]:
                return first[0], walk(parent, node), first[1], point
    return None
