"""End-to-end runs: the paper's table holds, broken tables are caught with replayable
traces, reports are deterministic, and the CLI keeps its contract (docs/spec.md §7-§9)."""

import json
from pathlib import Path

import pytest
from masks import markdown_without_timings, without_timings

from verifier.checking.run import run
from verifier.cli import main
from verifier.explore import explore
from verifier.models.ssync import SsyncModel
from verifier.properties.livelock import livelock_components
from verifier.traces.replay import replay
from verifier.world.grid import S, parse_view_key
from verifier.world.rules import load_table, paper_table

DATA = Path(__file__).parent / "data"
PAPER = paper_table()
SE_STAYS = {"name": "se-stays", "rules": {"001000": "stay", "000010": "stay"}, "default": "stay"}


def write_table(tmp_path, doc, name="table.json"):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return str(path)


def test_paper_holds_up_to_six_with_multiplicity():
    for multiplicity in (False, True):
        result = run(PAPER, max_robots=6 if not multiplicity else 5, multiplicity=multiplicity)
        assert result.status == "holds", result.violations
        assert result.mirror_reduced and not result.frames_explicit


def test_cli_paper_json_document(tmp_path, capsys):
    code = main(["--max-robots", "5", "--json", "--report-dir", str(tmp_path)])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["status"] == "holds"
    assert (doc["algorithm"], doc["scheduler"], doc["agreement"], doc["multiplicity"], doc["max_robots"]) == \
        ("paper", "ssync", "one-axis", False, 5)
    assert [r["n"] for r in doc["per_n"]] == [1, 2, 3, 4, 5]
    assert [r["initial_configurations"] for r in doc["per_n"]] == [1, 2, 7, 24, 99]
    assert doc["per_n"][0] == {"n": 1, "initial_configurations": 1, "batches": 1, "states": 1, "states_stored": 1,
                               "transitions": 0,
                               "worst_epochs": 0, "worst_epochs_configuration": [[0, 0, 1]],
                               "fsync_worst_rounds": 0, "epoch_states": 1,
                               "seconds": doc["per_n"][0]["seconds"]}
    assert set(doc["properties"]) == {"P1", "P1e", "P2", "P3", "P4", "P5", "L2", "L3", "L4", "L5", "L6"}
    assert all(p["status"] == "holds" for p in doc["properties"].values())
    assert [r["worst_epochs"] for r in doc["per_n"]] == [0, 1, 2, 3, 4]
    assert all(r["worst_epochs"] <= 2.5 * (r["n"] + 1) for r in doc["per_n"])
    assert doc["epochs"]["distribution_n"] == 5 and sum(doc["epochs"]["distribution"].values()) == 99
    for name in doc["epochs"]["plots"]:
        assert (tmp_path / name).stat().st_size > 1000
    assert main(["replay", str(tmp_path / doc["epochs"]["witness"])]) == 0
    assert "| 5 | 4 |" in (tmp_path / "summary.md").read_text()
    assert json.loads((tmp_path / "summary.json").read_text()) == doc
    assert "| P1 | Lemma 1 | holds |" in (tmp_path / "summary.md").read_text()


def test_broken_table_exits_1_with_replayable_traces(tmp_path, capsys):
    table = write_table(tmp_path, {"name": "broken", "rules": {**paper_rules(), "001000": "stay", "000010": "stay"}})
    reports = tmp_path / "reports"
    assert main(["--max-robots", "4", "--algorithm", table, "--report-dir", str(reports)]) == 1
    out = capsys.readouterr().out
    assert out.strip().splitlines()[-2].startswith("Result: violated.")
    assert out.strip().splitlines()[-1] == f"report: {reports}/index.html"
    doc = json.loads((reports / "summary.json").read_text())
    assert doc["properties"]["P3"]["status"] == "violated" and doc["properties"]["P3"]["first_violation_n"] == 2
    for p in doc["properties"].values():
        if p["trace"]:
            base = reports / p["trace"]
            assert main(["replay", str(base)]) == 0
            assert base.with_suffix(".txt").exists() and base.with_suffix(".svg").read_text().startswith("<svg")
    capsys.readouterr()
    assert main(["show", str(reports / doc["properties"]["P3"]["trace"])]) == 0
    assert "State 0 (initial)" in capsys.readouterr().out


