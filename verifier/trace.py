"""Counterexample traces (SPEC §8): labelled robots, JSON, text pictures, and replay.

A trace names its robots ``0..n-1`` so that fairness and "the robot that moved"
can be checked, although the algorithm never sees the names. Each step lists,
per (vertex, frame), how many robots were activated, their move and their
names, then the configuration after the step. A livelock is a lasso: after the
last step the configuration equals, up to translation, the one after step
``loop_back_to``.

:func:`replay` is deliberately independent of the explorer: a plain list of
robot positions, the rule table looked up view by view, and each property
re-checked from its definition. A trace that does not replay is an internal
error, never a result.
"""

from __future__ import annotations

import json
from collections import Counter

from .configuration import FRAME_INDEX, FRAME_NAMES
from .grid import MOVE_NAMES, OFFSETS, S, STAY, frame_move, frame_view
from .picture import grid_lines
from .rules import RuleTable, is_extreme, parse_table, table_document

__all__ = ["Swarm", "build_trace", "replay", "trace_text", "load_trace", "ReplayError", "FORMAT"]

FORMAT = "verifier-trace/1"
UNITS = "doubled coordinates (c, h): x = c*sqrt(3)/2, y = h/2; one hop = 1 column or 2 heights"


class ReplayError(Exception):
    """A trace that is not a legal run of the scheduler or does not show its violation."""


class Swarm:
    """Labelled robots: ``positions[r]`` and ``frames[r]`` (a frame index) of robot ``r``."""

    def __init__(self, positions, frames):
        self.positions = [tuple(p) for p in positions]
        self.frames = list(frames)

    def occupied(self) -> set:
        return set(self.positions)

    def local_view(self, r: int) -> int:
        occupied = self.occupied()
        c, h = self.positions[r]
        view = sum(1 << d for d in range(6)
                   if (c + OFFSETS[d][0], h + OFFSETS[d][1]) in occupied)
        return frame_view(FRAME_NAMES[self.frames[r]], view)

    def local_move(self, table: RuleTable, r: int) -> int:
        return table.moves[self.local_view(r)]

    def move(self, table: RuleTable, r: int) -> int:
        """The global move robot ``r`` computes from the current configuration."""
        return frame_move(FRAME_NAMES[self.frames[r]], self.local_move(table, r))

    def step(self, table: RuleTable, activated) -> dict[int, int]:
        """One SSYNC round: every activated robot Looks at the same configuration, then all Move."""
        moves = {r: self.move(table, r) for r in activated}
        for r, m in moves.items():
            dc, dh = OFFSETS[m]
            self.positions[r] = (self.positions[r][0] + dc, self.positions[r][1] + dh)
        return moves

    def groups(self) -> list[dict]:
        counts = Counter(zip(self.positions, self.frames))
        return [{"vertex": list(p), "frame": FRAME_NAMES[f], "count": k}
                for (p, f), k in sorted(counts.items(), key=lambda x: (-x[0][0][1], x[0][0][0], x[0][1]))]

    def copy(self) -> "Swarm":
        return Swarm(self.positions, self.frames)


class AsyncSwarm(Swarm):
    """Labelled robots under ASYNC: each also has the move it recorded at its last Look
    (``None`` when idle)."""

    def __init__(self, positions, frames, pending=None):
        super().__init__(positions, frames)
        self.pending = list(pending) if pending is not None else [None] * len(self.positions)

    def copy(self) -> "AsyncSwarm":
        return AsyncSwarm(self.positions, self.frames, self.pending)

    def event(self, table: RuleTable, kind: str, r: int) -> int:
        """A Look (records the computed move unless it is ``stay``) or a Move (performs the
        recorded move); returns the move."""
        if kind == "look":
            if self.pending[r] is not None:
                raise ReplayError(f"robot {r} Looks while it has a recorded move")
            move = self.move(table, r)
            if move != STAY:
                self.pending[r] = move
            return move
        move = self.pending[r]
        if move is None:
            raise ReplayError(f"robot {r} Moves with no recorded move")
        dc, dh = OFFSETS[move]
        self.positions[r] = (self.positions[r][0] + dc, self.positions[r][1] + dh)
        self.pending[r] = None
        return move

    def gathered(self) -> bool:
        return len(set(self.positions)) == 1 and all(p is None for p in self.pending)

    def groups(self) -> list[dict]:
        counts = Counter(zip(self.positions, self.frames, self.pending))
        order = lambda x: (-x[0][0][1], x[0][0][0], x[0][1], -1 if x[0][2] is None else x[0][2])
        return [{"vertex": list(p), "frame": FRAME_NAMES[f], "pending": None if m is None else MOVE_NAMES[m],
                 "count": k} for (p, f, m), k in sorted(counts.items(), key=order)]


