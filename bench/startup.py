"""Start-up of ``verify``: the whole process ``python -m verifier --max-robots 1 --report-dir
<tmp>`` (interpreter, imports, loading the cached kernels, the check, the report folder),
timed from outside.

- warm: the numba cache of the tree in place (one run not counted first, to fill it),
  ``--runs`` runs, the median;
- cold: the first run with an empty numba cache (``NUMBA_CACHE_DIR`` pointing at a new
  temporary folder, which numba then uses instead of the tree's ``__pycache__``), then
  the second run with that cache (``--cold-runs`` times each, the median).

With ``--against DIR`` (a clean checkout of another commit, e.g. ``git worktree add
/tmp/prev c44b828``) each figure is measured for both trees in the same run, their runs
taken in turn (A B A B ...), and the ratio is this tree's over DIR's, pair by pair (the
median of the ratios), so a machine that speeds up or slows down during the run moves
both alike. Wall seconds and CPU seconds (user + system of the child) are both given;
on a shared machine CPU seconds vary less. The children run with Python's defaults
(``PYTHONDONTWRITEBYTECODE`` unset: modules' bytecode cached as on a user's machine).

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


def whole_process(tree: str, report_dir: str, cache_dir: str | None = None) -> tuple[float, float]:
    """Wall and CPU seconds of one ``verify --max-robots 1`` of ``tree`` as a child process."""
    env = dict(os.environ, PYTHONPATH=tree)
    # Python's defaults: bytecode cached as a user's would be, numba's cache in the tree.
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env.pop("NUMBA_CACHE_DIR", None)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    cmd = [sys.executable, "-m", "verifier", "--max-robots", "1", "--report-dir", report_dir]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, env=env, cwd=tree, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def warm(trees: list[str], runs: int, scratch: str) -> list[list[tuple[float, float]]]:
    """``runs`` warm timings of each tree, in turn, after one run each that is not counted."""
    dirs = [os.path.join(scratch, f"warm-{i}") for i in range(len(trees))]
    for tree, d in zip(trees, dirs):
        whole_process(tree, d)
    timings = [[] for _ in trees]
    for _ in range(runs):
        for tree, d, out in zip(trees, dirs, timings):
            out.append(whole_process(tree, d))
    return timings


def cold(trees: list[str], runs: int, scratch: str) -> list[list[tuple[tuple[float, float], tuple[float, float]]]]:
    """``runs`` times for each tree, in turn: the first run on an empty numba cache, then the
    second on the cache the first wrote."""
    timings = [[] for _ in trees]
    for r in range(runs):
        for i, (tree, out) in enumerate(zip(trees, timings)):
            cache = tempfile.mkdtemp(prefix=f"numba-{i}-{r}-", dir=scratch)
            report = os.path.join(scratch, f"cold-{i}-{r}")
            first = whole_process(tree, report, cache)
            out.append((first, whole_process(tree, report, cache)))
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
        warm_t = warm(trees, args.runs, scratch)
        cold_t = cold(trees, args.cold_runs, scratch)
    header = ["what"] + [f"{n} {kind}" for n in names for kind in ("wall s", "cpu s")]
    if len(trees) == 2:
        header += [f"{names[0]}/{names[1]} wall", f"{names[0]}/{names[1]} cpu"]
    print(f"`python bench/startup.py{' --against ' + names[1] if len(trees) == 2 else ''} --runs {args.runs} "
          f"--cold-runs {args.cold_runs}`: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}; `verify --max-robots 1 --report-dir <tmp>` as a whole process, "
          f"medians")
    print()
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    print(_row(f"warm ({args.runs} runs)", warm_t))
    print(_row(f"cold: first run, empty numba cache ({args.cold_runs})", [[c[0] for c in t] for t in cold_t]))
    print(_row(f"cold: second run ({args.cold_runs})", [[c[1] for c in t] for t in cold_t]))


if __name__ == "__main__":
    main()
