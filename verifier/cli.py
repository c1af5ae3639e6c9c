"""The ``verify`` command line (SPEC §9 exit codes; stdout for results, stderr for progress)."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from pathlib import Path

from tqdm import tqdm

from .check import BATCH_SIZE, ENGINES, MODELS, run
from .enumerate import count_with_multiplicity, fixed_configurations
from .errors import ExitCode, InputError
from .grid import AGREEMENT_FRAMES, MOVE_NAMES, STAY, is_connected, mirror_packed, parse_view_key
from .impossibility import impossibility
from .picture import LEGEND, view_picture
from .promela import parse_configuration, promela_model
from .properties import PROPERTY_IDS
from .report import terminal_text, write_reports
from .rules import is_invariant, resolve_table, table_document
from .replay import ReplayError, replay
from .trace import load_trace, trace_text
from .draw import animated_svg, trace_svg
from .html_report import trace_html

__all__ = ["main"]

EXIT_CODES_HELP = """exit status:
  0  every checked property holds over the complete search
  1  a property is violated (counterexample written)
  2  usage or input error
  3  incomplete search (interrupted or a limit reached)"""

#: The largest n the packed encoding supports (columns -32..31 after anchoring).
MAX_ROBOTS = 31


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line (SPEC §9: exit 2, no traceback)."""

    def error(self, message):
        raise InputError(f"{self.prog}: {message}")


def _robot_count(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if not 1 <= n <= MAX_ROBOTS:
        raise argparse.ArgumentTypeError(f"{n} is outside 1..{MAX_ROBOTS}")
    return n


def _progress(desc: str):
    return tqdm(desc=desc, unit=" configs", unit_scale=True, disable=None, file=sys.stderr,
                leave=False)


# ---------------------------------------------------------------- verify enumerate

def _enumerate_counts(n: int, fixed_counts: dict[int, int]) -> dict:
    start = time.perf_counter()
    fixed = mirror_fixed = 0
    with _progress(f"n={n}") as bar:
        for mask in fixed_configurations(n):
            fixed += 1
            if mask == mirror_packed(mask):
                mirror_fixed += 1
            if not fixed & 0xFFFF:
                bar.update(0x10000)
    fixed_counts[n] = fixed
    return {"n": n, "fixed": fixed,
            # Burnside over {identity, mirror}: classes = (all + mirror-fixed) / 2.
            "up_to_mirror": (fixed + mirror_fixed) // 2,
            "with_multiplicity": count_with_multiplicity(fixed_counts, n),
            "seconds": round(time.perf_counter() - start, 3)}


def cmd_enumerate(args) -> int:
    fixed_counts: dict[int, int] = {}
    per_n = [_enumerate_counts(n, fixed_counts) for n in range(1, args.max_robots + 1)]
    if args.json:
        print(json.dumps({"max_robots": args.max_robots, "per_n": per_n}, indent=2))
        return ExitCode.HOLDS
    header = f"{'n':>3} {'fixed':>12} {'up to mirror':>14} {'with multiplicity':>18} {'seconds':>9}"
    print(header)
    for row in per_n:
        print(f"{row['n']:>3} {row['fixed']:>12} {row['up_to_mirror']:>14} "
              f"{row['with_multiplicity']:>18} {row['seconds']:>9.3f}")
    total = sum(row["fixed"] for row in per_n)
    print(f"Enumeration completed: {total} connected configurations up to translation for n <= "
          f"{args.max_robots}.")
    return ExitCode.HOLDS


# ---------------------------------------------------------------- verify table

def _side_by_side(blocks: list[list[str]], per_row: int = 5, gap: int = 4) -> list[str]:
    out = []
    for i in range(0, len(blocks), per_row):
        row = blocks[i:i + per_row]
        widths = [max(len(line) for line in block) for block in row]
        for j in range(max(len(block) for block in row)):
            cells = [(block[j] if j < len(block) else "").ljust(w) for block, w in zip(row, widths)]
            out.append((" " * gap).join(cells).rstrip())
        out.append("")
    return out


def cmd_table(args) -> int:
    table = resolve_table(args.algorithm)
    if args.json:
        print(json.dumps(table_document(table), indent=2))
        return ExitCode.HOLDS
    moving = [v for v in range(64) if table.moves[v] != STAY]
    levels = ", ".join(f"{level}: {'yes' if is_invariant(table, level) else 'no'}"
                       for level in ("two-axis", "one-axis", "direction-only"))
    print(f"rule table {table.name!r}: {len(moving)} of 64 views move; "
          f"every other view stays.")
    print(f"frame-invariant under {levels}")
    print(f"views are local (up = agreed N); {LEGEND}")
    print()
    for line in _side_by_side([view_picture(v, table.moves[v]) for v in moving]):
        print(line)
    counts = {name: sum(1 for v in range(64) if MOVE_NAMES[table.moves[v]] == name)
              for name in MOVE_NAMES}
    print("moves: " + ", ".join(f"{name} {k}" for name, k in counts.items() if k))
    return ExitCode.HOLDS


# ---------------------------------------------------------------- verify --max-robots N

def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is not positive")
    return value


def _memory(text: str) -> int:
    units = {"K": 2**10, "M": 2**20, "G": 2**30}
    scale = units.get(text[-1:].upper(), 1)
    digits = text[:-1] if scale > 1 else text
    try:
        value = float(digits)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a size such as 16G or 500M") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not positive")
    return int(value * scale)


