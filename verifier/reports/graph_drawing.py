"""Drawing one start's state graph (:class:`verifier.studies.state_graph.StateGraph`) for
``verify graph``: an SVG picture, an HTML page around it, and the same graph as DOT and
GraphML for other tools.

The drawing (:func:`svg_text`) places the states where Graphviz's ``dot``
puts same-size boxes (``dot -Tjson``; without ``dot``, in columns by BFS depth)
and draws them itself. Who moves how on an edge shows on hover (an SVG
``<title>``), never as text on the picture; above :data:`SUMMARY_EDGES`
transitions one edge stands for all those between two states, with their
number written on it where ``dot`` places a label.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
from collections import Counter
from html import escape
from typing import NamedTuple

import networkx as nx

from ..errors import InputError
from ..explore import Graph
from ..studies.state_graph import FRAME_TAGS, StateGraph, counted, group_frame, summary_lines
from ..world.configuration import FRAME_NAMES
from ..world.grid import OFFSETS
from ..world.picture import text_width
from .html import page

__all__ = ["FORMATS", "LAYOUTS", "NO_DOT", "SUMMARY_EDGES", "graphviz_available", "uses_dot", "render",
           "svg_text", "html_text", "dot_text", "graphml_text"]

FORMATS = ("svg", "html", "graphml", "dot")

HOP = 12.0  # pixels per grid hop inside a state's box
PAD = 8.0
CAPTION = 10.0  # a line of 8-pixel text: the state's number on top, its violations below
CAPTION_SIZE = 8
MIN_WIDTH = 64.0
COLUMN_GAP = 70.0  # between levels of the fallback layout: room for the edges' curves
ROW_GAP = 14.0
ABOVE = 56.0  # between the legend and the first row: room for loops and edges bowed over the tops
MARGIN = 12.0
#: Above this many transitions the drawing has one edge per (state, successor) with the
#: number of transitions it stands for: past a few dozen, parallel edges only add ink.
SUMMARY_EDGES = 30
FRAME_COLOURS = ("#34495e", "#8e44ad", "#16a085", "#d35400")
GREY, ORANGE, RED = "#95a5a6", "#e67e22", "#c0392b"
LAYOUTS = ("auto", "dot", "levels")
#: What ``verify graph`` says when ``dot`` is missing and it falls back to levels.
NO_DOT = "graphviz 'dot' not found; apt-get install graphviz for a better layout"


def graphviz_available() -> bool:
    """Whether Graphviz's ``dot`` is on the PATH (:func:`svg_text` lays graphs out with it)."""
    return shutil.which("dot") is not None


def _xy(c: int, h: int) -> tuple[float, float]:
    """Where a vertex lies relative to the origin, in pixels (docs/spec.md §1, y pointing down)."""
    return c * HOP * math.sqrt(3) / 2, -h * HOP / 2


def _captions(i: int, d: dict) -> tuple[str, str]:
    """A state's caption above its robots (number and flags) and below them (violated ids)."""
    top = f"s{i}" + (" start" if d["initial"] else "") + (" gathered" if d["gathered"] else "")
    ids = " ".join(dict.fromkeys(v.split()[0] for v in d["violations"].split("; "))) if d["violations"] else ""
    return top, ids


def _box_size(states, captions) -> tuple[float, float]:
    """One box size for every state: the widest and tallest configuration, or the widest
    caption, plus margins."""
    spans = [(max(g[0] for g in s) - min(g[0] for g in s), max(g[1] for g in s) - min(g[1] for g in s))
             for s in states]
    dc = max(w for w, _ in spans)
    dh = max(t for _, t in spans)
    text = max(text_width(line, CAPTION_SIZE) for pair in captions for line in pair) + 6
    return max(dc * HOP * math.sqrt(3) / 2 + 2 * PAD, MIN_WIDTH, text), dh * HOP / 2 + 2 * PAD + 2 * CAPTION


