"""verify graph: the whole reachable state graph of one initial configuration, drawn or as a graph file."""

from __future__ import annotations

import sys
from pathlib import Path

from .. import RuleTable
from ..batches import MODELS
from ..errors import ExitCode, InputError
from ..grid import AGREEMENT_FRAMES, is_connected
from ..promela import parse_configuration
from ..state_graph import DEFAULT_MAX_STATES, FORMATS, LAYOUTS, NO_DOT, render, state_graph, uses_dot
from .common import _Parser, _positive


def _robots(text: str) -> list[tuple[int, int]]:
    """``--config`` as ``verify export-promela`` reads it, connected and not empty."""
    try:
        robots = parse_configuration(text)
    except ValueError as exc:
        raise InputError(f"verify graph: --config: {exc}") from None
    if not robots:
        raise InputError("verify graph: --config places no robot")
    if not is_connected(set(robots)):
        raise InputError("verify graph: --config is not connected")
    return robots


#: The formats that an ``--output`` suffix names.
SUFFIXES = {".svg": "svg", ".html": "html", ".htm": "html", ".graphml": "graphml", ".dot": "dot", ".gv": "dot"}


def _format(args) -> str:
    """``--format``, or else the one the suffix of ``--output`` names, or else svg."""
    return args.format or SUFFIXES.get(Path(args.output or "").suffix.lower(), "svg")


def cmd_graph(args) -> int:
    table = RuleTable.resolve(args.algorithm)
    robots = _robots(args.config)
    fmt = _format(args)
    dot = uses_dot(args.layout)
    sg = state_graph(table, robots, scheduler=args.scheduler, agreement=args.agreement,
                     max_states=args.max_states)
    # Said once the graph is built, so that an error stays the one line on stderr.
    if args.layout == "auto" and not dot and fmt in ("svg", "html"):
        print(NO_DOT, file=sys.stderr)
    text = render(sg, fmt, "dot" if dot else "levels")
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
        print(f"wrote {args.output}: {sg.digraph.graph['states']} states, "
              f"{sg.digraph.graph['transitions']} transitions")
    else:
        sys.stdout.write(text)
    return ExitCode.HOLDS


def _graph_parser() -> _Parser:
    p = _Parser(prog="verify graph",
                description="Draw the whole reachable state graph of one initial configuration: every state, "
                            "the activated robots of each edge on hover, gathered states, violations and the "
                            "worst-case schedule marked (SVG, an HTML page, or GraphML/DOT for other tools).")
    p.add_argument("--config", required=True, metavar="C,H;C,H[,COUNT];...",
                   help="the robots' vertices in doubled coordinates, e.g. '0,0;0,2;1,1'")
    p.add_argument("--algorithm", default="paper", metavar="paper|FILE.json")
    p.add_argument("--scheduler", default="ssync", choices=tuple(MODELS))
    p.add_argument("--agreement", default="one-axis", choices=tuple(AGREEMENT_FRAMES))
    p.add_argument("--format", choices=FORMATS,
                   help="default: the suffix of --output if it names one (.gv: dot), else svg")
    p.add_argument("--output", "-o", metavar="FILE", help="default: stdout")
    p.add_argument("--layout", choices=LAYOUTS, default="auto",
                   help="how the drawing is laid out: dot (Graphviz, apt-get install graphviz), levels (columns "
                        "by BFS depth), auto (default: dot if installed, else levels)")
    p.add_argument("--max-states", type=_positive, default=DEFAULT_MAX_STATES, metavar="K",
                   help=f"refuse (exit 2) a graph of more than K states (default {DEFAULT_MAX_STATES})")
    return p
