"""Exact worst-case epochs under ASYNC (docs/spec.md §6): the reduced computation against a naive one
over (labelled robots with recorded moves, explicit set of robots that completed a cycle in
the current epoch) with every event, Looks that see ``stay`` included, on every configuration
of up to 4 robots; and the witness schedule, replayed event by event."""

import copy

import networkx as nx
import pytest
from reference import async_events, async_gathered, frame_invariant, initial_configurations, normal

from verifier.checking.run import run
from verifier.models.async_epochs import Unbounded, witness_events, worst_async_epochs
from verifier.models.asynchronous import IDLE, AsyncModel
from verifier.models.epochs import bounds
from verifier.properties.catalog import PROPERTIES
from verifier.studies.mutants import single_view_mutants
from verifier.traces.document import ReplayError, build_trace
from verifier.traces.replay import replay
from verifier.world.configuration import FRAME_INDEX
from verifier.world.grid import AGREEMENT_FRAMES, STAY
from verifier.world.rules import RuleTable, paper_table

PAPER = paper_table()
P4 = next(p for p in PROPERTIES if p.id == "P4")
GATHERED = "gathered"


def naive_async_epochs(table, starts, frames):
    """docs/spec.md §6 by brute force for labelled starts sharing ``frames``: worst-case epochs of
    each, ``None`` when a cycle of events completes epochs forever without gathering."""
    n = len(frames)
    everyone = frozenset(range(n))
    graph = nx.DiGraph()
    graph.add_node(GATHERED)
    todo = [(normal(p), (None,) * n, frozenset()) for p in starts]
    graph.add_nodes_from(todo)
    while todo:
        node = todo.pop()
        pos, pending, done = node
        if async_gathered(pos, pending):
            continue
        for kind, r, move, new, new_pending in async_events(table, pos, frames, pending):
            completed = done | {r} if kind == "move" or move == STAY else done
            if async_gathered(new, new_pending):
                nxt, weight = GATHERED, 1  # gathered in the current epoch
            elif completed == everyone:
                nxt, weight = (normal(new), new_pending, frozenset()), 1
            else:
                nxt, weight = (normal(new), new_pending, completed), 0
            if nxt not in graph:
                todo.append(nxt)
            old = graph.edges[node, nxt]["weight"] if graph.has_edge(node, nxt) else 0
            graph.add_edge(node, nxt, weight=max(old, weight))
    condensed = nx.condensation(graph)
    value = {}
    for comp in reversed(list(nx.topological_sort(condensed))):
        members = condensed.nodes[comp]["members"]
        inner = [w for u, v, w in graph.edges(members, data="weight") if v in members]
        exits = [w + value[condensed.graph["mapping"][v]] for u, v, w in graph.edges(members, data="weight")
                 if v not in members]
        value[comp] = None if 1 in inner or None in exits else max(exits, default=0)
    return [value[condensed.graph["mapping"][(normal(p), (None,) * n, frozenset())]] for p in starts]


def reduced(table, n, multiplicity=False):
    model = AsyncModel(table)
    states = model.initial_states(n, multiplicity)
    graph, values, component_of, starts = worst_async_epochs(model, states)
    return model, graph, values, component_of, starts


def compare(table, n, multiplicity=False):
    """Every labelled start of n robots (every frame assignment when frames matter)."""
    model, graph, values, _, starts = reduced(table, n, multiplicity)
    frame_set = ("identity",) if frame_invariant(table, "one-axis") else AGREEMENT_FRAMES["one-axis"]
    by_frames = {}
    for positions, frames in initial_configurations(n, multiplicity, frame_set):
        by_frames.setdefault(frames, []).append(positions)
    checked = 0
    for frames, starts_of in by_frames.items():
        for positions, naive in zip(starts_of, naive_async_epochs(table, starts_of, frames)):
            state = model.canonical([(c, h, 8 * FRAME_INDEX[f] + IDLE, 1) for (c, h), f in zip(positions, frames)])[0]
            assert naive == values[graph.index[starts[state]]], (positions, frames)
            checked += 1
    return checked, [values[graph.index[s]] for s in starts.values()]


@pytest.mark.parametrize("n", [1, 2, 3, 4, pytest.param(5, marks=pytest.mark.slow)])
def test_reduction_matches_naive_for_the_paper(n):
    checked, values = compare(PAPER, n)
    assert checked == [1, 3, 11, 44, 186][n - 1]
    assert max(values) == n - 1  # as under SSYNC


@pytest.mark.parametrize("n", range(1, 5))
def test_reduction_matches_naive_with_multiplicity(n):
    """Robots sharing a vertex: groups split into robots that completed a cycle and not."""
    compare(PAPER, n, multiplicity=True)


