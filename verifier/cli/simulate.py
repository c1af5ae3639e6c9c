"""verify simulate: random and adversarial schedules on large swarms (verifier.studies.simulate)."""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

from tqdm import tqdm

from .. import RuleTable
from ..errors import ExitCode, InputError
from ..reports.folder import ReportFolder
from ..studies.simulate import ADVERSARIES, SCHEDULERS, STARTS, simulate
from ..traces.provenance import provenance, stamp, started_now
from .common import Parser, agreement_option, algorithm_option, positive_int, report_options, scheduler_option

#: The most robots a simulation takes: a round costs O(n log n), a trace O(n) per step.
MAX_SWARM = 100_000
#: The most rounds per run: a vertex key holds |h| < 2**31 (verifier.studies.simulate).
MAX_STEPS = 10_000_000


def _bounded(limit: int):
    def parse(text: str) -> int:
        value = positive_int(text)
        if value > limit:
            raise argparse.ArgumentTypeError(f"{value} is above {limit:,}".replace(",", "_"))
        return value
    return parse


def _seed(text: str) -> int:
    """A seed: a whole number, 0 or more (numpy's SeedSequence takes no negative one)."""
    if not re.fullmatch(r"[0-9]+", text):
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number 0 or more")
    return int(text)


def _adversary(words: list[str]) -> tuple[str, int]:
    """``random``, ``greedy-slow`` or ``beam [K]`` (K defaults to 4)."""
    name, *rest = words
    if name not in ADVERSARIES:
        raise InputError(f"verify simulate: --adversary: {name!r} is not one of {', '.join(ADVERSARIES)}")
    if name != "beam" and rest:
        raise InputError(f"verify simulate: --adversary {name} takes no width")
    if len(rest) > 1:
        raise InputError("verify simulate: --adversary beam takes one width, K")
    try:
        width = _bounded(64)(rest[0]) if rest else 4
    except argparse.ArgumentTypeError as exc:
        raise InputError(f"verify simulate: --adversary beam: {exc}") from None
    return name, width


def simulate_parser() -> Parser:
    p = Parser(prog="verify simulate",
               description="Random and adversarial schedules on swarms of 10 to 1000 robots and more, every "
                           "property a run can show checked along each run; violations and the run with the "
                           "most epochs are written as traces that verify replay re-checks. Finds "
                           "counterexamples and lower bounds on the worst case; proves nothing.")
    p.add_argument("--robots", type=_bounded(MAX_SWARM), metavar="N",
                   help="the number of robots (required unless --starts is a file)")
    p.add_argument("--starts", default="random", metavar="random|line|diagonal|FILE",
                   help="random: an Eden cluster grown from the origin (each step a uniformly drawn empty "
                        "vertex beside the cluster; not uniform over configurations) with random frames; "
                        "line: a vertical line; diagonal: the (-i, i) line; FILE: one configuration in "
                        "--config syntax (c,h;c,h;...)")
    p.add_argument("--runs", type=_bounded(10**6), default=10, metavar="R", help="the number of runs")
    p.add_argument("--runs-per-start", type=positive_int, default=4, metavar="K",
                   help="with random starts, this many consecutive runs share one start (P5 compares them)")
    p.add_argument("--seed", type=_seed, default=0, metavar="S",
                   help="the seed of every random choice (default 0): the same seed gives the same runs and the same JSON")
    p.add_argument("--adversary", nargs="+", default=["random"], metavar=("random|greedy-slow|beam", "K"),
                   help="random: a uniformly random non-empty subset each round (ASYNC: a uniformly random "
                        "event among those that change something); greedy-slow: the free stayers and one "
                        "mover per round (ASYNC: its Look and Move), keeping the top layer high; beam K: a "
                        "beam search over epochs keeping the K slowest (K defaults to 4)")
    scheduler_option(p, SCHEDULERS)
    agreement_option(p)
    algorithm_option(p)
    p.add_argument("--max-steps", type=_bounded(MAX_STEPS), default=100_000, metavar="M",
                   help="rounds (ASYNC: events) per run before it is given up as not gathered (exit 3)")
    report_options(p, "simulate.json and the traces (simulate/*.json)")
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    return p


def cmd_simulate(args) -> int:
    adversary, width = _adversary(args.adversary)
    if args.starts not in STARTS and not Path(args.starts).is_file():
        raise InputError(f"verify simulate: --starts {args.starts}: neither {', '.join(STARTS)} nor a file")
    table = RuleTable.resolve(args.algorithm)
    folder = ReportFolder(args.report_dir, "simulate", force=args.force)
    folder.check()
    started = started_now()
    found = simulate(table, robots=args.robots, starts=args.starts, runs=args.runs, seed=args.seed,
                     adversary=adversary, beam=width, scheduler=args.scheduler, agreement=args.agreement,
                     max_steps=args.max_steps, runs_per_start=args.runs_per_start,
                     progress=lambda items: tqdm(items, desc="runs", disable=None, file=sys.stderr, leave=False))
    doc = found.document
    stamp(found.traces.values(), provenance(table, started))
    with folder as stage:
        (stage / "simulate").mkdir()
        for rel, trace in found.traces.items():
            (stage / rel).write_text(json.dumps(trace, indent=1) + "\n", encoding="utf-8")
        (stage / "simulate.json").write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    print(json.dumps(doc, indent=2) if args.json else _text(doc, args.report_dir))
    if doc["status"] == "violated":
        return ExitCode.VIOLATED
    return ExitCode.INCOMPLETE if doc["status"] == "incomplete" else ExitCode.HOLDS


def _text(doc: dict, report_dir: str) -> str:
    epochs = doc["epochs"]
    adversary = doc["adversary"] + (f" {doc['beam']}" if doc["beam"] else "")
    lines = [f"algorithm {doc['algorithm']!r}, scheduler {doc['scheduler']}, agreement {doc['agreement']}, "
             f"{doc['robots']} robots, {doc['starts']} starts, {adversary} adversary, seed {doc['seed']}: "
             f"{doc['runs_done']} of {doc['runs']} runs"]
    if doc["max_epochs"] is None:
        lines.append("no run gathered")
    else:
        lines.append(f"epochs to gather: min {epochs['min']}, mean {epochs['mean']}, max {epochs['max']} "
                     f"(n - 1 = {epochs['n_minus_1']}, 2n = {epochs['later_2n']}, 5/2 (n+1) = {epochs['paper']}); "
                     f"witness: {Path(report_dir) / doc['witness']['trace']}")
    for v in doc["violations"]:
        lines.append(f"{v['property']} violated ({v['kind']}): {v['description']}; {v['runs_violating']} "
                     f"run(s), the shortest in run {v['run']}: {Path(report_dir) / v['trace']}")
    if doc["unfinished"]:
        unit = "events" if doc["scheduler"] == "async" else "rounds"
        lines.append(f"{len(doc['unfinished'])} run(s) did not gather within {doc['max_steps']} {unit}: "
                     f"{', '.join(map(str, doc['unfinished'][:10]))}")
    if doc["interrupted"]:
        lines.append("interrupted: the runs done are reported")
    lines.append(f"status: {doc['status']}")
    return "\n".join(lines)
