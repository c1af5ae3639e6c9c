"""Start-up: what ``import verifier`` and ``verify --max-robots N`` load, the note
before the engine's kernels compile (printed only when numba compiles one), and how the
program leaves (its output written, exit handlers run, no interpreter teardown).

Each check runs in a fresh interpreter (what a process has imported is the point)."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from verifier.engine.jit import NOTE

ROOT = Path(__file__).parent.parent


def _python(code: str, *args: str) -> subprocess.CompletedProcess:
    """Run ``code`` (with ``sys.argv[1:] == args``) in a fresh interpreter on this checkout."""
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code), *args], capture_output=True,
                          text=True, check=True, env={**os.environ, "PYTHONPATH": str(ROOT)})


def test_import_verifier_is_light_and_every_public_name_resolves():
    out = _python("""
        import sys, verifier
        heavy = ('matplotlib', 'networkx', 'distributed', 'pysat', 'numpy', 'numba', 'scipy')
        print(sorted(m for m in heavy if m in sys.modules))
        missing = [name for name in verifier.__all__ if getattr(verifier, name, None) is None]
        print(missing, sorted(set(verifier.__all__) - set(dir(verifier))))
    """).stdout
    assert out == "[]\n[] []\n"


def test_public_verbs_are_functions_whatever_is_imported():
    # The modules once named like the verbs (verifier.check, ...) shadowed them when imported.
    out = _python("""
        import inspect, verifier
        import verifier.checking.run, verifier.studies.mutants, verifier.studies.impossibility, verifier.studies.synthesize
        verbs = ("check", "mutants", "impossibility", "synthesize", "prove")
        print([v for v in verbs if not inspect.isfunction(getattr(verifier, v))], verifier.check("paper", max_robots=1).status)
    """).stdout
    assert out == "[] holds\n"


def test_warm_check_prints_no_note_and_loads_no_other_subcommand(tmp_path):
    code = """
        import json, sys
        from verifier.cli import main
        main(['--max-robots', '2', '--report-dir', sys.argv[1], '--json'])
        unused = ('networkx', 'distributed', 'pysat', 'verifier.studies.state_graph', 'verifier.studies.synthesize',
                  'verifier.checking.cluster', 'verifier.engine.partition', 'verifier.cli.studies')
        print(json.dumps(sorted(m for m in unused if m in sys.modules)))
    """
    _python(code, str(tmp_path / "first"))  # compiles the kernels if the cache is cold
    warm = _python(code, str(tmp_path / "again"))
    summary, _, loaded = warm.stdout.rstrip("\n").rpartition("\n")
    assert json.loads(summary)["status"] == "holds" and json.loads(loaded) == []
    assert NOTE not in warm.stderr


_KERNELS = """
from {jit} import njit


@njit(cache=True)
def double(x):
    return 2 * x


@njit(cache=True)
def plus_one(x):
    return double(x) + 1
"""

#: Runs ``kernels.py`` (in the folder ``sys.argv[1]``) as a module of the engine package, or
#: outside it, with the engine's notice listening.
_RUN = """
import sys
import verifier.engine.jit
verifier.engine.__path__.append(sys.argv[1])
sys.path.append(sys.argv[1])
from {package}kernels import plus_one
print(plus_one(1), plus_one(2))
"""


def _run_kernels(folder: Path, package: str) -> tuple[subprocess.CompletedProcess, ...]:
    """Two processes calling two cached kernels, with an empty numba cache at first."""
    folder.mkdir()
    (folder / "kernels.py").write_text(_KERNELS.format(jit="verifier.engine.jit" if package else "numba"))
    env = {**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_CACHE_DIR": str(folder / "cache")}
    code = _RUN.format(package=package)
    return tuple(subprocess.run([sys.executable, "-c", code, str(folder)], capture_output=True, text=True,
                                check=True, env=env) for _ in range(2))


def test_note_once_before_compiling_an_engine_kernel_and_not_from_its_cache(tmp_path):
    cold, warm = _run_kernels(tmp_path / "engine", "verifier.engine.")
    assert cold.stdout == warm.stdout == "3 5\n"
    assert cold.stderr == NOTE + "\n"  # two kernels compiled, one note; no bar off a terminal
    assert warm.stderr == ""


def test_no_note_for_kernels_outside_the_engine(tmp_path):
    cold, warm = _run_kernels(tmp_path / "elsewhere", "")
    assert cold.stdout == "3 5\n" and cold.stderr == warm.stderr == ""


# ---------------------------------------------------------------- leaving the process

def _verify(*argv: str, code: str | None = None, close_stdout: bool = False) -> subprocess.CompletedProcess:
    """``python -m verifier ARGV`` (or ``code`` run as a script) with stdout a pipe, buffered
    as a user's is (``PYTHONUNBUFFERED`` unset): what is still in the buffer at the end is
    written only by the exit."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    env["PYTHONPATH"] = str(ROOT)
    cmd = [sys.executable, "-m", "verifier", *argv] if code is None else [sys.executable, "-c",
                                                                          textwrap.dedent(code), *argv]
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env) as child:
        if close_stdout:
            child.stdout.close()  # the reader left before anything was written
            out, err = b"", child.stderr.read()
        else:
            out, err = child.communicate()
        return subprocess.CompletedProcess(cmd, child.wait(), out.decode(), err.decode())


