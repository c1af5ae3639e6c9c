"""verify mutants, impossibility and export-promela: studies beyond one run."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from tqdm import tqdm

from .. import RuleTable, impossibility, mutants
from ..errors import ExitCode, InputError
from ..studies.promela import promela_model
from ..world.rules import is_invariant
from .common import Parser, agreement_option, algorithm_option, config_option, model_options, robots_of


def cmd_mutants(args) -> int:
    found = mutants(
        args.algorithm, max_robots=args.max_robots, properties=args.properties, scheduler=args.scheduler,
        agreement=args.agreement, multiplicity=args.multiplicity, engine=args.engine, look=args.look,
        progress=lambda items: tqdm(items, desc="mutants", disable=None, file=sys.stderr, leave=False))
    print(json.dumps(found.to_json(), indent=2) if args.json else found.text())
    return ExitCode.HOLDS


def mutants_parser() -> Parser:
    p = Parser(prog="verify mutants", description="Check every mirror-invariant single-view mutant: "
                "each until every checked property is violated or N is reached.")
    model_options(p, "check only these, one column each",
                   "the exploration engine; results do not depend on it", look=True)
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    return p


def cmd_impossibility(args) -> int:
    found = impossibility()
    print(json.dumps(found.to_json(), indent=2) if args.json else found.text())
    return ExitCode.HOLDS if found.confirmed else ExitCode.VIOLATED


def impossibility_parser() -> Parser:
    p = Parser(prog="verify impossibility",
                description="Theorem 1 by exhaustion over every two-robot table under FSYNC.")
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    return p


def cmd_export_promela(args) -> int:
    table = RuleTable.resolve(args.algorithm)
    if not is_invariant(table, args.agreement):
        raise InputError(f"verify export-promela: table {table.name!r} is not frame-invariant under "
                         f"{args.agreement}; only such tables are exported")
    robots = robots_of("verify export-promela", args.config)
    text = promela_model(table, robots)
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
        print(f"wrote {args.output}: {len(robots)} robots; run: spin -a {args.output} && "
              f"gcc -O2 -DSAFETY -o pan pan.c && ./pan")
    else:
        print(text, end="")
    return ExitCode.HOLDS


def promela_parser() -> Parser:
    p = Parser(prog="verify export-promela",
                description="Write a Promela model of one initial configuration under SSYNC (P1 and "
                            "permanent gathering asserted), for SPIN; the table must be frame-invariant "
                            "under the agreement level.")
    config_option(p)
    algorithm_option(p)
    agreement_option(p)
    p.add_argument("--output", "-o", metavar="FILE.pml", help="write the model here (default: stdout)")
    return p