def swarm_of_state(state, frame_shift: int = 0, kind=Swarm) -> Swarm:
    """Label the robots of a state group by group, in the state's own coordinates.

    ``frame_shift`` drops the bits that models fold into the frame index (the
    epoch graph's activated flag, ASYNC's recorded move); robots start idle.
    """
    positions, frames = [], []
    for c, h, f, k in state:
        positions += [(c, h)] * k
        frames += [f >> frame_shift] * k
    return kind(positions, frames)


def pick_robots(swarm: Swarm, vertex, frame: int, count: int, taken: set) -> list[int]:
    """The ``count`` lowest-named robots on ``vertex`` with ``frame`` not yet ``taken``."""
    ids = [r for r, (p, f) in enumerate(zip(swarm.positions, swarm.frames))
           if p == tuple(vertex) and f == frame and r not in taken][:count]
    if len(ids) < count:
        raise AssertionError("trace construction: not enough robots at a vertex")
    return ids


def build_trace(*, prop, kind: str, description: str, table: RuleTable, scheduler: str, agreement: str,
                start: Swarm, rounds, loop_back_to: int | None = None, epochs: int | None = None) -> dict:
    """Run ``rounds`` (each a list of activated robot names) from ``start`` and record the trace.

    With ``epochs`` (a worst-case witness, P4) every step is marked with the
    epoch it belongs to (SPEC §6) and the document claims that gathering happens
    in epoch ``epochs``.
    """
    swarm = start.copy()
    steps = []
    epoch_of = epoch_numbers(rounds, len(start.positions)) if scheduler != "async" else []
    for k, activated in enumerate(rounds, 1):
        if scheduler == "async":
            kind_of_event, r = activated
            vertex, frame = list(swarm.positions[r]), FRAME_NAMES[swarm.frames[r]]
            move = swarm.event(table, kind_of_event, r)
            steps.append({"step": k, "event": kind_of_event, "robot": r, "vertex": vertex, "frame": frame,
                          "move": MOVE_NAMES[move], "configuration": swarm.groups()})
            continue
        activated = sorted(set(activated))
        moves = swarm.step(table, activated)
        before = {r: (swarm.positions[r][0] - OFFSETS[m][0], swarm.positions[r][1] - OFFSETS[m][1])
                  for r, m in moves.items()}
        entries: dict = {}
        for r in activated:
            key = (before[r], swarm.frames[r], moves[r])
            entries.setdefault(key, []).append(r)
        steps.append({
            "step": k,
            "activated": [{"vertex": list(v), "frame": FRAME_NAMES[f], "count": len(ids),
                           "move": MOVE_NAMES[m], "robots": ids}
                          for (v, f, m), ids in sorted(entries.items(), key=lambda x: (-x[0][0][1], x[0][0][0], x[0][1]))],
            "configuration": swarm.groups(),
        })
        if epochs is not None:
            steps[-1]["epoch"] = epoch_of[k - 1]
    doc = {
        "format": FORMAT,
        "property": prop.id,
        "lemma": prop.lemma,
        "kind": kind,
        "description": description,
        "scheduler": scheduler,
        "agreement": agreement,
        "algorithm": table_document(table),
        "n": len(start.positions),
        "units": UNITS,
        "initial": [{"robot": r, "vertex": list(p), "frame": FRAME_NAMES[f]}
                    for r, (p, f) in enumerate(zip(start.positions, start.frames))],
        "steps": steps,
        "loop_back_to": loop_back_to,
    }
    if epochs is not None:
        doc["epochs"] = epochs
    return doc


