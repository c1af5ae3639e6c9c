"""A model checker's core that knows nothing about robots.

A model is three pure functions, in the manner of stateright: the initial
states, ``successors(state)`` giving ``(label, next_state)`` pairs in a fixed
order, and ``expand(state)`` saying whether a state's successors are followed
at all (the robot models stop at states that already break connectivity,
docs/spec.md §7). :func:`explore` builds the reachable graph breadth first, so state
indices are in order of distance from the initial set and the parent links give
shortest paths; :func:`strongly_connected_components` and :func:`path_to` are
the graph algorithms the properties need.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Callable, Hashable, Iterable, Protocol, Sequence

__all__ = ["Model", "Graph", "explore", "path_to", "strongly_connected_components",
           "SearchLimit", "Limits", "resident_memory"]


class Model(Protocol):
    """What :func:`explore` runs over."""

    def successors(self, state: Hashable) -> Sequence[tuple[object, Hashable]]: ...

    def expand(self, state: Hashable) -> bool: ...


class SearchLimit(Exception):
    """The search reached a limit: the result is incomplete, never "holds"."""


@dataclass(frozen=True)
class Limits:
    """Where a search stops as incomplete: distinct states stored, resident memory in bytes."""

    max_states: int | None = None
    max_memory: int | None = None

    def check(self, states: int):
        if self.max_states is not None and states > self.max_states:
            raise SearchLimit(f"more than {self.max_states} states")
        if self.max_memory is not None and resident_memory() > self.max_memory:
            raise SearchLimit(f"resident memory above {self.max_memory // 2**20} MiB")


def resident_memory() -> int:
    """This process's resident set size in bytes (Linux /proc; elsewhere the peak so far)."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        import resource
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


@dataclass
class Graph:
    """The reachable state graph.

    ``edges[i]`` lists ``(j, label)`` for every successor ``j`` of state ``i`` in
    the model's order; ``parent[i]`` is ``(k, label)`` of the BFS tree (``None``
    for initial states); ``depth[i]`` is the number of steps from the initial set.
    """

    states: list = field(default_factory=list)
    index: dict = field(default_factory=dict)
    edges: list = field(default_factory=list)
    parent: list = field(default_factory=list)
    depth: list = field(default_factory=list)
    expanded: bytearray = field(default_factory=bytearray)
    initial: list = field(default_factory=list)

    @property
    def transitions(self) -> int:
        return sum(len(e) for e in self.edges)

    def _add(self, state, parent, depth) -> int:
        i = len(self.states)
        self.index[state] = i
        self.states.append(state)
        self.edges.append(())
        self.parent.append(parent)
        self.depth.append(depth)
        self.expanded.append(0)
        return i


def explore(model: Model, initial_states: Iterable[Hashable], limits: Limits = Limits(),
            progress: Callable[[int], None] | None = None) -> Graph:
    """Breadth-first search over everything reachable from ``initial_states``.

    Raises
    ------
    SearchLimit
        When more than ``limits.max_states`` distinct states would be stored, or
        the process holds more than ``limits.max_memory`` bytes (checked every
        1024 expansions).
    """
    graph = Graph()
    for state in initial_states:
        if state not in graph.index:
            graph.initial.append(graph._add(state, None, 0))
    head = 0
    while head < len(graph.states):
        i = head
        head += 1
        state = graph.states[i]
        if not model.expand(state):
            continue
        graph.expanded[i] = 1
        out = []
        for label, nxt in model.successors(state):
            j = graph.index.get(nxt)
            if j is None:
                if limits.max_states is not None and len(graph.states) >= limits.max_states:
                    raise SearchLimit(f"more than {limits.max_states} states")
                j = graph._add(nxt, (i, label), graph.depth[i] + 1)
            out.append((j, label))
        graph.edges[i] = out
        if not i & 0x3FF:
            limits.check(len(graph.states))
            if progress is not None:
                progress(len(graph.states))
    return graph


def path_to(graph: Graph, i: int) -> list[tuple[int, object]]:
    """The BFS-tree path to state ``i``: ``[(initial, None), (s1, label1), ..., (i, label_k)]``."""
    path = []
    while True:
        link = graph.parent[i]
        path.append((i, None if link is None else link[1]))
        if link is None:
            return path[::-1]
        i = link[0]


def strongly_connected_components(nodes: Iterable[int], successors: Callable[[int], Iterable[int]]) -> list[list[int]]:
    """Tarjan's algorithm, iterative; components come out in reverse topological order
    (every component after all components it can reach)."""
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[int] = []
    components = []
    counter = 0
    for root in nodes:
        if root in index:
            continue
        work = [(root, iter(successors(root)))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, it = work[-1]
            advanced = False
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(successors(w))))
                    advanced = True
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            if advanced:
                continue
            work.pop()
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
            if low[v] == index[v]:
                component = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    component.append(w)
                    if w == v:
                        break
                components.append(component)
    return components
