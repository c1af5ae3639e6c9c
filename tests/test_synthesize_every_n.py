"""``verify synthesize --every-n`` and ``--objective`` (issue #26): the tables proven for
every n, counted, and the best of them, against brute force (every table of the family
judged on its own by ``verify prove``, P5 included)."""

import functools
import itertools
import json
import sys

import pytest

from verifier.checking.run import run
from verifier.properties.catalog import PROPERTY_IDS
from verifier.studies.counting import count_models
from verifier.studies.locality import prove
from verifier.studies.objectives import Search, fewest_epochs, fewest_moves, pareto_front
from verifier.studies.proof_clauses import PROOF_OF
from verifier.studies.synthesize import CheckSettings, synthesize_every_n
from verifier.world.families import family_of, resolve_family

pytest.importorskip("pysat")

#: Mirror-tied views of small swarms, each with moves that keep or break the proofs: 24 tables.
SMALL = {"001000": ["SE", "S", "stay"], "000100": ["S", "stay", "SW"], "001100": ["S", "SE", "stay", "SW"]}
SMALL_FAMILY = family_of({"name": "small", "base": "paper", "mirror": True, "free": SMALL}, "small")
NO_UP = resolve_family("no-up")


def _expand(family, synthesis):
    out = set()
    for w in synthesis.working:
        ranges = [[p] if c in w.relevant else range(len(family.choices[c].options)) for c, p in enumerate(w.picks)]
        out.update(itertools.product(*ranges))
    return out


@functools.lru_cache(maxsize=None)
def _statuses(family, picks, agreement):
    return {pid: v.status for pid, v in prove(family.table(list(picks)), agreement=agreement).items()}


def _brute_force(family, settings):
    """Every table of the family that prove proves to have every property of ``settings``."""
    return {picks for picks in itertools.product(*(range(len(c.options)) for c in family.choices))
            if all(_statuses(family, picks, settings.agreement)[p] == "proven" for p in settings.properties)}


# P5 removes 16 of P1's 18 small tables: ("P1", "P5") tests P5's clauses themselves (P3 implies
# L2 and P2, so P5's premises, and with it P5 removes nothing).
@pytest.mark.parametrize("settings", [CheckSettings(0), CheckSettings(0, properties=("P1", "P5")),
                                      CheckSettings(3, properties=("P1", "P2", "P3", "P5")),
                                      CheckSettings(0, properties=("P1", "L3"))])
def test_every_n_finds_exactly_the_tables_brute_force_proves_and_counts_them(settings):
    expected = _brute_force(SMALL_FAMILY, settings)
    found = synthesize_every_n(SMALL_FAMILY, settings)
    assert found.status == "complete" and expected  # not vacuous
    assert _expand(SMALL_FAMILY, found) == expected
    assert found.count.exact and found.count.count == len(expected) == sum(w.count(SMALL_FAMILY) for w in found.working)


def test_no_up_every_n_counts_sixteen_tables_with_algorithm_1_among_them():
    found = synthesize_every_n(NO_UP, CheckSettings(0))
    assert found.count.count == 16 and found.count.exact and len(found.working) == 16
    base = [c.options.index(NO_UP.base.moves[c.view]) for c in NO_UP.choices]
    assert base in [w.picks for w in found.working]
    for w in found.working:
        verdicts = prove(NO_UP.table(w.picks))
        assert all(verdicts[p].status == "proven" for p in ("P1", "P2", "P3"))


@pytest.mark.parametrize("n", [5, pytest.param(8, marks=pytest.mark.slow)])
def test_a_table_reported_working_for_every_n_passes_the_bounded_check(n):
    claims = ("P1", "P2", "P3", "P5")
    for w in synthesize_every_n(NO_UP, CheckSettings(0, properties=claims)).working:
        assert run(NO_UP.table(w.picks), max_robots=n, properties=claims).status == "holds"


def _models(search):
    from pysat.solvers import Solver
    with Solver(name="cadical153", bootstrap_with=search.hard) as solver:
        return [search.variables.picks(m) for m in solver.enum_models()]


@pytest.mark.parametrize("k", [4, pytest.param(8, marks=pytest.mark.slow)])
def test_the_objectives_agree_with_brute_force_over_the_proven_tables(k):
    search = Search(NO_UP, CheckSettings(k))
    tables = _models(search)
    moves = {tuple(p): search.moves_of(p) for p in tables}
    epochs = {tuple(p): run(NO_UP.table(p), max_robots=k, properties=("P4",)).per_n[-1]["worst_epochs"]
              for p in tables}
    best = fewest_moves(search)
    assert best.proven and best.value == min(moves.values())
    assert sorted(map(tuple, best.ties)) == sorted(p for p, m in moves.items() if m == best.value)
    fastest = fewest_epochs(search)
    assert fastest.proven and fastest.value == min(epochs.values()) == epochs[tuple(fastest.picks)]
    front = [(p.moves, p.epochs) for p in pareto_front(search)]
    points = set(zip(moves.values(), (epochs[p] for p in moves)))
    expected = sorted((m, e) for m, e in points if not any(m2 <= m and e2 <= e and (m2, e2) != (m, e)
                                                          for m2, e2 in points))
    assert front == expected


