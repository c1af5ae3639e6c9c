"""SIGTERM (a batch system's walltime) and SIGHUP (a closed terminal) stop ``verify`` as Ctrl-C
does: the run ends incomplete, writes its report and exits 3, its worker processes leave
quietly, and the same command run again resumes from its checkpoint to the result of a run
never interrupted (issue #27)."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import verifier
from verifier.cli import main

ROOT = Path(__file__).resolve().parent.parent

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGHUP") or not hasattr(os, "killpg"),
                                reason="POSIX signals and process groups")

#: Several seconds of work in 38 batches at n = 7, in two worker processes of the python engine.
ARGS = ["--max-robots", "7", "--engine", "python", "--batch-size", "50", "--jobs", "2", "--quiet"]

#: Bounds on waits that normally take a second or two (the machine may be busy).
PATIENCE = 300


def _python(*argv, **popen):
    """``python ARGV`` importing this checkout's ``verifier``, its output captured."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    return subprocess.Popen([sys.executable, *argv], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, **popen)


def _verify(*argv, **popen):
    return _python("-m", "verifier", *argv, **popen)


def _wait_for(condition, what: str):
    deadline = time.monotonic() + PATIENCE
    while not condition():
        assert time.monotonic() < deadline, f"gave up waiting: {what}"
        time.sleep(0.05)


def _group_gone(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return True
    return False


def _verdicts(doc: dict) -> dict:
    """What a run found, without its timings."""
    return {"status": doc["status"],
            "properties": {pid: (p["status"], p["first_violation_n"]) for pid, p in doc["properties"].items()},
            "per_n": [{k: v for k, v in row.items() if k != "seconds"} for row in doc["per_n"]]}


@pytest.fixture(scope="module")
def uninterrupted():
    # The compiled engine, which writes what the python engine does (tests/test_engines.py),
    # the same batches included, in a fifth of the time.
    return _verdicts(verifier.check("paper", max_robots=7, engine="compiled", batch_size=50, jobs=1).to_json())


@pytest.mark.parametrize("signum, to_group", [(signal.SIGTERM, True), (signal.SIGHUP, False)],
                         ids=["SIGTERM to the process group", "SIGHUP to the parent"])
def test_a_signalled_run_reports_incomplete_and_resumes(signum, to_group, tmp_path, uninterrupted):
    checkpoint, reports = tmp_path / "checkpoint", tmp_path / "reports"
    argv = [*ARGS, "--checkpoint", str(checkpoint), "--report-dir", str(reports)]
    # A session of its own: the signal reaches the run and its workers, not pytest.
    proc = _verify(*argv, start_new_session=True)
    try:
        # Working: n = 7 has begun (some of its batches are saved), and most of it remains.
        _wait_for(lambda: len(list(checkpoint.glob("*-n7-b*.json"))) >= 2 or proc.poll() is not None,
                  "two batches of n = 7 saved")
        assert proc.poll() is None, "the run ended before it was signalled"
        (os.killpg if to_group else os.kill)(proc.pid, signum)
        out, err = proc.communicate(timeout=PATIENCE)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 3, err
    assert "Traceback" not in err
    name = signal.Signals(signum).name
    doc = json.loads((reports / "summary.json").read_text())
    assert doc["status"] == "incomplete" and doc["incomplete_reason"] == f"interrupted by {name} at n = 7"
    assert out.startswith(f"Result: incomplete. interrupted by {name} at n = 7;")
    # The workers left with the parent: nothing of the run remains.
    _wait_for(lambda: _group_gone(proc.pid), "the run's processes gone")
    saved = len(list(checkpoint.glob("*-n7-b*.json")))
    assert 2 <= saved < 38
    again = _verify(*argv)
    out, err = again.communicate(timeout=PATIENCE)
    assert again.returncode == 0, err
    assert _verdicts(json.loads((reports / "summary.json").read_text())) == uninterrupted


#: A parent whose workers check batches that never end: batch 0 returns at once, and the
#: parent is interrupted as it records it.
STUCK_WORKERS = """
import multiprocessing, sys, time, types
from verifier.checking import batches

def endless(spec, n, initial, *rest):
    while initial != [0]:
        time.sleep(0.01)
    return batches.BatchResult(1, 1, 0, {}, None)

def interrupt(n, done, total):
    raise KeyboardInterrupt

batches.check_batch = endless
try:
    batches.run_batches(types.SimpleNamespace(engine="python"), 3, [[0], [1], [2], [3]], frozenset(), True,
                        2, None, interrupt)
except KeyboardInterrupt:
    print("stopped; workers left:", len(multiprocessing.active_children()))
"""


def test_an_interrupted_parent_stops_its_workers_and_does_not_wait_for_them():
    """Without stopping them, the pool would wait for the workers' batches (here: forever)."""
    proc = _python("-c", STUCK_WORKERS, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=PATIENCE)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert (proc.returncode, out, err) == (0, "stopped; workers left: 0\n", "")


def test_main_restores_the_signal_handlers(tmp_path):
    before = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGHUP)}
    assert main(["--max-robots", "1", "--report-dir", str(tmp_path / "r"), "--quiet"]) == 0
    assert {s: signal.getsignal(s) for s in before} == before
