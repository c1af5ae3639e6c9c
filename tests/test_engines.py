"""The compiled engine against the python engine and the simple reference (tests/reference.py).

The two engines number states alike, so beyond agreeing on counts and verdicts
they must write the same summary and the same traces byte for byte (timings
aside); the reference, which shares no code with either, must agree on every
property's first violating n.
"""

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from masks import without_timings
from reference import REFERENCE_PROPERTIES, agrees, reference_first_violations

from verifier.checking.compiled_batch import epoch_starts, initial_keys
from verifier.checking.run import run
from verifier.engine.keys import decode_key, encode_groups, layout
from verifier.engine.model import tables_of
from verifier.engine.rounds import EPOCHS
from verifier.engine.scc import members_by_component, tarjan
from verifier.engine.search import search
from verifier.engine.values import epoch_values
from verifier.engine.values import fsync_rounds as compiled_fsync_rounds
from verifier.models.epochs import fsync_rounds, worst_epochs
from verifier.models.ssync import SsyncModel
from verifier.reports.summary import summary_document
from verifier.studies.mutants import single_view_mutants
from verifier.world.configuration import canonical_state
from verifier.world.grid import DIRECTIONS, OFFSETS, STAY
from verifier.world.rules import RuleTable, paper_table

PAPER = paper_table()
MUTANTS = single_view_mutants(PAPER)


def _document(result) -> str:
    doc = summary_document(result)
    doc["witness"] = result.witness
    doc["traces"] = {p: v.trace for p, v in result.violations.items()}
    return without_timings(json.dumps(doc, sort_keys=True))


def assert_same_run(table, max_robots, **options):
    """Both engines give the same summary, traces and witness, apart from timings."""
    compiled = run(table, max_robots=max_robots, engine="compiled", **options)
    python = run(table, max_robots=max_robots, engine="python", **options)
    assert compiled.status in ("holds", "violated")
    assert _document(compiled) == _document(python)
    return compiled


def first_violations(result):
    return {p: (result.violations[p].n if p in result.violations else None) for p in REFERENCE_PROPERTIES}


# ---------------------------------------------------------------- keys

@settings(max_examples=300, deadline=None)
@given(st.integers(1, 12), st.integers(0, 2), st.booleans(), st.randoms(use_true_random=False))
def test_keys_decode_to_the_python_canonical_state(n, abits, mirror, rng):
    cells = [(0, 0)]
    for _ in range(n - 1):
        c, h = rng.choice(cells)
        dc, dh = OFFSETS[rng.randrange(6)]
        cells.append((c + dc, h + dh))
    groups = [(c + 7, h - 3, rng.randrange(1 << abits), 1) for c, h in cells]
    lay = layout(n, abits)
    key, transform = encode_groups(lay, groups, mirror)
    assert (decode_key(lay, key), transform) == canonical_state(groups, mirror)


def test_keys_fit_two_words_up_to_twelve_robots():
    assert layout(12).words == 2 and layout(12, 1).words == 2 and layout(13).words == 2


# ---------------------------------------------------------------- whole runs, engine against engine

@pytest.mark.parametrize("scheduler", ["ssync", "fsync"])
# n = 7, five times n = 6 in the python engine, with ``pytest -m slow``.
@pytest.mark.parametrize("multiplicity,n", [(False, 6), pytest.param(False, 7, marks=pytest.mark.slow),
                                            (True, 5)])
def test_paper_table_same_in_both_engines(scheduler, multiplicity, n):
    for symmetry in (True, False):
        result = assert_same_run(PAPER, n, scheduler=scheduler, multiplicity=multiplicity, symmetry=symmetry)
        assert result.status == "holds"


@pytest.mark.parametrize("agreement,n", [("two-axis", 5), ("direction-only", 4)])
def test_other_agreements_same_in_both_engines(agreement, n):
    for scheduler in ("ssync", "fsync"):
        assert_same_run(PAPER, n, agreement=agreement, scheduler=scheduler)


def assert_mutants_same_in_both_engines(mutants):
    """n <= 5, with and without multiplicity (n <= 4), SSYNC."""
    for mutant in mutants:
        assert_same_run(mutant.table, 5)
        assert_same_run(mutant.table, 4, multiplicity=True, symmetry=False)


@pytest.mark.parametrize("chunk", range(2))
def test_mutants_same_in_both_engines(chunk):
    """Every fourth single-view mutant, 44 of the 176 (all of them with ``pytest -m slow``)."""
    assert_mutants_same_in_both_engines(MUTANTS[::4][chunk::2])


@pytest.mark.slow
@pytest.mark.parametrize("chunk", range(8))
def test_every_mutant_same_in_both_engines(chunk):
    """All 176 single-view mutants."""
    assert_mutants_same_in_both_engines(MUTANTS[chunk::8])


@pytest.mark.parametrize("chunk", range(4))
def test_half_the_mutants_agree_with_the_reference(chunk):
    """88 of the 176 single-view mutants (four in every eight) against the reference, n <= 4
    (n <= 5 for some in tests/test_differential.py; all of them at n <= 5 with ``pytest -m slow``)."""
    for mutant in MUTANTS[chunk::8]:
        expected = reference_first_violations(mutant.table, 4)
        assert agrees(first_violations(run(mutant.table, max_robots=4, engine="compiled")), expected)


