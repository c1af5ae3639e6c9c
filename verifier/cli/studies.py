"""verify mutants, impossibility and export-promela: studies beyond one run."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from tqdm import tqdm

from ..errors import ExitCode, InputError
from ..grid import AGREEMENT_FRAMES, MOVE_NAMES, is_connected, parse_view_key
from ..impossibility import impossibility
from ..mutants import mutants_document, mutants_text
from ..picture import LEGEND, side_by_side, view_picture
from ..promela import parse_configuration, promela_model
from ..rules import is_invariant, resolve_table
from .common import _model_options, _Parser


def cmd_mutants(args) -> int:
    base = resolve_table(args.algorithm)
    doc = mutants_document(
        base, max_robots=args.max_robots, properties=args.properties, scheduler=args.scheduler,
        agreement=args.agreement, multiplicity=args.multiplicity, engine=args.engine,
        progress=lambda mutants: tqdm(mutants, desc="mutants", disable=None, file=sys.stderr, leave=False))
    print(json.dumps(doc, indent=2) if args.json else mutants_text(doc))
    return ExitCode.HOLDS


def _mutants_parser() -> _Parser:
    p = _Parser(prog="verify mutants", description="Check every mirror-invariant single-view mutant: "
                "each until every checked property is violated or N is reached.")
    _model_options(p, "one column each", "the exploration engine (default compiled); results do not depend on it")
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    return p


def cmd_impossibility(args) -> int:
    doc = impossibility()
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(f"Two adjacent robots, FSYNC, every frame pair and start: "
              f"{doc['total_tables']} tables over the six one-neighbour views (the empty view stays).")
        for level in ("direction-only", "one-axis", "two-axis"):
            print(f"  {level:<15} {doc['working'][level]:>7} tables gather in every case")
        print()
        shown = [e for e in doc["examples"] if e["agreement"] == "one-axis" and e["works"]]
        print(f"{len(shown)} working one-axis tables ({LEGEND}):")
        for e in shown:
            blocks = [view_picture(parse_view_key(k), MOVE_NAMES.index(m)) for k, m in e["table"].items()]
            print()
            for line in side_by_side(blocks, per_row=6):
                print(line)
        failing = next(e for e in doc["examples"] if e["agreement"] == "direction-only")
        print(f"A direction-only failure: table {failing['table']}, frames {failing['frames']}, "
              f"B at {failing['start']} of A: {failing['failure']}.")
        verdict = "confirmed" if doc["theorem_1_confirmed"] else "REFUTED"
        print(f"Result: Theorem 1 {verdict}: {doc['working']['direction-only']} tables gather without "
              f"agreement on an axis's orientation.")
    return ExitCode.HOLDS if doc["theorem_1_confirmed"] else ExitCode.VIOLATED


def _impossibility_parser() -> _Parser:
    p = _Parser(prog="verify impossibility",
                description="Theorem 1 by exhaustion over every two-robot table under FSYNC.")
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    return p


def cmd_export_promela(args) -> int:
    table = resolve_table(args.algorithm)
    if not is_invariant(table, args.agreement):
        raise InputError(f"verify export-promela: table {table.name!r} is not frame-invariant under "
                         f"{args.agreement}; only such tables are exported")
    try:
        robots = parse_configuration(args.config)
    except ValueError as exc:
        raise InputError(f"verify export-promela: --config: {exc}") from None
    if not is_connected(set(robots)):
        raise InputError("verify export-promela: --config is not connected")
    text = promela_model(table, robots)
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
        print(f"wrote {args.output}: {len(robots)} robots; run: spin -a {args.output} && "
              f"gcc -O2 -DSAFETY -o pan pan.c && ./pan")
    else:
        print(text, end="")
    return ExitCode.HOLDS


def _promela_parser() -> _Parser:
    p = _Parser(prog="verify export-promela",
                description="Write a Promela model of one initial configuration under SSYNC (P1 and "
                            "permanent gathering asserted), for SPIN.")
    p.add_argument("--config", required=True, metavar="C,H;C,H[,COUNT];...",
                   help="the robots' vertices in doubled coordinates, e.g. '0,0;0,2;1,1'")
    p.add_argument("--algorithm", default="paper", metavar="paper|FILE.json")
    p.add_argument("--agreement", default="one-axis", choices=tuple(AGREEMENT_FRAMES))
    p.add_argument("--output", "-o", metavar="FILE.pml")
    return p
