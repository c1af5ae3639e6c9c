"""Checkpoints are plain JSON (and numpy without pickle): finished batches round-trip
exactly, damaged files are refused in one line (exit 2), and pickles are never loaded."""

import hashlib
import json
import pickle
import re
from collections import Counter
from pathlib import Path

import numpy
import pytest
from masks import without_timings

import verifier.checking.batches
import verifier.checking.run
from verifier.checking.checkpoint import FORMAT, CheckpointStore
from verifier.checking.run import BatchResult, Checkpoint, RunSpec, Violation, check_batch, property_rows, run
from verifier.cli import main
from verifier.errors import InputError
from verifier.explore import Limits
from verifier.properties.catalog import PROPERTY_IDS
from verifier.world.rules import load_table, paper_table, table_document

PAPER_RULES = table_document(paper_table())["rules"]
#: Breaks L2 and measures epochs at n = 4; breaks P3 (a lasso) with epochs unavailable.
L2_BROKEN, P3_BROKEN = {"001110": "stay"}, {"001000": "stay"}


def broken_table(tmp_path, extra) -> str:
    path = tmp_path / "table.json"
    path.write_text(json.dumps({"name": "broken", "rules": {**PAPER_RULES, **extra}}))
    return str(path)


def spec_of(table) -> RunSpec:
    return RunSpec(table, "ssync", "one-axis", True, True, Limits())


def one_line(exc_info) -> str:
    message = str(exc_info.value)
    assert len(message.splitlines()) == 1 and message.strip() == message, message
    return message


def test_tables_that_print_alike_have_their_own_checkpoints(tmp_path):
    # A table's repr summarises it: the key must tell every move apart.
    first, second = (paper_table().with_move(view, "N", mirror=False, name="mine") for view in ("101000", "100010"))
    assert repr(first) == repr(second) and first != second
    keys = {Checkpoint(tmp_path, spec_of(t), False, PROPERTY_IDS, 100).store.key for t in (first, second)}
    assert len(keys) == 2


# ---------------------------------------------------------------- finished batches

@pytest.mark.parametrize("extra, n", [(L2_BROKEN, 4), (P3_BROKEN, 3)])
def test_a_finished_batch_round_trips_exactly(tmp_path, extra, n):
    spec = spec_of(load_table(broken_table(tmp_path, extra)))
    batch = check_batch(spec, n, spec.model().initial_states(n, False), frozenset(PROPERTY_IDS), False)
    assert batch.found and batch.epochs
    Checkpoint(tmp_path / "c", spec, False, PROPERTY_IDS, 100).save(n, 0, batch)
    back = Checkpoint(tmp_path / "c", spec, False, PROPERTY_IDS, 100).load(n, 0, batch.initial)
    # repr tells a Counter from a dict, a tuple from a list, 1 from "1", and the order of keys.
    assert back == batch and repr(back) == repr(batch)
    assert back.digests.dtype == batch.digests.dtype and (back.digests == batch.digests).all()
    assert all(isinstance(v, Violation) for vs in back.found.values() for v in vs)
    if "distribution" in batch.epochs:
        assert type(back.epochs["distribution"]) is Counter
        assert list(back.epochs["distribution"].items()) == list(batch.epochs["distribution"].items())
        assert all(type(k) is int for k in back.epochs["distribution"])
    else:
        assert "never gather" in back.epochs["unavailable"] and "P3" in back.found
    names = sorted(p.name for p in (tmp_path / "c").iterdir())
    assert len(names) == 2 and all(re.fullmatch(rf"[0-9a-f]{{16}}-n{n}-b0\.{ext}", name)
                                   for name, ext in zip(names, ("json", "npz")))
    # Another run (here: with multiplicity) does not see it.
    assert Checkpoint(tmp_path / "c", spec, True, PROPERTY_IDS, 100).load(n, 0) is None


