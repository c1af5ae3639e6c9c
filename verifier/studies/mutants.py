"""Single-view mutants of a mirror-invariant rule table: the verifier must catch broken variants.

A mutant changes the move of one view and, to stay mirror-invariant, the move
of its mirror image to the mirror of the new move. A view equal to its own
mirror image can only take a mirror-symmetric move (N, S or stay).

:func:`mutants_document` checks every mutant of a table and returns the JSON
document of ``verify mutants``; :func:`mutants_text` formats it for people.
"""

from __future__ import annotations

from typing import Callable, Iterable, NamedTuple

from ..checking.run import run
from ..errors import InputError
from ..properties.catalog import PROPERTY_IDS
from ..world.grid import DIRECTIONS, MOVE_NAMES, STAY, frame_move, frame_view, view_key
from ..world.rules import RuleTable, is_invariant

__all__ = ["Mutant", "single_view_mutants", "mutants_document", "mutants_text"]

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


def _mutant_row(mutant: Mutant, result, properties: tuple[str, ...]) -> dict:
    """The JSON row of one mutant from its run."""
    first = min((v.n for v in result.violations.values()), default=None)
    if result.incomplete:
        status = "incomplete"
    else:
        status = "killed" if result.violations else "survived"
    return {"mutant": mutant.label, "view": mutant.view, "mirror_view": mutant.mirror_view,
            "from": MOVE_NAMES[mutant.old], "to": MOVE_NAMES[mutant.new],
            "status": status,
            "first_violation_n": first,
            "properties": [p for p in PROPERTY_IDS if p in result.violations and result.violations[p].n == first],
            "first_violation": {p: result.violations[p].n if p in result.violations else None
                                for p in properties},
            "incomplete": result.incomplete}


def mutants_document(base: RuleTable, *, max_robots: int, properties: Iterable[str] = PROPERTY_IDS,
                     scheduler: str = "ssync", agreement: str = "one-axis", multiplicity: bool = False,
                     engine: str = "compiled",
                     progress: Callable[[list[Mutant]], Iterable[Mutant]] | None = None,
                     look: str = "atomic") -> dict:
    """Check every single-view mutant of ``base`` and return the ``verify mutants`` JSON document.

    Each mutant is checked for n = 1..``max_robots`` until every checked
    property is violated or can no longer be settled (``run(...,
    stop_when_settled=True)``), so that each property's first violating n is
    known.

    Parameters
    ----------
    base : RuleTable
        A mirror-invariant rule table (the paper's, or one loaded from a file).
    max_robots : int
        The largest swarm checked for each mutant.
    properties : iterable of str, optional
        The properties to check (ids of :data:`verifier.properties.catalog.PROPERTY_IDS`);
        all of them by default. They are reported in ``PROPERTY_IDS`` order.
    scheduler : str, optional
        A key of :data:`verifier.checking.run.MODELS` (``ssync``, ``fsync``, ``async``).
    agreement : str, optional
        A key of :data:`verifier.world.grid.AGREEMENT_FRAMES`.
    multiplicity : bool, optional
        Also start from n robots on fewer than n vertices.
    engine : str, optional
        ``compiled`` or ``python``, passed on to :func:`verifier.checking.run.run`;
        results do not depend on it.
    progress : callable, optional
        Wraps the list of mutants into the iterable that is looped over (a
        progress bar such as ``tqdm``).
    look : str, optional
        ASYNC's Look (docs/spec.md §5); a non-atomic one is named in the document.

    Returns
    -------
    dict
        ``algorithm``, ``max_robots``, the options (``properties``,
        ``scheduler``, ``agreement``, ``multiplicity``), ``not_applicable``
        (the checked properties that do not apply under the scheduler, null in
        every ``first_violation``), ``mutants`` (one row per mutant: ``mutant``,
        ``view``, ``mirror_view``, ``from``, ``to``, ``status`` killed,
        survived or incomplete, ``first_violation_n`` the smallest n of any
        violation, ``properties`` those violated at that n, ``first_violation``
        each checked property's first violating n or null when it holds up to
        ``max_robots``, ``incomplete`` the reason of an incomplete run or null),
        and the counts ``killed``, ``survived`` and ``incomplete``.

    Raises
    ------
    InputError
        If ``base`` is not mirror-invariant (its mutants would not be either).
    """
    if not is_invariant(base, "one-axis"):
        raise InputError(f"verify mutants: table {base.name!r} is not mirror-invariant")
    wanted = set(properties)
    checked = tuple(p for p in PROPERTY_IDS if p in wanted)
    mutants = single_view_mutants(base)
    rows, not_applicable = [], set()
    for mutant in (progress(mutants) if progress else mutants):
        result = run(mutant.table, max_robots=max_robots, properties=checked, scheduler=scheduler,
                     agreement=agreement, multiplicity=multiplicity, engine=engine, stop_when_settled=True,
                     look=look)
        not_applicable.update(result.not_applicable)
        rows.append(_mutant_row(mutant, result, checked))
    counts = {s: sum(r["status"] == s for r in rows) for s in ("killed", "survived", "incomplete")}
    return {"algorithm": base.name, "max_robots": max_robots, "properties": list(checked),
            "scheduler": scheduler, **({} if look == "atomic" else {"look": look}),
            "agreement": agreement, "multiplicity": multiplicity,
            "not_applicable": [p for p in checked if p in not_applicable],
            "mutants": rows, **counts}


