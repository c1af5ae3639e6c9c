"""One verification run: for n = 1..N, explore every schedule from every initial
configuration and check each property of SPEC §7, keeping for each the first n at
which it fails and a shortest counterexample there (SPEC §8).

Shortest: states are explored breadth first, so scanning them in index order
meets the violations nearest the initial set first; the initial configurations
of one n are split into batches (:data:`BATCH_SIZE`), each explored on its own,
and the shortest violation over all batches is kept, the earliest batch among
equals. Fewest robots: n ascends and a property's search stops at the first n
that violates it. Livelock traces are lassos through the soonest-reached
candidate cycle, short but not guaranteed shortest.
"""

from __future__ import annotations

import hashlib
import multiprocessing
import os
import pickle
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from .asynchronous import AsyncModel
from .epochs import Unbounded, bounds, fsync_rounds, witness_rounds, worst_epochs
from .explore import Limits, SearchLimit, explore, path_to
from .fsync import FsyncModel
from .livelock import livelock_components
from .polygon import escape_path, leaves_polygon, polygon_of, reachable_extremes
from .properties import PROPERTIES, PROPERTY_IDS
from .rules import RuleTable
from .ssync import SsyncModel
from .trace import ReplayError, Swarm, build_trace, replay, swarm_of_state

__all__ = ["Violation", "RunResult", "run", "MODELS", "property_rows"]

_BY_ID = {p.id: p for p in PROPERTIES}
NO_EPOCHS = {"worst_epochs": None, "worst_epochs_configuration": None, "fsync_worst_rounds": None,
             "epoch_states": None}


class InternalError(Exception):
    """A counterexample that does not replay: a bug in the verifier, never a result."""


@dataclass
class Violation:
    prop: str
    n: int
    kind: str
    description: str
    trace: dict


@dataclass
class RunResult:
    table: RuleTable
    scheduler: str
    agreement: str
    multiplicity: bool
    max_robots: int
    checked: tuple[str, ...]
    per_n: list[dict] = field(default_factory=list)
    violations: dict[str, Violation] = field(default_factory=dict)
    incomplete: str | None = None
    mirror_reduced: bool = False
    frames_explicit: bool = False
    #: Properties that do not apply under the scheduler, with the reason.
    not_applicable: dict[str, str] = field(default_factory=dict)
    #: Why P4 could not be computed (P3 fails: epochs are unbounded), if so.
    epochs_unavailable: str | None = None
    #: For the largest n with epochs: worst-case epochs -> number of initial configurations.
    epochs_distribution: dict[int, int] | None = None
    #: A schedule attaining the worst case at the largest n with epochs (a P4 trace).
    witness: dict | None = None

    @property
    def status(self) -> str:
        if self.violations:
            return "violated"
        return "incomplete" if self.incomplete else "holds"


class _Finder:
    """Collects, per property, the first (shortest) violation at the current n."""

    def __init__(self, wanted: frozenset, model, n: int):
        self.model, self.n = model, n
        self.wanted = set(wanted)
        self.found: dict[str, list] = {}

    def want(self, prop: str) -> bool:
        return prop in self.wanted and prop not in self.found

    def record(self, prop, kind, description, start: Swarm, rounds, loop_back_to=None):
        doc = build_trace(prop=_BY_ID[prop], kind=kind, description=description, table=self.model.table,
                          scheduler=self.model.scheduler, agreement=self.model.agreement,
                          start=start, rounds=rounds, loop_back_to=loop_back_to)
        try:
            replay(doc)
        except ReplayError as exc:
            raise InternalError(f"a {prop} counterexample did not replay: {exc}") from None
        self.found.setdefault(prop, []).append(Violation(prop, self.n, kind, description, doc))


def _scan_states(finder: _Finder, model, graph):
    """The model's state and step properties, in BFS order so the first hit is the nearest.

    A state check returns ``None`` or the action of a round that shows the
    violation (``()`` for none: the state itself is the counterexample); a step
    check judges one explored round.
    """
    for i, state in enumerate(graph.states):
        if not graph.expanded[i]:
            if finder.want("P1"):
                start, rounds, _ = model.label_path(graph, path_to(graph, i))
                finder.record("P1", "disconnection", "the visibility graph becomes disconnected", start, rounds)
            continue
        active_state = [c for c in model.state_checks if finder.want(c[0])]
        active_step = [c for c in model.step_checks if finder.want(c[0])]
        if not (active_state or active_step):
            if not finder.wanted - set(finder.found):
                return
            continue
        ctx = model.context(state)
        for prop, kind, text, check in active_state:
            action = check(ctx, model)
            if action is not None:
                start, rounds, _ = model.label_path(graph, path_to(graph, i), action)
                finder.record(prop, kind, text, start, rounds)
        for j, (action, _) in graph.edges[i] if active_step else ():
            after = model.after(state, ctx.moves, action)
            for prop, kind, text, check in active_step:
                if finder.want(prop) and check(ctx, action, after):
                    start, rounds, _ = model.label_path(graph, path_to(graph, i), action)
                    finder.record(prop, kind, text, start, rounds)
            active_step = [c for c in active_step if finder.want(c[0])]


