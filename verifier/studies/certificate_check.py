"""``verify prove --check FILE``: re-validate a certificate of ``verify prove``, in the spirit
of a SAT proof checker (DRAT-trim): small, and independent of the code that made it.

It imports nothing from :mod:`verifier.studies.locality` or the scheduler models: what
each argument must cover is enumerated here again from the arguments' statements (the
docstring of :mod:`verifier.studies.locality`), and each patch's round is re-run by a
one-round simulator of its own, with its own predicates. Only the grid's frames and
the rule-table reader come from :mod:`verifier.world`. It checks

(a) **coverage**: the patches (P2: the cases) listed are exactly those the argument must
    read, for the frames the agreement needs (one when the table commutes with every
    frame of the agreement, as the checker verifies itself);
(b) **outcomes**: each listed outcome is what the re-run round shows, and each claim's
    status is the one its outcomes give (P2: each half-plane's too);
(c) **premises**: each argument and chain names the premises its statement uses, and a
    proven claim's premises are proven in the same certificate;
(d) the **table**: its SHA-256 is the one recorded;
(e) **P4's lower bound**: for each of the six directions ``d`` the line of robots
    ``i·d`` is a witness when, in the first frame and with every robot activated, its
    anchor (seeing only ``d``) stays, a middle robot (seeing ``d`` and ``-d``) stays or
    moves ``-d`` and its far end (seeing only ``-d``) moves ``-d``: then each round shortens the line by one
    vertex whatever its length, so n robots on it gather in exactly n - 1 rounds, each an
    epoch. The bound ``n-1`` is recorded exactly when some witness holds;
(f) **P5's cone**: proven exactly when L2 (no move goes up, so no robot's ``h + c`` or
    ``h - c`` grows) and P2 (whose lower diagonal half-planes' check, no view with the
    cells beyond a side empty moves across it, does not read the bound, so the minima of
    ``h + c`` and ``h - c`` never fall) are: a gathered vertex is then the apex of the
    start's lower cone.

A certificate that fails any of these is refused with one line (:class:`Refused`, exit 2).
"""

from __future__ import annotations

import hashlib
import json
from itertools import combinations, product

from ..errors import InputError
from ..schemas import validate
from ..world.grid import AGREEMENT_FRAMES, MOVE_NAMES, OFFSETS, frame_move, frame_view, parse_view_key, view_key
from ..world.rules import json_document, read_text, table_document, table_of

__all__ = ["Refused", "listing_digest", "check_certificate", "check_document"]

STAY = 6
N, NE, SE, S, SW, NW = range(6)
#: Every claim a certificate settles, as the arguments' statements name them.
CLAIMS = ("P1", "P1e", "P2", "P3", "P3-deadlock", "P3-gathered", "P3-livelock", "P4", "P5",
          "L2", "L3", "L4", "L5", "L6")
#: The premises each argument's statement uses.
PREMISES = {"P1": ("P1e",), "P3": ("P3-deadlock", "P3-gathered", "P3-livelock"), "P4": ("P1", "L2", "P2"),
            "P5": ("L2", "P2")}
#: P3-livelock's potentials and the claims that make each one a ranking function.
POTENTIALS = {"sum-h": ("L2", "P2")}
#: P4's bound on the worst-case epochs, given its premises.
EPOCH_BOUND = "2(n-1)"
#: The five half-planes of the polygon (docs/spec.md §7): weights (a, b) of a·c + b·h >= β.
HALF_PLANES = {"c >= c_min": (1, 0), "c <= c_max": (-1, 0), "h <= h_max": (0, -1),
               "h + c >= h_min + c_min": (1, 1), "h - c >= h_min - c_max": (-1, 1)}


class Refused(InputError):
    """A certificate that does not check: one line naming the file and what is wrong."""


# ------------------------------------------------------------------ one round, simulated

