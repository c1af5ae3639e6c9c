"""``verify simulate``: random and adversarial schedules on swarms of tens to thousands of robots.

Exhaustion stops at n = 12-13 (docs/claims.md); the paper's claims are about every n.
A simulation follows single runs on swarms far larger, one round (ASYNC: one event) at a
time, and checks along each run every property a run can show (docs/spec.md §7): P1, P1e, P2, the
deadlock and gathered-moves halves of P3, a fair lasso (a configuration met again, up to
translation, after a stretch of rounds that activated every robot and moved one: the
livelock half of P3), L2-L6, gathering within ``max_steps`` rounds, and P5 across the
runs from one start. A simulation proves nothing: a run without a violation is a sample.
A violation is a counterexample and the most epochs a run takes is a lower bound on the
worst case; both are written as trace documents (docs/spec.md §8) that ``verify replay``
re-checks from the definitions.

Rounds are numpy arrays over labelled robots (the compiled kernels' key layout stops at
:data:`verifier.engine.MAX_ROBOTS`): a robot's view is found by looking its six
neighbours' keys up in the sorted keys of the occupied vertices, so a round costs
O(n log n). The array checks are tested against :mod:`verifier.properties.local` and
:mod:`verifier.traces.replay` on small swarms (tests/test_simulate.py).

Starts (``starts``):

- ``random``: an *Eden cluster* grown from ``(0, 0)``: starting from that one vertex,
  each step adds a vertex drawn uniformly from the empty vertices adjacent to the
  cluster (its site perimeter), until ``n`` are occupied. This is NOT uniform over the
  connected configurations (site animals): an animal's probability is the sum, over
  the orders in which it can be grown, of the product of ``1 / perimeter size`` at each
  step, which favours compact animals over thin ones (a line of n vertices has
  probability about ``(2/(3n))^(n-2)``-small, a hexagon far more). Each start's frames are
  drawn uniformly from the agreement level's frames, robot by robot.
- ``line``: a vertical line ``(0, h)``, ``h`` even; ``diagonal``: ``(-i, i)``; both
  centred on the origin, all frames the identity.
- a file: the robots' vertices, in ``--config`` syntax (``c,h;c,h;...``), frames the
  identity.

Adversaries (SSYNC; under FSYNC every robot acts every round and nothing is chosen):

- ``random``: each round a uniformly random non-empty subset of the robots (each robot
  independently with probability 1/2, the empty set drawn again).
- ``greedy-slow``: maximises epochs one round at a time. Each round activates every
  robot not yet activated in the current epoch whose move is ``stay`` (free: it moves
  nobody and brings the epoch's end no nearer, docs/spec.md §6's argument) and one robot
  not yet activated that moves, the one whose lone move leaves the *slowness*
  ``(H_t, robots on H_t, its own change of h)`` largest (lexicographically; ties drawn
  uniformly). L2 says ``H_t`` drops every epoch, so the adversary keeps the top layer
  high and full, and moves robots down as little as it can.
- ``beam K``: a beam search over epochs. Each of up to ``K`` kept runs is continued by
  ``K`` epochs: one by the greedy rule, the others activating not-yet-activated movers
  one per round in a uniformly random order (with the free stayers as above); of the
  continuations that have not gathered, the ``K`` with the largest slowness at the
  epoch's end (distinct configurations only) are kept. The run reported is the
  continuation that gathers latest (the first found among equals).

Under ASYNC (:class:`AsyncRun`) a run is events, one robot each: an idle robot Looks (records
its move, or completes its cycle seeing ``stay``), a robot with a recorded move Moves;
epochs are docs/spec.md §6's ASYNC ones. ``random`` draws each event uniformly among the
robots whose event changes something or completes a cycle in the current epoch (a Move, a
Look that records a move, a Look that sees ``stay`` by a robot yet to complete a cycle: any
other Look is a no-op, and drawing it would only lengthen the trace); ``greedy-slow`` and
the beam's continuations are SSYNC's rules sequentialised, the free Looks first and then the
chosen mover's Look and Move at once (so they leave no move waiting: stale views are the
random adversary's).

Randomness is numpy's ``Generator`` (PCG64), seeded per start by ``(seed, 0, start)``
and per run by ``(seed, 1, run)``: a run's result depends on the seed and its index
only. With random starts, ``runs_per_start`` consecutive runs share one start, so that
P5 can be judged across them.
"""

from __future__ import annotations

import hashlib
from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Iterable

import numpy as np

from ..errors import InputError
from ..models.asynchronous import IDLE, AsyncModel
from ..models.ssync import SsyncModel
from ..properties.catalog import PROPERTIES
from ..traces.document import AsyncSwarm, Swarm, build_trace
from ..traces.provenance import table_digest
from ..traces.replay import ReplayError, replay
from ..world.configuration import FRAME_INDEX, FRAME_NAMES
from ..world.grid import AGREEMENT_FRAMES, OFFSETS, STAY, S, frame_move, frame_view, is_connected
from ..world.rules import RuleTable, is_extreme
from .promela import parse_configuration

