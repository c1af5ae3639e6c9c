"""``verify explore``'s answers: one state of a scheduler model at a time, as JSON (the web
page of ``verifier/explorer_static/`` asks; :mod:`verifier.cli.explore` serves them).

Everything here is a pure function of the request, so that tests need no server:
:func:`respond` turns a method, a path, its query and a body into a status and a JSON
document; an input that is not well formed is a 400 with a one-line message.

A state travels as a *key*, ``;``-separated groups ``C,H[*K][@F][!M]``: a vertex in doubled
coordinates (c + h even), ``*K`` robots on it (default 1), ``@F`` their frame when frames
matter (``i``, ``m``, ``f``, ``r``: :data:`verifier.studies.state_graph.FRAME_TAGS`) and,
under ASYNC, ``!M`` the move they recorded at their last Look (``N``, ``NE``, ..., absent
when idle). Keys are read in any coordinates and the page keeps them from step to step
(a step is computed in the state's own coordinates, so the picture does not jump and
"the start's bounding polygon", P2, stays put); every answer also gives the *canonical*
key (:func:`verifier.world.configuration.canonical_state`: up to translation, and mirror
where the model reduces by it), which is what the page's URL holds.

What is judged, and where (docs/spec.md §7):

- on a state: P1 (connected), the model's ``state_checks`` (P3 deadlock and
  gathered-moves, L2, L3, L6 under SSYNC and FSYNC; ASYNC judges L3 and L6 at a Move);
- on a step: P1 after it, the model's ``step_checks`` (P1e, L4, L5; ASYNC also L3, L6), and
  P2 when the page says where the path started;
- from a state, when its reachable graph has at most ``max_states`` states: the
  violations anywhere in it, P2's escapes, P3's fair livelocks, P5's two gathering points,
  and P4's exact worst case in epochs with a schedule attaining it, as a trace to step
  through (:mod:`verifier.models.epochs`, :mod:`verifier.models.async_epochs`);
- the state graph of the page's start (:func:`graph_json`), annotated as ``verify graph``
  annotates it, every node with its canonical key, drawn by the server.
"""

from __future__ import annotations

import json
import re
import threading
from itertools import islice, product
from urllib.parse import parse_qs

from ..checking.batches import MODELS
from ..checking.scans import BY_ID
from ..errors import InputError
from ..explore import Limits, SearchLimit, explore
from ..models.async_epochs import witness_events, worst_async_epochs
from ..models.asynchronous import IDLE
from ..models.epochs import Unbounded, bounds, witness_rounds, worst_epochs
from ..properties.catalog import PROPERTIES
from ..schemas import validate
from ..traces.document import FORMAT, build_trace, schedules, swarm_of_state
from ..traces.replay import ReplayError, replay
from ..world.configuration import FRAME_INDEX, FRAME_NAMES, merge
from ..world.grid import AGREEMENT_FRAMES, MOVE_NAMES, STAY, bounding_polygon, view_at, view_key
from ..world.rules import RuleTable, json_document, table_of
from .state_graph import (
    DEFAULT_MAX_STATES,
    FRAME_TAGS,
    edge_label,
    edge_violations,
    escape_edges,
    gathering_split,
    graph_of,
    livelock_states,
    state_violations,
    summary_lines,
)

__all__ = ["Explorer", "parse_key", "key_of", "canonical_key", "state_json", "state_flags", "step_json",
           "step_flags", "parse_action", "analysis_json", "graph_json",
           "trace_json", "respond", "to_bytes", "MAX_ROBOTS", "MAX_SUCCESSORS", "MAX_TABLES", "MAX_BODY"]

#: The most robots a key may hold: ``verify``'s own limit.
MAX_ROBOTS = 31
#: Coordinates beyond this are refused: a picture of them is no longer a picture.
MAX_COORDINATE = 200
#: Successors listed per state at most (SSYNC has up to 2^groups - 1 of them); the page says
#: when there are more, and any subset can still be chosen by clicking robots.
MAX_SUCCESSORS = 256
#: Rule tables held at once (the server's own and those of traces opened): a trace brings its
#: table, and a page that opens many traces must not grow the server without bound.
MAX_TABLES = 32
#: The largest trace document accepted, in bytes.
MAX_BODY = 8 * 2**20

