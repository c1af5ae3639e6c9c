"""Rule tables: a move for each of the 64 views, the paper's Algorithm 1 derived from its
definitions, and loading/validating tables in the SPEC §3 JSON format.

A view is the 6-bit occupancy mask of a robot's neighbours in its *local* frame
(bit order N, NE, SE, S, SW, NW); a move is a direction index or ``STAY``
(see :mod:`verifier.grid`).
"""

from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import NamedTuple

from .errors import InputError
from .grid import (AGREEMENT_FRAMES, MOVE_NAMES, N, NE, NW, S, SE, STAY, SW,
                   frame_move, frame_view, parse_view_key, view_key)

__all__ = [
    "RuleTable", "is_extreme", "named_positions", "paper_move", "paper_table",
    "is_invariant", "load_table", "table_document", "resolve_table",
]

VIEWS = range(64)
_MOVE_BY_NAME = {name: i for i, name in enumerate(MOVE_NAMES)}


class RuleTable(NamedTuple):
    """An algorithm: ``moves[view]`` is the local move for each of the 64 local views."""

    name: str
    moves: tuple[int, ...]

    def move(self, view: int) -> int:
        return self.moves[view]


def _occupied(view: int, direction: int) -> bool:
    return bool(view >> direction & 1)


@functools.cache
def is_extreme(view: int) -> bool:
    """Definition ``extreme``: N is empty and the right {NE, SE} or left {NW, SW} open half is empty.

    >>> is_extreme(1 << SE), is_extreme((1 << SE) | (1 << SW)), is_extreme(1 << N)
    (True, False, False)
    """
    right = _occupied(view, NE) or _occupied(view, SE)
    left = _occupied(view, NW) or _occupied(view, SW)
    return not _occupied(view, N) and not (right and left)


def named_positions(view: int) -> tuple[int, int | None, int | None]:
    """``(v1, v2, v3)`` of an extreme robot (Section 4, Fig. "uniname").

    ``v1`` is S; ``v2``, ``v3`` are the lower and upper neighbour on the non-empty
    open half (right: SE, NE; left: SW, NW). With both halves empty only ``v1``
    exists and ``v2 = v3 = None``.
    """
    if _occupied(view, NE) or _occupied(view, SE):
        return S, SE, NE
    if _occupied(view, NW) or _occupied(view, SW):
        return S, SW, NW
    return S, None, None


def paper_move(view: int) -> int:
    """The move of Algorithm 1 (*1-hop 1-axis gather*) for a robot with local ``view``.

    Extreme robot: no neighbour → stay (terminate); only ``v3``, or exactly
    ``v1`` and ``v3`` → stay; ``v1`` occupied and ``v3`` empty → ``v1``;
    otherwise → ``v2``. Non-extreme robot: S iff both ``v2`` positions (SE, SW)
    are occupied and nothing has a positive y-coordinate (N, NE, NW empty).

    >>> MOVE_NAMES[paper_move(1 << SE)], MOVE_NAMES[paper_move((1 << SE) | (1 << SW))]
    ('SE', 'S')
    """
    if not is_extreme(view):
        down_pair = _occupied(view, SE) and _occupied(view, SW)
        above = _occupied(view, N) or _occupied(view, NE) or _occupied(view, NW)
        return S if down_pair and not above else STAY
    if view == 0:
        return STAY
    v1, v2, v3 = named_positions(view)
    if v3 is None:
        # Both open halves empty: only v1 = S can be occupied, so move there.
        return v1
    if view in (1 << v3, (1 << v1) | (1 << v3)):
        return STAY
    if _occupied(view, v1) and not _occupied(view, v3):
        return v1
    return v2


def paper_table() -> RuleTable:
    """Algorithm 1 as a rule table, derived view by view from :func:`paper_move`."""
    return RuleTable("paper", tuple(paper_move(v) for v in VIEWS))


def is_invariant(table: RuleTable, agreement: str) -> bool:
    """Whether the table commutes with every frame the adversary may give under ``agreement``.

    A robot in frame ``f`` that sees global view ``g`` moves ``f(table[f(g)])``;
    the table is frame-invariant iff that equals ``table[g]`` for every frame
    and view, and then frames need not be part of the state (SPEC §2).
    """
    return all(frame_move(f, table.moves[frame_view(f, v)]) == table.moves[v]
               for f in AGREEMENT_FRAMES[agreement] for v in VIEWS)


# ---------------------------------------------------------------- JSON files (SPEC §3)

def table_document(table: RuleTable) -> dict:
    """The SPEC §3 document of a table, listing all 64 views (keys sorted)."""
    rules = {view_key(v): MOVE_NAMES[table.moves[v]] for v in VIEWS}
    return {"name": table.name, "rules": dict(sorted(rules.items())), "default": "stay"}


def _reject_duplicates(pairs):
    seen = {}
    for key, value in pairs:
        if key in seen:
            raise InputError(f"duplicate key {key!r}")
        seen[key] = value
    return seen


def _parse_move(value, where: str, source: str) -> int:
    if not isinstance(value, str) or value not in _MOVE_BY_NAME:
        raise InputError(f"{source}: {where}: {value!r} is not a move "
                         f"(one of {', '.join(MOVE_NAMES)})")
    return _MOVE_BY_NAME[value]


def json_document(text: str, source: str):
    """A JSON document with no repeated key; ``InputError`` naming ``source`` if not."""
    try:
        return json.loads(text, object_pairs_hook=_reject_duplicates)
    except InputError as exc:
        raise InputError(f"{source}: {exc}") from None
    except (json.JSONDecodeError, RecursionError) as exc:
        raise InputError(f"{source}: not valid JSON: {exc}") from None


def read_text(path: str | Path, what: str) -> str:
    """The text of a file; ``InputError`` (one line) naming it and ``what`` it should hold."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read {what}: {exc.__class__.__name__}: "
                         f"{getattr(exc, 'strerror', None) or exc}") from None


def parse_table(text: str, source: str) -> RuleTable:
    """Parse and validate a rule-table document; ``InputError`` names ``source`` and the entry."""
    doc = json_document(text, source)
    if not isinstance(doc, dict):
        raise InputError(f"{source}: the top level must be an object with \"rules\"")
    unknown = sorted(set(doc) - {"name", "rules", "default"})
    if unknown:
        raise InputError(f"{source}: unknown top-level key {unknown[0]!r} "
                         "(allowed: name, rules, default)")
    name = doc.get("name", Path(source).stem)
    if not isinstance(name, str) or not name:
        raise InputError(f"{source}: \"name\": {name!r} is not a non-empty string")
    if "rules" not in doc:
        raise InputError(f"{source}: missing \"rules\"")
    rules = doc["rules"]
    if not isinstance(rules, dict):
        raise InputError(f"{source}: \"rules\" must be an object mapping views to moves")
    default = _parse_move(doc.get("default", "stay"), '"default"', source)
    moves = [default] * 64
    for key, value in rules.items():
        try:
            view = parse_view_key(key)
        except ValueError as exc:
            raise InputError(f"{source}: rules[{key!r}]: {exc}") from None
        moves[view] = _parse_move(value, f"rules[{key!r}]", source)
    return RuleTable(name, tuple(moves))


def load_table(path: str | Path) -> RuleTable:
    """Load a rule-table JSON file (SPEC §3), raising ``InputError`` with a one-line reason."""
    return parse_table(read_text(path, "rule table"), str(path))


def resolve_table(spec: str) -> RuleTable:
    """``paper`` for Algorithm 1, otherwise a path to a rule-table file."""
    return paper_table() if spec == "paper" else load_table(spec)
