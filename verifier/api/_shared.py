"""What the API's results share: argument checks, the notebook tables' colours, a study's document."""

from __future__ import annotations

import copy
from html import escape
from typing import Iterable

__all__ = ["one_of", "checked_properties", "check_model", "check_look", "COLOURS", "AMBER", "html_result", "coloured", "Study"]


def one_of(what: str, value, known) -> None:
    if value not in known:
        raise ValueError(f"unknown {what} {value!r} (one of {', '.join(known)})")


def checked_properties(properties: Iterable[str] | str | None) -> tuple[str, ...]:
    """The property ids to check (one id, or several), in the order of docs/spec.md §7; all of
    them for None."""
    from ..properties.catalog import PROPERTY_IDS
    if properties is None:
        return PROPERTY_IDS
    wanted = {properties} if isinstance(properties, str) else set(properties)
    unknown = sorted(wanted - set(PROPERTY_IDS))
    if unknown:
        one_of("property", unknown[0], PROPERTY_IDS)
    return tuple(p for p in PROPERTY_IDS if p in wanted)


def check_model(scheduler: str, agreement: str) -> None:
    from ..checking.batches import MODELS
    from ..world.grid import AGREEMENT_FRAMES
    one_of("scheduler", scheduler, tuple(MODELS))
    one_of("agreement", agreement, tuple(AGREEMENT_FRAMES))


def check_look(look: str, scheduler: str, engine: str) -> str:
    """``look``'s canonical spelling (:func:`verifier.models.camera.parse_look`); InputError
    (exit 2) for a non-atomic Look outside ASYNC or on the compiled engine, ValueError for
    an unknown one."""
    from ..errors import InputError
    from ..models.camera import parse_look
    look = parse_look(look)
    if look != "atomic" and scheduler != "async":
        raise InputError(f"verify: --look {look} needs --scheduler async (a Look that takes time is an "
                         f"ASYNC notion; {scheduler} Looks at one configuration)")
    if look != "atomic" and engine == "compiled":
        raise InputError(f"verify: the compiled engine has the atomic Look only; use --engine python "
                         f"(or auto) for --look {look}")
    return look


#: The colour of a verdict in notebook HTML (:meth:`Result._repr_html_` and the studies').
COLOURS = {"holds": "#1e7b34", "proven": "#1e7b34", "complete": "#1e7b34", "killed": "#1e7b34",
           "violated": "#c0392b"}
AMBER = "#8a6d00"


def html_result(verdict: str, what: str, headers, rows, footer: str, colour: str | None = None) -> str:
    """A study's notebook HTML in :meth:`Result._repr_html_`'s look: the verdict in the
    colour of ``colour`` (default: of the verdict itself) and what was asked, a table
    (``rows`` of cells that are HTML already), and a last line."""
    from ..reports.html import html_table
    shade = COLOURS.get(verdict if colour is None else colour, AMBER)
    return (f'<div><p><b style="color: {shade}">{escape(verdict)}</b>: {escape(what)}</p>'
            f"{html_table(headers, rows)}<p>{escape(footer)}</p></div>")


def coloured(status: str) -> str:
    return f'<span style="color: {COLOURS.get(status, AMBER)}">{escape(status)}</span>'


# ------------------------------------------------------------------ traces


class Study:
    """The answer of a study: its JSON document and the text ``verify`` prints for it."""

    def __init__(self, doc: dict):
        self._doc = doc

    def to_json(self) -> dict:
        """The document ``verify ... --json`` prints (a copy)."""
        return copy.deepcopy(self._doc)
