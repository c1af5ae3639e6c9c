"""Replay is the independent check on every counterexample: tampered traces must fail."""

import copy

import pytest

from verifier.checking.run import run
from verifier.traces.replay import ReplayError, replay
from verifier.world.grid import S, parse_view_key
from verifier.world.rules import paper_table

PAPER = paper_table()


def mutant(key, move):
    view = parse_view_key(key)
    return PAPER._replace(name=f"mutant-{key}", moves=tuple(move if v == view else m
                                                            for v, m in enumerate(PAPER.moves)))


@pytest.fixture(scope="module")
def traces():
    result = run(mutant("100000", S), max_robots=3)
    return {p: v.trace for p, v in result.violations.items()}


def test_every_trace_replays(traces):
    assert {"P1", "P3"} <= set(traces)
    for doc in traces.values():
        assert "violated as claimed" in replay(doc)


def test_a_changed_move_is_rejected(traces):
    doc = copy.deepcopy(traces["P1"])
    doc["steps"][0]["activated"][0]["move"] = "N"
    with pytest.raises(ReplayError, match="computing N"):
        replay(doc)


def test_a_changed_configuration_is_rejected(traces):
    doc = copy.deepcopy(traces["P1"])
    doc["steps"][-1]["configuration"][0]["vertex"][1] += 2
    with pytest.raises(ReplayError, match="configuration after the step"):
        replay(doc)


def test_a_claim_the_trace_does_not_show_is_rejected(traces):
    doc = copy.deepcopy(traces["P1"])
    doc["property"] = "L5"
    with pytest.raises(ReplayError, match="does not show"):
        replay(doc)


def test_an_unfair_or_open_lasso_is_rejected(traces):
    doc = copy.deepcopy(traces["P3"])
    assert doc["kind"] == "livelock"
    doc["loop_back_to"] = None
    with pytest.raises(ReplayError):
        replay(doc)


def test_a_robot_cannot_be_activated_where_it_is_not(traces):
    doc = copy.deepcopy(traces["P1"])
    doc["steps"][0]["activated"][0]["robots"] = [len(doc["initial"])]
    with pytest.raises(ReplayError):
        replay(doc)


def test_the_agreement_level_limits_frames(traces):
    doc = copy.deepcopy(traces["P1"])
    doc["agreement"] = "two-axis"
    doc["initial"][0]["frame"] = "mirror"
    with pytest.raises(ReplayError, match="frame"):
        replay(doc)


def test_async_traces_replay_and_tampering_is_caught():
    result = run(PAPER, max_robots=4, scheduler="async")
    doc = result.violations["L5"].trace
    assert doc["scheduler"] == "async" and {s["event"] for s in doc["steps"]} == {"look", "move"}
    assert "violated as claimed" in replay(doc)
    stale = copy.deepcopy(doc)
    move = next(s for s in stale["steps"] if s["event"] == "move")
    move["event"] = "look"
    with pytest.raises(ReplayError):
        replay(stale)


def test_async_worst_case_witness_replays_and_a_larger_claim_is_caught():
    result = run(PAPER, max_robots=4, scheduler="async", properties=("P1", "P3", "P4"))
    doc = result.witness
    assert doc["scheduler"] == "async" and doc["epochs"] == 3 and doc["steps"][-1]["epoch"] == 3
    assert "gathers in epoch 3 as claimed" in replay(doc)
    doc = copy.deepcopy(doc)
    doc["epochs"] = 4
    with pytest.raises(ReplayError, match="does not show"):
        replay(doc)


def test_async_livelock_is_a_fair_lasso():
    result = run(mutant("100000", S), max_robots=2, scheduler="async")
    v = result.violations["P3"]
    assert v.kind == "livelock"
    assert "violated as claimed" in replay(v.trace)