def test_the_program_writes_its_output_and_reports_before_it_leaves(tmp_path):
    done = _verify("--max-robots", "2", "--quiet", "--report-dir", str(tmp_path))
    assert done.returncode == 0 and done.stdout.startswith("Result: holds.") and done.stdout.count("\n") == 1
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["summary_line"] + "\n" == done.stdout
    assert (tmp_path / "epochs.png").read_bytes()[:4] == b"\x89PNG"
    assert _verify("--max-robots", "0").returncode == 2


def test_a_reader_that_left_is_not_an_error(tmp_path):
    done = _verify("--max-robots", "2", "--report-dir", str(tmp_path), close_stdout=True)
    assert (done.returncode, done.stderr) == (0, "")


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full (Linux)")
def test_output_that_cannot_be_written_is_reported_as_the_interpreter_does(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "verifier", "--max-robots", "1", "--quiet", "--report-dir",
                               str(tmp_path)], stdout=full, stderr=subprocess.PIPE, text=True,
                              env={**env, "PYTHONPATH": str(ROOT)})
    assert done.returncode == 120 and "Traceback" not in done.stderr
    assert "No space left on device" in done.stderr


def test_exit_handlers_run_and_other_threads_are_waited_for():
    code = """
        import atexit, sys, threading
        atexit.register(print, "exit handler")
        if sys.argv[1] == "thread":
            # Done once the main thread has finished (not after a fixed sleep, which a busy
            # machine's slow start outlasts): what is left is for the exit to wait for.
            threading.Thread(target=lambda: (threading.main_thread().join(), print("thread done"))).start()
        sys.argv[1:] = ["--version"]
        from verifier.cli import entry
        entry()
        print("not reached")
    """
    alone, thread = (_verify(which, code=code) for which in ("alone", "thread"))
    version = _python("import verifier.traces.provenance as p; print(p.tool_version())").stdout
    assert (alone.returncode, alone.stdout) == (0, f"verify {version}exit handler\n")
    assert (thread.returncode, thread.stdout) == (0, f"verify {version}thread done\nexit handler\n")


def test_a_rerun_of_the_same_check_does_not_import_matplotlib(tmp_path):
    code = """
        import json, sys
        from verifier.cli import main
        main(['--max-robots', '3', '--report-dir', sys.argv[1], '--quiet'])
        print(json.dumps('matplotlib' in sys.modules))
    """
    env_cache = {"VERIFIER_CACHE_DIR": str(tmp_path / "cache")}
    first, again = (subprocess.run([sys.executable, "-c", textwrap.dedent(code), str(tmp_path / d)],
                                   capture_output=True, text=True, check=True,
                                   env={**os.environ, "PYTHONPATH": str(ROOT), **env_cache})
                    for d in ("first", "again"))
    assert first.stdout.endswith("true\n") and again.stdout.endswith("false\n")
    for name in ("epochs.png", "epochs.svg", "epochs-distribution.png", "epochs-distribution.svg"):
        assert (tmp_path / "first" / name).read_bytes() == (tmp_path / "again" / name).read_bytes()
