"""verify prove (verifier.studies.locality): cutoff arguments checked against the bounded search.

The bounded search (``verify``, n <= 8) is the oracle: whenever it finds a local
property violated, ``prove`` must not say ``proven`` and must produce a
counterexample from a patch of at most the cutoff; whenever ``prove`` says
``proven``, the bounded search must find nothing; every patch counterexample
must be found by the bounded search at no more robots than the patch holds.
"""

import json
import random

import pytest
from masks import without_timings

from verifier.checking.run import run
from verifier.cli import main
from verifier.properties.local import bounds_of, distance, edge_depth_increased
from verifier.studies.locality import ARGUMENTS, CHAINS, HALF_PLANES, crossing_sets, prove
from verifier.studies.mutants import single_view_mutants
from verifier.traces.replay import replay
from verifier.world.configuration import vertices
from verifier.world.grid import NE, NW, SE, STAY, SW, N, S, is_connected
from verifier.world.rules import RuleTable, is_invariant, paper_table

LOCAL = ("P1", "P1e", "P3", "L2", "L3", "L4", "L5", "L6")
HALVES = {"deadlock": "P3-deadlock", "gathered-moves": "P3-gathered"}
MUTANTS = single_view_mutants(paper_table())
EXACT = {a.id: a.exact for a in ARGUMENTS}
CHAINED = ("P2", "P3", "P3-livelock", "P4")


def _bounded(table, max_robots, **options):
    return run(table, max_robots=max_robots, properties=LOCAL, stop_when_settled=True, **options)


def _shares_a_vertex(trace) -> bool:
    """Whether the configuration the violating step starts from has two robots on a vertex."""
    before = trace["steps"][-2]["configuration"] if len(trace["steps"]) > 1 else None
    if before is None:
        return len({tuple(r["vertex"]) for r in trace["initial"]}) < len(trace["initial"])
    cells = [tuple(g["vertex"]) for g in before]
    return any(g["count"] > 1 for g in before) or len(set(cells)) < len(cells)


def _agree(table, max_robots, scheduler="ssync", agreement="one-axis", multiplicity=False):
    """The relations between ``prove`` and the bounded search up to ``max_robots``."""
    verdicts = prove(table, scheduler=scheduler, agreement=agreement, multiplicity=multiplicity)
    result = _bounded(table, max_robots, scheduler=scheduler, agreement=agreement, multiplicity=multiplicity)
    found = dict(result.violations)
    if "P3" in found:  # the bounded search reports P3's first violation, of one kind
        p3 = found.pop("P3")
        found[HALVES.get(p3.kind, "P3-livelock")] = p3
    for pid, verdict in verdicts.items():
        if verdict.status == "bounded" or pid in CHAINED:  # the chains: _agree_for_every_n
            continue
        hit = found.get(pid)
        if verdict.status == "proven":
            assert hit is None, f"{table.name}: {pid} proven but violated at n = {hit.n}"
        if verdict.status == "violated":
            replay(verdict.trace)
            m = verdict.trace["n"]
            assert m <= verdict.cutoff
            if m <= max_robots:
                # The patch is an initial configuration of m robots: the search meets it.
                first = result.violations.get("P3" if pid in HALVES.values() else pid)
                assert first is not None and first.n <= m, f"{table.name}: {pid}"
        if hit is not None:
            assert verdict.status in ("violated", "inconclusive"), f"{table.name}: {pid}"
            if pid == "P1":
                # P1 is argued through P1e: a disconnection loses an edge first.
                assert verdicts["P1e"].status == "violated", table.name
            if scheduler == "ssync" and EXACT.get(pid):
                assert hit.n <= verdict.cutoff, f"{table.name}: {pid}"
                if verdict.status == "inconclusive":
                    # Only patches with two robots on a vertex fail: the search reached one.
                    assert not multiplicity and _shares_a_vertex(hit.trace), f"{table.name}: {pid}"
    return verdicts, result


