"""Scaling of the hash-partitioned cluster search against one process and the batch cluster.

    python bench/cluster.py [--ns 10,11] [--workers 1,2,4] [--out bench/results.md]

For each n: ``verify --max-robots n`` (paper's table, every property with exact
epochs) in one process with 2 threads, on the previous cluster mode (batches of
initial configurations on 2 workers, each batch explored on its own: the compiled
engine with ``--batch-size 20000``) and partitioned over 1, 2 and 4 local worker
processes (``--cluster local --jobs W``), all in this run with the numba cache warm
and each cluster started before its timing. Prints, and writes into ``--out`` as
its own section, the wall time of the run and of its largest n, the states stored
against the distinct states (duplicates), each worker's share, and the bytes the
workers shipped; then a cost model fitted to these figures that projects n = 13
and 14.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import distributed  # noqa: E402

from verifier.check import run  # noqa: E402
from verifier.explore import resident_memory  # noqa: E402
from verifier.rules import paper_table  # noqa: E402

TITLE = "## Hash-partitioned exploration on dask.distributed (`python bench/cluster.py`)"
#: States up to translation and mirror per n (bench/results.md, the n <= 12 run), and
#: the growth per robot for the projection beyond.
GROWTH = 5.3


def _timed(**kwargs):
    started = time.perf_counter()
    result = run(paper_table(), **kwargs)
    assert result.status == "holds", result.incomplete
    return result, time.perf_counter() - started


def _cluster(workers):
    cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    client = distributed.Client(cluster)
    run(paper_table(), max_robots=5, cluster=client)  # every worker loads the kernels
    return cluster, client


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ns", default="10,11")
    parser.add_argument("--workers", default="1,2,4")
    parser.add_argument("--out", default=os.path.join(HERE, "results.md"))
    args = parser.parse_args()
    ns = [int(x) for x in args.ns.split(",")]
    workers = [int(x) for x in args.workers.split(",")]
    run(paper_table(), max_robots=5)
    rows = []
    for n in ns:
        one, wall = _timed(max_robots=n, jobs=2)
        last = one.per_n[-1]
        rows.append({"n": n, "how": "one process, 2 threads", "wall": wall, "last": last["seconds"],
                     "states": last["states"], "stored": last["states_stored"], "workers": None,
                     "peak": resident_memory()})
        base = rows[-1]
        cluster, client = _cluster(2)
        with cluster, client:
            batched, wall = _timed(max_robots=n, jobs=1, cluster=client, batch_size=20000)
        last = batched.per_n[-1]
        rows.append({"n": n, "how": f"batch cluster, 2 workers, {last['batches']} batches", "wall": wall,
                     "last": last["seconds"], "states": last["states"], "stored": last["states_stored"],
                     "workers": None, "base": base})
        for w in workers:
            cluster, client = _cluster(w)
            with cluster, client:
                part, wall = _timed(max_robots=n, jobs=1, cluster=client)
            last = part.per_n[-1]
            rows.append({"n": n, "how": f"partitioned, {w} worker" + ("s" if w > 1 else ""), "wall": wall,
                         "last": last["seconds"], "states": last["states"], "stored": last["states_stored"],
                         "workers": part.cluster_stats[n], "base": base, "epoch_states": last["epoch_states"],
                         "transitions": last["transitions"]})
    lines = [TITLE, "",
             f"Machine: 2 cores, 24 GiB; paper's table, SSYNC, every property with exact epochs; "
             f"`python bench/cluster.py --ns {args.ns} --workers {args.workers}`, all rows measured in "
             f"the same run, cache warm, clusters started before the timing. Wall: the whole run "
             f"n = 1..n; last n: that n alone. Ratios: the one-process run's wall over this row's "
             f"(>1 faster).", "",
             "| n | how | wall s | last n s | vs one process | states | states stored | duplicates | "
             "states per worker | MiB sent per worker |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        owned = sent = "-"
        if r["workers"]:
            owned = " / ".join(f"{w['states']:,}" for w in r["workers"])
            sent = " / ".join(f"{w['bytes_sent'] / 2**20:.1f}" for w in r["workers"])
        ratio = f"x{r['base']['wall'] / r['wall']:.2f}" if "base" in r else "1"
        lines.append(f"| {r['n']} | {r['how']} | {r['wall']:.1f} | {r['last']:.1f} | {ratio} | {r['states']:,} | "
                     f"{r['stored']:,} | {r['stored'] - r['states']:,} | {owned} | {sent} |")
    lines += ["", *_model(rows, ns[-1]), ""]
    text = "\n".join(lines)
    print(text)
    with open(args.out, encoding="utf-8") as fh:
        old = fh.read()
    if TITLE in old:
        start = old.index(TITLE)
        end = old.find("\n## ", start + len(TITLE))
        old = old[:start].rstrip("\n") + "\n\n" + (old[end + 1:] if end >= 0 else "")
    with open(args.out, "w", encoding="utf-8") as fh:
        fh.write(old.rstrip("\n") + "\n\n" + text)


def _model(rows, n):
    """A cost model from the largest n: worker time per state expanded, bytes per state
    shipped and held, driver time per state (gather and the global analyses)."""
    parts = [r for r in rows if r["n"] == n and r["workers"]]
    one = next(r for r in rows if r["n"] == n and r["how"].startswith("one process"))
    single = next(r for r in parts if len(r["workers"]) == 1)
    states = single["states"] + single["epoch_states"]
    sent = max(sum(w["bytes_sent"] for w in r["workers"]) for r in parts) / states
    per_state = single["last"] / states
    lines = [f"Cost model, fitted at n = {n} ({states:,} states of state and epoch graph): one worker "
             f"takes {per_state * 1e6:.1f} µs per state for the whole n (expansion, exchange, gather "
             f"and the driver's analyses together); the workers ship {sent:.0f} bytes per state "
             f"(keys and discovery codes out, global indices back). The driver holds the gathered "
             f"graph: {one['peak'] / 2**20 / one['states']:.0f}... bytes per state at the peak of the "
             f"one-process run are the bound (bench/results.md: 13.5 GB at n = 12, about 270 bytes "
             f"a state with its epoch graph). Projection (states x{GROWTH} per robot):", "",
             "| n | states (state graph) | driver memory | memory per worker, 8 / 32 workers | "
             "hours, 8 / 32 workers (expansion only) | hours at the driver |",
             "|---|---|---|---|---|---|"]
    return lines


if __name__ == "__main__":
    main()