__all__ = ["ADVERSARIES", "STARTS", "SCHEDULERS", "Kernel", "Look", "Run", "AsyncRun", "random_start",
           "named_start", "file_start", "simulate", "Simulation"]

ADVERSARIES = ("random", "greedy-slow", "beam")
STARTS = ("random", "line", "diagonal")
SCHEDULERS = ("ssync", "fsync", "async")

_BY_ID = {p.id: p for p in PROPERTIES}
_SHARED_TEXT = {("P1", "disconnection"): "the visibility graph becomes disconnected",
                ("P2", "escape"): "a robot leaves the bounding polygon of the initial configuration"}
#: Each scheduler's (property, kind) descriptions, as the exhaustive search words them.
_TEXT = {
    "ssync": {**{(p, k): text for p, k, text, _ in SsyncModel.state_checks + SsyncModel.step_checks},
              **_SHARED_TEXT,
              ("P3", "livelock"): "a fair cycle: the configuration returns, up to translation, after every robot acted"},
    "async": {**{(p, k): text for p, k, text, _ in AsyncModel.state_checks + AsyncModel.step_checks},
              **_SHARED_TEXT,
              ("P3", "livelock"): "a fair cycle: the configuration and the recorded moves return, up to "
                                  "translation, after every robot completed a cycle"},
}
_TEXT["fsync"] = _TEXT["ssync"]

#: A vertex's key is ``c * _KEY + h``: one-to-one while ``|h| < 2**31``, and a neighbour's key
#: is the key plus a constant per direction.
_KEY = 1 << 32
_DC = np.array([dc for dc, _ in OFFSETS], dtype=np.int64)
_DH = np.array([dh for _, dh in OFFSETS], dtype=np.int64)
_STEP = _DC * _KEY + _DH


def _distance(dc: int, dh: int) -> int:
    dc, dh = abs(dc), abs(dh)
    return dc + max(0, (dh - dc) // 2)


#: ``_FAR[d, m, k]``: a robot that moves ``m`` from vertex ``u`` ends more than one hop from a
#: robot that moves ``k`` (STAY: stays) from ``u``'s neighbour ``d`` (6: ``u`` itself). P1e in
#: one table lookup per (robot, neighbour vertex, move there).
_OFFSETS7 = list(OFFSETS[:6]) + [(0, 0)]
_FAR = np.array([[[_distance(_OFFSETS7[d][0] + OFFSETS[k][0] - OFFSETS[m][0],
                             _OFFSETS7[d][1] + OFFSETS[k][1] - OFFSETS[m][1]) > 1
                   for k in range(7)] for m in range(7)] for d in range(7)])


class Kernel:
    """A rule table as arrays: every robot's view and move in one configuration."""

    def __init__(self, table: RuleTable):
        self.table = table
        self.frame_views = np.array([[frame_view(f, v) for v in range(64)] for f in FRAME_NAMES], dtype=np.int64)
        self.moves = np.array(table.moves, dtype=np.int64)
        self.frame_moves = np.array([[frame_move(f, m) for m in range(7)] for f in FRAME_NAMES], dtype=np.int64)
        self.extreme = np.array([is_extreme(v) for v in range(64)])

    def look(self, c: np.ndarray, h: np.ndarray, frames: np.ndarray) -> "Look":
        keys = c * _KEY + h
        occupied = np.unique(keys)
        near = np.empty((len(keys), 7), dtype=np.int64)
        view = np.zeros(len(keys), dtype=np.int64)
        for d in range(6):
            wanted = keys + _STEP[d]
            i = np.minimum(np.searchsorted(occupied, wanted), len(occupied) - 1)
            hit = occupied[i] == wanted
            view |= hit.astype(np.int64) << d
            near[:, d] = np.where(hit, i, -1)
        near[:, 6] = np.searchsorted(occupied, keys)
        local_view = self.frame_views[frames, view]
        local_move = self.moves[local_view]
        return Look(c, h, len(occupied), near, local_view, self.extreme[local_view], local_move,
                    self.frame_moves[frames, local_move])


@dataclass
class Look:
    """One configuration as the robots see it: ``near[r, d]`` is the index (among the
    occupied vertices, sorted by key) of robot ``r``'s neighbour ``d``, -1 if empty, and
    ``near[r, 6]`` its own; ``move`` is each robot's global move."""

    c: np.ndarray
    h: np.ndarray
    vertices: int
    near: np.ndarray
    local_view: np.ndarray
    extreme: np.ndarray
    local_move: np.ndarray
    move: np.ndarray

    @property
    def gathered(self) -> bool:
        return self.vertices == 1

    def state_violations(self):
        """The state properties this configuration violates, each as ``(property, kind,
        robot)``: activating ``robot`` alone shows it (None: the configuration itself does).
        The checks of :data:`verifier.models.ssync.SsyncModel.state_checks`, over arrays."""
        move, c, h = self.move, self.c, self.h
        moving = move != STAY
        up = _DH[move] > 0
        if self.gathered and moving.any():
            yield "P3", "gathered-moves", _first(moving)
        if not self.gathered and not moving.any():
            yield "P3", "deadlock", None
        stuck = (h == h.max()) & (_DH[move] >= 0) & (not self.gathered)
        if up.any() or stuck.any():
            yield "L2", "no-descent", _first(up if up.any() else stuck)
        left, right = c.min(), c.max()
        edge = (c == left) | (c == right)
        l3 = edge & ~self.extreme & (self.local_move != STAY)
        if l3.any():
            yield "L3", "edge-moves", _first(l3)
        lowest = ((c == left) & (h == h[c == left].min())) | ((c == right) & (h == h[c == right].min()))
        l6 = lowest & (self.local_move == S)
        if l6.any():
            yield "L6", "lowest-to-v1", _first(l6)


def _first(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0])