class Edge(NamedTuple):
    """One drawn edge: ``count`` transitions from ``source`` to ``target`` (one unless
    summarised), their hover text, and the flags of the most notable of them."""

    source: int
    target: int
    count: int
    title: str
    violations: bool
    on_worst_path: bool


def _edge_title(d: dict) -> str:
    return d["label"] + (f' ({d["violations"]})' if d["violations"] else "")


def drawn_edges(g: nx.MultiDiGraph) -> list[Edge]:
    """The edges to draw: every transition, or above :data:`SUMMARY_EDGES` of them one edge
    per (state, successor) whose hover text lists its transitions."""
    edges = list(g.edges(data=True))
    if len(edges) <= SUMMARY_EDGES:
        return [Edge(int(u[1:]), int(v[1:]), 1, _edge_title(d), bool(d["violations"]), d["on_worst_path"])
                for u, v, d in edges]
    groups: dict[tuple[str, str], list[dict]] = {}
    for u, v, d in edges:
        groups.setdefault((u, v), []).append(d)
    return [Edge(int(u[1:]), int(v[1:]), len(ds),
                 f"{u} → {v}: {counted(len(ds), 'transition')}\n" + "\n".join(map(_edge_title, ds)),
                 any(d["violations"] for d in ds), any(d["on_worst_path"] for d in ds))
            for (u, v), ds in groups.items()]


class Placement(NamedTuple):
    """Where everything goes, below the legend: each state's top-left corner, each drawn
    edge's SVG path and where its count is written (``None``: not written), and the size."""

    corners: dict[int, tuple[float, float]]
    paths: list[str]
    counts: list[tuple[float, float] | None]
    width: float
    height: float


def levels(graph: Graph) -> dict[int, tuple[int, int]]:
    """``state -> (column, row)``: columns by BFS depth, left to right; within a column the
    states in the order of their BFS parents' rows, then by number (deterministic, and
    keeps siblings together)."""
    place: dict[int, tuple[int, int]] = {}
    by_depth: dict[int, list[int]] = {}
    for i, d in enumerate(graph.depth):
        by_depth.setdefault(d, []).append(i)
    for d in sorted(by_depth):
        parent_row = lambda i: -1 if graph.parent[i] is None else place[graph.parent[i][0]][1]
        for row, i in enumerate(sorted(by_depth[d], key=lambda i: (parent_row(i), i))):
            place[i] = (d, row)
    return place


def _control(p0, p2, bend: float) -> tuple[float, float]:
    """The control point of a quadratic curve from ``p0`` to ``p2`` bowed ``bend`` pixels to
    the left of its direction (on screen, y pointing down)."""
    dx, dy = p2[0] - p0[0], p2[1] - p0[1]
    length = math.hypot(dx, dy) or 1.0
    return (p0[0] + p2[0]) / 2 + bend * dy / length, (p0[1] + p2[1]) / 2 - bend * dx / length


def _route(a, b, w: float, h: float, spread: float):
    """Start, control and end point of an edge between the boxes at ``a`` and ``b`` (top-left
    corners): to the next level from right side to left side, within a level bowed out to
    the right, back to an earlier level bowed over the tops, a loop over its own box."""
    if a == b:
        return (a[0] + w * 0.65, a[1]), (a[0] + w / 2, a[1] - 40 - abs(spread)), (a[0] + w * 0.35, a[1])
    if b[0] > a[0]:
        p0, p2 = (a[0] + w, a[1] + h / 2), (b[0], b[1] + h / 2)
        return p0, _control(p0, p2, spread), p2
    if b[0] == a[0]:
        p0, p2 = (a[0] + w, a[1] + h / 2), (b[0] + w, b[1] + h / 2)
        # Downward edges bow less than upward ones, so that a pair both ways stays apart.
        bend = 20 + abs(spread) + 0.15 * abs(b[1] - a[1]) if b[1] > a[1] else -(38 + abs(spread))
        return p0, _control(p0, p2, bend), p2
    p0, p2 = (a[0] + w / 2, a[1]), (b[0] + w / 2, b[1])
    return p0, _control(p0, p2, 40 + 2 * abs(spread)), p2


