"""The studies beyond one run: single-view mutants and Theorem 1's impossibility."""

from __future__ import annotations

from html import escape
from typing import Iterable

from ..world.rules import RuleTable
from ._shared import Study, check_look, check_model, checked_properties, coloured, html_result


class MutantsResult(Study):
    """The outcome of :func:`mutants`: one row per mutant in :meth:`to_json`."""

    def text(self) -> str:
        """The table ``verify mutants`` prints."""
        from ..studies.mutants import mutants_text
        return mutants_text(self._doc)

    def __repr__(self) -> str:
        d = self._doc
        return (f"<MutantsResult of {d['algorithm']!r}: {d['killed']} of {len(d['mutants'])} killed, "
                f"{d['survived']} survived, n <= {d['max_robots']}>")

    def _repr_html_(self) -> str:
        d = self._doc
        dash = lambda n: "-" if n is None else str(n)
        rows = [(escape(r["mutant"]), coloured(r["status"]), dash(r["first_violation_n"]),
                 *(dash(r["first_violation"][p]) for p in d["properties"]), escape(",".join(r["properties"]) or "-"))
                for r in d["mutants"]]
        return html_result(f"{d['killed']} of {len(d['mutants'])} killed",
                            f"mutants of {d['algorithm']!r}, {d['scheduler']}, {d['agreement']}, "
                            f"n <= {d['max_robots']}, properties {', '.join(d['properties'])}",
                            ("mutant", "status", "first n", *d["properties"], "first violated"), rows,
                            f"{d['survived']} survived (equivalent variants, or views that need more robots), "
                            f"{d['incomplete']} incomplete", "killed" if not d["survived"] + d["incomplete"] else "survived")


def mutants(table="paper", *, max_robots: int, properties: Iterable[str] | None = None,
            scheduler: str = "ssync", agreement: str = "one-axis", multiplicity: bool = False,
            engine: str | None = None, progress=None, look: str = "atomic") -> MutantsResult:
    """Check every mirror-invariant single-view mutant of a table (``verify mutants``), each
    until every checked property is violated or ``max_robots`` is reached.

    Parameters are those of :func:`check`; ``progress`` wraps the list of mutants into
    the iterable looped over (a progress bar such as ``tqdm``).

    Raises
    ------
    InputError
        The table is not mirror-invariant.

    Examples
    --------
    >>> import verifier
    >>> found = verifier.mutants("paper", max_robots=2, properties=["P3"])
    >>> found
    <MutantsResult of 'paper': 12 of 176 killed, 164 survived, n <= 2>
    >>> found.to_json()["mutants"][0]["mutant"]
    '000000: stay -> N'
    """
    from ..studies.mutants import mutants_document
    check_model(scheduler, agreement)
    # ASYNC runs on the python engine whatever --engine says (verify mutants defaults to compiled).
    look = check_look(look, scheduler, "auto")
    return MutantsResult(mutants_document(
        RuleTable.resolve(table), max_robots=max_robots, properties=checked_properties(properties),
        scheduler=scheduler, agreement=agreement, multiplicity=multiplicity,
        engine="python" if look != "atomic" else engine or "compiled", progress=progress, look=look))


class ImpossibilityResult(Study):
    """The outcome of :func:`impossibility`: working tables per agreement level."""

    @property
    def confirmed(self) -> bool:
        """Whether no two-robot table gathers without agreement on an axis (Theorem 1)."""
        return self._doc["theorem_1_confirmed"]

    def text(self) -> str:
        """What ``verify impossibility`` prints: the counts and the first few one-axis tables that gather."""
        from ..world.grid import MOVE_NAMES, parse_view_key
        from ..world.picture import LEGEND, side_by_side, view_picture
        doc = self._doc
        lines = [f"Two adjacent robots, FSYNC, every frame pair and start: "
                 f"{doc['total_tables']} tables over the six one-neighbour views (the empty view stays)."]
        lines += [f"  {level:<15} {doc['working'][level]:>7} tables gather in every case"
                  for level in ("direction-only", "one-axis", "two-axis")]
        shown = [e for e in doc["examples"] if e["agreement"] == "one-axis" and e["works"]]
        lines += ["", f"The first {len(shown)} of the {doc['working']['one-axis']} one-axis tables that gather "
                      f"({LEGEND}):"]
        for e in shown:
            blocks = [view_picture(parse_view_key(k), MOVE_NAMES.index(m)) for k, m in e["table"].items()]
            lines += ["", *side_by_side(blocks, per_row=6)]
        failing = next(e for e in doc["examples"] if e["agreement"] == "direction-only")
        verdict = "confirmed" if self.confirmed else "REFUTED"
        lines += [f"A direction-only failure: table {failing['table']}, frames {failing['frames']}, "
                  f"B at {failing['start']} of A: {failing['failure']}.",
                  f"Result: Theorem 1 {verdict}: {doc['working']['direction-only']} tables gather without "
                  f"agreement on an axis's orientation."]
        return "\n".join(lines)

    def __repr__(self) -> str:
        working = ", ".join(f"{level} {k}" for level, k in self._doc["working"].items())
        return (f"<ImpossibilityResult: Theorem 1 {'confirmed' if self.confirmed else 'REFUTED'}; "
                f"tables that gather: {working}>")


def impossibility() -> ImpossibilityResult:
    """Theorem 1 by exhaustion (``verify impossibility``): all 7^6 two-robot tables under
    FSYNC, every frame pair and start, counted per agreement level.

    Examples
    --------
    >>> import verifier
    >>> verifier.impossibility().confirmed
    True
    """
    from ..studies.impossibility import impossibility as count
    return ImpossibilityResult(count())