def _bounds(c: np.ndarray, h: np.ndarray):
    """``(e_l, e_r, depth of e_l, depth of e_r)``."""
    left, right, top = c.min(), c.max(), h.max()
    return left, right, top - h[c == left].min(), top - h[c == right].min()


def lost_neighbour(look: Look, woken: np.ndarray) -> bool:
    """P1e: a robot that moves ends more than one hop from a robot that was within one hop of
    it (its own vertex included), whatever the other did (:func:`verifier.properties.local.lost_neighbour`)."""
    done = np.where(woken, look.move, STAY)
    ends = np.zeros((look.vertices, 7), dtype=bool)  # ends[v, k]: a robot on vertex v moves k
    ends[look.near[:, 6], done] = True
    movers = np.flatnonzero(done != STAY)
    if not len(movers):
        return False
    near = look.near[movers]  # (k, 7) vertices around each mover
    there = ends[np.maximum(near, 0)] & (near >= 0)[:, :, None]  # (k, 7 vertices, 7 moves)
    far = _FAR[np.arange(7)[None, :], done[movers][:, None], :]  # (k, 7, 7)
    return bool((there & far).any())


def _digest(c: np.ndarray, h: np.ndarray, frames: np.ndarray, pending: np.ndarray | None = None) -> bytes:
    """The configuration with frames (and ASYNC's recorded moves, 0..5 or
    :data:`~verifier.models.asynchronous.IDLE`) up to translation (replay's normal form, as
    bytes)."""
    h0 = h.min()
    c0 = c[h == h0].min()
    keys = ((c - c0) * _KEY + (h - h0)) * 4 + frames
    keys = np.sort(keys if pending is None else keys * 8 + pending)
    return hashlib.blake2b(keys.tobytes(), digest_size=16).digest()


@dataclass
class Finding:
    """A violation seen in a run: the rounds that show it (a prefix of the run, maybe with
    one more round activating the robot concerned)."""

    prop: str
    kind: str
    rounds: list
    loop_back_to: int | None = None


