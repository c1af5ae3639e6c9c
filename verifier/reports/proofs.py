"""``prove.html``: the page of ``verify prove`` (in the style of ``index.html``,
:func:`verifier.reports.html.page`): every property's verdict for every n with its
cutoff, patches and argument, and the pictures of each counterexample found on a patch."""

from __future__ import annotations

from html import escape

from .html import html_table, page, status_span, trace_section

__all__ = ["prove_html"]


def _counterexample(pid: str, p: dict) -> str:
    """A property's last cell: links to its counterexample's files and pictures, or why not."""
    if p["trace"]:
        return (f'<a href="{escape(p["trace"])}">json</a> · <a href="{escape(p["trace"][:-5])}.txt">text</a> · '
                f'<a href="#{escape(pid)}">pictures</a>')
    return escape(p["reason"] or "")


def prove_html(doc: dict, traces: dict[str, dict]) -> str:
    """The page of a ``verify prove`` document, ``traces`` mapping each violated property to
    its counterexample's trace document."""
    robots = "with multiplicity" if doc["multiplicity"] else "on distinct vertices"
    parts = [f"<h1>Every n for <code>{escape(doc['algorithm'])}</code>: cutoff arguments</h1>",
             f"<p>Scheduler <b>{escape(doc['scheduler'])}</b>, agreement <b>{escape(doc['agreement'])}</b>, "
             f"initial robots {robots}. A property whose violations are local is <i>proven</i> for every n "
             f"when no patch (a small configuration that reproduces the views of the robots that would "
             f"break it) breaks it, <i>violated</i> by a replayed counterexample from a patch, and "
             f"<i>inconclusive</i> when a patch breaks it locally but is no counterexample; the others have "
             f"no local argument and are <i>bounded</i>: <code>verify</code> checks them up to its n.</p>",
             f"<p><b>{escape(doc['summary_line'])}</b></p>",
             "<h2>Properties</h2>"]
    rows = [(escape(pid), escape(p["claim"]), status_span(p["status"]), "-" if p["cutoff"] is None else p["cutoff"],
             p["patches"], escape(p["argument"]), _counterexample(pid, p))
            for pid, p in doc["properties"].items()]
    parts.append(html_table(("property", "the paper's claim", "every n", "cutoff", "patches", "argument",
                             "counterexample"), rows))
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
