"""Cutoff arguments (``verify prove``): the lemmas that are local hold for every n.

A robot's move depends only on its 1-hop view and its frame (docs/spec.md §2). A
property whose violation is made by the moves of one or two robots is therefore
settled for swarms of every size by checking *patches*: small connected
configurations that reproduce those robots' views. For each such property this
module lists its patches and gives three things:

- the **argument** (*sound*): a violation in any reachable configuration, of any
  size, shows in the first round of some patch. So if no patch shows it, the
  property holds for every n;
- its **cutoff**: the most robots a patch holds. For an *exact* argument under
  SSYNC (all but P1 and deadlock freedom, see :class:`Argument`) a violation that
  exists at all exists from an initial configuration of at most that many robots;
- why a violating patch is a **real counterexample**: a patch is a connected
  configuration, hence an initial configuration, and its one-round trace is
  built and replayed by :func:`verifier.traces.replay.replay` like every trace. A patch
  with two robots on one vertex is an initial configuration only with
  ``--multiplicity``; without it such a patch proves nothing either way and the
  property is reported ``inconclusive``.

Each property is judged by the scheduler models' own checks (:mod:`verifier.models.ssync`),
the ones the bounded search runs, on the patch's first round. *Local failure*
is that check under SSYNC with only the patch's robots of interest activated; a
property is ``proven`` when no patch fails locally. Under FSYNC every robot of
the patch moves too, so a local failure is a counterexample only if the FSYNC
round of the patch shows it (otherwise ``inconclusive``); the arguments below
use only which cells are empty and how the robots of interest move, so
``proven`` is sound under both schedulers. ASYNC has no local argument: a robot
acts on a view that may be stale by the time it moves.

As in the bounded search (docs/spec.md §7: a state that breaks P1 is not expanded),
the lemmas speak of connected reachable configurations. Reachable
configurations may hold several robots on a vertex; a robot's view does not
show them, so the patches hold one robot per vertex except where a property
needs two robots that share a vertex.

The arguments (``c`` is a robot's column; "left" is the negative ``c`` side):

**P1e** (proof of Lemma 1), cutoff 10. Two robots at distance at most 1 end more
than one hop apart only if one of them moves; where each ends depends on its
view, its frame and whether it is activated. For adjacent vertices ``u``,
``v`` the two views read the 8 cells of ``N(u) ∪ N(v)`` besides ``u`` and
``v``; each is adjacent to ``u`` or ``v``, so ``u``, ``v`` and the occupied ones
among them form a connected patch of at most 10 robots with the same two views,
and activating the same of the two robots gives the same ends. Two robots on
one vertex drift apart only if both move (differently: their frames differ);
their patch is the vertex with both robots and its occupied neighbours (a
multiplicity patch).

**P1** (Lemma 1), cutoff 10: if P1e holds for every n, every pair of neighbours
(robots on one vertex included) stays within one hop, so every edge of the
visibility graph survives the round (as an edge or a shared vertex) and a
connected configuration stays connected. P1 is proven when P1e is, violated
when a P1e patch's round disconnects the patch, and inconclusive otherwise.

**L2** (Lemma 2), cutoff 7. "No move goes up" reads one robot's move: the robot
and its occupied neighbours reproduce its view. A robot on ``H_t`` of a
non-gathered connected configuration has N, NE and NW empty (they are higher)
and a neighbour; its patch (it and its lower neighbours) is non-gathered and
has it alone on the top layer, so it moves the same way there.

**P3, deadlocks** (Theorem 2), cutoff 4. A non-gathered connected configuration
has a robot on ``H_t`` with a (lower) neighbour. If no such view makes a robot
of any frame stay, that robot moves when activated, so the configuration is
not a deadlock. When some view stays, its patch (the robot and its lower
neighbours, every frame assignment) is a real counterexample if every robot
in it stays; otherwise the argument is inconclusive.

**P3, gathered stays gathered**, cutoff 1. On a gathered configuration every
robot sees the empty view; a robot alone (n = 1) computes the same move.

**L3** (Lemma 3), cutoff 5. A robot on ``e_l`` has NW and SW empty (nothing lies
left of ``e_l``); in its patch (it and its neighbours) it is on the leftmost
column, with the same view, so the same extremeness and the same move. ``e_r``
is the mirror image.

**L6** (Lemma 6), cutoff 4. The lowest robot on ``e_l`` also has S empty; in its
patch it is the lowest robot of the leftmost column.

**L5** (Lemma 5's first step), cutoff 5. The width grows only if ``e_l`` moves
left or ``e_r`` moves right, that is, a robot on ``e_l`` moves NW or SW (or on
``e_r`` NE or SE). Activated alone in its patch, that robot moves the patch's
leftmost column one further out while its neighbours, all on its column or the
next, keep the rightmost one (two robots on one vertex with nothing around: a
multiplicity patch).

**L4** (Lemma 4), cutoff 9. ``d(e_l) = h_top - (lowest h on e_l)`` grows while
``e_l`` keeps its column only if the top rises or a robot lands below the
column's lowest robot. The top rises only if a robot moves N (its N is empty)
or moves up from ``H_t`` (N, NE, NW empty); activated alone in its patch it
rises above the patch's top, while a neighbour keeps the lowest cell of the
patch's leftmost or rightmost column. A robot lands below ``e_l``'s lowest only
if (a) that lowest robot moves S (its S, NW, SW empty), (b) a robot one column
right of it moves SW with the lowest robot as its NW (SW empty, NW occupied),
or (c) a robot one column right moves SW or NW with both empty, the lowest
robot of ``e_l`` being at least three heights above it. In (a) and (b) the
robot's patch keeps a robot of the leftmost column that stays and a higher
robot on top. In (c) the patch adds a robot three heights up on the left
column and, when the robot's N is empty, a chain of at most 6 robots at
distance 2 from it (so its view is unchanged) that joins that robot to the
patch's first occupied cell among NE, SE and S: it and its neighbours (at most
4) and the chain make 9. ``e_r`` is the mirror image.

**P2** (Lemma 7), by half-planes, cutoff 7. The polygon of docs/spec.md §7 is the
intersection of five half-planes ``φ >= β``, each a linear functional of a vertex
and a bound fixed by the initial configuration: ``c >= c_min``, ``-c >= -c_max``,
``-h >= -h_max``, ``h + c >= h_min + c_min`` and ``h - c >= h_min - c_max``
(:data:`HALF_PLANES`; the exact inequalities of
:class:`verifier.world.grid.BoundingPolygon`, in doubled coordinates). Each holds
for every robot of the initial configuration. Induction over rounds: let every
robot satisfy ``φ >= β`` before a round; a robot at ``p`` with *slack*
``k = φ(p) - β >= 0`` moving ``d`` ends at ``φ(p) + φ(d)``, below the line only if
``k + φ(d) < 0``. Every cell ``p + e`` with ``k + φ(e) < 0`` is below the line, so
empty by the hypothesis: the robot's view has that set ``E_k`` of cells empty, and
the move that would cross is into ``E_k``. So if no view with ``E_k`` empty moves
into ``E_k``, in any frame of the agreement, for each ``k < max(-φ(d))``, every
robot keeps ``φ >= β`` (a robot with more slack cannot cross: a move changes ``φ``
by at most ``max(-φ(d))``). The step reads only each mover's own view and move, so
it holds whichever robots are activated (SSYNC: several move at once, each from the
same configuration; FSYNC: all), on any number of robots, connected or not, with
several on a vertex or not. The slacks matter because a move is not a unit of
every functional: N lowers ``-h`` by 2, so a robot one height under ``h_max``
(slack 1, only N above the line) must not move N, and the diagonal half-planes
change by 2 under S and SW (SE). A half-plane whose condition fails has a failing
view; its patch (the robot and its neighbours, one round, the robot alone
activated under SSYNC) is a real counterexample when a robot ends outside the
patch's own polygon (the patch is an initial configuration); otherwise that
half-plane is inconclusive. P2 is proven when all five are.

**P3, livelock** (Theorem 2), by a ranking function (:data:`POTENTIALS`). ``Σh``
over the robots: with L2 proven no move goes up, and every move of the grid that
does not go up lowers ``h`` by 1 or 2, so every non-stuttering round lowers ``Σh``
by at least 1. With P2 proven every robot stays in the polygon, which is bounded, so
``Σh`` is bounded below and every run makes finitely many non-stuttering rounds:
no cycle of non-stuttering steps exists at all, fair or not (a cycle of the state
graph, stored up to translation and mirror, is a run that returns to a translate
or mirror image, which an unbounded number of rounds would need). P3 is proven when
its deadlock, gathered and livelock halves are: then a fair run, whose moves stop,
ends in a configuration where every activated robot stays, which is gathered (with
P1 it is connected, and no connected non-gathered configuration is a deadlock).

**P4** (Theorems 3-4), by a chain, premises P1, L2, P2. While the swarm is not
gathered it is connected (P1), so in each epoch every robot on the top layer ``H``
at the epoch's start is activated while still on ``H``, ``H`` is then still the top
(no move goes up) and it moves strictly down (L2); nobody rises to ``H``. So
``H_t`` drops by at least one layer (1 in doubled units) per epoch before gathering.
Every robot stays in the polygon (P2), whose lowest layer ``L >= h_min - w/2``
holds a single vertex (two vertices of one layer are two columns apart, and the
lower sides have slopes ±1), so a non-gathered configuration has ``H_t >= L + 1``.
A schedule that gathers in epoch ``T`` is not gathered after epoch ``T - 1``:
``h_max - (T - 1) >= L + 1``, so ``T <= (h_max - h_min) + w/2``. A connected set of
``k`` vertices has ``(h_max - h_min) + w <= 2(k - 1)`` (a spanning tree's ``k - 1``
edges each change ``|c| + |h|`` by 2, and both ranges are read along its paths),
so ``T <= 2(n - 1)``: within Theorem 4's ``5/2 (n + 1)`` and the follow-up's ``2n``
for every n. The exact ``n - 1`` that ``verify`` measures is not proven as an upper bound.

**P4's lower bound** (worst-case epochs ``>= n - 1`` for every n), by a parametric
witness (:data:`WITNESSES`), cutoff 3. The line ``L_m(d)`` of ``m`` vertices ``i·d``
(``0 <= i < m``, one direction ``d``) has three robot types: its anchor ``(0, 0)`` sees
only ``d``, a middle robot sees ``d`` and ``-d`` (the middle is translation-invariant:
every middle robot has the same view), its far end sees only ``-d``. If, in the
agreement's first frame, the anchor stays, a middle robot stays or moves ``-d`` and the
far end moves ``-d`` (three patches: each type with its neighbours), one FSYNC round takes
``L_m(d)`` to ``L_{m-1}(d)`` for every ``m >= 2`` (the robots of a vertex, of one frame
and one view, move together), and only these moves do (``m = 2`` fixes the ends,
``m = 3`` the middle), so the run from ``L_n(d)`` is first gathered after round
``n - 1``: an argument on the shape, not on n. Activating every robot each round is an
SSYNC schedule whose every round is an epoch, and under FSYNC it is the only run, so the
worst case is at least ``n - 1`` under both. For Algorithm 1 the vertical line (the top
moves S) and both diagonals (the top end moves SE or SW) are witnesses. The lower bound
needs no premise; a table whose witness' robots move otherwise withdraws that witness.

Each proven claim lists its *premises* (the claims its argument uses): P1 <= P1e,
P3 <= its three halves, P3-livelock <= the potential's, P4 <= P1, L2, P2, P5 <= L2, P2. A claim
whose premises are not all proven keeps the status ``bounded`` with the reason.

**P5** (the follow-up's fixed gathering point), by an invariant vertex, premises L2, P2.
Let ``A = min(h + c)`` and ``B = min(h - c)`` over the robots: the swarm lies in the cone
``h + c >= A``, ``h - c >= B`` whose apex is ``((A - B)/2, (A + B)/2)`` (:func:`apex`). A move
changes ``h + c`` by +2 (N, NE), 0 (SE, NW) or -2 (S, SW) and ``h - c`` by +2 (N, NW), 0
(NE, SW) or -2 (SE, S): with L2 proven no move goes up, so no robot's ``h + c`` or
``h - c`` ever grows, and a robot that attains a minimum keeps it. A minimum falls only if
a robot on that side of the cone moves S or SW (S or SE); such a robot has those two
cells empty (they lie beyond the side), and P2's half-planes ``h + c >= h_min + c_min``
and ``h - c >= h_min - c_max`` are proven exactly when no view with them empty moves into
them, in any frame, a check that does not read the bound (so it holds for ``A`` and ``B``
as well). So ``A`` and ``B`` are the same after every round, whichever robots are activated
(SSYNC, FSYNC, several on a vertex or not), and a configuration gathered on ``g`` has
``g = apex``: every schedule that gathers gathers on the apex of its initial configuration,
one vertex. (Mined first from the bounded data: the FSYNC gathering vertex of Algorithm 1
is the apex for every connected start of n <= 10, while the lowest robot, the polygon's
lower vertex and the lowest robot of ``e_l`` or ``e_r`` are not; docs/claims.md.)
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from itertools import product
from typing import Callable, Iterable, NamedTuple

from ..checking.scans import InternalError
from ..models.fsync import FsyncModel
from ..models.ssync import SsyncModel
from ..properties.catalog import PROPERTIES
from ..traces.document import build_trace, pick_robots, swarm_of_state
from ..traces.replay import ReplayError, replay
from ..world.configuration import Group, vertices
from ..world.grid import DIRECTIONS, MOVE_NAMES, NE, NW, OFFSETS, SE, STAY, SW, N, S, bounding_polygon, is_connected
from ..world.rules import RuleTable

__all__ = ["Patch", "Verdict", "ARGUMENTS", "HALF_PLANES", "crossing_sets", "POTENTIALS", "EPOCH_CHAIN", "STATUSES",
           "Witness", "WITNESSES", "WITNESS_CUTOFF", "witness_types", "witness_cases", "lower_bound_witnesses",
           "GATHERING_POINT_CHAIN", "apex", "gathering_point_verdict", "statements",
           "outcome", "plane_cases", "escapes", "prove", "polygon_verdict", "livelock_verdict", "epoch_verdict", "every_n_facts", "every_n_line", "facts_of"]

STATUSES = ("proven", "violated", "inconclusive", "bounded")


class Patch(NamedTuple):
    """A small connected configuration and the round that shows a property in it.

    ``groups`` are ``(c, h, frame, count)``; ``action`` is the SSYNC round, pairs
    ``(group index, robots activated)`` (empty for a property of the state alone);
    ``several`` says a vertex holds two robots (an initial configuration only
    with ``--multiplicity``).
    """

    groups: tuple[Group, ...]
    action: tuple[tuple[int, int], ...]
    several: bool = False

    @property
    def robots(self) -> int:
        return sum(g[3] for g in self.groups)


@dataclass
class Verdict:
    """One property's answer: ``status`` (one of :data:`STATUSES`), the ``cutoff``,
    how many ``patches`` were checked, the ``argument`` in one line, the ``reason``
    for an inconclusive or bounded verdict, for a violation its replayed ``trace``
    (n = its robots), and the ``premises``, ``parts`` and ``bound`` of a chain."""

    prop: str
    status: str
    argument: str
    cutoff: int | None = None
    patches: int = 0
    trace: dict | None = None
    reason: str | None = None
    #: The claims the argument uses (each proven when this one is).
    premises: tuple[str, ...] = ()
    #: P2: each half-plane's status; ``None`` elsewhere.
    parts: dict[str, str] | None = None
    #: P4: the bound on the worst-case epochs it proves, as a function of n.
    bound: str | None = None
    #: P4: the lower bound on the worst-case epochs its witnesses prove (``"n-1"``), else ``None``.
    lower: str | None = None
    #: P4: the ids of the parametric witnesses that hold (:data:`WITNESSES`).
    witnesses: tuple[str, ...] = ()


# ------------------------------------------------------------------ patches

def _ring(cell) -> list[tuple[int, int]]:
    c, h = cell
    return [(c + dc, h + dh) for dc, dh in OFFSETS[:6]]


def _cells(view: int, centre=(0, 0)) -> list[tuple[int, int]]:
    """The occupied neighbours of ``centre`` in a global ``view``, in direction order."""
    return [cell for d, cell in zip(DIRECTIONS, _ring(centre)) if view >> d & 1]


def _empty(view: int, *directions) -> bool:
    return not any(view >> d & 1 for d in directions)


def _on_edge(view: int) -> bool:
    """Nothing left (NW, SW) or nothing right (NE, SE): the view of a robot on ``e_l`` or ``e_r``."""
    return _empty(view, NW, SW) or _empty(view, NE, SE)


def _star_patches(frames, keep: Callable[[int], bool]) -> Iterable[Patch]:
    """A robot (group 0, activated alone) with the occupied neighbours of every view that
    ``keep`` admits, in every frame; the others take the first frame. Then two robots on a
    vertex with nothing around, one of them activated (every frame pair)."""
    rest = frames[0]
    for view in range(64):
        if keep(view):
            others = tuple((c, h, rest, 1) for c, h in _cells(view))
            for f in frames:
                yield Patch(((0, 0, f, 1),) + others, ((0, 1),))
    for f, g in product(frames, frames):
        groups = ((0, 0, f, 2),) if f == g else ((0, 0, f, 1), (0, 0, g, 1))
        yield Patch(groups, ((0, 1),), several=True)


def _edge_patches(frames) -> Iterable[Patch]:
    """P1e: adjacent robots ``u`` (group 0) and ``v`` (group 1) with every occupancy of the
    8 cells around them, every frame of each, and every non-empty activation of the two;
    then two robots of different frames on one vertex, both activated, with every view."""
    rest = frames[0]
    for d in (N, NE, SE):
        v = OFFSETS[d]
        around = sorted((set(_ring((0, 0))) | set(_ring(v))) - {(0, 0), v})
        for mask in range(1 << len(around)):
            others = tuple((c, h, rest, 1) for i, (c, h) in enumerate(around) if mask >> i & 1)
            for fu, fv in product(frames, frames):
                groups = ((0, 0, fu, 1), (v[0], v[1], fv, 1)) + others
                for action in (((0, 1),), ((1, 1),), ((0, 1), (1, 1))):
                    yield Patch(groups, action)
    for view in range(64):
        others = tuple((c, h, rest, 1) for c, h in _cells(view))
        for fu, fv in product(frames, frames):
            if fu < fv:
                yield Patch(((0, 0, fu, 1), (0, 0, fv, 1)) + others, ((0, 1), (1, 1)), several=True)


def _top_patches(frames) -> Iterable[Patch]:
    """P3 deadlocks: a robot (group 0) on the top layer with every non-empty set of lower
    neighbours, every robot in every frame."""
    for view in range(1, 64):
        if not _empty(view, N, NE, NW):
            continue
        cells = [(0, 0)] + _cells(view)
        for assignment in product(frames, repeat=len(cells)):
            yield Patch(tuple((c, h, f, 1) for (c, h), f in zip(cells, assignment)), ())


def _alone_patches(frames) -> Iterable[Patch]:
    """P3 gathered: one robot alone, in every frame."""
    for f in frames:
        yield Patch(((0, 0, f, 1),), ((0, 1),))


# The chain of L4 (c): from the robot three heights up on the left column to the first
# occupied one of N, NE, SE, S, every cell at distance 2 from the robot at (0, 0).
CHAINS = ((N, ((-1, 3),)),
           (NE, ((-1, 3), (0, 4), (1, 3))),
           (SE, ((-1, 3), (0, 4), (1, 3), (2, 2), (2, 0))),
           (S, ((-1, 3), (0, 4), (1, 3), (2, 2), (2, 0), (2, -2), (1, -3))))


def _chain_patches(frames) -> Iterable[Patch]:
    """L4 (c): a robot (group 0, activated alone) with NW and SW empty, its occupied
    neighbours, a robot three heights up on the column left of it and the chain joining
    that robot to the patch; and the mirror image of each."""
    rest = frames[0]
    for view in range(1, 64):
        if not _empty(view, NW, SW):
            continue
        chain = next(cells for d, cells in CHAINS if view >> d & 1)
        for side in (1, -1):
            others = [(side * c, h, rest, 1) for c, h in _cells(view) + list(chain)]
            for f in frames:
                yield Patch(((0, 0, f, 1),) + tuple(others), ((0, 1),))


# ------------------------------------------------------------------ judging a patch

def _round(model, patch: Patch):
    """The round a patch is judged by: its own action under SSYNC, everybody under FSYNC."""
    return patch.action if model.scheduler == "ssync" else model.everybody(list(patch.groups))


def _check(model, patch: Patch, prop: str, kinds=None):
    """The model's own check of ``prop`` on the patch's first round (SSYNC: the patch's
    action; FSYNC: everybody): ``(kind, description, action)`` or ``None``."""
    groups = list(patch.groups)
    ctx = model.context(groups)
    for pid, kind, text, check in model.state_checks:
        if pid == prop and (kinds is None or kind in kinds):
            action = check(ctx, model)
            if action is not None:
                return kind, text, action
    action = _round(model, patch)
    for pid, kind, text, check in model.step_checks:
        if pid == prop and (kinds is None or kind in kinds) and check(ctx, action, model.after(groups, ctx.moves, action)):
            return kind, text, action
    return None


def _disconnects(model, patch: Patch):
    """P1: the patch's round leaves the visibility graph disconnected."""
    groups = list(patch.groups)
    action = _round(model, patch)
    after = model.after(groups, model.moves(groups), action)
    if is_connected(vertices(after)):
        return None
    return "disconnection", "the visibility graph becomes disconnected", action


