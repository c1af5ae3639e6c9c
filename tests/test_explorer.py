"""verify explore (issue #23): the JSON answers of verifier/studies/explorer.py against the models
themselves, and a real server on an ephemeral port (the page itself: tests/test_browser.py)."""

import json
import re
import shutil
import subprocess
import sys
import threading
import urllib.error
import urllib.request
from urllib.parse import quote

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from verifier.checking.batches import MODELS
from verifier.cli import main
from verifier.cli.explore import draw_graph, serve
from verifier.errors import InputError
from verifier.studies.explorer import (
    Explorer,
    analysis_json,
    canonical_key,
    graph_json,
    key_of,
    parse_key,
    respond,
    state_json,
    step_json,
)
from verifier.studies.state_graph import state_graph, summary_lines
from verifier.traces.document import load_trace
from verifier.world.rules import paper_table

PAPER = paper_table()
SQUARE = "0,0;0,2;1,1;1,3"
FUZZ_EXPLORER = Explorer(PAPER)


def model(scheduler="ssync", agreement="one-axis", table=PAPER):
    return MODELS[scheduler](table, agreement)


@pytest.fixture(scope="module")
def async_trace(tmp_path_factory):
    """Algorithm 1 violates L5 under ASYNC at n = 4 (as tests/test_browser.py's report)."""
    directory = tmp_path_factory.mktemp("report")
    assert main(["--max-robots", "4", "--scheduler", "async", "--report-dir", str(directory), "--quiet"]) == 1
    return directory / "traces" / "L5-n4.json"


def test_a_key_is_read_back_as_written_and_the_canonical_key_forgets_translation():
    m = model()
    groups = parse_key(m, "1,1;0,0*2")
    assert key_of(m, groups) == "1,1;0,0*2"
    assert canonical_key(m, groups) == canonical_key(m, parse_key(m, "5,3;4,2;4,2"))
    am = model("async")
    assert key_of(am, parse_key(am, "0,0;0,2!S")) == "0,2!S;0,0"
    # Frames are part of a key only when the table is not frame-invariant (as in the model).
    fm = model(agreement="direction-only")
    assert fm.frames_explicit and not m.frames_explicit
    assert key_of(fm, parse_key(fm, "0,0@f;0,2")) == "0,2@i;0,0@f"
    assert key_of(m, parse_key(m, "0,0@m")) == "0,0"
    with pytest.raises(InputError, match="not one of agreement two-axis"):
        parse_key(model(agreement="two-axis"), "0,0@m")


@pytest.mark.parametrize("key, message", [
    ("", "empty"), ("0,1", "c + h is odd"), ("0,0*0", "at least one robot"), ("0;0", "is not C,H"),
    ("0,0@x", "unknown frame"), ("0,0!S", "only under ASYNC"), ("0,0*20;2,0*20", "more than 31 robots"),
    ("900,0", "beyond"), ("0,0,2", "is not C,H"),
])
def test_a_malformed_key_is_one_line_naming_what_is_wrong(key, message):
    with pytest.raises(InputError, match=re.escape(message)) as caught:
        parse_key(model(), key)
    assert "\n" not in str(caught.value)


@pytest.mark.parametrize("scheduler", ["ssync", "fsync", "async"])
def test_the_successors_are_the_models(scheduler):
    m = model(scheduler)
    groups = parse_key(m, SQUARE if scheduler != "async" else "0,0;0,2!SE;1,1;1,3")
    answer = state_json(m, groups)
    listed = sorted(s["canonical"] for s in answer["successors"])
    expected = sorted(key_of(m, sorted(nxt, key=lambda g: (-g[1], g[0], g[2]))) for _, nxt in m.successors(m.canonical(groups)[0]))
    assert listed == expected and listed
    # Each listed step, taken, lands where the list says.
    for s in answer["successors"]:
        assert step_json(m, groups, s["act"])["state"]["canonical"] == s["canonical"]