def test_the_paper_table_is_proven_for_every_n():
    for scheduler in ("ssync", "fsync"):
        verdicts = prove(paper_table(), scheduler=scheduler)
        assert {pid for pid, v in verdicts.items() if v.status == "proven"} == {
            "P1", "P1e", "P2", "P3", "P3-deadlock", "P3-gathered", "P3-livelock", "P4", "P5",
            "L2", "L3", "L4", "L5", "L6"}
        assert set(verdicts["P2"].parts.values()) == {"proven"} and len(verdicts["P2"].parts) == 5
        assert verdicts["P4"].bound == "2(n-1)"
    cutoffs = {pid: v.cutoff for pid, v in prove(paper_table()).items() if v.cutoff}
    assert cutoffs == {"P1": 10, "P1e": 10, "P2": 7, "P3-deadlock": 4, "P3-gathered": 1, "L2": 7, "L3": 5,
                       "L4": 9, "L5": 5, "L6": 4, "P4": 3}


def test_the_proof_graph_of_the_paper_table():
    premises = {pid: v.premises for pid, v in prove(paper_table()).items() if v.premises}
    assert premises == {"P1": ("P1e",), "P3": ("P3-deadlock", "P3-gathered", "P3-livelock"),
                        "P3-livelock": ("L2", "P2"), "P4": ("P1", "L2", "P2"), "P5": ("L2", "P2")}


# Every fourth mutant by default; every one of them (to n = 8, which asks all that n = 7 does
# and more) with ``pytest -m slow``.
@pytest.mark.parametrize("mutant", MUTANTS[::4], ids=[m.label for m in MUTANTS[::4]])
def test_cutoffs_agree_with_the_bounded_search_on_every_fourth_mutant(mutant):
    _agree(mutant.table, 7)


@pytest.mark.slow
@pytest.mark.parametrize("mutant", MUTANTS, ids=[m.label for m in MUTANTS])
def test_cutoffs_agree_with_the_bounded_search_on_every_mutant_to_8(mutant):
    _agree(mutant.table, 8)


def _random_table(seed: int) -> RuleTable:
    rng = random.Random(seed)
    moves = [rng.choice(range(7)) for _ in range(64)]
    moves[0] = 6
    return RuleTable(f"random-{seed}", tuple(moves))


@pytest.mark.parametrize("seed", range(6))
def test_cutoffs_agree_on_random_tables_with_explicit_frames(seed):
    _agree(_random_table(seed), 4)


@pytest.mark.parametrize("agreement", ["two-axis", "direction-only"])
def test_cutoffs_agree_under_other_agreements(agreement):
    _agree(paper_table(), 5, agreement=agreement)
    _agree(_random_table(11), 4, agreement=agreement)


def test_cutoffs_agree_under_fsync_and_with_multiplicity():
    for mutant in MUTANTS[::9]:
        _agree(mutant.table, 5, scheduler="fsync")
        _agree(mutant.table, 4, multiplicity=True)


GLOBAL = ("P1", "P2", "P3", "P4")


def _agree_for_every_n(table, max_robots, scheduler="ssync", agreement="one-axis"):
    """The chains (P2, P3, P4) against the bounded search up to ``max_robots``: a claim proven
    is never violated there (P4: no worst case above the bound proven), a P2 patch is a real
    escape the search meets, and a claim is proven only with all its premises proven."""
    verdicts = prove(table, scheduler=scheduler, agreement=agreement)
    result = run(table, max_robots=max_robots, properties=GLOBAL, scheduler=scheduler, agreement=agreement)
    found = result.violations
    for pid, verdict in verdicts.items():
        if verdict.status == "proven":
            assert all(verdicts[p].status == "proven" for p in verdict.premises), f"{table.name}: {pid}"
    if verdicts["P2"].status == "proven":
        assert "P2" not in found, f"{table.name}: P2 proven but violated at n = {found['P2'].n}"
    if verdicts["P2"].status == "violated":
        replay(verdicts["P2"].trace)
        m = verdicts["P2"].trace["n"]
        assert m <= 7 and (m > max_robots or found["P2"].n <= m), table.name
    if verdicts["P3"].status == "proven":
        assert "P3" not in found, f"{table.name}: P3 proven but violated at n = {found['P3'].n}"
    if verdicts["P3-livelock"].status == "proven":
        assert "P3" not in found or found["P3"].kind != "livelock", table.name
    if verdicts["P4"].status == "proven":
        assert "P4" not in found, table.name
        for row in result.per_n:
            assert row["worst_epochs"] is not None and row["worst_epochs"] <= 2 * (row["n"] - 1), table.name
    return verdicts, result