def paper_rules():
    from verifier.world.rules import table_document
    return table_document(PAPER)["rules"]


def test_direction_only_breaks_the_paper_at_two_robots(tmp_path):
    """Theorem 1: without agreeing on the orientation of an axis, two robots cannot gather."""
    reports = tmp_path / "r"
    assert main(["--max-robots", "3", "--agreement", "direction-only", "--report-dir", str(reports),
                 "--quiet"]) == 1
    doc = json.loads((reports / "summary.json").read_text())
    assert doc["reduction"]["frames"] == "explicit"
    assert doc["properties"]["P3"]["first_violation_n"] == 2
    trace = json.loads((reports / doc["properties"]["P3"]["trace"]).read_text())
    assert {r["frame"] for r in trace["initial"]} - {"identity"}
    assert "violated as claimed" in replay(trace)


def test_reports_are_deterministic_apart_from_timings(tmp_path):
    table = write_table(tmp_path, {"name": "b", "rules": {**paper_rules(), "001110": "stay"}})
    docs = []
    for k in range(2):
        d = tmp_path / f"r{k}"
        main(["--max-robots", "4", "--algorithm", table, "--report-dir", str(d), "--quiet"])
        docs.append(d)
    strip, strip_md = without_timings, markdown_without_timings
    a, b = docs
    for plot in ("epochs.png", "epochs.svg", "epochs-distribution.png", "epochs-distribution.svg"):
        assert (a / plot).read_bytes() == (b / plot).read_bytes()
    assert strip((a / "summary.json").read_text()) == strip((b / "summary.json").read_text())
    assert strip_md((a / "summary.md").read_text()) == strip_md((b / "summary.md").read_text())
    names = sorted(p.name for p in (a / "traces").iterdir())
    assert names and names == sorted(p.name for p in (b / "traces").iterdir())
    for name in names:
        assert _trace_bytes(a / "traces" / name) == _trace_bytes(b / "traces" / name)


def test_epochs_not_checked_when_p3_fails(tmp_path, capsys):
    table = write_table(tmp_path, {"name": "b", "rules": {**paper_rules(), "001000": "stay", "000010": "stay"}})
    main(["--max-robots", "3", "--algorithm", table, "--json", "--report-dir", str(tmp_path / "r")])
    doc = json.loads(capsys.readouterr().out)
    assert doc["properties"]["P4"]["status"] == "not checked"
    assert "P3 fails at n = 2" in doc["properties"]["P4"]["reason"]
    assert "never gather" in doc["properties"]["P4"]["reason"]
    assert [r["worst_epochs"] for r in doc["per_n"]] == [0, None, None]


def test_stale_traces_are_removed(tmp_path):
    reports = tmp_path / "r"
    table = write_table(tmp_path, {"name": "b", "rules": {**paper_rules(), "000100": "N"}})
    main(["--max-robots", "3", "--algorithm", table, "--report-dir", str(reports), "--quiet"])
    assert list((reports / "traces").iterdir())
    main(["--max-robots", "3", "--report-dir", str(reports), "--quiet"])
    assert sorted(p.name for p in (reports / "traces").iterdir()) == \
        ["witness-n3.animated.svg", "witness-n3.json", "witness-n3.svg", "witness-n3.txt"]


def test_properties_subset(tmp_path, capsys):
    table = write_table(tmp_path, {"name": "b", "rules": {**paper_rules(), "000100": "N"}})
    main(["--max-robots", "3", "--algorithm", table, "--properties", "L5", "--json",
          "--report-dir", str(tmp_path / "r")])
    doc = json.loads(capsys.readouterr().out)
    assert doc["properties"]["L5"]["status"] == "holds"
    assert doc["properties"]["P1"]["status"] == "not checked"
    assert doc["status"] == "holds"


