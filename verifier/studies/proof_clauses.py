"""``verify prove``'s arguments as clauses: the tables of a family that are proven for every n,
as a CNF over the family's choice variables (issue #26, item 1).

Variables: ``x[c, k]`` is "choice ``c`` of the family takes option ``k``"
(:class:`ChoiceVariables`, the numbering :mod:`verifier.studies.synthesize` uses).
:func:`verifier.studies.locality.prove` calls a claim ``proven`` when no patch of its
argument *fails locally* (no P2 half-plane is crossed, for P2), and a chained claim when
its premises are proven. A local failure is decided by the moves of a few robots of the
patch, and each of those moves is the table's entry at the robot's local view (docs/spec.md
§2). So for every patch and every combination of moves at the views it reads that makes
it fail, the clause "one of these views takes another move",

    OR over the views v read  NOT x[choice(v), option of v],

removes exactly the tables that fail there, and the conjunction over the patches holds
exactly when the argument proves the claim. The views a patch reads (``_reads``):

- a *round* check (P1e, L4, L5) applies
  only the activated robots' moves (:meth:`SsyncModel.after`,
  :func:`verifier.properties.local.lost_neighbour`): the views of the activated robots,
  jointly. P1e's patches activate one or both of two robots, so its clauses have one or
  two literals, the issue's "pair of moves that drift apart";
- a *state* check (L2, L3, L6; P3's gathered half) flags one group by its own position and
  its own move (the predicates of :mod:`verifier.properties.local` are ORs over the
  groups): each group's view on its own, the other groups given a move the check never
  flags (:data:`_NEUTRAL`), one-literal clauses;
- P3's deadlock half fails when the top robot (group 0) stays: its view.
- P2 (Lemma 7) fails when a view with ``E_k`` empty moves into ``E_k`` in some frame
  (:func:`verifier.studies.locality.crossing_sets`): one literal.

Views that are not free keep the base table's move, so their literal is false and left
out; a combination giving such a view another move is not a table of the family. An empty
clause says no table of the family is proven.

:func:`prove` judges patches in the frames of the agreement when the table does not
commute with them, else in the identity frame only; the clauses use every frame of the
agreement, which for a table that commutes gives the same answers (each frame's patch
moves as the identity's). A patch's local failure is the same under SSYNC and FSYNC and
with or without ``--multiplicity`` (those decide only violated against inconclusive), so
the CNF depends on the family and the agreement alone. ``tests/test_proof_clauses.py``
asserts that a table satisfies the CNF exactly when :func:`prove` says proven, on random
tables of several families and on the CNF's models and their single-choice mutants.

**Chains** (:data:`PROOF_OF`). P1 <= P1e's patches; P3 <= its deadlock and gathered
halves and its livelock half, whose potential (``sum-h``) needs L2 and P2; P4's chain needs
P1, L2 and P2; P5's invariant vertex (the apex of the lower cone) needs L2 and P2. Every
premise of these chains is a CNF itself, so "proven for every n" of a chained claim is the
conjunction of its arguments' clauses.
"""

from __future__ import annotations

import bisect
import itertools
from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np

from ..checking.scans import InternalError
from ..models.ssync import SsyncModel
from ..world.configuration import FRAME_INDEX, FRAME_NAMES
from ..world.families import Family
from ..world.grid import AGREEMENT_FRAMES, STAY, S, frame_move, frame_view
from .locality import ARGUMENTS, EPOCH_CHAIN, GATHERING_POINT_CHAIN, HALF_PLANES, POTENTIALS, crossing_sets

__all__ = ["ChoiceVariables", "ProofClauses", "PROOF_OF", "CLAIMS", "compile_arguments", "proof_clauses"]

#: The arguments (clause sets of :attr:`ProofClauses.clauses`) whose conjunction proves each
#: claim of :func:`verifier.studies.locality.prove` for every n.
PROOF_OF: dict[str, tuple[str, ...]] = {
    "P1": ("P1e",),                       # P1's local failure is P1e's check on P1e's patches
    "P1e": ("P1e",),
    "P2": ("P2",),
    "P3-deadlock": ("P3-deadlock",),
    "P3-gathered": ("P3-gathered",),
    # The first potential (sum-h): its premises' arguments.
    "P3-livelock": tuple(POTENTIALS[0].premises),
    "P4": ("P1e",) + tuple(p for p in EPOCH_CHAIN if p != "P1"),
    "P5": tuple(GATHERING_POINT_CHAIN),   # L2 and P2, arguments with clauses of their own
    "L2": ("L2",), "L3": ("L3",), "L4": ("L4",), "L5": ("L5",), "L6": ("L6",),
}
# Theorem 2: P3 is proven when its three halves are.
PROOF_OF["P3"] = tuple(dict.fromkeys(PROOF_OF["P3-deadlock"] + PROOF_OF["P3-gathered"] + PROOF_OF["P3-livelock"]))
#: The claims with an argument, in the order of :func:`verifier.studies.locality.prove`'s verdicts.
CLAIMS = ("P1", "P1e", "P2", "P3", "P3-deadlock", "P3-gathered", "P3-livelock", "P4", "P5",
          "L2", "L3", "L4", "L5", "L6")

