"""The JSON Schemas (docs/schemas.md): valid draft 2020-12 schemas, shipped with the package and
identical to docs/schemas/, matched by every file the tool writes and by the documentation's
examples, and as strict as their readers need, with one-line messages that give a JSON path."""

import copy
import fnmatch
import io
import json
import re
import tomllib
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from jsonschema import Draft202012Validator
from referencing import Registry, Resource

import verifier
from verifier import schemas
from verifier.cli import main
from verifier.errors import InputError, TableError, TraceError
from verifier.schemas import KINDS, problem, schema, validate
from verifier.world.families import BUILT_IN
from verifier.world.grid import S, parse_view_key
from verifier.world.rules import paper_table, table_document

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = Path(verifier.__file__).parent / "json_schemas"
DOCS = ROOT / "docs" / "schemas"


def _cli(*argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


def _mutant() -> dict:
    """Algorithm 1 with the view "only N occupied" moving S: violations of every shape at n <= 3."""
    paper = paper_table()
    view = parse_view_key("100000")
    return table_document(paper._replace(name="mutant-100000",
                                         moves=tuple(S if v == view else m for v, m in enumerate(paper.moves))))


# ---------------------------------------------------------------- the files themselves

def test_each_schema_is_valid_and_docs_hold_the_shipped_files():
    names = sorted(f"{kind}.schema.json" for kind in KINDS)
    assert sorted(p.name for p in SHIPPED.glob("*.json")) == names == sorted(p.name for p in DOCS.glob("*.json"))
    for kind in KINDS:
        Draft202012Validator.check_schema(schema(kind))
        name = f"{kind}.schema.json"
        assert (DOCS / name).read_bytes() == (SHIPPED / name).read_bytes(), f"docs/schemas/{name} is stale"
        assert schema(kind)["$schema"] == "https://json-schema.org/draft/2020-12/schema"


def _refs(node):
    if isinstance(node, dict):
        if "$ref" in node:
            yield node["$ref"]
        for value in node.values():
            yield from _refs(value)
    elif isinstance(node, list):
        for value in node:
            yield from _refs(value)


def test_every_reference_resolves():
    registry = Registry().with_resources((f"{k}.schema.json", Resource.from_contents(schema(k))) for k in KINDS)
    for kind in KINDS:
        resolver = registry.resolver(base_uri=f"{kind}.schema.json")
        for ref in _refs(schema(kind)):
            assert resolver.lookup(ref).contents is not None, (kind, ref)


def test_the_package_data_ships_every_schema():
    patterns = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["verifier"]
    shipped = [str(p.relative_to(SHIPPED.parent)) for p in SHIPPED.glob("*.json")]
    assert shipped and all(any(fnmatch.fnmatch(name, pattern) for pattern in patterns) for name in shipped)
    assert "jsonschema" in " ".join(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"])


def test_each_validator_is_compiled_once():
    assert schemas.validator("checkpoint", "batch_record") is schemas.validator("checkpoint", "batch_record")
    with pytest.raises(ValueError):
        problem({}, "checkpoint", "no-such-definition")


# ---------------------------------------------------------------- real files validate

@pytest.fixture(scope="module")
def outputs(tmp_path_factory) -> Path:
    """Reports of runs that hold and that fail under each scheduler, proofs, a synthesis and
    checkpoint records, all written by the command line."""
    root = tmp_path_factory.mktemp("outputs")
    table = root / "mutant.json"
    table.write_text(json.dumps(_mutant()))
    runs = {"ssync-mutant": ("--max-robots", 3, "--algorithm", table),
            "ssync-paper": ("--max-robots", 3),
            "fsync-mutant": ("--max-robots", 3, "--scheduler", "fsync", "--algorithm", table),
            "async-mutant": ("--max-robots", 2, "--scheduler", "async", "--algorithm", table),
            "async-paper": ("--max-robots", 3, "--scheduler", "async"),
            "checkpoint": ("--max-robots", 3, "--engine", "python", "--algorithm", table,
                           "--checkpoint", root / "records"),
            "prove-mutant": ("prove", "--algorithm", table),
            "prove-paper": ("prove",)}
    for name, argv in runs.items():
        code, out, err = _cli(*argv, "--report-dir", root / name, "--json")
        assert code in (0, 1), err
        (root / f"{name}.stdout.json").write_text(out)
    return root


def _files(root: Path, pattern: str) -> list[Path]:
    found = sorted(root.glob(pattern))
    assert found, pattern
    return found


def test_every_trace_written_matches_the_trace_schema(outputs):
    traces = _files(outputs, "*/traces/*.json") + _files(outputs, "prove-*/prove/*.json")
    shapes = set()
    for path in traces:
        doc = json.loads(path.read_text())
        assert problem(doc, "trace") is None, path
        shapes.add((doc["scheduler"] == "async", doc["property"], doc["kind"]))
    assert {(False, "P5", "two-points"), (False, "P3", "livelock"), (False, "P4", "worst-case"),
            (True, "P3", "livelock"), (True, "P4", "worst-case")} <= shapes


def test_every_summary_and_proof_written_matches_its_schema(outputs):
    for path in _files(outputs, "*/summary.json"):
        doc = json.loads(path.read_text())
        assert problem(doc, "summary") is None, path
        assert json.loads((outputs / f"{path.parent.name}.stdout.json").read_text()) == doc
    for path in _files(outputs, "prove-*/prove.json"):
        assert problem(json.loads(path.read_text()), "proof") is None, path
        assert problem(json.loads((outputs / f"{path.parent.name}.stdout.json").read_text()), "proof") is None


def test_a_synthesis_and_its_tables_match_their_schemas(tmp_path):
    pytest.importorskip("pysat")
    family = tmp_path / "tiny.json"
    family.write_text(json.dumps({"name": "tiny", "free": {"001000": ["SE", "S", "stay"]}, "mirror": True}))
    code, out, err = _cli("synthesize", "--family", family, "--max-robots", 3, "--json", "--report-dir", tmp_path / "r")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["working"] and problem(doc, "synthesis") is None
    assert problem(json.loads((tmp_path / "r" / "synthesis.json").read_text()), "synthesis") is None
    for path in _files(tmp_path / "r", "synthesized/*.json"):
        assert problem(json.loads(path.read_text()), "rule-table", "full") is None


def test_checkpoint_records_match_the_batch_record(outputs):
    for path in _files(outputs, "records/*.json"):
        record = json.loads(path.read_text())
        assert problem(record, "checkpoint", "batch_record") is None, path
        damaged = copy.deepcopy(record)
        damaged["doc"]["found"] = {"P1": [{"prop": "P1"}]}
        assert problem(damaged, "checkpoint", "batch_record").startswith("$.doc.found.P1[0]: ")
        assert problem(damaged, "checkpoint") is None  # any document, as a record in general


def test_tables_and_families_the_tool_and_the_repository_hold_match(capsys):
    for algorithm in ("paper", str(ROOT / "examples" / "s-to-ne.json")):
        assert main(["table", "--algorithm", algorithm, "--json"]) == 0
        assert problem(json.loads(capsys.readouterr().out), "rule-table", "full") is None
    for path in [*ROOT.glob("examples/*.json"), *ROOT.glob("tests/data/*.json")]:
        doc = json.loads(path.read_text())
        assert problem(doc, "family" if "free" in doc else "rule-table") is None, path
    for doc in BUILT_IN.values():
        assert problem(doc, "family") is None


def test_every_example_in_the_documentation_matches(capsys):
    text = (ROOT / "docs" / "schemas.md").read_text()
    examples = re.findall(r"<!-- example: ([\w-]+)(?:#(\w+))? -->\n```json\n(.*?)```", text, re.S)
    assert {kind for kind, _, _ in examples} == set(KINDS)
    for kind, definition, body in examples:
        assert problem(json.loads(body), kind, definition or None) is None, (kind, definition)


def test_the_documented_messages_are_what_verify_prints(tmp_path, outputs):
    text = (ROOT / "docs" / "schemas.md").read_text()
    table = tmp_path / "mine.json"
    table.write_text(json.dumps({"name": "mine", "rules": {"001000": "up"}}))
    trace = json.loads((outputs / "ssync-mutant" / "traces" / "P1-n2.json").read_text())
    del trace["steps"][0]["activated"][0]["robots"]
    (tmp_path / "trace.json").write_text(json.dumps(trace))
    for argv, name in ((("table", "--algorithm", table), "mine.json"),
                       (("replay", tmp_path / "trace.json"), "trace.json")):
        code, out, err = _cli(*argv)
        assert code == 2 and out == "" and len(err.splitlines()) == 1
        assert err.replace(str(tmp_path / name), name).strip() in text, err


# ---------------------------------------------------------------- as strict as the readers

@pytest.fixture(scope="module")
def trace(outputs) -> dict:
    return json.loads((outputs / "ssync-mutant" / "traces" / "P5-n2.json").read_text())


PROVENANCE = {"tool": "verifier", "version": "0.1.0", "command_line": ["verify", "--max-robots", "2"],
              "python": "3.11.7", "numpy": "2.0", "numba": "0.60", "table_sha256": "0" * 64,
              "started_utc": "2026-01-01T00:00:00Z"}


@pytest.mark.parametrize("change, where", [
    (lambda d: d.update(n=2.0), "$.n: 2.0 is not of type 'integer'"),
    (lambda d: d["steps"][0].update(robots=[0]), "$.steps[0]: Additional properties"),
    (lambda d: d["initial"][0].update(vertex=[0]), "$.initial[0].vertex: [0] is too short"),
    (lambda d: d["initial"][0].update(vertex=[70000, 0]), "$.initial[0].vertex[0]: 70000 is greater than"),
    (lambda d: d["steps"][0]["activated"][0].update(robots=["0"]), "$.steps[0].activated[0].robots[0]: '0' is not"),
    (lambda d: d.pop("gathering_points"), "$: 'gathering_points' is a dependency of 'other'"),
    (lambda d: d.update(scheduler="async"), "$.steps[0]: "),
    (lambda d: d["algorithm"].pop("name"), "$.algorithm: 'name' is a required property"),
    (lambda d: d.update(provenance={**PROVENANCE, "command_line": "verify"}), "$.provenance.command_line: "),
    (lambda d: d.update(description="y" * 10_000), None),
    (lambda d: d.update(provenance=PROVENANCE, comment="a field of a later version"), None),
    (lambda d: d.update(provenance={**PROVENANCE, "command_line": None}), None),
])
def test_the_trace_schema_refuses_what_a_reader_would_trip_on(trace, change, where):
    doc = copy.deepcopy(trace)
    change(doc)
    found = problem(doc, "trace")
    assert found == where if where is None else found.startswith(where), found


def test_a_message_is_one_short_line_whatever_the_value():
    found = problem({"rules": {"001000": "y" * 10_000}, "name": "x\ny"}, "rule-table")
    assert found.startswith("$.rules['001000']: 'yyy") and "is not one of" in found
    assert len(found) < 300 and len(found.splitlines()) == 1
    long_key = "0" * 10_000
    found = problem({"rules": {long_key: "S"}}, "rule-table")
    assert found.startswith("$.rules['000") and "key" in found and len(found) < 300


def test_each_kind_raises_its_loaders_error():
    with pytest.raises(TableError, match=r"^t.json: \$: 'rules' is a required property$"):
        validate({}, "rule-table", "t.json")
    with pytest.raises(TraceError, match=r"^t.json: \$: "):
        validate([], "trace", "t.json")
    with pytest.raises(InputError) as exc:
        validate({"free": {}}, "family", "f.json")
    assert type(exc.value) is InputError and str(exc.value) == "f.json: $.free: {} should be non-empty"


def test_output_documents_may_gain_fields(outputs):
    doc = json.loads((outputs / "ssync-mutant" / "summary.json").read_text())
    doc.update(provenance=PROVENANCE, table=_mutant())
    for row in doc["properties"].values():
        row["holds_up_to"] = 1 if row["first_violation_n"] else None
    assert problem(doc, "summary") is None
    doc["table"]["rules"].pop("000000")
    assert problem(doc, "summary").startswith("$.table.rules: ")


@pytest.mark.parametrize("path", ["../x", "/etc/passwd", "traces/../../x", "traces/..", "a\\b", "x\ny", ""])
def test_a_manifest_lists_only_files_inside_its_folder(path):
    assert problem({"format": "verifier-manifest/1", "files": {"traces/P1-n2.json": "check"}}, "manifest") is None
    found = problem({"format": "verifier-manifest/1", "files": {path: "check"}}, "manifest")
    assert found is not None and found.startswith("$.files[")
