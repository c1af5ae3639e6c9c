"""verify simulate (verifier/studies/simulate.py): mutants that break P1 or deadlock are caught at
n = 50 (under SSYNC and ASYNC), the paper's table shows no violation, every witness and violation
replays, the array checks agree with the local predicates (ASYNC: with the ASYNC model's checks) on
small swarms, the same seed gives the same JSON, bad input exits 2."""

import io
import json
from contextlib import redirect_stderr, redirect_stdout

import numpy as np
import pytest

from verifier.cli import main
from verifier.errors import InputError
from verifier.models.asynchronous import IDLE, AsyncModel
from verifier.properties import local
from verifier.schemas import validate
from verifier.studies.mutants import single_view_mutants
from verifier.studies.simulate import AsyncRun, Kernel, Run, lost_neighbour, named_start, random_start, simulate
from verifier.traces.document import load_trace
from verifier.traces.replay import replay
from verifier.world.grid import OFFSETS, S, is_connected
from verifier.world.rules import paper_table


def _cli(*argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


def _mutant(label: str):
    return next(m.table for m in single_view_mutants(paper_table()) if m.label == label)


def _violations(doc) -> dict:
    return {v["property"]: v for v in doc["violations"]}


@pytest.mark.parametrize("label, prop, kind", [
    ("100000: stay -> S", "P1", "disconnection"),     # a lone top robot with only N occupied walks away
    ("000100: S -> stay", "P3", "deadlock"),          # the robot above a lone one never comes down
    ("110001: stay -> N", "P3", "livelock"),          # robots climb back up: a fair cycle
])
def test_broken_mutants_are_caught_at_n_50_and_their_traces_replay(label, prop, kind):
    found = simulate(_mutant(label), robots=50, runs=2, seed=0, max_steps=3000)
    doc = found.document
    validate(doc, "simulation", "simulate.json")
    assert doc["status"] == "violated"
    v = _violations(doc)[prop]
    assert v["kind"] == kind and v["runs_violating"] >= 1
    trace = found.traces[v["trace"]]
    assert trace["n"] == 50 and trace["kind"] == kind
    assert "violated as claimed" in replay(trace)
    for t in found.traces.values():
        replay(t)


def test_a_witness_far_from_the_origin_replays(tmp_path):
    # A line of 1000 robots reaches h = 1998: the trace format must hold what simulate writes.
    start = tmp_path / "start.txt"
    start.write_text("0,3000;0,3002;1,3001")
    code, out, err = _cli("simulate", "--starts", start, "--runs", 1, "--report-dir", tmp_path / "r", "--json")
    assert code == 0, err
    code, out, err = _cli("replay", tmp_path / "r" / json.loads(out)["witness"]["trace"])
    assert code == 0 and "as claimed" in out, err


def test_the_papers_table_shows_no_violation_at_n_50_and_its_witness_replays(tmp_path):
    code, out, err = _cli("simulate", "--robots", 50, "--runs", 2, "--report-dir", tmp_path, "--json")
    assert code == 0, err
    doc = json.loads(out)
    validate(doc, "simulation", "simulate.json")
    assert doc["status"] == "holds" and doc["violations"] == [] and doc["unfinished"] == []
    assert json.loads((tmp_path / "simulate.json").read_text()) == doc
    witness = doc["witness"]
    assert 0 < witness["epochs"] == doc["max_epochs"] <= 2 * 50
    trace = load_trace(tmp_path / witness["trace"])
    assert trace["provenance"]["table_sha256"] == doc["table_sha256"]
    assert [sorted(r for e in s["activated"] for r in e["robots"]) for s in trace["steps"]] == witness["schedule"]
    code, out, _ = _cli("replay", tmp_path / witness["trace"])
    assert code == 0 and f"gathers in epoch {witness['epochs']} as claimed" in out


@pytest.mark.parametrize("adversary, beam", [("greedy-slow", 4), ("beam", 2)])
def test_the_adversaries_find_no_violation_of_the_papers_table_at_n_50(adversary, beam):
    found = simulate(paper_table(), robots=50, runs=2, adversary=adversary, beam=beam)
    doc = found.document
    assert doc["status"] == "holds" and doc["violations"] == []
    assert doc["epochs"]["max"] == doc["witness"]["epochs"] <= 49
    assert f"gathers in epoch {doc['max_epochs']} as claimed" in replay(found.traces[doc["witness"]["trace"]])


def test_greedy_slow_attains_n_minus_1_on_the_diagonal_line():
    # n - 1 is the exact worst case for n <= 12 (docs/claims.md); the random adversary
    # stays below it here, the greedy one does not.
    greedy = simulate(paper_table(), robots=30, starts="diagonal", runs=1, adversary="greedy-slow").document
    rand = simulate(paper_table(), robots=30, starts="diagonal", runs=1, adversary="random").document
    assert greedy["max_epochs"] == 29 > rand["max_epochs"]


@pytest.mark.parametrize("label, prop, kind", [
    ("100000: stay -> S", "P1", "disconnection"),
    ("000100: S -> stay", "P3", "deadlock"),
    ("110001: stay -> N", "P3", "livelock"),          # a fair lasso of events, recorded moves included
])
def test_broken_mutants_are_caught_at_n_50_under_async_and_their_traces_replay(label, prop, kind):
    found = simulate(_mutant(label), robots=50, runs=2, seed=0, scheduler="async", max_steps=20_000)
    doc = found.document
    validate(doc, "simulation", "simulate.json")
    assert doc["status"] == "violated" and doc["scheduler"] == "async"
    v = _violations(doc)[prop]
    assert v["kind"] == kind
    trace = found.traces[v["trace"]]
    assert trace["scheduler"] == "async" and trace["n"] == 50
    assert all(step["event"] in ("look", "move") for step in trace["steps"])
    assert "violated as claimed" in replay(trace)


def test_async_runs_of_the_papers_table_at_n_50_hold_and_the_witness_replays(tmp_path):
    code, out, err = _cli("simulate", "--scheduler", "async", "--robots", 50, "--runs", 2,
                          "--report-dir", tmp_path, "--json")
    assert code == 0, err
    doc = json.loads(out)
    validate(doc, "simulation", "simulate.json")
    assert doc["status"] == "holds" and doc["scheduler"] == "async" and doc["violations"] == []
    witness = doc["witness"]
    assert 0 < witness["epochs"] == doc["max_epochs"] <= 2 * 50
    trace = load_trace(tmp_path / witness["trace"])
    assert [[s["event"], s["robot"]] for s in trace["steps"]] == witness["schedule"]
    assert witness["rounds"] == len(trace["steps"]) and trace["steps"][-1]["epoch"] == witness["epochs"]
    code, out, _ = _cli("replay", tmp_path / witness["trace"])
    assert code == 0 and f"gathers in epoch {witness['epochs']} as claimed" in out


def test_async_runs_are_reproducible_from_the_seed():
    runs = [simulate(paper_table(), robots=20, runs=3, seed=seed, scheduler="async").document for seed in (5, 5, 6)]
    assert runs[0] == runs[1] and runs[0]["witness"]["schedule"] != runs[2]["witness"]["schedule"]


def test_the_async_slow_adversaries_attain_n_minus_1_on_the_diagonal_line():
    greedy = simulate(paper_table(), robots=30, starts="diagonal", runs=1, scheduler="async",
                      adversary="greedy-slow")
    beam = simulate(paper_table(), robots=12, starts="diagonal", runs=1, scheduler="async", adversary="beam", beam=2)
    rand = simulate(paper_table(), robots=30, starts="diagonal", runs=1, scheduler="async").document
    assert greedy.document["max_epochs"] == 29 > rand["max_epochs"]
    assert beam.document["max_epochs"] == 11
    for found in (greedy, beam):
        assert "as claimed" in replay(found.traces[found.document["witness"]["trace"]])


def _async_state(run: AsyncRun):
    """The run's configuration as the ASYNC model's groups (c, h, 8*frame + recorded move, count),
    and the group of each robot."""
    keys = list(zip(run.c.tolist(), run.h.tolist(), (8 * run.frames + run.pending).tolist()))
    order = sorted(set(keys))
    return [(*k, keys.count(k)) for k in order], [order.index(k) for k in keys]


def test_the_async_checks_agree_with_the_async_model_on_small_swarms():
    """Every event of random ASYNC runs of n = 4 and 7 under every mutant: what a Move is found
    to violate against verifier.models.asynchronous.AsyncModel's step checks (and deadlocks
    against its state check) over groups."""
    rng = np.random.default_rng(3)
    compared = {"P1e": 0, "L3": 0, "L4": 0, "L5": 0, "L6": 0, "P3": 0}
    assert IDLE == 7
    for m in single_view_mutants(paper_table()):
        kernel, model = Kernel(m.table), AsyncModel(m.table)
        checks = {prop: check for prop, _, _, check in model.step_checks}
        for n in (4, 7):
            cells, frames = random_start(n, rng, "one-axis")
            run = AsyncRun(kernel, np.array([x for x, _ in cells]), np.array([y for _, y in cells]), frames)
            for _ in range(40):
                if run.stopped == "disconnection":  # not expanded: no deadlock, no step (docs/spec.md §7)
                    break
                state, group = _async_state(run)
                deadlock = not model.gathered(state) and not model.successors(state)
                assert (run.stopped == "deadlock") == deadlock, (m.label, state)
                compared["P3"] += deadlock
                if run.done:
                    break
                useful = ~run.woken | ~run.idle | (run.look.move != 6)
                r = int(rng.choice(np.flatnonzero(useful)))
                moving = not run.idle[r]
                before = set(run.findings)
                if moving:
                    ctx = model.context(state)
                    action = ("move", group[r])
                    after = model.after(state, ctx.moves, action)
                    expected = {p for p, check in checks.items() if check(ctx, action, after)}
                run.event(r)
                if moving:
                    if run.stopped == "disconnection":
                        expected -= {"L4", "L5"}  # the run ends at the disconnection, as under SSYNC
                    new = set(run.findings) - before - {"P1", "P2", "P3"}
                    assert new == expected - before, (m.label, state, r)
                    for p in new:
                        compared[p] += 1
    assert all(compared.values()), compared  # each check was seen to fire


def test_fsync_runs_every_robot_every_round():
    found = simulate(paper_table(), robots=20, starts="line", runs=1, scheduler="fsync")
    trace = found.traces[found.document["witness"]["trace"]]
    assert all(sum(e["count"] for e in s["activated"]) == 20 for s in trace["steps"])
    replay(trace)


def test_the_same_seed_gives_the_same_json_and_another_seed_other_runs(tmp_path):
    args = ("simulate", "--robots", 40, "--runs", 3, "--json", "--force")
    first = _cli(*args, "--seed", 7, "--report-dir", tmp_path / "a")
    again = _cli(*args, "--seed", 7, "--report-dir", tmp_path / "b")
    other = _cli(*args, "--seed", 8, "--report-dir", tmp_path / "c")
    assert first[0] == 0 and first[1] == again[1]
    assert json.loads(first[1])["witness"] != json.loads(other[1])["witness"]


def test_random_starts_are_connected_eden_clusters_reproducible_from_the_seed():
    cells, frames = random_start(200, np.random.default_rng([1, 0, 0]), "one-axis")
    assert len(set(cells)) == 200 and cells[0] == (0, 0) and is_connected(cells)
    assert all((c + h) % 2 == 0 for c, h in cells)
    assert set(frames.tolist()) == {0, 1}  # identity and mirror, both drawn
    again, _ = random_start(200, np.random.default_rng([1, 0, 0]), "one-axis")
    assert again == cells
    # Every prefix is a cluster too: each vertex is added beside the ones before it.
    assert all(is_connected(cells[:k]) for k in (2, 10, 50))
    assert named_start("line", 5) == [(0, -4), (0, -2), (0, 0), (0, 2), (0, 4)]
    assert named_start("diagonal", 3) == [(1, -1), (0, 0), (-1, 1)]


def _groups(c, h, frames, move):
    """The state's groups (c, h, frame, count), each group's global move and the robots in it."""
    groups: dict = {}
    for r, key in enumerate(zip(c.tolist(), h.tolist(), frames.tolist())):
        groups.setdefault(key, []).append(r)
    keys = sorted(groups)
    return ([(*k, len(groups[k])) for k in keys], [int(move[groups[k][0]]) for k in keys],
            [groups[k] for k in keys])


def test_the_array_checks_agree_with_the_local_predicates_on_small_swarms():
    """Every round of random runs of n = 4 and 7 under every mutant: the state checks and P1e
    over arrays against verifier.properties.local over groups."""
    rng = np.random.default_rng(5)
    mutants = single_view_mutants(paper_table())
    compared = {"P3": 0, "L2": 0, "L3": 0, "L6": 0, "P1e": 0}
    for m in mutants:
        kernel = Kernel(m.table)
        for n in (4, 7):
            cells, frames = random_start(n, rng, "one-axis")
            c = np.array([x for x, _ in cells])
            h = np.array([y for _, y in cells])
            run = Run(kernel, c, h, frames, "ssync")
            for _ in range(12):
                if run.stopped == "disconnection":  # no configuration to look at
                    break
                look = run.look
                groups, moves, members = _groups(run.c, run.h, frames, look.move)
                lview = [(int(look.local_view[g[0]]), int(look.local_move[g[0]])) for g in members]
                expected = {
                    "P3": local.deadlocked(groups, moves) or local.gathered_moves(groups, moves) is not None,
                    "L2": local.top_layer_not_descending(groups, moves) is not None,
                    "L3": local.edge_non_extreme_moves(groups, lview) is not None,
                    "L6": local.lowest_edge_robot_moves_to_v1(groups, lview) is not None,
                }
                got = {p for p, _, _ in look.state_violations()}
                for prop, flag in expected.items():
                    assert (prop in got) == flag, (m.label, prop, groups)
                    compared[prop] += flag
                if run.done:  # gathered, deadlocked, disconnected or a cycle closed
                    break
                woken = rng.random(n) < 0.5
                woken[rng.integers(n)] = True
                action = [(i, int(woken[g].sum())) for i, g in enumerate(members) if woken[g].any()]
                flag = local.lost_neighbour(groups, moves, action)
                assert lost_neighbour(look, woken) == flag, (m.label, groups, action)
                compared["P1e"] += flag
                run.step(woken)
    assert all(compared.values()), compared  # each check was seen to fire


def test_a_lone_robot_that_moves_away_breaks_p1e_in_the_array_check():
    kernel = Kernel(_mutant("100000: stay -> S"))
    c, h = np.array([0, 0]), np.array([0, 2])
    look = kernel.look(c, h, np.zeros(2, dtype=np.int64))
    # Both move S (the top one by Algorithm 1's v1): the lower one alone leaves the upper one
    # two hops behind; the upper one alone joins it, as both together keep their distance.
    assert look.move.tolist() == [S, S] and OFFSETS[S] == (0, -2)
    assert lost_neighbour(look, np.array([True, False]))
    assert not lost_neighbour(look, np.array([False, True]))
    assert not lost_neighbour(look, np.array([True, True]))


@pytest.mark.parametrize("argv, message", [
    (("--robots", 0), "--robots: 0 is not positive"),
    (("--robots", 10, "--runs", "x"), "--runs: 'x' is not a whole number"),
    (("--robots", 10, "--seed", "-1"), "--seed: '-1' is not a whole number 0 or more"),
    (("--robots", 10, "--adversary", "lazy"), "'lazy' is not one of random, greedy-slow, beam"),
    (("--robots", 10, "--adversary", "beam", "0"), "--adversary beam: 0 is not positive"),
    (("--robots", 10, "--adversary", "random", "3"), "--adversary random takes no width"),
    (("--robots", 10, "--scheduler", "centralized"), "invalid choice: 'centralized'"),
    (("--robots", 10, "--starts", "no-such-file"), "neither random, line, diagonal nor a file"),
    (("--runs", 2), "--robots N is required with --starts random"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, argv, message):
    code, out, err = _cli("simulate", *argv, "--report-dir", tmp_path / "r")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and message in err, err
    assert not (tmp_path / "r").exists()


def test_a_start_file_is_read_and_checked(tmp_path):
    good = tmp_path / "start.txt"
    good.write_text("0,0;1,1\n2,2\n", encoding="utf-8")
    assert simulate(paper_table(), robots=None, starts=str(good), runs=1).document["robots"] == 3
    with pytest.raises(InputError, match="holds 3 robots"):
        simulate(paper_table(), robots=4, starts=str(good), runs=1)
    apart = tmp_path / "apart.txt"
    apart.write_text("0,0;4,0", encoding="utf-8")
    with pytest.raises(InputError, match="not connected"):
        simulate(paper_table(), robots=None, starts=str(apart), runs=1)
    odd = tmp_path / "odd.txt"
    odd.write_text("0,1", encoding="utf-8")
    code, _, err = _cli("simulate", "--starts", odd, "--report-dir", tmp_path / "r")
    assert code == 2 and "c + h is odd" in err


def test_a_run_that_does_not_gather_within_max_steps_is_incomplete(tmp_path):
    code, out, _ = _cli("simulate", "--robots", 40, "--starts", "line", "--runs", 1, "--max-steps", 3,
                        "--report-dir", tmp_path / "r", "--json")
    doc = json.loads(out)
    assert code == 3 and doc["status"] == "incomplete" and doc["unfinished"] == [0] and doc["witness"] is None
