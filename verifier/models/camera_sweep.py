"""``--look sweep:ORDER`` reduced (docs/spec.md §5): a partial reading is kept only as far
as it can still change the Look's outcome.

Under a sweep every robot reads its six cells in a fixed order, so after ``k`` reads the
rest of its Look reads a fixed list of cells, and its outcome is a function of the
values those cells will show: the *residual* of the values read so far,
``rest -> table move``. Two readings with the same ``k`` and the same residual behave
alike forever: the same reads follow, and each ends the Look with the same move on the
same values. So the state keeps, per reading robot, ``k`` and one fixed reading with its residual
(the first in the order of :meth:`SweepModel._reductions`; :meth:`SweepModel.reading_code`);
this is an exact bisimulation of the naive model
(:class:`verifier.models.camera.CameraModel`), robot by robot.

When the residual is constant (the Look's move is decided, e.g. Algorithm 1 stays
whatever else it sees once it has seen a robot at N), the remaining reads only take
time: the robot is *decided* (``DECIDED | move``) and ends its Look with one ``end``
event, for the naive model's remaining reads at one instant. The naive robot is
reading until its last read and the decided one until its ``end``, so idle, looking and
recorded-move robots, gathered, deadlock, completing a cycle and livelock (the naive
model's definitions) are unchanged; the reads skipped are events that change neither
the configuration nor any robot's class, so every naive execution is one of this model
with those reads left out, and every execution here is a naive one with them put back
(the ``end``'s reads at its instant). Deadlocks, gathered states, Moves with their
configurations, P2's and P5's reachable extremes and gathering points, and fair cycles
(each turn completes the same cycles and has the same Moves) are therefore the same.

Events are ``("read", group)`` (the next cell of the robot's sweep, in the
configuration now), ``("end", group)`` (a decided robot) and ``("move", group)``. A
trace is the naive model's: :meth:`SweepModel.trace_events` replays the labelled
events on a :class:`verifier.traces.document.CameraSwarm` (an ``end`` reads what is
left), and a lasso is unrolled one turn, after which every robot's reading comes from
inside a turn and the turn repeats exactly.
"""

from __future__ import annotations

from ..properties.livelock import ProductNodes, cycle_through_boundary
from ..traces.document import CameraSwarm
from ..world.configuration import State, apply, vertices
from ..world.grid import OFFSETS, STAY
from ..world.rules import RuleTable
from .camera import FRAME_SHIFT, PENDING, CameraModel

__all__ = ["SweepModel", "DECIDED"]

#: The status bit of a robot whose Look's move is decided; the low three bits are the move.
DECIDED = 1 << 11

_STATUS = (1 << FRAME_SHIFT) - 1