GROUP = re.compile(r"(-?[0-9]{1,4}),(-?[0-9]{1,4})(?:\*([0-9]{1,2}))?(?:@([a-z]))?(?:!([A-Z]{1,2}))?")
MOVE_BY_NAME = {name: i for i, name in enumerate(MOVE_NAMES)}
FRAME_BY_TAG = {tag: FRAME_INDEX[name] for tag, name in zip(FRAME_TAGS, FRAME_NAMES)}
IDS = tuple(p.id for p in PROPERTIES)


# ---------------------------------------------------------------- keys

def _group(model, c: int, h: int, frame: int, pending: int | None, count: int):
    """One group of ``model``'s states (ASYNC folds the recorded move into the frame)."""
    if model.scheduler == "async":
        return (c, h, 8 * frame + (IDLE if pending is None else pending), count)
    return (c, h, frame, count)


def _parts(model, g) -> tuple[int, int | None]:
    """A group's frame and recorded move (``None``: idle, and always outside ASYNC)."""
    f = g[2]
    if model.scheduler != "async":
        return f, None
    return f >> 3, None if f & 7 == IDLE else f & 7


def _recorded_move(model, groups) -> bool:
    """Whether some robot of ``groups`` has a recorded move (only under ASYNC): the state
    graph and ASYNC's epochs and traces start from idle robots."""
    return any(_parts(model, g)[1] is not None for g in groups)


def _tidy(groups) -> list:
    """Groups merged by vertex and frame, in a fixed order (top row first, then left to right)."""
    return [(c, h, f, k) for (c, h, f), k in sorted(merge(groups).items(), key=lambda x: (-x[0][1], x[0][0], x[0][2]))]


def parse_key(model, text: str) -> list:
    """The groups of a key (see the module docstring), merged, in :func:`_tidy`'s order.

    Frames are dropped (every robot has frame 0, identity) when the model's table is
    frame-invariant under its agreement, as the model itself does.

    Raises
    ------
    InputError
        One line naming the group that is not well formed or not allowed.
    """
    if not isinstance(text, str) or not text.strip():
        raise InputError("key: empty (expected groups C,H[*K][@F][!M] separated by ';')")
    if len(text) > 2000:
        raise InputError("key: longer than 2000 characters")
    allowed = {FRAME_INDEX[f] for f in AGREEMENT_FRAMES[model.agreement]}
    groups, total = [], 0
    for part in text.split(";"):
        m = GROUP.fullmatch(part.strip())
        if m is None:
            raise InputError(f"key: {part!r} is not C,H[*K][@F][!M] (e.g. 0,0*2@i!S)")
        c, h = int(m[1]), int(m[2])
        count = int(m[3]) if m[3] is not None else 1
        if (c + h) % 2:
            raise InputError(f"key: {part!r}: c + h is odd (doubled coordinates)")
        if max(abs(c), abs(h)) > MAX_COORDINATE:
            raise InputError(f"key: {part!r}: a coordinate beyond ±{MAX_COORDINATE}")
        if count < 1:
            raise InputError(f"key: {part!r}: a group holds at least one robot")
        frame = 0
        if m[4] is not None:
            if m[4] not in FRAME_BY_TAG:
                raise InputError(f"key: {part!r}: unknown frame {m[4]!r} (one of {', '.join(FRAME_TAGS)})")
            frame = FRAME_BY_TAG[m[4]]
            if frame not in allowed:
                raise InputError(f"key: {part!r}: frame {FRAME_NAMES[frame]} is not one of agreement "
                                 f"{model.agreement}'s ({', '.join(AGREEMENT_FRAMES[model.agreement])})")
        if not model.frames_explicit:
            frame = 0
        pending = None
        if m[5] is not None:
            if model.scheduler != "async":
                raise InputError(f"key: {part!r}: a recorded move (!{m[5]}) exists only under ASYNC")
            if m[5] not in MOVE_BY_NAME or MOVE_BY_NAME[m[5]] == STAY:
                raise InputError(f"key: {part!r}: {m[5]!r} is not a direction (one of {', '.join(MOVE_NAMES[:6])})")
            pending = MOVE_BY_NAME[m[5]]
        total += count
        if total > MAX_ROBOTS:
            raise InputError(f"key: more than {MAX_ROBOTS} robots")
        groups.append(_group(model, c, h, frame, pending, count))
    return _tidy(groups)


