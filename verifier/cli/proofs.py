"""verify prove: the properties that cutoff arguments settle for every n (:mod:`verifier.locality`)."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import ExitCode, InputError
from ..grid import AGREEMENT_FRAMES
from ..locality import every_n_line, prove
from ..properties import PROPERTIES
from ..report import write_trace
from ..rules import resolve_table
from .common import _Parser

_CLAIMS = {p.id: p.lemma for p in PROPERTIES} | {"P3-deadlock": "Theorem 2", "P3-gathered": "Theorem 2"}


def prove_document(table, verdicts, scheduler: str, agreement: str, multiplicity: bool) -> dict:
    """The JSON document of ``verify prove``; a violation's trace is named by its path in
    the report directory."""
    properties = {}
    for pid, v in verdicts.items():
        properties[pid] = {"status": v.status, "claim": _CLAIMS[pid], "cutoff": v.cutoff, "patches": v.patches,
                           "trace": f"prove/{pid}-n{v.trace['n']}.json" if v.trace else None,
                           "n": v.trace["n"] if v.trace else None, "argument": v.argument, "reason": v.reason}
    return {"algorithm": table.name, "scheduler": scheduler, "agreement": agreement,
            "multiplicity": multiplicity, "properties": properties,
            "summary_line": every_n_line({pid: v.status for pid, v in verdicts.items()})}


def write_proof(doc: dict, verdicts, directory: str | Path):
    """``prove.json`` and, per violation, its trace files under ``prove/``."""
    directory = Path(directory)
    folder = directory / "prove"
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("*-n*.*"):
        old.unlink()
    for pid, v in verdicts.items():
        if v.trace:
            write_trace(v.trace, directory / doc["properties"][pid]["trace"][:-len(".json")])
    (directory / "prove.json").write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")


def prove_text(doc: dict, report_dir: str) -> str:
    robots = "with multiplicity" if doc["multiplicity"] else "on distinct vertices"
    lines = [f"algorithm {doc['algorithm']!r}, scheduler {doc['scheduler']}, agreement {doc['agreement']}, "
             f"initial robots {robots}: every n, by cutoff arguments", "",
             f"{'property':<12} {'claim':<17} {'status':<13} {'cutoff':>6} {'patches':>8}  argument"]
    for pid, p in doc["properties"].items():
        cutoff = "-" if p["cutoff"] is None else str(p["cutoff"])
        lines.append(f"{pid:<12} {p['claim']:<17} {p['status']:<13} {cutoff:>6} {p['patches']:>8}  {p['argument']}")
        if p["trace"]:
            lines.append(f"{'':<12} counterexample from a patch of n = {p['n']}: {report_dir}/{p['trace']}")
        if p["reason"]:
            lines.append(f"{'':<12} {p['reason']}")
    lines += ["", doc["summary_line"]]
    return "\n".join(lines)


def cmd_prove(args) -> int:
    table = resolve_table(args.algorithm)
    if args.scheduler == "async":
        raise InputError("verify prove: no cutoff arguments under async (a robot may move on a stale view); "
                         "use --scheduler ssync or fsync")
    verdicts = prove(table, scheduler=args.scheduler, agreement=args.agreement, multiplicity=args.multiplicity)
    doc = prove_document(table, verdicts, args.scheduler, args.agreement, args.multiplicity)
    write_proof(doc, verdicts, args.report_dir)
    print(json.dumps(doc, indent=2) if args.json else prove_text(doc, args.report_dir))
    violated = any(v.status == "violated" for v in verdicts.values())
    return ExitCode.VIOLATED if violated else ExitCode.HOLDS


def _prove_parser() -> _Parser:
    p = _Parser(prog="verify prove", description="Prove for every n the properties whose violation is "
                "local: check every patch up to each property's cutoff (exit 1 if a patch is a "
                "counterexample, 0 otherwise: read each status).")
    p.add_argument("--algorithm", default="paper", metavar="paper|FILE.json")
    p.add_argument("--scheduler", default="ssync", choices=("ssync", "fsync", "async"))
    p.add_argument("--agreement", default="one-axis", choices=tuple(AGREEMENT_FRAMES))
    p.add_argument("--multiplicity", action="store_true",
                   help="patches with several robots on a vertex are initial configurations too")
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    p.add_argument("--report-dir", default="reports", metavar="DIR",
                   help="write DIR/prove.json and each counterexample under DIR/prove/")
    return p
