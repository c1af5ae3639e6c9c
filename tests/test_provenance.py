"""Every report and trace says what it was made from (docs/spec.md §11): the rule table
and its SHA-256, the versions, the command line and the start time; replay warns when a
trace's table is not the one given."""

import hashlib
import json
import re
from importlib import metadata

import pytest

import verifier
from verifier.cli import main
from verifier.traces.provenance import table_digest

SE_STAYS = "examples/se-stays.json"
FIELDS = {"tool", "version", "command_line", "python", "numpy", "numba", "table_sha256", "started_utc"}


def _canonical_digest(doc: dict) -> str:
    return hashlib.sha256(json.dumps(doc, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


@pytest.fixture(scope="module")
def broken_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("broken")
    args = ["--max-robots", "3", "--algorithm", SE_STAYS, "--report-dir", str(folder), "--quiet"]
    assert main(args) == 1
    return folder, args


def test_summary_records_the_table_versions_and_command(broken_run):
    folder, args = broken_run
    doc = json.loads((folder / "summary.json").read_text())
    prov = doc["provenance"]
    assert set(prov) == FIELDS
    assert doc["table"] == verifier.RuleTable.from_json(SE_STAYS).to_dict()
    assert prov["table_sha256"] == _canonical_digest(doc["table"]) == table_digest(verifier.RuleTable.from_json(SE_STAYS))
    assert prov["command_line"] == ["verify", *args]
    assert prov["numpy"] == metadata.version("numpy") and prov["numba"] == metadata.version("numba")
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", prov["started_utc"])


def test_every_trace_and_the_page_record_it(broken_run):
    folder, _ = broken_run
    prov = json.loads((folder / "summary.json").read_text())["provenance"]
    traces = sorted((folder / "traces").glob("*.json"))
    assert traces
    for path in traces:
        assert json.loads(path.read_text())["provenance"] == prov, path.name
    page = (folder / "index.html").read_text()
    assert "Provenance" in page and prov["table_sha256"] in page and "--algorithm examples/se-stays.json" in page
    assert prov["table_sha256"] in (folder / "summary.md").read_text()


def test_the_digest_is_of_the_table_not_of_its_file(tmp_path):
    rules = verifier.RuleTable.from_json(SE_STAYS).to_dict()
    shuffled = tmp_path / "t.json"
    shuffled.write_text(json.dumps({"rules": dict(reversed(list(rules["rules"].items()))), "name": rules["name"]}))
    assert table_digest(verifier.RuleTable.from_json(shuffled)) == table_digest(verifier.RuleTable.from_json(SE_STAYS))
    assert table_digest(verifier.RuleTable.paper()) != table_digest(verifier.RuleTable.from_json(SE_STAYS))


def test_the_api_records_no_command_line():
    result = verifier.check(verifier.RuleTable.paper().with_move("001000", "stay"), max_robots=2)
    assert result.provenance["command_line"] is None
    assert result.properties["P3"].trace.to_json()["provenance"]["command_line"] is None


def test_prove_and_synthesize_record_it(tmp_path):
    assert main(["prove", "--agreement", "direction-only", "--report-dir", str(tmp_path), "--json"]) == 1
    doc = json.loads((tmp_path / "prove.json").read_text())
    assert doc["provenance"]["table_sha256"] == table_digest(verifier.RuleTable.paper())
    assert doc["provenance"]["command_line"][:2] == ["verify", "prove"]
    trace = json.loads((tmp_path / doc["properties"]["P1e"]["trace"]).read_text())
    assert trace["provenance"] == doc["provenance"]
    pytest.importorskip("pysat")
    family = {"name": "se", "base": "paper", "free": {"001000": ["SE", "S", "stay"]}, "mirror": True}
    found = verifier.synthesize(family, max_robots=3)
    assert found.to_json()["provenance"]["table_sha256"] == table_digest(verifier.RuleTable.paper())


def test_replay_warns_when_the_table_given_differs(broken_run, capsys):
    folder, _ = broken_run
    trace = str(folder / "traces" / "P3-n2.json")
    assert main(["replay", trace, "--algorithm", SE_STAYS]) == 0
    assert capsys.readouterr().err == ""
    assert main(["replay", trace, "--algorithm", "paper"]) == 1  # the paper's table does not deadlock
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("warning:") and "the table given, 'paper'" in err[0]


def test_replay_warns_when_a_trace_was_edited(broken_run, tmp_path, capsys):
    folder, _ = broken_run
    doc = json.loads((folder / "traces" / "P3-n2.json").read_text())
    doc["algorithm"]["rules"]["111111"] = "S"  # a view the trace never reads
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(doc))
    assert main(["replay", str(edited)]) == 0
    err = capsys.readouterr().err
    assert "edited since" in err and err.count("\n") == 1
