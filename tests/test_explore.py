"""The generic explorer on a toy model: breadth-first order, parents, SCCs, limits."""

import pytest

from verifier.explore import Limits, SearchLimit, explore, path_to, strongly_connected_components


class Counter:
    """States 0..9; i -> i+1 and i -> 2i (mod 10); state 7 is not expanded."""

    def successors(self, state):
        return [("inc", (state + 1) % 10), ("dbl", (2 * state) % 10)]

    def expand(self, state):
        return state != 7


def test_breadth_first_depths_and_paths():
    g = explore(Counter(), [1])
    assert g.states[0] == 1 and g.initial == [0]
    assert g.depth == sorted(g.depth)
    i = g.index[8]
    path = path_to(g, i)
    assert [g.states[j] for j, _ in path][0] == 1 and path[-1][0] == i
    assert len(path) - 1 == g.depth[i] == 3  # 1 -> 2 -> 4 -> 8
    assert not g.expanded[g.index[7]] and g.edges[g.index[7]] == ()


def test_scc_reverse_topological():
    edges = {0: [1], 1: [2], 2: [1, 3], 3: []}
    comps = strongly_connected_components([0, 1, 2, 3], lambda v: edges[v])
    assert [sorted(c) for c in comps] == [[3], [1, 2], [0]]


def test_search_limit():
    with pytest.raises(SearchLimit):
        explore(Counter(), [1], Limits(max_states=3))