@pytest.mark.parametrize("limit", [["--max-states", "100"], ["--max-memory", "1M"]])
def test_limits_are_incomplete_never_holds(limit, tmp_path, capsys):
    code = main(["--max-robots", "6", *limit, "--json", "--report-dir", str(tmp_path)])
    doc = json.loads(capsys.readouterr().out)
    assert code == 3 and doc["status"] == "incomplete"
    assert all(p["status"] != "holds" for p in doc["properties"].values())


@pytest.mark.parametrize("argv", [["--max-robots", "3", "--algorithm", "/no/such.json"],
                                  ["--max-robots", "3", "--properties", "P9"],
                                  ["--max-robots", "3", "--agreement", "none"],
                                  ["--max-robots", "3", "--scheduler", "random"],
                                  ["--algorithm", "paper"]])
def test_bad_input_is_one_line_exit_2(argv, capsys, tmp_path):
    assert main(argv + ["--report-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0]


def test_mirror_reduction_keeps_verdicts():
    table = load_table(DATA / "unfair-cycle.json")
    for t in (PAPER, table):
        a, b = run(t, max_robots=4), run(t, max_robots=4, symmetry=False)
        assert {k: v.n for k, v in a.violations.items()} == {k: v.n for k, v in b.violations.items()}


def test_unfair_cycles_are_not_livelocks():
    """tests/data/unfair-cycle.json has, at n = 4, cycles of rounds that only an unfair
    scheduler follows (a robot that always wants to move is never activated). Counting
    every cycle would call P3 violated; the fairness search must not."""
    table = load_table(DATA / "unfair-cycle.json")
    model = SsyncModel(table)
    graph = explore(model, model.initial_states(4))
    assert livelock_components(graph)
    assert "P3" not in run(table, max_robots=4).violations


def test_livelock_trace_is_a_fair_lasso():
    only_north = parse_view_key("100000")
    bad = PAPER._replace(moves=tuple(S if v == only_north else m for v, m in enumerate(PAPER.moves)))
    result = run(bad, max_robots=2)
    v = result.violations["P3"]
    assert v.kind == "livelock" and v.trace["loop_back_to"] is not None
    replay(v.trace)


def _without_timings(path):
    return without_timings(path.read_text())


def _trace_bytes(path):
    """A trace file's bytes; a trace document's with its timing field masked."""
    return without_timings(path.read_text()).encode() if path.suffix == ".json" else path.read_bytes()


def test_jobs_do_not_change_results(tmp_path):
    table = write_table(tmp_path, {"name": "b", "rules": {**paper_rules(), "001110": "stay"}})
    for jobs in ("1", "2"):
        main(["--max-robots", "5", "--algorithm", table, "--batch-size", "20", "--jobs", jobs,
              "--report-dir", str(tmp_path / jobs), "--quiet"])
    assert _without_timings(tmp_path / "1" / "summary.json") == _without_timings(tmp_path / "2" / "summary.json")
    for name in sorted(p.name for p in (tmp_path / "1" / "traces").iterdir()):
        assert _trace_bytes(tmp_path / "1" / "traces" / name) == _trace_bytes(tmp_path / "2" / "traces" / name)
    doc = json.loads((tmp_path / "1" / "summary.json").read_text())
    assert doc["per_n"][-1]["batches"] == 5 and doc["properties"]["L2"]["status"] == "violated"


def test_batching_keeps_verdicts():
    table = load_table(DATA / "unfair-cycle.json")
    for t in (PAPER, table):
        a = run(t, max_robots=5)
        b = run(t, max_robots=5, batch_size=7, jobs=2)
        assert {k: (v.n, len(v.trace["steps"])) for k, v in a.violations.items()} == \
            {k: (v.n, len(v.trace["steps"])) for k, v in b.violations.items()}
        assert [r["worst_epochs"] for r in a.per_n] == [r["worst_epochs"] for r in b.per_n]


def test_a_killed_run_resumes_from_its_checkpoint(tmp_path):
    import subprocess
    import sys
    import time
    ckpt, full, resumed = tmp_path / "ckpt", tmp_path / "full", tmp_path / "resumed"
    args = [sys.executable, "-m", "verifier", "--max-robots", "7", "--batch-size", "100", "--jobs", "1"]
    subprocess.run(args + ["--report-dir", str(full), "--quiet"], check=True, capture_output=True)
    proc = subprocess.Popen(args + ["--report-dir", str(resumed), "--checkpoint", str(ckpt), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and len(list(ckpt.glob("*-n7-b*.json"))) < 3:
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    saved = len(list(ckpt.glob("*-n7-b*.json")))
    assert 3 <= saved < 19, "kill the run while n = 7 is half done"
    done = subprocess.run(args + ["--report-dir", str(resumed), "--checkpoint", str(ckpt), "--quiet"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert _without_timings(full / "summary.json") == _without_timings(resumed / "summary.json")


def test_a_dask_cluster_gives_the_same_results(tmp_path):
    pytest.importorskip("distributed")
    table = write_table(tmp_path, {"name": "b", "rules": {**paper_rules(), "001110": "stay"}})
    for name, extra in (("jobs", ["--jobs", "1"]), ("cluster", ["--cluster", "local", "--jobs", "2"])):
        assert main(["--max-robots", "5", "--algorithm", table, "--batch-size", "20", *extra,
                     "--report-dir", str(tmp_path / name), "--quiet"]) == 1
    assert _without_timings(tmp_path / "jobs" / "summary.json") == \
        _without_timings(tmp_path / "cluster" / "summary.json")


def test_an_unreachable_cluster_is_an_input_error(capsys, tmp_path):
    pytest.importorskip("distributed")
    assert main(["--max-robots", "2", "--cluster", "tcp://127.0.0.1:9", "--report-dir", str(tmp_path)]) == 2
    assert "cannot connect" in capsys.readouterr().err


def test_the_auto_engine_is_python_for_small_runs_with_the_compiled_engines_reports(tmp_path):
    from verifier.checking.run import AUTO_PYTHON_UP_TO, resolve_engine
    assert resolve_engine("auto", AUTO_PYTHON_UP_TO) == "python"
    assert resolve_engine("auto", AUTO_PYTHON_UP_TO + 1) == "compiled"
    assert resolve_engine("auto", 2, cluster=object()) == "compiled"
    assert [resolve_engine(e, 2) for e in ("compiled", "python")] == ["compiled", "python"]
    table = write_table(tmp_path, {"name": "b", "rules": {**paper_rules(), "001110": "stay"}})
    for engine in ("auto", "compiled"):
        assert main(["--max-robots", str(AUTO_PYTHON_UP_TO), "--algorithm", table, "--engine", engine,
                     "--report-dir", str(tmp_path / engine), "--quiet"]) == 1
    assert _without_timings(tmp_path / "auto" / "summary.json") == _without_timings(tmp_path / "compiled" / "summary.json")
    names = sorted(p.name for p in (tmp_path / "auto" / "traces").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "compiled" / "traces").iterdir())
    for name in names:
        assert _trace_bytes(tmp_path / "auto" / "traces" / name) == _trace_bytes(tmp_path / "compiled" / "traces" / name)


@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_asking_for_p4_checks_p1_as_well(engine):
    # This mutant disconnects the swarm at n = 4 and still gathers: its worst-case witness
    # would pass through a disconnected configuration, which is no run the claims speak of.
    table = PAPER.with_move("110001", "S", mirror=False)
    result = run(table, max_robots=5, properties=("P4",), engine=engine)
    assert result.checked == ("P1", "P4")
    assert result.violations["P1"].n == 4 and "P1 fails at n = 4" in result.epochs_unavailable
    replay(result.violations["P1"].trace)