class Argument(NamedTuple):
    """A cutoff argument: the property it proves (``check`` with ``kinds`` says which of
    the models' checks judge a patch), its patches, the local failure (``None``: the
    SSYNC check itself) and the real check of a failing patch (``None``: the check
    under the run's scheduler).

    An argument is *exact* when its local failure is the SSYNC check itself: then,
    under SSYNC, a property violated anywhere is violated from a patch, and its
    first violating n is at most the cutoff. P1 and deadlock freedom are argued
    through a sufficient local condition only: when it fails, a counterexample (if
    there is one) may need more robots than any patch.
    """

    id: str
    check: str
    kinds: tuple[str, ...] | None
    patches: Callable
    text: str
    fails: Callable | None = None
    real: Callable | None = None
    #: Why a local failure that no patch turns into a counterexample leaves the question open.
    open: str | None = None
    #: The claims the argument uses besides its patches.
    premises: tuple[str, ...] = ()

    @property
    def exact(self) -> bool:
        return self.fails is None


def _top_stays(ssync, patch: Patch) -> bool:
    return ssync.moves(list(patch.groups))[0] == STAY


def _loses_edge(ssync, patch: Patch) -> bool:
    return _check(ssync, patch, "P1e") is not None


ARGUMENTS = (
    Argument("P1e", "P1e", None, _edge_patches,
             "whether two neighbours drift apart depends on their two views: they and the 8 cells "
             "around them (10 robots) reproduce both"),
    Argument("P1", "P1", None, _edge_patches,
             "if P1e holds for every n, every edge of the visibility graph stays within one hop, "
             "so the swarm stays connected", fails=_loses_edge, real=_disconnects,
             open="whether a lost edge disconnects the swarm depends on the rest of it", premises=("P1e",)),
    Argument("P3-deadlock", "P3", ("deadlock",), _top_patches,
             "a non-gathered connected configuration has a robot on H_t with a lower neighbour "
             "(4 robots); if no such view stays, that robot moves", fails=_top_stays,
             open="a deadlock needs every other robot of the swarm to stay as well"),
    Argument("P3-gathered", "P3", ("gathered-moves",), _alone_patches,
             "on a gathered configuration every robot sees the empty view, as a robot alone does"),
    Argument("L2", "L2", None, lambda frames: _star_patches(frames, lambda view: True),
             "a move depends on the mover's view (the robot and its neighbours: 7 robots); a robot "
             "on H_t has only lower neighbours, so its patch keeps it alone on top"),
    Argument("L3", "L3", None, lambda frames: _star_patches(frames, _on_edge),
             "a robot on e_l (e_r) has NW, SW (NE, SE) empty: with its neighbours (5 robots) it "
             "stays on the patch's extreme column with the same view"),
    Argument("L4", "L4", None,
             lambda frames: (*_star_patches(frames, lambda v: _empty(v, N) or _empty(v, SW) or _empty(v, SE)),
                             *_chain_patches(frames)),
             "an edge deepens only if the top rises or a robot lands below the edge's lowest: "
             "one robot's move, shown by it, its neighbours and at most one chain (9 robots)"),
    Argument("L5", "L5", None, lambda frames: _star_patches(frames, _on_edge),
             "the width grows only if a robot on e_l or e_r moves outward; alone in its patch "
             "(5 robots) it widens the patch"),
    Argument("L6", "L6", None, lambda frames: _star_patches(frames, lambda v: _empty(v, S) and _on_edge(v)),
             "the lowest robot on e_l (e_r) has S, NW, SW (S, NE, SE) empty: with its neighbours "
             "(4 robots) it is the lowest on the patch's extreme column"),
)

