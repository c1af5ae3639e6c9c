"""Report folders (verifier.reports.folder, issue #27): verify deletes or overwrites no file it
did not write. Files are staged and moved into place; .verifier-manifest.json lists what each
command wrote, and only this command's files from last time that it did not write again are
removed."""

import json
import os
from pathlib import Path

import pytest

import verifier
import verifier.reports.summary
from verifier.cli import main
from verifier.errors import InputError
from verifier.reports.folder import (
    FORMAT,
    MANIFEST,
    STAGING,
    ReportFolder,
    check_relative,
    manifest_bytes,
    merged_manifest,
    read_manifest,
    stale_files,
)

EXAMPLES = Path(__file__).parent.parent / "examples"
SE_STAYS = str(EXAMPLES / "se-stays.json")  # P3 and L2 violated at n = 2
WITNESS = ["traces/witness-n3.animated.svg", "traces/witness-n3.json", "traces/witness-n3.svg",
           "traces/witness-n3.txt"]
PLOTS = ["epochs-distribution.png", "epochs-distribution.svg", "epochs.png", "epochs.svg"]
#: What ``verify --max-robots 3`` (the paper's table, which holds) writes.
PAPER_FILES = sorted(PLOTS + ["index.html", "summary.json", "summary.md"] + WITNESS)


def _tree(root: Path) -> dict:
    """Every entry under ``root``: a file's bytes, a symlink's target, or a folder."""
    entries = {}
    for here, dirs, files in os.walk(root):
        for name in dirs + files:
            path = Path(here) / name
            rel = path.relative_to(root).as_posix()
            if path.is_symlink():
                entries[rel] = ("symlink", os.readlink(path))
            elif path.is_dir():
                entries[rel] = ("folder",)
            else:
                entries[rel] = ("file", path.read_bytes())
    return entries


def _check(folder, *extra, table="paper", n="3"):
    return main(["--max-robots", n, "--algorithm", table, "--report-dir", str(folder), "--quiet", *extra])


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "Traceback" not in err[0]
    return err[0]


def _ours(folder: Path, writer: str = "check") -> list[str]:
    return sorted(rel for rel, who in read_manifest(folder).items() if who == writer)


def _no_staging(folder: Path) -> bool:
    return not [p for p in folder.iterdir() if p.name.startswith(STAGING)]


@pytest.fixture
def user_folder(tmp_path):
    """A folder of the user's files of every shape, some named as verify names its own."""
    outside = tmp_path / "outside.txt"
    outside.write_text("not in the report folder\n")
    folder = tmp_path / "D"
    (folder / "traces").mkdir(parents=True)
    (folder / "sub").mkdir()
    for rel in ("my-notes.txt", "P9-n1.json", "epochs.png", "summary.json", ".hidden", "sub/kept.txt",
                "traces/my-notes.txt", "traces/P9-n1.json", "traces/P3-n2.json"):
        (folder / rel).write_text(f"the user's {rel}\n")
    (folder / "link").symlink_to(outside)
    (folder / "traces" / "link.json").symlink_to(outside)
    return folder


# ---------------------------------------------------------------- folders without a manifest

def test_a_folder_of_the_users_files_is_refused_and_untouched(user_folder, capsys):
    before = _tree(user_folder)
    assert _check(user_folder) == 2
    line = _one_line(capsys)
    assert str(user_folder) in line and "--force" in line
    assert _tree(user_folder) == before


@pytest.mark.parametrize("shape", ["my-notes.txt", "traces/P9-n1.json", "summary.json", ".hidden", "sub/",
                                   "link", "traces/"])
def test_any_one_entry_makes_a_folder_the_users(shape, tmp_path, capsys):
    folder = tmp_path / "D"
    folder.mkdir()
    if shape == "link":
        (folder / "link").symlink_to(tmp_path)
    elif shape.endswith("/"):
        (folder / shape).mkdir()
    else:
        (folder / shape).parent.mkdir(exist_ok=True)
        (folder / shape).write_text("mine")
    before = _tree(folder)
    for argv in (["--max-robots", "2"], ["prove"], ["synthesize", "--family", "no-up", "--max-robots", "2"]):
        assert main([*argv, "--report-dir", str(folder)]) == 2
        assert str(folder) in _one_line(capsys)
    assert _tree(folder) == before


