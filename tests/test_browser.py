"""The pages the tool writes, rendered by a real browser (issue #23): Playwright drives Debian's
Chromium (``executable_path``: Playwright's own browser download is not reachable) over
``index.html``, ``verify show --html`` and ``verify graph --format html``, and the tests assert
on what is drawn, where the static parses in tests/test_html.py cannot look.

Without Playwright or Chromium every test here skips, saying how to install them. With
``VERIFIER_SCREENSHOTS=DIR`` set, each test also saves its page as ``DIR/<name>.png`` for the
docs (e.g. ``VERIFIER_SCREENSHOTS=docs/screenshots pytest -n 0 tests/test_browser.py``);
by default nothing is written outside pytest's temporary folders.
"""

import io
import json
import os
import shutil
from pathlib import Path

import pytest

from verifier.cli import main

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
    """A file opened in a fresh page, with every console error, uncaught script error and
    request off this machine recorded in ``problems`` (the pages are self-contained)."""

    def __init__(self, browser, path: Path):
        self.problems: list[str] = []
        self.page = browser.new_page(viewport=VIEWPORT)
        self.page.on("console", lambda m: m.type == "error" and self.problems.append(f"console: {m.text}"))
        self.page.on("pageerror", lambda e: self.problems.append(f"script: {e}"))
        self.page.route("**/*", self._local_only)
        self.page.goto(path.as_uri(), wait_until="load")

    def _local_only(self, route):
        if route.request.url.startswith(("file:", "data:")):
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

    def open_(path: Path) -> Page:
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
