"""Start-up of ``verify``: the whole process ``python -m verifier --max-robots 1 --report-dir
<tmp>`` (interpreter, imports, loading the cached kernels, the check, the report folder),
timed from outside.

- warm: the numba cache of the tree in place and the result cache (``VERIFIER_CACHE_DIR``,
  a folder of this run; a tree without :mod:`verifier.cache` ignores it) filled by one run
  not counted first: ``--runs`` runs, the median;
- warm, new check: the numba cache warm, the result cache empty (a new folder each run):
  the first check of a table, or after the code changed;
- warm, ``--engine compiled``: as warm, forcing the compiled engine (``verify``'s default,
  ``auto``, checks up to 5 robots on the python engine, which does not import numba; a tree
  from before ``auto`` runs the compiled engine in both rows);
- cold: the first run with an empty numba cache (``NUMBA_CACHE_DIR`` pointing at a new
  temporary folder, which numba then uses instead of the tree's ``__pycache__``) and an
  empty result cache, then the second run with those caches (``--cold-runs`` times each,
  the median);
- the load of the machine: ``python -c pass`` and ``python -c "import numba"`` timed
  between the warm runs (``--runs`` times each), so that figures taken on a busy machine
  can be compared with these.

With ``--against DIR`` (a clean checkout of another commit, e.g. ``git worktree add
/tmp/prev c44b828``) each figure is measured for both trees in the same run, their runs
taken in turn (A B A B ...), and the ratio is this tree's over DIR's, pair by pair (the
median of the ratios), so a machine that speeds up or slows down during the run moves
both alike. Wall seconds and CPU seconds (user + system of the child) are both given;
on a shared machine CPU seconds vary less. The children run with Python's defaults
(``PYTHONDONTWRITEBYTECODE`` unset: modules' bytecode cached as on a user's machine;
``PYTHONUNBUFFERED`` unset).

Run: ``python bench/startup.py [--against DIR] [--runs 9] [--cold-runs 1]``.
Nothing here is asserted.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
TREE = os.path.dirname(HERE)


def _child(cmd: list[str], env: dict[str, str], cwd: str) -> tuple[float, float]:
    """Wall and CPU seconds (user + system) of one child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, env=env, cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _env(tree: str) -> dict[str, str]:
    env = dict(os.environ, PYTHONPATH=tree)
    # Python's defaults: bytecode cached as a user's would be, numba's cache in the tree.
    for name in ("PYTHONDONTWRITEBYTECODE", "PYTHONUNBUFFERED", "NUMBA_CACHE_DIR", "VERIFIER_CACHE_DIR"):
        env.pop(name, None)
    return env


def whole_process(tree: str, report_dir: str, results: str, cache_dir: str | None = None,
                  options: tuple[str, ...] = ()) -> tuple[float, float]:
    """Wall and CPU seconds of one ``verify --max-robots 1 [options]`` of ``tree`` as a child
    process, with the result cache ``results`` (and the numba cache ``cache_dir``, else the tree's)."""
    env = dict(_env(tree), VERIFIER_CACHE_DIR=results)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    cmd = [sys.executable, "-m", "verifier", "--max-robots", "1", "--report-dir", report_dir, *options]
    return _child(cmd, env, tree)


#: The load references: a bare interpreter, and one that imports numba.
REFERENCES = {"python -c pass": "pass", 'python -c "import numba"': "import numba"}


COMPILED_ENGINE = ("--engine", "compiled")


def warm(trees: list[str], runs: int, scratch: str) -> tuple[list, list, list, dict[str, list]]:
    """``runs`` warm timings of each tree, in turn, after one run each that is not counted:
    with the result cache that run filled, with an empty one, and on the compiled engine; and
    of the load references."""
    dirs = [os.path.join(scratch, f"warm-{i}") for i in range(len(trees))]
    results = [os.path.join(scratch, f"results-{i}") for i in range(len(trees))]
    for tree, d, r in zip(trees, dirs, results):
        whole_process(tree, d, r)
        whole_process(tree, d, r, options=COMPILED_ENGINE)
    timings, new, compiled = [[] for _ in trees], [[] for _ in trees], [[] for _ in trees]
    references = {label: [] for label in REFERENCES}
    for run in range(runs):
        for i, (tree, d, r) in enumerate(zip(trees, dirs, results)):
            timings[i].append(whole_process(tree, d, r))
            new[i].append(whole_process(tree, d, os.path.join(scratch, f"new-{i}-{run}")))
            compiled[i].append(whole_process(tree, d, r, options=COMPILED_ENGINE))
        for label, code in REFERENCES.items():
            references[label].append(_child([sys.executable, "-c", code], _env(TREE), scratch))
    return timings, new, compiled, references