def key_of(model, groups) -> str:
    """The key of groups, in their order."""
    parts = []
    for g in groups:
        c, h, _, k = g
        frame, pending = _parts(model, g)
        parts.append(f"{c},{h}" + (f"*{k}" if k > 1 else "") + (f"@{FRAME_TAGS[frame]}" if model.frames_explicit else "")
                     + (f"!{MOVE_NAMES[pending]}" if pending is not None else ""))
    return ";".join(parts)


def canonical_key(model, groups) -> str:
    """The key of the canonical state of ``groups``: equal for states the model identifies."""
    return key_of(model, _tidy(model.canonical(groups)[0]))


# ---------------------------------------------------------------- one state, one step

def _flag(prop: str, kind: str, description: str, violated: bool) -> dict:
    return {"property": prop, "kind": kind, "description": description, "violated": bool(violated)}


def state_flags(model, groups) -> list[dict]:
    """P1 and the model's checks judged on one state (a state check is violated when some
    round from the state shows it)."""
    flags = [_flag("P1", "disconnection", "the visibility graph is connected", not model.expand(groups))]
    if not model.expand(groups):
        return flags  # the checker does not follow a disconnected state further (docs/spec.md §7)
    ctx = model.context(groups)
    flags += [_flag(prop, kind, text, check(ctx, model) is not None) for prop, kind, text, check in model.state_checks]
    return flags


def _robots(model, groups) -> list[dict]:
    occupied = {(c, h) for c, h, _, _ in groups}
    moves = model.moves(groups)
    local = model.local(groups)
    out = []
    for i, (g, move, (lview, lmove)) in enumerate(zip(groups, moves, local)):
        c, h, _, k = g
        frame, pending = _parts(model, g)
        out.append({"group": i, "c": c, "h": h, "count": k, "frame": FRAME_NAMES[frame],
                    "pending": None if pending is None else MOVE_NAMES[pending],
                    "view": view_key(view_at((c, h), occupied)), "local_view": view_key(lview),
                    "local_move": MOVE_NAMES[lmove], "move": MOVE_NAMES[move]})
    return out


def _actions(model, groups, moves):
    """The model's steps from ``groups`` in its own order (:meth:`successors` without the
    canonical states): SSYNC every choice of movers per group, FSYNC everybody, ASYNC
    each Look that records a move and each Move."""
    if model.scheduler == "async":
        for i, (c, h, f2, k) in enumerate(groups):
            if f2 & 7 != IDLE or moves[i] != STAY:
                yield ("look" if f2 & 7 == IDLE else "move", i)
        return
    movers = [i for i, m in enumerate(moves) if m != STAY]
    if model.scheduler == "fsync":
        if movers:
            yield tuple((i, g[3]) for i, g in enumerate(groups))
        return
    for counts in product(*(range(groups[i][3] + 1) for i in movers)):
        action = tuple((i, a) for i, a in zip(movers, counts) if a)
        if action:
            yield action


def _action_text(model, action) -> str:
    if model.scheduler == "async":
        return f"{action[0]}:{action[1]}"
    if model.scheduler == "fsync":
        return "all"
    return ",".join(f"{i}:{a}" for i, a in action)