@pytest.mark.parametrize("mutant", MUTANTS[::11], ids=[m.label for m in MUTANTS[::11]])
def test_the_chains_agree_with_the_bounded_search_on_mutants(mutant):
    _agree_for_every_n(mutant.table, 5)


@pytest.mark.slow
@pytest.mark.parametrize("mutant", MUTANTS, ids=[m.label for m in MUTANTS])
def test_the_chains_agree_with_the_bounded_search_on_every_mutant_to_7(mutant):
    _agree_for_every_n(mutant.table, 7)


def _paper_with_two_changes(seed: int) -> RuleTable:
    """The paper's table with two views moved down or stopped at random: mostly explicit frames,
    and close enough to the paper's that some chains still prove their claims."""
    rng = random.Random(seed)
    moves = list(paper_table().moves)
    for view in rng.sample(range(1, 64), 2):
        moves[view] = rng.choice((S, SE, SW, STAY))
    return RuleTable(f"paper-2-{seed}", tuple(moves))


@pytest.mark.parametrize("seed", [0, 3, 4, 11])
def test_the_chains_agree_on_random_tables_with_explicit_frames(seed):
    table = _paper_with_two_changes(seed)
    assert not is_invariant(table, "one-axis")
    _agree_for_every_n(table, 4)


def test_the_chains_agree_under_fsync_and_two_axis():
    for mutant in MUTANTS[5::22]:
        _agree_for_every_n(mutant.table, 5, scheduler="fsync")
    _agree_for_every_n(paper_table(), 5, agreement="two-axis")


@pytest.mark.parametrize("label, premise, withdrawn", [
    ("100000: stay -> N", "L2", ("P3-livelock", "P3", "P4")),  # a move up: Σh may rise
    ("000000: stay -> S", "P2", ("P3-livelock", "P3", "P4")),  # a lone robot walks off its polygon
    ("101000/100010: stay -> SE", "P1", ("P4",)),  # the swarm may come apart
])
def test_a_premise_that_fails_withdraws_its_conclusions(label, premise, withdrawn):
    verdicts = prove(next(m for m in MUTANTS if m.label == label).table)
    assert verdicts[premise].status == "violated"
    assert all(verdicts[pid].status != "proven" for pid in withdrawn)
    assert all(premise in verdicts[pid].reason for pid in withdrawn if verdicts[pid].status == "bounded"
               and pid != "P3")


def test_the_half_planes_cross_only_from_the_slack_a_move_can_cross():
    sets = {plane.id: crossing_sets(plane) for plane in HALF_PLANES}
    assert sets == {"c >= c_min": [{SW, NW}], "c <= c_max": [{NE, SE}], "h <= h_max": [{N, NE, NW}, {N}],
                    "h + c >= h_min + c_min": [{S, SW}], "h - c >= h_min - c_max": [{SE, S}]}


def test_an_escaping_view_is_a_replayed_counterexample_or_leaves_p2_inconclusive():
    # A lone robot moving S walks off the polygon of its own vertex.
    escape = prove(next(m for m in MUTANTS if m.label == "000000: stay -> S").table)["P2"]
    assert escape.status == "violated" and escape.trace["n"] == 1 and escape.trace["kind"] == "escape"
    replay(escape.trace)
    assert escape.parts["h + c >= h_min + c_min"] == "violated" and escape.parts["c >= c_min"] == "proven"
    # A move across a diagonal side whose patch keeps the mover inside its own polygon.
    unsure = prove(next(m for m in MUTANTS if m.label == "010010/001001: stay -> SE").table)["P2"]
    assert unsure.status == "inconclusive" and unsure.trace is None and "not proven" in unsure.reason


