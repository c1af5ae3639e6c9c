"""Engine benchmarks, each figure measured in a fresh process of this run: whole runs
``run(max_robots=n)`` with the compiled engine, the python engine and the simple
reference (tests/reference.py), their ratios, the compiled explorer's and epoch
graph's throughput for one n, peak memory, and the compiled engine's cold compile.

Run: ``python bench/run.py [--min-n 6] [--max-n 9] [--python-max-n 9] [--reference-max-n 6]
[--throughput 10,11] [--jobs 2] [--out bench/results.md]``.
Ratios are speed-ups measured side by side; nothing here is asserted.
"""

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
REFERENCE_PROPERTIES = ("P1", "P1e", "P2", "P3", "L2", "L3", "L4", "L5", "L6")


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def measure(what: str, n: int, jobs: int) -> dict:
    """One measurement in this process (the parent starts a child per measurement)."""
    from verifier.checking.run import run
    from verifier.world.rules import paper_table
    table = paper_table()
    if what in ("compiled", "python"):
        run(table, max_robots=5, engine=what, jobs=jobs)  # load the JIT cache outside the timing
        start = time.perf_counter()
        result = run(table, max_robots=n, engine=what, jobs=jobs)
        seconds = time.perf_counter() - start
        last = result.per_n[-1]
        return {"seconds": seconds, "status": result.status, "states": last["states"],
                "transitions": last["transitions"], "epoch_states": last["epoch_states"],
                "worst_epochs": last["worst_epochs"], "peak_mb": _peak_mb()}
    if what in ("reference", "compiled-same"):
        if what == "reference":
            from reference import reference_first_violations
            start = time.perf_counter()
            reference_first_violations(table, n)
        else:
            run(table, max_robots=5)
            start = time.perf_counter()
            run(table, max_robots=n, properties=REFERENCE_PROPERTIES, jobs=jobs)
        return {"seconds": time.perf_counter() - start, "peak_mb": _peak_mb()}
    if what == "throughput":
        from verifier.checking.compiled_batch import epoch_starts, initial_keys
        from verifier.engine.model import tables_of
        from verifier.engine.rounds import EPOCHS
        from verifier.engine.search import search
        from verifier.models.ssync import SsyncModel
        run(table, max_robots=5)
        model = SsyncModel(table)
        tables = tables_of(model)
        lay, elay = tables.layout(n), tables.epoch_layout(n)
        keys = initial_keys(model, tables, lay, n, False)
        start = time.perf_counter()
        graph = search(lay, keys, mode=tables.mode, mirror=tables.mirror, gmove=tables.gmove,
                       l3bad=tables.l3bad, l6=tables.l6, jobs=jobs)
        explore_s = time.perf_counter() - start
        out = {"states": graph.states, "transitions": graph.transitions, "explore_s": explore_s,
               "bytes": graph.nbytes()}
        initial = graph.keys[sorted(set(graph.initial.tolist()))]
        del graph
        starts = epoch_starts(lay.array, elay.array, initial)
        start = time.perf_counter()
        egraph = search(elay, starts, mode=EPOCHS, mirror=tables.mirror, gmove=tables.gmove, frame_shift=1,
                        jobs=jobs)
        out.update(epoch_states=egraph.states, epoch_transitions=egraph.transitions,
                   epochs_s=time.perf_counter() - start, peak_mb=_peak_mb())
        return out
    if what == "cold":
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "verifier", "--max-robots", "3", "--quiet",
                            "--report-dir", os.path.join(cache, "r")], env=env, check=True, capture_output=True)
            cold = time.perf_counter() - start
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "verifier", "--max-robots", "3", "--quiet",
                            "--report-dir", os.path.join(cache, "r")], env=env, check=True, capture_output=True)
            return {"cold_s": cold, "warm_s": time.perf_counter() - start}
    raise ValueError(what)