def state_json(model, groups, start=None) -> dict:
    """A state: its keys, robots (views, moves), gathered or not, flags, and successors
    (at most :data:`MAX_SUCCESSORS`, each with its action, label and canonical key)."""
    moves = model.moves(groups)
    successors = []
    expanded = model.expand(groups)
    actions = _actions(model, groups, moves) if expanded else iter(())
    for action in islice(actions, MAX_SUCCESSORS + 1):
        after = _tidy(model.after(groups, moves, action))
        successors.append({"act": _action_text(model, action), "label": edge_label(model, groups, moves, action),
                           "key": key_of(model, after), "canonical": canonical_key(model, after)})
    more = len(successors) > MAX_SUCCESSORS
    return {"key": key_of(model, groups), "canonical": canonical_key(model, groups),
            "start": None if start is None else key_of(model, start),
            "robots": _robots(model, groups), "n": sum(g[3] for g in groups),
            "gathered": model.gathered(groups), "expanded": expanded,
            "flags": state_flags(model, groups), "successors": successors[:MAX_SUCCESSORS], "more_successors": more,
            "not_applicable": model.not_applicable}


def parse_action(model, groups, text: str):
    """A step written as the page writes it: SSYNC ``G:K,G:K`` (K robots of group G) or
    ``all``; FSYNC ``all``; ASYNC ``look:G`` or ``move:G``. Groups whose move is ``stay``
    may be named (a stutter for them); the action returned leaves them out, as the
    model's successors do."""
    if not isinstance(text, str) or not text:
        raise InputError("act: empty")
    moves = model.moves(groups)
    if model.scheduler == "async":
        m = re.fullmatch(r"(look|move):([0-9]{1,3})", text)
        if m is None:
            raise InputError(f"act: {text!r} is not look:G or move:G (ASYNC: one robot per event)")
        kind, i = m[1], int(m[2])
        if i >= len(groups):
            raise InputError(f"act: group {i} does not exist (the state has {len(groups)})")
        idle = groups[i][2] & 7 == IDLE
        if kind == "move" and idle:
            raise InputError(f"act: group {i} has no recorded move to perform (Look first)")
        if kind == "look" and not idle:
            raise InputError(f"act: group {i} has a recorded move: it Moves before it Looks again")
        return (kind, i)
    if text == "all":
        chosen = {i: g[3] for i, g in enumerate(groups)}
    elif model.scheduler == "fsync":
        raise InputError("act: FSYNC activates every robot every round (act=all)")
    else:
        chosen = {}
        for part in text.split(","):
            m = re.fullmatch(r"([0-9]{1,3}):([0-9]{1,2})", part)
            if m is None:
                raise InputError(f"act: {part!r} is not G:K (K robots of group G)")
            i, k = int(m[1]), int(m[2])
            if i >= len(groups):
                raise InputError(f"act: group {i} does not exist (the state has {len(groups)})")
            if not 1 <= k <= groups[i][3]:
                raise InputError(f"act: group {i} has {groups[i][3]} robot(s), not {k} to activate")
            if i in chosen:
                raise InputError(f"act: group {i} is named twice")
            chosen[i] = k
    return tuple((i, k) for i, k in sorted(chosen.items()) if moves[i] != STAY)


def step_flags(model, groups, action, after, start=None) -> list[dict]:
    """P1 after the step, the model's step checks and, from ``start``, P2."""
    flags = [_flag("P1", "disconnection", "the visibility graph stays connected", not model.expand(after))]
    ctx = model.context(groups)
    flags += [_flag(prop, kind, text, check(ctx, action, after)) for prop, kind, text, check in model.step_checks]
    if start is not None:
        poly = bounding_polygon([(c, h) for c, h, _, _ in start])
        flags.append(_flag("P2", "leaves-polygon", "every robot stays inside the start's bounding polygon",
                           any(not poly.contains((c, h)) for c, h, _, _ in after)))
    return flags


def step_json(model, groups, text: str, start=None) -> dict:
    """One step from ``groups``: its label, flags, and the state after it (in the same
    coordinates). A step that moves nobody is a stutter: the state stays."""
    if not model.expand(groups):
        raise InputError("act: this state is disconnected (P1 fails): the checker follows no step from it")
    action = parse_action(model, groups, text)
    moves = model.moves(groups)
    stutter = not action or (model.scheduler == "async" and action[0] == "look" and moves[action[1]] == STAY)
    if stutter:
        after, label, flags = groups, "stutter: nobody moves", []
    else:
        after = _tidy(model.after(groups, moves, action))
        label, flags = edge_label(model, groups, moves, action), step_flags(model, groups, action, after, start)
    return {"act": text, "label": label, "stutter": stutter, "flags": flags, "state": state_json(model, after, start)}