@pytest.mark.slow
@pytest.mark.parametrize("mutant", MUTANTS, ids=[m.label for m in MUTANTS])
def test_every_mutant_agrees_with_the_reference_at_five(mutant):
    expected = reference_first_violations(mutant.table, 5)
    assert agrees(first_violations(run(mutant.table, max_robots=5, engine="compiled")), expected)


def _random_table(rng, changes):
    moves = list(PAPER.moves)
    for view in rng.sample(range(64), changes):
        moves[view] = rng.choice(DIRECTIONS + (STAY,))
    return RuleTable(f"random-{changes}", tuple(moves))


def assert_three_implementations_agree(table, agreement, multiplicity, scheduler):
    n = 3 if agreement == "direction-only" or multiplicity else 4
    result = assert_same_run(table, n, agreement=agreement, multiplicity=multiplicity, scheduler=scheduler)
    expected = reference_first_violations(table, n, agreement, multiplicity, scheduler=scheduler)
    assert agrees(first_violations(result), expected)


_RANDOM_RUNS = given(st.randoms(use_true_random=False), st.integers(1, 8),
                     st.sampled_from(["one-axis", "two-axis", "direction-only"]), st.booleans(),
                     st.sampled_from(["ssync", "fsync"]))


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@_RANDOM_RUNS
def test_random_tables_agree_in_three_implementations(rng, changes, agreement, multiplicity, scheduler):
    """Random tables (most need explicit frames): both engines write the same documents
    and agree with the reference on every property's first violating n (n <= 4). Each
    table takes seconds: 8 of them here, 25 with ``pytest -m slow``."""
    assert_three_implementations_agree(_random_table(rng, changes), agreement, multiplicity, scheduler)


@pytest.mark.slow
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@_RANDOM_RUNS
def test_many_random_tables_agree_in_three_implementations(rng, changes, agreement, multiplicity, scheduler):
    assert_three_implementations_agree(_random_table(rng, changes), agreement, multiplicity, scheduler)


# ---------------------------------------------------------------- epochs, value by value

@pytest.mark.parametrize("table", [PAPER] + [m.table for m in MUTANTS[::29]], ids=lambda t: t.name)
def test_epoch_values_and_fsync_rounds_per_configuration(table):
    """Every initial configuration's worst-case epochs and FSYNC rounds (n <= 6), compiled
    against :func:`verifier.models.epochs.worst_epochs` and :func:`verifier.models.epochs.fsync_rounds`."""
    for n in range(1, 7):
        model = SsyncModel(table)
        tables = tables_of(model)
        lay = tables.layout(n)
        states = model.initial_states(n)
        keys = np.array([encode_groups(lay, s, tables.mirror)[0] for s in states])
        sgraph = search(lay, keys, mode=tables.mode, mirror=tables.mirror, gmove=tables.gmove,
                        l3bad=tables.l3bad, l6=tables.l6)
        rounds = compiled_fsync_rounds(sgraph.indptr, sgraph.indices, sgraph.flags, sgraph.initial, 10_000)
        assert rounds.tolist() == [-1 if r is None else r for r in (fsync_rounds(model, s) for s in states)]
        elay = tables.epoch_layout(n)
        graph = search(elay, epoch_starts(lay.array, elay.array, keys), mode=EPOCHS, mirror=tables.mirror,
                       gmove=tables.gmove, frame_shift=1)
        comp, ncomp = tarjan(graph.indptr, graph.indices, np.ones(graph.states, dtype=np.uint8))
        order, start = members_by_component(comp, ncomp)
        values, bounded = epoch_values(graph.indptr, graph.indices, graph.labels, graph.flags, comp, order, start)
        try:
            egraph, expected, _, starts = worst_epochs(model, states)
        except Exception as exc:  # Unbounded: a fair livelock
            assert not bounded, exc
            continue
        assert bounded and graph.states == len(egraph.states) and graph.transitions == egraph.transitions
        assert values[graph.initial].tolist() == [expected[egraph.index[starts[s]]] for s in states]


def test_initial_keys_follow_the_python_order():
    for n in range(1, 8):
        for symmetry in (True, False):
            model = SsyncModel(PAPER, symmetry=symmetry)
            tables = tables_of(model)
            lay = tables.layout(n)
            keys = initial_keys(model, tables, lay, n, False)
            assert [decode_key(lay, k) for k in keys] == model.initial_states(n)


# ---------------------------------------------------------------- threads, limits

def test_threads_do_not_change_results():
    table = MUTANTS[40].table
    one = run(table, max_robots=7, jobs=1)
    two = run(table, max_robots=7, jobs=2)
    assert _document(one) == _document(two)


def test_state_limit_is_incomplete_in_the_compiled_engine():
    result = run(PAPER, max_robots=7, max_states=1000)
    assert result.status == "incomplete" and "more than 1000 states" in result.incomplete