def _scan_polygon(finder: _Finder, model, graph):
    """P2 over the shared graph, then a shortest escape from the violating initial states."""
    extremes = reachable_extremes(graph)
    best = None
    for i in graph.initial:
        if not leaves_polygon(extremes[i], polygon_of(graph.states[i])):
            continue
        found = escape_path(graph, i, None if best is None else len(best[1]) - 1)
        if found is not None and (best is None or len(found[0]) < len(best[1])):
            best = (i, found[0])
    if best is None:
        return
    i, labels = best
    path = [(i, None)]
    # Re-walk the labels to recover the state indices along the path.
    for label in labels:
        here = path[-1][0]
        j = next(j for j, lab in graph.edges[here] if lab == label)
        path.append((j, label))
    start, rounds, _ = model.label_path(graph, path)
    finder.record("P2", "escape", "a robot leaves the bounding polygon of the initial configuration",
                  start, rounds)


def _scan_livelock(finder: _Finder, model, graph):
    """The fair-cycle half of P3 (Theorem 2)."""
    for component in livelock_components(graph, model.gathered):
        entry = component[0]
        start, prefix, swarm = model.label_path(graph, path_to(graph, entry))
        members = {graph.states[i] for i in component}
        fair = model.fair_cycle(members, swarm)
        if fair is None:
            continue
        lead, cycle = fair
        rounds = prefix + list(lead) + list(cycle)
        finder.record("P3", "livelock", "a cycle that a fair schedule follows forever without gathering",
                      start, rounds, loop_back_to=len(prefix) + len(lead))
        return


def _batch_epochs(finder: _Finder, model, initial, n: int, limits: Limits) -> dict:
    """P4 for one batch: exact worst-case epochs of its initial configurations and a witness
    for the first one attaining the worst; ``{"unavailable": reason}`` when some schedule
    never gathers."""
    for prop in ("P1", "P3"):
        v = next(iter(finder.found.get(prop, [])), None)
        if v is not None:
            return {"unavailable": f"{prop} fails at n = {v.n}: some schedules never gather"}
    fsync = [fsync_rounds(model, s) for s in initial]
    if model.scheduler == "fsync":
        if None in fsync:
            return {"unavailable": f"at n = {n}: a run never gathers"}
        # An epoch is a round, and the schedule is unique.
        per_state, epoch_states = fsync, None
        worst = max(per_state)
        arg = initial[per_state.index(worst)]
        start = swarm_of_state(arg)
        rounds = [list(range(n))] * worst
    else:
        try:
            graph, values, component_of, starts = worst_epochs(model, initial, limits)
        except Unbounded as exc:
            return {"unavailable": f"at n = {n}: {exc}"}
        per_state = [values[graph.index[starts[s]]] for s in initial]
        epoch_states = len(graph.states)
        worst = max(per_state)
        arg = initial[per_state.index(worst)]
        start, rounds, _ = witness_rounds(model, graph, values, component_of, graph.index[starts[arg]])
    over = worst > bounds(n)["paper"]
    doc = build_trace(prop=_BY_ID["P4"], kind="bound" if over else "worst-case",
                      description=f"a schedule attaining the worst case: gathered in epoch {worst}"
                                  + (f", above 5/2 (n+1) = {bounds(n)['paper']}" if over else ""),
                      table=model.table, scheduler=model.scheduler, agreement=model.agreement,
                      start=start, rounds=rounds, epochs=worst)
    try:
        replay(doc)
    except ReplayError as exc:
        raise InternalError(f"the worst-case witness did not replay: {exc}") from None
    return {"worst": worst, "configuration": [[c, h, k] for c, h, _, k in arg], "witness": doc,
            "distribution": Counter(per_state), "fsync": None if None in fsync else max(fsync),
            "epoch_states": epoch_states}