def level_placement(graph: Graph, edges: list[Edge], w: float, h: float) -> Placement:
    """The layout without Graphviz: columns by BFS depth (:func:`levels`), edges as curves
    (parallel ones fanned out); counts only in the hover text."""
    place = levels(graph)
    corners = {i: (MARGIN + col * (w + COLUMN_GAP), ABOVE + row * (h + ROW_GAP)) for i, (col, row) in place.items()}
    pairs = Counter((e.source, e.target) for e in edges)
    seen: Counter = Counter()
    paths = []
    for e in edges:
        nth, of = seen[(e.source, e.target)], pairs[(e.source, e.target)]
        seen[(e.source, e.target)] += 1
        p0, ctrl, p2 = _route(corners[e.source], corners[e.target], w, h, (nth - (of - 1) / 2) * 14)
        paths.append(f"M{p0[0]:.1f},{p0[1]:.1f} Q{ctrl[0]:.1f},{ctrl[1]:.1f} {p2[0]:.1f},{p2[1]:.1f}")
    columns = max(col for col, _ in place.values()) + 1
    rows = max(row for _, row in place.values()) + 1
    return Placement(corners, paths, [None] * len(edges),
                     2 * MARGIN + columns * w + (columns - 1) * COLUMN_GAP + 60, ABOVE + rows * (h + ROW_GAP) + 40)


def _dot_input(count: int, edges: list[Edge], w: float, h: float) -> str:
    """The graph for ``dot`` to lay out: fixed-size boxes (a point is a pixel), left to right,
    each edge with an id, counts above one as labels (so that dot keeps them apart)."""
    out = ["digraph layout {", "  graph [rankdir=LR, nodesep=0.25, ranksep=0.9];",
           f"  node [shape=box, fixedsize=true, width={w / 72:.4f}, height={h / 72:.4f}, label=\"\"];",
           "  edge [fontsize=9];"]
    out += [f"  s{i};" for i in range(count)]
    out += [f"  s{e.source} -> s{e.target} [id=e{k}" + (f', label="{e.count}"' if e.count > 1 else "") + "];"
            for k, e in enumerate(edges)]
    out.append("}")
    return "\n".join(out) + "\n"


