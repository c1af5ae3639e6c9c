"""The pages the tool writes, rendered by a real browser (issue #23): Playwright drives Debian's
Chromium (``executable_path``: Playwright's own browser download is not reachable) over
``index.html``, ``verify show --html``, ``verify graph --format html`` and ``verify explore``'s
page (served on an ephemeral port; its state graph view too), and the tests assert on what is
drawn and what clicking does, where the static parses in tests/test_html.py cannot look.

Without Playwright or Chromium every test here skips, saying how to install them. With
``VERIFIER_SCREENSHOTS=DIR`` set, each test also saves its page as ``DIR/<name>.png`` for the
docs (e.g. ``VERIFIER_SCREENSHOTS=docs/screenshots pytest -n 0 tests/test_browser.py``);
by default nothing is written outside pytest's temporary folders.
"""

import io
import json
import os
import shutil
import threading
from pathlib import Path
from urllib.parse import parse_qs

import pytest

from verifier.cli import main
from verifier.cli.explore import serve
from verifier.models.ssync import SsyncModel
from verifier.studies.explorer import Explorer, parse_key, step_json
from verifier.traces.document import load_trace
from verifier.world.rules import paper_table

VIEWPORT = {"width": 1400, "height": 1000}

#: Per SVG on the page: its rendered size, and the bounding box of what is drawn inside it.
SVG_SIZES = """() => [...document.querySelectorAll('svg')].map(s => {
    const r = s.getBoundingClientRect(), b = s.getBBox();
    return {width: r.width, height: r.height, drawn_width: b.width, drawn_height: b.height};
})"""


def chromium_path() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def browser():
    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="Playwright is not installed: pip install -e '.[test]' to run this test")
    executable = chromium_path()
    if executable is None:
        pytest.skip("no Chromium on this machine: apt-get install chromium to run this test")
    with sync_api.sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=executable)
        yield chromium
        chromium.close()


class Page:
    """A file (or a URL of ``verify explore`` on 127.0.0.1) opened in a fresh page, with every
    console error, uncaught script error and request off this machine recorded in ``problems``
    (the pages are self-contained)."""

    def __init__(self, browser, path: Path | str):
        self.problems: list[str] = []
        self.page = browser.new_page(viewport=VIEWPORT)
        self.page.on("console", lambda m: m.type == "error" and self.problems.append(f"console: {m.text}"))
        self.page.on("pageerror", lambda e: self.problems.append(f"script: {e}"))
        self.page.route("**/*", self._local_only)
        self.page.goto(path if isinstance(path, str) else path.as_uri(), wait_until="load")

    def _local_only(self, route):
        if route.request.url.startswith(("file:", "data:", "http://127.0.0.1:")):
            route.continue_()
        else:
            self.problems.append(f"network: {route.request.url}")
            route.abort()

    def svgs(self) -> list[dict]:
        return self.page.evaluate(SVG_SIZES)

    def screenshot(self, name: str) -> bytes:
        """The whole page as PNG; also saved for the docs when ``VERIFIER_SCREENSHOTS`` asks."""
        png = self.page.screenshot(full_page=True)
        if os.environ.get("VERIFIER_SCREENSHOTS"):
            folder = Path(os.environ["VERIFIER_SCREENSHOTS"])
            folder.mkdir(parents=True, exist_ok=True)
            (folder / f"{name}.png").write_bytes(png)
        return png

    def close(self):
        self.page.close()


@pytest.fixture
def opened(browser):
    pages = []

    def open_(path: Path | str) -> Page:
        pages.append(Page(browser, path))
        return pages[-1]

    yield open_
    for p in pages:
        p.close()


def not_blank(png: bytes) -> bool:
    import matplotlib.image
    return matplotlib.image.imread(io.BytesIO(png)).std() > 0.01


def assert_drawn(svgs: list[dict]):
    for k, s in enumerate(svgs):
        assert s["width"] > 0 and s["height"] > 0, f"svg {k} has no size on the page: {s}"
        assert s["drawn_width"] > 0 and s["drawn_height"] > 0, f"svg {k} draws nothing: {s}"