#: For a state check, a move of the other groups that it never flags: L2 flags a move up or a
#: top robot not moving down (global S is neither); L3, L6 and P3's gathered half flag a robot
#: that moves (``stay`` never is), L6 only to S.
_NEUTRAL = {"L2": S, "L3": STAY, "L6": STAY, "P3-gathered": STAY}
#: Arguments judged by a round: the activated robots' views are read jointly.
_ROUND = ("P1e", "L4", "L5")


@dataclass(frozen=True)
class ChoiceVariables:
    """``x[c, k]`` numbered from 1: choice ``c``'s options are ``first[c] .. first[c] + len - 1``."""

    family: Family
    first: tuple[int, ...] = field(init=False)

    def __post_init__(self):
        first = tuple(itertools.accumulate((len(c.options) for c in self.family.choices), initial=1))
        object.__setattr__(self, "first", first)

    @property
    def count(self) -> int:
        return self.first[-1] - 1

    def var(self, c: int, k: int) -> int:
        return self.first[c] + k

    def choice(self, var: int) -> int:
        """The choice a variable belongs to."""
        return bisect.bisect_right(self.first, var) - 1

    def exactly_one(self) -> list[list[int]]:
        """Each choice takes exactly one option."""
        out = []
        for c, choice in enumerate(self.family.choices):
            out.append([self.var(c, k) for k in range(len(choice.options))])
            out += [[-self.var(c, a), -self.var(c, b)] for a, b in itertools.combinations(range(len(choice.options)), 2)]
        return out

    def picks(self, model) -> list[int]:
        """The option of every choice in a solver's model."""
        true = {v for v in model if v > 0}
        return [next(k for k in range(len(ch.options)) if self.var(c, k) in true)
                for c, ch in enumerate(self.family.choices)]

    def literals(self, picks) -> list[int]:
        return [self.var(c, k) for c, k in enumerate(picks)]


@dataclass
class ProofClauses:
    """The clauses of every argument of ``verify prove`` over one family's variables, under one
    agreement (module docstring). ``clauses[argument]`` is a set of clauses, each a sorted tuple
    of negative literals; an empty tuple means no table of the family is proven."""

    family: Family
    agreement: str
    variables: ChoiceVariables
    clauses: dict[str, set[tuple[int, ...]]]

    def formula(self, claims) -> list[tuple[int, ...]]:
        """The clauses proving every claim of ``claims`` that has an argument (sorted, each once)."""
        wanted = {a for pid in claims for a in PROOF_OF.get(pid, ())}
        return sorted(set().union(*(self.clauses[a] for a in wanted)) if wanted else set())

    def hard(self, claims) -> list[list[int]]:
        """What every table the solver may propose satisfies: each choice takes exactly one
        option, and the clauses proving ``claims``."""
        return self.variables.exactly_one() + [list(c) for c in self.formula(claims)]

    def proven(self, picks) -> dict[str, bool]:
        """Claim -> whether the table with ``picks`` satisfies its clauses (the claims of
        :data:`PROOF_OF`)."""
        pad = self.variables.count + 1
        true = np.zeros(pad + 1, dtype=bool)
        true[self.variables.literals(picks)] = True
        true[pad] = True   # the pad of a short clause: it never saves it
        # Every literal is negative: a clause fails exactly when all its variables are true
        # (an empty clause, all pad, always fails).
        holds = {a: not true[rows].all(axis=1).any() for a, rows in self._rows.items()}
        return {pid: all(holds[a] for a in args) for pid, args in PROOF_OF.items()}

    @cached_property
    def _rows(self) -> dict[str, np.ndarray]:
        """Each argument's clauses as rows of their variables, padded with ``count + 1``."""
        pad, out = self.variables.count + 1, {}
        for a, cs in self.clauses.items():
            if any(lit > 0 for c in cs for lit in c):
                raise ValueError(f"the clauses of {a} are not all negative literals")
            rows = np.full((len(cs), max((len(c) for c in cs), default=0) or 1), pad, dtype=np.int64)
            for i, c in enumerate(cs):
                rows[i, :len(c)] = [-lit for lit in c]
            out[a] = rows
        return out


def _model(family: Family, agreement: str) -> SsyncModel:
    """A model for the patches' geometry: contexts and rounds, with moves given by the caller."""
    return SsyncModel(family.base, agreement, symmetry=False)


def _options(family: Family, free: dict, view: int) -> list[tuple[int, int | None]]:
    """``(local move, option literal's (choice, option) or None)`` a table of the family can
    give ``view``: the options of its choice, or the base move of a view that is not free."""
    if view not in free:
        return [(family.base.moves[view], None)]
    c, mirrored = free[view]
    choice = family.choices[c]
    return [(frame_move("mirror", m) if mirrored else m, (c, k)) for k, m in enumerate(choice.options)]