def test_a_batch_that_would_not_round_trip_is_not_saved(tmp_path):
    spec = spec_of(paper_table())
    bad = BatchResult(1, 1, 0, {"P1": [Violation("P1", 1, "k", "d", {"vertex": (0, 0)})]}, None)
    with pytest.raises(verifier.checking.run.InternalError):
        Checkpoint(tmp_path, spec, False, PROPERTY_IDS, 100).save(1, 0, bad)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("damage, expected", [
    (lambda doc: doc.pop("found"), "$.doc: 'found' is a required property"),
    (lambda doc: doc.update(states="7"), "$.doc.states: '7' is not of type 'integer'"),
    (lambda doc: doc["epochs"].update(distribution=[["1", 2]]), "$.doc.epochs.distribution[0][0]: '1' is not"),
    (lambda doc: doc["found"]["L2"][0].pop("trace"), "$.doc.found.L2[0]: 'trace' is a required"),
    (lambda doc: doc.update(initial=3), "initial configurations"),
])
def test_a_record_that_is_not_a_batch_is_refused(tmp_path, damage, expected):
    spec = spec_of(load_table(broken_table(tmp_path, L2_BROKEN)))
    batch = check_batch(spec, 4, spec.model().initial_states(4, False), frozenset(PROPERTY_IDS), False)
    checkpoint = Checkpoint(tmp_path / "c", spec, False, PROPERTY_IDS, 100)
    checkpoint.save(4, 0, batch)
    doc, _ = checkpoint.store.load("n4-b0")
    damage(doc)
    checkpoint.store.save("n4-b0", doc)
    with pytest.raises(InputError) as exc:
        checkpoint.load(4, 0, batch.initial)
    message = one_line(exc)
    assert expected in message and checkpoint.store.json_path("n4-b0").name in message


# ---------------------------------------------------------------- the store

def test_the_store_round_trips_documents_and_arrays(tmp_path):
    store = CheckpointStore(tmp_path / "new" / "folder", "a run")
    assert store.load("x") is None
    arrays = {"sizes": numpy.arange(5, dtype=numpy.int64), "flags": numpy.array([[True, False]])}
    store.save("x", {"a": [1, 2.5, None, "é"]}, arrays)
    store.save("y", {"b": {}})
    doc, back = store.load("x")
    assert doc == {"a": [1, 2.5, None, "é"]} and list(back) == ["sizes", "flags"]
    assert all(numpy.array_equal(back[k], arrays[k]) and back[k].dtype == arrays[k].dtype for k in arrays)
    assert store.load("y") == ({"b": {}}, {})
    record = json.loads(store.json_path("x").read_text())
    assert record["format"] == FORMAT and record["key"] == hashlib.sha256(b"a run").hexdigest()
    assert sorted(p.name for p in store.directory.iterdir()) == \
        sorted([store.json_path("x").name, store.npz_path("x").name, store.json_path("y").name])
    with pytest.raises(TypeError):
        store.save("z", {}, {"objects": numpy.array([{}, None], dtype=object)})
    assert store.load("z") is None


def _edit_record(path: Path, change):
    record = json.loads(path.read_text())
    change(record)
    path.write_text(json.dumps(record))


def _object_npz(store, name):
    # What a hostile folder could hold: numpy.savez pickles object arrays; the JSON lists its hash.
    npz = store.npz_path(name)
    numpy.savez(npz, sizes=numpy.array([{"x": 1}, None], dtype=object))
    digest = hashlib.sha256(npz.read_bytes()).hexdigest()
    _edit_record(store.json_path(name), lambda r: r["arrays"].update(sha256=digest))


def _foreign(store, name):
    # Another run's record under this run's file name.
    other = CheckpointStore(store.directory, "another run")
    other.save(name, {"states": 3})
    other.json_path(name).replace(store.json_path(name))


CORRUPTIONS = {
    "not JSON": (lambda s, n: s.json_path(n).write_text("this is not JSON {"), "not a JSON document"),
    "truncated": (lambda s, n: s.json_path(n).write_bytes(s.json_path(n).read_bytes()[:40]), "not a JSON document"),
    "empty": (lambda s, n: s.json_path(n).write_bytes(b""), "not a JSON document"),
    "not UTF-8": (lambda s, n: s.json_path(n).write_bytes(b'{"format": "\xff\xfe"}'), "not a JSON document"),
    "a list": (lambda s, n: s.json_path(n).write_text("[1, 2]"), "no format tag"),
    "a repeated key": (lambda s, n: s.json_path(n).write_text(s.json_path(n).read_text().replace(
        '"doc":', '"doc":{},"doc":', 1)), "duplicate key 'doc'"),
    "foreign key": (lambda s, n: _foreign(s, n), "written for another run"),
    "wrong format": (lambda s, n: _edit_record(s.json_path(n), lambda r: r.update(format="verifier-checkpoint/0")),
                     "expected 'verifier-checkpoint/1'"),
    "missing doc": (lambda s, n: _edit_record(s.json_path(n), lambda r: r.pop("doc")), "$: 'doc' is a required"),
    "another name": (lambda s, n: _edit_record(s.json_path(n), lambda r: r.update(name="n1-b0")), "holds record"),
    "npz missing": (lambda s, n: s.npz_path(n).unlink(), "cannot be read"),
    "npz altered": (lambda s, n: s.npz_path(n).write_bytes(s.npz_path(n).read_bytes()[:-10]), "sha256 differs"),
    "npz of objects": (_object_npz, "numpy refuses it"),
}


