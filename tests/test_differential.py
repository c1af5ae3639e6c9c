"""The fast explorer against the simple reference (tests/reference.py): the same verdict
and the same first violating n for every property, for the paper's table, for
single-view mutants of it, with and without multiplicity, and with explicit frames."""

import random
from pathlib import Path

import pytest
from reference import (
    ASYNC_PROPERTIES,
    REFERENCE_PROPERTIES,
    agrees,
    reference_async_first_violations,
    reference_first_violations,
)

from verifier.checking.run import run
from verifier.studies.mutants import single_view_mutants
from verifier.world.grid import DIRECTIONS, STAY
from verifier.world.rules import RuleTable, load_table, paper_table

PAPER = paper_table()
MUTANTS = single_view_mutants(PAPER)
# Every fifth mutant: 36 of the 176, spread over all views and moves.
SAMPLE = MUTANTS[::5]
#: Every twenty-fifth: the 8 of them compared at n <= 5 by default (the reference takes a few
#: seconds a mutant there, ten times n <= 4; all of SAMPLE with ``pytest -m slow``). They break
#: every property but L5 among them (SAMPLE's L5 breakers are compared at n <= 4), and one survives.
QUICK = MUTANTS[::25]


def fast_first_violations(table, max_robots, **kwargs):
    result = run(table, max_robots=max_robots, **kwargs)
    assert result.status in ("holds", "violated")
    return {p: (result.violations[p].n if p in result.violations else None) for p in REFERENCE_PROPERTIES}


def assert_agree(table, max_robots, agreement="one-axis", multiplicity=False):
    expected = reference_first_violations(table, max_robots, agreement, multiplicity)
    for symmetry in (True, False):
        got = fast_first_violations(table, max_robots, agreement=agreement, multiplicity=multiplicity,
                                    symmetry=symmetry)
        assert agrees(got, expected), f"symmetry={symmetry}"
    return expected


def test_sample_is_large_and_varied():
    assert len(MUTANTS) == 176 and len(SAMPLE) >= 30
    killed = [m for m in SAMPLE if any(run(m.table, max_robots=4, stop_at_first=True).violations.values())]
    assert len(killed) >= 20
    broken = [set(run(m.table, max_robots=5).violations) for m in QUICK]
    assert set().union(*broken) >= set(REFERENCE_PROPERTIES) - {"L5"} and set() in broken


@pytest.mark.parametrize("multiplicity", [False, True])
def test_paper_table(multiplicity):
    expected = assert_agree(PAPER, 5, multiplicity=multiplicity)
    assert all(v is None for v in expected.values())


@pytest.mark.parametrize("agreement,n", [("two-axis", 4), ("direction-only", 3)])
def test_paper_table_other_agreements(agreement, n):
    assert_agree(PAPER, n, agreement=agreement)


@pytest.mark.parametrize("mutant", QUICK, ids=[m.label for m in QUICK])
def test_mutants(mutant):
    assert_agree(mutant.table, 5)


@pytest.mark.parametrize("mutant", SAMPLE, ids=[m.label for m in SAMPLE])
def test_mutants_with_multiplicity(mutant):
    assert_agree(mutant.table, 4, multiplicity=True)


@pytest.mark.slow
@pytest.mark.parametrize("mutant", SAMPLE, ids=[m.label for m in SAMPLE])
def test_sample_at_five(mutant):
    assert_agree(mutant.table, 5)


@pytest.mark.slow
@pytest.mark.parametrize("mutant", SAMPLE, ids=[m.label for m in SAMPLE])
def test_sample_with_multiplicity_at_five(mutant):
    assert_agree(mutant.table, 5, multiplicity=True)


def test_unfair_cycle_fixture():
    assert_agree(load_table(Path(__file__).parent / "data" / "unfair-cycle.json"), 4)


@pytest.mark.parametrize("seed", range(6))
def test_tables_that_need_explicit_frames(seed):
    """Random tables that are not mirror-invariant: every robot's frame is part of the state."""
    rng = random.Random(seed)
    moves = list(PAPER.moves)
    for view in rng.sample(range(64), 4):
        moves[view] = rng.choice(DIRECTIONS + (STAY,))
    table = RuleTable(f"random-{seed}", tuple(moves))
    assert_agree(table, 3)


@pytest.mark.parametrize("mutant", MUTANTS[::8], ids=[m.label for m in MUTANTS[::8]])
def test_mutants_under_fsync(mutant):
    expected = reference_first_violations(mutant.table, 5, scheduler="fsync")
    assert agrees(fast_first_violations(mutant.table, 5, scheduler="fsync"), expected)


@pytest.mark.parametrize("agreement,n", [("one-axis", 5), ("direction-only", 3)])
def test_paper_table_under_fsync(agreement, n):
    expected = reference_first_violations(PAPER, n, agreement, scheduler="fsync")
    assert agrees(fast_first_violations(PAPER, n, agreement=agreement, scheduler="fsync"), expected)


# ---------------------------------------------------------------- ASYNC

def fast_async(table, max_robots, **kwargs):
    result = run(table, max_robots=max_robots, scheduler="async", **kwargs)
    assert set(result.not_applicable) == {"L2"}
    return {p: (result.violations[p].n if p in result.violations else None) for p in ASYNC_PROPERTIES}


@pytest.mark.parametrize("multiplicity", [False, True])
def test_paper_table_under_async(multiplicity):
    expected = reference_async_first_violations(PAPER, 4, multiplicity=multiplicity)
    assert agrees(fast_async(PAPER, 4, multiplicity=multiplicity), expected)
    assert expected["L5"] == 4  # stale moves widen the swarm: Lemma 5 needs SSYNC


# Every sixteenth mutant by default, every eighth with ``pytest -m slow``.
@pytest.mark.parametrize("mutant", [m if i % 2 == 0 else pytest.param(m, marks=pytest.mark.slow)
                                    for i, m in enumerate(MUTANTS[::8])], ids=[m.label for m in MUTANTS[::8]])
def test_mutants_under_async(mutant):
    assert agrees(fast_async(mutant.table, 4), reference_async_first_violations(mutant.table, 4))


@pytest.mark.parametrize("agreement", ["direction-only", "two-axis"])
def test_paper_table_under_async_other_agreements(agreement):
    expected = reference_async_first_violations(PAPER, 3, agreement)
    assert agrees(fast_async(PAPER, 3, agreement=agreement), expected)


@pytest.mark.parametrize("seed", range(3))
def test_async_tables_that_need_explicit_frames(seed):
    rng = random.Random(100 + seed)
    moves = list(PAPER.moves)
    for view in rng.sample(range(64), 4):
        moves[view] = rng.choice(DIRECTIONS + (STAY,))
    table = RuleTable(f"random-{seed}", tuple(moves))
    assert agrees(fast_async(table, 3), reference_async_first_violations(table, 3))
