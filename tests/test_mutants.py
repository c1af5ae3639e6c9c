"""``verify mutants``: every single-view mutant of the paper's table, each property's first
violating n, and the options of ``verify`` passed through to every run."""

import contextlib
import io
import json
from pathlib import Path

import pytest

import verifier.studies.mutants as mutants_module
from verifier.checking.run import run
from verifier.cli import main
from verifier.properties.catalog import PROPERTY_IDS
from verifier.studies.mutants import mutants_document, mutants_text, single_view_mutants
from verifier.world.rules import load_table, paper_table

PAPER = paper_table()
MUTANTS = {m.label: m for m in single_view_mutants(PAPER)}
SE_STAYS = "001000/000010: SE -> stay"
EXAMPLES = Path(__file__).parent.parent / "examples"
ROW_FIELDS = {"mutant", "view", "mirror_view", "from", "to", "status", "first_violation_n", "properties",
              "first_violation", "incomplete"}


def cli(*argv):
    """Exit status and stdout of ``verify mutants ARGV``."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["mutants", *argv])
    return code, out.getvalue()


def cli_json(*argv):
    code, out = cli(*argv, "--json")
    assert code == 0
    return json.loads(out)


def direct(label, **options):
    """Each property's first violating n in a direct run of one mutant table."""
    result = run(MUTANTS[label].table, **options)
    return {p: v.n for p, v in result.violations.items()}


def assert_consistent(doc, properties):
    assert doc["properties"] == list(properties)
    for m in doc["mutants"]:
        assert set(m) == ROW_FIELDS
        assert list(m["first_violation"]) == list(properties)
        found = {p: n for p, n in m["first_violation"].items() if n is not None}
        assert (m["status"] == "killed") == bool(found) == bool(m["properties"])
        assert m["first_violation_n"] == min(found.values(), default=None)
        assert m["properties"] == [p for p, n in found.items() if n == m["first_violation_n"]]
        assert all(n <= doc["max_robots"] for n in found.values())


@pytest.fixture(scope="module")
def default_doc():
    return cli_json("--max-robots", "3")


def test_mutants_command(default_doc):
    doc = default_doc
    assert len(doc["mutants"]) == 176 and doc["killed"] + doc["survived"] == 176 and doc["incomplete"] == 0
    assert doc["killed"] >= 50
    assert (doc["algorithm"], doc["max_robots"], doc["scheduler"], doc["agreement"], doc["multiplicity"]) == \
        ("paper", 3, "ssync", "one-axis", False)
    assert doc["not_applicable"] == []
    assert [m["mutant"] for m in doc["mutants"]] == list(MUTANTS)
    assert_consistent(doc, PROPERTY_IDS)


def test_first_violations_agree_with_direct_runs(default_doc):
    killed = [m for m in default_doc["mutants"] if m["status"] == "killed"]
    survivor = next(m for m in default_doc["mutants"] if m["status"] == "survived")
    for m in killed[::12] + [survivor]:
        expected = direct(m["mutant"], max_robots=3)
        assert {p: n for p, n in m["first_violation"].items() if n is not None} == expected, m["mutant"]


def test_properties_restrict_the_keys_and_the_columns():
    doc = cli_json("--max-robots", "3", "--properties", "P3,P1,P2")
    assert len(doc["mutants"]) == 176
    assert_consistent(doc, ("P1", "P2", "P3"))
    se = next(m for m in doc["mutants"] if m["mutant"] == SE_STAYS)
    assert se["first_violation"] == {"P1": None, "P2": None, "P3": 2}
    text = mutants_text(doc)
    lines = text.splitlines()
    header = next(line for line in lines if line.startswith("mutant "))
    assert header.split()[3:] == ["P1", "P2", "P3", "first", "violated"]
    assert next(line for line in lines if line.startswith(SE_STAYS)).split()[-4:] == ["-", "-", "2", "P3"]
    assert lines[-1] == f"Result: {doc['killed']} of 176 mutants killed, {doc['survived']} survived, n <= 3."