def gathering_mutants():
    """Single-view mutants for which every ASYNC schedule of up to 4 robots gathers."""
    out = []
    for m in single_view_mutants(PAPER)[::6]:
        result = run(m.table, max_robots=4, scheduler="async", properties=("P1", "P3"))
        if not result.violations:
            out.append(m)
    return out


@pytest.mark.parametrize("mutant", gathering_mutants(), ids=lambda m: m.label)
def test_reduction_matches_naive_on_mutants(mutant):
    compare(mutant.table, 4)


def one_sided(view, move):
    """The paper's table with one view changed and not its mirror image: every robot's
    frame becomes part of the state."""
    moves = list(PAPER.moves)
    moves[view] = move
    table = RuleTable(f"one-sided-{view}", tuple(moves))
    assert AsyncModel(table).frames_explicit
    return table


NE_SE_UP = one_sided(0b000110, 1)  # "NE and SE occupied" moves NE instead of SE
SE_S_SIDEWAYS = one_sided(0b001100, 2)  # "SE and S occupied" moves SE instead of S


@pytest.mark.parametrize("table", [NE_SE_UP, SE_S_SIDEWAYS], ids=lambda t: t.name)
def test_reduction_matches_naive_with_explicit_frames(table):
    checked, values = compare(table, 3)
    assert checked == 11 * 2 ** 3 and max(values) == 2


@pytest.mark.slow
def test_explicit_frames_at_four_robots_where_async_takes_longer():
    checked, values = compare(NE_SE_UP, 4)
    assert checked == 44 * 2 ** 4 and max(values) == 4


def test_a_table_that_never_gathers_is_unbounded():
    moves = list(PAPER.moves)
    moves[1 << 2] = moves[1 << 4] = STAY  # "only SE" and "only SW occupied" stay: two robots deadlock
    table = RuleTable("se-stays", tuple(moves))
    assert None in naive_async_epochs(table, [((0, 0), (1, 1))], ("identity",) * 2)
    with pytest.raises(Unbounded):
        reduced(table, 2)


# ---------------------------------------------------------------- witnesses

def witness(n):
    model, graph, values, component_of, starts = reduced(PAPER, n)
    state = max(starts, key=lambda s: values[graph.index[starts[s]]])
    worst = values[graph.index[starts[state]]]
    start, events, boundaries = witness_events(model, graph, values, component_of, graph.index[starts[state]])
    doc = build_trace(prop=P4, kind="worst-case", description=f"gathered in epoch {worst}", table=PAPER,
                      scheduler="async", agreement="one-axis", start=start, rounds=events, epochs=worst)
    return doc, boundaries


def replayed(doc) -> bool:
    """Whether :func:`verifier.traces.replay.replay` accepts the witness's claim."""
    try:
        replay(doc, PAPER)
    except ReplayError:
        return False
    return True


def marked(doc, boundaries):
    """The epoch of every step, from the boundaries the witness reports."""
    return [1 + sum(b < k for b in boundaries) for k in range(1, len(doc["steps"]) + 1)]


@pytest.mark.parametrize("n", range(1, 6))
def test_witness_replays_and_attains_the_worst_case(n):
    doc, boundaries = witness(n)
    for step, epoch in zip(doc["steps"], marked(doc, boundaries)):
        step["epoch"] = epoch
    assert replayed(doc)
    assert doc["epochs"] == n - 1 < bounds(n)["later_2n"]
    assert len(boundaries) == max(n - 2, 0)


@pytest.fixture(scope="module")
def witness4():
    doc, boundaries = witness(4)
    for step, epoch in zip(doc["steps"], marked(doc, boundaries)):
        step["epoch"] = epoch
    return doc


def test_a_larger_claim_is_rejected(witness4):
    doc = copy.deepcopy(witness4)
    doc["epochs"] += 1
    assert not replayed(doc)


def test_a_wrong_epoch_mark_is_rejected(witness4):
    doc = copy.deepcopy(witness4)
    doc["steps"][0]["epoch"] = 2
    assert not replayed(doc)


def test_a_witness_cut_before_gathering_is_rejected(witness4):
    doc = copy.deepcopy(witness4)
    doc["steps"].pop()
    assert not replayed(doc)


def test_a_missing_look_that_sees_stay_is_rejected(witness4):
    """Without it the robot has not completed its cycle: the epochs are numbered differently."""
    doc = copy.deepcopy(witness4)
    stay = next(k for k, s in enumerate(doc["steps"]) if s["event"] == "look" and s["move"] == "stay")
    del doc["steps"][stay]
    for k, step in enumerate(doc["steps"], 1):
        step["step"] = k
    with pytest.raises(ReplayError, match="does not show"):
        replay(doc, PAPER)


def test_a_bound_claim_needs_more_than_the_papers_bound(witness4):
    doc = copy.deepcopy(witness4)
    doc["kind"] = "bound"
    assert not replayed(doc)