@pytest.fixture(scope="module")
def async_report(tmp_path_factory):
    """``verify --max-robots 4 --scheduler async``: Algorithm 1 violates L5 at n = 4, so the
    page has a counterexample next to the worst-case witness."""
    directory = tmp_path_factory.mktemp("report")
    assert main(["--max-robots", "4", "--scheduler", "async", "--report-dir", str(directory), "--quiet"]) == 1
    return directory


def test_index_html_draws_the_verdict_and_every_picture(opened, async_report):
    summary = json.loads((async_report / "summary.json").read_text())
    violated = [p for p, v in summary["properties"].items() if v["status"] == "violated"]
    assert violated == ["L5"]
    view = opened(async_report / "index.html")
    page = view.page
    assert page.title() == f"verifier: {summary['algorithm']}"
    assert page.locator("p.status").inner_text() == summary["status"] == "violated"
    # The stylesheet applies: the violated status is drawn in red.
    cell = page.locator("table tr", has=page.locator("td", has_text="L5")).locator("span.violated")
    assert cell.evaluate("e => getComputedStyle(e).color") == "rgb(192, 57, 43)"
    svgs = view.svgs()
    # The two epoch plots, the counterexample and the witness, each inline.
    assert len(svgs) == 4
    assert_drawn(svgs)
    trace = json.loads((async_report / summary["properties"]["L5"]["trace"]).read_text())
    section = page.locator("h3#L5 + p ~ div.picture").first
    for k in range(1, len(trace["steps"]) + 1):
        assert section.locator("svg text", has_text=f"{k}: after step {k}").count() == 1
    # A wide picture scrolls inside its frame; the page itself is never wider than the window.
    assert page.evaluate("document.documentElement.scrollWidth") <= VIEWPORT["width"]
    assert not_blank(view.screenshot("index-html"))
    page.locator("table tr", has=page.locator("td", has_text="L5")).get_by_role("link", name="pictures").click()
    assert page.evaluate("location.hash") == "#L5"
    top = page.locator("h3#L5").evaluate("e => e.getBoundingClientRect().top")
    assert 0 <= top < VIEWPORT["height"], "following the link does not bring the counterexample into view"
    assert view.problems == []


def test_show_html_draws_the_trace_and_its_steps(opened, async_report, tmp_path):
    trace_file = async_report / "traces" / "L5-n4.json"
    trace = json.loads(trace_file.read_text())
    out = tmp_path / "trace.html"
    assert main(["show", str(trace_file), "--html", str(out)]) == 0
    view = opened(out)
    page = view.page
    assert page.locator("h1").inner_text() == f"L5 (Lemma 5) counterexample, n = {trace['n']}"
    svgs = view.svgs()
    assert len(svgs) == 1
    assert_drawn(svgs)
    last = len(trace["steps"])
    assert page.locator("svg text", has_text=f"{last}: after step {last}").is_visible()
    rows = page.locator("table").first.locator("tr")
    assert rows.count() == 1 + last + (trace["loop_back_to"] is not None)
    assert not_blank(view.screenshot("show-html"))
    assert view.problems == []