def test_a_chosen_subset_moves_only_those_robots_and_flags_the_step():
    m = model()
    groups = parse_key(m, SQUARE)
    robots = {(r["c"], r["h"]): r for r in state_json(m, groups)["robots"]}
    assert robots[(1, 3)]["move"] == "S" and robots[(0, 2)]["move"] == "SE" and robots[(0, 0)]["move"] == "stay"
    top = robots[(1, 3)]["group"]
    step = step_json(m, groups, f"{top}:1", start=groups)
    assert step["state"]["key"] == "0,2;1,1*2;0,0" and step["label"] == "(1,3) S" and not step["stutter"]
    assert {f["property"] for f in step["flags"]} == {"P1", "P1e", "L4", "L5", "P2"}
    assert not any(f["violated"] for f in step["flags"])
    # Robots whose move is stay change nothing: a stutter.
    still = step_json(m, groups, f"{robots[(0, 0)]['group']}:1")
    assert still["stutter"] and still["state"]["key"] == key_of(m, groups)


def test_a_step_that_breaks_a_lemma_is_flagged():
    # The width of a vertical line of two grows when, as under this table, its top robot
    # moves SE (it stays a neighbour of the other, so P1 holds).
    table = PAPER.with_move("000100", "SE", mirror=False)
    m = model(table=table)
    groups = parse_key(m, "0,0;0,2")
    top = next(r["group"] for r in state_json(m, groups)["robots"] if r["h"] == 2)
    flags = {f["property"]: f["violated"] for f in step_json(m, groups, f"{top}:1", start=groups)["flags"]}
    assert flags["L5"] and flags["P2"] and not flags["P1"]


@pytest.mark.parametrize("act, message", [
    ("", "empty"), ("9:1", "group 9 does not exist"), ("0:5", "not 5 to activate"), ("0:1,0:1", "named twice"),
    ("x", "is not G:K"),
])
def test_a_malformed_step_is_refused(act, message):
    m = model()
    with pytest.raises(InputError, match=message):
        step_json(m, parse_key(m, SQUARE), act)


def test_fsync_and_async_steps_are_their_schedulers():
    with pytest.raises(InputError, match="FSYNC activates every robot"):
        step_json(model("fsync"), parse_key(model("fsync"), SQUARE), "0:1")
    am = model("async")
    with pytest.raises(InputError, match="no recorded move"):
        step_json(am, parse_key(am, SQUARE), "move:0")
    looked = step_json(am, parse_key(am, "0,0;0,2"), "look:0")
    assert looked["state"]["key"] == "0,2!S;0,0"
    assert step_json(am, parse_key(am, looked["state"]["key"]), "move:0")["state"]["gathered"]


def test_the_analysis_agrees_with_verify_graph():
    m = model()
    analysis = analysis_json(m, parse_key(m, SQUARE), max_states=2000)
    sg = state_graph(PAPER, [(0, 0), (0, 2), (1, 1), (1, 3)])
    assert analysis["complete"] and analysis["states"] == sg.digraph.graph["states"]
    assert analysis["worst"]["epochs"] == sg.worst.epochs
    assert set(analysis["status"].values()) == {"holds"}
    witness = analysis["worst"]["trace"]["schedules"][0]["states"]
    assert m.gathered(parse_key(m, witness[-1]["key"])) and witness[-1]["epoch"] == sg.worst.epochs
    small = analysis_json(m, parse_key(m, SQUARE), max_states=3)
    assert not small["complete"] and "more than 3 states" in small["note"]


@pytest.mark.parametrize("scheduler", ["ssync", "async"])
def test_the_graph_is_verify_graphs_with_the_canonical_key_of_every_state(scheduler):
    m = model(scheduler)
    answer = graph_json(m, parse_key(m, SQUARE), max_states=2000)
    sg = state_graph(PAPER, [(0, 0), (0, 2), (1, 1), (1, 3)], scheduler)
    assert answer["states"] == len(answer["nodes"]) == sg.digraph.graph["states"]
    assert answer["transitions"] == sg.digraph.graph["transitions"]
    assert [n["id"] for n in answer["nodes"]] == list(sg.digraph.nodes)
    # Each node's key is the canonical key of its state: the page's URL for it.
    keys = [n["key"] for n in answer["nodes"]]
    assert keys == [canonical_key(m, s) for s in sg.explored.states] and len(set(keys)) == len(keys)
    assert all(canonical_key(m, parse_key(m, k)) == k for k in keys)
    assert answer["nodes"][0]["initial"] and keys[0] == canonical_key(m, parse_key(m, SQUARE))
    assert answer["svg"] is None  # no drawer given: the server gives one
    with pytest.raises(InputError, match="more than 3 states are reachable"):
        graph_json(m, parse_key(m, SQUARE), max_states=3)