# ---------------------------------------------------------------- from a state: its whole graph

def _witness(model, state, n: int, table_id: int, max_states: int) -> dict:
    """P4 from ``state``: the exact worst case (epochs; FSYNC rounds) and a trace attaining it,
    or why there is none."""
    if model.scheduler == "fsync":
        start, rounds = swarm_of_state(state), []
        current = state
        while not model.gathered(current):
            successors = model.successors(current)
            if not successors or len(rounds) > 10_000:
                return {"note": "no worst case: the run never gathers"}
            rounds.append(list(range(n)))
            current = successors[0][1]
        worst = len(rounds)
    elif _recorded_move(model, state):
        # A trace starts from idle robots (docs/spec.md §8), and ASYNC epochs are counted from
        # such a start: a state with a recorded move has no witness of its own.
        return {"note": "no worst case from here: a robot has a recorded move (!M), and ASYNC epochs"
                        " and traces start from idle robots"}
    else:
        worst_of, witness_of = ((worst_async_epochs, witness_events) if model.scheduler == "async"
                                else (worst_epochs, witness_rounds))
        try:
            graph, values, component_of, starts = worst_of(model, [state], Limits(max_states=max_states))
        except Unbounded as exc:
            return {"note": f"no worst case: {exc}"}
        except SearchLimit:
            return {"note": f"no worst case: the epoch graph from here has more than {max_states} states"}
        i = graph.index[starts[state]]
        worst = values[i]
        start, rounds, _ = witness_of(model, graph, values, component_of, i)
    bound = bounds(n)["paper"]
    doc = build_trace(prop=BY_ID["P4"], kind="bound" if worst > bound else "worst-case",
                      description=f"a schedule attaining the worst case from here: gathered in epoch {worst}",
                      table=model.table, scheduler=model.scheduler, agreement=model.agreement,
                      start=start, rounds=rounds, epochs=worst)
    return {"epochs": worst, "bound": bound, "violated": worst > bound,
            "note": f"worst case {worst} {'round' if model.scheduler == 'fsync' else 'epoch'}{'' if worst == 1 else 's'}"
                    f" (exact), P4's bound 5/2 (n+1) = {bound:g}",
            "trace": trace_json(model, doc, table_id, "the worst-case witness")}


def analysis_json(model, groups, max_states: int, table_id: int = 0) -> dict:
    """The reachable graph from ``groups`` (complete only up to ``max_states`` states): how many
    states, the violations in it by property, and P4's worst case with a witness."""
    state = model.canonical(groups)[0]
    try:
        graph = explore(model, [state], Limits(max_states=max_states))
    except SearchLimit:
        return {"complete": False, "max_states": max_states,
                "note": f"more than {max_states} states are reachable from here: not analysed "
                        f"(verify explore --max-states raises the cap)"}
    found: dict[str, set] = {}
    for hits in [*state_violations(model, graph).values(), *edge_violations(model, graph).values()]:
        for hit in hits:
            prop, kind = hit.split(" ", 1)
            found.setdefault(prop, set()).add(kind)
    if escape_edges(graph):
        found.setdefault("P2", set()).add("leaves-polygon")
    if livelock_states(model, graph):
        found.setdefault("P3", set()).add("livelock")
    if gathering_split(model, graph):
        found.setdefault("P5", set()).add("two gathering points")
    never = any(p in found for p in ("P1", "P3"))
    n = sum(g[3] for g in groups)
    worst = ({"note": "no worst case: some schedules from here never gather (P1 or P3)"} if never
             else _witness(model, state, n, table_id, max_states))
    if worst.get("violated"):
        found.setdefault("P4", set()).add("bound")
    status = {}
    for prop in IDS:
        if prop in model.not_applicable:
            status[prop] = "not applicable"
        elif prop in found:
            status[prop] = "violated: " + ", ".join(sorted(found[prop]))
        elif prop == "P4" and "epochs" not in worst:
            status[prop] = "unknown"
        else:
            status[prop] = "holds"
    return {"complete": True, "states": len(graph.states), "transitions": sum(len(e) for e in graph.edges),
            "gathered": sum(model.gathered(s) for s in graph.states), "status": status, "worst": worst}