def _property_list(text: str) -> tuple[str, ...]:
    wanted = tuple(p.strip() for p in text.split(",") if p.strip())
    unknown = [p for p in wanted if p not in PROPERTY_IDS]
    if unknown or not wanted:
        raise argparse.ArgumentTypeError(
            f"unknown property {unknown[0] if unknown else text!r} (known: {', '.join(PROPERTY_IDS)})")
    return tuple(p for p in PROPERTY_IDS if p in wanted)


def _batches_progress(max_robots: int):
    bar = tqdm(total=max_robots, desc="n", unit=" n", disable=None, file=sys.stderr, leave=False)

    def update(n: int, done: int, batches: int):
        if bar.n < n - 1:
            bar.update(n - 1 - bar.n)
        bar.set_postfix_str(f"n={n} batches {done}/{batches}", refresh=False)
        bar.refresh()
    return bar, update


@contextlib.contextmanager
def _cluster(address: str | None, jobs: int):
    """A dask.distributed client: ``local`` starts a LocalCluster of ``jobs`` workers."""
    if address is None:
        yield None
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError("verify: --cluster needs dask.distributed: pip install -e '.[cluster]'") from None
    if address == "local":
        with LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                          dashboard_address=None) as local, Client(local) as client:
            yield client
        return
    try:
        client = Client(address, timeout=10)
    except OSError as exc:
        raise InputError(f"verify: --cluster {address}: cannot connect: {exc}") from None
    with client:
        yield client


def cmd_check(args) -> int:
    table = resolve_table(args.algorithm)
    bar, update = _batches_progress(args.max_robots)
    with bar, _cluster(args.cluster, args.jobs) as cluster:
        result = run(table, max_robots=args.max_robots, scheduler=args.scheduler, agreement=args.agreement,
                     multiplicity=args.multiplicity, properties=args.properties,
                     symmetry=not args.no_symmetry, max_states=args.max_states,
                     max_memory=args.max_memory, jobs=args.jobs, batch_size=args.batch_size,
                     engine=args.engine,
                     checkpoint=args.checkpoint, cluster=cluster, progress=update)
    doc = write_reports(result, args.report_dir)
    if args.json:
        print(json.dumps(doc, indent=2))
    elif args.quiet:
        print(terminal_text(result, doc, args.report_dir).splitlines()[-1])
    else:
        print(terminal_text(result, doc, args.report_dir))
    return {"holds": ExitCode.HOLDS, "violated": ExitCode.VIOLATED,
            "incomplete": ExitCode.INCOMPLETE}[result.status]


