"""How many tables satisfy a formula: an exact model counter, or the solver's enumeration.

``verify synthesize --every-n`` counts the tables of a family that are proven for every n
(:mod:`verifier.studies.proof_clauses`) instead of listing them (issue #26, item 3). The
counter is Ganak (``pyganak``, the ``count`` extra): exact, and in hundredths of a second on
the built-in families' formulas, whatever the count. Compared on those formulas
(``bench/counters.py``, docs/claims.md "Tables proven for every n"): PySDD compiles them
50-100 times slower and its model count wraps at 2^64, and pyapproxmc 4.4.0 reports counts
off by orders of magnitude (1 for a formula with 16 models), so neither is used. Without
pyganak the models are enumerated by the SAT solver, which is exact up to
:data:`ENUMERATION_CAP` models and a lower bound beyond.
"""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager
from typing import NamedTuple

__all__ = ["Count", "count_models", "ENUMERATION_CAP"]

#: Models enumerated without pyganak before the count is reported as a lower bound.
ENUMERATION_CAP = 100_000


class Count(NamedTuple):
    """``count`` models (``exact``, else a lower bound), found by ``counter``."""

    count: int
    exact: bool
    counter: str


def count_models(clauses, variables: int) -> Count:
    """The models of ``clauses`` over variables ``1..variables`` (every variable counted,
    those no clause mentions included)."""
    clauses = [list(c) for c in clauses]
    if [] in clauses:
        return Count(0, True, "none")
    try:
        import pyganak
    except ImportError:
        return _enumerate(clauses, variables)
    counter = pyganak.Counter()
    counter.new_vars(variables)
    counter.add_clauses(clauses)
    with _quiet_stdout():
        return Count(int(counter.count()), True, "ganak")


@contextmanager
def _quiet_stdout():
    """File descriptor 1 sent to /dev/null: Ganak prints comment lines ("c o ...") from C++,
    which would break ``--json``'s one document on stdout."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _enumerate(clauses, variables: int) -> Count:
    from pysat.solvers import Solver
    # The solver enumerates the variables the clauses mention; each other one doubles the count.
    unmentioned = variables - len({abs(lit) for c in clauses for lit in c})
    found = 0
    with Solver(name="cadical153", bootstrap_with=clauses) as solver:
        for _ in solver.enum_models():
            found += 1
            if found >= ENUMERATION_CAP:
                return Count(found << unmentioned, False, "enumeration")
    return Count(found << unmentioned, True, "enumeration")