def graph_json(model, groups, max_states: int, draw=None) -> dict:
    """The state graph reachable from ``groups`` (the page's start), as ``verify graph``
    annotates it (:func:`verifier.studies.state_graph.graph_of`, from this one state: its
    frames and recorded moves as given), each node with its canonical key, so that the page
    can highlight the current state and jump to any other.

    ``draw(state_graph, keys)`` returns the picture's SVG text (every state's group carrying
    ``data-node`` and ``data-key``) and the layout used: the server passes
    :func:`verifier.cli.explore.draw_graph`, Graphviz's ``dot`` when installed (this layer
    does not import the reports). Without it, ``svg`` and ``layout`` are null.

    Raises
    ------
    InputError
        More than ``max_states`` states are reachable (``verify explore --max-states``), or
        an ASYNC start has a recorded move.
    """
    if _recorded_move(model, groups):
        # verify graph's starts are idle, and so are the labelled robots its livelock search
        # and traces begin with (verifier.models.asynchronous.AsyncModel.label_path).
        raise InputError("graph: the start has a recorded move (!M); a state graph starts from idle robots")
    state = model.canonical(groups)[0]
    robots = swarm_of_state(groups).positions
    try:
        sg = graph_of(model, [state], robots, max_states, every_frame=False)
    except SearchLimit:
        raise InputError(f"graph: more than {max_states} states are reachable from the start "
                         f"(verify explore --max-states raises the cap)") from None
    keys = [canonical_key(model, s) for s in sg.explored.states]
    svg, layout = (None, None) if draw is None else draw(sg, keys)
    nodes = [{"id": node, "key": key, "configuration": d["configuration"], "depth": d["depth"],
              "initial": d["initial"], "gathered": d["gathered"], "violations": d["violations"]}
             for (node, d), key in zip(sg.digraph.nodes(data=True), keys)]
    return {"start": key_of(model, groups), "states": len(nodes), "transitions": sg.explored.transitions,
            "summary": summary_lines(sg), "layout": layout, "nodes": nodes, "svg": svg}


# ---------------------------------------------------------------- traces

def _trace_groups(model, configuration) -> list:
    """A trace's configuration (``{"vertex", "frame", "count"[, "pending"]}``) as groups."""
    return _tidy(_group(model, g["vertex"][0], g["vertex"][1], FRAME_INDEX[g["frame"]] if model.frames_explicit else 0,
                        MOVE_BY_NAME[g["pending"]] if g.get("pending") else None, g["count"]) for g in configuration)


def _trace_action(model, groups, step: dict, where: str):
    """The action of a trace's step on ``groups``: the group of each activated entry."""
    def index(vertex, frame, pending):
        f = FRAME_INDEX[frame] if model.frames_explicit else 0
        for i, g in enumerate(groups):
            if (g[0], g[1]) == tuple(vertex) and _parts(model, g) == (f, pending):
                return i
        raise InputError(f"{where}: no robot at ({vertex[0]},{vertex[1]}) [{frame}] to activate")
    if model.scheduler == "async":
        if "event" not in step:
            raise InputError(f"{where}: an ASYNC trace's step is an event")
        pending = MOVE_BY_NAME[step["move"]] if step["event"] == "move" else None
        return f"{step['event']}:{index(step['vertex'], step['frame'], pending)}"
    if "activated" not in step:
        raise InputError(f"{where}: a round's step lists the activated robots")
    parts = {}
    for entry in step["activated"]:
        i = index(entry["vertex"], entry["frame"], None)
        parts[i] = parts.get(i, 0) + entry["count"]
    if model.scheduler == "fsync":
        return "all"
    return ",".join(f"{i}:{k}" for i, k in sorted(parts.items()))