def test_the_graph_of_one_start_does_not_claim_every_frame_assignment():
    # Under direction-only the frames matter: the explorer explores its state's frames only.
    m = model(agreement="direction-only")
    summary = " ".join(graph_json(m, parse_key(m, "0,0;0,2;1,1"), max_states=2000)["summary"])
    assert "the start's frames as given" in summary and "every frame assignment" not in summary
    whole = state_graph(PAPER, [(0, 0), (0, 2), (1, 1)], agreement="direction-only")
    assert "every frame assignment" in " ".join(summary_lines(whole))


def test_the_analysis_finds_a_deadlock():
    table = PAPER.with_move("000100", "stay", mirror=False)  # the top robot of a line of two never moves
    m = model(table=table)
    analysis = analysis_json(m, parse_key(m, "0,0;0,2"), max_states=100)
    assert analysis["status"]["P3"] == "violated: deadlock"
    assert analysis["worst"]["note"].startswith("no worst case")


def test_the_analysis_of_a_state_with_a_recorded_move_says_why_it_has_no_witness():
    # The witness search counts ASYNC epochs from idle robots: it used to fail an assertion here.
    table = PAPER.with_move("110001", "N", mirror=False)
    m = model("async", table=table)
    analysis = analysis_json(m, parse_key(m, "0,0;-1,1;0,2!S;-1,3"), max_states=2000)
    assert "recorded move" in analysis["worst"]["note"] and "trace" not in analysis["worst"]


def test_a_trace_is_stepped_through_to_its_violation(async_trace):
    doc = load_trace(async_trace)
    explorer = Explorer(PAPER, trace=doc)
    trace = explorer.trace
    assert (trace["property"], trace["scheduler"], trace["table"]) == ("L5", "async", 0)
    states = trace["schedules"][0]["states"]
    assert len(states) == len(doc["steps"]) + 1
    am = model("async")
    last = doc["steps"][-1]["configuration"]
    expected = ";".join(sorted(f"{g['vertex'][0]},{g['vertex'][1]}" + (f"*{g['count']}" if g["count"] > 1 else "")
                               + (f"!{g['pending']}" if g["pending"] else "") for g in last))
    assert ";".join(sorted(states[-1]["key"].split(";"))) == expected
    assert [f["kind"] for f in states[-1]["flags"] if f["violated"]] == ["width-increase"]
    assert not any(f["violated"] for s in states[:-1] for f in s["flags"])
    assert states[-1]["act"].startswith("move:")
    assert parse_key(am, states[-1]["key"])


def test_a_trace_whose_step_does_not_follow_is_refused(async_trace):
    doc = load_trace(async_trace)
    doc["steps"][0]["configuration"][0]["vertex"][0] += 2
    with pytest.raises(InputError, match="step 1"):
        Explorer(PAPER).open_trace(doc, "bad.json")


# ---------------------------------------------------------------- a real server

