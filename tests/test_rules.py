"""Algorithm 1 derived in code, the worked views of the proofs, and rule-table files (docs/spec.md §3)."""

import json
import os
import tempfile

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from verifier.cli import main
from verifier.errors import InputError
from verifier.world.grid import MOVE_NAMES, NE, NW, SE, STAY, SW, N, S, parse_view_key, view_key
from verifier.world.rules import (
    RuleTable,
    is_extreme,
    is_invariant,
    load_table,
    named_positions,
    paper_table,
    parse_table,
)


def view(*directions):
    return sum(1 << d for d in directions)


PAPER = paper_table()


# The proof of Lemma 1, for an extreme robot whose right half is non-empty
# (v1 = S, v2 = SE, v3 = NE), and its mirror image (v2 = SW, v3 = NW).
LEMMA1_CASES = [
    ("II(a) only v2", view(SE), SE),
    ("II(b) only v1", view(S), S),
    ("II(c) v3 and v2", view(NE, SE), SE),
    ("II(d) v2 and v1: v1 occupied, v3 empty", view(SE, S), S),
    ("II(e) v1, v2 and v3", view(NE, SE, S), SE),
    ("only v3: do not move", view(NE), STAY),
    ("exactly v1 and v3: do not move", view(NE, S), STAY),
    ("no neighbour: terminate", view(), STAY),
    ("I(a) non-extreme, both v2, nothing above", view(SE, SW), S),
    ("I(b) non-extreme, both v2 and v1", view(SE, SW, S), S),
    ("non-extreme with N occupied", view(N, SE, SW), STAY),
    ("non-extreme with NE occupied", view(NE, SE, SW), STAY),
    ("non-extreme, both halves above", view(NE, NW), STAY),
    ("N occupied, alone", view(N), STAY),
]
MIRROR = {N: N, NE: NW, SE: SW, S: S, SW: SE, NW: NE, STAY: STAY}


@pytest.mark.parametrize("case,v,move", LEMMA1_CASES, ids=[c[0] for c in LEMMA1_CASES])
def test_lemma1_worked_views(case, v, move):
    assert PAPER.moves[v] == move
    mirrored = sum(1 << MIRROR[d] for d in range(6) if v >> d & 1)
    assert PAPER.moves[mirrored] == MIRROR[move]


def test_extreme_and_named_positions():
    assert is_extreme(view(SE)) and is_extreme(view(NW, SW, S)) and is_extreme(view())
    assert not is_extreme(view(N)) and not is_extreme(view(NE, SW))
    assert named_positions(view(SE)) == (S, SE, NE)
    assert named_positions(view(NW)) == (S, SW, NW)
    assert named_positions(view(S)) == (S, None, None)


def test_lemma2_every_top_layer_view_moves_down():
    """Fig. "toplayer": a robot on H_t (N, NE, NW empty) with a neighbour moves down."""
    for v in range(1, 64):
        if not v & view(N, NE, NW):
            assert PAPER.moves[v] in (SE, S, SW), view_key(v)


def test_no_move_goes_up_and_extreme_never_enters_an_empty_vertex():
    """Used by Lemmas 2, 4 and 7: no move up; extreme robots move only onto occupied vertices."""
    for v in range(64):
        move = PAPER.moves[v]
        assert move not in (N, NE, NW)
        if is_extreme(v) and move != STAY:
            assert v >> move & 1, view_key(v)


def test_paper_table_frame_invariance():
    assert is_invariant(PAPER, "one-axis")
    assert is_invariant(PAPER, "two-axis")
    assert not is_invariant(PAPER, "direction-only")
    lopsided = RuleTable("right-only", tuple(SE if v == view(SE) else STAY for v in range(64)))
    assert is_invariant(lopsided, "two-axis") and not is_invariant(lopsided, "one-axis")