class SweepModel(CameraModel):
    """ASYNC with ``--look sweep:ORDER``, readings up to their residual (module docstring).

    Parameters
    ----------
    table, agreement, symmetry, look : as :class:`verifier.models.camera.CameraModel`
        (``look`` a ``sweep:ORDER``).
    """

    def __init__(self, table: RuleTable, agreement: str = "one-axis", symmetry: bool = True,
                 look: str = "sweep:N,NE,SE,S,SW,NW"):
        super().__init__(table, agreement, symmetry, look)
        if self.global_order is None:
            raise ValueError(f"{look!r} is not a sweep")
        # _reduced[frame][k][values]: the status of a robot of ``frame`` that has read
        # its first k cells with ``values`` (global directions), 0 < k < 6.
        self._reduced = [self._reductions(frame) for frame in range(len(self.global_order))]

    def _reductions(self, frame: int) -> list[dict]:
        order = self.global_order[frame]
        moves = self.global_move[frame]
        out: list[dict] = [{}]
        for k in range(1, 6):
            by_residual: dict = {}
            table: dict = {}
            for bits in range(1 << k):  # a fixed order: the first reading with a residual stands for it
                values = sum(1 << order[j] for j in range(k) if bits >> j & 1)
                residual = tuple(moves[values | sum(1 << order[k + j] for j in range(6 - k) if rest >> j & 1)]
                                 for rest in range(1 << 6 - k))
                if len(set(residual)) == 1:
                    table[values] = DECIDED | residual[0]
                else:
                    table[values] = by_residual.setdefault(residual, k << 6 | values)
            out.append(table)
        return out

    def reading_code(self, frame: int, k: int, values: int) -> int:
        """The status of a robot of ``frame`` after its ``k``-th read (values read so far in
        global directions): decided, the smallest reading with its residual, or, after the
        sixth, idle or the recorded move."""
        if k == 6:
            move = self.global_move[frame][values]
            return 0 if move == STAY else PENDING | move
        return self._reduced[frame][k][values]

    def after(self, state: State, moves, action):
        kind, i = action
        c, h, code, k = state[i]
        frame = code >> FRAME_SHIFT
        s = code & _STATUS
        out = [g for j, g in enumerate(state) if j != i]
        out.append((c, h, code, k - 1))
        if kind == "move":
            dc, dh = OFFSETS[s & 7]
            out.append((c + dc, h + dh, frame << FRAME_SHIFT, 1))
        elif kind == "end":
            move = s & 7
            out.append((c, h, frame << FRAME_SHIFT | (0 if move == STAY else PENDING | move), 1))
        else:
            read = s >> 6
            d = self.global_order[frame][read]
            dc, dh = OFFSETS[d]
            values = (s & 63) | ((c + dc, h + dh) in vertices(state)) << d
            out.append((c, h, frame << FRAME_SHIFT | self.reading_code(frame, read + 1, values), 1))
        return out

    def actions(self, state: State):
        """Every event, in a fixed order: per group, its Move, its ``end`` or its next read."""
        for i, (_, _, code, _) in enumerate(state):
            s = code & _STATUS
            yield ("move" if s & PENDING else "end" if s & DECIDED else "read", i)

    # -------------------------------------------------------------- traces
    def code_of(self, swarm: CameraSwarm, r: int) -> int:
        """Robot ``r``'s code in this model's encoding, from its naive reading."""
        f = swarm.frames[r]
        if swarm.pending[r] is not None:
            return f << FRAME_SHIFT | PENDING | swarm.pending[r]
        if not swarm.read[r]:
            return f << FRAME_SHIFT
        return f << FRAME_SHIFT | self.reading_code(f, bin(swarm.read[r]).count("1"), swarm.values[r])

    def _coded(self, swarm: CameraSwarm):
        return [(c, h, self.code_of(swarm, r), 1) for r, (c, h) in enumerate(swarm.positions)]

    def naive(self, swarm: CameraSwarm, kind: str, r: int) -> list:
        """Perform the labelled event ``(kind, r)`` on the naive robots ``swarm``; returns
        its naive events (an ``end`` reads every cell left, at once)."""
        if kind == "move":
            swarm.event(self.table, "move", r)
            return [("move", r)]
        events = []
        while True:
            d = self.global_order[swarm.frames[r]][bin(swarm.read[r]).count("1")]
            _, move = swarm.event(self.table, "read", r, d)
            events.append(("read", r, d))
            if kind == "read" or move is not None:
                return events

    def _robot_of(self, swarm, state, i):
        canonical, transform = self.canonical(self._coded(swarm))
        if canonical != state:
            raise AssertionError("trace construction left the explored graph")
        c, h, code, _ = state[i]
        vertex = apply(transform, c, h)
        return next(r for r in range(len(swarm.positions))
                    if swarm.positions[r] == vertex and self.code_of(swarm, r) == code)

    def label_path(self, graph, path, final_action=None):
        """A path of the stored graph as labelled events ``(kind, robot)``, the labelled
        robots of its first state and after it (naive :class:`CameraSwarm`\\ s).
        ``final_action`` is an edge's action or ``("look", group)``: the whole Look of
        an idle robot (an ``end`` from idle). :meth:`trace_events` gives the naive events."""
        start = CameraSwarm.of_state(graph.states[path[0][0]], FRAME_SHIFT)
        swarm = start.copy()
        actions = [label[0] for _, label in path[1:]] + ([final_action] if final_action else [])
        states = [graph.states[p] for p, _ in path]
        events = []
        for k, (kind, i) in enumerate(actions):
            r = self._robot_of(swarm, states[k], i)
            kind = "end" if kind == "look" else kind
            self.naive(swarm, kind, r)
            events.append((kind, r))
        return start, events, swarm

    def trace_events(self, start: CameraSwarm, events, loop_back_to=None):
        """The naive events of the labelled ``events`` from ``start``; a lasso
        (``loop_back_to``) is unrolled one turn and loops back to the second (module
        docstring)."""
        cycle = [] if loop_back_to is None else list(events[loop_back_to:])
        swarm = start.copy()
        out, marks = [], []
        for kind, r in list(events) + cycle:
            marks.append(len(out))
            out += self.naive(swarm, kind, r)
        return out, None if loop_back_to is None else marks[loop_back_to + len(cycle)]

    # -------------------------------------------------------------- fairness
    def fair_cycle(self, members, swarm: CameraSwarm, max_nodes: int = 2_000_000):
        """A cycle inside the component ``members`` along which every robot completes a
        cycle (the read or ``end`` that ends a Look with ``stay``, or a Move) and some
        robot moves, as :meth:`CameraModel.fair_cycle`, over naive labelled robots
        keyed by this model's codes."""
        n = len(swarm.positions)
        full = (1 << n + 1) - 1

        def key(robots, done):
            h0, c0 = min((h, c) for c, h in robots.positions)
            return (tuple((c - c0, h - h0) for c, h in robots.positions),
                    tuple(self.code_of(robots, r) for r in range(n)), done)

        nodes = ProductNodes(max_nodes)
        nodes.add(key(swarm, 0), (swarm.copy(), 0))
        edges: list = []
        head = 0
        while head < len(nodes.items):
            robots, done = nodes.items[head]
            head += 1
            out = []
            for r in range(n):
                s = self.code_of(robots, r) & _STATUS
                kind = "move" if s & PENDING else "end" if s & DECIDED else "read"
                nxt = robots.copy()
                self.naive(nxt, kind, r)
                if self.canonical(self._coded(nxt))[0] not in members:
                    continue
                ended = kind != "move" and not nxt.read[r]
                completes = kind == "move" or (ended and nxt.pending[r] is None)
                acc = done | ((1 << r) if completes else 0) | ((1 << n) if kind == "move" else 0)
                boundary = acc == full
                j = nodes.add(key(nxt, 0 if boundary else acc), (nxt, 0 if boundary else acc))
                out.append((j, ((kind, r),), boundary))
            edges.append(out)
        found = cycle_through_boundary(edges)
        if found is None:
            return None
        return tuple([event for events in part for event in events] for part in found)
