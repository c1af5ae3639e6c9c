"""SVG pictures of configurations and traces on the triangular grid, for people.

A panel shows the grid's vertices around the swarm, the bounding polygon of the
initial configuration (dashed blue, Lemma 7), the top layer ``H_t`` (dotted
green) and the edges ``e_l``, ``e_r`` (dotted grey), robots as discs with their
counts, and the robots the next step activates ringed in red with an arrow to
where they go. The panel where the violation shows is framed in red and
labelled with the property. :func:`trace_svg` puts the panels side by side,
:func:`animated_svg` shows them one after another.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from xml.sax.saxutils import escape

from .grid import MOVE_NAMES, OFFSETS
from .trace import schedules

__all__ = ["trace_svg", "animated_svg", "Panels"]

SCALE = 34.0
GAP = 30.0
TOP = 58.0


def _activations(step: dict) -> list[dict]:
    """The robots a step activates, as SSYNC/FSYNC entries; an ASYNC Look has no arrow."""
    if "event" not in step:
        return step["activated"]
    move = step["move"] if step["event"] == "move" else "stay"
    return [{"vertex": step["vertex"], "count": 1, "move": move}]


def _counts(groups) -> Counter:
    counts = Counter()
    for g in groups:
        counts[tuple(g["vertex"])] += g["count"]
    return counts


class Panels:
    """The geometry shared by every panel of one trace."""

    def __init__(self, doc: dict):
        self.doc = doc
        initial = [{"vertex": r["vertex"], "count": 1} for r in doc["initial"]]
        self.states = [initial] + [s["configuration"] for s in doc["steps"]]
        pts = [tuple(g["vertex"]) for st in self.states for g in st]
        first = [tuple(g["vertex"]) for g in initial]
        cs0, hs0 = [c for c, _ in first], [h for _, h in first]
        self.poly = (min(cs0), max(cs0), min(hs0), max(hs0))
        pc0, pc1, ph0, ph1 = self.poly
        self.apex = ((pc0 + pc1) / 2, ph0 - (pc1 - pc0) / 2)
        self.c_lo = min(min(c for c, _ in pts), pc0) - 1
        self.c_hi = max(max(c for c, _ in pts), pc1) + 1
        self.h_lo = min(min(h for _, h in pts), math.floor(self.apex[1])) - 2
        self.h_hi = max(max(h for _, h in pts), ph1) + 2
        self.width = (self.c_hi - self.c_lo) * SCALE * math.sqrt(3) / 2 + SCALE
        self.height = (self.h_hi - self.h_lo) * SCALE / 2 + SCALE

    def xy(self, c, h, ox):
        return (ox + SCALE / 2 + (c - self.c_lo) * SCALE * math.sqrt(3) / 2,
                TOP + (self.h_hi - h) * SCALE / 2)

    def violation_panel(self) -> int | None:
        """The panel (state index) where the violation shows: the last one, or for a step
        property the state before the last step; none for a witness."""
        if self.doc["kind"] == "worst-case":
            return None
        step_kinds = {"P1e", "L2", "L3", "L4", "L5", "L6"}
        last = len(self.states) - 1
        if self.doc["property"] in step_kinds or self.doc["kind"] == "gathered-moves":
            return max(last - 1, 0)
        return last

    def panel(self, k: int, ox: float) -> list[str]:
        doc, steps, groups = self.doc, self.doc["steps"], self.states[k]
        out = []
        label = "initial" if k == 0 else f"after step {k}"
        if k and "epoch" in steps[k - 1]:
            label += f" (epoch {steps[k - 1]['epoch']})"
        if doc.get("loop_back_to") is not None and k == len(self.states) - 1:
            label += f" = state {doc['loop_back_to']} (loop)"
        if self.violation_panel() == k:
            out.append(f'<rect x="{ox:.1f}" y="{TOP - 22:.1f}" width="{self.width:.1f}" '
                       f'height="{self.height + 22:.1f}" fill="#fdecea" stroke="#c0392b" stroke-width="2"/>')
            out.append(f'<text x="{ox + self.width - 4:.1f}" y="{TOP + self.height - 4:.1f}" font-size="11" '
                       f'fill="#c0392b" text-anchor="end">{escape(doc["property"])} violated here</text>')
        out.append(f'<text x="{ox + 4:.1f}" y="{TOP - 8:.1f}" font-size="12">{k}: {escape(label)}</text>')
        for h in range(self.h_lo, self.h_hi + 1):
            for c in range(self.c_lo, self.c_hi + 1):
                if (c + h) % 2 == 0:
                    x, y = self.xy(c, h, ox)
                    out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="1.6" fill="#bbb"/>')
        pc0, pc1, ph0, ph1 = self.poly
        pts = [self.xy(pc0, ph1, ox), self.xy(pc0, ph0, ox), self.xy(*self.apex, ox),
               self.xy(pc1, ph0, ox), self.xy(pc1, ph1, ox)]
        out.append('<polygon points="' + " ".join(f"{x:.1f},{y:.1f}" for x, y in pts)
                   + '" fill="none" stroke="#2980b9" stroke-dasharray="4 3"><title>bounding polygon (Lemma 7)'
                   '</title></polygon>')
        counts = _counts(groups)
        top = max(h for _, h in counts)
        left, right = min(c for c, _ in counts), max(c for c, _ in counts)
        x0, yt = self.xy(self.c_lo, top, ox)
        x1, _ = self.xy(self.c_hi, top, ox)
        out.append(f'<line x1="{x0:.1f}" y1="{yt:.1f}" x2="{x1:.1f}" y2="{yt:.1f}" stroke="#27ae60" '
                   'stroke-dasharray="1 3"><title>top layer H_t</title></line>')
        for c, name in ((left, "e_l"), (right, "e_r")):
            xe, ya = self.xy(c, self.h_hi, ox)
            _, yb = self.xy(c, self.h_lo, ox)
            out.append(f'<line x1="{xe:.1f}" y1="{ya:.1f}" x2="{xe:.1f}" y2="{yb:.1f}" stroke="#7f8c8d" '
                       f'stroke-dasharray="1 3"><title>{name}</title></line>')
        for (c, h), n in sorted(counts.items()):
            x, y = self.xy(c, h, ox)
            out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="8" fill="#34495e"><title>({c},{h}): {n} '
                       f'robot{"s" if n > 1 else ""}</title></circle>')
            out.append(f'<text x="{x:.1f}" y="{y + 4:.1f}" font-size="10" fill="white" '
                       f'text-anchor="middle">{n}</text>')
        if k < len(steps):
            for e in _activations(steps[k]):
                c, h = e["vertex"]
                x, y = self.xy(c, h, ox)
                out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="11" fill="none" stroke="#c0392b" '
                           f'stroke-width="2"><title>{e["count"]} activated, move {escape(e["move"])}</title></circle>')
                if e["move"] != "stay":
                    dc, dh = OFFSETS[MOVE_NAMES.index(e["move"])]
                    x2, y2 = self.xy(c + dc, h + dh, ox)
                    fx, fy = x + (x2 - x) * 0.7, y + (y2 - y) * 0.7
                    out.append(f'<line x1="{x:.1f}" y1="{y:.1f}" x2="{fx:.1f}" y2="{fy:.1f}" '
                               'stroke="#c0392b" stroke-width="2" marker-end="url(#arrow)"/>')
        return out

    def header(self, width: float) -> list[str]:
        doc = self.doc
        verdict = "worst-case witness" if doc["kind"] == "worst-case" else "violated"
        title = f'{doc["property"]} ({doc["lemma"]}) {verdict}, n = {doc["n"]}, {doc["scheduler"]}'
        height = self.height + TOP + 10
        return [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
                f'viewBox="0 0 {width:.0f} {height:.0f}" font-family="sans-serif">',
                '<defs><marker id="arrow" markerWidth="8" markerHeight="8" refX="6" refY="3" orient="auto">'
                '<path d="M0,0 L6,3 L0,6 z" fill="#c0392b"/></marker></defs>',
                f'<text x="6" y="16" font-size="13" font-weight="bold">{escape(title)}</text>',
                f'<text x="6" y="32" font-size="12">{escape(doc["description"])}</text>']

    def title_width(self) -> float:
        return 6.5 * max(len(self.doc["description"]), 40) + 12


def _stacked(svgs: list[str]) -> str:
    """Pictures one above the other, in one picture (a P5 trace's two schedules)."""
    sizes = [tuple(float(x) for x in re.match(r'<svg [^>]*width="([\d.]+)" height="([\d.]+)"', s).groups())
             for s in svgs]
    width, height = max(w for w, _ in sizes), sum(h for _, h in sizes)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
           f'viewBox="0 0 {width:.0f} {height:.0f}">']
    y = 0.0
    for svg, (_, h) in zip(svgs, sizes):
        out.append(f'<svg x="0" y="{y:.0f}"' + svg[len("<svg"):].rstrip("\n").removesuffix("</svg>") + "</svg>")
        y += h
    out.append("</svg>")
    return "\n".join(out) + "\n"