def test_a_disconnection_first_seen_at_seven_robots_shows_as_a_p1e_patch():
    mutant = next(m for m in MUTANTS if m.label == "110110/101101: stay -> SE")
    assert "P1" not in run(mutant.table, max_robots=6, properties=("P1",)).violations
    assert run(mutant.table, max_robots=7, properties=("P1",)).violations["P1"].n == 7
    verdicts = prove(mutant.table)
    assert verdicts["P1e"].status == "violated"
    assert verdicts["P1e"].trace["n"] <= 10
    replay(verdicts["P1e"].trace)
    assert verdicts["P1"].status == "inconclusive"


def test_a_multiplicity_patch_is_inconclusive_without_multiplicity_and_violated_with_it():
    # The empty view moves N: only a gathered vertex of two robots shows the deepened edge.
    mutant = next(m for m in MUTANTS if m.label == "000000: stay -> N")
    assert prove(mutant.table)["L4"].status == "inconclusive"
    with_several = prove(mutant.table, multiplicity=True)["L4"]
    assert with_several.status == "violated" and with_several.trace["n"] == 2
    replay(with_several.trace)


def test_direction_only_agreement_breaks_the_local_lemmas_with_real_patches():
    verdicts = prove(paper_table(), agreement="direction-only")
    assert verdicts["P1e"].status == verdicts["P3-deadlock"].status == "violated"
    assert verdicts["P3"].status == "violated"
    for v in verdicts.values():
        if v.trace:
            replay(v.trace)


def test_every_patch_is_connected_and_two_robots_share_a_vertex_only_when_marked():
    for argument in ARGUMENTS:
        for patch in argument.patches((0, 1)):
            cells = [g[:2] for g in patch.groups]
            assert is_connected(vertices(patch.groups)), argument.id
            assert patch.several == (len(set(cells)) < len(cells) or any(g[3] > 1 for g in patch.groups))


def test_the_l4_chains_deepen_the_edge_when_the_robot_moves_onto_it():
    """Case (c) of L4's argument: the chain keeps the robot's view (every chain cell is two
    hops away), so its patch shows the deepened edge whichever of SW, NW it moves to."""
    assert all(distance(cell, (0, 0)) == 2 for _, chain in CHAINS for cell in chain)
    patches = [p for a in ARGUMENTS if a.id == "L4" for p in a.patches((0,))]
    chained = [p for p in patches if any(distance(g[:2], (0, 0)) == 2 for g in p.groups)]
    assert len(chained) == 2 * 15
    for patch in chained:
        occupied = vertices(patch.groups)
        columns = [c for c, _ in occupied]
        side = -1 if min(columns) == -1 and not {(-1, 1), (-1, -1)} & occupied else 1
        assert side == (min(columns) if side < 0 else max(columns))
        assert not {(side, 1), (side, -1)} & occupied and (side, 3) in occupied
        for dh in (1, -1):
            after = [(side, dh, g[2], 1) if i == 0 else g for i, g in enumerate(patch.groups)]
            assert edge_depth_increased(bounds_of(patch.groups), bounds_of(after))


