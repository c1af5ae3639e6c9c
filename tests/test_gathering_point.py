"""P5 (Gupta & Kulkarni): the gathering point is determined by the initial configuration.

The reference (tests/reference.py, absolute coordinates, labelled robots) and both
engines are compared in tests/test_differential.py and tests/test_engines.py; here:
the point counts state by state in both engines, a table built to break P5 while it
gathers, its trace pair (replayed, tampering rejected, drawn), and the paper's table.
"""

import copy
import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from masks import without_timings
from reference import UNDECIDED, reference_first_violations

from verifier.checking.compiled_batch import allowed_components
from verifier.checking.run import run
from verifier.cli import main
from verifier.engine.extremes import own_extremes
from verifier.engine.gathering import reachable_point_counts
from verifier.engine.keys import encode_groups
from verifier.engine.model import tables_of
from verifier.engine.rounds import GATHERED
from verifier.engine.search import search
from verifier.explore import explore
from verifier.models.asynchronous import AsyncModel
from verifier.models.ssync import SsyncModel
from verifier.properties.gathering_point import reachable_points
from verifier.reports.svg import animated_svg, trace_svg
from verifier.studies.mutants import single_view_mutants
from verifier.traces.document import trace_text
from verifier.traces.replay import ReplayError, replay
from verifier.world.rules import paper_table

PAPER = paper_table()
MUTANTS = {m.label: m for m in single_view_mutants(PAPER)}
# Gathers (P1, P2, P3 hold for n <= 7) but not always on the same vertex: with two robots
# side by side and one above, the view "N and NE occupied" moves NE instead of staying.
SPLIT = MUTANTS["110000/100001: stay -> NE"].table


def _counts(table, n):
    """The compiled engine's point counts and the python engine's, state by state."""
    model = SsyncModel(table)
    tables = tables_of(model)
    lay = tables.layout(n)
    states = model.initial_states(n)
    keys = np.array([encode_groups(lay, s, tables.mirror)[0] for s in states])
    compiled = search(lay, keys, mode=tables.mode, mirror=tables.mirror, gmove=tables.gmove,
                      l3bad=tables.l3bad, l6=tables.l6)
    own = own_extremes(compiled.lay.array, compiled.keys)
    comp, order, start = allowed_components(compiled, np.ones(compiled.states, dtype=bool))
    gathered = ((compiled.flags & GATHERED) != 0).astype(np.uint8)
    counts = reachable_point_counts(compiled.indptr, compiled.indices, compiled.labels, gathered,
                                    own[:, 0].copy(), own[:, 2].copy(), comp, order, start)
    graph = explore(model, states)
    return counts.tolist(), [len(p) for p in reachable_points(graph, model.gathered)]


@pytest.mark.parametrize("label", ["paper", "110000/100001: stay -> NE", "100000: stay -> N",
                                   "011000/000011: SE -> S", "111001/110011: stay -> SW"])
def test_point_counts_agree_state_by_state(label):
    table = PAPER if label == "paper" else MUTANTS[label].table
    for n in range(1, 6):
        compiled, python = _counts(table, n)
        assert compiled == python, n
        if label == "paper":
            assert set(python) == {1}, "every state of Algorithm 1 reaches exactly one gathering point"


def test_the_paper_table_gathers_on_one_vertex_under_every_scheduler():
    for scheduler, n in (("ssync", 7), ("fsync", 7), ("async", 4)):
        result = run(PAPER, max_robots=n, scheduler=scheduler, properties=("P5",))
        assert result.status == "holds", scheduler
    assert run(PAPER, max_robots=5, multiplicity=True, properties=("P5",)).status == "holds"


def test_a_table_that_gathers_but_not_always_on_the_same_vertex_is_caught():
    result = run(SPLIT, max_robots=5, properties=("P1", "P2", "P3", "P5"))
    assert set(result.violations) == {"P5"}
    v = result.violations["P5"]
    assert v.n == 3 and v.kind == "two-points"
    a, b = v.trace["gathering_points"]
    assert a != b
    assert "violated as claimed" in replay(v.trace)
    python = run(SPLIT, max_robots=3, properties=("P5",), engine="python").violations["P5"]
    # The same trace but for the start time its provenance records (a second apart, at times).
    assert without_timings(json.dumps(python.trace)) == without_timings(json.dumps(v.trace))
    assert reference_first_violations(SPLIT, 4)["P5"] == 3


def test_the_p5_pair_is_checked_by_replay():
    doc = run(SPLIT, max_robots=3, properties=("P5",)).violations["P5"].trace
    same = copy.deepcopy(doc)
    same["gathering_points"] = [doc["gathering_points"][0]] * 2
    alone = copy.deepcopy(doc)
    del alone["other"]
    echo = copy.deepcopy(doc)
    echo["other"] = {"steps": doc["steps"]}
    short = copy.deepcopy(doc)
    short["other"]["steps"] = short["other"]["steps"][:-1]
    for bad in (same, alone, echo, short):
        with pytest.raises(ReplayError):
            replay(bad)


def test_the_pair_is_drawn_and_written_for_people(tmp_path, capsys):
    doc = run(SPLIT, max_robots=3, properties=("P5",)).violations["P5"].trace
    for svg in (trace_svg(doc), animated_svg(doc)):
        root = ET.fromstring(svg)
        assert len([c for c in root if c.tag.endswith("svg")]) == 2
    text = trace_text(doc)
    assert text.count("State 0 (initial)") == 2 and "The other schedule" in text
    assert main(["--max-robots", "3", "--algorithm", "paper", "--properties", "P5", "--report-dir",
                 str(tmp_path), "--quiet"]) == 0
    path = tmp_path / "split.json"
    path.write_text(json.dumps({"name": "split", "rules": {k: v for k, v in doc["algorithm"]["rules"].items()}}))
    assert main(["--max-robots", "3", "--algorithm", str(path), "--report-dir", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert "P5        Gupta & Kulkarni" in out
    assert main(["replay", str(tmp_path / "traces" / "P5-n3.json")]) == 0
    assert "The other schedule" in (tmp_path / "index.html").read_text()


def test_async_pairs_replay():
    result = run(MUTANTS["100000: stay -> N"].table, max_robots=3, scheduler="async", properties=("P5",))
    v = result.violations["P5"]
    assert v.trace["scheduler"] == "async" and "event" in v.trace["other"]["steps"][0]
    replay(v.trace)
    assert AsyncModel.not_applicable.get("P5") is None


def test_the_reference_decides_p5_on_the_differential_sample():
    decided = [reference_first_violations(m.table, 4)["P5"] for m in list(MUTANTS.values())[::5]]
    assert UNDECIDED not in decided
    assert sum(v is not None for v in decided) >= 3