@pytest.fixture(scope="module")
def server(async_trace):
    explorer = Explorer(PAPER, start=SQUARE, trace=load_trace(async_trace))
    srv = serve(explorer, 0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{srv.server_address[1]}"
    srv.shutdown()
    srv.server_close()


def get(url: str, data: bytes | None = None) -> tuple[int, bytes, str]:
    try:
        with urllib.request.urlopen(urllib.request.Request(url, data=data), timeout=30) as r:
            return r.status, r.read(), r.headers["Content-Type"]
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read(), exc.headers["Content-Type"]


def test_the_server_listens_on_loopback_only(server):
    assert server.startswith("http://127.0.0.1:")


@pytest.mark.parametrize("host", ["evil.example", "evil.example:{port}", "127.0.0.1.evil.example:{port}",
                                  "127.0.0.1:1", ""])
def test_the_server_refuses_a_host_that_is_not_loopback(server, host):
    # DNS rebinding: another site's page reaches 127.0.0.1 under its own name.
    port = server.rsplit(":", 1)[1]
    request = urllib.request.Request(server + "/api/state?k=0,0", headers={"Host": host.format(port=port)})
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(request, timeout=30)
    assert refused.value.code == 403 and b"only 127.0.0.1 and localhost" in refused.value.read()
    for name in (f"127.0.0.1:{port}", f"localhost:{port}"):
        ok = urllib.request.Request(server + "/", headers={"Host": name})
        with urllib.request.urlopen(ok, timeout=30) as answer:
            assert answer.status == 200


def test_the_server_serves_the_page(server):
    status, body, kind = get(server + "/")
    assert status == 200 and kind.startswith("text/html") and b'src="explorer.js"' in body
    for name in ("explorer.js", "explorer.css"):
        assert get(f"{server}/{name}")[0] == 200
    # Nothing but the page's files: no path reaches the file system.
    assert get(server + "/../pyproject.toml")[0] == 404
    assert get(server + "/explorer_static/index.html")[0] == 404


def test_the_server_answers_a_state_and_its_steps(server):
    status, body, kind = get(f"{server}/api/state?k={quote(SQUARE)}")
    assert status == 200 and kind == "application/json"
    answer = json.loads(body)
    assert answer["n"] == 4 and len(answer["successors"]) == 3
    first = answer["successors"][0]
    status, body, _ = get(f"{server}/api/step?k={quote(SQUARE)}&act={quote(first['act'])}")
    assert status == 200 and json.loads(body)["state"]["canonical"] == first["canonical"]
    status, body, _ = get(f"{server}/api/analysis?k={quote(SQUARE)}")
    assert status == 200 and json.loads(body)["worst"]["epochs"] == 2


@pytest.mark.parametrize("request_path, message", [
    ("/api/state?k=0,1", "c + h is odd"),
    ("/api/state", "k: missing"),
    ("/api/state?k=0,0&k=0,2", "given 2 times"),
    ("/api/state?k=0,0&s=nope", "unknown scheduler"),
    ("/api/state?k=0,0&a=nope", "unknown agreement"),
    ("/api/state?k=0,0&t=7", "no rule table 7"),
    ("/api/state?k=0,0&t=-1", "not a table number"),
    ("/api/step?k=0,0;0,2&act=3:1", "group 3 does not exist"),
    ("/api/step?k=0,0;0,2", "act: missing"),
    ("/api/state?k=%ff", "is not C,H"),
    ("/api/graph?k=0,1", "c + h is odd"),
    ("/api/graph", "k: missing"),
    ("/api/graph?k=0,0;0,2!S&s=async", "the start has a recorded move"),
])
def test_the_server_refuses_bad_input_with_one_line(server, request_path, message):
    status, body, kind = get(server + request_path)
    assert status == 400 and kind == "application/json"
    error = json.loads(body)["error"]
    assert message in error and "\n" not in error and "Traceback" not in error


def test_the_server_draws_the_state_graph_with_a_key_on_every_node(server):
    status, body, kind = get(f"{server}/api/graph?k={quote(SQUARE)}")
    assert status == 200 and kind == "application/json"
    answer = json.loads(body)
    assert answer["states"] == 9 and answer["layout"] in ("dot", "levels")
    drawn = re.findall(r'<g data-node="(s[0-9]+)" data-key="([^"]*)">', answer["svg"])
    assert drawn == [(n["id"], n["key"]) for n in answer["nodes"]]
    # Every key opens its state, canonical as it is.
    for node in answer["nodes"]:
        status, body, _ = get(f"{server}/api/state?k={quote(node['key'])}")
        assert status == 200 and json.loads(body)["canonical"] == node["key"]


def test_the_server_refuses_a_graph_above_max_states_with_one_line():
    srv = serve(Explorer(PAPER, max_states=5), 0)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    try:
        status, body, kind = get(f"http://127.0.0.1:{srv.server_address[1]}/api/graph?k={quote(SQUARE)}")
    finally:
        srv.shutdown()
        srv.server_close()
    assert status == 400 and kind == "application/json"
    assert json.loads(body) == {"error": "graph: more than 5 states are reachable from the start "
                                         "(verify explore --max-states raises the cap)"}


def test_draw_graph_lays_out_with_dot_when_installed():
    m = model()
    answer = graph_json(m, parse_key(m, SQUARE), 2000, draw_graph)
    assert answer["layout"] == ("dot" if shutil.which("dot") else "levels")
    assert answer["svg"].startswith("<svg") and answer["svg"].count("data-key=") == 9


def test_the_server_refuses_a_bad_trace_and_opens_a_good_one(server, async_trace):
    for body, message in [(b"{", "not valid JSON"), (b"[]", "not a verifier-trace/1 trace"),
                          (b'{"format": "verifier-trace/1"}', "trace"), (b"\xff", "not UTF-8")]:
        status, answer, _ = get(server + "/api/trace", data=body)
        assert status == 400 and message in json.loads(answer)["error"], body
    status, answer, _ = get(server + "/api/trace", data=async_trace.read_bytes())
    assert status == 200 and json.loads(answer)["property"] == "L5"
    status, answer, _ = get(server + "/api/trace")
    assert status == 200 and json.loads(answer)["property"] == "L5"


def test_the_server_has_no_other_endpoints(server):
    assert get(server + "/api/nope")[0] == 404
    assert get(server + "/api/state?k=0,0", data=b"x")[0] == 405


def test_verify_explore_refuses_bad_options(capsys):
    assert main(["explore", "--config", "0,0;4,0"]) == 2
    assert "not connected" in capsys.readouterr().err
    assert main(["explore", "--port", "70000"]) == 2
    assert main(["explore", "--config", "0,0", "--trace", "x.json"]) == 2


def test_verify_explore_serves_its_start_and_its_trace(async_trace):
    for options, check in [(["--config", "0,0;1,1"], lambda s: s["start"] == "1,1;0,0" and not s["trace"]),
                           (["--trace", str(async_trace), "--scheduler", "async"],
                            lambda s: s["trace"] and s["scheduler"] == "async")]:
        proc = subprocess.Popen([sys.executable, "-m", "verifier", "explore", "--port", "0", *options],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            line = proc.stdout.readline()
            assert line.startswith("verify explore: serving http://127.0.0.1:"), proc.stderr.read()
            url = line.split()[3]
            status, body, _ = get(url + "api/settings")
            assert status == 200 and check(json.loads(body))
        finally:
            proc.terminate()
        # SIGTERM stops it as Ctrl-C does: a clean exit.
        assert proc.wait(timeout=30) == 0


@settings(max_examples=300, deadline=None)
@given(key=st.text(alphabet="0123456789,;*@!-NESWimfrx ", max_size=40),
       act=st.text(alphabet="0123456789:,lookmvealx", max_size=12),
       scheduler=st.sampled_from(["ssync", "fsync", "async"]))
def test_any_key_and_step_is_an_answer_or_a_400(key, act, scheduler):
    status, doc = respond(FUZZ_EXPLORER, "GET", "/api/step", f"s={scheduler}&k={quote(key)}&act={quote(act)}")
    assert status in (200, 400)
    if status == 400:
        assert "\n" not in doc["error"]


@settings(max_examples=100, deadline=None)
@given(data=st.data())
def test_a_mutated_trace_is_a_trace_or_a_400(async_trace, data):
    doc = json.loads(async_trace.read_text())
    step = data.draw(st.integers(0, len(doc["steps"]) - 1))
    field = data.draw(st.sampled_from(sorted(doc["steps"][step])))
    value = data.draw(st.sampled_from(["x", 0, 1, -1, 2 ** 70, None, [], {}, [[0, 0]]]))
    assume(doc["steps"][step][field] != value)
    doc["steps"][step][field] = value
    status, answer = respond(Explorer(PAPER), "POST", "/api/trace", "", json.dumps(doc).encode())
    assert status == 400 and "\n" not in answer["error"]