def trace_json(model, doc: dict, table_id: int, source: str) -> dict:
    """A trace document as steps the page walks: each schedule's states in the trace's
    coordinates, each step's label and flags, computed again here from the trace's table
    (a step that does not follow from the one before is refused, as ``verify replay``
    refuses it)."""
    out = []
    for s, schedule in enumerate(schedules(doc)):
        groups = _trace_groups(model, [{**r, "count": 1} for r in doc["initial"]])
        start = groups
        states = [{"key": key_of(model, groups), "label": "start", "flags": [], "epoch": None}]
        for k, step in enumerate(schedule["steps"], 1):
            where = f"{source}: schedule {s + 1} step {k}"
            act = _trace_action(model, groups, step, where)
            taken = step_json(model, groups, act, start)
            recorded = _trace_groups(model, step["configuration"])
            after = parse_key(model, taken["state"]["key"])
            if after != recorded:
                raise InputError(f"{where}: the configuration after it is not what the trace's table gives")
            states.append({"key": taken["state"]["key"], "label": taken["label"], "act": act, "flags": taken["flags"],
                           "epoch": step.get("epoch")})
            groups = after
        out.append({"description": schedule["description"], "states": states})
    return {"table": table_id, "algorithm": model.table.name, "scheduler": model.scheduler,
            "agreement": model.agreement, "property": doc["property"], "lemma": doc["lemma"], "kind": doc["kind"],
            "description": doc["description"], "n": doc["n"], "loop_back_to": doc.get("loop_back_to"),
            "epochs": doc.get("epochs"), "schedules": out}


# ---------------------------------------------------------------- the requests

class Explorer:
    """What one ``verify explore`` serves: its rule tables (the first is ``--algorithm``'s,
    the others those of traces opened), default scheduler and agreement, start, trace,
    and the cap on a reachable graph. Safe to use from several threads."""

    def __init__(self, table: RuleTable, scheduler: str = "ssync", agreement: str = "one-axis",
                 start: str | None = None, trace: dict | None = None, max_states: int = DEFAULT_MAX_STATES):
        self.tables = [table]
        self.scheduler, self.agreement, self.start = scheduler, agreement, start
        self.max_states = max_states
        self.lock = threading.Lock()
        self.models: dict = {}
        self.trace = None if trace is None else self.open_trace(trace, "--trace")

    def table_id(self, table: RuleTable) -> int:
        with self.lock:
            for i, t in enumerate(self.tables):
                if t.moves == table.moves:
                    return i
            if len(self.tables) >= MAX_TABLES:
                raise InputError(f"trace: more than {MAX_TABLES} different rule tables opened; restart verify explore")
            self.tables.append(table)
            return len(self.tables) - 1

    def model(self, table_id: int, scheduler: str, agreement: str):
        if not 0 <= table_id < len(self.tables):
            raise InputError(f"t: no rule table {table_id} (this server holds {len(self.tables)})")
        if scheduler not in MODELS:
            raise InputError(f"s: unknown scheduler {scheduler!r} (one of {', '.join(MODELS)})")
        if agreement not in AGREEMENT_FRAMES:
            raise InputError(f"a: unknown agreement {agreement!r} (one of {', '.join(AGREEMENT_FRAMES)})")
        key = (table_id, scheduler, agreement)
        with self.lock:
            if key not in self.models:
                self.models[key] = MODELS[scheduler](self.tables[table_id], agreement)
            return self.models[key]

    def open_trace(self, doc, source: str) -> dict:
        """A trace document (parsed JSON), checked against the trace schema and replayed
        (:func:`verifier.traces.replay.replay`), as :func:`trace_json`."""
        if not isinstance(doc, dict) or doc.get("format") != FORMAT:
            raise InputError(f"{source}: not a {FORMAT} trace")
        validate(doc, "trace", source)
        # The independent re-check first: the page then shows only traces verify replay accepts.
        try:
            replay(doc)
        except ReplayError as exc:
            raise InputError(f"{source}: does not replay: {exc}") from None
        table = table_of(doc["algorithm"], source, check_schema=False)
        table_id = self.table_id(table)
        return trace_json(self.model(table_id, doc["scheduler"], doc["agreement"]), doc, table_id, source)

    def settings(self) -> dict:
        return {"tables": [{"id": i, "name": t.name} for i, t in enumerate(self.tables)],
                "scheduler": self.scheduler, "agreement": self.agreement, "schedulers": list(MODELS),
                "agreements": list(AGREEMENT_FRAMES), "start": self.start, "trace": self.trace is not None,
                "max_states": self.max_states, "properties": [{"id": p.id, "lemma": p.lemma, "title": p.title}
                                                              for p in PROPERTIES]}


