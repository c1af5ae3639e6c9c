"""Which fixed sweep orders keep Algorithm 1's properties under ASYNC (issue #25).

    python bench/look_orders.py --max-robots N [--out FILE.jsonl] [--only FILE.jsonl] [--stride S] [--limit K] [--table]

Every order of the six cells up to mirror: 720 orders, 360 classes, since an order and
its mirror image give the same model under one-axis agreement (docs/spec.md §5); the
class is named by the smaller of the two (by direction index, N = 0 ... NW = 5). Each is
checked as ``verify --scheduler async --look sweep:ORDER --max-robots N --properties
P1,P2,P3,P5`` would (the reduced sweep model, verifier/models/camera_sweep.py), stopping
at the first n with a violation. One JSON line per order goes to ``--out`` as it
finishes (a rerun skips the orders already there, so a long sweep can be resumed);
``--only`` restricts the orders to those that held in an earlier file; ``--stride S``
takes the orders in the sequence 0, S, 2S, ... (mod 360: with S coprime to 360 every
order once, and a prefix of it spread over all first cells), ``--limit`` the first K. Prints one line per order and the summary: how many orders hold for every
n <= N, and the first violations of the rest; ``--table`` a Markdown table of them,
with whether each order reads NE before SE and NW before SW (docs/claims.md).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import sys
import time
from collections import Counter

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from verifier.checking.run import run  # noqa: E402
from verifier.models.camera import mirror_order  # noqa: E402
from verifier.world.grid import MOVE_NAMES  # noqa: E402
from verifier.world.rules import paper_table  # noqa: E402

PROPERTIES = ("P1", "P2", "P3", "P5")


def classes() -> list[str]:
    """One ``sweep:ORDER`` per class of orders up to mirror, in increasing order."""
    out = set()
    for perm in itertools.permutations(range(6)):
        look = "sweep:" + ",".join(MOVE_NAMES[d] for d in perm)
        mirror = mirror_order(look)
        out.add(min(look, mirror, key=lambda s: [MOVE_NAMES.index(d) for d in s[6:].split(",")]))
    return sorted(out, key=lambda s: [MOVE_NAMES.index(d) for d in s[6:].split(",")])


def check(look: str, max_robots: int) -> dict:
    started = time.perf_counter()
    result = run(paper_table(), max_robots=max_robots, scheduler="async", look=look, engine="python",
                 properties=PROPERTIES, stop_at_first=True)
    first = min((v.n for v in result.violations.values()), default=None)
    return {"look": look, "max_robots": max_robots, "incomplete": result.incomplete,
            "holds": first is None and result.incomplete is None,
            "first_violation_n": first,
            "violated": sorted(p for p, v in result.violations.items() if v.n == first),
            "kinds": sorted(v.kind for v in result.violations.values() if v.n == first),
            "states": sum(p["states"] for p in result.per_n),
            "seconds": round(time.perf_counter() - started, 2)}


def read(path: str | None) -> list[dict]:
    if not path or not os.path.exists(path):
        return []
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--max-robots", type=int, required=True)
    p.add_argument("--out", default=None, help="append one JSON line per order (and skip those already there)")
    p.add_argument("--only", default=None, help="only the orders that held in this earlier --out file")
    p.add_argument("--stride", type=int, default=1, help="take the orders 0, S, 2S, ... (mod 360)")
    p.add_argument("--limit", type=int, default=None, help="only the first K orders")
    p.add_argument("--table", action="store_true", help="also print a Markdown table of the orders checked")
    args = p.parse_args(argv)
    everything = classes()
    if math.gcd(args.stride, len(everything)) != 1:
        p.error(f"--stride must be coprime to {len(everything)}")
    looks = [everything[i * args.stride % len(everything)] for i in range(len(everything))]
    if args.only:
        held = {r["look"] for r in read(args.only) if r["holds"]}
        looks = [look for look in looks if look in held]
    looks = looks[:args.limit]
    rows = [r for r in read(args.out) if r["max_robots"] == args.max_robots]
    done = {r["look"] for r in rows}
    for look in looks:
        if look in done:
            continue
        row = check(look, args.max_robots)
        rows.append(row)
        print(f"{look}: " + ("holds" if row["holds"] else f"{','.join(row['violated'])} at n = "
                             f"{row['first_violation_n']} ({','.join(row['kinds'])})"
                             if row["first_violation_n"] else f"incomplete: {row['incomplete']}")
              + f", {row['states']} states, {row['seconds']} s", flush=True)
        if args.out:
            with open(args.out, "a") as f:
                f.write(json.dumps(row) + "\n")
    if not args.table:  # the table shows every order of the file (--limit 0: only the table)
        rows = [r for r in rows if r["look"] in set(looks)]
    if args.table:
        print("| order (up to mirror) | reads NE before SE, NW before SW | result | states | seconds |")
        print("|---|---|---|---|---|")
        for r in rows:
            names = r["look"][6:].split(",")
            upper = names.index("NE") < names.index("SE") and names.index("NW") < names.index("SW")
            result = "holds" if r["holds"] else f"{', '.join(r['violated'])} at n = {r['first_violation_n']}"
            print(f"| `{r['look'][6:]}` | {'yes' if upper else 'no'} | {result} | {r['states']:,} | {r['seconds']} |")
    print(f"{sum(r['holds'] for r in rows)} of {len(rows)} orders (up to mirror) hold for every n <= {args.max_robots}; "
          f"first violations: {dict(Counter((r['first_violation_n'], ','.join(r['violated'])) for r in rows if not r['holds']))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
