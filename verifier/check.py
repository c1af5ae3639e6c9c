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

import json
import multiprocessing
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field

from .asynchronous import AsyncModel
from .checkpoint import CheckpointStore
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
    engine: str = "python"
    multiplicity: bool = False

    def model(self):
        return MODELS[self.scheduler](self.table, self.agreement, self.symmetry)


@dataclass
class BatchResult:
    initial: int
    states: int
    transitions: int
    found: dict
    epochs: dict | None


def check_batch(spec: RunSpec, n: int, initial: list | None, wanted: frozenset, epochs_blocked: bool,
                jobs: int = 1) -> BatchResult:
    """Explore from one batch of initial configurations and check every wanted property.

    With the compiled engine ``initial=None`` stands for every initial configuration
    of ``n`` robots, and ``jobs`` threads expand states; the python engine needs the
    configurations and runs in one thread.
    """
    if spec.engine == "compiled":
        from .engine.check import check_batch as compiled_batch
        return compiled_batch(spec, n, initial, wanted, epochs_blocked, multiplicity=spec.multiplicity, jobs=jobs)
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
#: The engines (``--engine``): the compiled one (numba kernels, :mod:`verifier.engine`) and
#: the python one (the readable path and the oracle); ASYNC runs on the python engine.
ENGINES = ("compiled", "python")


#: Initial configurations per batch. Batches are explored independently (states reachable
#: from two batches are explored twice) so that they can run in parallel and be
#: checkpointed; the batching never depends on ``jobs``, so results do not either.
BATCH_SIZE = 20000


def _violation_doc(v: Violation) -> dict:
    return {"prop": v.prop, "n": v.n, "kind": v.kind, "description": v.description, "trace": v.trace}


def _batch_doc(batch: BatchResult) -> dict:
    """A finished batch as a JSON document; :func:`_batch_of` inverts it exactly."""
    epochs = batch.epochs
    if epochs is not None and "distribution" in epochs:
        # A Counter with int keys: as [epochs, count] pairs, in order.
        epochs = {**epochs, "distribution": [[k, v] for k, v in epochs["distribution"].items()]}
    return {"initial": batch.initial, "states": batch.states, "transitions": batch.transitions,
            "found": {prop: [_violation_doc(v) for v in found] for prop, found in batch.found.items()},
            "epochs": epochs}


def _is_int(x) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _fields(doc, what: str, **kinds):
    """``doc`` as a dict holding each field with the type its check accepts; ValueError if not."""
    if not isinstance(doc, dict):
        raise ValueError(f"{what} is not an object")
    for name, ok in kinds.items():
        if name not in doc:
            raise ValueError(f"{what} lacks {name!r}")
        if not ok(doc[name]):
            raise ValueError(f"{what} has a malformed {name!r}")
    return doc


def _int_or_none(x) -> bool:
    return x is None or _is_int(x)


def _of(*types):
    return lambda x: isinstance(x, types)


def _violation_of(doc, where: str) -> Violation:
    _fields(doc, where, prop=_of(str), n=_is_int, kind=_of(str), description=_of(str), trace=_of(dict))
    return Violation(doc["prop"], doc["n"], doc["kind"], doc["description"], doc["trace"])


def _epochs_of(doc: dict | None) -> dict | None:
    if doc is None:
        return None
    if "unavailable" in doc:
        return _fields(doc, "epochs", unavailable=_of(str))
    pairs = lambda x: isinstance(x, list) and all(isinstance(p, list) and len(p) == 2 and all(map(_is_int, p))
                                                  for p in x)
    _fields(doc, "epochs", worst=_is_int, configuration=_of(list), witness=_of(dict), distribution=pairs,
            fsync=_int_or_none, epoch_states=_int_or_none)
    distribution = Counter({k: v for k, v in doc["distribution"]})
    if len(distribution) != len(doc["distribution"]):
        raise ValueError("epochs has a repeated key in 'distribution'")
    return {**doc, "distribution": distribution}


def _batch_of(doc) -> BatchResult:
    """The finished batch of a :func:`_batch_doc` document; ValueError (one line) if malformed."""
    found_ok = lambda x: isinstance(x, dict) and all(isinstance(v, list) for v in x.values())
    _fields(doc, "the batch", initial=_is_int, states=_is_int, transitions=_is_int, found=found_ok,
            epochs=_of(dict, type(None)))
    found = {prop: [_violation_of(v, f"a {prop} violation") for v in vs] for prop, vs in doc["found"].items()}
    return BatchResult(doc["initial"], doc["states"], doc["transitions"], found, _epochs_of(doc["epochs"]))


