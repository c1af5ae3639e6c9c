"""verify explore: an interactive state explorer in the browser, served on 127.0.0.1 only.

The standard library's HTTP server is enough: the page is static files shipped with the
package (``verifier/explorer_static/``, no network at run time) and the JSON answers are
:func:`verifier.studies.explorer.respond`'s, the state graph drawn by
:func:`verifier.reports.graph_drawing.svg_text` (:func:`draw_graph`: the studies do not import
the reports). Nothing here but wiring.
"""

from __future__ import annotations

import argparse
import sys
import webbrowser
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib.resources import files
from urllib.parse import urlsplit

from .. import RuleTable
from ..errors import ExitCode, InputError
from ..reports.graph_drawing import svg_text, uses_dot
from ..studies.explorer import MAX_BODY, Explorer, key_of, parse_key, respond, to_bytes
from ..studies.state_graph import DEFAULT_MAX_STATES, StateGraph
from ..traces.document import load_trace
from .common import Parser, agreement_option, algorithm_option, positive_int, robots_of, scheduler_option

#: The page's files by URL path, with their content types: nothing else is served.
STATIC = {"/": ("index.html", "text/html; charset=utf-8"),
          "/explorer.js": ("explorer.js", "text/javascript; charset=utf-8"),
          "/explorer.css": ("explorer.css", "text/css; charset=utf-8")}


def static_file(name: str) -> bytes:
    return (files("verifier") / "explorer_static" / name).read_bytes()


def draw_graph(sg: StateGraph, keys: list[str]) -> tuple[str, str]:
    """``/api/graph``'s picture: ``verify graph``'s SVG with every state's key on its group, laid
    out by Graphviz's ``dot`` when it is installed (else in columns by BFS depth), and which."""
    layout = "dot" if uses_dot("auto") else "levels"
    return svg_text(sg, layout, keys), layout


class Handler(BaseHTTPRequestHandler):
    """One request: a static file, or a JSON answer (every error as ``{"error": one line}``)."""

    explorer: Explorer
    server_version = "verify-explore"

    def _send(self, status: int, body: bytes, content_type: str = "application/json"):
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _handle(self, method: str):
        url = urlsplit(self.path)
        if not self._local_host():
            # A page of another site that rebinds its name to 127.0.0.1 (DNS rebinding) reaches
            # this server with its own name as Host: only loopback names are served.
            self._send(403, to_bytes({"error": "host: only 127.0.0.1 and localhost are served"}))
            return
        if method == "GET" and url.path in STATIC:
            name, kind = STATIC[url.path]
            self._send(200, static_file(name), kind)
            return
        body = b""
        if method == "POST":
            try:
                length = int(self.headers.get("Content-Length", "0"))
            except ValueError:
                length = -1
            if not 0 <= length <= MAX_BODY:
                self._send(400, to_bytes({"error": f"body: a length of 0..{MAX_BODY} bytes is expected"}))
                return
            body = self.rfile.read(length)
        try:
            status, doc = respond(self.explorer, method, url.path, url.query, body, draw_graph)
        except Exception as exc:  # noqa: BLE001 - a bug must not reach the page as a traceback
            print(f"verify explore: internal error on {method} {url.path}: {exc.__class__.__name__}: {exc}",
                  file=sys.stderr)
            status, doc = 500, {"error": f"internal error: {exc.__class__.__name__}"}
        self._send(status, to_bytes(doc))

    def _local_host(self) -> bool:
        host = self.headers.get("Host", "")
        name, _, port = host.rpartition(":")
        if not port.isdigit():
            name, port = host, ""
        return name in ("127.0.0.1", "localhost") and port in ("", str(self.server.server_address[1]))

    def do_GET(self):
        self._handle("GET")

    def do_POST(self):
        self._handle("POST")

    def log_message(self, format, *args):
        # A quiet server: the terminal shows the address and errors, not every request.
        pass


def port_number(text: str) -> int:
    if not text.isdigit() or not 0 <= int(text) <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port (0..65535)")
    return int(text)


def serve(explorer: Explorer, port: int = 0) -> ThreadingHTTPServer:
    """A server of ``explorer`` on 127.0.0.1 (``port`` 0: any free one), not yet serving."""
    handler = type("ExplorerHandler", (Handler,), {"explorer": explorer})
    server = ThreadingHTTPServer(("127.0.0.1", port), handler)
    server.daemon_threads = True
    return server


def cmd_explore(args) -> int:
    table = RuleTable.resolve(args.algorithm)
    explorer = Explorer(table, args.scheduler, args.agreement, max_states=args.max_states)
    if args.config is not None:
        robots = robots_of("verify explore", args.config)
        model = explorer.model(0, args.scheduler, args.agreement)
        # The page starts from the configuration in its own coordinates (robots_of checked it).
        explorer.start = key_of(model, parse_key(model, ";".join(f"{c},{h}" for c, h in robots)))
    if args.trace is not None:
        explorer.trace = explorer.open_trace(load_trace(args.trace), str(args.trace))
    try:
        server = serve(explorer, args.port)
    except OSError as exc:
        raise InputError(f"verify explore: cannot listen on 127.0.0.1:{args.port}: {exc.strerror}") from None
    url = f"http://127.0.0.1:{server.server_address[1]}/"
    print(f"verify explore: serving {url} (Ctrl-C stops)", flush=True)
    if args.open:
        webbrowser.open(url)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
    return ExitCode.HOLDS


def explore_parser() -> Parser:
    p = Parser(prog="verify explore",
               description="Serve an interactive state explorer on 127.0.0.1: draw a start, choose the robots "
                           "each round activates (or FSYNC), step forward and back, see the property flags of "
                           "every state and step, the worst case from here, step through a trace file, and "
                           "open the start's state graph (laid out by Graphviz) to jump to any state.")
    algorithm_option(p)
    scheduler_option(p)
    agreement_option(p)
    start = p.add_mutually_exclusive_group()
    start.add_argument("--config", metavar="C,H;C,H[,COUNT];...",
                       help="start from this configuration (doubled coordinates, c + h even), e.g. '0,0;0,2;1,1'")
    start.add_argument("--trace", metavar="TRACE.json",
                       help="open this trace file (e.g. reports/traces/L5-n4.json) to step through")
    p.add_argument("--port", type=port_number, default=8023, metavar="P",
                   help="listen on 127.0.0.1:P (0: any free port)")
    p.add_argument("--open", action="store_true", help="open the page in the default web browser")
    p.add_argument("--max-states", type=positive_int, default=DEFAULT_MAX_STATES, metavar="K",
                   help="analyse the graph reachable from a state (worst case, livelocks, P2, P5), and draw "
                        "the state graph of the start, only when it has at most K states")
    return p