def trace_svg(doc: dict) -> str:
    """Every state of a trace, side by side, numbered; the two schedules of a P5 trace one
    above the other."""
    parts = schedules(doc)
    if len(parts) > 1:
        return _stacked([trace_svg(part) for part in parts])
    p = Panels(doc)
    width = max(len(p.states) * (p.width + GAP), p.title_width())
    out = p.header(width)
    for k in range(len(p.states)):
        out += p.panel(k, k * (p.width + GAP))
    out.append("</svg>")
    return "\n".join(out) + "\n"


def animated_svg(doc: dict, seconds_per_step: float = 1.2) -> str:
    """The states of a trace one after another, looping (SMIL, no script); the two
    schedules of a P5 trace one above the other."""
    parts = schedules(doc)
    if len(parts) > 1:
        return _stacked([animated_svg(part, seconds_per_step) for part in parts])
    p = Panels(doc)
    count = len(p.states)
    out = p.header(max(p.width + GAP, p.title_width()))
    total = seconds_per_step * count
    for k in range(count):
        values = ";".join("1" if j == k else "0" for j in range(count)) + f";{1 if k == 0 else 0}"
        times = ";".join(f"{j / count:.4f}" for j in range(count)) + ";1"
        out.append(f'<g opacity="{1 if k == 0 else 0}"><animate attributeName="opacity" calcMode="discrete" '
                   f'values="{values}" keyTimes="{times}" dur="{total:.1f}s" repeatCount="indefinite"/>')
        out += p.panel(k, 0)
        out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"