class Run:
    """One run from a start: the robots, the rounds so far and their epochs, and the
    violations seen (``findings``, shared by the copies a beam search makes: the first of
    each property, the shortest kept)."""

    def __init__(self, kernel: Kernel, c, h, frames, scheduler: str, findings: dict | None = None):
        self.kernel, self.scheduler = kernel, scheduler
        self.c, self.h, self.frames = c.copy(), h.copy(), frames
        self.n = len(c)
        self.polygon = (c.min(), c.max(), h.min(), h.max())
        self.rounds: list[np.ndarray] = []
        self.epoch = 1
        self.woken = np.zeros(self.n, dtype=bool)
        self.last_woken = np.zeros(self.n, dtype=np.int64)  # the last round (1..) each robot acted in
        self.moving = [0]  # after round t: how many of rounds 1..t moved someone
        self.seen = {_digest(c, h, frames): 0}
        self.findings = {} if findings is None else findings
        self.stopped: str | None = None  # why the run cannot go on: a disconnection, deadlock or cycle
        self.epochs: int | None = None  # the epoch it gathered in
        self.look = kernel.look(self.c, self.h, frames)
        self._check_state()

    def copy(self) -> "Run":
        other = object.__new__(type(self))
        other.__dict__.update(self.__dict__)
        other.c, other.h = self.c.copy(), self.h.copy()
        other.rounds, other.moving, other.seen = list(self.rounds), list(self.moving), dict(self.seen)
        other.woken, other.last_woken = self.woken.copy(), self.last_woken.copy()
        return other

    @property
    def done(self) -> bool:
        return self.stopped is not None or self.epochs is not None

    def _found(self, prop: str, kind: str, extra=None, loop_back_to=None) -> None:
        """Keep the rounds so far (and ``extra``, one more) as ``prop``'s violation, unless a
        violation as short is kept (copying the rounds is the cost: checked first)."""
        old = self.findings.get(prop)
        if old is None or len(self.rounds) + (extra is not None) < len(old.rounds):
            rounds = self.rounds + ([] if extra is None else [extra])
            self.findings[prop] = Finding(prop, kind, rounds, loop_back_to)

    def _check_state(self) -> None:
        look = self.look
        for prop, kind, robot in look.state_violations():
            if robot is None:
                self._found(prop, kind)
                self.stopped = kind
            else:
                self._found(prop, kind, np.arange(self.n) if self.scheduler == "fsync" else np.array([robot]))
        if look.gathered:
            # The epoch of the last round: the counter has moved on if that round ended one.
            self.epochs = 0 if not self.rounds else self.epoch if self.woken.any() else self.epoch - 1

    def step(self, woken: np.ndarray) -> None:
        """One round activating the robots of the mask ``woken``, then the step checks."""
        look, before = self.look, _bounds(self.c, self.h)
        self.rounds.append(np.flatnonzero(woken))
        t = len(self.rounds)
        moved = woken & (look.move != STAY)
        lost = lost_neighbour(look, woken)
        self.c = self.c + np.where(woken, _DC[look.move], 0)
        self.h = self.h + np.where(woken, _DH[look.move], 0)
        self.moving.append(self.moving[-1] + bool(moved.any()))
        self.last_woken[woken] = t
        self.woken |= woken
        if self.woken.all():
            self.epoch += 1
            self.woken[:] = False
        if not self._after_moves(lost, before, self.c, self.h):
            return
        self.look = self.kernel.look(self.c, self.h, self.frames)
        self._check_state()
        if self.done:
            return
        key = _digest(self.c, self.h, self.frames)
        back = self.seen.setdefault(key, t)
        # A configuration met again after a stretch that activated every robot and moved one:
        # a fair cycle, which a fair schedule can follow forever (P3's livelock half).
        if back < t and self.last_woken.min() > back and self.moving[t] > self.moving[back]:
            self._found("P3", "livelock", loop_back_to=back)
            self.stopped = "livelock"

    def _after_moves(self, lost: bool, before, c: np.ndarray, h: np.ndarray) -> bool:
        """The checks after a round (ASYNC: a Move) that moved the robots at ``c``, ``h``:
        P1e and P1 (False: the swarm is disconnected and the run stops), L4, L5 and P2."""
        if lost:
            self._found("P1e", "lost-neighbour")
            if not is_connected(zip(self.c.tolist(), self.h.tolist())):
                # Without P1e every edge of the visibility graph survives the round (each
                # moving robot stays beside each former neighbour), so only a P1e round (or
                # Move) can disconnect the swarm.
                self._found("P1", "disconnection")
                self.stopped = "disconnection"
                return False
        after = _bounds(self.c, self.h)
        if any(e0 == e1 and d1 > d0 for e0, e1, d0, d1 in ((before[0], after[0], before[2], after[2]),
                                                          (before[1], after[1], before[3], after[3]))):
            self._found("L4", "depth-increase")
        if after[1] - after[0] > before[1] - before[0]:
            self._found("L5", "width-increase")
        c0, c1, h0, h1 = self.polygon
        if ((c < c0) | (c > c1) | (h > h1) | (h < h0 - (c - c0)) | (h < h0 - (c1 - c))).any():
            self._found("P2", "escape")
        return True

    def slowness(self) -> tuple[int, int, int]:
        """``(H_t, robots on H_t, sum of h)``: what the greedy and beam adversaries keep large."""
        top = int(self.h.max())
        return top, int((self.h == top).sum()), int(self.h.sum())

    def position(self) -> tuple[int, int]:
        return int(self.c[0]), int(self.h[0])


