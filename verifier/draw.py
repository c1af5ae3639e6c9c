"""SVG pictures of traces: one panel per state, side by side, on the triangular grid.

A panel shows the grid's vertices around the swarm, the bounding polygon of the
initial configuration (dashed), robots as discs with their counts, and the
robots activated in the next step ringed, with an arrow to where they go.
"""

from __future__ import annotations

import math
from collections import Counter
from xml.sax.saxutils import escape

from .grid import OFFSETS
from .grid import MOVE_NAMES

__all__ = ["trace_svg"]

SCALE = 28.0
PANEL_GAP = 30.0


def _xy(c, h, c0, htop, ox):
    return ox + (c - c0) * SCALE * math.sqrt(3) / 2, (htop - h) * SCALE / 2


def _activations(step: dict) -> list[dict]:
    """The robots a step activates, as SSYNC/FSYNC entries; an ASYNC Look has no arrow."""
    if "event" not in step:
        return step["activated"]
    move = step["move"] if step["event"] == "move" else "stay"
    return [{"vertex": step["vertex"], "count": 1, "move": move}]


def trace_svg(doc: dict) -> str:
    initial = [{"vertex": r["vertex"], "count": 1} for r in doc["initial"]]
    states = [initial] + [s["configuration"] for s in doc["steps"]]
    steps = doc["steps"]
    pts = [tuple(g["vertex"]) for st in states for g in st]
    first = [tuple(g["vertex"]) for g in initial]
    cs0, hs0 = [c for c, _ in first], [h for _, h in first]
    pc0, pc1, ph0, ph1 = min(cs0), max(cs0), min(hs0), max(hs0)
    apex = ((pc0 + pc1) / 2, ph0 - (pc1 - pc0) / 2)
    c_lo = min(min(c for c, _ in pts), pc0) - 1
    c_hi = max(max(c for c, _ in pts), pc1) + 1
    h_lo = min(min(h for _, h in pts), math.floor(apex[1])) - 2
    h_hi = max(max(h for _, h in pts), ph1) + 2
    pw = (c_hi - c_lo) * SCALE * math.sqrt(3) / 2 + SCALE
    ph = (h_hi - h_lo) * SCALE / 2 + SCALE
    top = 58.0
    title = f'{doc["property"]} ({doc["lemma"]}) violated, n = {doc["n"]}'
    width = max(len(states) * (pw + PANEL_GAP), 6.5 * max(len(title), len(doc["description"])) + 12)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{ph + top + 10:.0f}" '
           f'viewBox="0 0 {width:.0f} {ph + top + 10:.0f}" font-family="sans-serif">',
           '<defs><marker id="arrow" markerWidth="8" markerHeight="8" refX="6" refY="3" orient="auto">'
           '<path d="M0,0 L6,3 L0,6 z" fill="#c0392b"/></marker></defs>',
           f'<text x="6" y="16" font-size="13" font-weight="bold">{escape(title)}</text>',
           f'<text x="6" y="32" font-size="12">{escape(doc["description"])}</text>']
    for k, groups in enumerate(states):
        ox = k * (pw + PANEL_GAP) + SCALE / 2
        xy = lambda c, h: (lambda p: (p[0], p[1] + top))(_xy(c, h, c_lo, h_hi, ox))
        label = "initial" if k == 0 else f"after step {k}"
        if doc.get("loop_back_to") is not None and k == len(states) - 1:
            label += f" = state {doc['loop_back_to']}"
        out.append(f'<text x="{ox:.1f}" y="{top - 6:.1f}" font-size="12">{k}: {escape(label)}</text>')
        for h in range(h_lo, h_hi + 1):
            for c in range(c_lo, c_hi + 1):
                if (c + h) % 2 == 0:
                    x, y = xy(c, h)
                    out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="1.6" fill="#bbb"/>')
        poly = [xy(pc0, ph1), xy(pc0, ph0), xy(*apex), xy(pc1, ph0), xy(pc1, ph1)]
        out.append('<polygon points="' + " ".join(f"{x:.1f},{y:.1f}" for x, y in poly)
                   + '" fill="none" stroke="#2980b9" stroke-dasharray="4 3"/>')
        counts = Counter()
        for g in groups:
            counts[tuple(g["vertex"])] += g["count"]
        for (c, h), n in sorted(counts.items()):
            x, y = xy(c, h)
            out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="8" fill="#34495e"/>')
            out.append(f'<text x="{x:.1f}" y="{y + 4:.1f}" font-size="10" fill="white" '
                       f'text-anchor="middle">{n}</text>')
        if k < len(steps):
            for e in _activations(steps[k]):
                c, h = e["vertex"]
                x, y = xy(c, h)
                out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="11" fill="none" stroke="#c0392b" '
                           f'stroke-width="2"><title>{e["count"]} activated, move {escape(e["move"])}</title></circle>')
                if e["move"] != "stay":
                    dc, dh = OFFSETS[MOVE_NAMES.index(e["move"])]
                    x2, y2 = xy(c + dc, h + dh)
                    fx, fy = x + (x2 - x) * 0.7, y + (y2 - y) * 0.7
                    out.append(f'<line x1="{x:.1f}" y1="{y:.1f}" x2="{fx:.1f}" y2="{fy:.1f}" '
                               'stroke="#c0392b" stroke-width="2" marker-end="url(#arrow)"/>')
    out.append("</svg>")
    return "\n".join(out) + "\n"