def _check_parser() -> _Parser:
    p = _Parser(prog="verify", description="Exhaustively check a gathering algorithm for every "
                "connected swarm of up to N robots.", epilog=EXIT_CODES_HELP,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--max-robots", type=_robot_count, required=True, metavar="N")
    p.add_argument("--algorithm", default="paper", metavar="paper|FILE.json")
    p.add_argument("--scheduler", default="ssync", choices=tuple(MODELS))
    p.add_argument("--agreement", default="one-axis", choices=tuple(AGREEMENT_FRAMES))
    p.add_argument("--multiplicity", action="store_true",
                   help="also start from n robots on k < n vertices (every vertex holding one or more)")
    p.add_argument("--properties", type=_property_list, default=PROPERTY_IDS, metavar="P1,P2,...",
                   help=f"check only these ({','.join(PROPERTY_IDS)}); the rest are 'not checked'")
    p.add_argument("--report-dir", default="reports", metavar="DIR")
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    p.add_argument("--quiet", action="store_true", help="print only the summary line")
    p.add_argument("--no-symmetry", action="store_true",
                   help="do not reduce states by mirror symmetry (verdicts must not change)")
    p.add_argument("--max-states", type=_positive, default=None, metavar="K",
                   help="stop as incomplete (exit 3) past K distinct states for one n")
    p.add_argument("--jobs", type=_positive, default=os.cpu_count() or 1, metavar="N",
                   help="threads of the compiled engine, or processes checking batches with the python "
                        "engine (default: all cores); results do not depend on it")
    p.add_argument("--cluster", metavar="local|tcp://HOST:PORT",
                   help="check batches on dask.distributed workers (extra [cluster]); 'local' starts "
                        "--jobs workers here")
    p.add_argument("--batch-size", type=_positive, default=None, metavar="K",
                   help=f"check batches of K initial configurations, each explored on its own (python "
                        f"engine: default {BATCH_SIZE}; compiled engine: one graph per n unless given)")
    p.add_argument("--engine", default="compiled", choices=ENGINES,
                   help="compiled (numba kernels, default) or python (the readable reference path); "
                        "ASYNC always runs on the python engine")
    p.add_argument("--checkpoint", metavar="DIR",
                   help="save finished batches in DIR; the same command run again resumes from them")
    p.add_argument("--max-memory", type=_memory, default=None, metavar="SIZE",
                   help="stop as incomplete (exit 3) when the process holds more than SIZE (e.g. 16G, 500M)")
    return p


# ---------------------------------------------------------------- replay, show, mutants

def cmd_replay(args) -> int:
    doc = load_trace(args.trace)
    try:
        print(replay(doc))
    except ReplayError as exc:
        print(f"replay failed: {args.trace}: {exc}")
        return ExitCode.VIOLATED
    return ExitCode.HOLDS


def cmd_show(args) -> int:
    doc = load_trace(args.trace)
    written = []
    for path, render in ((args.svg, animated_svg if args.animated else trace_svg), (args.html, trace_html)):
        if path:
            try:
                Path(path).write_text(render(doc), encoding="utf-8")
            except OSError as exc:
                raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None
            written.append(path)
    if written:
        print("wrote " + ", ".join(written))
    else:
        print(trace_text(doc), end="")
    return ExitCode.HOLDS


def _show_parser() -> _Parser:
    p = _trace_parser("show", "Print a trace for people, or draw it.")
    p.add_argument("--svg", metavar="OUT.svg", help="write the steps side by side as SVG")
    p.add_argument("--animated", action="store_true", help="with --svg: one step after another, looping")
    p.add_argument("--html", metavar="OUT.html", help="write a self-contained page for the trace")
    return p


def cmd_mutants(args) -> int:
    from .mutants import mutants_document, mutants_text

    base = resolve_table(args.algorithm)
    doc = mutants_document(
        base, max_robots=args.max_robots, properties=args.properties, scheduler=args.scheduler,
        agreement=args.agreement, multiplicity=args.multiplicity, engine=args.engine,
        progress=lambda mutants: tqdm(mutants, desc="mutants", disable=None, file=sys.stderr, leave=False))
    print(json.dumps(doc, indent=2) if args.json else mutants_text(doc))
    return ExitCode.HOLDS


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
            for line in _side_by_side(blocks, per_row=6):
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


def _trace_parser(name: str, text: str) -> _Parser:
    p = _Parser(prog=f"verify {name}", description=text)
    p.add_argument("trace", metavar="TRACE.json")
    return p


def _mutants_parser() -> _Parser:
    p = _Parser(prog="verify mutants", description="Check every mirror-invariant single-view mutant: "
                "each until every checked property is violated or N is reached.")
    p.add_argument("--max-robots", type=_robot_count, required=True, metavar="N")
    p.add_argument("--algorithm", default="paper", metavar="paper|FILE.json")
    p.add_argument("--scheduler", default="ssync", choices=tuple(MODELS))
    p.add_argument("--agreement", default="one-axis", choices=tuple(AGREEMENT_FRAMES))
    p.add_argument("--multiplicity", action="store_true",
                   help="also start from n robots on k < n vertices (every vertex holding one or more)")
    p.add_argument("--properties", type=_property_list, default=PROPERTY_IDS, metavar="P1,P2,...",
                   help=f"check only these ({','.join(PROPERTY_IDS)}); one column each")
    p.add_argument("--engine", default="compiled", choices=("compiled", "python"),
                   help="the exploration engine (default compiled); results do not depend on it")
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    return p


# ---------------------------------------------------------------- parsers and dispatch

def _enumerate_parser() -> _Parser:
    p = _Parser(prog="verify enumerate",
                description="Count the connected initial configurations (SPEC §4) for each n.")
    p.add_argument("--max-robots", type=_robot_count, required=True, metavar="N")
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    return p


def _table_parser() -> _Parser:
    p = _Parser(prog="verify table", description="Show a rule table (SPEC §3).")
    p.add_argument("--algorithm", default="paper", metavar="paper|FILE",
                   help="'paper' (Algorithm 1, derived in code) or a rule-table JSON file")
    p.add_argument("--json", action="store_true",
                   help="print the table as one JSON document in the SPEC §3 format, all 64 views")
    return p


SUBCOMMANDS = {
    "enumerate": (_enumerate_parser, cmd_enumerate),
    "table": (_table_parser, cmd_table),
    "replay": (lambda: _trace_parser("replay", "Re-execute a trace with the simple simulator; "
                                     "exit 0 only if it is legal and shows its violation."), cmd_replay),
    "show": (_show_parser, cmd_show),
    "mutants": (_mutants_parser, cmd_mutants),
    "impossibility": (_impossibility_parser, cmd_impossibility),
    "export-promela": (_promela_parser, cmd_export_promela),
}


def _top_help() -> str:
    return ("usage: verify --max-robots N [options]   check every swarm of up to N robots\n"
            "       verify COMMAND [options]\n\n"
            "Exhaustive model checker for robot gathering on the triangular grid.\n\n"
            "commands:\n"
            "  enumerate   count initial configurations (verify enumerate --max-robots N)\n"
            "  table       show a rule table (verify table [--algorithm paper|FILE] [--json])\n"
            "  replay      re-execute a counterexample trace (verify replay TRACE.json)\n"
            "  show        print or draw a trace (verify show TRACE.json [--svg OUT.svg] [--html OUT.html])\n"
            "  mutants     check every single-view mutant (verify mutants --max-robots N)\n"
            "  impossibility  Theorem 1 over all 7^6 two-robot tables (verify impossibility [--json])\n"
            "  export-promela a Promela model of one configuration for SPIN (verify export-promela --config ...)\n\n"
            "Run 'verify --help-check' or 'verify COMMAND --help' for the options.\n\n" + EXIT_CODES_HELP)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``verify``; returns the exit status (SPEC §9)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        if not argv or argv[0] in ("-h", "--help"):
            print(_top_help())
            return ExitCode.HOLDS if argv else ExitCode.USAGE
        if argv[0] == "--help-check":
            _check_parser().print_help()
            return ExitCode.HOLDS
        if argv[0].startswith("-"):
            return int(cmd_check(_check_parser().parse_args(argv)))
        if argv[0] not in SUBCOMMANDS:
            raise InputError(f"verify: unknown command {argv[0]!r} (try 'verify --help')")
        make_parser, command = SUBCOMMANDS[argv[0]]
        return int(command(make_parser().parse_args(argv[1:])))
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return ExitCode.USAGE
    except KeyboardInterrupt:
        print("incomplete: interrupted", file=sys.stderr)
        return ExitCode.INCOMPLETE
    except BrokenPipeError:
        return ExitCode.HOLDS