def test_json_round_trip_through_the_cli(capsys, tmp_path):
    assert main(["table", "--json"]) == 0
    text = capsys.readouterr().out
    doc = json.loads(text)
    assert len(doc["rules"]) == 64 and doc["name"] == "paper"
    path = tmp_path / "paper.json"
    path.write_text(text)
    assert load_table(path) == PAPER


def test_unlisted_views_take_the_default(tmp_path):
    path = tmp_path / "t.json"
    path.write_text(json.dumps({"name": "t", "rules": {"001000": "SE"}, "default": "S"}))
    table = load_table(path)
    assert table.moves[parse_view_key("001000")] == SE
    assert table.moves[0] == S and table.name == "t"


def test_table_text_shows_every_moving_view(capsys):
    assert main(["table"]) == 0
    out = capsys.readouterr().out
    moving = [view_key(v) for v in range(64) if PAPER.moves[v] != STAY]
    assert len(moving) == 11
    for key in moving:
        assert f"{key} -> " in out


# ---------------------------------------------------------------- malformed files

MOVES = st.sampled_from(MOVE_NAMES)
GOOD_KEYS = st.integers(0, 63).map(view_key)
BAD_KEYS = st.text(max_size=8).filter(lambda k: len(k) != 6 or set(k) - {"0", "1"})
BAD_MOVES = st.one_of(st.text(max_size=6).filter(lambda m: m not in MOVE_NAMES),
                      st.integers(), st.none(), st.booleans(), st.lists(st.integers(), max_size=2))


def _malformed_documents():
    good_rules = st.dictionaries(GOOD_KEYS, MOVES, max_size=4)
    bad_key_rules = st.builds(lambda good, k, m: {**good, k: m}, good_rules, BAD_KEYS, MOVES)
    bad_move_rules = st.builds(lambda good, k, m: {**good, k: m}, good_rules, GOOD_KEYS, BAD_MOVES)
    as_text = lambda strategy: strategy.map(json.dumps)
    return st.one_of(
        as_text(st.fixed_dictionaries({"name": st.just("x"), "rules": bad_key_rules})),
        as_text(st.fixed_dictionaries({"name": st.just("x"), "rules": bad_move_rules})),
        as_text(st.fixed_dictionaries({"rules": good_rules, "default": BAD_MOVES})),
        as_text(st.fixed_dictionaries({"name": st.one_of(st.integers(), st.just(""), st.none()),
                                       "rules": good_rules})),
        as_text(st.fixed_dictionaries({"rules": st.one_of(st.lists(MOVES), st.text(), st.integers())})),
        as_text(st.one_of(st.lists(st.integers()), st.integers(), st.text(), st.none())),
        as_text(st.fixed_dictionaries({"name": st.just("x")})),
        as_text(st.fixed_dictionaries({"rules": good_rules, "defualt": MOVES})),
        st.text(max_size=30).filter(_not_json),
    )


def _not_json(text):
    try:
        json.loads(text)
    except ValueError:
        return True
    return False


@settings(max_examples=300, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=_malformed_documents())
def test_malformed_files_are_rejected_in_one_line(text, capsys):
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "bad-table.json")
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
        assert main(["table", "--algorithm", path, "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "bad-table.json" in lines[0] and "Traceback" not in captured.err


def test_messages_name_the_offending_entry():
    with pytest.raises(InputError, match=r"rules\['00100'\]"):
        parse_table('{"rules": {"00100": "S"}}', "f.json")
    with pytest.raises(InputError, match=r"rules\['001000'\].*'down'"):
        parse_table('{"rules": {"001000": "down"}}', "f.json")
    with pytest.raises(InputError, match="duplicate key '001000'"):
        parse_table('{"rules": {"001000": "S", "001000": "S"}}', "f.json")
    with pytest.raises(InputError, match="not valid JSON"):
        parse_table('{"rules": ', "f.json")


def test_missing_file_is_an_input_error(capsys):
    assert main(["table", "--algorithm", "/nonexistent/t.json"]) == 2
    assert "/nonexistent/t.json" in capsys.readouterr().err