def child(what: str, n: int, jobs: int) -> dict:
    cmd = [sys.executable, __file__, "--measure", what, "--n", str(n), "--jobs", str(jobs)]
    out = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    print(json.dumps({"what": what, "n": n, **out}), file=sys.stderr)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--min-n", type=int, default=6)
    parser.add_argument("--max-n", type=int, default=9)
    parser.add_argument("--python-max-n", type=int, default=9)
    parser.add_argument("--reference-max-n", type=int, default=6)
    parser.add_argument("--throughput", default="10,11", help="n for the throughput table (comma separated)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", default=os.path.join(HERE, "results.md"))
    parser.add_argument("--measure", help=argparse.SUPPRESS)
    parser.add_argument("--n", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        print(json.dumps(measure(args.measure, args.n, args.jobs)))
        return
    cold = child("cold", 3, args.jobs)
    rows = []
    for n in range(args.min_n, args.max_n + 1):
        row = {"n": n, "compiled": child("compiled", n, args.jobs)}
        if n <= args.python_max_n:
            row["python"] = child("python", n, 1)
        if n <= args.reference_max_n:
            row["reference"] = child("reference", n, 1)
            row["compiled-same"] = child("compiled-same", n, args.jobs)
        rows.append(row)
    through = [(n, child("throughput", n, args.jobs)) for n in map(int, filter(None, args.throughput.split(",")))]
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    lines = [
        "# Benchmarks", "",
        f"Machine: {platform.machine()}, {os.cpu_count()} cores, {mem:.0f} GiB, Python "
        f"{platform.python_version()}; every figure from a fresh process of one run of "
        f"`python bench/run.py --min-n {args.min_n} --max-n {args.max_n} --python-max-n {args.python_max_n} "
        f"--reference-max-n {args.reference_max_n} --throughput {args.throughput} --jobs {args.jobs}`. "
        "Paper's table, SSYNC, one-axis, distinct vertices; JIT cache warm (a run to n = 5 in the same process before the timing).", "",
        f"Cold compile of the compiled engine (empty numba cache, `verify --max-robots 3` as a whole process): "
        f"{cold['cold_s']:.1f} s; the same command with the cache warm: {cold['warm_s']:.1f} s.", "",
        "Whole runs, n = 1..n, every property including exact epochs (compiled: "
        f"{args.jobs} threads; python: one process):", "",
        "| n | states | transitions | epoch states | worst epochs | compiled s | python s | compiled/python | "
        "compiled peak MB | python peak MB |",
        "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        c, p = r["compiled"], r.get("python")
        lines.append(f"| {r['n']} | {c['states']:,} | {c['transitions']:,} | {c['epoch_states']:,} | "
                     f"{c['worst_epochs']} | {c['seconds']:.2f} | " + (
                         f"{p['seconds']:.2f} | x{p['seconds'] / c['seconds']:.0f} | " if p else "- | - | ")
                     + f"{c['peak_mb']:.0f} | " + (f"{p['peak_mb']:.0f} |" if p else "- |"))
    ref = [r for r in rows if "reference" in r]
    if ref:
        lines += ["", "Against the simple reference (labelled robots, every subset, networkx; P1-P3, L2-L6, "
                  "no epochs), same run:", "",
                  "| n | reference s | compiled s (same properties) | ratio |", "|---|---|---|---|"]
        for r in ref:
            lines.append(f"| {r['n']} | {r['reference']['seconds']:.2f} | {r['compiled-same']['seconds']:.3f} | "
                         f"x{r['reference']['seconds'] / r['compiled-same']['seconds']:.0f} |")
    if through:
        lines += ["", f"Compiled throughput for one n ({args.jobs} threads; states stored and expanded with the "
                  "per-state and per-edge checks; the epoch graph of exact epochs):", "",
                  "| n | states | transitions | explore s | states/s | transitions/s | bytes/state (graph) | "
                  "epoch states | epoch transitions | epochs s | epoch states/s | peak MB |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for n, t in through:
            lines.append(f"| {n} | {t['states']:,} | {t['transitions']:,} | {t['explore_s']:.2f} | "
                         f"{t['states'] / t['explore_s']:,.0f} | {t['transitions'] / t['explore_s']:,.0f} | "
                         f"{t['bytes'] / t['states']:.0f} | {t['epoch_states']:,} | {t['epoch_transitions']:,} | "
                         f"{t['epochs_s']:.2f} | {t['epoch_states'] / t['epochs_s']:,.0f} | {t['peak_mb']:.0f} |")
    # This script owns the part of the file before its first "## " section; the sections
    # after it are measured by other commands.
    try:
        with open(args.out, encoding="utf-8") as fh:
            old = fh.read()
        rest = old[old.index("\n## "):] if "\n## " in old else ""
    except OSError:
        rest = ""
    with open(args.out, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n" + rest)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