def epoch_numbers(rounds, n: int) -> list[int]:
    """The epoch (SPEC §6: shortest runs of rounds activating every robot, back to back
    from round 1) that each round belongs to."""
    numbers, epoch, seen = [], 1, set()
    for activated in rounds:
        numbers.append(epoch)
        seen.update(activated)
        if len(seen) == n:
            epoch, seen = epoch + 1, set()
    return numbers


def load_trace(path) -> dict:
    from .errors import InputError
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except (OSError, ValueError) as exc:
        raise InputError(f"{path}: cannot read trace: {exc}") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(f"{path}: not a {FORMAT} trace")
    return doc


# ---------------------------------------------------------------- replay

def _dist(a, b):
    dc, dh = abs(a[0] - b[0]), abs(a[1] - b[1])
    return dc + max(0, (dh - dc) // 2)


def _connected(points) -> bool:
    points = set(points)
    todo = [next(iter(points))]
    seen = set(todo)
    while todo:
        p = todo.pop()
        for q in points:
            if q not in seen and _dist(p, q) == 1:
                seen.add(q)
                todo.append(q)
    return seen == points


def _outside_polygon(first, positions) -> bool:
    """Whether a robot is outside the bounding polygon (SPEC §7 P2) of ``first``."""
    cs = [c for c, _ in first]
    hs = [h for _, h in first]
    c0, c1, h0, h1 = min(cs), max(cs), min(hs), max(hs)
    inside = lambda c, h: c0 <= c <= c1 and h <= h1 and h >= h0 - (c - c0) and h >= h0 - (c1 - c)
    return any(not inside(c, h) for c, h in positions)


def _normal_multiset(swarm: Swarm):
    h0, c0 = min((h, c) for c, h in swarm.positions)
    return Counter(((c - c0, h - h0), f) for (c, h), f in zip(swarm.positions, swarm.frames))


def _edge_facts(positions):
    cs = [c for c, _ in positions]
    top = max(h for _, h in positions)
    lowest = {}
    for c, h in positions:
        lowest[c] = min(h, lowest.get(c, h))
    return min(cs), max(cs), top, lowest


def _check_violation(doc, table, history, activations, moves_taken):
    """Whether the trace's last step (or final configuration) shows its claimed violation."""
    prop, kind = doc["property"], doc["kind"]
    final = history[-1]
    if prop == "P1":
        return not _connected(final.positions)
    if prop == "P2":
        return _outside_polygon(history[0].positions, final.positions)
    if prop == "P3" and kind == "deadlock":
        return (len(set(final.positions)) > 1
                and all(final.move(table, r) == STAY for r in range(len(final.positions))))
    if prop == "P3" and kind == "livelock":
        return _fair_lasso(doc, history, activations, moves_taken)
    if prop == "P4":
        return _attains_epochs(doc, history, activations)
    if not activations:
        return False
    before, after, moved = history[-2], history[-1], moves_taken[-1]
    woken = activations[-1]
    if prop == "P3":  # a gathered configuration that moves
        return len(set(before.positions)) == 1 and any(m != STAY for m in moved.values())
    if prop == "P1e":
        return any(_dist(before.positions[r], before.positions[q]) <= 1
                   and _dist(after.positions[r], after.positions[q]) > 1
                   for r, m in moved.items() if m != STAY for q in range(len(before.positions)))
    l0, r0, top0, low0 = _edge_facts(before.positions)
    l1, r1, top1, low1 = _edge_facts(after.positions)
    if prop == "L2":
        up = any(OFFSETS[m][1] > 0 for m in moved.values())
        stuck = len(set(before.positions)) > 1 and any(
            before.positions[r][1] == top0 and OFFSETS[moved[r]][1] >= 0 for r in woken)
        return up or stuck
    if prop == "L3":
        return any(before.positions[r][0] in (l0, r0) and not is_extreme(before.local_view(r))
                   and moved[r] != STAY for r in woken)
    if prop == "L4":
        return any(e0 == e1 and top1 - low1[e1] > top0 - low0[e0] for e0, e1 in ((l0, l1), (r0, r1)))
    if prop == "L5":
        return r1 - l1 > r0 - l0
    if prop == "L6":
        return any(before.positions[r][0] in (l0, r0) and before.positions[r][1] == low0[before.positions[r][0]]
                   and before.local_move(table, r) == S for r in woken)
    return False


def _attains_epochs(doc, history, activations):
    """A worst-case witness: the robots gather for the first time in the last step, in the
    claimed epoch; as a P4 violation (kind ``bound``) that epoch exceeds 5/2 (n+1)."""
    n = len(history[0].positions)
    claimed = doc.get("epochs")
    gathered = [len(set(h.positions)) == 1 for h in history]
    if not isinstance(claimed, int):
        return False
    if not activations:
        return claimed == 0 and gathered[0]
    if any(gathered[:-1]) or not gathered[-1]:
        return False
    numbers = epoch_numbers(activations, n)
    if any(step.get("epoch") != e for step, e in zip(doc["steps"], numbers)):
        return False
    return numbers[-1] == claimed and (doc["kind"] != "bound" or claimed > 2.5 * (n + 1))


def _fair_lasso(doc, history, activations, moves_taken):
    k = doc.get("loop_back_to")
    if not isinstance(k, int) or not 0 <= k < len(activations):
        return False
    cycle = range(k, len(activations))
    if _normal_multiset(history[k]) != _normal_multiset(history[-1]):
        return False
    if any(len(set(history[i].positions)) == 1 for i in range(k, len(history))):
        return False
    woken = set().union(*(activations[i] for i in cycle))
    moved = any(m != STAY for i in cycle for m in moves_taken[i].values())
    return moved and woken == set(range(len(history[0].positions)))


def replay(doc: dict) -> str:
    """Re-execute a trace; return a one-line confirmation or raise :class:`ReplayError`."""
    try:
        table = parse_table(json.dumps(doc["algorithm"]), "trace algorithm")
        robots = doc["initial"]
        positions = [tuple(r["vertex"]) for r in robots]
        frames = [FRAME_INDEX[r["frame"]] for r in robots]
        if [r["robot"] for r in robots] != list(range(len(robots))):
            raise ReplayError("robots must be named 0..n-1 in order")
    except (KeyError, TypeError, ValueError) as exc:
        raise ReplayError(f"malformed trace: {exc!r}") from None
    if doc.get("scheduler") not in ("ssync", "fsync", "async"):
        raise ReplayError(f"cannot replay scheduler {doc.get('scheduler')!r}")
    allowed = {"one-axis": ("identity", "mirror"), "two-axis": ("identity",),
               "direction-only": ("identity", "mirror", "flip-y", "rotate-180")}[doc["agreement"]]
    if any(FRAME_NAMES[f] not in allowed for f in frames):
        raise ReplayError("a robot has a frame its agreement level does not allow")
    if doc["scheduler"] == "async":
        return _replay_async(doc, table, AsyncSwarm(positions, frames))
    swarm = Swarm(positions, frames)
    if not _connected(swarm.positions):
        raise ReplayError("the initial configuration is not connected")
    history, activations, moves_taken = [swarm.copy()], [], []
    for k, step in enumerate(doc["steps"], 1):
        if not _connected(swarm.positions):
            raise ReplayError(f"step {k} starts from a disconnected configuration")
        woken = [r for entry in step["activated"] for r in entry["robots"]]
        if not woken or len(set(woken)) != len(woken) or not set(woken) <= set(range(len(positions))):
            raise ReplayError(f"step {k}: the activated robots must be distinct, known and not none")
        if doc["scheduler"] == "fsync" and len(woken) != len(positions):
            raise ReplayError(f"step {k}: under fsync every robot is activated every round")
        for entry in step["activated"]:
            for r in entry["robots"]:
                if (list(swarm.positions[r]) != entry["vertex"] or FRAME_NAMES[swarm.frames[r]] != entry["frame"]
                        or MOVE_NAMES[swarm.move(table, r)] != entry["move"]):
                    raise ReplayError(f"step {k}: robot {r} is not at {entry['vertex']} with frame "
                                      f"{entry['frame']} computing {entry['move']}")
            if entry["count"] != len(entry["robots"]):
                raise ReplayError(f"step {k}: count does not match the robots named")
        moves_taken.append(swarm.step(table, woken))
        activations.append(set(woken))
        if swarm.groups() != step["configuration"]:
            raise ReplayError(f"step {k}: the configuration after the step differs from the trace")
        history.append(swarm.copy())
    if not _check_violation(doc, table, history, activations, moves_taken):
        raise ReplayError(f"the trace does not show a violation of {doc['property']} ({doc['kind']})")
    if doc["kind"] == "worst-case":
        return (f"replayed: {len(doc['steps'])} steps, n = {len(positions)}; the schedule gathers "
                f"in epoch {doc['epochs']} as claimed")
    return (f"replayed: {len(doc['steps'])} steps, n = {len(positions)}; "
            f"{doc['property']} ({doc['kind']}) is violated as claimed")


def _replay_async(doc, table, swarm: AsyncSwarm) -> str:
    if not _connected(swarm.positions):
        raise ReplayError("the initial configuration is not connected")
    history, events = [swarm.copy()], []
    for k, step in enumerate(doc["steps"], 1):
        if not _connected(swarm.positions):
            raise ReplayError(f"step {k} starts from a disconnected configuration")
        r, kind = step.get("robot"), step.get("event")
        if kind not in ("look", "move") or not isinstance(r, int) or not 0 <= r < len(swarm.positions):
            raise ReplayError(f"step {k}: an event is a look or a move by a known robot")
        if list(swarm.positions[r]) != step["vertex"] or FRAME_NAMES[swarm.frames[r]] != step["frame"]:
            raise ReplayError(f"step {k}: robot {r} is not at {step['vertex']} with frame {step['frame']}")
        move = swarm.event(table, kind, r)
        if MOVE_NAMES[move] != step["move"]:
            raise ReplayError(f"step {k}: robot {r} {kind}s {MOVE_NAMES[move]}, not {step['move']}")
        if swarm.groups() != step["configuration"]:
            raise ReplayError(f"step {k}: the configuration after the step differs from the trace")
        history.append(swarm.copy())
        events.append((kind, r, move))
    if not _check_async_violation(doc, table, history, events):
        raise ReplayError(f"the trace does not show a violation of {doc['property']} ({doc['kind']})")
    return (f"replayed: {len(doc['steps'])} events, n = {len(swarm.positions)}; "
            f"{doc['property']} ({doc['kind']}) is violated as claimed")


def _check_async_violation(doc, table, history, events) -> bool:
    """As :func:`_check_violation`, for a sequence of ASYNC events."""
    prop, kind = doc["property"], doc["kind"]
    final = history[-1]
    n = len(final.positions)
    if prop == "P1":
        return not _connected(final.positions)
    if prop == "P2":
        return _outside_polygon(history[0].positions, final.positions)
    if prop == "P3" and kind == "deadlock":
        return (not final.gathered() and all(p is None for p in final.pending)
                and all(final.move(table, r) == STAY for r in range(n)))
    if prop == "P3" and kind == "livelock":
        k = doc.get("loop_back_to")
        if not isinstance(k, int) or not 0 <= k < len(events):
            return False
        same = lambda a, b: _normal_multiset(a) == _normal_multiset(b) and \
            Counter(zip(a.frames, a.pending)) == Counter(zip(b.frames, b.pending)) and \
            _normal_labelled(a) == _normal_labelled(b)
        cycle = events[k:]
        completed = {r for e, r, m in cycle if e == "move" or m == STAY}
        return (same(history[k], final) and not any(h.gathered() for h in history[k:])
                and any(e == "move" for e, _, _ in cycle) and completed == set(range(n)))
    if not events:
        return False
    before, after = history[-2], history[-1]
    event, r, move = events[-1]
    if prop == "P3":
        return before.gathered() and event == "look" and move != STAY
    if event != "move":
        return False
    l0, r0, top0, low0 = _edge_facts(before.positions)
    l1, r1, top1, low1 = _edge_facts(after.positions)
    was = before.positions[r]
    if prop == "P1e":
        return any(_dist(was, before.positions[q]) <= 1 and _dist(after.positions[r], after.positions[q]) > 1
                   for q in range(n) if q != r)
    if prop == "L3":
        return was[0] in (l0, r0) and not is_extreme(before.local_view(r))
    if prop == "L4":
        return any(e0 == e1 and top1 - low1[e1] > top0 - low0[e0] for e0, e1 in ((l0, l1), (r0, r1)))
    if prop == "L5":
        return r1 - l1 > r0 - l0
    if prop == "L6":
        return (was[0] in (l0, r0) and was[1] == low0[was[0]]
                and move == frame_move(FRAME_NAMES[before.frames[r]], S))
    return False


def _normal_labelled(swarm):
    """Positions up to translation with frames and recorded moves, as a multiset."""
    h0, c0 = min((h, c) for c, h in swarm.positions)
    return Counter(((c - c0, h - h0), f, p) for (c, h), f, p in zip(swarm.positions, swarm.frames, swarm.pending))


# ---------------------------------------------------------------- text

def _marks(groups) -> dict:
    counts = Counter()
    for g in groups:
        counts[tuple(g["vertex"])] += g["count"]
    return {v: (str(k) if k < 10 else "+") for v, k in counts.items()}


def trace_text(doc: dict) -> str:
    """The trace for people: numbered steps, the activation, and a staggered picture after each."""
    initial = [{"vertex": r["vertex"], "frame": r["frame"], "count": 1} for r in doc["initial"]]
    configs = [initial] + [s["configuration"] for s in doc["steps"]]
    window = {}
    for groups in configs:
        window.update({v: "." for v in _marks(groups)})
    verdict = "witness" if doc["kind"] == "worst-case" else "violated"
    lines = [f"{doc['property']} ({doc['lemma']}) {verdict}: {doc['description']}",
             f"algorithm {doc['algorithm']['name']!r}, scheduler {doc['scheduler']}, "
             f"agreement {doc['agreement']}, n = {doc['n']}",
             f"coordinates: {doc['units']}; digits are robot counts", "",
             "State 0 (initial): robots " + ", ".join(
                 f"{r['robot']}@({r['vertex'][0]},{r['vertex'][1]}){'' if r['frame'] == 'identity' else ' ' + r['frame']}"
                 for r in doc["initial"])]
    lines += ["  " + line for line in grid_lines({**window, **_marks(initial)}, margin=1)]
    for step in doc["steps"]:
        if "event" in step:
            verb = (f"looks and records {step['move']}" if step["move"] != "stay" else "looks and stays idle") \
                if step["event"] == "look" else f"moves {step['move']} (recorded earlier)"
            frame = "" if step["frame"] == "identity" else f" [{step['frame']}]"
            pending = ", ".join(f"{g['count']} at ({g['vertex'][0]},{g['vertex'][1]}) {g['pending']}"
                                for g in step["configuration"] if g["pending"])
            lines += ["", f"Step {step['step']}: robot {step['robot']} at ({step['vertex'][0]},{step['vertex'][1]})"
                      f"{frame} {verb}; recorded moves: {pending or 'none'}"]
            lines += ["  " + line for line in grid_lines({**window, **_marks(step["configuration"])}, margin=1)]
            continue
        epoch = f" [epoch {step['epoch']}]" if "epoch" in step else ""
        acts = "; ".join(
            f"{e['count']} at ({e['vertex'][0]},{e['vertex'][1]})"
            f"{'' if e['frame'] == 'identity' else ' [' + e['frame'] + ']'} -> {e['move']}"
            f" (robot{'s' if e['count'] > 1 else ''} {','.join(map(str, e['robots']))})"
            for e in step["activated"])
        lines += ["", f"Step {step['step']}{epoch}: activate {acts}"]
        lines += ["  " + line for line in grid_lines({**window, **_marks(step["configuration"])}, margin=1)]
    if doc.get("loop_back_to") is not None:
        lines += ["", f"Back to state {doc['loop_back_to']} (up to translation): the cycle repeats forever, "
                  "every robot activated in each pass."]
    return "\n".join(lines) + "\n"
