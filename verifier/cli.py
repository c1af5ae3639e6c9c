"""The ``verify`` command line (SPEC §9 exit codes; stdout for results, stderr for progress)."""

from __future__ import annotations

import argparse
import json
import sys
import time

from tqdm import tqdm

from .enumerate import count_with_multiplicity, fixed_configurations
from .errors import ExitCode, InputError
from .grid import MOVE_NAMES, STAY, mirror_packed
from .picture import LEGEND, view_picture
from .rules import is_invariant, resolve_table, table_document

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
}


def _top_help() -> str:
    return ("usage: verify COMMAND [options]\n\n"
            "Exhaustive model checker for robot gathering on the triangular grid.\n\n"
            "commands:\n"
            "  enumerate   count initial configurations (verify enumerate --max-robots N)\n"
            "  table       show a rule table (verify table [--algorithm paper|FILE] [--json])\n\n"
            "Run 'verify COMMAND --help' for a command's options.\n\n" + EXIT_CODES_HELP)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``verify``; returns the exit status (SPEC §9)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        if not argv or argv[0] in ("-h", "--help"):
            print(_top_help())
            return ExitCode.HOLDS if argv else ExitCode.USAGE
        if argv[0] not in SUBCOMMANDS:
            raise InputError(f"verify: unknown command {argv[0]!r} (try 'verify --help')")
        make_parser, run = SUBCOMMANDS[argv[0]]
        args = make_parser().parse_args(argv[1:])
        return int(run(args))
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return ExitCode.USAGE
    except KeyboardInterrupt:
        print("incomplete: interrupted", file=sys.stderr)
        return ExitCode.INCOMPLETE
    except BrokenPipeError:
        return ExitCode.HOLDS