class AsyncRun(Run):
    """One ASYNC run (docs/spec.md §5 ``async``, :mod:`verifier.models.asynchronous`): events,
    one robot each. An idle robot Looks: it records the move its table gives for the view it
    sees now (``stay`` leaves it idle and completes its cycle); a robot with a recorded move
    Moves: it performs it, however the configuration changed since its Look, and completes
    its cycle. ``rounds`` holds the events ``(kind, robot)``; an epoch ends at the first event
    by which every robot completed a cycle since it began (:func:`verifier.traces.document.event_epochs`,
    :mod:`verifier.models.async_epochs`), ``woken`` marking those that did.

    The checks are :class:`~verifier.models.asynchronous.AsyncModel`'s and replay's: P3 on
    every configuration (gathered: one vertex and no recorded move; a deadlock: no recorded
    move and every Look sees ``stay``; a gathered configuration where a Look would record a
    move), and at every Move, from the configuration it happens in, P1e, L3 (the mover on
    ``e_l`` or ``e_r`` and not extreme now), L4, L5, L6 (the lowest robot of ``e_l`` or
    ``e_r`` performing its own S) and P2, P1 after a Move that breaks P1e. L2 speaks of
    rounds and is not checked. A fair lasso: the configuration with its recorded moves met
    again, right after a Move, after events in which every robot completed a cycle and one
    moved."""

    def __init__(self, kernel: Kernel, c, h, frames, findings: dict | None = None):
        self.pending = np.full(len(c), IDLE, dtype=np.int64)
        self.occupied = Counter(zip(c.tolist(), h.tolist()))
        super().__init__(kernel, c, h, frames, "async", findings)
        self.seen = {_digest(c, h, frames, self.pending): 0}

    def copy(self) -> "AsyncRun":
        other = super().copy()
        other.pending, other.occupied = self.pending.copy(), Counter(self.occupied)
        return other

    @property
    def idle(self) -> np.ndarray:
        return self.pending == IDLE

    def _check_state(self) -> None:
        look = self.look
        if look.gathered and self.idle.all():
            moving = look.move != STAY
            if moving.any():
                self._found("P3", "gathered-moves", ("look", _first(moving)))
            # The gathering event is a Move, which completed its robot: none is marked only
            # when that Move ended the epoch and the counter has moved on.
            self.epochs = 0 if not self.rounds else self.epoch if self.woken.any() else self.epoch - 1
        elif self.idle.all() and (look.move == STAY).all():
            self._found("P3", "deadlock")
            self.stopped = "deadlock"

    def _completed(self, r: int) -> None:
        self.last_woken[r] = len(self.rounds)
        self.woken[r] = True
        if self.woken.all():
            self.epoch += 1
            self.woken[:] = False

    def event(self, r: int) -> None:
        """Robot ``r``'s next event: a Look when it is idle, else its Move."""
        if self.pending[r] == IDLE:
            self.look_at(r)
        else:
            self.move(r)

    def look_at(self, r: int) -> None:
        """Robot ``r`` (idle) Looks: nothing else changes, nothing is checked."""
        self.rounds.append(("look", r))
        self.moving.append(self.moving[-1])
        m = int(self.look.move[r])
        if m == STAY:
            self._completed(r)
        else:
            self.pending[r] = m

    def move(self, r: int) -> None:
        """Robot ``r`` performs its recorded move, then the step checks (class docstring)."""
        look, before = self.look, _bounds(self.c, self.h)
        m, was = int(self.pending[r]), (int(self.c[r]), int(self.h[r]))
        self.rounds.append(("move", r))
        self.moving.append(self.moving[-1] + 1)
        # P1e: a robot within one hop (on the mover's vertex or a neighbour) ends two away.
        lost = self.occupied[was] > 1 and _FAR[6, m, STAY]
        for d, (dc, dh) in enumerate(OFFSETS[:6]):
            lost = lost or (self.occupied[(was[0] + dc, was[1] + dh)] > 0 and _FAR[d, m, STAY])
        edge = was[0] in (before[0], before[1])
        if edge and not look.extreme[r]:
            self._found("L3", "edge-moves")
        if edge and was[1] == self.h[self.c == was[0]].min() and m == self.kernel.frame_moves[self.frames[r], S]:
            self._found("L6", "lowest-to-v1")
        new = (was[0] + OFFSETS[m][0], was[1] + OFFSETS[m][1])
        self.c[r], self.h[r] = new
        self.occupied[was] -= 1
        self.occupied[new] += 1
        self.pending[r] = IDLE
        self._completed(r)
        if not self._after_moves(lost, before, *(np.array([x]) for x in new)):
            return
        self.look = self.kernel.look(self.c, self.h, self.frames)
        self._check_state()
        if self.done:
            return
        t = len(self.rounds)
        back = self.seen.setdefault(_digest(self.c, self.h, self.frames, self.pending), t)
        if back < t and self.last_woken.min() > back and self.moving[t] > self.moving[back]:
            self._found("P3", "livelock", loop_back_to=back)
            self.stopped = "livelock"


# ---------------------------------------------------------------- adversaries

def _random_round(run: Run, rng) -> np.ndarray:
    while True:
        woken = rng.random(run.n) < 0.5
        if woken.any():
            return woken


def _free_and_one(run: Run, pick) -> np.ndarray:
    """The robots not yet activated this epoch that stay, and the mover ``pick`` chooses among
    those not yet activated (none left: the stayers end the epoch)."""
    waiting = ~run.woken
    stays = run.look.move == STAY
    woken = waiting & stays
    movers = np.flatnonzero(waiting & ~stays)
    if len(movers):
        woken[pick(run, movers)] = True
    return woken


