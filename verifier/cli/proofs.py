"""verify prove: the properties that cutoff arguments settle for every n (:mod:`verifier.locality`)."""

from __future__ import annotations

import json

from .. import prove
from ..errors import ExitCode
from ..grid import AGREEMENT_FRAMES
from .common import _check_report_folder, _Parser, _report_options


def cmd_prove(args) -> int:
    _check_report_folder(args, "prove")
    proof = prove(args.algorithm, scheduler=args.scheduler, agreement=args.agreement,
                  multiplicity=args.multiplicity)
    proof.write_reports(args.report_dir, force=args.force)
    print(json.dumps(proof.to_json(), indent=2) if args.json else proof.text(args.report_dir))
    return ExitCode.VIOLATED if "violated" in proof.statuses.values() else ExitCode.HOLDS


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
    _report_options(p, "prove.json and each counterexample under prove/")
    return p
