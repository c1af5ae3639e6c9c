"""Configurations as the explorer stores them: robot multisets up to translation (and mirror).

A configuration (paper, Definition "Configuration"; docs/spec.md §4) is here a multiset of
robots, each with a vertex and a frame index (:data:`FRAME_NAMES`); robots with
the same vertex and frame are interchangeable and form a *group*
``(c, h, frame, count)``. A *state* is the tuple of groups sorted by
``(h, c, frame)`` and translated so the lowest layer's leftmost vertex is
``(0, 0)`` (:func:`verifier.world.grid.normalise`'s anchor). With ``mirror=True`` the
state is the smaller of that form and its mirror image's; this is only used
when frames are irrelevant, so every frame is 0.

A *transform* ``(mirrored, dc, dh)`` maps a state's coordinates back to where
the robots really are: ``(c, h) -> ((-c if mirrored else c) + dc, h + dh)``.
"""

from __future__ import annotations

from typing import Iterable

__all__ = ["FRAME_NAMES", "FRAME_INDEX", "Group", "State", "Transform", "IDENTITY",
           "canonical_state", "apply", "compose", "vertices", "is_gathered", "merge"]

FRAME_NAMES = ("identity", "mirror", "flip-y", "rotate-180")
FRAME_INDEX = {name: i for i, name in enumerate(FRAME_NAMES)}

Group = tuple[int, int, int, int]
State = tuple[Group, ...]
Transform = tuple[bool, int, int]
IDENTITY: Transform = (False, 0, 0)


def merge(groups: Iterable[Group]) -> dict[tuple[int, int, int], int]:
    """Add up the counts of groups that share vertex and frame; drop empty ones."""
    merged: dict[tuple[int, int, int], int] = {}
    for c, h, f, k in groups:
        if k:
            key = (c, h, f)
            merged[key] = merged.get(key, 0) + k
    return merged


def _normal(merged: dict[tuple[int, int, int], int], sign: int) -> tuple[State, int, int]:
    # Sorting (h, sign*c, frame, count) rows natively is the (h, c, frame) order, and
    # its first row is the anchor.
    rows = sorted([(h, sign * c, f, k) for (c, h, f), k in merged.items()])
    h0, c0 = rows[0][0], rows[0][1]
    return tuple([(sc - c0, h - h0, f, k) for h, sc, f, k in rows]), c0, h0


def canonical_state(groups: Iterable[Group], mirror: bool = False) -> tuple[State, Transform]:
    """The canonical state of a multiset of robots and the transform back to its coordinates.

    >>> canonical_state([(3, 1, 0, 1), (2, 2, 0, 2)])
    (((0, 0, 0, 1), (-1, 1, 0, 2)), (False, 3, 1))
    >>> canonical_state([(0, 0, 0, 1), (1, 1, 0, 1)], mirror=True)[0]
    ((0, 0, 0, 1), (-1, 1, 0, 1))
    """
    merged = merge(groups)
    state, c0, h0 = _normal(merged, 1)
    if mirror:
        image, mc0, mh0 = _normal(merged, -1)
        if image < state:
            # Real c = -(canonical c + mc0): mirrored, then shifted by -mc0.
            return image, (True, -mc0, mh0)
    return state, (False, c0, h0)


def apply(transform: Transform, c: int, h: int) -> tuple[int, int]:
    """Where vertex ``(c, h)`` of a state lies in the coordinates the transform leads to."""
    mirrored, dc, dh = transform
    return ((-c if mirrored else c) + dc, h + dh)


def compose(outer: Transform, inner: Transform) -> Transform:
    """``outer ∘ inner``: first ``inner``, then ``outer``."""
    m1, dc1, dh1 = outer
    m2, dc2, dh2 = inner
    return (m1 != m2, (-dc2 if m1 else dc2) + dc1, dh2 + dh1)


def vertices(state: State) -> set[tuple[int, int]]:
    """The occupied vertices."""
    return {(c, h) for c, h, _, _ in state}


def is_gathered(state: State) -> bool:
    """Gathered (docs/spec.md §6): every robot on one vertex."""
    return len(vertices(state)) == 1
