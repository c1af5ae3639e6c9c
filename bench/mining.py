"""The bounded data behind two of ``verify prove``'s arguments (issue #21): where Algorithm 1
gathers, against simple features of the start (P5), and which potentials could give the
exact worst case n - 1 (P4).

Run: ``python bench/mining.py gathering [--max-n 10]`` tabulates, for every connected start
of n robots (up to translation), how often the FSYNC gathering vertex is each candidate
g(configuration); ``python bench/mining.py potentials [--max-n 7]`` runs, from every start,
the FSYNC run and five random SSYNC schedules epoch by epoch, and reports for each candidate
potential whether it starts at most n - 1 and falls by at least 1 in every epoch (the
first start that breaks it otherwise). Plain sets and the rule table's lookup only.
"""

import argparse
import random
import time

from verifier.studies.locality import apex
from verifier.world.enumerate import fixed_configurations
from verifier.world.grid import OFFSETS, bounding_polygon, unpack
from verifier.world.rules import paper_table

MOVES = paper_table().moves


def _view(cell, occupied) -> int:
    return sum(1 << d for d in range(6) if (cell[0] + OFFSETS[d][0], cell[1] + OFFSETS[d][1]) in occupied)


def _round(robots, active):
    """One SSYNC round of labelled robots: the ``active`` ones move on the same configuration."""
    occupied = set(robots)
    after = list(robots)
    for i in active:
        c, h = robots[i]
        dc, dh = OFFSETS[MOVES[_view((c, h), occupied)]][:2]
        after[i] = (c + dc, h + dh)
    return after


def _gathering_vertex(cells):
    """Where the FSYNC run from ``cells`` gathers (Algorithm 1 gathers from every start, P3)."""
    robots = list(cells)
    while len(set(robots)) > 1:
        robots = _round(robots, range(len(robots)))
    return robots[0]


def _hops(a, b) -> int:
    dc, dh = abs(a[0] - b[0]), abs(a[1] - b[1])
    return dc + max(0, (dh - dc) // 2)


def _lowest(cells, column):
    return column, min(h for c, h in cells if c == column)


#: Candidates g(configuration) -> vertex (None: the feature does not name one vertex).
CANDIDATES = {
    "apex of the lower cone (min h+c meets min h-c)": apex,
    "the lowest robot, when unique": lambda cells: (
        lambda low: low[0] if len(low) == 1 else None)([p for p in cells if p[1] == min(h for _, h in cells)]),
    "the polygon's lower vertex (its two lower sides meet)": lambda cells: (
        lambda p: ((p.c_min + p.c_max) // 2, p.h_min - (p.c_max - p.c_min) // 2)
        if (p.c_max - p.c_min) % 2 == 0 else None)(bounding_polygon(cells)),
    "the lowest robot of e_l": lambda cells: _lowest(cells, min(c for c, _ in cells)),
    "the lowest robot of e_r": lambda cells: _lowest(cells, max(c for c, _ in cells)),
}


def gathering(max_n: int) -> None:
    print("| n | starts | " + " | ".join(CANDIDATES) + " | seconds |")
    print("|---|---" + "|---" * len(CANDIDATES) + "|---|")
    for n in range(1, max_n + 1):
        started, hits, total = time.perf_counter(), dict.fromkeys(CANDIDATES, 0), 0
        for mask in fixed_configurations(n):
            cells = list(unpack(mask))
            g = _gathering_vertex(cells)
            total += 1
            for name, candidate in CANDIDATES.items():
                hits[name] += candidate(cells) == g
        print(f"| {n} | {total:,} | " + " | ".join(f"{hits[name]:,}" for name in CANDIDATES)
              + f" | {time.perf_counter() - started:.1f} |", flush=True)


def _cone(robots, g):
    """Each robot's ``(u, v)``: half its h + c and h - c above the gathering vertex's."""
    return [((h + c - g[1] - g[0]) // 2, (h - c - g[1] + g[0]) // 2) for c, h in robots]


#: Candidate potentials Φ(robots, gathering vertex): each would give "worst case <= n - 1"
#: if it started at most n - 1 and fell by at least 1 in every epoch before gathering.
POTENTIALS = {
    "occupied vertices - 1": lambda r, g: len(set(r)) - 1,
    "occupied layers - 1": lambda r, g: len({h for _, h in r}) - 1,
    "diameter (hops)": lambda r, g: max(_hops(a, b) for a in set(r) for b in set(r)),
    "eccentricity of the gathering vertex": lambda r, g: max(_hops(a, g) for a in r),
    "max u + max v (cone coordinates)": lambda r, g: max(u for u, _ in _cone(r, g)) + max(v for _, v in _cone(r, g)),
    "max (u + v)": lambda r, g: max(u + v for u, v in _cone(r, g)),
}


def potentials(max_n: int, seed: int) -> None:
    rng = random.Random(seed)
    broken = dict.fromkeys(POTENTIALS)
    epochs = 0
    for n in range(2, max_n + 1):
        for mask in fixed_configurations(n):
            start = list(unpack(mask))
            g = _gathering_vertex(start)
            for name, phi in POTENTIALS.items():
                if broken[name] is None and phi(start, g) > n - 1:
                    broken[name] = f"starts at {phi(start, g)} > n - 1 from {start}"
            for schedule in range(6):  # the FSYNC run, then five random SSYNC schedules
                robots = list(start)
                while len(set(robots)) > 1:
                    before = {name: phi(robots, g) for name, phi in POTENTIALS.items()}
                    waiting = set(range(n))
                    while waiting:
                        active = list(range(n)) if schedule == 0 else [i for i in range(n) if rng.random() < 0.5]
                        robots = _round(robots, active)
                        waiting -= set(active)
                    epochs += 1
                    for name, phi in POTENTIALS.items():
                        if broken[name] is None and phi(robots, g) > before[name] - 1:
                            broken[name] = f"stays at {before[name]} in an epoch from {start}"
    print(f"{epochs:,} epochs from every start of n <= {max_n} (FSYNC and 5 random SSYNC schedules each)")
    for name, why in broken.items():
        print(f"- {name}: {why or 'falls by >= 1 every epoch and starts <= n - 1'}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=("gathering", "potentials"))
    parser.add_argument("--max-n", type=int)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if args.what == "gathering":
        gathering(args.max_n or 10)
    else:
        potentials(args.max_n or 7, args.seed)


if __name__ == "__main__":
    main()
