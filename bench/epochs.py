"""Exact worst-case epochs: time for every initial configuration of each n, and the ratio
against the naive computation (tests/reference.py) measured in the same run.

Run: ``python bench/epochs.py [--max-n 9] [--reference-n 5]``. The epochs are
computed on their own (no property scan), for the paper's table under SSYNC.
"""

import argparse
import os
import platform
import resource
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

from reference import initial_configurations, naive_worst_epochs  # noqa: E402

from verifier.models.epochs import worst_epochs  # noqa: E402
from verifier.models.ssync import SsyncModel  # noqa: E402
from verifier.world.rules import paper_table  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-n", type=int, default=9)
    parser.add_argument("--reference-n", type=int, default=5)
    args = parser.parse_args()
    table = paper_table()
    model = SsyncModel(table)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(f"{'n':>3} {'configurations':>15} {'epoch states':>13} {'worst':>6} {'seconds':>9} {'cumulative':>11}")
    total = 0.0
    for n in range(1, args.max_n + 1):
        start = time.perf_counter()
        states = model.initial_states(n)
        graph, values, _, starts = worst_epochs(model, states)
        worst = max(values[graph.index[starts[s]]] for s in states)
        seconds = time.perf_counter() - start
        total += seconds
        print(f"{n:>3} {len(states):>15} {len(graph.states):>13} {worst:>6} {seconds:>9.2f} {total:>11.2f}")
    print(f"peak RSS {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    n = args.reference_n
    start = time.perf_counter()
    naive = [naive_worst_epochs(table, p, f) for p, f in initial_configurations(n, False, ("identity",))]
    naive_seconds = time.perf_counter() - start
    start = time.perf_counter()
    fixed_model = SsyncModel(table, symmetry=False)
    states = fixed_model.initial_states(n)
    graph, values, _, starts = worst_epochs(fixed_model, states)
    fast_seconds = time.perf_counter() - start
    assert max(naive) == max(values[graph.index[starts[s]]] for s in states)
    print(f"n={n}: naive {naive_seconds:.2f} s, reduced (no mirror reduction) {fast_seconds:.3f} s, "
          f"speed-up x{naive_seconds / fast_seconds:.0f} ({len(naive)} configurations)")


if __name__ == "__main__":
    main()