_ORDER = ("P1", "P1e", "P2", "P3", "P3-deadlock", "P3-gathered", "P3-livelock", "P4", "P5",
          "L2", "L3", "L4", "L5", "L6")


def _trace(model, patch: Patch, prop: str, kind: str, text: str, action) -> dict:
    """The patch's one-round trace (no round for a state property), replayed."""
    start = swarm_of_state(patch.groups)
    rounds = []
    if action:
        taken: set[int] = set()
        for g, a in action:
            c, h, f, _ = patch.groups[g]
            taken.update(pick_robots(start, (c, h), f, a, taken))
        rounds.append(sorted(taken))
    doc = build_trace(prop=next(p for p in PROPERTIES if p.id == prop), kind=kind, description=text,
                      table=model.table, scheduler=model.scheduler, agreement=model.agreement,
                      start=start, rounds=rounds)
    try:
        replay(doc)
    except ReplayError as exc:
        raise InternalError(f"a {prop} patch counterexample did not replay: {exc}") from None
    return doc


def _local_failure(argument: Argument) -> Callable:
    """``fails(ssync, patch)``: the argument's local failure (by default the SSYNC check itself)."""
    return argument.fails or (lambda m, p: _check(m, p, argument.check, argument.kinds) is not None)


def _real_check(argument: Argument) -> Callable:
    """``real(model, patch)``: a failing patch's counterexample under the run's scheduler, or ``None``."""
    return argument.real or (lambda m, p: _check(m, p, argument.check, argument.kinds))


