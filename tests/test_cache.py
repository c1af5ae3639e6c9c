"""The result cache (:mod:`verifier.cache`): where it lives, that a damaged or misplaced
entry is never used, and that the epoch plots and the "every n" statuses it gives back are
what computing them gives."""

import json
from pathlib import Path

import pytest

import verifier.cache as cache
from verifier.checking.run import run
from verifier.reports import plots
from verifier.studies.locality import every_n_facts, facts_of, prove
from verifier.world.grid import STAY, parse_view_key
from verifier.world.rules import RuleTable, paper_table


def every_n(table, scheduler, agreement, multiplicity):
    """The statuses half of what verify's report says for every n."""
    return every_n_facts(table, scheduler, agreement, multiplicity)[0]

PAPER = paper_table()


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """An empty cache folder of this test, and no statuses remembered in-process."""
    where = tmp_path / "cache"
    monkeypatch.setenv("VERIFIER_CACHE_DIR", str(where))
    facts_of.cache_clear()
    yield where
    facts_of.cache_clear()


def _entries(folder: Path, kind: str) -> list[Path]:
    return sorted(folder.glob(f"{kind}-*.json"))


# ---------------------------------------------------------------- the store

def test_cache_folder_from_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.setenv("VERIFIER_CACHE_DIR", "")
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/ignored")
    assert cache.cache_dir() == tmp_path / "home" / ".cache" / "verifier"
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache.cache_dir() == tmp_path / "xdg" / "verifier"
    monkeypatch.setenv("VERIFIER_CACHE_DIR", str(tmp_path / "own"))
    assert cache.cache_dir() == tmp_path / "own"


def test_an_entry_is_read_back_only_under_its_own_key_and_intact(folder):
    k = cache.key("demo", {"n": 1})
    assert k != cache.key("demo", {"n": 2}) and k != cache.key("other", {"n": 1})
    assert cache.load("demo", k) is None and not folder.exists()
    cache.store("demo", k, {"answer": [1, 2]})
    assert cache.load("demo", k) == {"answer": [1, 2]}
    assert [p.name for p in folder.iterdir()] == [f"demo-{k}.json"]  # no temporary file left
    entry = folder / f"demo-{k}.json"
    good = entry.read_bytes()
    # Copied under another key: not the value of that key.
    other = cache.key("demo", {"n": 2})
    (folder / f"demo-{other}.json").write_bytes(good)
    assert cache.load("demo", other) is None
    # The value changed but not its digest; cut short; not JSON at all.
    for damaged in (good.replace(b"[1,2]", b"[1,3]"), good[:-5], b"\0" * 10):
        entry.write_bytes(damaged)
        assert cache.load("demo", k) is None


