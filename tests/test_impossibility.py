"""Theorem 1 by exhaustion, cross-checked against the general FSYNC explorer on a sample."""

import json
import random

import numpy as np
import pytest

from verifier.checking.run import run
from verifier.cli import main
from verifier.studies.impossibility import all_tables, impossibility, run_case
from verifier.world.grid import MOVE_NAMES, STAY, view_key
from verifier.world.rules import RuleTable, paper_table


@pytest.fixture(scope="module")
def result():
    return impossibility()


def full_table(row) -> RuleTable:
    moves = [STAY] * 64
    for d in range(6):
        moves[1 << d] = int(row[d])
    return RuleTable("two-robot", tuple(moves))


def test_theorem_1_is_confirmed(result):
    assert result["total_tables"] == 117649 == len(all_tables())
    assert result["working"]["direction-only"] == 0 and result["theorem_1_confirmed"]
    # More agreement can only help: every one-axis table works with two axes agreed.
    assert 0 < result["working"]["one-axis"] <= result["working"]["two-axis"]


def test_paper_table_restricted_to_two_robots():
    paper = paper_table()
    row = np.array([[paper.moves[1 << d] for d in range(6)]], dtype=np.int8)
    for frames, start in [(("identity", "mirror"), d) for d in range(6)]:
        assert run_case(row, *frames, start)[0] == 0
    outcomes = {run_case(row, fa, fb, d)[0] for fa in ("identity", "flip-y") for fb in ("identity", "flip-y")
                for d in range(6)}
    assert outcomes != {0}


def test_sample_agrees_with_the_general_explorer(result):
    """A table works for a level iff the general FSYNC explorer finds no violation of
    P1 or P3 for two robots with every frame assignment."""
    rng = random.Random(7)
    tables = all_tables()
    working_examples = [e for e in result["examples"] if e["works"]]
    assert working_examples
    sample = [tables[i] for i in rng.sample(range(len(tables)), 60)]
    sample += [np.array([MOVE_NAMES.index(e["table"][view_key(1 << d)]) for d in range(6)], dtype=np.int8)
               for e in working_examples]
    for level in ("one-axis", "two-axis", "direction-only"):
        for row in sample:
            ok = all(run_case(row[None, :], fa, fb, d)[0] == 0
                     for fa in _frames(level) for fb in _frames(level) for d in range(6))
            general = run(full_table(row), max_robots=2, scheduler="fsync", agreement=level,
                          properties=("P1", "P3"))
            assert ok == (not general.violations), (level, row)


def _frames(level):
    from verifier.world.grid import AGREEMENT_FRAMES
    return AGREEMENT_FRAMES[level]


def test_cli_json(capsys):
    assert main(["impossibility", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) >= {"total_tables", "working", "examples"}
    assert set(doc["working"]) == {"direction-only", "one-axis", "two-axis"}
    failing = [e for e in doc["examples"] if not e["works"]]
    assert failing and all(e["failure"] in ("disconnection", "cycle") for e in failing)