def _slowest(run: Run, movers: np.ndarray, rng) -> int:
    """The mover whose lone move leaves ``(H_t, robots on H_t, its change of h)`` largest;
    ties drawn uniformly."""
    h = run.h
    top = h.max()
    on_top = h == top
    count = int(on_top.sum())
    below = h[~on_top]
    second = below.max() if len(below) else top
    second_count = int((h == second).sum())
    lone = on_top[movers] & (count == 1)
    top_others = np.where(lone, second, top)
    count_others = np.where(lone, second_count, count - on_top[movers])
    dh = _DH[run.look.move[movers]]
    new = h[movers] + dh
    top_after = np.maximum(top_others, new)
    count_after = np.where(new > top_others, 1, count_others + (new == top_others))
    best = np.ones(len(movers), dtype=bool)
    for score in (top_after, count_after, dh):
        best &= score == score[best].max()
    choices = movers[best]
    return int(choices[rng.integers(len(choices))]) if len(choices) > 1 else int(choices[0])


def _random_event(run: AsyncRun, rng) -> None:
    """A uniformly random event among those that change something: a Move, a Look that
    records a move, and a Look that sees ``stay`` by a robot yet to complete a cycle this
    epoch (another such Look changes nothing, and is never drawn)."""
    useful = ~run.woken | ~run.idle | (run.look.move != STAY)
    robots = np.flatnonzero(useful)
    run.event(int(robots[rng.integers(len(robots))]))


def _free_and_one_event(run: AsyncRun, pick) -> None:
    """ASYNC's counterpart of :func:`_free_and_one`: every robot yet to complete a cycle this
    epoch whose Look sees ``stay`` Looks (free), then the one mover ``pick`` chooses among
    those yet to complete one Looks and Moves at once. These adversaries leave no move
    recorded between two calls."""
    fresh = ~run.woken & run.idle
    stays = run.look.move == STAY
    for r in np.flatnonzero(fresh & stays):
        run.look_at(int(r))
    movers = np.flatnonzero(fresh & ~stays)
    if len(movers):
        r = pick(run, movers)
        run.look_at(r)
        run.move(r)


def _advance(run: Run, adversary: str, rng) -> None:
    if run.scheduler == "async":
        if adversary == "random":
            _random_event(run, rng)
        elif adversary == "greedy-slow":
            _free_and_one_event(run, lambda r, movers: _slowest(r, movers, rng))
        else:  # a beam's random continuation
            _free_and_one_event(run, lambda r, movers: int(movers[rng.integers(len(movers))]))
    elif run.scheduler == "fsync":
        run.step(np.ones(run.n, dtype=bool))
    elif adversary == "random":
        run.step(_random_round(run, rng))
    elif adversary == "greedy-slow":
        run.step(_free_and_one(run, lambda r, movers: _slowest(r, movers, rng)))
    else:  # a beam's random continuation
        run.step(_free_and_one(run, lambda r, movers: int(movers[rng.integers(len(movers))])))


def _one_run(run: Run, adversary: str, rng, max_steps: int) -> Run:
    while not run.done and len(run.rounds) < max_steps:
        _advance(run, adversary, rng)
    return run


def _beam_run(run: Run, width: int, rng, max_steps: int) -> Run:
    """The beam search of ``beam K`` (module docstring) from ``run``: the continuation that
    gathers latest, or (none gathering) the first that stopped or reached ``max_steps``."""
    beam, best, stuck = [run], None, None
    while beam:
        children = []
        for parent in beam:
            for j in range(width):
                child = parent.copy()
                policy = "greedy-slow" if j == 0 else "beam-random"
                epoch = child.epoch
                while not child.done and child.epoch == epoch and len(child.rounds) < max_steps:
                    _advance(child, policy, rng)
                if child.epochs is not None:
                    if best is None or child.epochs > best.epochs:
                        best = child
                elif child.done or len(child.rounds) >= max_steps:
                    stuck = stuck or child
                else:
                    children.append(child)
        kept, seen = [], set()
        for child in sorted(children, key=lambda child: child.slowness(), reverse=True):
            key = _digest(child.c, child.h, child.frames)
            if key not in seen and len(kept) < width:
                seen.add(key)
                kept.append(child)
        beam = kept
    return best or stuck


# ---------------------------------------------------------------- starts

def random_start(n: int, rng, agreement: str):
    """An Eden cluster of ``n`` vertices grown from the origin (module docstring) and frames
    drawn uniformly from ``agreement``'s."""
    cells = [(0, 0)]
    occupied = {(0, 0)}
    perimeter: list = []
    index: dict = {}

    def add_perimeter(cell):
        for dc, dh in OFFSETS[:6]:
            nb = (cell[0] + dc, cell[1] + dh)
            if nb not in occupied and nb not in index:
                index[nb] = len(perimeter)
                perimeter.append(nb)

    add_perimeter((0, 0))
    while len(cells) < n:
        i = int(rng.integers(len(perimeter)))
        cell = perimeter[i]
        last = perimeter.pop()
        if last != cell:
            perimeter[i] = last
            index[last] = i
        del index[cell]
        cells.append(cell)
        occupied.add(cell)
        add_perimeter(cell)
    allowed = [FRAME_INDEX[f] for f in AGREEMENT_FRAMES[agreement]]
    frames = rng.choice(allowed, size=n) if len(allowed) > 1 else np.full(n, allowed[0])
    return cells, frames.astype(np.int64)


