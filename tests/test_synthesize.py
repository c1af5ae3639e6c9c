"""Families and synthesis: the counterexample-guided search must find exactly the
working tables that checking every table of the family finds (brute force)."""

import itertools
import json

import pytest

from verifier.errors import InputError
from verifier.studies.synthesize import CheckSettings, brute_force, synthesize, views_read
from verifier.world.families import family_of, resolve_family
from verifier.world.grid import MOVE_NAMES, frame_view, parse_view_key
from verifier.world.rules import paper_table

pytest.importorskip("pysat")

PAPER = paper_table()


def _family(free, mirror=True, name="small"):
    return family_of({"name": name, "base": "paper", "mirror": mirror, "free": free}, name)


#: A few views that occur in small swarms, each with a handful of moves (mirror-tied):
#: 3 * 3 * 4 * 2 * 3 = 216 tables.
SMALL = {"001000": ["SE", "S", "stay"], "000100": ["S", "stay", "SW"], "001100": ["S", "SE", "stay", "SW"],
         "010100": ["stay", "S"], "011000": ["SE", "stay", "S"]}
#: Untied, two-axis agreement: 2 * 3 * 2 * 3 = 36 tables, not all mirror-invariant.
UNTIED = {"001000": ["SE", "S"], "000010": ["SW", "S", "stay"], "000100": ["S", "stay"],
          "011000": ["SE", "stay", "S"]}


def _expand(family, synthesis):
    """Every full table the synthesized classes stand for, as option tuples."""
    out = set()
    for w in synthesis.working:
        ranges = [[p] if c in w.relevant else range(len(family.choices[c].options))
                  for c, p in enumerate(w.picks)]
        out.update(itertools.product(*ranges))
    return out


@pytest.mark.parametrize("free, mirror, settings", [
    (SMALL, True, CheckSettings(max_robots=4)),
    (SMALL, True, CheckSettings(max_robots=5, properties=("P1", "P2", "P3", "L2"))),
    (SMALL, True, CheckSettings(max_robots=4, scheduler="fsync")),
    (UNTIED, False, CheckSettings(max_robots=4, agreement="two-axis")),
    (UNTIED, False, CheckSettings(max_robots=4, multiplicity=True)),
    (SMALL, True, CheckSettings(max_robots=3, scheduler="async")),
    (SMALL, True, CheckSettings(max_robots=4, engine="python")),
])
def test_synthesis_finds_exactly_the_tables_brute_force_finds(free, mirror, settings):
    family = _family(free, mirror)
    expected = {tuple(picks) for picks, _ in brute_force(family, settings)}
    found = synthesize(family, settings)
    assert found.status == "complete"
    got = _expand(family, found)
    assert got == expected
    # The classes are disjoint: their sizes add up to the number of working tables.
    assert sum(w.count(family) for w in found.working) == len(expected)
    # The search learned from counterexamples instead of checking every table.
    assert found.checked < family.size


def test_the_paper_table_is_in_no_up():
    family = resolve_family("no-up")
    picks = [c.options.index(PAPER.moves[c.view]) for c in family.choices]
    assert family.table(picks).moves == PAPER.moves
    # 15 non-empty views are their own mirror image (S or stay), 48 form 24 pairs (4 moves).
    assert len(family.choices) == 39 and family.size == 2 ** 15 * 4 ** 24


def test_a_counterexample_depends_only_on_the_views_its_replay_reads():
    from verifier.checking.run import run
    broken = family_of({"base": "paper", "free": {"001000": ["stay"]}}, "b").table([0])
    result = run(broken, max_robots=4, properties=("P3",), stop_at_first=True)
    trace = result.violations["P3"].trace
    read = views_read(trace, broken)
    assert parse_view_key("001000") in read
    # Changing a view the trace does not read keeps the counterexample.
    unread = next(v for v in range(1, 64) if v not in read)
    moves = list(broken.moves)
    moves[unread] = MOVE_NAMES.index("N")
    assert views_read(trace, type(broken)("other", tuple(moves))) == read


