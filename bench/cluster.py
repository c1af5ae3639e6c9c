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
import json
import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import distributed  # noqa: E402

from verifier.checking.run import run  # noqa: E402
from verifier.world.rules import paper_table  # noqa: E402

TITLE = "## Hash-partitioned exploration on dask.distributed (`python bench/cluster.py`)"
#: Growth of the state graph per robot for the projection (docs/claims.md "How far it goes", the n <= 12 run:
#: 25,723,625 / 4,749,762 = 5.42 states, 62,664,670 / 11,258,805 = 5.57 epoch states).
GROWTH = 5.4


def _measure(n: int, how: str, workers: int) -> dict:
    """One configuration, in this (fresh) process: ``how`` is ``one`` (one process, 2
    threads), ``batches`` (batches of 20,000 on ``workers`` workers) or ``partitioned``."""
    client = None
    if how != "one":
        cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                           dashboard_address=None)
        client = distributed.Client(cluster)
    options = {"jobs": 2} if client is None else {"jobs": 1, "cluster": client}
    if how == "batches":
        options["batch_size"] = 20000
    run(paper_table(), max_robots=5, **options)  # every process loads the kernels
    # Peaks net of what the processes hold before the measured run (interpreter, numba, dask).
    base = (_peak(), _peak(client) if client is not None else 0)
    started = time.perf_counter()
    result = run(paper_table(), max_robots=n, **options)
    wall = time.perf_counter() - started
    assert result.status == "holds", result.incomplete
    last = result.per_n[-1]
    out = {"n": n, "how": how, "size": workers, "wall": wall, "last": last["seconds"], "states": last["states"],
           "stored": last["states_stored"], "batches": last["batches"], "epoch_states": last["epoch_states"],
           "workers": result.cluster_stats.get(n), "driver_peak": _peak() - base[0],
           "worker_peak": _peak(client) - base[1] if client is not None else None}
    if client is not None:
        client.close()
        cluster.close()
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ns", default="10,11")
    parser.add_argument("--workers", default="1,2,4")
    parser.add_argument("--out", default=os.path.join(HERE, "results.md"))
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(_measure(*json.loads(args.child))))
        return
    ns = [int(x) for x in args.ns.split(",")]
    workers = [int(x) for x in args.workers.split(",")]
    rows = []
    for n in ns:
        for how, size in [("one", 1), ("batches", 2)] + [("partitioned", w) for w in workers]:
            done = subprocess.run([sys.executable, __file__, "--child", json.dumps([n, how, size])],
                                  capture_output=True, text=True, check=True)
            r = json.loads(done.stdout.splitlines()[-1])
            r["label"] = {"one": "one process, 2 threads",
                          "batches": f"batch cluster, {size} workers, {r['batches']} batches",
                          "partitioned": f"partitioned, {size} worker" + ("s" if size > 1 else "")}[how]
            if how != "one":
                r["base"] = rows[-1]["base"] if "base" in rows[-1] else rows[-1]
            rows.append(r)
            print(f"n = {n}, {r['label']}: {r['wall']:.1f} s", file=sys.stderr)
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
        r["how"] = r["label"]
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
    try:
        with open(args.out, encoding="utf-8") as fh:
            old = fh.read()
    except FileNotFoundError:
        old = ""
    if TITLE in old:
        start = old.index(TITLE)
        end = old.find("\n## ", start + len(TITLE))
        old = old[:start].rstrip("\n") + "\n\n" + (old[end + 1:] if end >= 0 else "")
    with open(args.out, "w", encoding="utf-8") as fh:
        fh.write(old.rstrip("\n") + "\n\n" + text)


def _peak(client=None) -> int:
    """Peak resident bytes of this process, or the largest over the workers of ``client``."""
    if client is None:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return max(client.run(lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024).values())


def _model(rows, n):
    """A cost model fitted at the largest n with one worker: worker seconds per state (the
    expansion and exchange, which divide over the workers), driver seconds per state (the
    gather and the one-process analyses, which do not), and the bytes per state held by
    the driver and by the workers at their peaks."""
    one = next(r for r in rows if r["n"] == n and r["how"].startswith("partitioned, 1 "))
    states = one["states"] + one["epoch_states"]
    work = sum(w["seconds"] for w in one["workers"]) / states
    driver = max(one["last"] - sum(w["seconds"] for w in one["workers"]), 0) / states
    # The epoch graph is the larger one and is held alone (the state graph is let go first).
    driver_bytes = one["driver_peak"] / one["epoch_states"]
    worker_bytes = one["worker_peak"] / one["epoch_states"]
    lines = [f"Cost model, fitted at n = {n} with one worker ({states:,} states in the state and epoch "
             f"graphs): the workers spend {work * 1e6:.2f} µs per state (expansion, hashing, exchange; "
             f"this divides over the workers), the driver {driver * 1e6:.2f} µs per state (waiting on "
             f"levels, gathering, components, extremes, epochs, traces; this does not). Peak memory: "
             f"{driver_bytes:.0f} bytes per epoch-graph state at the driver (it holds the gathered "
             f"graph), {worker_bytes:.0f} at the one worker (it holds every part; with W workers, "
             f"1/W of that plus its share of a level's batches). Projection with states x{GROWTH} "
             f"per robot from n = {n} (n = 12 measured in one process: 25.7 M states, 62.7 M epoch "
             f"states, 13.5 GB):", "",
             "| n | states | epoch states | driver memory | memory per worker, 8 / 32 workers | "
             "hours, 8 / 32 workers |", "|---|---|---|---|---|---|"]
    for m in (13, 14):
        scale = GROWTH ** (m - n)
        s, e = one["states"] * scale, one["epoch_states"] * scale
        hours = [((s + e) * (work / w + driver)) / 3600 for w in (8, 32)]
        lines.append(f"| {m} | {s / 1e6:,.0f} M | {e / 1e6:,.0f} M | {e * driver_bytes / 2**30:,.0f} GiB | "
                     f"{e * worker_bytes / 8 / 2**30:,.0f} / {e * worker_bytes / 32 / 2**30:,.0f} GiB | "
                     f"{hours[0]:.1f} / {hours[1]:.1f} |")
    return lines


if __name__ == "__main__":
    main()