@pytest.mark.parametrize("corruption", CORRUPTIONS)
def test_a_damaged_record_is_refused_in_one_line(tmp_path, corruption):
    damage, expected = CORRUPTIONS[corruption]
    store = CheckpointStore(tmp_path, "this run")
    store.save("n4-b0", {"states": 3}, {"sizes": numpy.arange(3)})
    damage(store, "n4-b0")
    with pytest.raises(InputError) as exc:
        store.load("n4-b0")
    message = one_line(exc)
    assert expected in message and f"{store.key[:16]}-n4-b0." in message, message


class _Bomb:
    """Unpickling this creates ``marker``: proof that a pickle was loaded."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return Path.touch, (Path(self.marker),)


def test_pickles_in_the_folder_are_never_loaded(tmp_path, monkeypatch):
    table, ckpt, marker = load_table(broken_table(tmp_path, L2_BROKEN)), tmp_path / "ckpt", tmp_path / "marker"
    first = run(table, max_robots=4, batch_size=5, checkpoint=ckpt)
    saved = sorted(ckpt.glob("*.json"))
    assert len(saved) > 4
    # An older version's files, under the names it gave them: they must be ignored, not loaded.
    for path in saved:
        path.with_suffix(".pickle").write_bytes(pickle.dumps(_Bomb(marker), protocol=4))
        path.unlink()
    pickle.loads(pickle.dumps(_Bomb(tmp_path / "works")))
    assert (tmp_path / "works").exists()

    def refuse(*args, **kwargs):
        raise AssertionError("pickle was called")

    for name in ("load", "loads", "Unpickler"):
        monkeypatch.setattr(pickle, name, refuse)
    again = run(table, max_robots=4, batch_size=5, checkpoint=ckpt)
    assert not marker.exists()
    assert property_rows(again) == property_rows(first)
    strip = lambda per_n: [{k: v for k, v in row.items() if k != "seconds"} for row in per_n]
    assert strip(again.per_n) == strip(first.per_n)
    assert sorted(ckpt.glob("*.json")) == saved
    for source in Path(verifier.checking.run.__file__).parent.glob("*.py"):
        text = source.read_text()
        assert not re.search(r"^\s*(import|from)\s+(c?pickle|dill|shelve|marshal)\b", text, re.M)


# ---------------------------------------------------------------- the CLI

def _without_timings(path: Path) -> str:
    return without_timings(path.read_text())


@pytest.mark.parametrize("batching", [["--batch-size", "20"], ["--engine", "python", "--batch-size", "20"], []],
                         ids=["compiled-batches", "python-batches", "compiled-one-graph"])
@pytest.mark.parametrize("extra", [None, L2_BROKEN, P3_BROKEN])
def test_a_rerun_from_the_checkpoint_gives_the_same_summary(tmp_path, capsys, monkeypatch, extra, batching):
    table = "paper" if extra is None else broken_table(tmp_path, extra)
    args = ["--max-robots", "4", "--algorithm", table, *batching, "--jobs", "1", "--quiet",
            "--checkpoint", str(tmp_path / "ckpt")]
    code = main(args + ["--report-dir", str(tmp_path / "first")])
    assert code == (0 if extra is None else 1)
    saved = len(list((tmp_path / "ckpt").glob("*-n4-b*.json")))
    assert saved == 1 if not batching else saved > 1

    def explore_again(*args, **kwargs):
        raise AssertionError("a saved batch was explored again")

    monkeypatch.setattr(verifier.checking.batches, "check_batch", explore_again)
    assert main(args + ["--report-dir", str(tmp_path / "again")]) == code
    first, again = tmp_path / "first", tmp_path / "again"
    assert _without_timings(first / "summary.json") == _without_timings(again / "summary.json")
    names = sorted(p.name for p in (first / "traces").iterdir())
    assert names == sorted(p.name for p in (again / "traces").iterdir())
    for name in names:
        assert _without_timings(first / "traces" / name) == _without_timings(again / "traces" / name)
    assert capsys.readouterr().err == ""


def test_a_corrupt_checkpoint_exits_2_in_one_line(tmp_path, capsys):
    args = ["--max-robots", "4", "--batch-size", "20", "--jobs", "1", "--quiet",
            "--checkpoint", str(tmp_path / "ckpt"), "--report-dir", str(tmp_path / "r")]
    assert main(args) == 0
    victim = sorted((tmp_path / "ckpt").glob("*-n3-b0.json"))[0]
    victim.write_bytes(victim.read_bytes()[: victim.stat().st_size // 2])
    capsys.readouterr()
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: checkpoint ") and victim.name in err[0]