def outcome(argument: Argument, ssync, model, patch: Patch) -> str:
    """What a patch shows, as a certificate records it: ``holds`` (no local failure),
    ``counterexample`` (it fails locally and its round under the run's scheduler shows the
    violation) or ``fails`` (a local failure only). Whether a patch with two robots on a
    vertex counts is :func:`prove`'s ``multiplicity``, not the outcome's."""
    if not _local_failure(argument)(ssync, patch):
        return "holds"
    return "counterexample" if _real_check(argument)(model, patch) else "fails"


def _judge(argument: Argument, ssync, model, multiplicity: bool) -> Verdict:
    patches = list(argument.patches(ssync.frames))
    cutoff = max(p.robots for p in patches)
    verdict = Verdict(argument.id, "proven", argument.text, cutoff, len(patches), premises=argument.premises)
    fails = _local_failure(argument)
    failing = [p for p in patches if fails(ssync, p)]
    if not failing:
        return verdict
    real = _real_check(argument)
    startable = [p for p in failing if multiplicity or not p.several]
    shown = next(((p, hit) for p in sorted(startable, key=lambda p: p.robots) if (hit := real(model, p))), None)
    if shown:
        patch, (kind, text, action) = shown
        verdict.status = "violated"
        verdict.trace = _trace(model, patch, argument.check, kind, text, action)
        return verdict
    verdict.status = "inconclusive"
    if not startable:
        verdict.reason = (f"{len(failing)} patches fail, each with two robots on a vertex: an initial "
                          "configuration only with --multiplicity")
    else:
        verdict.reason = (f"{len(failing)} patches fail locally, but no patch shows a counterexample "
                          f"under {model.scheduler}: "
                          + (argument.open or "every robot of a patch moves in the same round"))
    return verdict


