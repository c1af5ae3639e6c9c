"""An interrupted or capped run keeps what it settled: per property "holds for n <= K"
(``holds_up_to``) and the counterexamples found at smaller n (docs/spec.md §7, §9)."""

import json

import pytest

import verifier
from verifier.cli import main


def _summary(folder):
    return json.loads((folder / "summary.json").read_text())


def test_a_state_cap_reports_what_finished(tmp_path, capsys):
    # n = 7 has 5975 states: the cap stops the search there, after n <= 6 finished.
    assert main(["--max-robots", "8", "--max-states", "5000", "--report-dir", str(tmp_path), "--quiet"]) == 3
    line = capsys.readouterr().out.strip()
    assert line.startswith("Result: incomplete. limit reached at n = 7")
    assert "every checked property holds for every swarm of n <= 6 robots" in line
    doc = _summary(tmp_path)
    assert doc["status"] == "incomplete"
    for pid, p in doc["properties"].items():
        assert (p["status"], p["holds_up_to"]) == ("holds for n <= 6", 6), pid
        assert "search incomplete" in p["reason"]


def test_a_complete_run_holds_up_to_max_robots(tmp_path):
    assert main(["--max-robots", "3", "--properties", "P1,P3", "--report-dir", str(tmp_path), "--quiet"]) == 0
    props = _summary(tmp_path)["properties"]
    assert (props["P1"]["status"], props["P1"]["holds_up_to"]) == ("holds", 3)
    assert (props["P2"]["status"], props["P2"]["holds_up_to"]) == ("not checked", None)


def test_a_violation_stays_when_the_search_is_capped_later(tmp_path, capsys):
    code = main(["--max-robots", "8", "--max-states", "300", "--algorithm", "examples/se-stays.json",
                 "--report-dir", str(tmp_path), "--quiet"])
    assert code == 1  # something is violated: 1 wins over 3
    line = capsys.readouterr().out.strip()
    assert "search incomplete (limit reached at n =" in line
    doc = _summary(tmp_path)
    assert doc["incomplete_reason"].startswith("limit reached at n =")
    finished = doc["per_n"][-1]["n"]
    assert finished < 8
    p3 = doc["properties"]["P3"]
    assert (p3["status"], p3["first_violation_n"], p3["holds_up_to"]) == ("violated", 2, 1)
    assert (tmp_path / p3["trace"]).exists()
    p1 = doc["properties"]["P1"]
    assert (p1["status"], p1["holds_up_to"]) == (f"holds for n <= {finished}", finished)


def test_an_interrupt_keeps_the_finished_n():
    def interrupt(n, done, batches):
        if n == 4:
            raise KeyboardInterrupt

    result = verifier.check("paper", max_robots=6, progress=interrupt, engine="python", batch_size=5)
    assert result.status == "incomplete" and result.per_n[-1]["n"] == 3
    l3 = result.properties["L3"]
    assert (l3.status, l3.holds_up_to) == ("holds for n <= 3", 3)
    assert "interrupted at n = 4" in result.summary_line


def test_nothing_finished_claims_nothing():
    def interrupt(n, done, batches):
        raise KeyboardInterrupt

    result = verifier.check("paper", max_robots=3, progress=interrupt, engine="python")
    assert result.status == "incomplete" and not result.per_n
    assert {p.status for p in result.properties.values()} == {"not checked"}
    assert {p.holds_up_to for p in result.properties.values()} == {None}
    assert "nothing is claimed to hold" in result.summary_line


@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_a_study_that_stops_at_its_first_violation_claims_only_what_it_searched(engine):
    from verifier.checking.run import property_rows, run
    from verifier.world.rules import paper_table
    broken = paper_table().with_move("001000", "stay")
    result = run(broken, max_robots=5, stop_at_first=True, engine=engine)
    assert result.status == "violated" and result.per_n[-1]["n"] == 2
    rows = {r["id"]: r for r in property_rows(result)}
    assert rows["P1"]["status"] == "holds for n <= 2" and rows["P1"]["holds_up_to"] == 2