def test_a_folder_that_cannot_be_written_means_no_caching(tmp_path, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("mine")
    monkeypatch.setenv("VERIFIER_CACHE_DIR", str(blocker / "cache"))
    k = cache.key("demo", 1)
    cache.store("demo", k, [1])
    assert cache.load("demo", k) is None
    assert blocker.read_text() == "mine" and [p.name for p in tmp_path.iterdir()] == ["a-file"]


# ---------------------------------------------------------------- the epoch plots

def _plot_bytes(directory: Path, names) -> dict[str, bytes]:
    return {name: (directory / name).read_bytes() for name in names}


def test_cached_plots_are_the_bytes_drawing_gives(folder, tmp_path, monkeypatch):
    result = run(PAPER, max_robots=4)
    drawn = tmp_path / "drawn"
    drawn.mkdir()
    names = plots.draw_figures(plots.figures_of(result), drawn)
    first, second = tmp_path / "first", tmp_path / "second"
    first.mkdir()
    second.mkdir()
    assert plots.epoch_plots(result, first) == names  # drawn and stored
    assert len(_entries(folder, "plots")) == 1

    def no_drawing(*args):
        raise AssertionError("drawn again")
    monkeypatch.setattr(plots, "draw_figures", no_drawing)
    assert plots.epoch_plots(result, second) == names  # from the cache
    assert _plot_bytes(first, names) == _plot_bytes(second, names) == _plot_bytes(drawn, names)


def test_other_data_other_plots(folder, tmp_path):
    for n in (3, 4):
        out = tmp_path / str(n)
        out.mkdir()
        plots.epoch_plots(run(PAPER, max_robots=n), out)
    assert len(_entries(folder, "plots")) == 2
    assert (tmp_path / "3" / "epochs.svg").read_bytes() != (tmp_path / "4" / "epochs.svg").read_bytes()


def test_a_damaged_plot_entry_is_drawn_again(folder, tmp_path):
    result = run(PAPER, max_robots=3)
    good = tmp_path / "good"
    good.mkdir()
    names = plots.epoch_plots(result, good)
    [entry] = _entries(folder, "plots")
    doc = json.loads(entry.read_text())
    data = doc["value"][0][1]
    doc["value"][0][1] = data[:100] + ("A" if data[100] != "A" else "B") + data[101:]  # one byte of a PNG
    entry.write_text(json.dumps(doc))
    again = tmp_path / "again"
    again.mkdir()
    assert plots.epoch_plots(result, again) == names
    assert _plot_bytes(again, names) == _plot_bytes(good, names)
    assert cache.load("plots", entry.name[len("plots-"):-len(".json")]) is not None  # stored afresh


def test_a_matplotlibrc_does_not_change_the_plots(folder, tmp_path, monkeypatch):
    result = run(PAPER, max_robots=3)
    plain, styled = tmp_path / "plain", tmp_path / "styled"
    plain.mkdir()
    styled.mkdir()
    names = plots.draw_figures(plots.figures_of(result), plain)
    import matplotlib
    monkeypatch.setitem(matplotlib.rcParams, "lines.linewidth", 4.0)
    monkeypatch.setitem(matplotlib.rcParams, "axes.facecolor", "yellow")
    plots.draw_figures(plots.figures_of(result), styled)
    assert _plot_bytes(plain, names) == _plot_bytes(styled, names)


# ---------------------------------------------------------------- the "every n" column

#: The paper's table with one view changed (only SE occupied: stay, not SE), so a robot on top
#: with one neighbour south-east deadlocks.
ONE_VIEW_OFF = RuleTable(PAPER.name, tuple(STAY if v == parse_view_key("001000") else m
                                           for v, m in enumerate(PAPER.moves)))


def _fresh(table) -> dict[str, str]:
    return {pid: v.status for pid, v in prove(table).items()}


def test_every_n_is_cached_per_table_and_a_changed_view_has_its_own_entry(folder):
    assert ONE_VIEW_OFF.moves != PAPER.moves
    paper = every_n(PAPER, "ssync", "one-axis", False)
    assert len(_entries(folder, "every-n")) == 1
    facts_of.cache_clear()
    assert every_n(PAPER, "ssync", "one-axis", False) == paper == _fresh(PAPER)  # from the cache
    assert len(_entries(folder, "every-n")) == 1
    off = every_n(ONE_VIEW_OFF, "ssync", "one-axis", False)
    assert len(_entries(folder, "every-n")) == 2
    assert off == _fresh(ONE_VIEW_OFF) != paper
    every_n(PAPER, "fsync", "one-axis", False)
    every_n(PAPER, "ssync", "one-axis", True)
    assert len(_entries(folder, "every-n")) == 4


def test_a_tampered_every_n_entry_is_computed_again(folder):
    paper = every_n(PAPER, "ssync", "one-axis", False)
    [entry] = _entries(folder, "every-n")
    entry.write_text(entry.read_text().replace('["L2","proven"]', '["L2","violated"]'))
    facts_of.cache_clear()
    assert every_n(PAPER, "ssync", "one-axis", False) == paper
    assert cache.load("every-n", entry.name[len("every-n-"):-len(".json")]) == {
        "statuses": [list(p) for p in paper.items()], "epochs": ["n-1", "2(n-1)"]}


def test_an_entry_of_other_code_is_not_read(folder, monkeypatch):
    every_n(PAPER, "ssync", "one-axis", False)
    [entry] = _entries(folder, "every-n")
    cache.source_digest()
    monkeypatch.setattr(cache, "source_digest", lambda: "0" * 64)  # as if a file of the package changed
    facts_of.cache_clear()
    every_n(PAPER, "ssync", "one-axis", False)
    assert len(_entries(folder, "every-n")) == 2


def test_the_source_digest_changes_with_any_module(tmp_path):
    (tmp_path / "engine").mkdir()
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "engine" / "b.py").write_text("y = 2\n")
    (tmp_path / "notes.txt").write_text("not code")
    before = cache.tree_digest(tmp_path)
    (tmp_path / "notes.txt").write_text("still not code")
    assert cache.tree_digest(tmp_path) == before
    (tmp_path / "engine" / "b.py").write_text("y = 3\n")
    changed = cache.tree_digest(tmp_path)
    (tmp_path / "engine" / "b.py").rename(tmp_path / "engine" / "c.py")
    assert len({before, changed, cache.tree_digest(tmp_path)}) == 3
    assert cache.source_digest() == cache.tree_digest(Path(cache.__file__).parent)


def _mutant_sample(step: int):
    from verifier.studies.mutants import single_view_mutants
    return [m.table for m in single_view_mutants(PAPER)][::step]


@pytest.mark.parametrize("step", [pytest.param(1, marks=pytest.mark.slow), 11])
def test_the_cache_never_changes_a_verdict_over_the_mutants(folder, step):
    # Soundness of "proven" through the cache: for each mutant (every 11th by default, all
    # with -m slow), the every-n column computed with an empty cache and then read back from
    # it are the statuses of the cutoff arguments themselves, which tests/test_prove.py
    # checks against the bounded search.
    tables = _mutant_sample(step)
    assert len(tables) >= 16
    for table in tables:
        fresh = _fresh(table)
        assert every_n(table, "ssync", "one-axis", False) == fresh, table.name  # computed, stored
        facts_of.cache_clear()
        assert every_n(table, "ssync", "one-axis", False) == fresh, table.name  # read from the folder
    assert len(_entries(folder, "every-n")) == len(tables)
    assert any(set(_fresh(t).values()) >= {"proven", "violated"} for t in tables)