def test_graph_html_draws_every_state_and_edge_inside_the_picture(opened, tmp_path):
    out = tmp_path / "graph.html"
    assert main(["graph", "--config", "0,0;0,2;1,1;1,3", "--format", "html", "--output", str(out)]) == 0
    view = opened(out)
    page = view.page
    svgs = view.svgs()
    assert len(svgs) == 1
    assert_drawn(svgs)
    picture = page.locator("svg").evaluate("s => { const r = s.getBoundingClientRect();"
                                           " return [r.left, r.top, r.right, r.bottom]; }")
    # A state is a group with robots (circles) in it, an edge a group with curves: one of each
    # per row of the States table and per transition (this graph is too small to summarise).
    boxes = page.locator("svg g:has(> circle) > rect").evaluate_all(
        "rs => rs.map(r => { const b = r.getBoundingClientRect(); return [b.left, b.top, b.right, b.bottom]; })")
    assert len(boxes) == page.locator("table tr").count() - 1 == 9
    for box in boxes:
        assert (picture[0] <= box[0] < box[2] <= picture[2] and picture[1] <= box[1] < box[3] <= picture[3]), \
            f"a state's box {box} is cut off by the picture {picture}"
    # Each state's captions fit in its box as the browser's own fonts draw them.
    overflow = page.locator("svg g:has(> circle)").evaluate_all("""gs => gs.flatMap(g => {
        const box = g.querySelector(":scope > rect").getBBox();
        return [...g.querySelectorAll(':scope > text')].filter(t => {
            const b = t.getBBox();
            return b.x < box.x || b.x + b.width > box.x + box.width;
        }).map(t => t.textContent);
    })""")
    assert overflow == []
    lengths = page.locator("svg g:has(> path) > path:first-of-type").evaluate_all(
        "ps => ps.map(p => p.getTotalLength())")
    assert len(lengths) == 19 and min(lengths) > 0
    assert not_blank(view.screenshot("graph-html"))
    assert view.problems == []


@pytest.fixture(scope="module")
def explorer_url(async_report):
    """``verify explore --trace L5-n4.json`` on an ephemeral port of 127.0.0.1."""
    server = serve(Explorer(paper_table(), trace=load_trace(async_report / "traces" / "L5-n4.json")), 0)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()
    server.server_close()


def fragment(page) -> dict:
    return {k: v[0] for k, v in parse_qs(page.evaluate("location.hash").lstrip("#")).items()}


def test_explore_steps_a_trace_to_its_violation(opened, explorer_url, async_report):
    trace = json.loads((async_report / "traces" / "L5-n4.json").read_text())
    view = opened(explorer_url)
    page = view.page
    # --trace given: the page opens the trace at its start.
    page.wait_for_selector("#path li.current")
    assert "L5 (Lemma 5)" in page.locator("#traceinfo").inner_text()
    assert page.locator("#path li").count() == len(trace["steps"]) + 1
    assert fragment(page)["s"] == "async"
    for k in range(1, len(trace["steps"]) + 1):
        page.click("#forward")
        page.wait_for_selector(f"#path li:nth-child({k + 1}).current")
        robots = sum(int(n) for n in page.locator("#robots tbody tr td:nth-child(3)").all_inner_texts())
        assert robots == trace["n"]
    assert page.locator("#forward").is_disabled()
    # The last event widens the configuration: L5 fails on the step, nowhere before.
    assert page.locator("#properties tr[data-property=L5] td:nth-child(3)").inner_text() == "violated: width-increase"
    page.click("#back")
    page.wait_for_selector(f"#path li:nth-child({len(trace['steps'])}).current")
    assert page.locator("#properties tr[data-property=L5] td:nth-child(3)").inner_text() in ("holds", "-")
    assert view.problems == []