@dataclass(frozen=True)
class RunSpec:
    """Everything a batch needs to rebuild the model in another process."""

    table: RuleTable
    scheduler: str
    agreement: str
    symmetry: bool
    measure_epochs: bool
    limits: Limits

    def model(self):
        return MODELS[self.scheduler](self.table, self.agreement, self.symmetry)


@dataclass
class BatchResult:
    initial: int
    states: int
    transitions: int
    found: dict
    epochs: dict | None


def check_batch(spec: RunSpec, n: int, initial: list, wanted: frozenset, epochs_blocked: bool) -> BatchResult:
    """Explore from one batch of initial configurations and check every wanted property."""
    model = spec.model()
    graph = explore(model, initial, spec.limits)
    finder = _Finder(wanted, model, n)
    _scan_states(finder, model, graph)
    if finder.want("P2"):
        _scan_polygon(finder, model, graph)
    if "P3" in finder.wanted:
        _scan_livelock(finder, model, graph)
    sizes = (len(graph.states), graph.transitions)
    epochs = None
    if spec.measure_epochs and not epochs_blocked:
        del graph  # the epoch graph is the larger one; let the state graph go first
        epochs = _batch_epochs(finder, model, initial, n, spec.limits)
    return BatchResult(len(initial), *sizes, finder.found, epochs)


MODELS = {"ssync": SsyncModel, "fsync": FsyncModel, "async": AsyncModel}


#: Initial configurations per batch. Batches are explored independently (states reachable
#: from two batches are explored twice) so that they can run in parallel and be
#: checkpointed; the batching never depends on ``jobs``, so results do not either.
BATCH_SIZE = 20000


class Checkpoint:
    """Finished batches of one run, saved as they complete, keyed by everything that
    determines their result."""

    def __init__(self, directory, spec: RunSpec, multiplicity: bool, properties, batch_size: int):
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        text = repr((spec, multiplicity, tuple(properties), batch_size))
        self.key = hashlib.sha256(text.encode()).hexdigest()[:16]

    def _path(self, n: int, i: int) -> Path:
        return self.directory / f"{self.key}-n{n}-b{i}.pickle"

    def load(self, n: int, i: int):
        try:
            with open(self._path(n, i), "rb") as fh:
                return pickle.load(fh)
        except (OSError, EOFError, pickle.UnpicklingError):
            return None

    def save(self, n: int, i: int, batch: BatchResult):
        tmp = self._path(n, i).with_suffix(".tmp")
        with open(tmp, "wb") as fh:
            pickle.dump(batch, fh)
        os.replace(tmp, self._path(n, i))


def _run_batches(spec, n, batches, wanted, blocked, jobs, checkpoint, progress, cluster=None):
    results = [checkpoint.load(n, i) if checkpoint else None for i in range(len(batches))]
    todo = [i for i, r in enumerate(results) if r is None]

    def done(i, batch):
        results[i] = batch
        if checkpoint:
            checkpoint.save(n, i, batch)
        if progress:
            progress(n, sum(r is not None for r in results), len(batches))

    if cluster is not None:
        from distributed import as_completed as finished
        futures = {cluster.submit(check_batch, spec, n, batches[i], wanted, blocked, pure=False): i for i in todo}
        for future in finished(futures):
            done(futures[future], future.result())
        return results
    if jobs <= 1 or len(todo) <= 1:
        for i in todo:
            done(i, check_batch(spec, n, batches[i], wanted, blocked))
        return results
    with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("fork")) as pool:
        futures = {pool.submit(check_batch, spec, n, batches[i], wanted, blocked): i for i in todo}
        try:
            for future in as_completed(futures):
                done(futures[future], future.result())
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    return results


def _merge_epochs(result: RunResult, n: int, batches: list[BatchResult], found: dict) -> dict:
    reasons = [b.epochs["unavailable"] for b in batches if b.epochs and "unavailable" in b.epochs]
    # A batch that finds P1 or P3 failing reports its epochs as unavailable itself.
    if reasons:
        result.epochs_unavailable = result.epochs_unavailable or reasons[0]
    measured = [b.epochs for b in batches if b.epochs]
    if reasons or not measured or len(measured) < len(batches):
        return dict(NO_EPOCHS)
    worst = max(e["worst"] for e in measured)
    first = next(e for e in measured if e["worst"] == worst)
    distribution = sum((e["distribution"] for e in measured), Counter())
    result.epochs_distribution = dict(sorted(distribution.items()))
    result.witness = first["witness"]
    if first["witness"]["kind"] == "bound":
        found.setdefault("P4", []).append(Violation("P4", n, "bound", first["witness"]["description"],
                                                    first["witness"]))
    fsync = [e["fsync"] for e in measured]
    states = [e["epoch_states"] for e in measured]
    return {"worst_epochs": worst, "worst_epochs_configuration": first["configuration"],
            "fsync_worst_rounds": None if None in fsync else max(fsync),
            "epoch_states": None if None in states else sum(states)}