def _one(query: dict, name: str, default: str | None = None) -> str:
    values = query.get(name)
    if not values:
        if default is None:
            raise InputError(f"{name}: missing")
        return default
    if len(values) > 1:
        raise InputError(f"{name}: given {len(values)} times")
    return values[0]


def _model_of(explorer: Explorer, query: dict):
    t = _one(query, "t", "0")
    if not re.fullmatch(r"[0-9]{1,3}", t):
        raise InputError(f"t: {t!r} is not a table number")
    return explorer.model(int(t), _one(query, "s", explorer.scheduler), _one(query, "a", explorer.agreement)), int(t)


def respond(explorer: Explorer, method: str, path: str, query: str, body: bytes = b"",
            draw=None) -> tuple[int, dict]:
    """The status and JSON answer of one request to ``/api/...``.

    ``GET /api/settings``; ``GET /api/state?k=KEY[&start=KEY]``; ``GET /api/step?k=KEY&act=ACT[&start=KEY]``;
    ``GET /api/analysis?k=KEY``; ``GET /api/graph?k=KEY`` (:func:`graph_json`, drawn by ``draw``);
    ``GET /api/trace`` (``--trace``'s); ``POST /api/trace`` (a trace document as the body). Each
    state request may name ``t`` (table), ``s`` (scheduler) and ``a`` (agreement). An
    :class:`InputError` is a 400 with its message.
    """
    routes = {("GET", "/api/settings"), ("GET", "/api/state"), ("GET", "/api/step"), ("GET", "/api/analysis"),
              ("GET", "/api/graph"), ("GET", "/api/trace"), ("POST", "/api/trace")}
    if (method, path) not in routes:
        known = {p for _, p in routes}
        return (405, {"error": f"{method} is not allowed on {path}"}) if path in known else \
            (404, {"error": f"no such endpoint: {path}"})
    try:
        q = parse_qs(query, keep_blank_values=True, max_num_fields=20)
    except ValueError as exc:
        return 400, {"error": f"query: {exc}"}
    try:
        if path == "/api/settings":
            return 200, explorer.settings()
        if path == "/api/trace":
            if method == "POST":
                if len(body) > MAX_BODY:
                    raise InputError(f"trace: larger than {MAX_BODY // 2**20} MiB")
                try:
                    text = body.decode("utf-8")
                except UnicodeDecodeError:
                    raise InputError("trace: not UTF-8 text") from None
                return 200, explorer.open_trace(json_document(text, "trace"), "trace")
            if explorer.trace is None:
                return 404, {"error": "no trace was given (verify explore --trace FILE)"}
            return 200, explorer.trace
        model, table_id = _model_of(explorer, q)
        groups = parse_key(model, _one(q, "k"))
        start = parse_key(model, q["start"][0]) if q.get("start") and q["start"][0] else None
        if path == "/api/state":
            return 200, state_json(model, groups, start)
        if path == "/api/step":
            return 200, step_json(model, groups, _one(q, "act"), start)
        if path == "/api/graph":
            return 200, graph_json(model, groups, explorer.max_states, draw)
        return 200, analysis_json(model, groups, explorer.max_states, table_id)
    except InputError as exc:
        return 400, {"error": str(exc)}


def to_bytes(doc: dict) -> bytes:
    """A JSON answer as sent: compact, keys in their order (deterministic)."""
    return json.dumps(doc, separators=(",", ":")).encode("utf-8")