def test_verify_prove_writes_its_document_and_replayable_traces(tmp_path, capsys):
    assert main(["prove", "--json", "--report-dir", str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc == json.loads((tmp_path / "prove.json").read_text())
    assert set(doc) >= {"algorithm", "scheduler", "agreement", "properties"}
    p1e = doc["properties"]["P1e"]
    assert (p1e["status"], p1e["cutoff"], p1e["trace"]) == ("proven", 10, None)
    assert p1e["patches"] > 0 and p1e["argument"]
    assert doc["properties"]["P5"]["status"] == "proven"
    p4 = doc["properties"]["P4"]
    assert (p4["status"], p4["bound"], p4["premises"]) == ("proven", "2(n-1)", ["P1", "L2", "P2"])
    assert doc["properties"]["P2"]["parts"]["h <= h_max"] == "proven"

    assert main(["prove", "--json", "--agreement", "direction-only", "--report-dir", str(tmp_path)]) == 1
    doc = json.loads(capsys.readouterr().out)
    trace = doc["properties"]["P1e"]["trace"]
    assert doc["properties"]["P1e"]["status"] == "violated" and trace.startswith("prove/")
    assert main(["replay", str(tmp_path / trace)]) == 0
    capsys.readouterr()
    # Byte-identical on a second run, apart from the timing field and the command line.
    first = without_timings((tmp_path / "prove.json").read_text())
    main(["prove", "--agreement", "direction-only", "--report-dir", str(tmp_path)])
    assert without_timings((tmp_path / "prove.json").read_text()) == first


def test_verify_prove_refuses_async_and_bad_tables_in_one_line(tmp_path, capsys):
    assert main(["prove", "--scheduler", "async", "--report-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "async" in err[0]
    bad = tmp_path / "bad.json"
    bad.write_text('{"rules": {"0011": "S"}}')
    assert main(["prove", "--algorithm", str(bad), "--report-dir", str(tmp_path)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    # A report directory that cannot be made: one line, exit 2, no traceback.
    assert main(["prove", "--report-dir", str(bad / "reports")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.json" in err[0]


def test_the_run_report_has_an_every_n_column(tmp_path, capsys):
    assert main(["--max-robots", "3", "--report-dir", str(tmp_path), "--quiet"]) == 0
    line = capsys.readouterr().out.strip()
    assert "Every n (verify prove): proven P1, P1e, P2, P3, P3-deadlock" in line and "P4, P5, L2" in line
    assert line.endswith("Worst-case epochs for every n: >= n-1, <= 2(n-1); the exact value bounded.")
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["properties"]["L2"]["every_n"] == "proven"
    assert doc["properties"]["P4"]["every_n"] == "proven"
    assert doc["properties"]["P5"]["every_n"] == "proven"
    assert "<th>every n</th>" in (tmp_path / "index.html").read_text()
    assert "| every n |" in (tmp_path / "summary.md").read_text()
    assert main(["--max-robots", "3", "--scheduler", "async", "--report-dir", str(tmp_path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["every_n"].values()) == {"bounded"}


# ------------------------------------------------------------------ P4's lower bound: the line witnesses

def _fsync_rounds_from_line(table, d, n, limit=40):
    """A reference FSYNC run from the line of n robots i·d (labelled robots, identity frame,
    plain sets): the rounds until gathered, or ``None`` within ``limit``; and whether each
    round took the line of m vertices to the line of m - 1."""
    from verifier.world.grid import OFFSETS as OFF
    robots = [(i * OFF[d][0], i * OFF[d][1]) for i in range(n)]
    shortens = True
    for t in range(limit):
        occupied = set(robots)
        if len(occupied) == 1:
            return t, shortens
        m = len(occupied)
        view = {p: sum(1 << e for e in range(6) if (p[0] + OFF[e][0], p[1] + OFF[e][1]) in occupied)
                for p in occupied}
        robots = [(c + OFF[table.moves[view[c, h]]][0], h + OFF[table.moves[view[c, h]]][1]) for c, h in robots]
        shortens = shortens and set(robots) == {(i * OFF[d][0], i * OFF[d][1]) for i in range(m - 1)}
    return None, shortens


TABLES = [paper_table()] + [m.table for m in MUTANTS[::3]] + [_random_table(s) for s in range(4)]


@pytest.mark.parametrize("table", TABLES, ids=[t.name for t in TABLES])
def test_a_witness_holds_exactly_when_its_line_shortens_each_round_and_gathers_in_n_minus_1(table):
    from verifier.models.ssync import SsyncModel
    from verifier.studies.locality import WITNESSES, lower_bound_witnesses
    # The witnesses put every robot in the first frame, identity, as the reference does.
    holding, checked = lower_bound_witnesses(SsyncModel(table, "one-axis", symmetry=False))
    assert checked == 3 * len(WITNESSES)
    for witness in WITNESSES:
        runs = [_fsync_rounds_from_line(table, witness.direction, n) for n in range(2, 9)]
        if witness.id in holding:
            assert [rounds for rounds, _ in runs] == list(range(1, 8)) and all(s for _, s in runs), table.name
        else:
            # Exactly: the types' moves are the only ones that shorten L_2 and L_3 by a vertex.
            assert not all(s for _, s in runs), (table.name, witness.id)


def _lower_bound_met(table, max_robots, scheduler="ssync"):
    """A lower bound proven is met by the bounded worst case: worst-case epochs (and the FSYNC
    run's rounds) of n robots are at least n - 1 for every n searched that gathers."""
    verdict = prove(table, scheduler=scheduler)["P4"]
    if verdict.lower is None:
        return False
    assert verdict.lower == "n-1" and verdict.witnesses
    # P4 is computed only where every schedule gathers: with P1 and P3 checked too.
    result = run(table, max_robots=max_robots, properties=("P1", "P3", "P4"), scheduler=scheduler)
    met = False
    for row in result.per_n:
        for measured in (row["worst_epochs"], row["fsync_worst_rounds"]):
            if measured is not None:
                assert measured >= row["n"] - 1, (table.name, row["n"], measured)
                met = True
    return met


def test_the_paper_tables_lower_bound_is_the_measured_worst_case():
    verdict = prove(paper_table())["P4"]
    assert (verdict.lower, verdict.bound, verdict.witnesses) == ("n-1", "2(n-1)", ("line-N", "line-NE", "line-NW"))
    assert verdict.patches == 18 and verdict.cutoff == 3
    result = run(paper_table(), max_robots=7, properties=("P4",))
    assert [row["worst_epochs"] for row in result.per_n] == [n - 1 for n in range(1, 8)]


def test_a_lower_bound_proven_is_met_by_the_bounded_worst_case_on_mutants():
    met = [m.label for m in MUTANTS[::11] if _lower_bound_met(m.table, 6)]
    assert len(met) >= 5, met  # most mutants that keep a witness still gather to n = 6


@pytest.mark.slow
@pytest.mark.parametrize("mutant", MUTANTS, ids=[m.label for m in MUTANTS])
def test_a_lower_bound_proven_is_met_on_every_mutant_to_8(mutant):
    _lower_bound_met(mutant.table, 8)


def test_a_lower_bound_proven_is_met_under_fsync_and_on_random_tables():
    for mutant in MUTANTS[7::25]:
        _lower_bound_met(mutant.table, 6, scheduler="fsync")
    for seed in range(4):
        _lower_bound_met(_paper_with_two_changes(seed), 5)


@pytest.mark.parametrize("label, withdrawn, kept", [
    ("000100: S -> stay", "line-N", ("line-NE", "line-NW")),      # the top of the vertical line stays
    ("100000: stay -> N", "line-N", ("line-NE", "line-NW")),      # its anchor walks up
    ("001000/000010: SE -> stay", "line-NW", ("line-N",)),        # the diagonals' far ends stay
    ("101000/100010: stay -> SE", None, ("line-N", "line-NE", "line-NW")),  # no line sees this view
])
def test_a_mutant_that_changes_a_witness_move_withdraws_that_witness(label, withdrawn, kept):
    verdict = prove(next(m for m in MUTANTS if m.label == label).table)["P4"]
    assert withdrawn not in verdict.witnesses and set(kept) <= set(verdict.witnesses)
    assert verdict.lower == "n-1"


def test_a_table_with_no_witness_claims_no_lower_bound():
    # The vertical line's top and both diagonals' far ends stay: no line shortens.
    table = paper_table().with_move("000100", "stay").with_move("001000", "stay")
    verdict = prove(table)["P4"]
    assert (verdict.lower, verdict.witnesses) == (None, ())
    assert "n-1 for every n" not in verdict.argument


# ------------------------------------------------------------------ P5: the apex of the lower cone

def _fsync_end(table, cells, limit=60):
    """A reference FSYNC run (identity frames, plain sets): the vertex it gathers on, or None."""
    from verifier.world.grid import OFFSETS as OFF
    occupied = set(cells)
    for _ in range(limit):
        if len(occupied) == 1:
            return next(iter(occupied))
        moves = {p: table.moves[sum(1 << e for e in range(6) if (p[0] + OFF[e][0], p[1] + OFF[e][1]) in occupied)]
                 for p in occupied}
        occupied = {(c + OFF[moves[c, h]][0], h + OFF[moves[c, h]][1]) for c, h in occupied}
    return None


def _cone(cells):
    return min(h + c for c, h in cells), min(h - c for c, h in cells)


def _random_ssync_keeps_the_cone(table, cells, rng, rounds=30):
    """Random SSYNC rounds (labelled robots, identity frames) from ``cells``: whether the cone's
    two minima never change."""
    from verifier.world.grid import OFFSETS as OFF
    robots, cone = list(cells), _cone(cells)
    for _ in range(rounds):
        occupied = set(robots)
        active = [i for i in range(len(robots)) if rng.random() < 0.5]
        for i in active:
            c, h = robots[i]
            m = table.moves[sum(1 << e for e in range(6) if (c + OFF[e][0], h + OFF[e][1]) in occupied)]
            robots[i] = (c + OFF[m][0], h + OFF[m][1])
        if _cone(robots) != cone:
            return False
    return True


def _starts(n):
    from verifier.world.enumerate import fixed_configurations
    from verifier.world.grid import unpack
    return [list(unpack(mask)) for k in range(1, n + 1) for mask in fixed_configurations(k)]


def test_the_papers_gathering_vertex_is_the_apex_of_every_start():
    from verifier.studies.locality import apex
    starts = _starts(7)
    assert len(starts) == 1 + 3 + 11 + 44 + 186 + 814 + 3652
    assert all(_fsync_end(paper_table(), cells) == apex(cells) for cells in starts)
    # Not the lowest robot: the triangle gathers below its base.
    assert _fsync_end(paper_table(), [(0, 0), (2, 0), (1, 1)]) == (1, -1)


@pytest.mark.parametrize("table", TABLES, ids=[t.name for t in TABLES])
def test_where_p5_is_proven_every_run_keeps_the_cone_and_gathers_on_its_apex(table):
    from verifier.studies.locality import apex
    # The reference runs every robot in the identity frame: one of the frame assignments a
    # proven P5 covers.
    verdict = prove(table)["P5"]
    starts = _starts(5)
    if verdict.status != "proven":
        assert verdict.status == "bounded" and "premises not proven" in verdict.reason
        return
    rng = random.Random(table.name)
    for cells in starts:
        end = _fsync_end(table, cells)
        assert end is None or end == apex(cells), (table.name, cells)
        assert _random_ssync_keeps_the_cone(table, cells, rng), (table.name, cells)


def _p5_agrees(table, max_robots, **options):
    verdict = prove(table, **options)["P5"]
    if verdict.status == "proven":
        found = run(table, max_robots=max_robots, properties=("P5",), **options).violations
        assert "P5" not in found, f"{table.name}: P5 proven but violated at n = {found['P5'].n}"
    return verdict.status


def test_p5_proven_is_never_violated_in_the_bounded_search_on_mutants():
    statuses = [_p5_agrees(m.table, 6) for m in MUTANTS[::4]]
    assert "proven" in statuses and "bounded" in statuses


@pytest.mark.slow
@pytest.mark.parametrize("mutant", MUTANTS, ids=[m.label for m in MUTANTS])
def test_p5_proven_is_never_violated_on_every_mutant_to_8(mutant):
    _p5_agrees(mutant.table, 8)


def test_p5_agrees_under_fsync_with_multiplicity_and_explicit_frames():
    for mutant in MUTANTS[3::20]:
        _p5_agrees(mutant.table, 5, scheduler="fsync")
        _p5_agrees(mutant.table, 4, multiplicity=True)
    for seed in (0, 3, 4, 11):
        _p5_agrees(_paper_with_two_changes(seed), 4)


@pytest.mark.parametrize("label, premise", [
    ("110000/100001: stay -> NE", "L2"),    # breaks P5 at n = 3: a robot moves up, h + c grows
    ("111001/110011: stay -> SW", "P2"),    # breaks P5 at n = 5: a robot crosses the cone's left side
])
def test_a_mutant_that_moves_the_gathering_point_withdraws_p5(label, premise):
    table = next(m for m in MUTANTS if m.label == label).table
    verdicts = prove(table)
    assert verdicts[premise].status != "proven"
    assert verdicts["P5"].status == "bounded" and premise in verdicts["P5"].reason
    assert "P5" in run(table, max_robots=5, properties=("P5",)).violations


# ------------------------------------------------------------------ the generated proof page

def test_docs_proof_md_is_the_page_verify_prove_generates():
    from pathlib import Path

    import verifier
    page = Path(__file__).resolve().parent.parent / "docs" / "proof.md"
    assert page.read_text(encoding="utf-8") == verifier.prove("paper").markdown(), (
        "docs/proof.md is stale: regenerate it with `python -m verifier prove --markdown docs/proof.md`")


def test_the_proof_page_states_every_argument_with_what_it_checked():
    import verifier
    from verifier.studies.locality import statements
    text = verifier.prove("paper").markdown()
    for pid in prove(paper_table()):
        assert f"\n### {pid}\n" in text, pid
    for paragraphs in statements().values():
        for paragraph in paragraphs:
            assert paragraph.replace("``", "`")[:40] in text
    assert "``" not in text and ":data:" not in text and ":func:" not in text
    assert "*Checked:* 2,304 patches of at most 10 robots; none fails." in text
    assert "The exact worst-case epochs: proven between n-1 and 2(n-1) for every n" in text
    # A mutant's page names its counterexample and what stays bounded.
    mutant = verifier.prove(next(m for m in MUTANTS if m.label == "000000: stay -> S").table).markdown()
    assert "a patch is a counterexample of 1 robots (`prove/P2-n1.json`)" in mutant
    assert "- P5 (Gupta & Kulkarni): premises not proven: P2" in mutant


def test_verify_prove_markdown_writes_its_page_and_never_overwrites_another_file(tmp_path, capsys):
    page = tmp_path / "proof.md"
    assert main(["prove", "--markdown", str(page), "--report-dir", str(tmp_path / "r")]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == f"proof page: {page}"
    first = page.read_text()
    assert first.startswith("<!-- Generated by verify prove --markdown")
    assert main(["prove", "--markdown", str(page), "--report-dir", str(tmp_path / "r"), "--force"]) == 0
    assert page.read_text() == first  # its own page: replaced, byte for byte the same
    mine = tmp_path / "notes.md"
    mine.write_text("# my notes\n")
    capsys.readouterr()
    assert main(["prove", "--markdown", str(mine), "--report-dir", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err
    assert err == f"error: {mine} exists and is not a proof page verify wrote: choose another file\n"
    assert mine.read_text() == "# my notes\n" and not (tmp_path / "s").exists()


def test_the_summary_line_says_which_epoch_bounds_hold_for_every_n():
    from verifier.studies.locality import every_n_line
    statuses = {"P4": "proven", "P5": "bounded"}
    assert every_n_line(statuses) == "Every n (verify prove): proven P4; bounded P5."
    assert every_n_line(statuses, ("n-1", "2(n-1)")).endswith(
        " Worst-case epochs for every n: >= n-1, <= 2(n-1); the exact value bounded.")
    assert every_n_line(statuses, (None, "2(n-1)")).endswith(" for every n: <= 2(n-1); the exact value bounded.")
    assert every_n_line(statuses, ("n-1", "n-1")).endswith(" Worst-case epochs for every n: exactly n-1.")


def test_a_claim_the_page_order_does_not_name_still_gets_its_section():
    import verifier
    from verifier.reports.proofs import proof_markdown
    from verifier.studies.locality import statements
    doc = verifier.prove("paper").to_json()
    doc["properties"]["L7"] = dict(doc["properties"]["L6"], claim="a lemma to come")
    page = proof_markdown(doc, statements())
    assert "### L7" in page and page.index("### L7") > page.index("### P5")
