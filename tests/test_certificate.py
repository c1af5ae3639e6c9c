"""Certificates of verify prove (verifier.studies.certificate, certificate_check): written,
re-validated by the independent checker, and refused with one line when tampered with."""

import ast
import copy
import io
import json
import re
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest

import verifier
from verifier.cli import main
from verifier.studies import certificate_check
from verifier.studies.certificate import certificate
from verifier.studies.certificate_check import Refused, check_certificate, check_document
from verifier.studies.locality import prove
from verifier.studies.mutants import single_view_mutants
from verifier.world.grid import STAY, parse_view_key
from verifier.world.rules import paper_table

MUTANTS = {m.label: m.table for m in single_view_mutants(paper_table())}


def _cli(*argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


def _certificate(table, limit=100, **setting):
    """A certificate of ``table`` that lists every argument of at most ``limit`` patches
    (P1e and P1, 2,304 each, go by their digest: a small document)."""
    setting = {"scheduler": "ssync", "agreement": "one-axis", "multiplicity": False} | setting
    return certificate(table, prove(table, **setting), limit=limit, **setting)


@pytest.fixture(scope="module")
def small():
    return _certificate(paper_table())


def test_the_papers_certificate_round_trips_through_the_cli(tmp_path):
    path = tmp_path / "paper.cert.json"
    code, out, _ = _cli("prove", "--certificate", path, "--report-dir", tmp_path / "r")
    assert code == 0 and out.splitlines()[-1] == f"certificate: {path}"
    doc = json.loads(path.read_text())
    proof = json.loads((tmp_path / "r" / "prove.json").read_text())
    assert doc["table_sha256"] == proof["provenance"]["table_sha256"]
    for pid, record in doc["claims"].items():
        assert record["status"] == proof["properties"][pid]["status"]
        if record["method"] == "patches":
            # Every patch listed, one by one, with its outcome: none fails for Algorithm 1.
            assert record["listing"] == "explicit"
            assert len(record["patches"]) == record["count"] == proof["properties"][pid]["patches"]
            assert {p["outcome"] for p in record["patches"]} == {"holds"}
    assert len(doc["claims"]["P2"]["cases"]) == proof["properties"]["P2"]["patches"] == 104
    p4 = doc["claims"]["P4"]
    assert {k: p4[k] for k in ("status", "premises", "method", "bound", "lower_bound")} == {
        "status": "proven", "premises": ["P1", "L2", "P2"], "method": "chain", "bound": "2(n-1)", "lower_bound": "n-1"}
    assert [w["id"] for w in p4["witnesses"]] == ["line-N", "line-NE", "line-SE", "line-S", "line-SW", "line-NW"]
    holding = [w["id"] for w in p4["witnesses"] if all(t["outcome"] == "holds" for t in w["types"])]
    assert holding == ["line-N", "line-NE", "line-NW"] == proof["properties"]["P4"]["witnesses"]
    code, out, err = _cli("prove", "--check", path)
    assert (code, err) == (0, "")
    assert out.startswith(f"{path}: valid certificate of 'paper' (table sha256 ")
    assert out.rstrip().endswith("P5, L2, L3, L4, L5, L6 (4963 rounds re-run)") and out.count("\n") == 1


def test_a_file_the_tool_did_not_write_is_never_overwritten(tmp_path):
    mine = tmp_path / "notes.json"
    mine.write_text('{"my": "notes"}\n')
    code, out, err = _cli("prove", "--certificate", mine, "--report-dir", tmp_path / "r")
    assert (code, out) == (2, "") and err == f"error: {mine} exists and is not a certificate verify wrote: choose another file\n"
    assert mine.read_text() == '{"my": "notes"}\n' and not (tmp_path / "r").exists()
    again = tmp_path / "paper.cert.json"
    assert _cli("prove", "--certificate", again, "--report-dir", tmp_path / "a")[0] == 0
    assert _cli("prove", "--certificate", again, "--report-dir", tmp_path / "b")[0] == 0  # its own file: replaced
    assert json.loads(again.read_text())["certificate"] == 2


def test_a_digested_listing_checks_and_names_its_digest(small):
    assert small["claims"]["P1e"]["listing"] == "sha256" and small["claims"]["P1e"]["patches"] == []
    assert small["claims"]["L2"]["listing"] == "explicit"
    assert "valid certificate" in check_document(small, "small.json")


def _claim(pid, **changes):
    def change(doc):
        doc["claims"][pid].update(changes)
    return change


def _patch(pid, i, **changes):
    def change(doc):
        doc["claims"][pid]["patches"][i].update(changes)
    return change


def _drop(pid, i, recount=False):
    def change(doc):
        record = doc["claims"][pid]
        del record["patches" if "patches" in record else "cases"][i]
        if recount:
            record["count"] -= 1
    return change


def _table(view, move, digest=False):
    """Move ``view`` by ``move``; with ``digest``, the digest follows (so only the outcomes can tell)."""
    def change(doc):
        doc["table"]["rules"][view] = move
        if digest:
            import hashlib
            canonical = json.dumps(doc["table"], sort_keys=True, separators=(",", ":"))
            doc["table_sha256"] = hashlib.sha256(canonical.encode()).hexdigest()
    return change


def _set(key, value):
    def change(doc):
        doc[key] = value
    return change


def _robot(pid, i, j, value):
    def change(doc):
        doc["claims"][pid]["patches"][i]["robots"][j] = value
    return change


TAMPERED = [
    ("an edited outcome", _patch("L2", 0, outcome="fails"),
     r"L2: a patch's outcome is 'fails', its round shows 'holds'"),
    ("an edited P2 outcome", lambda d: d["claims"]["P2"]["cases"][7].update(outcome="fails"),
     r"P2: case .* has outcome 'fails', its round shows 'holds'"),
    ("a dropped patch", _drop("L3", 3), r"L3: 1 patches its argument reads are not listed, e\.g\. robots "),
    ("a dropped patch, recounted", _drop("L3", 3, recount=True), r"L3: 28 patches recorded, its argument reads 29"),
    ("a dropped P2 case", _drop("P2", 0, recount=True), r"P2: 103 cases listed and 103 recorded, its argument reads 104"),
    ("a patch listed twice", lambda d: d["claims"]["L6"]["patches"].append(d["claims"]["L6"]["patches"][0]),
     r"L6: patch 15 is listed twice"),
    ("a moved robot", _robot("L4", 5, 0, [0, 0, "identity", 1, 0, True]), r"L4: patch 5 is not one its argument reads"),
    ("an edited digest", _claim("P1e", sha256="0" * 64),
     r"P1e: the SHA-256 of its patches' canonical listing is not the recorded one"),
    ("a changed table", _table("001000", "SW"), r"the table's SHA-256 is [0-9a-f]{64}, not the recorded [0-9a-f]{64}"),
    ("a changed table, digest and all", _table("000000", "S", digest=True),
     r"P3-gathered: a patch's outcome is 'holds', its round shows 'counterexample'"),
    ("a wrong premise", _claim("P4", premises=["P1", "L2"]), r"P4: premises \['P1', 'L2'\], its argument uses \['P1', 'L2', 'P2'\]"),
    ("an unproven premise", _claim("P1", premises=["P1e", "P5"]), r"P1: premises \['P1e', 'P5'\], its argument uses \['P1e'\]"),
    ("an edited status", _claim("L5", status="violated"), r"L5: status 'violated' recorded, its outcomes give 'proven'"),
    ("an edited chain status", _claim("P3", status="bounded"), r"P3: status 'bounded' recorded, its outcomes give 'proven'"),
    ("a bigger bound", _claim("P4", bound="n-1"), r"P4: bound 'n-1', its argument gives '2\(n-1\)'"),
    ("an unknown potential", _claim("P3-livelock", potential="sum-c"), r"P3-livelock: no potential 'sum-c'"),
    ("a missing claim", lambda d: d["claims"].pop("L6"), r"claims \[.*\], a certificate settles \["),
    ("frames too few", _set("agreement", "direction-only"),
     r"frames \['identity'\] recorded, the table needs \['identity', 'mirror', 'flip-y', 'rotate-180'\]"),
    ("a witness' edited outcome", lambda d: d["claims"]["P4"]["witnesses"][3]["types"][2].update(outcome="holds"),
     r"P4: witness line-S's far end has outcome 'holds', its round shows 'fails'"),
    ("a witness' edited move", lambda d: d["claims"]["P4"]["witnesses"][0]["types"][2].update(allowed=["SE"]),
     r"P4: witness line-N's far end is not its line's far end allowed S"),
    ("a dropped witness", lambda d: d["claims"]["P4"]["witnesses"].pop(1), r"P4: witnesses \['line-N', 'line-SE'"),
    ("a lower bound without witnesses", lambda d: d["claims"]["P4"].pop("witnesses"),
     r"\$\.claims\.P4: 'witnesses' is a required property"),
    ("P5 without its premises", _claim("P5", premises=[]), r"P5: premises \[\], its argument uses \['L2', 'P2'\]"),
    ("P5 bounded", _claim("P5", status="bounded"), r"P5: status 'bounded' recorded, its outcomes give 'proven'"),
    ("a lower bound withdrawn", _claim("P4", lower_bound=None), r"P4: lower bound None, its witnesses give 'n-1'"),
    ("a sharper lower bound", _claim("P4", lower_bound="n"), r"P4: lower bound 'n', its witnesses give 'n-1'"),
    ("a schema error", _patch("L2", 0, outcome="maybe"), r"\$\.claims\.L2\.patches\[0\]\.outcome: 'maybe' is not one of "),
]


@pytest.mark.parametrize("change, message", [t[1:] for t in TAMPERED], ids=[t[0] for t in TAMPERED])
def test_a_tampered_certificate_is_refused_with_one_line(small, change, message):
    doc = copy.deepcopy(small)
    change(doc)
    with pytest.raises(verifier.InputError, match=r"^small\.json: (refused: )?" + message) as exc:
        check_document(doc, "small.json")
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("text, message", [
    ("{", "not valid JSON"),
    ('{"certificate": 1, "certificate": 1}', "duplicate key 'certificate'"),
    ("[]", r"\$: \[\] is not of type 'object'"),
])
def test_a_malformed_file_is_refused_with_one_line_and_exit_2(tmp_path, small, text, message):
    path = tmp_path / "bad.json"
    path.write_text(text)
    code, out, err = _cli("prove", "--check", path)
    assert (code, out) == (2, "") and err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"error: {path}: ")
    assert re.search(message, err), err


