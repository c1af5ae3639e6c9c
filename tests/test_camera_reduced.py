"""The reduced Look models (verifier/models/camera_interval.py, camera_sweep.py; docs/spec.md
§5) against the naive one (every read an event, verifier/models/camera.py): start by start,
the same violations, the same configurations, Moves and all-idle states; every reduced
trace expands to naive events that replay accepts (the Finder replays each one)."""

import pytest

from verifier.checking.scans import Finder, scan_gathering, scan_livelock, scan_polygon, scan_states
from verifier.explore import Limits, explore
from verifier.models.camera import PENDING, CameraModel
from verifier.models.camera_interval import LOOKING, IntervalModel
from verifier.models.camera_sweep import SweepModel
from verifier.traces.replay import replay
from verifier.world.configuration import canonical_state
from verifier.world.rules import RuleTable

PAPER = RuleTable.resolve("paper")
CLOCKWISE = "sweep:N,NE,SE,S,SW,NW"
WANTED = frozenset({"P1", "P1e", "P2", "P3", "P5", "L3", "L4", "L5", "L6"})


def mutant(view: int, move: int) -> RuleTable:
    moves = list(PAPER.moves)
    moves[view] = move
    return RuleTable(f"paper-{view}-{move}", tuple(moves))


#: A robot that sees one robot at N moves N: a livelock at n = 2 under both Looks (a lasso to expand).
CHASER = mutant(1, 0)


def models(table, look):
    reduced = IntervalModel(table) if look == "interval" else SweepModel(table, look=look)
    return CameraModel(table, look=look), reduced


def violations(model, start, n):
    """``(property, kind)`` of every violation from one start, each trace replayed (by the Finder)."""
    graph = explore(model, [start], Limits())
    finder = Finder(WANTED, model, n)
    scan_states(finder, model, graph)
    scan_polygon(finder, model, graph)
    scan_gathering(finder, model, graph)
    scan_livelock(finder, model, graph)
    return {(p, v.kind) for p, found in finder.found.items() for v in found}, finder, graph


def projection(model, state):
    """A state as configuration and robot classes only: idle, looking, or the recorded move."""
    shift = model.frame_shift
    groups = []
    for c, h, code, k in state:
        s = code & ((1 << shift) - 1)
        kind = 0 if s == 0 else 8 + (s & 7) if s & PENDING else 16
        groups.append((c, h, (code >> shift) * 32 + kind, k))
    return canonical_state(groups)[0]


def projections(model, graph):
    states = {projection(model, s) for s in graph.states}
    idle = {p for p in states if all(g[2] % 32 == 0 for g in p)}
    moves = set()
    for i, state in enumerate(graph.states):
        for j, (action, _) in graph.edges[i]:
            if action[0] == "move":
                c, h, code, _ = state[action[1]]
                moves.add((projection(model, state), c, h, code & 7))
    return states, idle, moves


def assert_agree(table, look, n):
    naive, reduced = models(table, look)
    starts, reduced_starts = naive.initial_states(n), reduced.initial_states(n)
    assert [projection(naive, s) for s in starts] == [projection(reduced, s) for s in reduced_starts]
    for start, reduced_start in zip(starts, reduced_starts):
        expected, _, naive_graph = violations(naive, start, n)
        got, _, reduced_graph = violations(reduced, reduced_start, n)
        assert got == expected, start
        states, idle, moves = projections(naive, naive_graph)
        r_states, r_idle, r_moves = projections(reduced, reduced_graph)
        # Rule 1: every naive state's classes occur; rule 2: all-idle states and Moves are the naive ones.
        assert states <= r_states and idle == r_idle and moves == r_moves, start
        assert len(reduced_graph.states) < len(naive_graph.states) or n == 1


LOOKS = ["interval", CLOCKWISE, "sweep:S,N,NE,SW,SE,NW"]
TABLES = {"paper": PAPER, "chaser": CHASER, "se-to-s": mutant(8, 3)}
#: The default run's share of the cross product below (the naive interval model takes seconds a start).
QUICK = [("paper", "interval"), ("chaser", "interval"), ("paper", CLOCKWISE), ("chaser", CLOCKWISE),
         ("se-to-s", "sweep:S,N,NE,SW,SE,NW")]


@pytest.mark.parametrize("table, look", QUICK)
def test_every_start_of_two_robots_against_the_naive_model(table, look):
    for n in (1, 2):
        assert_agree(TABLES[table], look, n)


@pytest.mark.slow
@pytest.mark.parametrize("table, look", [(t, look) for t in TABLES for look in LOOKS if (t, look) not in QUICK])
def test_every_start_of_two_robots_against_the_naive_model_the_rest(table, look):
    for n in (1, 2):
        assert_agree(TABLES[table], look, n)


@pytest.mark.slow
@pytest.mark.parametrize("look", [CLOCKWISE, "sweep:S,N,NE,SW,SE,NW"])
def test_every_start_of_three_robots_against_the_naive_sweep(look):
    # The naive interval model does not finish n = 3 (docs/claims.md); the naive sweep does, in minutes.
    assert_agree(PAPER, look, 3)


@pytest.mark.parametrize("look", ["interval", CLOCKWISE])
def test_a_livelock_expands_to_a_naive_lasso(look):
    _, reduced = models(CHASER, look)
    start = reduced.initial_states(2)[0]
    got, finder, _ = violations(reduced, start, 2)
    assert ("P3", "livelock") in got
    doc = finder.found["P3"][-1].trace
    assert {s["event"] for s in doc["steps"]} == {"read", "move"}
    assert 0 < doc["loop_back_to"] < len(doc["steps"])
    assert "violated as claimed" in replay(doc)


def test_the_interval_product_of_changed_cells():
    model = IntervalModel(PAPER)
    # Seeing only SE (a robot below right) the paper moves SE; if S may hold a robot too, S is possible.
    se, s = 1 << 2, 1 << 3
    assert [m for m, _ in model.outcomes(0, se, LOOKING)] == [2]
    assert sorted(m for m, _ in model.outcomes(0, se, LOOKING | s)) == [2, 3]


def test_the_four_robot_counterexample_is_a_clockwise_sweep():
    # docs/claims.md: the shortest interval counterexample reads every cell in clockwise order.
    reduced = IntervalModel(PAPER)
    start = canonical_state([(0, 0, 0, 1), (-3, 1, 0, 1), (-1, 1, 0, 1), (-2, 2, 0, 1)])[0]
    got, finder, _ = violations(reduced, start, 4)
    assert ("P1", "disconnection") in got
    doc = dict(finder.found["P1"][0].trace, look=CLOCKWISE)
    assert "violated as claimed" in replay(doc)  # replay checks every read against the sweep's order
    got, _, _ = violations(SweepModel(PAPER, look=CLOCKWISE), start, 4)
    assert ("P1", "disconnection") in got