def cold(trees: list[str], runs: int, scratch: str) -> list[list[tuple[tuple[float, float], tuple[float, float]]]]:
    """``runs`` times for each tree, in turn: the first run on an empty numba cache and an
    empty result cache, then the second on the caches the first wrote."""
    timings = [[] for _ in trees]
    for r in range(runs):
        for i, (tree, out) in enumerate(zip(trees, timings)):
            cache = tempfile.mkdtemp(prefix=f"numba-{i}-{r}-", dir=scratch)
            report = os.path.join(scratch, f"cold-{i}-{r}")
            results = os.path.join(scratch, f"cold-results-{i}-{r}")
            first = whole_process(tree, report, results, cache)
            out.append((first, whole_process(tree, report, results, cache)))
    return timings


def _median(values) -> float:
    return statistics.median(values)


def _row(label: str, timings: list[list[tuple[float, float]]]) -> str:
    cells = [label]
    for t in timings:
        cells += [f"{_median(w for w, _ in t):.2f}", f"{_median(c for _, c in t):.2f}"]
    if len(timings) == 2:
        a, b = timings
        cells += [f"{_median(x[0] / y[0] for x, y in zip(a, b)):.2f}",
                  f"{_median(x[1] / y[1] for x, y in zip(a, b)):.2f}"]
    return "| " + " | ".join(cells) + " |"


def _git_head(tree: str) -> str:
    done = subprocess.run(["git", "-C", tree, "describe", "--always", "--dirty"], capture_output=True, text=True,
                          check=False)  # not a git checkout: named by its folder
    return done.stdout.strip() or os.path.basename(os.path.abspath(tree))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--against", metavar="DIR", help="a checkout of another commit, timed alongside")
    p.add_argument("--runs", type=int, default=9, help="warm runs of each tree (default 9)")
    p.add_argument("--cold-runs", type=int, default=1, help="cold runs of each tree (default 1)")
    args = p.parse_args()
    trees = [TREE] + ([os.path.abspath(args.against)] if args.against else [])
    names = [_git_head(t) for t in trees]
    with tempfile.TemporaryDirectory(prefix="verify-startup-") as scratch:
        warm_t, new_t, compiled_t, references = warm(trees, args.runs, scratch)
        cold_t = cold(trees, args.cold_runs, scratch)
    header = ["what"] + [f"{n} {kind}" for n in names for kind in ("wall s", "cpu s")]
    if len(trees) == 2:
        header += [f"{names[0]}/{names[1]} wall", f"{names[0]}/{names[1]} cpu"]
    print(f"`python bench/startup.py{' --against ' + names[1] if len(trees) == 2 else ''} --runs {args.runs} "
          f"--cold-runs {args.cold_runs}`: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}; `verify --max-robots 1 --report-dir <tmp>` as a whole process, "
          f"medians; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} at the end")
    print()
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    print(_row(f"warm ({args.runs} runs)", warm_t))
    print(_row(f"warm, new check: empty result cache ({args.runs})", new_t))
    print(_row(f"warm, `--engine compiled` ({args.runs})", compiled_t))
    print(_row(f"cold: first run, empty numba cache ({args.cold_runs})", [[c[0] for c in t] for t in cold_t]))
    print(_row(f"cold: second run ({args.cold_runs})", [[c[1] for c in t] for t in cold_t]))
    for label, t in references.items():
        print(f"| load reference: `{label}` ({args.runs}) | {_median(w for w, _ in t):.2f} | "
              f"{_median(c for _, c in t):.2f} |")


if __name__ == "__main__":
    main()