# ------------------------------------------------------------------ P2: half-planes

class HalfPlane(NamedTuple):
    """One side of the polygon: every robot keeps ``a·c + b·h >= β`` (``weights`` = ``(a, b)``),
    ``β`` the functional's bound from the initial configuration's extremes."""

    id: str
    weights: tuple[int, int]


HALF_PLANES = (
    HalfPlane("c >= c_min", (1, 0)),
    HalfPlane("c <= c_max", (-1, 0)),
    HalfPlane("h <= h_max", (0, -1)),
    HalfPlane("h + c >= h_min + c_min", (1, 1)),
    HalfPlane("h - c >= h_min - c_max", (-1, 1)),
)
_ESCAPE = "a robot leaves the bounding polygon of the initial configuration"


def crossing_sets(plane: HalfPlane) -> list[frozenset[int]]:
    """The sets ``E_k`` of directions into which a robot with slack ``k`` would cross the
    line, for every slack a move can cross from (distinct sets only)."""
    a, b = plane.weights
    change = {d: a * OFFSETS[d][0] + b * OFFSETS[d][1] for d in DIRECTIONS}
    sets = [frozenset(d for d in DIRECTIONS if k + change[d] < 0) for k in range(-min(change.values()))]
    return list(dict.fromkeys(sets))


def plane_cases(ssync, plane: HalfPlane) -> Iterable[tuple[frozenset[int], int, int, Patch | None]]:
    """Every (slack set ``E_k``, view with ``E_k`` empty, frame) the half-plane's condition
    reads, with the view's patch when the frame's move goes into ``E_k`` (else ``None``)."""
    rest = ssync.frames[0]
    for cells in crossing_sets(plane):
        for view in range(64):
            if not _empty(view, *cells):
                continue
            for f in ssync.frames:
                patch = None
                if ssync.global_move[f][view] in cells:
                    others = tuple((c, h, rest, 1) for c, h in _cells(view))
                    patch = Patch(((0, 0, f, 1),) + others, ((0, 1),))
                yield cells, view, f, patch


def _crossings(ssync, plane: HalfPlane) -> tuple[int, list[Patch]]:
    """How many (slack set, view, frame) the half-plane's condition reads, and a patch for
    each view and frame that breaks it: a move into ``E_k`` with ``E_k`` empty."""
    checked, failing = 0, {}
    for _, view, f, patch in plane_cases(ssync, plane):
        checked += 1
        if patch is not None:
            failing[view, f] = patch
    return checked, list(failing.values())


