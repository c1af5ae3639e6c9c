"""Families of rule tables: a base table and, for some views, the moves each may take.

A family file (JSON) is ``{"name": ..., "base": "paper" | "FILE.json", "free":
{"001100": ["S", "SE", "stay"], ...}, "mirror": true}``. Views not in ``free``
keep the base table's move. With ``"mirror": true`` a view and its mirror image
are one choice: the mirror view makes the mirrored move, so listing both with
options that are not each other's mirror images is an input error, and a view
that is its own mirror image can only take a mirror-symmetric move (N, S or stay).
Built in: ``no-up`` (every non-empty view free among S, SE, SW and stay) and
``all`` (every non-empty view free among all seven moves), both mirror-tied; a
self-mirror view listed with moves it cannot take under the tie keeps the ones it
can (N, S, stay), and is an error only if none is left.

A family's *choices* are its free views up to the tie, each with its options; a
table of the family is one option per choice (:meth:`Family.table`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..schemas import validate
from .grid import MOVE_NAMES, SE, STAY, SW, N, S, frame_move, frame_view, parse_view_key, view_key
from .rules import RuleTable, json_document, paper_table, read_text, resolve_table

__all__ = ["Family", "Choice", "load_family", "resolve_family", "BUILT_IN"]

_SYMMETRIC = {N, S, STAY}


@dataclass(frozen=True)
class Choice:
    """One free view (the representative of its mirror pair when tied) and its options;
    ``image`` is the tied mirror view (``None`` if untied or its own image)."""

    view: int
    image: int | None
    options: tuple[int, ...]

    @property
    def members(self) -> tuple[int, ...]:
        """The views this choice sets: the view, and its tied image if any."""
        return (self.view,) if self.image is None else (self.view, self.image)

    def views(self, move: int) -> list[tuple[int, int]]:
        """The ``(view, move)`` entries a table gets when this choice takes ``move``."""
        out = [(self.view, move)]
        if self.image is not None:
            out.append((self.image, frame_move("mirror", move)))
        return out


@dataclass(frozen=True)
class Family:
    name: str
    base: RuleTable
    choices: tuple[Choice, ...]
    mirror: bool

    @property
    def size(self) -> int:
        """The number of tables in the family."""
        return math.prod(len(c.options) for c in self.choices)

    def table(self, picks, name: str | None = None) -> RuleTable:
        """The table taking option ``picks[i]`` (an index) for choice ``i``."""
        moves = list(self.base.moves)
        for choice, pick in zip(self.choices, picks):
            for view, move in choice.views(choice.options[pick]):
                moves[view] = move
        return RuleTable(name or f"{self.name}-" + "".join(str(p) for p in picks), tuple(moves))

    def choice_of(self) -> dict[int, tuple[int, bool]]:
        """view -> (choice index, whether the view is the tied mirror image)."""
        out = {}
        for i, c in enumerate(self.choices):
            out[c.view] = (i, False)
            if c.image is not None:
                out[c.image] = (i, True)
        return out


def _built_in(name: str, moves: tuple[int, ...]) -> dict:
    return {"name": name, "base": "paper", "mirror": True,
            "free": {view_key(v): [MOVE_NAMES[m] for m in moves] for v in range(1, 64)}}


BUILT_IN = {"no-up": _built_in("no-up", (S, SE, SW, STAY)),
            "all": _built_in("all", tuple(range(7)))}


def family_of(doc, source: str, base_dir: Path | None = None) -> Family:
    """A family from its JSON document, checked against docs/schemas/family.schema.json;
    :class:`InputError` (one line naming ``source``). A relative ``base`` file is found
    in ``base_dir``."""
    validate(doc, "family", source)
    base_spec = doc.get("base", "paper")
    if base_spec == "paper":
        base = paper_table()
    else:
        path = Path(base_spec)
        base = resolve_table(str(path if path.is_absolute() or base_dir is None else base_dir / path))
    mirror = doc.get("mirror", False)
    options = {parse_view_key(key): tuple(MOVE_NAMES.index(m) for m in moves)
               for key, moves in doc["free"].items()}
    return Family(doc.get("name", Path(source).stem), base, _choices(options, mirror, source), mirror)


def _choices(options: dict[int, tuple[int, ...]], mirror: bool, source: str) -> tuple[Choice, ...]:
    if not mirror:
        return tuple(Choice(v, None, options[v]) for v in sorted(options))
    out = []
    for view in sorted(options):
        image = frame_view("mirror", view)
        if image == view:
            bad = [m for m in options[view] if m not in _SYMMETRIC]
            if bad:
                # The built-in families list every move; a self-mirror view keeps the symmetric ones.
                kept = tuple(m for m in options[view] if m in _SYMMETRIC)
                if not kept:
                    raise InputError(f"{source}: free[{view_key(view)!r}]: a view that is its own mirror "
                                     f"image can only take N, S or stay under \"mirror\": true")
                options[view] = kept
            out.append(Choice(view, None, options[view]))
            continue
        if image in options and image < view:
            mirrored = tuple(frame_move("mirror", m) for m in options[image])
            if sorted(mirrored) != sorted(options[view]):
                raise InputError(f"{source}: free[{view_key(view)!r}] and free[{view_key(image)!r}] are "
                                 f"mirror images but their moves are not (\"mirror\": true)")
            continue
        out.append(Choice(view, image, options[view]))
    return tuple(out)


def load_family(path: str | Path) -> Family:
    """A family file (module docstring); :class:`InputError` with a one-line reason."""
    return family_of(json_document(read_text(path, "family"), str(path)), str(path), Path(path).parent)


def resolve_family(spec: str) -> Family:
    """A built-in family by name (``no-up``, ``all``) or a family file."""
    if spec in BUILT_IN:
        return family_of(json.loads(json.dumps(BUILT_IN[spec])), spec)
    return load_family(spec)