def _reads(argument_id: str, patch) -> list[tuple[int, ...]]:
    """The groups whose moves decide the patch's local failure, read jointly, one tuple per
    independent part (module docstring)."""
    if argument_id in _ROUND:
        return [tuple(sorted({g for g, _ in patch.action}))]
    if argument_id == "P3-deadlock":
        return [(0,)]
    return [(g,) for g in range(len(patch.groups))]


#: The arguments whose local failure is not the SSYNC check itself (``Argument.fails``), and
#: how the clauses judge it: a new one must be taught here, or its clauses would test the
#: SSYNC check instead and could call a table proven that :func:`prove` does not.
_OWN_FAILURES = {"P1": "P1e's check on P1e's patches: P1e's clauses (PROOF_OF)",
                 "P3-deadlock": "the top robot stays (locality._top_stays): _fails"}


def _fails(argument, model: SsyncModel, ctx, groups, action, moves, local) -> bool:
    """The argument's local failure on a patch whose groups move ``moves`` (global) and whose
    local moves are ``local``: the checks :func:`verifier.studies.locality.prove` runs."""
    if argument.id == "P3-deadlock":  # the top robot stays
        return moves[0] == STAY
    check = argument.check
    ctx = ctx._replace(moves=moves, local=local)
    for pid, kind, _, fn in model.state_checks:
        if pid == check and (argument.kinds is None or kind in argument.kinds) and fn(ctx, model) is not None:
            return True
    after = None
    for pid, kind, _, fn in model.step_checks:
        if pid == check and (argument.kinds is None or kind in argument.kinds):
            after = model.after(groups, moves, action) if after is None else after
            if fn(ctx, action, after):
                return True
    return False


def _argument_clauses(argument, family: Family, model: SsyncModel, frames, free) -> set[tuple[int, ...]]:
    variables = ChoiceVariables(family)
    out: set[tuple[int, ...]] = set()
    memo: dict = {}
    for patch in argument.patches(frames):
        groups = list(patch.groups)
        ctx = model.context(groups)
        views = model.views(groups)
        lviews = [frame_view(FRAME_NAMES[g[2]], v) for g, v in zip(groups, views)]
        geometry = (tuple(g[:2] + (g[3],) for g in groups), patch.action)
        for read in _reads(argument.id, patch):
            distinct = sorted({lviews[g] for g in read})
            neutral = _NEUTRAL.get(argument.id, STAY)
            for combo in itertools.product(*(_options(family, free, v) for v in distinct)):
                local_move = dict(zip(distinct, (m for m, _ in combo)))
                moves = [neutral] * len(groups)
                local = [(lv, STAY) for lv in lviews]
                for g in read:
                    moves[g] = frame_move(FRAME_NAMES[groups[g][2]], local_move[lviews[g]])
                    local[g] = (lviews[g], local_move[lviews[g]])
                key = (argument.id, geometry, read, tuple(moves), tuple(local[g] for g in read))
                if key not in memo:
                    memo[key] = _fails(argument, model, ctx, groups, patch.action, moves, local)
                if memo[key]:
                    out.add(tuple(sorted({-variables.var(*lit) for _, lit in combo if lit is not None})))
    return out


def _plane_clauses(family: Family, frames, free) -> set[tuple[int, ...]]:
    """P2: a view with ``E_k`` empty must not move into ``E_k`` in any frame, each half-plane."""
    variables = ChoiceVariables(family)
    out: set[tuple[int, ...]] = set()
    for plane in HALF_PLANES:
        for cells in crossing_sets(plane):
            mask = sum(1 << d for d in cells)
            for view in range(64):
                if view & mask:
                    continue
                for f in frames:
                    name = FRAME_NAMES[f]
                    for move, lit in _options(family, free, frame_view(name, view)):
                        if frame_move(name, move) in cells:
                            out.add(() if lit is None else (-variables.var(*lit),))
    return out


def compile_arguments(family: Family, agreement: str = "one-axis") -> ProofClauses:
    """Every argument of :func:`verifier.studies.locality.prove` as clauses over the family's
    choices (module docstring). Seconds for the built-in families (P1e's patches dominate)."""
    unknown = [a.id for a in ARGUMENTS if not a.exact and a.id not in _OWN_FAILURES]
    if unknown:
        raise InternalError(f"the proof clauses do not know the local failure of {', '.join(unknown)}")
    model = _model(family, agreement)
    frames = tuple(FRAME_INDEX[f] for f in AGREEMENT_FRAMES[agreement])
    free = family.choice_of()
    # P1 is judged on P1e's patches by P1e's check (PROOF_OF): its clauses are P1e's.
    clauses = {a.id: _argument_clauses(a, family, model, frames, free) for a in ARGUMENTS if a.id != "P1"}
    clauses["P2"] = _plane_clauses(family, frames, free)
    return ProofClauses(family, agreement, ChoiceVariables(family), clauses)


@lru_cache(maxsize=8)
def _cached(family: Family, agreement: str) -> ProofClauses:
    return compile_arguments(family, agreement)


def proof_clauses(family: Family, agreement: str = "one-axis") -> ProofClauses:
    """:func:`compile_arguments`, computed once per family and agreement in a process."""
    return _cached(family, agreement)