def _bound(plane: HalfPlane, cells) -> int:
    """``β`` of a half-plane for an initial configuration's cells: ``a·c + b·h`` at the
    extremes the polygon uses (``c_min`` or ``c_max`` by the sign of ``a``, ``h_min`` or
    ``h_max`` by that of ``b``)."""
    a, b = plane.weights
    poly = bounding_polygon(cells)
    return a * (poly.c_min if a > 0 else poly.c_max) + b * (poly.h_min if b > 0 else poly.h_max)


def escapes(model, patch: Patch, plane: HalfPlane):
    """P2 on a patch's first round: a robot ends beyond the half-plane's side of the patch's
    own polygon (so outside the polygon)."""
    groups = list(patch.groups)
    action = _round(model, patch)
    beta, (a, b) = _bound(plane, [g[:2] for g in groups]), plane.weights
    if all(a * c + b * h >= beta for c, h in vertices(model.after(groups, model.moves(groups), action))):
        return None
    return "escape", _ESCAPE, action


def polygon_verdict(ssync, model) -> Verdict:
    """P2 by the five half-planes of :data:`HALF_PLANES` (the module docstring has the
    argument): each is proven, violated by a replayed patch, or inconclusive."""
    parts, checked, shown, failures = {}, 0, None, 0
    for plane in HALF_PLANES:
        count, failing = _crossings(ssync, plane)
        checked += count
        failures += len(failing)
        hit = next(((p, e) for p in sorted(failing, key=lambda p: p.robots) if (e := escapes(model, p, plane))),
                   None)
        parts[plane.id] = "violated" if hit else "inconclusive" if failing else "proven"
        if hit and shown is None:
            shown = hit
    verdict = Verdict("P2", "proven", "a robot on a side of the polygon has the cells beyond it empty: no "
                      "such view (the robot and its neighbours: 7 robots) moves across, so no round "
                      "crosses a side", 7, checked, parts=parts)
    if shown:
        patch, (kind, text, action) = shown
        verdict.status, verdict.trace = "violated", _trace(model, patch, "P2", kind, text, action)
    elif failures:
        verdict.status = "inconclusive"
        verdict.reason = (f"{failures} views (in a frame) move across a side they see empty, but no patch "
                          f"leaves its own polygon across that side under {model.scheduler}: "
                          + ", ".join(pid for pid, s in parts.items() if s != "proven") + " not proven")
    return verdict


# ------------------------------------------------------------------ P3: ranking functions

class Potential(NamedTuple):
    """A ranking function for the livelock half of P3: the claims that make every
    non-stuttering round lower it by at least 1 and keep it bounded below."""

    id: str
    premises: tuple[str, ...]
    text: str


POTENTIALS = (
    Potential("sum-h", ("L2", "P2"),
              "the sum of the robots' h: no move goes up (L2), so every non-stuttering round lowers it by "
              "at least 1, and it is bounded below in the polygon (P2): finitely many moves, no cycle"),
)


def livelock_verdict(verdicts: dict[str, Verdict]) -> Verdict:
    """The livelock half of P3: proven by the first potential of :data:`POTENTIALS` whose
    premises are all proven, else bounded."""
    for potential in POTENTIALS:
        if all(verdicts[p].status == "proven" for p in potential.premises):
            return Verdict("P3-livelock", "proven", f"potential {potential.id}: {potential.text}",
                           premises=potential.premises)
    missing = sorted({p for q in POTENTIALS for p in q.premises if verdicts[p].status != "proven"})
    return Verdict("P3-livelock", "bounded", "a fair cycle of the whole state graph; no potential applies",
                   reason="no potential's premises are all proven (not proven: " + ", ".join(missing) + ")")


# ------------------------------------------------------------------ P4: a chain

#: The chain of P4's bound: its premises and the worst-case epochs they give.
EPOCH_CHAIN = ("P1", "L2", "P2")
EPOCH_BOUND = (2, -2)  # 2(n - 1): a·n + b


def _within(bound: tuple[int, int], limit: tuple[Fraction, Fraction]) -> bool:
    """Whether ``a·n + b <= a'·n + b'`` for every n >= 1 (both linear: at n = 1 and in slope)."""
    (a, b), (a2, b2) = bound, limit
    return a <= a2 and a + b <= a2 + b2


def epoch_verdict(verdicts: dict[str, Verdict], witnesses: tuple[str, ...] = (), witness_patches: int = 0) -> Verdict:
    """P4's bound for every n by the chain of the module docstring (premises
    :data:`EPOCH_CHAIN`): proven when they are and the bound is within Theorem 4's
    ``5/2 (n + 1)``, else bounded.

    ``witnesses`` are the ids of the :data:`WITNESSES` that hold (:func:`witness_cases`),
    ``witness_patches`` how many robot types they read: when one holds, the verdict also
    carries the lower bound ``n - 1`` for every n, which needs no premise (it is one
    run), whatever the status of the upper bound.
    """
    missing = [p for p in EPOCH_CHAIN if verdicts[p].status != "proven"]
    text = ("H_t drops a layer per epoch before gathering (P1, L2), a non-gathered swarm stays above the "
            "polygon's lowest vertex (P2), and a connected start has height range + width <= 2(n-1): "
            "worst-case epochs <= 2(n-1)")
    if witnesses:
        text = (f"worst-case epochs >= n-1 for every n (witness {witnesses[0]}: the line of n robots whose "
                f"far end steps back onto its neighbour each round, {witness_patches} robot types checked; "
                f"an FSYNC run, so an SSYNC schedule of one epoch a round); {text}")
    found = dict(cutoff=WITNESS_CUTOFF if witness_patches else None, patches=witness_patches,
                 lower="n-1" if witnesses else None, witnesses=tuple(witnesses))
    if missing:
        return Verdict("P4", "bounded", text, reason="premises not proven: " + ", ".join(missing), **found)
    within = [name for name, limit in (("the follow-up's 2n", (2, 0)), ("Theorem 4's 5/2 (n+1)", (Fraction(5, 2),) * 2))
              if _within(EPOCH_BOUND, limit)]
    if "Theorem 4's 5/2 (n+1)" not in within:
        return Verdict("P4", "bounded", text, reason="the chain's bound exceeds 5/2 (n+1)", **found)
    return Verdict("P4", "proven", f"{text}, within {' and '.join(within)}", premises=EPOCH_CHAIN, bound="2(n-1)",
                   **found)


# ------------------------------------------------------------------ P4: a parametric witness of n - 1

