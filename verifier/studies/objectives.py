"""The best tables of a family that are proven for every n: fewest moving views, fewest
worst-case epochs at n = K, and the Pareto front of the two (issue #26, item 4).

The tables searched are the models of the proof clauses of the properties
(:mod:`verifier.studies.proof_clauses`), as in :func:`verifier.studies.synthesize.synthesize_every_n`:
every property has an argument under SSYNC and FSYNC (P5 <= L2, P2), so every model is
proven for every n and none is checked to K; only the epochs are measured at n = K.

**Moves** (:func:`fewest_moves`). A table's moving views are the free views whose move is
not ``stay`` (a tied choice sets two views) plus the base table's moving views outside the
family. MaxSAT (python-sat's RC2) minimises them over the hard clauses; the minimum ``m`` is
*proven* optimal by a second solver finding "at most ``m - 1`` moving views" unsatisfiable
(a cardinality constraint, :class:`pysat.card.CardEnc`), and every table with ``m`` is
enumerated.

**Epochs** (:func:`fewest_epochs`), by counterexample-guided search. A candidate's worst
case ``E`` at n = K comes with a witness schedule (:attr:`verifier.checking.run.RunResult.witness`)
that takes ``E`` epochs from some start. Its replay reads some views
(:func:`verifier.studies.synthesize.views_read`); every table with the same moves there replays
the same schedule, so its worst case at K is at least ``E``: the clause "one of those views
moves otherwise" removes only tables that are no better than the best found. When no
candidate is left the best found is optimal, *proven* by the solver's UNSAT.

**Pareto front** (:func:`pareto_front`): from no bound on epochs, the fewest moving views
among the tables whose worst case beats the bound (MaxSAT with the witness clauses of tables
that do not beat it), then the fewest epochs among the tables with at most that many moving
views; the point found lowers the bound. A witness clause stays valid as the bound falls
(it removes tables with at least its ``E``, which is at least every later bound).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from ..checking.run import run
from ..errors import SearchIncomplete
from ..world.families import Family
from ..world.grid import STAY
from ..world.rules import table_document
from .proof_clauses import proof_clauses
from .synthesize import CheckSettings, class_of, option_of, views_read

__all__ = ["OBJECTIVES", "objective_document", "Optimum", "Point", "fewest_moves", "fewest_epochs", "pareto_front", "Search", "ALL_OPTIMA_CAP"]

#: Tables with the fewest moving views listed at most.
ALL_OPTIMA_CAP = 1000


@dataclass
class Optimum:
    """The best value of an objective, a table attaining it, whether it is ``proven`` optimal
    (UNSAT of better), the tables that attain it when listed, and the work done."""

    objective: str
    value: int | None
    picks: list | None
    proven: bool
    how: str
    ties: list = field(default_factory=list)
    ties_complete: bool = True
    checked: int = 0


class Search:
    """The hard clauses of one family and setting (the proof clauses), the epoch witnesses
    learned so far and each measured table's worst case, shared by the objectives so no table
    is measured twice."""

    def __init__(self, family: Family, settings: CheckSettings):
        self.family, self.settings = family, settings
        cnf = proof_clauses(family, settings.agreement)
        self.variables = cnf.variables
        self.free = family.choice_of()
        self.hard = cnf.hard(settings.properties)
        self.witnesses: list[tuple[int, list[int]]] = []   # (E, clause): tables removed have >= E epochs
        self.checked = 0
        self._epochs: dict[tuple, tuple[int, list[int]]] = {}
        self._top = self.variables.count
        self.started = time.perf_counter()

    # ------------------------------------------------------------ moves as a sum
    def moving(self) -> tuple[list[tuple[int, int]], int]:
        """``(literal "choice c moves", views it sets)`` per choice that may stay, and the moving
        views no choice can change (the base's outside the family, and choices without stay)."""
        soft, fixed = [], 0
        members = {v for c in self.family.choices for v in c.members}
        fixed += sum(1 for v in range(64) if v not in members and self.family.base.moves[v] != STAY)
        for c, choice in enumerate(self.family.choices):
            if STAY in choice.options:
                soft.append((-self.variables.var(c, choice.options.index(STAY)), len(choice.members)))
            else:
                fixed += len(choice.members)
        return soft, fixed

    def moves_of(self, picks) -> int:
        """The table's moving views."""
        return sum(m != STAY for m in self.family.table(picks).moves)

    def at_most(self, bound: int) -> list[list[int]]:
        """Clauses: at most ``bound`` moving views (a totalizer over one literal per view)."""
        from pysat.card import CardEnc, EncType
        soft, fixed = self.moving()
        if bound - fixed < 0:
            return [[]]
        lits, extra = [], []
        for lit, weight in soft:
            lits.append(lit)
            for _ in range(weight - 1):   # a copy of the literal per further view it sets
                self._top += 1
                extra += [[-self._top, lit], [self._top, -lit]]
                lits.append(self._top)
        if bound - fixed >= len(lits):
            return extra
        enc = CardEnc.atmost(lits=lits, bound=bound - fixed, top_id=self._top, encoding=EncType.totalizer)
        self._top = max(self._top, enc.nv)
        return extra + enc.clauses

    # ------------------------------------------------------------ checking a candidate
    def epochs(self, picks) -> tuple[int, list[int]]:
        """The table's worst-case epochs at n = K and its witness clause (module docstring)."""
        key = tuple(picks)
        if key not in self._epochs:
            s = self.settings
            table = self.family.table(picks)
            result = run(table, max_robots=s.max_robots, scheduler=s.scheduler, agreement=s.agreement,
                         multiplicity=s.multiplicity, properties=("P4",), engine=s.engine, jobs=s.jobs)
            self.checked += 1
            worst = result.per_n[-1]["worst_epochs"] if result.per_n else None
            if result.status == "incomplete" or worst is None or result.witness is None:
                raise SearchIncomplete(f"the worst-case epochs of {table.name} at n = {s.max_robots}: "
                                       f"{result.incomplete or result.epochs_unavailable or 'no witness'}")
            read = views_read(result.witness, table) & self.free.keys()
            clause = sorted({-self.variables.var(*option_of(self.family, self.free, w, table.moves[w])) for w in read})
            self._epochs[key] = (worst, clause)
            self.witnesses.append((worst, clause))
        return self._epochs[key]

    def witness_clauses(self, bound: int | None) -> list[list[int]]:
        """The witness clauses that remove only tables with at least ``bound`` epochs."""
        return [c for e, c in self.witnesses if bound is not None and e >= bound]


def _solve(clauses):
    """A model of ``clauses`` (a list of ints) or None."""
    from pysat.solvers import Solver
    if [] in clauses:
        return None
    with Solver(name="cadical153", bootstrap_with=clauses) as solver:
        return solver.get_model() if solver.solve() else None


def _maxsat(search: Search, extra) -> list | None:
    """A model of the hard clauses and ``extra`` with the fewest moving views (RC2), or None."""
    from pysat.examples.rc2 import RC2
    from pysat.formula import WCNF
    hard = search.hard + extra
    if [] in hard:
        return None
    wcnf = WCNF()
    for c in hard:
        wcnf.append(c)
    for lit, weight in search.moving()[0]:
        wcnf.append([-lit], weight=weight)
    with RC2(wcnf) as rc2:
        model = rc2.compute()
    return model


def fewest_moves(search: Search) -> Optimum:
    """The fewest moving views (module docstring), proven by UNSAT of one fewer, with every
    table attaining it (up to :data:`ALL_OPTIMA_CAP`)."""
    model = _maxsat(search, [])
    if model is None:
        return Optimum("moves", None, None, True, "no table of the family is proven", checked=search.checked)
    picks = search.variables.picks(model)
    best = search.moves_of(picks)
    better = _solve(search.hard + search.at_most(best - 1))
    ties, complete = _all_with_moves(search, best)
    return Optimum("moves", best, picks, better is None,
                   "RC2 (MaxSAT) minimum; no table with fewer moving views: UNSAT" if better is None
                   else "RC2 minimum, but a table with fewer moving views was found (a bug)",
                   ties, complete, search.checked)


def _all_with_moves(search: Search, bound: int) -> tuple[list, bool]:
    """Every proven table with at most ``bound`` moving views (up to the cap), and whether all were listed."""
    from pysat.solvers import Solver
    out = []
    clauses = search.hard + search.at_most(bound)
    if [] in clauses:
        return out, True
    with Solver(name="cadical153", bootstrap_with=clauses) as solver:
        while solver.solve():
            picks = search.variables.picks(solver.get_model())
            solver.add_clause([-lit for lit in search.variables.literals(picks)])
            out.append(picks)
            if len(out) >= ALL_OPTIMA_CAP:
                return out, False
    return out, True


def fewest_epochs(search: Search, extra=()) -> Optimum:
    """The smallest worst-case epochs at n = K (module docstring), proven by UNSAT."""
    from pysat.solvers import Solver
    best, best_picks = None, None
    clauses = search.hard + list(extra)
    if [] not in clauses:
        with Solver(name="cadical153", bootstrap_with=clauses) as solver:
            while solver.solve():
                picks = search.variables.picks(solver.get_model())
                worst, clause = search.epochs(picks)
                if best is None or worst < best:
                    best, best_picks = worst, picks
                if not clause:   # the witness reads no free view: no table beats it
                    break
                solver.add_clause(clause)
    how = (f"counterexample-guided: every table left has a witness of at least {best} epochs at n = "
           f"{search.settings.max_robots}; none better: UNSAT" if best is not None
           else "no table of the family is proven")
    return Optimum("epochs", best, best_picks, True, how, checked=search.checked)


@dataclass
class Point:
    """A point of the Pareto front: a table with ``moves`` moving views and ``epochs`` worst-case
    epochs at K, no table having both at most as many and one fewer."""

    moves: int
    epochs: int
    picks: list


def pareto_front(search: Search) -> list[Point]:
    """The Pareto front of (moving views, worst-case epochs at K), fewest moves first (module
    docstring); each point's table is proven optimal for its epochs among tables with at most
    its moving views."""
    points: list[Point] = []
    bound = None   # every table on the front beats this many epochs
    while True:
        while True:
            model = _maxsat(search, search.witness_clauses(bound))
            if model is None:
                return points
            picks = search.variables.picks(model)
            worst, _ = search.epochs(picks)
            if bound is None or worst < bound:
                break
        moves = search.moves_of(picks)
        best = fewest_epochs(search, search.at_most(moves))
        points.append(Point(search.moves_of(best.picks), best.value, best.picks))
        bound = best.value


OBJECTIVES = ("moves", "epochs", "pareto")


def _table_entry(search: Search, picks, synthesis) -> dict:
    table = search.family.table(picks)
    return {"class": class_of(synthesis, picks), "moving_views": search.moves_of(picks),
            "rules": table_document(table)["rules"]}


def objective_document(search: Search, objective: str, synthesis) -> dict:
    """The ``objective`` field of ``verify synthesize --objective``: the optimum, whether it is
    proven optimal and how, and its table(s) (with the class of ``synthesis`` each is in)."""
    k = search.settings.max_robots
    if objective == "moves":
        best = fewest_moves(search)
        return {"objective": "moves", "value": best.value, "proven_optimal": best.proven, "how": best.how,
                "tables": [_table_entry(search, p, synthesis) for p in best.ties], "all_listed": best.ties_complete,
                "checked": search.checked}
    if objective == "epochs":
        best = fewest_epochs(search)
        return {"objective": "epochs", "at_n": k, "value": best.value, "proven_optimal": best.proven,
                "how": best.how, "tables": [] if best.picks is None else [_table_entry(search, best.picks, synthesis)],
                "n_minus_1": k - 1, "beats_n_minus_1": None if best.value is None else best.value < k - 1,
                "checked": search.checked}
    points = pareto_front(search)
    return {"objective": "pareto", "at_n": k, "proven_optimal": True,
            "how": "each point: the fewest moving views among tables beating the previous point's epochs "
                   "(RC2 with witness clauses), then the fewest epochs among tables with at most those moves "
                   "(witness-clause CEGIS, UNSAT of better)",
            "front": [dict(_table_entry(search, p.picks, synthesis), epochs=p.epochs) for p in points],
            "checked": search.checked}
