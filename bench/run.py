"""Scale benchmarks: for each n, the enumeration rate, the explorer's distinct states per
second, the exact-epochs time and the peak memory, each n in a fresh process, and the
simple reference (tests/reference.py) measured in the same run where it finishes.

Run: ``python bench/run.py [--min-n 6] [--max-n 9] [--reference-max-n 6] [--out bench/results.md]``.
Ratios are fast / reference speed-ups; no assertion on time anywhere.
"""

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))


def one(n: int, reference: bool) -> dict:
    """Measure one n in this process (called in a child)."""
    from verifier.check import run
    from verifier.enumerate import fixed_configurations
    from verifier.epochs import worst_epochs
    from verifier.explore import explore
    from verifier.rules import paper_table
    from verifier.ssync import SsyncModel
    table = paper_table()
    out = {"n": n}
    start = time.perf_counter()
    out["configurations"] = sum(1 for _ in fixed_configurations(n))
    out["enumeration_s"] = time.perf_counter() - start
    model = SsyncModel(table)
    start = time.perf_counter()
    initial = model.initial_states(n)
    graph = explore(model, initial)
    out["explore_s"] = time.perf_counter() - start
    out["states"], out["transitions"] = len(graph.states), graph.transitions
    start = time.perf_counter()
    egraph, values, _, starts = worst_epochs(model, initial)
    out["epochs_s"] = time.perf_counter() - start
    out["epoch_states"] = len(egraph.states)
    out["worst_epochs"] = max(values[egraph.index[starts[s]]] for s in initial)
    del graph, egraph, values
    start = time.perf_counter()
    result = run(table, max_robots=n)
    out["full_run_s"] = time.perf_counter() - start
    out["status"] = result.status
    if reference:
        from reference import naive_animals, reference_first_violations
        start = time.perf_counter()
        naive_animals(n)
        out["reference_enumeration_s"] = time.perf_counter() - start
        start = time.perf_counter()
        reference_first_violations(table, n)
        out["reference_run_s"] = time.perf_counter() - start
        start = time.perf_counter()
        run(table, max_robots=n, properties=("P1", "P1e", "P2", "P3", "L2", "L3", "L4", "L5", "L6"))
        out["fast_same_properties_s"] = time.perf_counter() - start
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--min-n", type=int, default=6)
    parser.add_argument("--max-n", type=int, default=9)
    parser.add_argument("--reference-max-n", type=int, default=6)
    parser.add_argument("--out", default=os.path.join(HERE, "results.md"))
    parser.add_argument("--one", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--reference", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(one(args.one, args.reference)))
        return
    rows = []
    for n in range(args.min_n, args.max_n + 1):
        cmd = [sys.executable, __file__, "--one", str(n)] + (["--reference"] if n <= args.reference_max_n else [])
        rows.append(json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout))
        print(json.dumps(rows[-1]), file=sys.stderr)
    lines = [
        "# Benchmarks", "",
        f"Machine: {platform.machine()}, {os.cpu_count()} cores, "
        f"{os.sysconf('SC_PAGE_SIZE') * os.sysconf('SC_PHYS_PAGES') / 2**30:.0f} GiB, "
        f"Python {platform.python_version()}, one process per n (no parallelism).",
        f"Command: `python bench/run.py --min-n {args.min_n} --max-n {args.max_n} "
        f"--reference-max-n {args.reference_max_n}`. Paper's table, SSYNC, one-axis, distinct vertices.", "",
        "| n | configurations | enumeration /s | states | transitions | explore states/s | epoch states | "
        "epochs s | worst epochs | `run` s (n = 1..n, all properties) | peak RSS MB |",
        "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['n']} | {r['configurations']} | {r['configurations'] / max(r['enumeration_s'], 1e-9):,.0f} | "
                     f"{r['states']} | {r['transitions']} | {r['states'] / max(r['explore_s'], 1e-9):,.0f} | "
                     f"{r['epoch_states']} | {r['epochs_s']:.2f} | {r['worst_epochs']} | {r['full_run_s']:.2f} | "
                     f"{r['peak_rss_mb']:.0f} |")
    ref = [r for r in rows if "reference_run_s" in r]
    if ref:
        lines += ["", "Against the simple reference, same process (reference: labelled robots, every subset, "
                  "networkx; properties P1-P3, L2-L6, no epochs):", "",
                  "| n | reference enumeration s | fast enumeration s | ratio | reference check s | fast check s | ratio |",
                  "|---|---|---|---|---|---|---|"]
        for r in ref:
            lines.append(f"| {r['n']} | {r['reference_enumeration_s']:.2f} | {r['enumeration_s']:.3f} | "
                         f"x{r['reference_enumeration_s'] / max(r['enumeration_s'], 1e-9):.0f} | "
                         f"{r['reference_run_s']:.2f} | {r['fast_same_properties_s']:.2f} | "
                         f"x{r['reference_run_s'] / max(r['fast_same_properties_s'], 1e-9):.0f} |")
    # This script owns the part of the file before its first "## " section; the
    # sections after it (batches, SPIN, targets) are measured by other commands.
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