def test_a_refused_certificate_exits_2_through_the_cli(tmp_path, small):
    doc = copy.deepcopy(small)
    doc["claims"]["L2"]["patches"][0]["outcome"] = "counterexample"
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(doc))
    code, out, err = _cli("prove", "--check", path)
    assert (code, out) == (2, "")
    assert err == (f"error: {path}: refused: L2: a patch's outcome is 'counterexample', its round shows 'holds' "
                   f"(robots {[list(r) for r in sorted(map(tuple, doc['claims']['L2']['patches'][0]['robots']))]})\n")
    assert _cli("prove", "--check", path, "--certificate", tmp_path / "x.json")[0] == 2


@pytest.mark.parametrize("label, setting, statuses", [
    # P1e broken by a real patch, P1 left open: so P4, which rests on P1, stays bounded.
    ("110110/101101: stay -> SE", {}, {"P1e": "violated", "P1": "inconclusive", "P4": "bounded"}),
    # A lone robot walks off its polygon: P2 violated, and the chains on it bounded.
    ("000000: stay -> S", {}, {"P2": "violated", "P3-livelock": "bounded", "P3": "violated"}),
    # A move across a diagonal side that stays inside its patch's polygon: P2 inconclusive.
    ("010010/001001: stay -> SE", {}, {"P2": "inconclusive", "P4": "bounded"}),
    # Only two robots on one vertex deepen the edge: inconclusive without multiplicity ...
    ("000000: stay -> N", {}, {"L4": "inconclusive"}),
    # ... and violated with it (under FSYNC both robots rise together: inconclusive still).
    ("000000: stay -> N", {"multiplicity": True}, {"L4": "violated"}),
    ("000000: stay -> N", {"multiplicity": True, "scheduler": "fsync"}, {"L4": "inconclusive"}),
])
def test_a_mutants_certificate_records_what_prove_found_and_checks(label, setting, statuses):
    doc = _certificate(MUTANTS[label], **setting)
    assert {pid: doc["claims"][pid]["status"] for pid in statuses} == statuses
    for pid, status in statuses.items():
        record = doc["claims"][pid]
        shown = {p["outcome"] for p in record.get("patches", record.get("cases", []))}
        if status in ("violated", "inconclusive") and record["method"] in ("patches", "half-planes"):
            assert shown - {"holds"}, f"{pid} lists no patch that fails"
    assert "valid certificate" in check_document(doc, "mutant.json")
    # Its failing patches are listed even when the listing goes by digest, and each is checked.
    failing = [p for p in doc["claims"]["P1e"]["patches"] if p["outcome"] != "holds"]
    if failing:
        failing[0]["outcome"] = "holds"
        with pytest.raises(Refused, match=r"P1e: a patch's outcome is 'holds', its round shows "):
            check_document(doc, "mutant.json")


