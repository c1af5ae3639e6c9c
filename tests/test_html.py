"""Reports people look at: index.html, SVG pictures, the CI workflow (issue: reports)."""

import json
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path

import pytest

from verifier.cli import main

EXAMPLES = Path(__file__).parent.parent / "examples"
ROOT = Path(__file__).parent.parent


class Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.links, self.ids, self.svgs, self.stack = [], set(), 0, []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag in ("a", "link") and attrs.get("href"):
            self.links.append(attrs["href"])
        if tag in ("img", "script") and attrs.get("src"):
            self.links.append(attrs["src"])
        if "id" in attrs:
            self.ids.add(attrs["id"])
        if tag == "svg":
            self.svgs += 1


@pytest.fixture(scope="module")
def broken_report(tmp_path_factory):
    directory = tmp_path_factory.mktemp("report")
    table = tmp_path_factory.mktemp("t") / "broken.json"
    doc = json.loads((EXAMPLES / "se-stays.json").read_text())
    doc["rules"]["000100"] = "N"  # and the robot with only S occupied moves up: more to see
    table.write_text(json.dumps(doc))
    assert main(["--max-robots", "4", "--algorithm", str(table), "--report-dir", str(directory), "--quiet"]) == 1
    return directory


def test_index_html_parses_and_links_resolve(broken_report):
    page = (broken_report / "index.html").read_text()
    parser = Links()
    parser.feed(page)
    assert parser.links
    for link in parser.links:
        assert "://" not in link, f"network link {link}"
        if link.startswith("#"):
            assert link[1:] in parser.ids, link
        else:
            assert (broken_report / link).exists(), link
    summary = json.loads((broken_report / "summary.json").read_text())
    violated = [p for p, v in summary["properties"].items() if v["status"] == "violated"]
    assert violated and all(p in parser.ids for p in violated)
    assert parser.svgs >= len(violated) + 1


def test_a_picture_for_every_step_of_every_counterexample(broken_report):
    page = (broken_report / "index.html").read_text()
    summary = json.loads((broken_report / "summary.json").read_text())
    for p in summary["properties"].values():
        if p["trace"]:
            trace = json.loads((broken_report / p["trace"]).read_text())
            svg = (broken_report / p["trace"]).with_suffix(".svg").read_text()
            for k in range(1, len(trace["steps"]) + 1):
                assert f"{k}: after step {k}" in svg
            assert svg.split("\n", 1)[1][:200] in page  # the picture is inline in the page


def test_every_svg_parses_as_xml(broken_report):
    svgs = list(broken_report.rglob("*.svg"))
    assert len(svgs) >= 4
    for path in svgs:
        root = ET.parse(path).getroot()
        assert root.tag.endswith("svg")


def test_show_writes_svg_and_html(broken_report, tmp_path, capsys):
    trace = next((broken_report / "traces").glob("P*-n*.json"))
    out_svg, out_anim, out_html = tmp_path / "t.svg", tmp_path / "a.svg", tmp_path / "t.html"
    assert main(["show", str(trace), "--svg", str(out_svg), "--html", str(out_html)]) == 0
    assert main(["show", str(trace), "--svg", str(out_anim), "--animated"]) == 0
    ET.parse(out_svg)
    assert "<animate" in out_anim.read_text() and ET.parse(out_anim)
    parser = Links()
    parser.feed(out_html.read_text())
    assert parser.svgs == 1


def test_the_workflow_runs_the_proof_check():
    yaml = pytest.importorskip("yaml")
    flow = yaml.safe_load((ROOT / ".github" / "workflows" / "proof-check.yml").read_text())
    steps = flow["jobs"]["proof-check"]["steps"]
    runs = " ".join(s.get("run", "") for s in steps)
    assert "pip install" in runs and "verify --max-robots 7" in runs
    upload = [s for s in steps if "upload-artifact" in s.get("uses", "")]
    assert upload and upload[0]["with"]["path"].startswith("reports")