def named_start(kind: str, n: int) -> list[tuple[int, int]]:
    """``line`` (vertical, ``h`` even) or ``diagonal`` (``(-i, i)``), centred on the origin."""
    k = (n - 1) // 2
    if kind == "line":
        return [(0, 2 * (i - k)) for i in range(n)]
    return [(k - i, i - k) for i in range(n)]


def file_start(path: str) -> list[tuple[int, int]]:
    """The robots of a file in ``--config`` syntax (one configuration, ``;`` or newlines
    between vertices), connected and on distinct vertices."""
    try:
        text = open(path, encoding="utf-8").read()
    except OSError as exc:
        raise InputError(f"--starts {path}: cannot read: {exc.strerror or exc}") from None
    try:
        cells = parse_configuration(";".join(part for part in text.replace("\n", ";").split(";") if part.strip()))
    except ValueError as exc:
        raise InputError(f"--starts {path}: {exc}") from None
    if len(set(cells)) != len(cells):
        raise InputError(f"--starts {path}: two robots on one vertex (a start has one robot per vertex)")
    if not is_connected(cells):
        raise InputError(f"--starts {path}: the configuration is not connected")
    return cells


# ---------------------------------------------------------------- the study

@dataclass
class Simulation:
    """The result of :func:`simulate`: ``document`` is the ``--json`` document
    (docs/schemas/simulation.schema.json), ``traces`` each of its trace files (relative
    path -> trace document), every one replayed."""

    document: dict
    traces: dict = field(default_factory=dict)

    @property
    def status(self) -> str:
        return self.document["status"]


def _rounds_lists(rounds) -> list[list]:
    """Rounds as lists of robots; ASYNC events as ``[kind, robot]``."""
    return [list(r) if isinstance(r, tuple) else r.tolist() for r in rounds]


def simulate(table: RuleTable, *, robots: int | None, starts: str = "random", runs: int = 10, seed: int = 0,
             adversary: str = "random", beam: int = 4, scheduler: str = "ssync", agreement: str = "one-axis",
             max_steps: int = 100_000, runs_per_start: int = 4,
             progress: Callable[[Iterable], Iterable] | None = None) -> Simulation:
    """Run ``runs`` schedules of ``adversary`` and check every property along each
    (module docstring); interrupted (KeyboardInterrupt), the runs done so far are reported
    with ``status`` ``incomplete``."""
    if scheduler not in SCHEDULERS:
        raise InputError(f"verify simulate: --scheduler {scheduler} is not simulated (only {', '.join(SCHEDULERS)})")
    if starts in STARTS:
        if robots is None:
            raise InputError("verify simulate: --robots N is required with --starts " + starts)
        fixed = None if starts == "random" else named_start(starts, robots)
    else:
        fixed = file_start(starts)
        if robots is not None and robots != len(fixed):
            raise InputError(f"verify simulate: --robots {robots}, but {starts} holds {len(fixed)} robots")
        robots = len(fixed)
    kernel = Kernel(table)
    starts_of: dict[int, tuple] = {}
    results, interrupted = [], False
    indices = range(runs) if progress is None else progress(range(runs))
    try:
        for i in indices:
            s = i // runs_per_start if fixed is None else 0
            if s not in starts_of:
                if fixed is None:
                    cells, frames = random_start(robots, np.random.default_rng([seed, 0, s]), agreement)
                else:
                    cells, frames = fixed, np.zeros(robots, dtype=np.int64)
                starts_of[s] = (np.array([c for c, _ in cells], dtype=np.int64),
                                np.array([h for _, h in cells], dtype=np.int64), frames)
            c, h, frames = starts_of[s]
            rng = np.random.default_rng([seed, 1, i])
            run = AsyncRun(kernel, c, h, frames) if scheduler == "async" else Run(kernel, c, h, frames, scheduler)
            if adversary == "beam" and scheduler != "fsync":
                run = _beam_run(run, beam, rng, max_steps)
            else:
                run = _one_run(run, adversary, rng, max_steps)
            results.append((i, s, run))
    except KeyboardInterrupt:
        interrupted = True
    return _report(table, scheduler, agreement, robots, starts, runs, seed, adversary, beam, max_steps,
                   runs_per_start, starts_of, results, interrupted)


def _start_swarm(start, scheduler: str) -> Swarm:
    """The labelled robots of a start (under ASYNC each idle: no move recorded)."""
    c, h, frames = start
    return (AsyncSwarm if scheduler == "async" else Swarm)(list(zip(c.tolist(), h.tolist())), frames.tolist())


