"""Exact worst-case epochs (docs/spec.md §6): the reduced computation against the naive one over
(labelled configuration, set of robots activated in the current epoch) with every
activation subset, on every configuration of up to 5 robots and every multiplicity
configuration of up to 4 (the 186 of 5 robots, half a minute of the naive computation, with
``pytest -m slow``)."""

import pytest
from reference import initial_configurations, naive_worst_epochs

from verifier.models.epochs import fsync_rounds, worst_epochs
from verifier.models.ssync import SsyncModel
from verifier.studies.mutants import single_view_mutants
from verifier.world.rules import paper_table

PAPER = paper_table()


def reduced_by_configuration(table, n, multiplicity):
    model = SsyncModel(table)
    states = model.initial_states(n, multiplicity)
    graph, values, _, starts = worst_epochs(model, states)
    return model, {s: values[graph.index[starts[s]]] for s in states}


def compare(table, n, multiplicity):
    model, reduced = reduced_by_configuration(table, n, multiplicity)
    checked = 0
    for positions, frames in initial_configurations(n, multiplicity, ("identity",)):
        state = model.canonical([(c, h, 0, 1) for c, h in positions])[0]
        assert naive_worst_epochs(table, positions, frames) == reduced[state], positions
        checked += 1
    return checked, reduced


@pytest.mark.parametrize("n", [1, 2, 3, 4, pytest.param(5, marks=pytest.mark.slow)])
def test_reduction_matches_naive_on_distinct_vertices(n):
    checked, reduced = compare(PAPER, n, multiplicity=False)
    assert checked == [1, 3, 11, 44, 186][n - 1]
    assert max(reduced.values()) == max(n - 1, 0)


@pytest.mark.parametrize("n", range(1, 5))
def test_reduction_matches_naive_with_multiplicity(n):
    compare(PAPER, n, multiplicity=True)


def acyclic_mutants():
    """Mutants whose rounds never revisit a configuration (the naive recursion needs that)."""
    from verifier.checking.run import run
    out = []
    for m in single_view_mutants(PAPER)[::4]:
        result = run(m.table, max_robots=4)
        if not result.violations.get("P3") and not result.violations.get("P1"):
            out.append(m)
    return out


@pytest.mark.parametrize("mutant", acyclic_mutants(), ids=lambda m: m.label)
def test_reduction_matches_naive_on_mutants(mutant):
    compare(mutant.table, 4, multiplicity=False)


def test_fsync_rounds_of_a_vertical_line():
    model = SsyncModel(PAPER)
    line = model.canonical([(0, 2 * i, 0, 1) for i in range(5)])[0]
    assert fsync_rounds(model, line) == 4