def _lopsided():
    """Algorithm 1 with the view "only SE occupied" staying but its mirror image still moving
    SW: not mirror-invariant, so under one-axis agreement frames matter."""
    paper = paper_table()
    view = parse_view_key("001000")
    return paper._replace(name="lopsided", moves=tuple(STAY if v == view else m for v, m in enumerate(paper.moves)))


@pytest.mark.parametrize("table, agreement, frames", [
    (_lopsided, "one-axis", ["identity", "mirror"]),
    pytest.param(paper_table, "direction-only", ["identity", "mirror", "flip-y", "rotate-180"],
                 marks=pytest.mark.slow),
])
def test_explicit_frames_are_covered_frame_by_frame(table, agreement, frames):
    doc = _certificate(table(), agreement=agreement)
    assert doc["frames"] == frames
    assert "valid certificate" in check_document(doc, "frames.json")
    doc["frames"] = frames[:1]
    with pytest.raises(Refused, match=rf"frames \['identity'\] recorded, the table needs \{frames}"):
        check_document(doc, "frames.json")


def test_the_checker_imports_no_patch_generator_nor_model():
    tree = ast.parse(Path(certificate_check.__file__).read_text())
    imported = {"." * node.level + (node.module or "") for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    imported |= {a.name for node in ast.walk(tree) if isinstance(node, ast.Import) for a in node.names}
    assert {m for m in imported if m.startswith(".")} == {"..errors", "..schemas", "..world.grid", "..world.rules"}


def test_check_certificate_reads_a_file(tmp_path, small):
    path = tmp_path / "small.json"
    path.write_text(json.dumps(small))
    assert check_certificate(path).startswith(f"{path}: valid certificate of 'paper'")


def test_a_table_without_a_witness_certifies_no_lower_bound():
    table = paper_table().with_move("000100", "stay").with_move("001000", "stay")
    doc = _certificate(table)
    assert doc["claims"]["P4"]["lower_bound"] is None
    assert "valid certificate" in check_document(doc, "none.json")
    doc["claims"]["P4"]["lower_bound"] = "n-1"
    with pytest.raises(Refused, match=r"P4: lower bound 'n-1', its witnesses give None"):
        check_document(doc, "none.json")
