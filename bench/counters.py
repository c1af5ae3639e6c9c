"""Model counters on ``verify synthesize --every-n``'s formulas (issue #26, item 3): Ganak
(``pyganak``, the one used), PySDD (compiling to an SDD) and pyapproxmc (approximate, with
its default epsilon 0.8 and delta 0.2), on the proof clauses of a family for several sets of
claims, each with the exactly-one constraints of the choices.

    pip install pyganak pysdd pyapproxmc
    python bench/counters.py [--family no-up] [--agreement one-axis]

Prints one line per formula: the count each gives, its seconds, and whether the exact ones
agree. Not part of the package: PySDD and pyapproxmc are not dependencies.
"""

from __future__ import annotations

import argparse
import time

from verifier.studies.proof_clauses import proof_clauses
from verifier.world.families import resolve_family

FORMULAS = (("P1",), ("P2",), ("P2", "L2"), ("P1", "P2"), ("P3",), ("P1", "P2", "P3"))


def _ganak(clauses, variables):
    import pyganak
    counter = pyganak.Counter()
    counter.new_vars(variables)
    counter.add_clauses(clauses)
    return counter.count()


def _approxmc(clauses, variables):
    import pyapproxmc
    counter = pyapproxmc.Counter(seed=1)
    counter.add_clauses(clauses)
    cells, hashes = counter.count(list(range(1, variables + 1)))
    return cells * 2 ** hashes


def _sdd(clauses, variables):
    from pysdd.sdd import SddManager, Vtree
    manager = SddManager.from_vtree(Vtree(var_count=variables, vtree_type="balanced"))
    manager.auto_gc_and_minimize_on()
    node = manager.true()
    for clause in clauses:
        disjunction = manager.false()
        for lit in clause:
            disjunction = disjunction | manager.literal(lit)
        node = node & disjunction
    return node.model_count()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--family", default="no-up")
    parser.add_argument("--agreement", default="one-axis")
    args = parser.parse_args()
    started = time.perf_counter()
    cnf = proof_clauses(resolve_family(args.family), args.agreement)
    print(f"family {args.family}, {args.agreement}: clauses compiled in {time.perf_counter() - started:.1f} s, "
          f"{cnf.variables.count} variables")
    for claims in FORMULAS:
        clauses = cnf.variables.exactly_one() + [list(c) for c in cnf.formula(claims)]
        row = []
        for name, count in (("ganak", _ganak), ("sdd", _sdd), ("approxmc", _approxmc)):
            t = time.perf_counter()
            row.append((name, count(clauses, cnf.variables.count), time.perf_counter() - t))
        same = "agree" if row[0][1] == row[1][1] else "EXACT COUNTS DIFFER"
        print(",".join(claims), *(f"{n} {c} ({s:.3f} s)" for n, c, s in row), same, sep="  ")


if __name__ == "__main__":
    main()