def test_the_counter_and_the_fallback_enumeration_agree(monkeypatch):
    from verifier.studies import counting
    search = Search(NO_UP, CheckSettings(0))
    clauses = search.variables.exactly_one()[:20] + search.hard[-50:]   # thousands of models
    exact = count_models(clauses, search.variables.count)
    monkeypatch.setitem(sys.modules, "pyganak", None)
    fallback = count_models(clauses, search.variables.count)
    assert fallback.counter == "enumeration" and fallback.exact and fallback.count == exact.count > 16
    assert count_models(search.hard, search.variables.count) == (16, True, "enumeration")
    monkeypatch.setattr(counting, "ENUMERATION_CAP", 10)
    capped = count_models(search.hard, search.variables.count)
    assert not capped.exact and 10 <= capped.count <= 16


# ---------------------------------------------------------------- the command

def test_verify_synthesize_every_n_json_keeps_the_fields_and_adds_the_count(tmp_path, capsys):
    from verifier.cli import main
    from verifier.schemas import problem
    out = tmp_path / "classes.jsonl"
    assert main(["synthesize", "--family", "no-up", "--every-n", "--json", "--report-dir", str(tmp_path / "r"),
                 "--jsonl", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert problem(doc, "synthesis") is None
    assert doc["status"] == "complete" and doc["family_size"] == 2 ** 63 and doc["base_class"] is not None
    assert doc["count"] == 16 and doc["count_exact"] is True and doc["max_robots"] is None
    assert doc["proven_for_every_n"] == ["P1", "P2", "P3"] and doc["bounded_to_max_robots"] == []
    assert all({"P1", "P2", "P3"} <= set(w["every_n"]) and w["to_max_robots"] == [] and w["rules"]
               for w in doc["working"])
    lines = [json.loads(line) for line in out.read_text().splitlines()]
    assert [line["rules"] for line in lines] == [w["rules"] for w in doc["working"]]


def test_p5_needs_no_max_robots_and_is_proven_for_every_table_reported(tmp_path, capsys):
    from verifier.cli import main
    assert main(["synthesize", "--family", "no-up", "--every-n", "--properties", "P1,P2,P3,P5", "--json",
                 "--report-dir", str(tmp_path / "r")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["proven_for_every_n"] == ["P1", "P2", "P3", "P5"] and doc["bounded_to_max_robots"] == []
    assert doc["count_exact"] and doc["count"] == sum(w["tables"] for w in doc["working"]) > 0
    assert all("P5" in w["every_n"] and w["to_max_robots"] == [] for w in doc["working"])


def test_verify_synthesize_objective_moves_states_its_optimality(tmp_path, capsys):
    from verifier.cli import main
    assert main(["synthesize", "--family", "no-up", "--objective", "moves", "--json",
                 "--report-dir", str(tmp_path)]) == 0
    obj = json.loads(capsys.readouterr().out)["objective"]
    assert obj["proven_optimal"] and obj["value"] == 7 and len(obj["tables"]) == 2 and obj["all_listed"]
    assert all(t["class"] for t in obj["tables"])  # every proven table is in a listed class


@pytest.mark.parametrize("args, message", [
    (["--every-n", "--scheduler", "async"], "no arguments under async"),
    (["--objective", "epochs"], "give --max-robots K"),
    ([], "give --max-robots N (or --every-n)"),
])
def test_bad_every_n_options_are_one_line_input_errors(tmp_path, capsys, args, message):
    from verifier.cli import main
    assert main(["synthesize", "--family", "no-up", "--report-dir", str(tmp_path / "r")] + args) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_an_existing_jsonl_file_is_refused_and_left_as_it_is(tmp_path, capsys):
    from verifier.cli import main
    mine = tmp_path / "mine.jsonl"
    mine.write_text("not the tool's\n")
    assert main(["synthesize", "--family", "no-up", "--every-n", "--jsonl", str(mine),
                 "--report-dir", str(tmp_path / "r")]) == 2
    assert mine.read_text() == "not the tool's\n" and "exists" in capsys.readouterr().err


def test_the_objectives_search_exactly_the_tables_prove_proves_p5_included():
    settings = CheckSettings(3, properties=("P1", "P2", "P3", "P5"))
    expected = _brute_force(SMALL_FAMILY, settings)
    search = Search(SMALL_FAMILY, settings)
    assert set(map(tuple, _models(search))) == expected
    best = fewest_moves(search)
    moves = {p: search.moves_of(list(p)) for p in expected}
    assert best.proven and best.value == min(moves.values())
    assert sorted(map(tuple, best.ties)) == sorted(p for p, m in moves.items() if m == best.value)
    fastest = fewest_epochs(search)
    epochs = {p: run(SMALL_FAMILY.table(list(p)), max_robots=3, properties=("P4",)).per_n[-1]["worst_epochs"]
              for p in expected}
    assert fastest.proven and tuple(fastest.picks) in expected and fastest.value == min(epochs.values())


def test_every_property_has_an_argument_so_none_is_left_to_a_bounded_check():
    # The proof clauses skip a property without an argument (PROOF_OF.get): one would be
    # reported proven unchecked. Every property of the catalog must have one.
    assert set(PROPERTY_IDS) <= set(PROOF_OF)


def test_a_capped_listing_still_counts_every_proven_table(tmp_path, capsys):
    from verifier.cli import main
    out = tmp_path / "first.jsonl"
    assert main(["synthesize", "--family", "no-up", "--every-n", "--limit", "3", "--json", "--jsonl", str(out),
                 "--report-dir", str(tmp_path / "r")]) == 3
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "limit" and len(doc["working"]) == 3 == len(out.read_text().splitlines())
    assert doc["count"] == 16 and doc["count_exact"]  # the count is of the formula: it needs no listing