class Witness(NamedTuple):
    """A parametric witness of the lower bound: the line ``L_m(d) = {i·d : 0 <= i < m}``
    of ``m`` vertices from its *anchor* ``(0, 0)`` in direction ``d`` (``direction``), every
    robot in the agreement's first frame."""

    id: str
    direction: int


WITNESSES = tuple(Witness(f"line-{MOVE_NAMES[d]}", d) for d in DIRECTIONS)
#: The most robots a witness' patch holds: a middle robot and its two neighbours.
WITNESS_CUTOFF = 3


def _back(d: int) -> int:
    """The direction opposite ``d`` (the directions run clockwise, six of them)."""
    return (d + 3) % 6


def witness_types(witness: Witness) -> tuple[tuple[str, tuple[int, ...], tuple[int, ...]], ...]:
    """The robot types of ``L_m(d)`` for ``m >= 2``: ``(type, occupied directions of its
    view, the moves the witness allows)``. The anchor stays, a middle robot stays or steps
    back, the far end steps back onto its neighbour (``m = 2`` has no middle robot). These
    are exactly the moves that take ``L_m(d)`` to ``L_{m-1}(d)`` for every ``m >= 2``
    (``m = 2`` fixes the ends, ``m = 3`` the middle)."""
    d, back = witness.direction, _back(witness.direction)
    return (("anchor", (d,), (STAY,)), ("middle", (d, back), (STAY, back)), ("far end", (back,), (back,)))


def witness_cases(ssync, witness: Witness) -> list[tuple[str, Patch, tuple[int, ...], bool]]:
    """Each robot type of the witness as ``(type, patch, allowed moves, holds)``: the patch is
    the robot (group 0) and its neighbours, all in the first frame and all activated (an
    FSYNC round), and ``holds`` says the robot's move in it is an allowed one."""
    f = ssync.frames[0]
    cases = []
    for name, occupied, allowed in witness_types(witness):
        groups = ((0, 0, f, 1),) + tuple((*OFFSETS[d][:2], f, 1) for d in occupied)
        patch = Patch(groups, tuple((i, 1) for i in range(len(groups))))
        cases.append((name, patch, allowed, ssync.moves(list(groups))[0] in allowed))
    return cases


def lower_bound_witnesses(ssync) -> tuple[tuple[str, ...], int]:
    """The ids of the :data:`WITNESSES` whose every robot type holds, and how many types
    were checked.

    The argument (for every n, by induction on ``m``, not on n): every robot of ``L_m(d)``
    sees one of its three types' views, a view reads only the six neighbours, and the
    middle ones are translates of each other. If the anchor stays, the middle robots stay
    (or all step back) and the far end's robots step back (the robots of a vertex share its
    view and, here, the first frame, so they move together), one FSYNC round takes
    ``L_m(d)`` to ``L_{m-1}(d)`` for every ``m >= 2``, so the
    run from ``L_n(d)``, an initial configuration of n robots on distinct vertices, is
    first gathered after round ``n - 1``. Activating everybody in every round is an SSYNC
    schedule in which each round is an epoch (docs/spec.md §6), and under FSYNC it is the
    only run: the worst-case epochs of n robots are at least ``n - 1`` for every n, under
    both schedulers, in the setting's first frame (the adversary chooses the frames with
    explicit frames; an invariant table ignores them).
    """
    holding, checked = [], 0
    for witness in WITNESSES:
        cases = witness_cases(ssync, witness)
        checked += len(cases)
        if all(holds for *_, holds in cases):
            holding.append(witness.id)
    return tuple(holding), checked


# ------------------------------------------------------------------ the statements, for the generated page

#: The headings of this module docstring's arguments and the claim each one argues.
_HEADINGS = {"P1e": "P1e", "P1": "P1", "L2": "L2", "P3, deadlocks": "P3-deadlock",
             "P3, gathered stays gathered": "P3-gathered", "L3": "L3", "L4": "L4", "L5": "L5", "L6": "L6",
             "P2": "P2", "P3, livelock": "P3-livelock", "P4": "P4", "P4's lower bound": "P4", "P5": "P5"}


def statements() -> dict[str, list[str]]:
    """Claim id -> the paragraphs of this module's docstring that state its argument, each
    joined into one line, in the docstring's order (P4 has two: its upper and its lower
    bound). ``verify prove --markdown`` prints them, so the proof page says what the code
    argues. A heading not in :data:`_HEADINGS` is an ``InternalError``: every argument must
    reach the page."""
    found: dict[str, list[str]] = {}
    for paragraph in __doc__.split("\n\n"):
        text = " ".join(line.strip() for line in paragraph.strip().splitlines())
        if not text.startswith("**"):
            continue
        heading = text[2:text.index("**", 2)]
        if heading not in _HEADINGS:
            raise InternalError(f"the argument {heading!r} of verifier.studies.locality names no claim")
        found.setdefault(_HEADINGS[heading], []).append(text)
    return found


# ------------------------------------------------------------------ P5: an invariant vertex

#: The claims P5's argument uses: no move goes up, and the polygon's half-planes (of which it
#: reads the two lower diagonal ones, whose check holds for any bound).
GATHERING_POINT_CHAIN = ("L2", "P2")


def apex(cells: Iterable[tuple[int, int]]) -> tuple[int, int]:
    """The apex of the lower cone of ``cells``: the vertex where the lines ``h + c = A`` and
    ``h - c = B`` meet, ``A = min(h + c)`` and ``B = min(h - c)`` over the cells (both even,
    so the apex is a vertex). P5's argument shows that a schedule that gathers gathers on
    the apex of its initial configuration.

    >>> apex([(0, 0), (-1, 1), (-2, 2)]), apex([(0, 0), (2, 0), (1, 1)])
    ((0, 0), (1, -1))
    """
    cells = list(cells)
    a, b = min(h + c for c, h in cells), min(h - c for c, h in cells)
    return (a - b) // 2, (a + b) // 2


