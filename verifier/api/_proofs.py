"""``verifier.prove``: every claim for every n, by cutoff arguments and chains."""

from __future__ import annotations

import json
from html import escape
from pathlib import Path

from ..errors import InputError
from ..reports.proofs import proof_graph
from ..traces.provenance import provenance, stamp, started_now
from ..world.rules import RuleTable
from ._shared import Study, check_model, coloured, html_result
from ._trace import Trace


class ProofResult(Study):
    """The outcome of :func:`prove`: per property its verdict for every n."""

    def __init__(self, doc: dict, verdicts: dict, table: RuleTable):
        super().__init__(doc)
        self._verdicts = verdicts
        self._table = table

    @property
    def statuses(self) -> dict[str, str]:
        """Property id -> ``proven``, ``violated``, ``inconclusive`` or ``bounded``."""
        return {pid: v.status for pid, v in self._verdicts.items()}

    @property
    def traces(self) -> dict[str, Trace]:
        """Property id -> the replayed counterexample from a patch, for every violated one."""
        return {pid: Trace(v.trace) for pid, v in self._verdicts.items() if v.trace}

    def write_reports(self, directory: str | Path, *, force: bool = False) -> None:
        """Write ``prove.json``, ``prove.html`` and, per violation, its trace files under
        ``prove/`` into the report folder ``directory``, as :meth:`Result.write_reports` does
        (same rules, same errors)."""
        from ..reports.folder import ReportFolder
        from ..reports.proofs import prove_html
        from ..reports.summary import write_trace
        with ReportFolder(directory, "prove", force=force) as stage:
            (stage / "prove").mkdir()
            for pid, v in self._verdicts.items():
                if v.trace:
                    write_trace(v.trace, stage / self._doc["properties"][pid]["trace"][:-len(".json")])
            (stage / "prove.json").write_text(json.dumps(self._doc, indent=2) + "\n", encoding="utf-8")
            traces = {pid: v.trace for pid, v in self._verdicts.items() if v.trace}
            (stage / "prove.html").write_text(prove_html(self._doc, traces), encoding="utf-8")

    def write_certificate(self, path: str | Path, *, limit: int | None = None) -> None:
        """Write the certificate of this proof to ``path`` (``verify prove --certificate``):
        the table, the setting and every argument's patches or cases with their outcomes,
        for ``verify prove --check`` (:mod:`verifier.studies.certificate`). ``limit`` is the
        most patches an argument lists one by one (default
        :data:`~verifier.studies.certificate.EXPLICIT_LIMIT`); above it, their count and digest."""
        from ..studies.certificate import EXPLICIT_LIMIT, certificate, write_certificate
        d = self._doc
        doc = certificate(self._table, self._verdicts, scheduler=d["scheduler"], agreement=d["agreement"],
                          multiplicity=d["multiplicity"], limit=EXPLICIT_LIMIT if limit is None else limit)
        doc["provenance"] = d["provenance"]
        write_certificate(doc, path)

    def markdown(self) -> str:
        """The proof as a Markdown page that reads like the paper's (``verify prove --markdown``,
        docs/proof.md): every argument's statement, premises, what it checked and its status."""
        from ..reports.proofs import proof_markdown
        from ..studies.locality import statements
        return proof_markdown(self._doc, statements())

    def write_markdown(self, path: str | Path) -> None:
        """Write :meth:`markdown` to ``path``; a file there that the tool did not write is
        refused (``InputError``) and left as it is."""
        from ..reports.proofs import check_markdown_path
        check_markdown_path(path)
        Path(path).write_text(self.markdown(), encoding="utf-8")

    def text(self, report_dir: str = "reports") -> str:
        """What ``verify prove`` prints, naming the trace files under ``report_dir``."""
        doc = self._doc
        robots = "with multiplicity" if doc["multiplicity"] else "on distinct vertices"
        lines = [f"algorithm {doc['algorithm']!r}, scheduler {doc['scheduler']}, agreement {doc['agreement']}, "
                 f"initial robots {robots}: every n, by cutoff arguments and chains", "",
                 f"{'property':<12} {'claim':<17} {'status':<13} {'cutoff':>6} {'patches':>8}  argument"]
        for pid, p in doc["properties"].items():
            cutoff = "-" if p["cutoff"] is None else str(p["cutoff"])
            lines.append(f"{pid:<12} {p['claim']:<17} {p['status']:<13} {cutoff:>6} {p['patches']:>8}  "
                         f"{p['argument']}")
            if p["trace"]:
                lines.append(f"{'':<12} counterexample from a patch of n = {p['n']}: {report_dir}/{p['trace']}")
            if p.get("lower_bound"):
                lines.append(f"{'':<12} worst-case epochs >= {p['lower_bound']} for every n (witnesses: "
                             f"{', '.join(p['witnesses'])})" + (f", <= {p['bound']}" if p["bound"] else ""))
            if p["parts"]:
                lines.append(f"{'':<12} half-planes: " + "; ".join(f"{k} {s}" for k, s in p["parts"].items()))
            if p["reason"]:
                lines.append(f"{'':<12} {p['reason']}")
        lines += ["", "Proof graph (a proven claim <= the claims its argument uses):"]
        lines += [f"  {edge}" for edge in proof_graph(doc)]
        lines += ["", doc["summary_line"]]
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"<ProofResult of {self._doc['algorithm']!r}: {self._doc['summary_line']}>"

    def _repr_html_(self) -> str:
        d = self._doc
        statuses = {p["status"] for p in d["properties"].values()}
        verdict = next((s for s in ("violated", "inconclusive") if s in statuses), "proven where local")
        rows = [(escape(pid), escape(p["claim"]), coloured(p["status"]), "-" if p["cutoff"] is None else p["cutoff"],
                 p["patches"], f"<code>{escape(f'.traces[{pid!r}]')}</code>" if p["trace"]
                 else escape(p["reason"] or p["argument"]))
                for pid, p in d["properties"].items()]
        return html_result(verdict, f"algorithm {d['algorithm']!r}, {d['scheduler']}, {d['agreement']}, every n "
                            "by cutoff arguments and chains (bounded: no argument applies)",
                            ("property", "claim", "every n", "cutoff", "patches", "counterexample or argument"),
                            rows, d["summary_line"], "proven" if verdict == "proven where local" else None)


