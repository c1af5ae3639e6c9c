"""``verifier.synthesize``: every table of a family that works up to N."""

from __future__ import annotations

import json
from html import escape
from pathlib import Path
from typing import Callable, Iterable

from ..errors import InputError
from ..traces.provenance import provenance, started_now
from ..world.rules import RuleTable
from ._shared import Study, check_model, checked_properties, html_result


class SynthesisResult(Study):
    """The outcome of :func:`synthesize`: the classes of working tables in :meth:`to_json`."""

    @property
    def complete(self) -> bool:
        """False if the search stopped at its ``limit`` (more tables may work)."""
        return self._doc["status"] == "complete"

    @property
    def tables(self) -> list[RuleTable]:
        """One table per working class: its moves on the views its swarms reach, ``stay``
        (where the family allows) on the others."""
        return [RuleTable.from_dict({"name": w["name"], "rules": w["rules"]}, w["name"])
                for w in self._doc["working"]]

    def write_reports(self, directory: str | Path, *, force: bool = False) -> None:
        """Write ``synthesis.json``, ``synthesis.html`` (and its plot) and one rule table per
        class in ``synthesized/`` into the report folder ``directory``, as
        :meth:`Result.write_reports` does (same rules, same errors)."""
        from ..reports.folder import ReportFolder
        from ..reports.synthesis import write_synthesis_html
        with ReportFolder(directory, "synthesize", force=force) as stage:
            folder = stage / "synthesized"
            folder.mkdir()
            for table in self.tables:
                (folder / f"{table.name}.json").write_text(json.dumps(table.to_dict(), indent=2) + "\n",
                                                           encoding="utf-8")
            (stage / "synthesis.json").write_text(json.dumps(self._doc, indent=2) + "\n", encoding="utf-8")
            write_synthesis_html(self._doc, stage)

    def text(self, report_dir: str = "reports") -> str:
        """What ``verify synthesize`` prints, naming the files under ``report_dir``."""
        doc = self._doc
        lines = [f"family {doc['family']!r}: {doc['family_size']} tables; {', '.join(doc['properties'])} for "
                 f"every swarm of n <= {doc['max_robots']} ({doc['scheduler']}, {doc['agreement']})",
                 f"{doc['checked']} candidates checked, {doc['clauses']} clauses learned, {doc['seconds']:.1f} s: "
                 + ("complete" if self.complete else "stopped at --limit (incomplete)"),
                 f"{doc['working_tables']} working tables in {len(doc['working'])} classes "
                 f"(a class: the moves on the views its swarms reach; the rest do not matter up to n = "
                 f"{doc['max_robots']}), written to {report_dir}/synthesized/ and {report_dir}/synthesis.html",
                 f"the base table {doc['base']!r}: " + (f"works, in class {doc['base_class']}" if doc["base_class"]
                                                       else "not among them" + ("" if self.complete else " yet")),
                 ""]
        if not doc["working"]:
            lines.append("no table of the family works" if self.complete else "none found yet")
            return "\n".join(lines)
        lines.append(f"{'class':<16} {'tables':>24} {'moving views':>13}  worst epochs per n")
        for w in doc["working"][:30]:
            epochs = " ".join("-" if e is None else str(e) for e in (w["worst_epochs"] or []))
            lines.append(f"{w['name']:<16} {w['tables']:>24} {w['moving_views']:>13}  {epochs}")
        if len(doc["working"]) > 30:
            lines.append(f"... and {len(doc['working']) - 30} more classes (see {report_dir}/synthesis.json)")
        return "\n".join(lines)

    def __repr__(self) -> str:
        d = self._doc
        return (f"<SynthesisResult of {d['family']!r}: {d['working_tables']} working tables in "
                f"{len(d['working'])} classes, n <= {d['max_robots']}{'' if self.complete else ', incomplete'}>")

    def _repr_html_(self) -> str:
        d = self._doc
        rows = [(escape(w["name"]), w["tables"], w["moving_views"],
                 escape(" ".join("-" if e is None else str(e) for e in (w["worst_epochs"] or []))))
                for w in d["working"][:30]]
        more = " (the first 30 shown; all in .to_json())" if len(d["working"]) > 30 else ""
        base = f"works, in class {d['base_class']}" if d["base_class"] else "not among the working tables"
        return html_result("complete" if self.complete else "incomplete (stopped at its limit)",
                            f"family {d['family']!r}, {', '.join(d['properties'])} for every swarm of n <= "
                            f"{d['max_robots']} ({d['scheduler']}, {d['agreement']}): {d['working_tables']} working "
                            f"tables in {len(d['working'])} classes{more}",
                            ("class", "tables", "moving views", "worst epochs per n"), rows,
                            f"the base table {d['base']!r}: {base}; each class's table: .tables",
                            "complete" if self.complete else "incomplete")


def _family(family):
    from ..world.families import family_of, resolve_family
    return family_of(family, "family") if isinstance(family, dict) else resolve_family(str(family))


def synthesize(family, *, max_robots: int, properties: Iterable[str] = ("P1", "P2", "P3"),
               scheduler: str = "ssync", agreement: str = "one-axis", multiplicity: bool = False,
               engine: str | None = None, limit: int | None = None,
               progress: Callable[[int, int, int], None] | None = None) -> SynthesisResult:
    """Every table of a family for which ``properties`` hold for every swarm of n <=
    ``max_robots`` (``verify synthesize``; needs python-sat).

    Parameters
    ----------
    family : {"no-up", "all"}, path or dict
        A built-in family, a family file, or its document
        (``{"base": "paper", "free": {"001100": ["S", "SE", "stay"]}, "mirror": true}``).
    limit : int, optional
        Stop after this many candidates (the result is then not :attr:`~SynthesisResult.complete`).
    progress : callable, optional
        Called after each candidate as ``progress(checked, working classes, clauses)``.

    The other parameters are those of :func:`check`.

    Raises
    ------
    InputError
        A bad family, or python-sat is missing.
    SearchIncomplete
        A candidate's check did not finish (interrupted).

    Examples
    --------
    >>> import verifier
    >>> family = {"name": "se", "base": "paper", "free": {"001000": ["SE", "S", "stay"]}, "mirror": True}
    >>> found = verifier.synthesize(family, max_robots=3)
    >>> [t.to_dict()["rules"]["001000"] for t in found.tables]
    ['SE']
    """
    try:
        import pysat  # noqa: F401 - only to say what is missing
    except ImportError:
        raise InputError("verify synthesize: needs python-sat: pip install -e '.[synthesize]'") from None
    from ..studies.synthesize import CheckSettings, synthesis_document
    from ..studies.synthesize import synthesize as search
    check_model(scheduler, agreement)
    settings = CheckSettings(max_robots, checked_properties(properties), scheduler, agreement, multiplicity,
                             engine or "compiled")
    report = (lambda s: progress(s.checked, len(s.working), s.clauses)) if progress else None
    started, chosen = started_now(), _family(family)
    doc = synthesis_document(search(chosen, settings, limit=limit, progress=report))
    doc["provenance"] = provenance(chosen.base, started)
    return SynthesisResult(doc)