class Checkpoint:
    """Finished batches of one run, saved as they complete, keyed by everything that
    determines their result: ``<key16>-n<n>-b<i>.json`` in ``directory``, plain JSON
    (:mod:`verifier.checkpoint`; nothing is ever unpickled)."""

    def __init__(self, directory, spec: RunSpec, multiplicity: bool, properties, batch_size: int):
        self.store = CheckpointStore(directory, repr((spec, multiplicity, tuple(properties), batch_size)))

    def load(self, n: int, i: int, initial: int | None = None) -> BatchResult | None:
        """Batch ``i`` of ``n`` if saved (of ``initial`` configurations, when given); None if not.

        Raises :class:`~verifier.errors.InputError` if the file is there but is not such a batch.
        """
        name = f"n{n}-b{i}"
        record = self.store.load(name)
        if record is None:
            return None
        try:
            batch = _batch_of(record[0])
        except ValueError as exc:
            raise self.store.refuse(name, f"not a finished batch: {exc}") from None
        if initial is not None and batch.initial != initial:
            raise self.store.refuse(name, f"a batch of {batch.initial} initial configurations, "
                                          f"this run's has {initial}")
        return batch

    def save(self, n: int, i: int, batch: BatchResult):
        doc = _batch_doc(batch)
        if _batch_of(json.loads(json.dumps(doc))) != batch:
            raise InternalError(f"batch {i} of n = {n} does not round-trip through JSON (a tuple or "
                                "a non-str key in a trace?)")
        self.store.save(f"n{n}-b{i}", doc)


def _run_batches(spec, n, batches, wanted, blocked, jobs, checkpoint, progress, cluster=None):
    results = [checkpoint.load(n, i, None if batch is None else len(batch)) if checkpoint else None
               for i, batch in enumerate(batches)]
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
    if jobs <= 1 or len(todo) <= 1 or spec.engine == "compiled":
        # The compiled engine parallelises inside one batch, with threads.
        for i in todo:
            done(i, check_batch(spec, n, batches[i], wanted, blocked, jobs))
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
        stop_at_first: bool = False, stop_when_settled: bool = False, engine: str = "compiled",
        max_states: int | None = None, max_memory: int | None = None,
        jobs: int = 1, batch_size: int | None = None, checkpoint=None, cluster=None,
        progress=None) -> RunResult:
    """Check ``table`` for every n up to ``max_robots`` under ``scheduler`` (SPEC §5).

    The compiled engine explores each n as one graph with ``jobs`` threads; the
    python engine (and either engine given ``batch_size`` or ``cluster``) checks
    batches of ``batch_size`` initial configurations (default :data:`BATCH_SIZE`),
    in ``jobs`` processes (python engine) or on the workers of ``cluster`` (a
    ``distributed.Client``). With ``checkpoint`` (a directory) finished batches
    are saved and a rerun of the same command resumes from them.
    ``progress(n, batches done, batches)`` is called as batches finish.
    """
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r}")
    model = MODELS[scheduler](table, agreement, symmetry)
    if scheduler == "async":
        engine = "python"
    one_graph = engine == "compiled" and batch_size is None and cluster is None
    batch_size = batch_size or BATCH_SIZE
    spec = RunSpec(table, scheduler, agreement, symmetry,
                   "P4" in properties and "P4" not in model.not_applicable, Limits(max_states, max_memory),
                   engine, multiplicity)
    store = Checkpoint(checkpoint, spec, multiplicity, properties, None if one_graph else batch_size) \
        if checkpoint else None
    result = RunResult(table, model.scheduler, agreement, multiplicity, max_robots, tuple(properties),
                       mirror_reduced=model.mirror, frames_explicit=model.frames_explicit,
                       not_applicable=dict(model.not_applicable))
    try:
        for n in range(1, max_robots + 1):
            started = time.perf_counter()
            if one_graph:
                batches = [None]
            else:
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
            # Fewest robots first, then the order of SPEC §7, whatever order the scans found them in.
            result.violations = dict(sorted(result.violations.items(),
                                            key=lambda item: (item[1].n, PROPERTY_IDS.index(item[0]))))
            result.per_n.append({"n": n, "initial_configurations": sum(b.initial for b in done),
                                 "batches": len(batches),
                                 "states": sum(b.states for b in done),
                                 "transitions": sum(b.transitions for b in done),
                                 **epochs, "seconds": round(time.perf_counter() - started, 3)})
            if stop_at_first and result.violations:
                break
            if stop_when_settled and _settled(result):
                break
    except SearchLimit as exc:
        result.incomplete = f"limit reached at n = {n}: {exc}"
    except MemoryError:
        result.incomplete = f"out of memory at n = {n}"
    except KeyboardInterrupt:
        result.incomplete = f"interrupted at n = {n}"
    return result


def _settled(result: RunResult) -> bool:
    """Whether no larger n can change the verdict of any checked property: each is
    violated, does not apply, or (P4) cannot be measured because P1 or P3 fails."""
    return all(p in result.violations or p in result.not_applicable
               or (p == "P4" and ("P1" in result.violations or "P3" in result.violations))
               for p in result.checked)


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