def mutants_text(doc: dict) -> str:
    """The terminal table of a :func:`mutants_document` document.

    Parameters
    ----------
    doc : dict
        A document returned by :func:`mutants_document`.

    Returns
    -------
    str
        A header naming the options, one line per mutant (label, status,
        first violating n, one column per checked property with its first
        violating n or ``-``, then the properties violated first), the survivors
        and incomplete runs, and a final line ``Result: K of M mutants killed, ...``.
    """
    checked = doc["properties"]
    width = max(3, *(len(p) for p in checked)) if checked else 3
    max_n = doc["max_robots"]
    lines = [f"mutants of {doc['algorithm']!r}, scheduler {doc['scheduler']}, agreement {doc['agreement']}, "
             f"initial robots {'with multiplicity' if doc['multiplicity'] else 'on distinct vertices'}, "
             f"n <= {max_n}, properties {','.join(checked)}"]
    if doc["not_applicable"]:
        lines.append(f"not applicable under {doc['scheduler']}: {', '.join(doc['not_applicable'])}")
    lines.append("")
    lines.append(f"{'mutant':<32} {'status':<10} {'n':>2}" + "".join(f" {p:>{width}}" for p in checked)
                 + "  first violated")
    for r in doc["mutants"]:
        n = "-" if r["first_violation_n"] is None else r["first_violation_n"]
        cells = "".join(f" {'-' if r['first_violation'][p] is None else r['first_violation'][p]:>{width}}"
                        for p in checked)
        lines.append(f"{r['mutant']:<32} {r['status']:<10} {n:>2}{cells}  {','.join(r['properties']) or '-'}")
    lines.append("")
    survived = [r for r in doc["mutants"] if r["status"] == "survived"]
    incomplete = [r for r in doc["mutants"] if r["status"] == "incomplete"]
    if survived:
        lines.append(f"Survivors to look at (equivalent variants, or views that need more than "
                     f"{max_n} robots):")
        lines.extend(f"  {r['mutant']}" for r in survived)
    if incomplete:
        lines.append("Incomplete runs:")
        lines.extend(f"  {r['mutant']}: {r['incomplete']}" for r in incomplete)
    tail = f", {len(incomplete)} incomplete" if incomplete else ""
    lines.append(f"Result: {doc['killed']} of {len(doc['mutants'])} mutants killed, {len(survived)} survived"
                 f"{tail}, n <= {max_n}.")
    return "\n".join(lines)