@pytest.mark.parametrize("doc, message", [
    ({"free": {"0010": ["S"]}}, "$.free['0010']: key"),
    ({"free": {"001000": ["up"]}}, "$.free['001000'][0]: 'up' is not one of"),
    ({"free": {"001000": ["S", "S"]}}, "$.free['001000']: ['S', 'S'] has non-unique elements"),
    ({"free": {}}, "$.free: {} should be non-empty"),
    ({"free": {"001000": ["SE"], "000010": ["SE"]}, "mirror": True}, "mirror images"),
    ({"free": {"100000": ["NE"]}, "mirror": True}, "own mirror"),
    ({"free": {"001000": ["S"]}, "extra": 1}, "('extra' was unexpected)"),
    ({"free": {"001000": ["S"]}, "name": "../up"}, "$.name: '../up' does not match"),
])
def test_bad_families_are_refused_in_one_line(doc, message):
    with pytest.raises(InputError) as exc:
        family_of(doc, "fam.json")
    text = str(exc.value)
    assert message in text and "fam.json" in text and len(text.splitlines()) == 1


def test_a_tied_view_gets_the_mirrored_move():
    family = _family({"001000": ["SE", "S"]})
    table = family.table([0])
    assert MOVE_NAMES[table.moves[parse_view_key("001000")]] == "SE"
    assert MOVE_NAMES[table.moves[frame_view("mirror", parse_view_key("001000"))]] == "SW"
    assert json.dumps(family.size) == "2"


# ---------------------------------------------------------------- the command

def test_verify_synthesize_lists_working_classes_that_load_and_hold(tmp_path, capsys):
    from verifier.checking.run import run
    from verifier.cli import main
    from verifier.world.rules import load_table
    assert main(["synthesize", "--family", "no-up", "--max-robots", "3", "--json",
                 "--report-dir", str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "complete" and doc["family_size"] == 2 ** 63 and doc["working"]
    assert doc["base_class"] is not None  # Algorithm 1 works for n <= 3
    assert doc["working_tables"] == sum(w["tables"] for w in doc["working"])
    assert json.loads((tmp_path / "synthesis.json").read_text()) == doc
    _assert_page(tmp_path / "synthesis.html", doc)
    for w in doc["working"]:
        table = load_table(tmp_path / "synthesized" / f"{w['name']}.json")
        assert run(table, max_robots=3, properties=("P1", "P2", "P3")).status == "holds"
        assert w["worst_epochs"][0] == 0


def test_a_capped_synthesis_is_incomplete(tmp_path, capsys):
    from verifier.cli import main
    assert main(["synthesize", "--family", "no-up", "--max-robots", "4", "--limit", "5", "--json",
                 "--report-dir", str(tmp_path)]) == 3
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "limit" and doc["checked"] == 5


def test_a_family_where_no_table_works_is_settled_with_none(tmp_path, capsys):
    from verifier.cli import main
    family = tmp_path / "away.json"
    # The lone SE neighbour's robot climbs away from it, N or NW: the pair disconnects.
    family.write_text(json.dumps({"name": "away", "free": {"001000": ["N", "NW"]}, "mirror": True}))
    assert main(["synthesize", "--family", str(family), "--max-robots", "3", "--json",
                 "--report-dir", str(tmp_path / "reports")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "complete" and doc["working"] == [] and doc["working_tables"] == 0


def test_a_bad_family_file_is_an_input_error(tmp_path, capsys):
    from verifier.cli import main
    bad = tmp_path / "bad.json"
    bad.write_text('{"free": {"001000": ["S"], "001000": ["SE"]}}')
    assert main(["synthesize", "--family", str(bad), "--max-robots", "3"]) == 2
    err = capsys.readouterr().err
    assert "duplicate key" in err and "bad.json" in err and len(err.strip().splitlines()) == 1


def _assert_page(path, doc):
    """The HTML page parses, links every class it draws and shows the epochs plot."""
    from html.parser import HTMLParser

    class Page(HTMLParser):
        def __init__(self):
            super().__init__()
            self.ids, self.images, self.open = set(), [], []

        def handle_starttag(self, tag, attrs):
            attrs = dict(attrs)
            if tag not in ("meta", "img", "br"):
                self.open.append(tag)
            if "id" in attrs:
                self.ids.add(attrs["id"])
            if tag == "img":
                self.images.append(attrs["src"])

        def handle_endtag(self, tag):
            assert self.open and self.open.pop() == tag, f"</{tag}> does not close the open element"

    page = Page()
    page.feed(path.read_text())
    assert not page.open
    assert {w["name"] for w in doc["working"][:50]} <= page.ids
    assert page.images == ["synthesis-epochs.svg"] and (path.parent / "synthesis-epochs.svg").exists()