def gathering_point_verdict(verdicts: dict[str, Verdict]) -> Verdict:
    """P5 for every n by the invariant of the module docstring (premises
    :data:`GATHERING_POINT_CHAIN`): proven when they are, else bounded."""
    text = ("every schedule that gathers gathers on the apex of the start's lower cone, where h + c = min(h + c) "
            "meets h - c = min(h - c): no move goes up (L2), so no robot's h + c or h - c grows, and no robot "
            "on a side of the cone moves across it (P2's lower diagonal half-planes), so both minima never change")
    missing = [p for p in GATHERING_POINT_CHAIN if verdicts[p].status != "proven"]
    if missing:
        return Verdict("P5", "bounded", text, reason="premises not proven: " + ", ".join(missing))
    return Verdict("P5", "proven", text, premises=GATHERING_POINT_CHAIN)


def prove(table: RuleTable, *, scheduler: str = "ssync", agreement: str = "one-axis",
          multiplicity: bool = False) -> dict[str, Verdict]:
    """Every property's verdict for every n, in the order of docs/spec.md §7.

    Parameters
    ----------
    table : RuleTable
    scheduler : {"ssync", "fsync"}
        ASYNC has no local argument (a robot acts on a stale view); it is refused
        with ``ValueError``.
    agreement : {"one-axis", "two-axis", "direction-only"}
    multiplicity : bool
        Whether patches with two robots on a vertex count as initial configurations.
    """
    if scheduler not in ("ssync", "fsync"):
        raise ValueError(f"no cutoff arguments under {scheduler}: a robot may act on a stale view")
    ssync = SsyncModel(table, agreement, symmetry=False)
    model = ssync if scheduler == "ssync" else FsyncModel(table, agreement, symmetry=False)
    verdicts = {a.id: _judge(a, ssync, model, multiplicity) for a in ARGUMENTS}
    verdicts["P2"] = polygon_verdict(ssync, model)
    verdicts["P3-livelock"] = livelock_verdict(verdicts)
    verdicts["P4"] = epoch_verdict(verdicts, *lower_bound_witnesses(ssync))
    verdicts["P5"] = gathering_point_verdict(verdicts)
    verdicts["P3"] = _theorem_2(verdicts)
    return {pid: verdicts[pid] for pid in _ORDER}


_HALVES = ("P3-deadlock", "P3-gathered", "P3-livelock")


def _theorem_2(verdicts: dict[str, Verdict]) -> Verdict:
    """P3 from its halves: violated when one has a local counterexample, proven when all three
    are proven, else bounded."""
    verdict = Verdict("P3", "bounded", "no deadlock, gathered stays gathered and no livelock: its three halves")
    violated = [verdicts[h] for h in _HALVES if verdicts[h].status == "violated"]
    if violated:
        half = violated[0]
        verdict.status, verdict.trace = "violated", half.trace
        verdict.cutoff, verdict.patches = half.cutoff, half.patches
        verdict.reason = f"its {half.prop[3:]} half has a local counterexample"
    elif all(verdicts[h].status == "proven" for h in _HALVES):
        verdict.status, verdict.premises = "proven", _HALVES
    else:
        verdict.reason = "not proven: " + ", ".join(h for h in _HALVES if verdicts[h].status != "proven")
    return verdict


@lru_cache(maxsize=64)
def facts_of(moves: tuple, scheduler: str, agreement: str, multiplicity: bool) -> tuple[tuple, tuple]:
    """The statuses :func:`prove` gives and P4's ``(lower, upper)`` bounds on the worst-case
    epochs (``"n-1"``, ``"2(n-1)"`` or ``None``), kept in :mod:`verifier.cache` under the
    table's digest, the setting and the digest of the package's source (so an entry is
    never read by other code than the one that computed it): computed, they add 0.2 s to
    every check, however small."""
    from ..cache import key, load, source_digest, store
    from ..traces.provenance import table_digest
    table = RuleTable("table", moves)
    digest = key("every-n", {"table_sha256": table_digest(table), "scheduler": scheduler,
                             "agreement": agreement, "multiplicity": multiplicity, "code": source_digest()})
    cached = load("every-n", digest)
    if _is_facts(cached):
        return tuple(map(tuple, cached["statuses"])), tuple(cached["epochs"])
    found = prove(table, scheduler=scheduler, agreement=agreement, multiplicity=multiplicity)
    statuses = tuple((pid, v.status) for pid, v in found.items())
    epochs = (found["P4"].lower, found["P4"].bound)
    store("every-n", digest, {"statuses": [list(pair) for pair in statuses], "epochs": list(epochs)})
    return statuses, epochs


def _is_facts(value) -> bool:
    """Whether a cache entry's value is :func:`facts_of`'s: a status per property in
    :func:`prove`'s order, and two bounds."""
    if not (isinstance(value, dict) and isinstance(value.get("statuses"), list)
            and isinstance(value.get("epochs"), list) and len(value["epochs"]) == 2):
        return False
    statuses = value["statuses"]
    return ([p[0] if isinstance(p, list) and len(p) == 2 else None for p in statuses] == list(_ORDER)
            and all(p[1] in STATUSES for p in statuses)
            and all(b is None or isinstance(b, str) for b in value["epochs"]))


def every_n_facts(table: RuleTable, scheduler: str, agreement: str, multiplicity: bool) -> tuple:
    """What ``verify``'s report says for every n (cached by the table's moves): property id ->
    status (its "every n" column), and P4's ``(lower, upper)`` bounds on the worst-case epochs,
    each ``None`` when not proven. Under ASYNC every property is ``bounded`` and no bound holds."""
    if scheduler not in ("ssync", "fsync"):
        return {pid: "bounded" for pid in _ORDER}, (None, None)
    statuses, epochs = facts_of(tuple(table.moves), scheduler, agreement, multiplicity)
    return dict(statuses), epochs


def every_n_line(statuses: dict[str, str], epochs: tuple = (None, None)) -> str:
    """One sentence: which properties hold for every n, and which only as far as searched;
    then P4's bounds on the worst-case epochs for every n (``epochs``: lower, upper), and
    that the exact worst case is bounded unless they meet."""
    parts = [f"{status} {', '.join(pid for pid, s in statuses.items() if s == status)}"
             for status in STATUSES if status in statuses.values()]
    line = "Every n (verify prove): " + "; ".join(parts) + "."
    lower, upper = epochs
    bounds = ([f">= {lower}"] if lower else []) + ([f"<= {upper}"] if upper else [])
    if lower and lower == upper:
        line += f" Worst-case epochs for every n: exactly {lower}."
    elif bounds:
        line += f" Worst-case epochs for every n: {', '.join(bounds)}; the exact value bounded."
    return line