def test_se_only_view_staying_breaks_only_p3_and_l2():
    # The paper's table with the SE-only view (and its mirror) staying is examples/se-stays.json.
    assert MUTANTS[SE_STAYS].table.moves == load_table(EXAMPLES / "se-stays.json").moves
    doc = cli_json("--max-robots", "4")
    se = next(m for m in doc["mutants"] if m["mutant"] == SE_STAYS)
    assert se["first_violation"] == {p: 2 if p in ("P3", "L2") else None for p in PROPERTY_IDS}
    assert (se["status"], se["first_violation_n"], se["properties"]) == ("killed", 2, ["P3", "L2"])
    result = run(MUTANTS[SE_STAYS].table, max_robots=2)
    assert result.violations["P3"].kind == "deadlock"


def test_scheduler_and_multiplicity_pass_through():
    doc = cli_json("--max-robots", "3", "--scheduler", "fsync", "--multiplicity")
    assert (doc["scheduler"], doc["multiplicity"]) == ("fsync", True)
    assert_consistent(doc, PROPERTY_IDS)
    ssync = {m["mutant"]: m["first_violation"] for m in cli_json("--max-robots", "3", "--multiplicity")["mutants"]}
    differs = [m for m in doc["mutants"] if m["first_violation"] != ssync[m["mutant"]]]
    assert differs  # FSYNC kills differently: the scheduler reached the runs
    for m in differs[:3] + [m for m in doc["mutants"] if m["status"] == "killed"][::25]:
        expected = direct(m["mutant"], max_robots=3, scheduler="fsync", multiplicity=True)
        assert {p: n for p, n in m["first_violation"].items() if n is not None} == expected, m["mutant"]


def test_every_option_reaches_run(monkeypatch):
    calls = []

    def recording(table, **options):
        calls.append(options)
        return run(table, **options)

    monkeypatch.setattr(mutants_module, "run", recording)
    doc = cli_json("--max-robots", "2", "--scheduler", "fsync", "--agreement", "two-axis", "--multiplicity",
                   "--properties", "L2,P1", "--engine", "python")
    assert len(calls) == 176
    assert all(c == {"max_robots": 2, "properties": ("P1", "L2"), "scheduler": "fsync", "agreement": "two-axis",
                     "multiplicity": True, "engine": "python", "stop_when_settled": True, "look": "atomic"}
               for c in calls)
    assert (doc["agreement"], doc["properties"]) == ("two-axis", ["P1", "L2"])
    calls.clear()
    cli_json("--max-robots", "1")
    assert {c["engine"] for c in calls} == {"compiled"}


def test_not_applicable_properties_are_null_and_listed():
    doc = mutants_document(PAPER, max_robots=2, scheduler="async", properties=("P1", "P3", "P4", "L2"))
    assert doc["not_applicable"] == ["L2"]
    assert all(m["first_violation"]["L2"] is None for m in doc["mutants"])
    assert any(m["first_violation"]["P3"] is not None for m in doc["mutants"])
    assert "not applicable under async: L2" in mutants_text(doc)


def test_an_incomplete_run_is_reported_as_incomplete(monkeypatch):
    def interrupted(table, **options):
        result = run(table, **options)
        if table.name.endswith("~001000:stay"):
            result.incomplete = "interrupted at n = 3"
        return result

    monkeypatch.setattr(mutants_module, "run", interrupted)
    doc = mutants_document(PAPER, max_robots=2, properties=("P3",))
    se = next(m for m in doc["mutants"] if m["mutant"] == SE_STAYS)
    assert (se["status"], se["incomplete"], se["first_violation"]) == ("incomplete", "interrupted at n = 3",
                                                                         {"P3": 2})
    assert doc["incomplete"] == 1 and doc["killed"] + doc["survived"] == 175
    assert mutants_text(doc).splitlines()[-1].endswith(", 1 incomplete, n <= 2.")


@pytest.mark.parametrize("argv", [("--properties", "P9"), ("--scheduler", "round-robin"),
                                  ("--agreement", "none"), ("--engine", "numba")])
def test_bad_options_exit_2_with_one_line(argv, capsys):
    assert main(["mutants", "--max-robots", "3", *argv]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and len(captured.err.strip().splitlines()) == 1
    assert captured.err.startswith("error: verify mutants: argument")
