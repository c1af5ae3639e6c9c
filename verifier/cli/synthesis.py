"""verify synthesize: every table of a family that works up to N robots."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from tqdm import tqdm

from ..errors import ExitCode, InputError
from ..families import BUILT_IN, resolve_family
from ..rules import parse_table, table_document
from ..synthesis_report import write_synthesis_html
from ..synthesize import CheckSettings, synthesis_document, synthesize
from .common import _model_options, _Parser, _positive


def cmd_synthesize(args) -> int:
    try:
        import pysat  # noqa: F401 - only to say what is missing
    except ImportError:
        raise InputError("verify synthesize: needs python-sat: pip install -e '.[synthesize]'") from None
    family = resolve_family(args.family)
    settings = CheckSettings(args.max_robots, tuple(args.properties), args.scheduler, args.agreement,
                             args.multiplicity, args.engine)
    bar = tqdm(desc="candidates", unit=" tables", disable=None, file=sys.stderr, leave=False)

    def progress(synthesis):
        bar.update(1)
        bar.set_postfix_str(f"working {len(synthesis.working)} clauses {synthesis.clauses}", refresh=False)
    try:
        with bar:
            result = synthesize(family, settings, limit=args.limit, progress=progress)
    except KeyboardInterrupt:
        print("incomplete: interrupted", file=sys.stderr)
        return ExitCode.INCOMPLETE
    doc = synthesis_document(result)
    folder = Path(args.report_dir) / "synthesized"
    folder.mkdir(parents=True, exist_ok=True)
    for w in doc["working"]:
        # Through the parser: what is written is a valid rule table.
        table = parse_table(json.dumps({"name": w["name"], "rules": w["rules"]}), w["name"])
        (folder / f"{w['name']}.json").write_text(json.dumps(table_document(table), indent=2) + "\n",
                                                  encoding="utf-8")
    (Path(args.report_dir) / "synthesis.json").write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    write_synthesis_html(doc, Path(args.report_dir))
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(_text(doc, args.report_dir))
    return ExitCode.HOLDS if doc["status"] == "complete" else ExitCode.INCOMPLETE


def _text(doc: dict, report_dir: str) -> str:
    lines = [f"family {doc['family']!r}: {doc['family_size']} tables; {', '.join(doc['properties'])} for every "
             f"swarm of n <= {doc['max_robots']} ({doc['scheduler']}, {doc['agreement']})",
             f"{doc['checked']} candidates checked, {doc['clauses']} clauses learned, {doc['seconds']:.1f} s: "
             + ("complete" if doc["status"] == "complete" else "stopped at --limit (incomplete)"),
             f"{doc['working_tables']} working tables in {len(doc['working'])} classes "
             f"(a class: the moves on the views its swarms reach; the rest do not matter up to n = "
             f"{doc['max_robots']}), written to {report_dir}/synthesized/ and {report_dir}/synthesis.html",
             f"the base table {doc['base']!r}: " + (f"works, in class {doc['base_class']}" if doc["base_class"]
                                                   else "not among them" + (" yet" if doc["status"] != "complete"
                                                                            else "")), ""]
    if not doc["working"]:
        lines.append("no table of the family works" if doc["status"] == "complete" else "none found yet")
        return "\n".join(lines)
    lines.append(f"{'class':<16} {'tables':>24} {'moving views':>13}  worst epochs per n")
    for w in doc["working"][:30]:
        epochs = " ".join("-" if e is None else str(e) for e in (w["worst_epochs"] or []))
        lines.append(f"{w['name']:<16} {w['tables']:>24} {w['moving_views']:>13}  {epochs}")
    if len(doc["working"]) > 30:
        lines.append(f"... and {len(doc['working']) - 30} more classes (see {report_dir}/synthesis.json)")
    return "\n".join(lines)


def _synthesize_parser() -> _Parser:
    p = _Parser(prog="verify synthesize", description="Every table of a family for which the chosen "
                "properties hold for every swarm of up to N robots (counterexample-guided, python-sat).")
    _model_options(p, "default P1,P2,P3 (the paper's claims)", "the exploration engine (default compiled)")
    p.set_defaults(properties=("P1", "P2", "P3"))
    p.add_argument("--family", required=True, metavar="FILE|" + "|".join(BUILT_IN))
    p.add_argument("--limit", type=_positive, default=None, metavar="M",
                   help="stop after M candidates (incomplete, exit 3)")
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    p.add_argument("--report-dir", default="reports", metavar="DIR")
    return p