def test_explore_steps_a_chosen_subset_and_its_url_comes_back(opened, explorer_url):
    view = opened(explorer_url + "#s=ssync&a=one-axis&t=0&k=0,0;0,2;1,1;1,3")
    page = view.page
    page.wait_for_selector("#robots tbody tr")
    assert page.locator("#successors li").count() == 3
    # Choose the top robot alone (it moves S), not the one at (0,2) that also could move.
    page.locator("#grid g.robot[data-vertex='1,3']").click()
    assert page.locator("#choice").inner_text() == "chosen: 0:1"
    page.click("#step")
    page.wait_for_selector("#path li:nth-child(2).current")
    assert page.locator("#key").inner_text() == "0,2;1,1*2;0,0"
    assert page.locator("#grid g.robot[data-vertex='1,1'] text").text_content() == "2"
    assert page.locator("#properties tr[data-property=P2] td:nth-child(3)").inner_text() == "holds"
    canonical = page.locator("#canonical").inner_text()
    assert fragment(page)["k"] == canonical
    page.click("#analyse")
    page.wait_for_function("document.querySelector('#analysis').textContent.includes('states')")
    assert page.locator("#properties tr[data-property=P4] td:nth-child(4)").inner_text() == "holds"
    assert not_blank(view.screenshot("explore"))
    url = page.url
    again = opened(url).page
    again.wait_for_selector("#robots tbody tr")
    assert again.locator("#canonical").inner_text() == again.locator("#key").inner_text() == canonical
    # The FSYNC button activates everybody.
    model = SsyncModel(paper_table())
    everybody = step_json(model, parse_key(model, canonical), "all")["state"]["key"]
    again.click("#fsync")
    again.wait_for_selector("#path li:nth-child(2).current")
    assert again.locator("#key").inner_text() == everybody
    assert view.problems == []


def test_explore_draws_a_start_by_clicking_vertices(opened, explorer_url):
    view = opened(explorer_url + "#s=ssync&a=one-axis&t=0&k=0,0")
    page = view.page
    page.wait_for_selector("#robots tbody tr")
    page.click("#draw")
    for vertex in ("0,0", "1,1", "2,0"):
        page.locator(f"#grid circle.vertex[data-vertex='{vertex}']").click()
    assert page.locator("#key").inner_text() == "0,0;1,1;2,0"
    page.click("#use")
    page.wait_for_selector("#robots tbody tr:nth-child(3)")
    assert page.locator("#path li").count() == 1 and fragment(page)["k"] == page.locator("#canonical").inner_text()
    assert view.problems == []


def test_explore_opens_the_state_graph_and_jumps_to_a_node(opened, explorer_url):
    if shutil.which("dot") is None:
        pytest.skip("no Graphviz dot on this machine: apt-get install graphviz to run this test")
    view = opened(explorer_url + "#s=ssync&a=one-axis&t=0&k=0,0;0,2;1,1;1,3")
    page = view.page
    page.wait_for_selector("#robots tbody tr")
    canonical = page.locator("#canonical").inner_text()
    page.click("#graph")
    page.wait_for_selector("#graphview g[data-key]")
    nodes = page.locator("#graphview g[data-key]")
    assert nodes.count() == 9  # as verify graph draws this start (test_graph_html_...)
    svgs = view.svgs()
    assert len(svgs) == 2  # the grid and the graph
    assert_drawn(svgs)
    current = page.locator("#graphview g.current")
    assert current.count() == 1 and current.get_attribute("data-key") == canonical
    assert current.get_attribute("data-node") == "s0"  # the start
    assert "laid out by Graphviz dot; the current state is s0." in page.locator("#graphinfo").inner_text()
    # The highlight shows: the current state's box is drawn in the page's blue.
    assert current.locator(":scope > rect").evaluate("r => getComputedStyle(r).stroke") == "rgb(44, 111, 187)"
    target = nodes.nth(nodes.count() - 1)
    key, node = target.get_attribute("data-key"), target.get_attribute("data-node")
    assert key != canonical
    target.click()
    page.wait_for_selector("#path li:nth-child(2).current")
    assert fragment(page)["k"] == key == page.locator("#canonical").inner_text()
    assert page.locator("#path li.current").inner_text() == f"jump to {node} of the state graph: {key}"
    assert page.locator("#path li.jump").count() == 1
    assert current.count() == 1 and current.get_attribute("data-key") == key
    assert f"the current state is {node}." in page.locator("#graphinfo").inner_text()
    # P2 is not judged across a jump: where the path put the robots is not known.
    assert page.locator("#properties tr[data-property=P2] td:nth-child(3)").inner_text() == "-"
    assert not_blank(view.screenshot("explore-graph"))
    page.click("#back")
    page.wait_for_selector("#path li:nth-child(1).current")
    assert current.get_attribute("data-key") == canonical
    assert view.problems == []
