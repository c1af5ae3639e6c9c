"""verify --max-robots N: one verification run and its reports."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys

from tqdm import tqdm

from ..check import BATCH_SIZE, run
from ..engine import MAX_ROBOTS as ENGINE_MAX_ROBOTS
from ..errors import ExitCode, InputError
from ..report import terminal_text, write_reports
from ..rules import resolve_table
from .common import (
    EXIT_CODES_HELP,
    _memory,
    _model_options,
    _Parser,
    _positive,
)


def _batches_progress(max_robots: int):
    bar = tqdm(total=max_robots, desc="n", unit=" n", disable=None, file=sys.stderr, leave=False)

    def update(n: int, done: int, batches: int):
        if bar.n < n - 1:
            bar.update(n - 1 - bar.n)
        bar.set_postfix_str(f"n={n} batches {done}/{batches}", refresh=False)
        bar.refresh()
    return bar, update


@contextlib.contextmanager
def _cluster(address: str | None, jobs: int):
    """A dask.distributed client: ``local`` starts a LocalCluster of ``jobs`` workers."""
    if address is None:
        yield None
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError("verify: --cluster needs dask.distributed: pip install -e '.[cluster]'") from None
    if address == "local":
        with LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                          dashboard_address=None) as local, Client(local) as client:
            yield client
        return
    try:
        client = Client(address, timeout=10)
    except OSError as exc:
        raise InputError(f"verify: --cluster {address}: cannot connect: {exc}") from None
    with client:
        yield client


def cmd_check(args) -> int:
    table = resolve_table(args.algorithm)
    if args.engine == "compiled" and args.scheduler != "async" and args.max_robots > ENGINE_MAX_ROBOTS:
        raise InputError(f"verify: the compiled engine handles n <= {ENGINE_MAX_ROBOTS}; "
                         f"use --engine python for --max-robots {args.max_robots}")
    bar, update = _batches_progress(args.max_robots)
    with bar, _cluster(args.cluster, args.jobs) as cluster:
        result = run(table, max_robots=args.max_robots, scheduler=args.scheduler, agreement=args.agreement,
                     multiplicity=args.multiplicity, properties=args.properties,
                     symmetry=not args.no_symmetry, max_states=args.max_states,
                     max_memory=args.max_memory, jobs=args.jobs, batch_size=args.batch_size,
                     engine=args.engine,
                     checkpoint=args.checkpoint, cluster=cluster, progress=update)
    doc = write_reports(result, args.report_dir)
    if args.json:
        print(json.dumps(doc, indent=2))
    elif args.quiet:
        print(terminal_text(result, doc, args.report_dir).splitlines()[-1])
    else:
        print(terminal_text(result, doc, args.report_dir))
    if result.cluster_stats:
        from ..cluster import balance_text
        sys.stdout.flush()
        print(balance_text(result.cluster_stats), file=sys.stderr)
    return {"holds": ExitCode.HOLDS, "violated": ExitCode.VIOLATED,
            "incomplete": ExitCode.INCOMPLETE}[result.status]


def _check_parser() -> _Parser:
    p = _Parser(prog="verify", description="Exhaustively check a gathering algorithm for every "
                "connected swarm of up to N robots.", epilog=EXIT_CODES_HELP,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    _model_options(p, "the rest are 'not checked'",
                   "compiled (numba kernels, default) or python (the readable reference path); "
                   "ASYNC always runs on the python engine")
    p.add_argument("--report-dir", default="reports", metavar="DIR")
    p.add_argument("--json", action="store_true", help="print exactly one JSON document")
    p.add_argument("--quiet", action="store_true", help="print only the summary line")
    p.add_argument("--no-symmetry", action="store_true",
                   help="do not reduce states by mirror symmetry (verdicts must not change)")
    p.add_argument("--max-states", type=_positive, default=None, metavar="K",
                   help="stop as incomplete (exit 3) past K distinct states for one n")
    p.add_argument("--jobs", type=_positive, default=os.cpu_count() or 1, metavar="N",
                   help="threads of the compiled engine, or processes checking batches with the python "
                        "engine (default: all cores); results do not depend on it")
    p.add_argument("--cluster", metavar="local|tcp://HOST:PORT",
                   help="explore on dask.distributed workers (extra [cluster]), each state owned by one "
                        "worker (compiled engine; batches with --batch-size or the python engine); "
                        "'local' starts --jobs workers here")
    p.add_argument("--batch-size", type=_positive, default=None, metavar="K",
                   help=f"check batches of K initial configurations, each explored on its own (python "
                        f"engine: default {BATCH_SIZE}; compiled engine: one graph per n unless given)")
    p.add_argument("--checkpoint", metavar="DIR",
                   help="save finished batches in DIR; the same command run again resumes from them")
    p.add_argument("--max-memory", type=_memory, default=None, metavar="SIZE",
                   help="stop as incomplete (exit 3) when the process holds more than SIZE (e.g. 16G, 500M)")
    return p
