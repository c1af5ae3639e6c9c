"""verify enumerate and verify table: what the checker runs over."""

from __future__ import annotations

import json
import time

from .. import RuleTable
from ..errors import ExitCode
from ..world.enumerate import count_with_multiplicity, fixed_configurations
from ..world.grid import mirror_packed
from .common import Parser, algorithm_option, progress_bar, robot_count


def _enumerate_counts(n: int, fixed_counts: dict[int, int]) -> dict:
    start = time.perf_counter()
    fixed = mirror_fixed = 0
    with progress_bar(f"n={n}") as bar:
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


def enumerate_parser() -> Parser:
    p = Parser(prog="verify enumerate",
                description="Count the connected initial configurations (docs/spec.md §4) for each n.")
    p.add_argument("--max-robots", type=robot_count, required=True, metavar="N",
                   help="count for every n = 1..N robots")
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    return p


def cmd_table(args) -> int:
    table = RuleTable.resolve(args.algorithm)
    print(json.dumps(table.to_dict(), indent=2) if args.json else table.text())
    return ExitCode.HOLDS


def table_parser() -> Parser:
    p = Parser(prog="verify table", description="Show a rule table (docs/spec.md §3).")
    algorithm_option(p)
    p.add_argument("--json", action="store_true",
                   help="print the table as one JSON document in the docs/spec.md §3 format, all 64 views")
    return p
