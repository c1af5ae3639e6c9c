"""Single-view mutants of a mirror-invariant rule table: the verifier must catch broken variants.

A mutant changes the move of one view and, to stay mirror-invariant, the move
of its mirror image to the mirror of the new move. A view equal to its own
mirror image can only take a mirror-symmetric move (N, S or stay).
"""

from __future__ import annotations

from typing import NamedTuple

from .grid import DIRECTIONS, MOVE_NAMES, STAY, frame_move, frame_view, view_key
from .rules import RuleTable

__all__ = ["Mutant", "single_view_mutants"]

_MOVES = tuple(DIRECTIONS) + (STAY,)


class Mutant(NamedTuple):
    view: int
    mirror_view: int
    old: int
    new: int
    table: RuleTable

    @property
    def label(self) -> str:
        pair = view_key(self.view) if self.view == self.mirror_view else \
            f"{view_key(self.view)}/{view_key(self.mirror_view)}"
        return f"{pair}: {MOVE_NAMES[self.old]} -> {MOVE_NAMES[self.new]}"


def single_view_mutants(table: RuleTable) -> list[Mutant]:
    """Every mirror-invariant single-view mutant, in order of view then new move."""
    out = []
    for view in range(64):
        image = frame_view("mirror", view)
        if image < view:
            continue
        for new in _MOVES:
            mirrored = frame_move("mirror", new)
            if new == table.moves[view] or (image == view and mirrored != new):
                continue
            moves = list(table.moves)
            moves[view] = new
            moves[image] = mirrored
            name = f"{table.name}~{view_key(view)}:{MOVE_NAMES[new]}"
            out.append(Mutant(view, image, table.moves[view], new, RuleTable(name, tuple(moves))))
    return out
