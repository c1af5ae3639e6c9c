"""``prove.html``: the page of ``verify prove`` (in the style of ``index.html``,
:func:`verifier.reports.html.page`): every property's verdict for every n with its
cutoff, patches, premises and argument, the proof graph, and the pictures of each counterexample found on a patch."""

from __future__ import annotations

from html import escape

from .html import html_table, page, status_span, trace_section

__all__ = ["proof_graph", "prove_html"]


def proof_graph(doc: dict) -> list[str]:
    """The proof as a graph, one line per proven claim with premises (``P4 <= P1, L2, P2``),
    then the claims proven by their patches alone."""
    proven = {pid: p for pid, p in doc["properties"].items() if p["status"] == "proven"}
    lines = [f"{pid} <= {', '.join(p['premises'])}" for pid, p in proven.items() if p["premises"]]
    alone = [pid for pid, p in proven.items() if not p["premises"]]
    return lines + ([f"by their own patches: {', '.join(alone)}"] if alone else [])


def _counterexample(pid: str, p: dict) -> str:
    """A property's last cell: links to its counterexample's files and pictures, or why not."""
    if p["trace"]:
        return (f'<a href="{escape(p["trace"])}">json</a> · <a href="{escape(p["trace"][:-5])}.txt">text</a> · '
                f'<a href="#{escape(pid)}">pictures</a>')
    return escape(p["reason"] or "")


def _argument(p: dict) -> str:
    """A property's argument, with P2's half-planes."""
    extra = "; ".join(f"{k} {s}" for k, s in (p["parts"] or {}).items())
    return f"{p['argument']} ({extra})" if extra else p["argument"]


def prove_html(doc: dict, traces: dict[str, dict]) -> str:
    """The page of a ``verify prove`` document, ``traces`` mapping each violated property to
    its counterexample's trace document."""
    robots = "with multiplicity" if doc["multiplicity"] else "on distinct vertices"
    parts = [f"<h1>Every n for <code>{escape(doc['algorithm'])}</code>: cutoff arguments and chains</h1>",
             f"<p>Scheduler <b>{escape(doc['scheduler'])}</b>, agreement <b>{escape(doc['agreement'])}</b>, "
             f"initial robots {robots}. A property whose violations are local is <i>proven</i> for every n "
             f"when no patch (a small configuration that reproduces the views of the robots that would "
             f"break it) breaks it, <i>violated</i> by a replayed counterexample from a patch, and "
             f"<i>inconclusive</i> when a patch breaks it locally but is no counterexample. P2 is argued "
             f"by the polygon's half-planes, P3's livelock half by a potential and P4's bound by a chain, "
             f"each proven only when its premises are; a claim without an argument that applies is "
             f"<i>bounded</i>: <code>verify</code> checks it up to its n.</p>",
             f"<p><b>{escape(doc['summary_line'])}</b></p>",
             "<h2>Properties</h2>"]
    rows = [(escape(pid), escape(p["claim"]), status_span(p["status"]), "-" if p["cutoff"] is None else p["cutoff"],
             p["patches"], escape(", ".join(p["premises"]) or "-"), escape(_argument(p)), _counterexample(pid, p))
            for pid, p in doc["properties"].items()]
    parts.append(html_table(("property", "the paper's claim", "every n", "cutoff", "patches", "premises",
                             "argument", "counterexample"), rows))
    parts.append("<h2>Proof graph</h2><p>Each proven claim with the claims its argument uses:</p><ul>"
                 + "".join(f"<li><code>{escape(edge)}</code></li>" for edge in proof_graph(doc)) + "</ul>")
    shown = [(pid, p) for pid, p in doc["properties"].items() if p["trace"] and pid in traces]
    if shown:
        parts.append("<h2>Counterexamples from patches</h2>")
    for pid, p in shown:
        trace = traces[pid]
        steps = len(trace["steps"])
        links = (f'<a href="{escape(p["trace"])}">{escape(p["trace"])}</a> '
                 f'(replay: <code>verify replay {escape(p["trace"])}</code>)')
        parts.append(f'<h3 id="{escape(pid)}">{escape(pid)} ({escape(p["claim"])}), n = {p["n"]}, '
                     f"{steps} step{'s' * (steps != 1)}</h3>" + trace_section(trace, links))
    return page(f"verify prove: {doc['algorithm']}", "\n".join(parts))
