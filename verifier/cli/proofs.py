"""verify prove: the claims that cutoff arguments and chains settle for every n (:mod:`verifier.studies.locality`)."""

from __future__ import annotations

from .. import prove
from ..errors import ExitCode, InputError
from ..reports.proofs import check_markdown_path
from ..studies.certificate import check_certificate_path
from ..studies.certificate_check import check_certificate
from .common import (
    Parser,
    agreement_option,
    algorithm_option,
    check_report_folder,
    look_type,
    publish,
    report_options,
    scheduler_option,
)


def cmd_prove(args) -> int:
    if args.check:
        if args.certificate:
            raise InputError("verify prove: --check reads a certificate and --certificate writes one: give one")
        # The checker reads the setting from the file; it proves nothing itself.
        print(check_certificate(args.check))
        return ExitCode.HOLDS
    check_report_folder(args, "prove")
    if args.certificate:
        check_certificate_path(args.certificate)
    if args.markdown:
        check_markdown_path(args.markdown)
    if args.look != "atomic" and args.scheduler != "async":
        raise InputError(f"verify prove: --look {args.look} needs --scheduler async")
    proof = prove(args.algorithm, scheduler=args.scheduler, agreement=args.agreement,
                  multiplicity=args.multiplicity)
    if args.certificate:
        proof.write_certificate(args.certificate)
    if args.markdown:
        proof.write_markdown(args.markdown)
    publish(proof, args, "prove.html")
    if args.certificate and not args.json:
        print(f"certificate: {args.certificate}")
    if args.markdown and not args.json:
        print(f"proof page: {args.markdown}")
    return ExitCode.VIOLATED if "violated" in proof.statuses.values() else ExitCode.HOLDS


def prove_parser() -> Parser:
    p = Parser(prog="verify prove", description="Prove for every n the properties whose violation is "
                "local, by checking every patch up to each property's cutoff, and P2, P3 and P4's bound "
                "by chains of them, each with its premises (exit 1 if a patch is a counterexample, 0 "
                "otherwise: read each status).")
    algorithm_option(p)
    # async and --look are offered only to be refused with the reason (verifier.prove): a robot may
    # move on a stale view, or on a composite view no configuration held, so no violation is local.
    scheduler_option(p)
    p.add_argument("--look", type=look_type, default="atomic", metavar="atomic|interval|sweep:ORDER",
                   help="ASYNC's Look model; no Look has a cutoff argument (verify prove refuses async)")
    agreement_option(p)
    p.add_argument("--multiplicity", action="store_true",
                   help="patches with several robots on a vertex are initial configurations too")
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    p.add_argument("--certificate", metavar="FILE",
                   help="also write what was checked (the table, every argument's patches and outcomes) to FILE")
    p.add_argument("--markdown", metavar="FILE",
                   help="also write the proof as a Markdown page (each argument's statement, premises, what it "
                        "checked and its status; docs/proof.md) to FILE")
    p.add_argument("--check", metavar="FILE",
                   help="only re-validate the certificate FILE with the independent checker: one line, exit 0 "
                        "if valid, 2 if not (the other options are not read)")
    report_options(p, "prove.json, prove.html and each counterexample under prove/")
    return p