def test_force_writes_ours_over_same_names_and_keeps_every_other_file(user_folder, tmp_path):
    before = _tree(user_folder)
    assert _check(user_folder, "--force") == 0
    after = _tree(user_folder)
    assert _ours(user_folder) == PAPER_FILES
    # Only our own names changed; the symlinks still point where they did, their target unread.
    assert {rel for rel in before if after[rel] != before[rel]} == {"summary.json", "epochs.png"}
    assert (tmp_path / "outside.txt").read_text() == "not in the report folder\n"
    # The user's files stay the user's: reruns that remove stale files keep them.
    assert _check(user_folder, n="2") == 0
    assert "traces/witness-n2.json" in _ours(user_folder) and not (user_folder / WITNESS[1]).exists()
    assert _check(user_folder) == 0
    final = _tree(user_folder)
    users = [rel for rel in before if rel not in PAPER_FILES]
    assert {rel: final[rel] for rel in users} == {rel: before[rel] for rel in users}
    assert _ours(user_folder) == PAPER_FILES


def test_an_empty_folder_and_a_missing_one_are_ours(tmp_path):
    (tmp_path / "empty").mkdir()
    assert _check(tmp_path / "empty") == 0
    assert _check(tmp_path / "new" / "deeper") == 0
    assert _ours(tmp_path / "empty") == _ours(tmp_path / "new" / "deeper") == PAPER_FILES


# ---------------------------------------------------------------- folders we wrote

def test_a_rerun_removes_its_stale_traces_and_nothing_else(tmp_path):
    folder = tmp_path / "D"
    assert _check(folder, table=SE_STAYS) == 1
    violated = [rel for rel in _ours(folder) if rel.startswith(("traces/P3-n2.", "traces/L2-n2."))]
    assert len(violated) == 8
    # Files the user adds to our folder, named as ours are, are the user's.
    for rel in ("traces/P1-n2.json", "traces/notes.txt", "epochs-old.png"):
        (folder / rel).write_text("mine")
    assert _check(folder) == 0
    assert not any((folder / rel).exists() for rel in violated)
    assert all((folder / rel).read_text() == "mine"
               for rel in ("traces/P1-n2.json", "traces/notes.txt", "epochs-old.png"))
    assert sorted(p.name for p in (folder / "traces").iterdir()) == \
        ["P1-n2.json", "notes.txt"] + [Path(rel).name for rel in WITNESS]
    assert _ours(folder) == PAPER_FILES


def test_the_same_run_writes_the_same_manifest(tmp_path):
    for name in ("a", "b"):
        assert _check(tmp_path / name, table=SE_STAYS) == 1
    data = (tmp_path / "a" / MANIFEST).read_bytes()
    assert data == (tmp_path / "b" / MANIFEST).read_bytes()
    doc = json.loads(data)
    assert list(doc) == ["files", "format"] and doc["format"] == FORMAT
    assert list(doc["files"]) == sorted(doc["files"])


def test_a_file_of_the_users_where_we_would_write_is_refused_without_force(tmp_path, capsys):
    folder = tmp_path / "D"
    assert _check(folder) == 0
    (folder / "traces" / "P3-n2.json").write_text("mine")  # se-stays writes this trace
    before = _tree(folder)
    assert _check(folder, table=SE_STAYS) == 2
    assert "P3-n2.json" in _one_line(capsys)
    assert _tree(folder) == before and _no_staging(folder)
    assert _check(folder, "--force", table=SE_STAYS) == 1
    assert (folder / "traces" / "P3-n2.json").read_text() != "mine"
    assert "traces/P3-n2.json" in _ours(folder)