def _proof_document(table: RuleTable, verdicts: dict, scheduler: str, agreement: str,
                    multiplicity: bool) -> dict:
    """The ``verify prove --json`` document; a violation's trace is named by its path in
    the report directory."""
    from ..properties.catalog import PROPERTIES
    from ..studies.locality import every_n_line
    claims = {p.id: p.lemma for p in PROPERTIES} | dict.fromkeys(("P3-deadlock", "P3-gathered", "P3-livelock"),
                                                                  "Theorem 2")
    properties = {}
    for pid, v in verdicts.items():
        properties[pid] = {"status": v.status, "claim": claims[pid], "cutoff": v.cutoff, "patches": v.patches,
                           "trace": f"prove/{pid}-n{v.trace['n']}.json" if v.trace else None,
                           "n": v.trace["n"] if v.trace else None, "argument": v.argument, "reason": v.reason,
                           "premises": list(v.premises) if v.status == "proven" else [],
                           "parts": v.parts, "bound": v.bound, "lower_bound": v.lower,
                           "witnesses": list(v.witnesses)}
    return {"algorithm": table.name, "scheduler": scheduler, "agreement": agreement,
            "multiplicity": multiplicity, "properties": properties,
            "summary_line": every_n_line({pid: v.status for pid, v in verdicts.items()},
                                         (verdicts["P4"].lower, verdicts["P4"].bound))}


def prove(table="paper", *, scheduler: str = "ssync", agreement: str = "one-axis",
          multiplicity: bool = False) -> ProofResult:
    """Every property for every n (``verify prove``): each property's cutoff, its patches,
    and ``proven``, ``violated`` (a replayed counterexample from a patch), ``inconclusive``
    or ``bounded`` (:mod:`verifier.studies.locality`); the claims argued by chains (P2 by
    half-planes, P3's livelock half by a potential, P4's bound) list their premises.

    Parameters
    ----------
    table : {"paper"}, path, dict or RuleTable
    scheduler : {"ssync", "fsync"}
    agreement : {"one-axis", "two-axis", "direction-only"}
    multiplicity : bool
        Patches with several robots on a vertex count as initial configurations.

    Raises
    ------
    InputError
        ``scheduler`` is ``async``: a robot may act on a stale view, so nothing is local.

    Examples
    --------
    >>> import verifier
    >>> proof = verifier.prove("paper")
    >>> proof.statuses["L2"], proof.statuses["P3"], proof.statuses["P5"]
    ('proven', 'proven', 'proven')
    >>> verifier.prove("paper", agreement="direction-only").traces["P1e"].n
    4
    """
    from ..studies.locality import prove as judge
    rules = RuleTable.resolve(table)
    check_model(scheduler, agreement)
    if scheduler == "async":
        raise InputError("verify prove: no cutoff arguments under async, whatever the Look (atomic, interval or "
                         "sweep): a robot may move on a stale view, or on a composite view that no configuration "
                         "held, so no violation is local; use --scheduler ssync or fsync")
    started = started_now()
    verdicts = judge(rules, scheduler=scheduler, agreement=agreement, multiplicity=multiplicity)
    doc = _proof_document(rules, verdicts, scheduler, agreement, multiplicity)
    doc["provenance"] = provenance(rules, started)
    stamp([v.trace for v in verdicts.values() if v.trace], doc["provenance"])
    return ProofResult(doc, verdicts, rules)