def _report(table, scheduler, agreement, n, starts, runs, seed, adversary, beam, max_steps, runs_per_start,
            starts_of, results, interrupted) -> Simulation:
    traces: dict[str, dict] = {}

    def trace(name, **kw) -> str:
        doc = build_trace(table=table, scheduler=scheduler, agreement=agreement, **kw)
        try:
            replay(doc)
        except ReplayError as exc:
            raise AssertionError(f"a simulated {name} did not replay: {exc}") from None
        path = f"simulate/{name}.json"
        traces[path] = doc
        return path

    text = _TEXT[scheduler]
    # Per property, the shortest violation over the runs (the earliest run among equals).
    chosen: dict[str, tuple] = {}
    counts: dict[str, int] = {}
    for i, s, run in results:
        for prop, f in run.findings.items():
            counts[prop] = counts.get(prop, 0) + 1
            if prop not in chosen or len(f.rounds) < len(chosen[prop][2].rounds):
                chosen[prop] = (i, s, f)
    violations = []
    for prop in [p.id for p in PROPERTIES if p.id in chosen]:
        i, s, f = chosen[prop]
        path = trace(f"{prop}-run{i}", prop=_BY_ID[prop], kind=f.kind, description=text[(prop, f.kind)],
                     start=_start_swarm(starts_of[s], scheduler), rounds=_rounds_lists(f.rounds), loop_back_to=f.loop_back_to)
        violations.append({"property": prop, "kind": f.kind, "description": text[(prop, f.kind)], "run": i,
                           "rounds": len(f.rounds), "runs_violating": counts[prop], "trace": path})
    # P5: two runs from one start that gather on different vertices (the first pair met).
    points: dict[int, dict] = {}
    for i, s, run in results:
        if run.epochs is None or any(v["property"] == "P5" for v in violations):
            continue
        first = points.setdefault(s, {})
        first.setdefault(run.position(), (i, run))
        if len(first) > 1:
            (i0, r0), (i1, r1) = list(first.values())[:2]
            p, q = r0.position(), r1.position()
            text = (f"two schedules from one start gather on different vertices, ({p[0]},{p[1]}) and "
                    f"({q[0]},{q[1]})")
            path = trace(f"P5-run{i0}-run{i1}", prop=_BY_ID["P5"], kind="two-points", description=text,
                         start=_start_swarm(starts_of[s], scheduler), rounds=_rounds_lists(r0.rounds),
                         other=_rounds_lists(r1.rounds))
            violations.append({"property": "P5", "kind": "two-points", "description": text, "run": i1,
                               "rounds": len(r1.rounds), "runs_violating": 2, "trace": path})
    gathered = [(i, s, run) for i, s, run in results if run.epochs is not None]
    unfinished = [i for i, _, run in results if not run.done]
    witness, max_epochs = None, None
    if gathered:
        i, s, run = max(gathered, key=lambda x: (x[2].epochs, -x[0]))
        max_epochs = run.epochs
        over = max_epochs > 2.5 * (n + 1)
        kind = "bound" if over else "worst-case"
        description = (f"the most epochs over {len(results)} simulated runs ({adversary} adversary): "
                       f"gathering in epoch {max_epochs}")
        path = trace("witness", prop=_BY_ID["P4"], kind=kind, description=description,
                     start=_start_swarm(starts_of[s], scheduler), rounds=_rounds_lists(run.rounds), epochs=max_epochs)
        c, h, frames = starts_of[s]
        witness = {"run": i, "epochs": max_epochs, "rounds": len(run.rounds),
                   "start": [[a, b, FRAME_NAMES[f]] for a, b, f in zip(c.tolist(), h.tolist(), frames.tolist())],
                   "schedule": _rounds_lists(run.rounds), "trace": path}
        if over:
            violations.append({"property": "P4", "kind": "bound", "description": description, "run": i,
                               "rounds": len(run.rounds), "runs_violating": 1, "trace": path})
    epochs = [run.epochs for _, _, run in gathered]
    status = "violated" if violations else "incomplete" if interrupted or unfinished else "holds"
    document = {
        "format": "verifier-simulation/1",
        "status": status,
        "algorithm": table.name,
        "table_sha256": table_digest(table),
        "robots": n,
        "runs": runs,
        "runs_done": len(results),
        "seed": seed,
        "starts": starts,
        "runs_per_start": runs_per_start,
        "adversary": adversary,
        "beam": beam if adversary == "beam" else None,
        "scheduler": scheduler,
        "agreement": agreement,
        "max_steps": max_steps,
        "max_epochs": max_epochs,
        "epochs": {"min": min(epochs, default=None), "mean": round(sum(epochs) / len(epochs), 3) if epochs else None,
                   "max": max_epochs, "n_minus_1": n - 1, "later_2n": 2 * n, "paper": 2.5 * (n + 1)},
        "witness": witness,
        "violations": violations,
        "unfinished": unfinished,
        "interrupted": interrupted,
    }
    return Simulation(document, traces)