def _dot_layout(text: str) -> dict:
    """``dot -Tjson`` of ``text``."""
    try:
        done = subprocess.run(["dot", "-Tjson"], input=text, capture_output=True, text=True, check=False)
    except OSError as exc:
        raise InputError(f"verify graph: cannot run graphviz 'dot': {exc}") from None
    if done.returncode != 0:
        reason = (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[0]
        raise InputError(f"verify graph: graphviz 'dot' failed: {reason}")
    return json.loads(done.stdout)


def _points(text: str) -> list[tuple[float, float]]:
    return [tuple(float(v) for v in p.split(",")) for p in text.split()]


def _spline_path(pos: str, flip) -> str:
    """An edge's ``pos`` from dot (B-spline control points, ``e,x,y`` the arrow's tip) as an
    SVG path in our coordinates (``flip`` maps a dot point to a pixel)."""
    parts = pos.split()
    tip = next((flip(*_points(p[2:])[0]) for p in parts if p.startswith("e,")), None)
    pts = [flip(x, y) for x, y in _points(" ".join(p for p in parts if not p[:2] in ("e,", "s,")))]
    d = f"M{pts[0][0]:.1f},{pts[0][1]:.1f}" + "".join(
        " C" + " ".join(f"{x:.1f},{y:.1f}" for x, y in pts[k:k + 3]) for k in range(1, len(pts) - 2, 3))
    return d + (f" L{tip[0]:.1f},{tip[1]:.1f}" if tip else "")


def dot_placement(count: int, edges: list[Edge], w: float, h: float) -> Placement:
    """The layout Graphviz's ``dot`` computes (ranks left to right, few crossings), drawn by us."""
    doc = _dot_layout(_dot_input(count, edges, w, h))
    _, _, right, top = (float(v) for v in doc["bb"].split(","))
    flip = lambda x, y: (MARGIN + x, ABOVE + top - y)
    corners = {}
    for node in doc.get("objects", []):
        x, y = flip(*_points(node["pos"])[0])
        corners[int(node["name"][1:])] = (x - w / 2, y - h / 2)
    paths, counts = [""] * len(edges), [None] * len(edges)
    for e in doc.get("edges", []):
        k = int(e["id"][1:])
        paths[k] = _spline_path(e["pos"], flip)
        if "lp" in e:
            counts[k] = flip(*_points(e["lp"])[0])
    return Placement(corners, paths, counts, right + 2 * MARGIN, ABOVE + top + 20)


def _state_svg(model, state, x: float, y: float, w: float, h: float, captions, d: dict,
               node: str | None = None, key: str | None = None) -> list[str]:
    """One state's box at ``(x, y)``: its robots drawn small, captions, colours for flags;
    with ``key``, its group names the node and the state's key (``data-node``, ``data-key``)."""
    out = []
    if d["on_worst_path"]:
        out.append(f'<rect x="{x - 3:.1f}" y="{y - 3:.1f}" width="{w + 6:.1f}" height="{h + 6:.1f}" rx="5" '
                   f'fill="none" stroke="{ORANGE}" stroke-width="3"/>')
    fill = "#d5f5e3" if d["gathered"] else "#ffffff"
    stroke, width = (RED, 2.2) if d["violations"] else ("#7f8c8d", 2.0 if d["initial"] else 0.8)
    top, ids = captions
    tip = f'{top}: {d["configuration"]}' + (f'; {d["violations"]}' if d["violations"] else "")
    named = "" if key is None else f' data-node="{node}" data-key="{escape(key)}"'
    out.append(f'<g{named}><title>{escape(tip)}</title>')
    out.append(f'<rect x="{x:.1f}" y="{y:.1f}" width="{w:.1f}" height="{h:.1f}" rx="3" fill="{fill}" '
               f'stroke="{stroke}" stroke-width="{width}"/>')
    out.append(f'<text x="{x + 3:.1f}" y="{y + CAPTION - 1:.1f}" font-size="{CAPTION_SIZE}">{escape(top)}</text>')
    if ids:
        out.append(f'<text x="{x + 3:.1f}" y="{y + h - 3:.1f}" font-size="{CAPTION_SIZE}" fill="{RED}">'
                   f'{escape(ids)}</text>')
    xs = [_xy(c, hh) for c, hh, _, _ in state]
    x0 = x + w / 2 - (max(p[0] for p in xs) + min(p[0] for p in xs)) / 2
    y0 = y + h / 2 - (max(p[1] for p in xs) + min(p[1] for p in xs)) / 2
    for (c, hh, f, k), (px, py) in zip(state, xs):
        frame, pending = group_frame(model, f)
        cx, cy = x0 + px, y0 + py
        out.append(f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="4" fill="{FRAME_COLOURS[frame]}"/>')
        if pending is not None:
            dx, dy = _xy(*OFFSETS[pending])
            out.append(f'<line x1="{cx:.1f}" y1="{cy:.1f}" x2="{cx + 0.7 * dx:.1f}" y2="{cy + 0.7 * dy:.1f}" '
                       f'stroke="{RED}" stroke-width="1.5"/>')
        if k > 1:
            out.append(f'<text x="{cx:.1f}" y="{cy + 2.2:.1f}" font-size="6" fill="white" '
                       f'text-anchor="middle">{k}</text>')
    out.append("</g>")
    return out


def _edge_svg(e: Edge, path: str, count_at) -> list[str]:
    """An edge: its curve under a wider invisible one that catches the pointer, its hover text
    (who moves how; a summarised edge lists its transitions) and its count if written."""
    colour = RED if e.violations else ORANGE if e.on_worst_path else GREY
    width = 2.2 if e.on_worst_path else 1.6 if e.violations else 0.8
    marker = {RED: "red", ORANGE: "orange", GREY: "grey"}[colour]
    out = [f'<g><title>{escape(e.title)}</title>',
           f'<path d="{path}" fill="none" stroke="{colour}" stroke-width="{width}" '
           f'marker-end="url(#arrow-{marker})"/>',
           f'<path d="{path}" fill="none" stroke="transparent" stroke-width="8"/>']
    if count_at is not None:
        out.append(f'<text x="{count_at[0]:.1f}" y="{count_at[1] + 3:.1f}" font-size="9" text-anchor="middle" '
                   f'fill="{colour if colour != GREY else "#555"}">{e.count}</text>')
    return out + ["</g>"]


LEGEND_ITEMS = (("#d5f5e3", "#7f8c8d", "gathered"), ("#ffffff", RED, "a violation (property id in the caption)"),
                ("#ffffff", ORANGE, "on the worst-case schedule"), ("#ffffff", "#7f8c8d", "start (thick border)"))
LEGEND_SIZE = 10


def _legend_svg(model, y: float, counted: bool) -> tuple[list[str], float]:
    """The legend as one line at height ``y`` (``counted``: some edge has its count written),
    and where it ends."""
    out, x = [], 6.0
    for fill, stroke, text in LEGEND_ITEMS:
        out.append(f'<rect x="{x:.1f}" y="{y - 9:.1f}" width="14" height="10" fill="{fill}" stroke="{stroke}" '
                   f'stroke-width="2"/><text x="{x + 18:.1f}" y="{y:.1f}" font-size="{LEGEND_SIZE}">'
                   f'{escape(text)}</text>')
        x += 30 + text_width(text, LEGEND_SIZE)
    if model.frames_explicit:
        for frame in model.frames:
            text = f"[{FRAME_TAGS[frame]}] {FRAME_NAMES[frame]}"
            out.append(f'<circle cx="{x + 4:.1f}" cy="{y - 4:.1f}" r="4" fill="{FRAME_COLOURS[frame]}"/>'
                       f'<text x="{x + 11:.1f}" y="{y:.1f}" font-size="{LEGEND_SIZE}">{escape(text)}</text>')
            x += 23 + text_width(text, LEGEND_SIZE)
    notes = ["red tick: a recorded move"] if model.scheduler == "async" else []
    notes.append("hover over an edge: who moves how" + ("; a number on an edge: the transitions it stands for"
                                                        if counted else ""))
    for text in notes:
        out.append(f'<text x="{x:.1f}" y="{y:.1f}" font-size="{LEGEND_SIZE}">{escape(text)}</text>')
        x += 12 + text_width(text, LEGEND_SIZE)
    return out, x


def uses_dot(layout: str) -> bool:
    """Whether ``layout`` (one of :data:`LAYOUTS`) means Graphviz here.

    Raises
    ------
    InputError
        ``layout`` is ``dot`` and ``dot`` is not installed.
    """
    if layout not in LAYOUTS:
        raise ValueError(f"unknown layout {layout!r} (one of {', '.join(LAYOUTS)})")
    if layout == "dot" and not graphviz_available():
        raise InputError("verify graph: --layout dot needs Graphviz's 'dot': apt-get install graphviz")
    return layout == "dot" or (layout == "auto" and graphviz_available())


def svg_text(sg: StateGraph, layout: str = "auto", keys: list[str] | None = None) -> str:
    """Every state drawn small, laid out by Graphviz's ``dot`` (``layout="dot"``; ``"auto"``:
    when it is installed) or in columns by BFS depth (``"levels"``); who moves how on hover.
    With ``keys`` (one per state, ``verify explore``'s), each state's group carries
    ``data-node="sI"`` and ``data-key``, for a page to find and click."""
    graph, g = sg.explored, sg.digraph
    captions = [_captions(i, g.nodes[f"s{i}"]) for i in range(len(graph.states))]
    w, h = _box_size(graph.states, captions)
    edges = drawn_edges(g)
    place = (dot_placement(len(graph.states), edges, w, h) if uses_dot(layout)
             else level_placement(graph, edges, w, h))
    lines = summary_lines(sg)
    legend, legend_end = _legend_svg(sg.model, 15 + 13 * len(lines) + 4, any(place.counts))
    top = 15 + 13 * len(lines) + 4 + 8
    width = max(place.width, max(text_width(line, 12 if k == 0 else 11, bold=k == 0) for k, line in enumerate(lines))
                + 12, legend_end + 12)
    height = top + place.height
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
           f'viewBox="0 0 {width:.0f} {height:.0f}" font-family="sans-serif">', "<defs>"]
    for name, colour in (("grey", GREY), ("orange", ORANGE), ("red", RED)):
        out.append(f'<marker id="arrow-{name}" markerWidth="8" markerHeight="8" refX="6" refY="3" '
                   f'orient="auto"><path d="M0,0 L6,3 L0,6 z" fill="{colour}"/></marker>')
    out.append("</defs>")
    for k, line in enumerate(lines):
        weight = ' font-weight="bold"' if k == 0 else ""
        out.append(f'<text x="6" y="{15 + 13 * k}" font-size="{12 if k == 0 else 11}"{weight}>{escape(line)}</text>')
    out += legend
    out.append(f'<g transform="translate(0,{top:.0f})">')
    # Plain edges first, so that highlighted ones are drawn over them.
    for k in sorted(range(len(edges)), key=lambda k: (edges[k].violations, edges[k].on_worst_path)):
        out += _edge_svg(edges[k], place.paths[k], place.counts[k])
    for i, state in enumerate(graph.states):
        out += _state_svg(sg.model, state, *place.corners[i], w, h, captions[i], g.nodes[f"s{i}"],
                          f"s{i}", None if keys is None else keys[i])
    out += ["</g>", "</svg>"]
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------- pages and graph files

LEGEND_HTML = (
    "Laid out left to right from the start, by Graphviz's <code>dot</code> (without it, in columns by BFS "
    "depth); each box is a state in its canonical coordinates "
    "(doubled coordinates (c, h), drawn at x = c&middot;&radic;3/2, y = h/2), robots as discs with their "
    "count. Green: gathered. Red border or edge: a violation, named in the caption and the table. "
    "Orange: the worst-case schedule. Hovering over an edge shows the robots activated in the source "
    "state's coordinates and their move (the table below lists them too): <code>(c,h) MOVE</code>, "
    "<code>(c,h) a/k MOVE</code> for a of the k robots on the vertex; under ASYNC <code>look</code> or "
    "<code>move</code> of one robot. Above " + str(SUMMARY_EDGES) + " transitions an edge stands for all "
    "those between two states, its number written on it. "
    "<code>[i]</code>, <code>[m]</code>, <code>[f]</code>, <code>[r]</code>: frame identity, mirror, "
    "flip-y, rotate-180 (shown only when frames matter); under ASYNC <code>[MOVE]</code>: a recorded move.")


def _cell(text: str, cls: str = "") -> str:
    return f'<td class="{cls}">{escape(text)}</td>' if cls else f"<td>{escape(text)}</td>"


def _state_rows(g: nx.MultiDiGraph) -> list[str]:
    rows = []
    for n, d in g.nodes(data=True):
        flags = ", ".join(name for name in ("initial", "gathered", "on_worst_path") if d[name])
        out = "; ".join(f'{e["label"]} → {v}' + (f' ({e["violations"]})' if e["violations"] else "")
                        for _, v, e in g.out_edges(n, data=True))
        rows.append("<tr>" + _cell(n) + _cell(str(d["depth"])) + _cell(d["configuration"])
                    + _cell(flags.replace("_", " "), "worst" if d["on_worst_path"] else "")
                    + _cell(d["violations"], "violation") + _cell(out) + "</tr>")
    return rows


def html_text(sg: StateGraph, layout: str = "auto") -> str:
    """A self-contained page (no script, no network; the reports' :func:`~verifier.reports.html.page`):
    the summary, the legend, the drawing (:func:`svg_text` with ``layout``) and a table of
    every state with its edges."""
    lines = summary_lines(sg)
    head = "<tr><th>state</th><th>depth</th><th>configuration</th><th>flags</th><th>violations</th>" \
           "<th>edges: activated → successor</th></tr>"
    return page(f"State graph: {lines[0]}", "\n".join([
        f"<h1>State graph of {escape(sg.digraph.graph['configuration'])}</h1>",
        *(f"<p>{escape(line)}</p>" for line in lines), f"<p>{LEGEND_HTML}</p>",
        '<div class="picture">', svg_text(sg, layout), "</div>",
        "<h2>States</h2>", "<table>", head, *_state_rows(sg.digraph), "</table>"]))


def _dot_quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _dot_attributes(data: dict) -> list[str]:
    """Every attribute as DOT text: booleans as true/false, numbers bare, the rest quoted."""
    out = []
    for key, value in data.items():
        if isinstance(value, bool):
            out.append(f"{key}={'true' if value else 'false'}")
        elif isinstance(value, int):
            out.append(f"{key}={value}")
        else:
            out.append(f"{key}={_dot_quote(str(value))}")
    return out


def _dot_style(d: dict) -> list[str]:
    """How Graphviz shows the flags: gathered filled green, violations red, the worst case orange."""
    style = []
    if d.get("gathered"):
        style += ["style=filled", 'fillcolor="#d5f5e3"']
    if d["violations"]:
        style += ['color="#c0392b"', "penwidth=2"]
    elif d["on_worst_path"]:
        style += ['color="#e67e22"', "penwidth=3"]
    return style


def dot_text(sg: StateGraph) -> str:
    """The annotated graph in Graphviz's DOT language (written here: no pydot needed); every
    node and edge attribute of the GraphML file, plus labels and colours for Graphviz."""
    g = sg.digraph
    caption = "\\n".join(_dot_quote(line)[1:-1] for line in summary_lines(sg))
    out = ["digraph state_graph {",
           f'  graph [{", ".join(_dot_attributes(g.graph))}, label="{caption}", labelloc=t, rankdir=LR];',
           '  node [shape=box, fontname="monospace", fontsize=9];', "  edge [fontsize=8];"]
    for n, d in g.nodes(data=True):
        label = f'"{n}\\n{_dot_quote(d["configuration"])[1:-1]}"'
        out.append(f"  {n} [{', '.join([f'label={label}'] + _dot_attributes(d) + _dot_style(d))}];")
    for u, v, k, d in g.edges(keys=True, data=True):
        out.append(f"  {u} -> {v} [{', '.join([f'key={k}'] + _dot_attributes(d) + _dot_style(d))}];")
    out.append("}")
    return "\n".join(out) + "\n"


def graphml_text(sg: StateGraph) -> str:
    """The annotated graph as GraphML (networkx's writer), for yEd, Gephi or networkx."""
    return "\n".join(nx.generate_graphml(sg.digraph)) + "\n"


def render(sg: StateGraph, fmt: str, layout: str = "auto") -> str:
    """The graph as text in one of :data:`FORMATS`; the drawings (svg, html) laid out as
    :func:`svg_text` says."""
    if fmt in ("svg", "html"):
        return (svg_text if fmt == "svg" else html_text)(sg, layout)
    return {"graphml": graphml_text, "dot": dot_text}[fmt](sg)