def test_a_stale_file_the_user_replaced_by_a_symlink_is_not_followed(tmp_path):
    folder, outside = tmp_path / "D", tmp_path / "outside.json"
    outside.write_text("keep")
    assert _check(folder, table=SE_STAYS) == 1
    (folder / "traces" / "P3-n2.json").unlink()
    (folder / "traces" / "P3-n2.json").symlink_to(outside)
    assert _check(folder) == 0
    assert (folder / "traces" / "P3-n2.json").is_symlink() and outside.read_text() == "keep"
    assert "traces/P3-n2.json" not in read_manifest(folder)


def test_check_and_prove_share_a_folder(tmp_path):
    folder = tmp_path / "reports"
    assert _check(folder, table=SE_STAYS) == 1
    verifier.prove("paper", agreement="direction-only").write_reports(folder)
    proved = _ours(folder, "prove")
    assert "prove.json" in proved and any(rel.startswith("prove/P1e-n") for rel in proved)
    proof_files = {rel: (folder / rel).read_bytes() for rel in proved}
    assert _check(folder) == 0
    assert {rel: (folder / rel).read_bytes() for rel in proved} == proof_files
    assert _ours(folder) == PAPER_FILES and _ours(folder, "prove") == proved
    check_files = {rel: (folder / rel).read_bytes() for rel in PAPER_FILES}
    assert main(["prove", "--report-dir", str(folder)]) == 0  # no counterexample: its traces go
    assert _ours(folder, "prove") == ["prove.html", "prove.json"]
    assert not [rel for rel in proved if rel not in ("prove.html", "prove.json") and (folder / rel).exists()]
    assert {rel: (folder / rel).read_bytes() for rel in PAPER_FILES} == check_files


# ---------------------------------------------------------------- bad manifests and names

@pytest.mark.parametrize("entry", ["../x", "/tmp/x", "traces/../../x", "./summary.json", "traces//x", "",
                                   MANIFEST])
def test_a_manifest_naming_a_path_outside_the_folder_is_refused_and_nothing_is_deleted(entry, tmp_path, capsys):
    folder = tmp_path / "D"
    assert _check(folder) == 0
    (tmp_path / "x").write_text("outside")
    manifest = json.loads((folder / MANIFEST).read_text())
    manifest["files"][entry] = "check"
    (folder / MANIFEST).write_text(json.dumps(manifest))
    before = _tree(folder)
    assert _check(folder) == 2
    assert MANIFEST in _one_line(capsys)
    assert _tree(folder) == before and (tmp_path / "x").read_text() == "outside"


@pytest.mark.parametrize("text", ["{", "[]", '{"files": {}}', '{"format": "verifier-manifest/2", "files": {}}',
                                  '{"format": "verifier-manifest/1", "files": []}',
                                  '{"format": "verifier-manifest/1", "files": {"a": 3}}', "\xff"])
def test_a_manifest_that_is_not_one_is_a_one_line_error(text, tmp_path, capsys):
    folder = tmp_path / "D"
    folder.mkdir()
    (folder / MANIFEST).write_bytes(text.encode("latin-1"))
    assert _check(folder) == 2 and MANIFEST in _one_line(capsys)
    assert _check(folder, "--force") == 2 and MANIFEST in _one_line(capsys)
    assert sorted(p.name for p in folder.iterdir()) == [MANIFEST]


def test_a_symlinked_folder_inside_is_not_written_through(tmp_path, capsys):
    folder, elsewhere = tmp_path / "D", tmp_path / "elsewhere"
    elsewhere.mkdir()
    folder.mkdir()
    (folder / "traces").symlink_to(elsewhere)
    assert _check(folder, "--force") == 2
    assert "traces" in _one_line(capsys)
    assert list(elsewhere.iterdir()) == [] and _no_staging(folder)


@pytest.mark.parametrize("name", ["", " ", "\t"])
@pytest.mark.parametrize("command", [["--max-robots", "2"], ["prove"],
                                     ["synthesize", "--family", "no-up", "--max-robots", "2"]])