def run(table: RuleTable, *, max_robots: int, scheduler: str = "ssync", agreement: str = "one-axis",
        multiplicity: bool = False, properties=PROPERTY_IDS, symmetry: bool = True,
        stop_at_first: bool = False, max_states: int | None = None, max_memory: int | None = None,
        jobs: int = 1, batch_size: int = BATCH_SIZE, checkpoint=None, cluster=None,
        progress=None) -> RunResult:
    """Check ``table`` for every n up to ``max_robots`` under ``scheduler`` (SPEC §5).

    ``jobs`` processes check batches of ``batch_size`` initial configurations,
    or the workers of ``cluster`` (a ``distributed.Client``) do; with
    ``checkpoint`` (a directory) finished batches are saved and a rerun of the
    same command resumes from them. ``progress(n, batches done, batches)``
    is called as batches finish.
    """
    model = MODELS[scheduler](table, agreement, symmetry)
    spec = RunSpec(table, scheduler, agreement, symmetry,
                   "P4" in properties and "P4" not in model.not_applicable, Limits(max_states, max_memory))
    store = Checkpoint(checkpoint, spec, multiplicity, properties, batch_size) if checkpoint else None
    result = RunResult(table, model.scheduler, agreement, multiplicity, max_robots, tuple(properties),
                       mirror_reduced=model.mirror, frames_explicit=model.frames_explicit,
                       not_applicable=dict(model.not_applicable))
    try:
        for n in range(1, max_robots + 1):
            started = time.perf_counter()
            initial = model.initial_states(n, multiplicity)
            batches = [initial[i:i + batch_size] for i in range(0, len(initial), batch_size)]
            wanted = frozenset(p for p in result.checked
                               if p not in result.violations and p not in result.not_applicable)
            blocked = bool(result.epochs_unavailable) or any(p in result.violations for p in ("P1", "P3"))
            if blocked and not result.epochs_unavailable:
                v = result.violations.get("P1") or result.violations["P3"]
                result.epochs_unavailable = f"{v.prop} fails at n = {v.n}: some schedules never gather"
            done = _run_batches(spec, n, batches, wanted, blocked, jobs, store, progress, cluster)
            found: dict[str, list] = {}
            for batch in done:
                for prop, violations in batch.found.items():
                    found.setdefault(prop, []).extend(violations)
            epochs = _merge_epochs(result, n, done, found) if spec.measure_epochs and not blocked else dict(NO_EPOCHS)
            for prop, violations in found.items():
                # Shortest first; among equals the earliest batch, as in a single process.
                result.violations[prop] = min(violations, key=lambda v: len(v.trace["steps"]))
            result.per_n.append({"n": n, "initial_configurations": len(initial), "batches": len(batches),
                                 "states": sum(b.states for b in done),
                                 "transitions": sum(b.transitions for b in done),
                                 **epochs, "seconds": round(time.perf_counter() - started, 3)})
            if stop_at_first and result.violations:
                break
    except SearchLimit as exc:
        result.incomplete = f"limit reached at n = {n}: {exc}"
    except MemoryError:
        result.incomplete = f"out of memory at n = {n}"
    except KeyboardInterrupt:
        result.incomplete = f"interrupted at n = {n}"
    return result


def property_rows(result: RunResult) -> list[dict]:
    """One row per property: status, first violating n and kind."""
    rows = []
    for p in PROPERTIES:
        v = result.violations.get(p.id)
        if p.id not in result.checked:
            status, reason = "not checked", "not selected with --properties"
        elif p.id in result.not_applicable:
            status, reason = "not checked", result.not_applicable[p.id]
        elif p.id == "P4" and v is None and result.epochs_unavailable:
            status, reason = "not checked", result.epochs_unavailable
        elif v is not None:
            status, reason = "violated", v.description
        elif result.incomplete:
            status, reason = "not checked", f"search incomplete ({result.incomplete})"
        else:
            status, reason = "holds", ""
        rows.append({"id": p.id, "lemma": p.lemma, "title": p.title, "status": status,
                     "first_violation_n": v.n if v else None, "kind": v.kind if v else None,
                     "reason": reason})
    return rows