def _hops(a, b) -> int:
    """Hop distance on the triangular grid in doubled coordinates."""
    dc, dh = abs(a[0] - b[0]), abs(a[1] - b[1])
    return dc + max(0, (dh - dc) // 2)


def _view(cell, occupied) -> int:
    return sum(1 << d for d in range(6) if (cell[0] + OFFSETS[d][0], cell[1] + OFFSETS[d][1]) in occupied)


def _extreme(local_view: int) -> bool:
    """N empty and not both of the open halves {NE, SE}, {NW, SW} occupied (Definition extreme)."""
    right = local_view >> NE & 1 or local_view >> SE & 1
    left = local_view >> NW & 1 or local_view >> SW & 1
    return not local_view >> N & 1 and not (right and left)


class Round:
    """One round of a patch: its robots ``(c, h, frame, count, activated, interest)`` Look at
    the patch, and the activated ones (``everybody``: all of them) Move."""

    def __init__(self, moves: tuple[int, ...], robots, everybody: bool = False):
        self.robots = [tuple(r) for r in robots]
        self.cells = [(r[0], r[1]) for r in self.robots]
        occupied = set(self.cells)
        self.local = []   # (local view, local move) per group
        self.moves = []   # the global move per group
        for (c, h, frame, *_), cell in zip(self.robots, self.cells):
            local_view = frame_view(frame, _view(cell, occupied))
            self.local.append((local_view, moves[local_view]))
            self.moves.append(frame_move(frame, moves[local_view]))
        self.active = [r[3] if everybody else r[4] for r in self.robots]
        self.ends = []    # where each group's robots are after the round
        for (c, h, _, count, *_), move, a in zip(self.robots, self.moves, self.active):
            dest = (c + OFFSETS[move][0], h + OFFSETS[move][1])
            self.ends.append(([(c, h)] if a < count else []) + ([dest] if a else []))
        self.after = {p for ends in self.ends for p in ends}

    def gathered(self) -> bool:
        return len(set(self.cells)) == 1


def _connected(cells) -> bool:
    cells = set(cells)
    start = next(iter(cells))
    seen, todo = {start}, [start]
    while todo:
        here = todo.pop()
        for q in cells:
            if q not in seen and _hops(here, q) == 1:
                seen.add(q)
                todo.append(q)
    return seen == cells


def _bounds(cells):
    """``(e_l, e_r, H_t, lowest h per column)``."""
    lowest: dict[int, int] = {}
    for c, h in cells:
        lowest[c] = min(h, lowest.get(c, h))
    return min(lowest), max(lowest), max(h for _, h in cells), lowest


# The predicates: True when the round shows a violation of the claim.

def _lost_neighbour(r: Round) -> bool:
    """P1e: a robot that moved ends more than one hop from a robot that was within one hop of it."""
    for i, (move, a) in enumerate(zip(r.moves, r.active)):
        if a and move != STAY:
            here = r.ends[i][-1]
            near = [j for j, cell in enumerate(r.cells) if _hops(cell, r.cells[i]) <= 1]
            if any(_hops(here, p) > 1 for j in near for p in r.ends[j]):
                return True
    return False


def _goes_up_or_top_stays(r: Round) -> bool:
    """L2: a robot moves up, or (not gathered) one on the top layer does not move down."""
    if any(OFFSETS[m][1] > 0 for m in r.moves):
        return True
    top = max(h for _, h in r.cells)
    return not r.gathered() and any(h == top and OFFSETS[m][1] >= 0 for (_, h), m in zip(r.cells, r.moves))


def _edge_robot_moves(r: Round) -> bool:
    """L3: a robot on e_l or e_r that is not extreme in its own view moves."""
    edges = (min(c for c, _ in r.cells), max(c for c, _ in r.cells))
    return any(c in edges and not _extreme(v) and m != STAY for (c, _), (v, m) in zip(r.cells, r.local))


def _lowest_moves_s(r: Round) -> bool:
    """L6: the lowest robot of e_l or e_r moves to its v1 (its own S)."""
    for edge in (min(c for c, _ in r.cells), max(c for c, _ in r.cells)):
        lowest = min(h for c, h in r.cells if c == edge)
        if any((c, h) == (edge, lowest) and m == S for (c, h), (_, m) in zip(r.cells, r.local)):
            return True
    return False


def _deepens(r: Round) -> bool:
    """L4: e_l (e_r) keeps its column and its depth grows."""
    l0, r0, top0, low0 = _bounds(r.cells)
    l1, r1, top1, low1 = _bounds(r.after)
    return any(e0 == e1 and top1 - low1[e1] > top0 - low0[e0] for e0, e1 in ((l0, l1), (r0, r1)))


def _widens(r: Round) -> bool:
    """L5: the width grows."""
    l0, r0, *_ = _bounds(r.cells)
    l1, r1, *_ = _bounds(r.after)
    return r1 - l1 > r0 - l0


def _deadlock(r: Round) -> bool:
    """P3: not gathered and nobody moves."""
    return not r.gathered() and all(m == STAY for m in r.moves)


def _gathered_moves(r: Round) -> bool:
    """P3: gathered and somebody moves."""
    return r.gathered() and any(m != STAY for m in r.moves)


def _top_stays(r: Round) -> bool:
    """P3-deadlock's sufficient condition fails: the robot of interest (on H_t) stays."""
    return r.moves[next(i for i, row in enumerate(r.robots) if row[5])] == STAY


def _disconnects(r: Round) -> bool:
    """P1: the round leaves the patch's robots disconnected."""
    return not _connected(r.after)


# ------------------------------------------------------------------ what each argument must cover

def _ring(cell):
    return [(cell[0] + dc, cell[1] + dh) for dc, dh in OFFSETS[:6]]


def _neighbours(view: int):
    return [cell for d, cell in enumerate(_ring((0, 0))) if view >> d & 1]


def _empty(view: int, *directions) -> bool:
    return not any(view >> d & 1 for d in directions)


def _key(robots, several: bool):
    return tuple(sorted(tuple(r) for r in robots)), bool(several)


def _star(frames, keep):
    """A robot of interest on (0, 0), activated alone, in every frame, with the occupied
    neighbours of every view ``keep`` admits (their frame the first); then two robots on
    (0, 0) alone, one of them activated, every frame pair."""
    rest = frames[0]
    for view in range(64):
        if keep(view):
            for f in frames:
                yield _key([(0, 0, f, 1, 1, True)] + [(c, h, rest, 1, 0, False) for c, h in _neighbours(view)], False)
    for f, g in product(frames, frames):
        yield _key([(0, 0, f, 2, 1, True)] if f == g else [(0, 0, f, 1, 1, True), (0, 0, g, 1, 0, True)], True)


def _edges(frames):
    """Two adjacent robots of interest, every occupancy of the 8 cells around them, every
    frame of each and every non-empty set of them activated; then two robots of different
    frames on one vertex, both activated, with every view."""
    rest = frames[0]
    for d in (N, NE, SE):
        v = OFFSETS[d][:2]
        around = sorted((set(_ring((0, 0))) | set(_ring(v))) - {(0, 0), v})
        for mask in range(1 << len(around)):
            others = [(c, h, rest, 1, 0, False) for i, (c, h) in enumerate(around) if mask >> i & 1]
            for fu, fv, (au, av) in product(frames, frames, ((1, 0), (0, 1), (1, 1))):
                yield _key([(0, 0, fu, 1, au, True), (v[0], v[1], fv, 1, av, True)] + others, False)
    for view in range(64):
        others = [(c, h, rest, 1, 0, False) for c, h in _neighbours(view)]
        for fu, fv in combinations(frames, 2):
            yield _key([(0, 0, fu, 1, 1, True), (0, 0, fv, 1, 1, True)] + others, True)


def _tops(frames):
    """A robot of interest with N, NE, NW empty and a (lower) neighbour; every frame of every robot."""
    for view in range(1, 64):
        if _empty(view, N, NE, NW):
            cells = [(0, 0)] + _neighbours(view)
            for fs in product(frames, repeat=len(cells)):
                yield _key([(c, h, f, 1, 0, i == 0) for i, ((c, h), f) in enumerate(zip(cells, fs))], False)


def _alone(frames):
    for f in frames:
        yield _key([(0, 0, f, 1, 1, True)], False)


#: The cells at distance 2 from (0, 0), clockwise from (-1, 3) (above NW, next to N).
_RING_2 = ((-1, 3), (0, 4), (1, 3), (2, 2), (2, 0), (2, -2), (1, -3), (0, -4))


def _chains(frames):
    """L4 (c): a robot of interest with NW and SW empty, its neighbours, a robot three heights
    up on the column left of it, and the cells at distance 2 that join that robot, clockwise,
    to the first occupied one of N, NE, SE, S (so the view is unchanged); and the mirror images."""
    rest = frames[0]
    for view in range(1, 64):
        if _empty(view, NW, SW):
            target = next(cell for d, cell in enumerate(_ring((0, 0))) if d in (N, NE, SE, S) and view >> d & 1)
            chain = []
            for cell in _RING_2:
                chain.append(cell)
                if _hops(cell, target) == 1:
                    break
            for side in (1, -1):
                others = [(side * c, h, rest, 1, 0, False) for c, h in _neighbours(view) + chain]
                for f in frames:
                    yield _key([(0, 0, f, 1, 1, True)] + others, False)


def _edge_view(view: int) -> bool:
    return _empty(view, NW, SW) or _empty(view, NE, SE)


#: Per patch argument: the patches it must read, its local failure and the check that makes
#: a failing patch a counterexample (None: the local predicate under the run's scheduler).
ARGUMENTS = {
    "P1e": (_edges, _lost_neighbour, None),
    "P1": (_edges, _lost_neighbour, _disconnects),
    "P3-deadlock": (_tops, _top_stays, _deadlock),
    "P3-gathered": (_alone, _gathered_moves, None),
    "L2": (lambda fs: _star(fs, lambda v: True), _goes_up_or_top_stays, None),
    "L3": (lambda fs: _star(fs, _edge_view), _edge_robot_moves, None),
    "L4": (lambda fs: (*_star(fs, lambda v: _empty(v, N) or _empty(v, SW) or _empty(v, SE)), *_chains(fs)),
           _deepens, None),
    "L5": (lambda fs: _star(fs, _edge_view), _widens, None),
    "L6": (lambda fs: _star(fs, lambda v: _empty(v, S) and _edge_view(v)), _lowest_moves_s, None),
}


def listing_digest(keys) -> str:
    """SHA-256 of the canonical listing of patch keys: one compact JSON line
    ``[sorted robots, several]`` per patch, lines sorted."""
    lines = sorted(json.dumps([[list(r) for r in robots], several], separators=(",", ":")) for robots, several in keys)
    return hashlib.sha256("".join(line + "\n" for line in lines).encode()).hexdigest()


# ------------------------------------------------------------------ checking

class _Checker:
    def __init__(self, doc: dict, source: str):
        self.doc, self.source = doc, source
        self.claims = doc["claims"]
        self.rerun = 0

    def refuse(self, what: str):
        raise Refused(f"{self.source}: refused: {what}")

    def table(self):
        table = table_of(self.doc["table"], f"{self.source}: $.table")
        digest = hashlib.sha256(json.dumps(table_document(table), sort_keys=True, separators=(",", ":"))
                                .encode()).hexdigest()
        if digest != self.doc["table_sha256"]:
            self.refuse(f"the table's SHA-256 is {digest}, not the recorded {self.doc['table_sha256']}")
        self.moves = table.moves
        agreed = AGREEMENT_FRAMES[self.doc["agreement"]]
        # Frames matter unless the table commutes with each: f(table[f(g)]) = table[g].
        invariant = all(frame_move(f, table.moves[frame_view(f, g)]) == table.moves[g]
                        for f in agreed for g in range(64))
        self.frames = agreed[:1] if invariant else agreed
        if self.doc["frames"] != list(self.frames):
            self.refuse(f"frames {self.doc['frames']} recorded, the table needs {list(self.frames)} "
                        f"under {self.doc['agreement']}")

    def outcome(self, robots, local, real) -> str:
        """A patch's outcome, re-run: its own round under SSYNC, and everybody under FSYNC."""
        self.rerun += 1
        if not local(Round(self.moves, robots)):
            return "holds"
        judge = real or local
        return "counterexample" if judge(Round(self.moves, robots, self.doc["scheduler"] == "fsync")) else "fails"

    def status(self, outcomes) -> str:
        """A patch argument's status from its outcomes ``(outcome, several)``."""
        outcomes = list(outcomes)
        if all(o == "holds" for o, _ in outcomes):
            return "proven"
        if any(o == "counterexample" and (self.doc["multiplicity"] or not several) for o, several in outcomes):
            return "violated"
        return "inconclusive"

    def claim(self, pid: str, status: str) -> None:
        if self.claims[pid]["status"] != status:
            self.refuse(f"{pid}: status {self.claims[pid]['status']!r} recorded, its outcomes give {status!r}")

    def method(self, pid: str, method: str) -> dict:
        record = self.claims[pid]
        if record["method"] != method:
            self.refuse(f"{pid}: method {record['method']!r}, its argument is {method!r}")
        return record

    def patches(self, pid: str) -> None:
        generate, local, real = ARGUMENTS[pid]
        record = self.method(pid, "patches")
        if record["premises"] != list(PREMISES.get(pid, ())):
            self.refuse(f"{pid}: premises {record['premises']}, its argument uses {list(PREMISES.get(pid, ()))}")
        required = list(generate(self.frames))
        required_set = set(required)
        if len(required_set) != len(required):
            raise AssertionError(f"the checker's own {pid} patches repeat")
        if record["count"] != len(required):
            self.refuse(f"{pid}: {record['count']} patches recorded, its argument reads {len(required)}")
        listed = {}
        for i, p in enumerate(record["patches"]):
            key = _key(p["robots"], p["several"])
            if key in listed:
                self.refuse(f"{pid}: patch {i} is listed twice")
            if key not in required_set:
                self.refuse(f"{pid}: patch {i} is not one its argument reads")
            listed[key] = p["outcome"]
        if record["listing"] == "explicit":
            missing = len(required_set) - len(listed)
            if missing:
                first = next(k for k in required if k not in listed)
                self.refuse(f"{pid}: {missing} patches its argument reads are not listed, e.g. robots "
                            f"{[list(r) for r in first[0]]}")
        elif listing_digest(required) != record["sha256"]:
            self.refuse(f"{pid}: the SHA-256 of its patches' canonical listing is not the recorded one")
        outcomes = []
        for key in required:
            found = self.outcome(key[0], local, real)
            if key in listed and listed[key] != found:
                self.refuse(f"{pid}: a patch's outcome is {listed[key]!r}, its round shows {found!r} "
                            f"(robots {[list(r) for r in key[0]]})")
            if key not in listed and found != "holds":
                self.refuse(f"{pid}: an unlisted patch's round shows {found!r} (robots {[list(r) for r in key[0]]})")
            outcomes.append((found, key[1]))
        cutoff = max(sum(r[3] for r in robots) for robots, _ in required)
        if record["cutoff"] != cutoff:
            self.refuse(f"{pid}: cutoff {record['cutoff']} recorded, its patches hold up to {cutoff} robots")
        self.claim(pid, self.status(outcomes))

    def polygon(self) -> None:
        record = self.method("P2", "half-planes")
        if record["premises"]:
            self.refuse(f"P2: premises {record['premises']}, its argument uses none")
        rest = self.frames[0]
        required = {}
        for plane, (a, b) in HALF_PLANES.items():
            change = {d: a * OFFSETS[d][0] + b * OFFSETS[d][1] for d in range(6)}
            sets = []
            for k in range(-min(change.values())):
                beyond = tuple(MOVE_NAMES[d] for d in range(6) if k + change[d] < 0)
                if beyond not in sets:
                    sets.append(beyond)
            for beyond, view, f in product(sets, range(64), self.frames):
                if all(not view >> MOVE_NAMES.index(d) & 1 for d in beyond):
                    required[plane, beyond, view_key(view), f] = (a, b)
        listed = {}
        for i, case in enumerate(record["cases"]):
            key = (case["plane"], tuple(case["beyond"]), case["view"], case["frame"])
            if key in listed:
                self.refuse(f"P2: case {i} is listed twice")
            if key not in required:
                self.refuse(f"P2: case {i} ({', '.join(map(str, key))}) is not one its argument reads")
            listed[key] = case
        if len(listed) != len(required) or record["count"] != len(required):
            first = next((k for k in required if k not in listed), None)
            self.refuse(f"P2: {len(listed)} cases listed and {record['count']} recorded, its argument reads "
                        f"{len(required)}" + (f"; missing {', '.join(map(str, first))}" if first else ""))
        parts = {plane: "proven" for plane in HALF_PLANES}
        for key, (a, b) in required.items():
            plane, beyond, vkey, f = key
            case, view = listed[key], parse_view_key(vkey)
            robots = [(0, 0, f, 1, 1, True)] + [(c, h, rest, 1, 0, False) for c, h in _neighbours(view)]
            r = Round(self.moves, robots)
            self.rerun += 1
            found = "holds"
            if MOVE_NAMES[r.moves[0]] in beyond:
                found = "fails"
                whole = Round(self.moves, robots, self.doc["scheduler"] == "fsync")
                cs, hs = [c for c, _ in whole.cells], [h for _, h in whole.cells]
                beta = a * (min(cs) if a > 0 else max(cs)) + b * (min(hs) if b > 0 else max(hs))
                if any(a * c + b * h < beta for c, h in whole.after):
                    found = "counterexample"
                if _key(case.get("robots", []), False) != _key(robots, False):
                    self.refuse(f"P2: case {', '.join(map(str, key))} does not list its view's patch")
            if case["outcome"] != found:
                self.refuse(f"P2: case {', '.join(map(str, key))} has outcome {case['outcome']!r}, its round "
                            f"shows {found!r}")
            if found == "counterexample":
                parts[plane] = "violated"
            elif found == "fails" and parts[plane] == "proven":
                parts[plane] = "inconclusive"
        if record["parts"] != parts:
            self.refuse(f"P2: half-planes {record['parts']} recorded, its cases give {parts}")
        values = set(parts.values())
        self.claim("P2", "violated" if "violated" in values else "inconclusive" if "inconclusive" in values
                   else "proven")

    def chain(self, pid: str, method: str, premises: tuple[str, ...], **extra) -> None:
        """A claim that holds when all its premises do (else ``bounded``)."""
        record = self.method(pid, method)
        proven = all(self.claims[p]["status"] == "proven" for p in premises)
        self.claim(pid, "proven" if proven else "bounded")
        expected = list(premises) if proven else []
        if record["premises"] != expected:
            self.refuse(f"{pid}: premises {record['premises']}, its argument uses {expected}")
        for name, value in extra.items():
            value = value if proven else None
            if record.get(name) != value:
                self.refuse(f"{pid}: {name} {record.get(name)!r}, its argument gives {value!r}")

    def lower_bound(self) -> None:
        """P4's lower bound: each line witness (module docstring, (e)), re-run type by type."""
        record = self.claims["P4"]
        listed = record["witnesses"]
        if [w.get("id") for w in listed] != [f"line-{MOVE_NAMES[d]}" for d in range(6)]:
            self.refuse(f"P4: witnesses {[w.get('id') for w in listed]}, the argument reads "
                        f"{[f'line-{MOVE_NAMES[d]}' for d in range(6)]}")
        f, holding = self.frames[0], []
        for d, witness in enumerate(listed):
            back = (d + 3) % 6
            types = (("anchor", (d,), (STAY,)), ("middle", (d, back), (STAY, back)), ("far end", (back,), (back,)))
            if witness["direction"] != MOVE_NAMES[d] or [t["type"] for t in witness["types"]] != [t[0] for t in types]:
                self.refuse(f"P4: witness {witness['id']} does not list the anchor, middle and far end of its line")
            holds = True
            for (name, occupied, allowed), found in zip(types, witness["types"]):
                robots = [(0, 0, f, 1, 1, True)] + [(OFFSETS[e][0], OFFSETS[e][1], f, 1, 1, False) for e in occupied]
                names = [MOVE_NAMES[m] for m in allowed]
                if _key(found["robots"], False) != _key(robots, False) or found["allowed"] != names:
                    self.refuse(f"P4: witness {witness['id']}'s {name} is not its line's {name} allowed "
                                f"{', '.join(names)}")
                self.rerun += 1
                outcome = "holds" if Round(self.moves, robots, everybody=True).moves[0] in allowed else "fails"
                if found["outcome"] != outcome:
                    self.refuse(f"P4: witness {witness['id']}'s {name} has outcome {found['outcome']!r}, its "
                                f"round shows {outcome!r}")
                holds = holds and outcome == "holds"
            if holds:
                holding.append(witness["id"])
        expected = "n-1" if holding else None
        if record.get("lower_bound") != expected:
            self.refuse(f"P4: lower bound {record.get('lower_bound')!r}, its witnesses give {expected!r}")

    def livelock(self) -> None:
        """P3-livelock: proven by a potential of :data:`POTENTIALS` whose premises are proven."""
        potential = self.claims["P3-livelock"].get("potential")
        if potential is not None and potential not in POTENTIALS:
            self.refuse(f"P3-livelock: no potential {potential!r} (known: {', '.join(POTENTIALS)})")
        usable = [p for p, premises in POTENTIALS.items()
                  if all(self.claims[q]["status"] == "proven" for q in premises)]
        chosen = potential if potential in usable else usable[0] if usable else None
        self.chain("P3-livelock", "potential", POTENTIALS[chosen] if chosen else ("L2", "P2"), potential=chosen)

    def theorem_2(self) -> None:
        """P3: violated when a half is, else proven on its three halves (or bounded)."""
        halves = PREMISES["P3"]
        if any(self.claims[h]["status"] == "violated" for h in halves):
            record = self.method("P3", "halves")
            self.claim("P3", "violated")
            if record["premises"]:
                self.refuse(f"P3: premises {record['premises']}, a violated claim rests on none")
        else:
            self.chain("P3", "halves", halves)

    def premises_proven(self) -> None:
        """(c) as one rule, whatever derived each status: a proven claim rests on proven claims."""
        for pid, record in self.claims.items():
            if record["status"] == "proven":
                for p in record["premises"]:
                    if self.claims[p]["status"] != "proven":
                        self.refuse(f"{pid} is proven on {p}, which is {self.claims[p]['status']}")

    def run(self) -> str:
        if sorted(self.claims) != sorted(CLAIMS):
            self.refuse(f"claims {sorted(self.claims)}, a certificate settles {sorted(CLAIMS)}")
        self.table()
        for pid in ARGUMENTS:
            self.patches(pid)
        self.polygon()
        self.livelock()
        self.chain("P4", "chain", PREMISES["P4"], bound=EPOCH_BOUND)
        self.lower_bound()
        self.theorem_2()
        self.chain("P5", "cone", PREMISES["P5"])
        self.premises_proven()
        by_status: dict[str, list[str]] = {}
        for pid in CLAIMS:
            by_status.setdefault(self.claims[pid]["status"], []).append(pid)
        summary = "; ".join(f"{s} {', '.join(ids)}" for s, ids in by_status.items())
        return (f"{self.source}: valid certificate of {self.doc['algorithm']!r} (table sha256 "
                f"{self.doc['table_sha256'][:12]}...), {self.doc['scheduler']}, {self.doc['agreement']}: "
                f"{summary} ({self.rerun} rounds re-run)")


def check_document(doc, source: str) -> str:
    """Check a certificate document; the one-line verdict, or :class:`Refused`."""
    validate(doc, "certificate", source)
    return _Checker(doc, source).run()


def check_certificate(path) -> str:
    """Read and check the certificate at ``path``: the one-line verdict, or
    :class:`~verifier.errors.InputError` (:class:`Refused` when it does not check) naming
    what is wrong."""
    source = str(path)
    return check_document(json_document(read_text(path, "certificate"), source), source)