def test_an_empty_report_dir_is_exit_2(name, command, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main([*command, "--report-dir", name]) == 2
    assert "--report-dir" in _one_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_a_file_as_the_report_dir_is_exit_2(tmp_path, capsys):
    path = tmp_path / "summary.json"
    path.write_text("mine")
    assert _check(path) == 2 and str(path) in _one_line(capsys)
    assert path.read_text() == "mine"


# ---------------------------------------------------------------- the API and failures

def test_the_api_refuses_as_the_command_does(user_folder):
    result = verifier.check("paper", max_robots=3)
    before = _tree(user_folder)
    with pytest.raises(InputError, match="--force"):
        result.write_reports(user_folder)
    with pytest.raises(InputError, match="empty"):
        result.write_reports("  ")
    assert _tree(user_folder) == before
    doc = result.write_reports(user_folder, force=True)
    assert json.loads((user_folder / "summary.json").read_text()) == doc
    assert _ours(user_folder) == PAPER_FILES and _no_staging(user_folder)
    after = _tree(user_folder)
    assert {rel: e for rel, e in before.items() if rel not in PAPER_FILES} == \
        {rel: e for rel, e in after.items() if rel in before and rel not in PAPER_FILES}


@pytest.mark.parametrize("writer", ["markdown", "epoch_plots"])
def test_a_writer_that_fails_leaves_the_folder_as_it_was(writer, tmp_path, monkeypatch):
    folder = tmp_path / "D"
    assert _check(folder, table=SE_STAYS) == 1
    before = _tree(folder)

    def fail(*args, **kwargs):
        raise RuntimeError("disk on fire")
    monkeypatch.setattr(*(("verifier.reports.summary.markdown", fail) if writer == "markdown"
                          else ("verifier.reports.plots.epoch_plots", fail)))
    with pytest.raises(RuntimeError, match="disk on fire"):
        verifier.check("paper", max_robots=3).write_reports(folder)
    assert _tree(folder) == before and _no_staging(folder)
    with pytest.raises(RuntimeError):
        verifier.check("paper", max_robots=3).write_reports(tmp_path / "fresh")
    assert list((tmp_path / "fresh").iterdir()) == []


def test_the_staging_folder_goes_after_every_command(tmp_path):
    pytest.importorskip("pysat")
    folder = tmp_path / "reports"
    assert _check(folder, table=SE_STAYS) == 1
    assert main(["prove", "--report-dir", str(folder)]) == 0
    assert main(["synthesize", "--family", "no-up", "--max-robots", "2", "--report-dir", str(folder)]) == 0
    assert _no_staging(folder)
    assert {who for who in read_manifest(folder).values()} == {"check", "prove", "synthesize"}
    assert all((folder / rel).is_file() for rel in read_manifest(folder))


# ---------------------------------------------------------------- the rules as functions

def test_the_manifest_rules():
    old = {"summary.json": "check", "traces/P3-n2.json": "check", "prove.json": "prove"}
    assert stale_files(old, "check", ["summary.json"]) == ["traces/P3-n2.json"]
    assert stale_files(old, "prove", []) == ["prove.json"]
    assert merged_manifest(old, "check", ["summary.json", "traces/witness-n3.json"]) == \
        {"summary.json": "check", "traces/witness-n3.json": "check", "prove.json": "prove"}
    assert manifest_bytes({"b": "check", "a": "prove"}) == manifest_bytes({"a": "prove", "b": "check"})
    assert check_relative("traces/P3-n2.json") == "traces/P3-n2.json"
    for bad in ("../x", "/x", "a/../b", "a/./b", "a/", "", "a\0b", MANIFEST, 3):
        with pytest.raises(ValueError):
            check_relative(bad)


def test_a_folder_with_only_an_old_staging_folder_counts_as_empty(tmp_path):
    """A run killed with SIGKILL while moving its files in leaves its staging folder: it is not
    the user's, and the next run may write there (without deleting it)."""
    folder = tmp_path / "D"
    (folder / f"{STAGING}left").mkdir(parents=True)
    assert ReportFolder(folder, "check").check() == {}
    assert _check(folder) == 0
    assert (folder / f"{STAGING}left").is_dir()
