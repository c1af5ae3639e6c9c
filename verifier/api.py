"""The public Python API: check a rule table, read the result and its counterexamples, and
run the studies beyond one run, from scripts and notebooks. ``verify`` is a thin layer over
these functions (:mod:`verifier.cli`); what ``verifier.__all__`` lists is public, the
modules behind it may change.

Results display themselves in notebooks (``_repr_html_``) and keep a short ``repr`` for
terminals. Bad input raises :class:`~verifier.errors.InputError` or a subclass
(:class:`~verifier.errors.TableError`, :class:`~verifier.errors.TraceError`) with the
one-line message ``verify`` prints before exiting 2.

Examples
--------
>>> import verifier
>>> result = verifier.check("paper", max_robots=4)
>>> result.status, result.worst_epochs
('holds', {1: 0, 2: 1, 3: 2, 4: 3})
"""

from __future__ import annotations

import contextlib
import copy
import functools
import json
import os
from html import escape
from pathlib import Path
from typing import Callable, Iterable, NamedTuple

from .errors import InputError
from .provenance import provenance, stamp, started_now
from .rules import RuleTable

__all__ = ["check", "Result", "PropertyResult", "Trace", "mutants", "MutantsResult", "impossibility",
           "ImpossibilityResult", "synthesize", "SynthesisResult", "prove", "ProofResult"]


def _one_of(what: str, value, known) -> None:
    if value not in known:
        raise ValueError(f"unknown {what} {value!r} (one of {', '.join(known)})")


def _properties(properties: Iterable[str] | str | None) -> tuple[str, ...]:
    """The property ids to check (one id, or several), in the order of docs/spec.md §7; all of
    them for None."""
    from .properties import PROPERTY_IDS
    if properties is None:
        return PROPERTY_IDS
    wanted = {properties} if isinstance(properties, str) else set(properties)
    unknown = sorted(wanted - set(PROPERTY_IDS))
    if unknown:
        _one_of("property", unknown[0], PROPERTY_IDS)
    return tuple(p for p in PROPERTY_IDS if p in wanted)


def _model(scheduler: str, agreement: str) -> None:
    from .batches import MODELS
    from .grid import AGREEMENT_FRAMES
    _one_of("scheduler", scheduler, tuple(MODELS))
    _one_of("agreement", agreement, tuple(AGREEMENT_FRAMES))


#: The colour of a verdict in notebook HTML (:meth:`Result._repr_html_` and the studies').
COLOURS = {"holds": "#1e7b34", "proven": "#1e7b34", "complete": "#1e7b34", "killed": "#1e7b34",
           "violated": "#c0392b"}
AMBER = "#8a6d00"


def _html_result(verdict: str, what: str, headers, rows, footer: str, colour: str | None = None) -> str:
    """A study's notebook HTML in :meth:`Result._repr_html_`'s look: the verdict in the
    colour of ``colour`` (default: of the verdict itself) and what was asked, a table
    (``rows`` of cells that are HTML already), and a last line."""
    from .html_report import html_table
    shade = COLOURS.get(verdict if colour is None else colour, AMBER)
    return (f'<div><p><b style="color: {shade}">{escape(verdict)}</b>: {escape(what)}</p>'
            f"{html_table(headers, rows)}<p>{escape(footer)}</p></div>")


def _coloured(status: str) -> str:
    return f'<span style="color: {COLOURS.get(status, AMBER)}">{escape(status)}</span>'


# ------------------------------------------------------------------ traces

class Trace:
    """A counterexample or a worst-case witness (docs/spec.md §8): a run from an initial
    configuration, step by step.

    Parameters
    ----------
    doc : dict
        The trace document as ``verify`` writes it (``traces/<property>-n<k>.json``).

    Examples
    --------
    >>> import verifier
    >>> broken = verifier.RuleTable.paper().with_move("001000", "stay")
    >>> trace = verifier.check(broken, max_robots=2).properties["P3"].trace
    >>> trace
    <Trace P3 (Theorem 2) deadlock: n = 2, 0 steps, algorithm 'paper~001000:stay'>
    >>> trace.replay()
    'replayed: 0 steps, n = 2; P3 (deadlock) is violated as claimed'
    >>> trace.svg().startswith("<svg")
    True
    """

    def __init__(self, doc: dict):
        self._doc = doc

    @classmethod
    def load(cls, path: str | Path) -> Trace:
        """Read a trace file.

        Raises
        ------
        TraceError
            The file cannot be read or holds no trace (docs/schemas/trace.schema.json).
        """
        from .trace import load_trace
        return cls(load_trace(path))

    @property
    def property_id(self) -> str:
        """The property the trace violates (``P4`` for a worst-case witness)."""
        return self._doc["property"]

    @property
    def kind(self) -> str:
        """The kind of violation (``deadlock``, ``livelock``, ...; ``worst-case`` for a witness)."""
        return self._doc["kind"]

    @property
    def n(self) -> int:
        """The number of robots."""
        return self._doc["n"]

    @property
    def steps(self) -> int:
        """The number of steps (rounds, or ASYNC events)."""
        return len(self._doc["steps"])

    def to_json(self) -> dict:
        """The trace document (a copy)."""
        return copy.deepcopy(self._doc)

    def replay(self, table=None) -> str:
        """Re-execute the trace with the independent simulator (:mod:`verifier.replay`).

        Parameters
        ----------
        table : {"paper"}, path, dict or RuleTable, optional
            Replay with this rule table instead of the one the trace records
            (:meth:`digest_warnings` says whether they differ).

        Returns
        -------
        str
            A one-line confirmation, as ``verify replay`` prints it.

        Raises
        ------
        ReplayError
            A step is not legal, or the claimed violation does not occur.
        TraceError
            The document is not a trace (docs/schemas/trace.schema.json).
        """
        from .replay import replay
        return replay(self._doc, None if table is None else RuleTable.resolve(table), check_schema=True)

    def digest_warnings(self, table=None) -> list[str]:
        """Whether the trace was edited since it was written, or (given ``table``) recorded
        with another rule table: one sentence per finding, none if all digests agree."""
        from .provenance import digest_warnings
        return digest_warnings(self._doc, None if table is None else RuleTable.resolve(table))

    def svg(self, animated: bool = False) -> str:
        """Every step side by side as SVG, or with ``animated`` one after another (SMIL)."""
        from .draw import animated_svg, trace_svg
        return (animated_svg if animated else trace_svg)(self._doc)

    def text(self) -> str:
        """The trace for a terminal: numbered steps, each with a picture of the grid."""
        from .trace import trace_text
        return trace_text(self._doc)

    def html(self) -> str:
        """A self-contained page for the trace (``verify show --html``)."""
        from .html_report import trace_html
        return trace_html(self._doc)

    def _title(self) -> str:
        d = self._doc
        return f"{d['property']} ({d['lemma']}) {d['kind']}"

    def __repr__(self) -> str:
        return (f"<Trace {self._title()}: n = {self.n}, {self.steps} step{'s' * (self.steps != 1)}, "
                f"algorithm {self._doc['algorithm']['name']!r}>")

    def _repr_html_(self) -> str:
        return (f"<div><p><b>{escape(self._title())}</b>: {escape(self._doc['description'])}; "
                f"n = {self.n}, {self.steps} steps. Animated: <code>.svg(animated=True)</code>.</p>"
                f'<div style="overflow-x: auto">{self.svg()}</div></div>')

    def _repr_svg_(self) -> str:
        return self.svg()


# ------------------------------------------------------------------ one run

class PropertyResult(NamedTuple):
    """One property of a run (a row of ``verify``'s property table).

    ``status`` is ``holds``, ``violated``, ``holds for n <= K`` (the search stopped early
    after settling n <= K) or ``not checked`` (``reason`` says why);
    ``first_violation_n`` the fewest robots that violate it, with ``trace`` a shortest
    counterexample there; ``every_n`` what the cutoff arguments of :func:`prove` say for
    every n (``proven``, ``violated``, ``inconclusive`` or ``bounded``); ``holds_up_to``
    the largest n up to which it holds for every swarm (``None`` if not checked).
    """

    id: str
    claim: str
    status: str
    first_violation_n: int | None
    kind: str | None
    reason: str | None
    every_n: str
    trace: Trace | None
    holds_up_to: int | None = None


class Result:
    """The outcome of :func:`check`.

    ``status`` is ``holds`` (every checked property holds over the complete search),
    ``violated`` (some property fails; see :attr:`properties`) or ``incomplete``
    (interrupted or a limit reached: each property then says up to which n it holds).
    """

    def __init__(self, run):
        self._run = run

    @property
    def status(self) -> str:
        return self._run.status

    @property
    def table(self) -> RuleTable:
        return self._run.table

    @property
    def max_robots(self) -> int:
        return self._run.max_robots

    @functools.cached_property
    def properties(self) -> dict[str, PropertyResult]:
        """Property id -> :class:`PropertyResult`, in the order of docs/spec.md §7."""
        violations = self._run.violations
        return {pid: PropertyResult(pid, p["lemma"], p["status"], p["first_violation_n"], p["kind"], p["reason"],
                                    p["every_n"], Trace(violations[pid].trace) if pid in violations else None,
                                    p["holds_up_to"])
                for pid, p in self.to_json()["properties"].items()}

    @property
    def per_n(self) -> list[dict]:
        """One dict per n searched: ``initial_configurations``, ``states``, ``transitions``,
        ``worst_epochs``, ``seconds``, ... (the ``per_n`` of :meth:`to_json`)."""
        return copy.deepcopy(self._run.per_n)

    @property
    def worst_epochs(self) -> dict[int, int]:
        """n -> the exact worst-case epochs over all schedules (docs/spec.md §6), for every n where
        they were computed (P4 checked, and P1 and P3 hold)."""
        return {r["n"]: r["worst_epochs"] for r in self._run.per_n if r["worst_epochs"] is not None}

    @property
    def witness(self) -> Trace | None:
        """A schedule attaining the worst case at the largest n with epochs."""
        return Trace(self._run.witness) if self._run.witness else None

    @property
    def summary_line(self) -> str:
        """The last line ``verify`` prints: the verdict, the counts, what holds for every n."""
        from .report import summary_line
        return summary_line(self._run)

    @property
    def provenance(self) -> dict:
        """What the run was made from: the table's SHA-256, versions, command line, start
        time (docs/spec.md §11)."""
        return self._run.provenance

    @property
    def cluster_stats(self) -> dict[int, list[dict]]:
        """With a partitioned ``cluster`` run: n -> per worker, states owned and bytes sent
        and received; empty otherwise."""
        return self._run.cluster_stats

    def to_json(self) -> dict:
        """The summary document (``summary.json``; :meth:`write_reports` adds the plots' names)."""
        from .report import summary_document
        # The document shares its per-n rows with the run: a caller may change its copy.
        return copy.deepcopy(summary_document(self._run))

    def write_reports(self, directory: str | Path, *, force: bool = False) -> dict:
        """Write ``index.html``, ``summary.json``, ``summary.md``, every trace and the epoch
        plots into the report folder ``directory``; return the summary document (what
        ``verify --json`` prints).

        The files are staged and moved into place, and the folder's manifest
        (``.verifier-manifest.json``) records them; the files this command wrote there last
        time and not now are removed, no others (:mod:`verifier.report_folder`).

        Raises
        ------
        InputError
            ``directory`` is not a folder, has a broken manifest, or holds files but no
            manifest and not ``force`` (which writes over same-named files and deletes none).
        """
        from .report import write_reports
        return copy.deepcopy(write_reports(self._run, directory, force=force))

    def text(self, report_dir: str = "reports") -> str:
        """What ``verify`` prints, naming the trace files under ``report_dir``."""
        from .report import terminal_text
        return terminal_text(self._run, self.to_json(), report_dir)

    def __repr__(self) -> str:
        failed = ", ".join(f"{p} at n = {v.n}" for p, v in self._run.violations.items())
        return (f"<Result {self.status}{f' ({failed})' if failed else ''}: {self.table.name!r}, "
                f"{self._run.scheduler}, {self._run.agreement}, n <= {self.max_robots}>")

    def _repr_html_(self) -> str:
        doc = self.to_json()
        colour = {"holds": "#1e7b34", "violated": "#c0392b"}.get(doc["status"], "#8a6d00")
        rows = []
        for pid, p in doc["properties"].items():
            status = p["status"] + (f" ({p['kind']})" if p["kind"] else "")
            detail = f"<code>{escape(f'.properties[{pid!r}].trace')}</code>" if p["trace"] else escape(p["reason"] or "")
            first = "" if p["first_violation_n"] is None else p["first_violation_n"]
            rows.append(f"<tr><td>{escape(pid)}</td><td>{escape(p['lemma'])}</td><td>{escape(status)}</td>"
                        f"<td>{first}</td><td>{escape(p['every_n'])}</td><td>{detail}</td></tr>")
        return (f'<div><p><b style="color: {colour}">{escape(doc["status"])}</b>: algorithm '
                f"{escape(repr(doc['algorithm']))}, {escape(doc['scheduler'])}, {escape(doc['agreement'])}, "
                f"n = 1..{doc['max_robots']}</p><table><tr><th>property</th><th>claim</th><th>status</th>"
                f"<th>first n</th><th>every n</th><th>counterexample</th></tr>{''.join(rows)}</table>"
                f"<p>{escape(doc['summary_line'])}</p></div>")


@contextlib.contextmanager
def _cluster(cluster, jobs: int):
    """A dask.distributed client: ``None`` or a client as given, ``"local"`` starts a
    LocalCluster of ``jobs`` workers, any other string is a scheduler's address."""
    if not isinstance(cluster, str):
        yield cluster
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError("verify: --cluster needs dask.distributed: pip install -e '.[cluster]'") from None
    if cluster == "local":
        with LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                          dashboard_address=None) as local, Client(local) as client:
            yield client
        return
    try:
        client = Client(cluster, timeout=10)
    except OSError as exc:
        raise InputError(f"verify: --cluster {cluster}: cannot connect: {exc}") from None
    with client:
        yield client


def check(table="paper", *, max_robots: int, scheduler: str = "ssync", agreement: str = "one-axis",
          multiplicity: bool = False, properties: Iterable[str] | None = None, engine: str | None = None,
          jobs: int | None = None, symmetry: bool = True, max_states: int | None = None,
          max_memory: int | None = None, batch_size: int | None = None, checkpoint: str | Path | None = None,
          cluster=None, progress: Callable[[int, int, int], None] | None = None) -> Result:
    """Check a rule table for every connected swarm of n = 1..``max_robots`` robots under
    every schedule (``verify --max-robots N``).

    Parameters
    ----------
    table : {"paper"}, path, dict or RuleTable
        The algorithm: ``"paper"`` (Algorithm 1), a rule-table file, its docs/spec.md §3
        document, or a :class:`RuleTable`.
    max_robots : int
        The largest swarm checked.
    scheduler : {"ssync", "fsync", "async"}
    agreement : {"one-axis", "two-axis", "direction-only"}
    multiplicity : bool
        Also start from n robots on fewer than n vertices.
    properties : iterable of str, optional
        The properties to check (docs/spec.md §7 ids); all by default, the others are "not checked".
    engine : {"auto", "compiled", "python"}, optional
        ``auto`` by default: the python engine up to 5 robots (the search is then shorter
        than the compiled engine's start) and without a cluster, the compiled one beyond;
        both write the same reports. ASYNC always runs on the python engine.
    jobs : int, optional
        Threads of the compiled engine, or processes of the python one (default: all
        cores); results do not depend on it.
    symmetry : bool
        Reduce states by mirror symmetry where the table allows (verdicts do not change).
    max_states, max_memory : int, optional
        Stop as incomplete past this many distinct states for one n, or bytes held.
    batch_size : int, optional
        Explore batches of this many initial configurations each on its own.
    checkpoint : path, optional
        Save finished batches there; the same call again resumes from them.
    cluster : {"local"}, address or distributed.Client, optional
        Explore on dask.distributed workers (``verify --cluster``).
    progress : callable, optional
        Called as ``progress(n, batches done, batches)``.

    Returns
    -------
    Result

    Raises
    ------
    TableError
        ``table`` is not a valid rule table.
    InputError
        ``max_robots`` is beyond the compiled engine, or the cluster is unavailable.
    ValueError
        An unknown scheduler, agreement level, engine or property.

    Examples
    --------
    >>> import verifier
    >>> verifier.check("paper", max_robots=3)
    <Result holds: 'paper', ssync, one-axis, n <= 3>
    >>> verifier.check("paper", max_robots=2, agreement="direction-only").status
    'violated'
    """
    from .check import ENGINES, resolve_engine, run
    from .engine import MAX_ROBOTS

    rules = RuleTable.resolve(table)
    _model(scheduler, agreement)
    _one_of("engine", engine or "auto", ("auto", *ENGINES))
    engine = resolve_engine(engine or "auto", max_robots, cluster)
    checked = _properties(properties)
    if max_robots < 1:
        raise ValueError(f"max_robots must be at least 1, not {max_robots}")
    if engine == "compiled" and scheduler != "async" and max_robots > MAX_ROBOTS:
        raise InputError(f"verify: the compiled engine handles n <= {MAX_ROBOTS}; "
                         f"use --engine python for --max-robots {max_robots}")
    jobs = jobs or os.cpu_count() or 1
    with _cluster(cluster, jobs) as client:
        return Result(run(rules, max_robots=max_robots, scheduler=scheduler, agreement=agreement,
                          multiplicity=multiplicity, properties=checked, symmetry=symmetry,
                          max_states=max_states, max_memory=max_memory, jobs=jobs, batch_size=batch_size,
                          engine=engine, checkpoint=checkpoint, cluster=client, progress=progress))


# ------------------------------------------------------------------ studies

class _Study:
    """The answer of a study: its JSON document and the text ``verify`` prints for it."""

    def __init__(self, doc: dict):
        self._doc = doc

    def to_json(self) -> dict:
        """The document ``verify ... --json`` prints (a copy)."""
        return copy.deepcopy(self._doc)


class MutantsResult(_Study):
    """The outcome of :func:`mutants`: one row per mutant in :meth:`to_json`."""

    def text(self) -> str:
        """The table ``verify mutants`` prints."""
        from .mutants import mutants_text
        return mutants_text(self._doc)

    def __repr__(self) -> str:
        d = self._doc
        return (f"<MutantsResult of {d['algorithm']!r}: {d['killed']} of {len(d['mutants'])} killed, "
                f"{d['survived']} survived, n <= {d['max_robots']}>")

    def _repr_html_(self) -> str:
        d = self._doc
        dash = lambda n: "-" if n is None else str(n)
        rows = [(escape(r["mutant"]), _coloured(r["status"]), dash(r["first_violation_n"]),
                 *(dash(r["first_violation"][p]) for p in d["properties"]), escape(",".join(r["properties"]) or "-"))
                for r in d["mutants"]]
        return _html_result(f"{d['killed']} of {len(d['mutants'])} killed",
                            f"mutants of {d['algorithm']!r}, {d['scheduler']}, {d['agreement']}, "
                            f"n <= {d['max_robots']}, properties {', '.join(d['properties'])}",
                            ("mutant", "status", "first n", *d["properties"], "first violated"), rows,
                            f"{d['survived']} survived (equivalent variants, or views that need more robots), "
                            f"{d['incomplete']} incomplete", "killed" if not d["survived"] + d["incomplete"] else "survived")


def mutants(table="paper", *, max_robots: int, properties: Iterable[str] | None = None,
            scheduler: str = "ssync", agreement: str = "one-axis", multiplicity: bool = False,
            engine: str | None = None, progress=None) -> MutantsResult:
    """Check every mirror-invariant single-view mutant of a table (``verify mutants``), each
    until every checked property is violated or ``max_robots`` is reached.

    Parameters are those of :func:`check`; ``progress`` wraps the list of mutants into
    the iterable looped over (a progress bar such as ``tqdm``).

    Raises
    ------
    InputError
        The table is not mirror-invariant.

    Examples
    --------
    >>> import verifier
    >>> found = verifier.mutants("paper", max_robots=2, properties=["P3"])
    >>> found
    <MutantsResult of 'paper': 12 of 176 killed, 164 survived, n <= 2>
    >>> found.to_json()["mutants"][0]["mutant"]
    '000000: stay -> N'
    """
    from .mutants import mutants_document
    _model(scheduler, agreement)
    return MutantsResult(mutants_document(
        RuleTable.resolve(table), max_robots=max_robots, properties=_properties(properties),
        scheduler=scheduler, agreement=agreement, multiplicity=multiplicity, engine=engine or "compiled",
        progress=progress))


class ImpossibilityResult(_Study):
    """The outcome of :func:`impossibility`: working tables per agreement level."""

    @property
    def confirmed(self) -> bool:
        """Whether no two-robot table gathers without agreement on an axis (Theorem 1)."""
        return self._doc["theorem_1_confirmed"]

    def text(self) -> str:
        """What ``verify impossibility`` prints: the counts and the first few one-axis tables that gather."""
        from .grid import MOVE_NAMES, parse_view_key
        from .picture import LEGEND, side_by_side, view_picture
        doc = self._doc
        lines = [f"Two adjacent robots, FSYNC, every frame pair and start: "
                 f"{doc['total_tables']} tables over the six one-neighbour views (the empty view stays)."]
        lines += [f"  {level:<15} {doc['working'][level]:>7} tables gather in every case"
                  for level in ("direction-only", "one-axis", "two-axis")]
        shown = [e for e in doc["examples"] if e["agreement"] == "one-axis" and e["works"]]
        lines += ["", f"The first {len(shown)} of the {doc['working']['one-axis']} one-axis tables that gather "
                      f"({LEGEND}):"]
        for e in shown:
            blocks = [view_picture(parse_view_key(k), MOVE_NAMES.index(m)) for k, m in e["table"].items()]
            lines += ["", *side_by_side(blocks, per_row=6)]
        failing = next(e for e in doc["examples"] if e["agreement"] == "direction-only")
        verdict = "confirmed" if self.confirmed else "REFUTED"
        lines += [f"A direction-only failure: table {failing['table']}, frames {failing['frames']}, "
                  f"B at {failing['start']} of A: {failing['failure']}.",
                  f"Result: Theorem 1 {verdict}: {doc['working']['direction-only']} tables gather without "
                  f"agreement on an axis's orientation."]
        return "\n".join(lines)

    def __repr__(self) -> str:
        working = ", ".join(f"{level} {k}" for level, k in self._doc["working"].items())
        return (f"<ImpossibilityResult: Theorem 1 {'confirmed' if self.confirmed else 'REFUTED'}; "
                f"tables that gather: {working}>")


def impossibility() -> ImpossibilityResult:
    """Theorem 1 by exhaustion (``verify impossibility``): all 7^6 two-robot tables under
    FSYNC, every frame pair and start, counted per agreement level.

    Examples
    --------
    >>> import verifier
    >>> verifier.impossibility().confirmed
    True
    """
    from .impossibility import impossibility as count
    return ImpossibilityResult(count())


class SynthesisResult(_Study):
    """The outcome of :func:`synthesize`: the classes of working tables in :meth:`to_json`."""

    @property
    def complete(self) -> bool:
        """False if the search stopped at its ``limit`` (more tables may work)."""
        return self._doc["status"] == "complete"

    @property
    def tables(self) -> list[RuleTable]:
        """One table per working class: its moves on the views its swarms reach, ``stay``
        (where the family allows) on the others."""
        return [RuleTable.from_dict({"name": w["name"], "rules": w["rules"]}, w["name"])
                for w in self._doc["working"]]

    def write_reports(self, directory: str | Path, *, force: bool = False) -> None:
        """Write ``synthesis.json``, ``synthesis.html`` (and its plot) and one rule table per
        class in ``synthesized/`` into the report folder ``directory``, as
        :meth:`Result.write_reports` does (same rules, same errors)."""
        from .report_folder import ReportFolder
        from .synthesis_report import write_synthesis_html
        with ReportFolder(directory, "synthesize", force=force) as stage:
            folder = stage / "synthesized"
            folder.mkdir()
            for table in self.tables:
                (folder / f"{table.name}.json").write_text(json.dumps(table.to_dict(), indent=2) + "\n",
                                                           encoding="utf-8")
            (stage / "synthesis.json").write_text(json.dumps(self._doc, indent=2) + "\n", encoding="utf-8")
            write_synthesis_html(self._doc, stage)

    def text(self, report_dir: str = "reports") -> str:
        """What ``verify synthesize`` prints, naming the files under ``report_dir``."""
        doc = self._doc
        lines = [f"family {doc['family']!r}: {doc['family_size']} tables; {', '.join(doc['properties'])} for "
                 f"every swarm of n <= {doc['max_robots']} ({doc['scheduler']}, {doc['agreement']})",
                 f"{doc['checked']} candidates checked, {doc['clauses']} clauses learned, {doc['seconds']:.1f} s: "
                 + ("complete" if self.complete else "stopped at --limit (incomplete)"),
                 f"{doc['working_tables']} working tables in {len(doc['working'])} classes "
                 f"(a class: the moves on the views its swarms reach; the rest do not matter up to n = "
                 f"{doc['max_robots']}), written to {report_dir}/synthesized/ and {report_dir}/synthesis.html",
                 f"the base table {doc['base']!r}: " + (f"works, in class {doc['base_class']}" if doc["base_class"]
                                                       else "not among them" + ("" if self.complete else " yet")),
                 ""]
        if not doc["working"]:
            lines.append("no table of the family works" if self.complete else "none found yet")
            return "\n".join(lines)
        lines.append(f"{'class':<16} {'tables':>24} {'moving views':>13}  worst epochs per n")
        for w in doc["working"][:30]:
            epochs = " ".join("-" if e is None else str(e) for e in (w["worst_epochs"] or []))
            lines.append(f"{w['name']:<16} {w['tables']:>24} {w['moving_views']:>13}  {epochs}")
        if len(doc["working"]) > 30:
            lines.append(f"... and {len(doc['working']) - 30} more classes (see {report_dir}/synthesis.json)")
        return "\n".join(lines)

    def __repr__(self) -> str:
        d = self._doc
        return (f"<SynthesisResult of {d['family']!r}: {d['working_tables']} working tables in "
                f"{len(d['working'])} classes, n <= {d['max_robots']}{'' if self.complete else ', incomplete'}>")

    def _repr_html_(self) -> str:
        d = self._doc
        rows = [(escape(w["name"]), w["tables"], w["moving_views"],
                 escape(" ".join("-" if e is None else str(e) for e in (w["worst_epochs"] or []))))
                for w in d["working"][:30]]
        more = " (the first 30 shown; all in .to_json())" if len(d["working"]) > 30 else ""
        base = f"works, in class {d['base_class']}" if d["base_class"] else "not among the working tables"
        return _html_result("complete" if self.complete else "incomplete (stopped at its limit)",
                            f"family {d['family']!r}, {', '.join(d['properties'])} for every swarm of n <= "
                            f"{d['max_robots']} ({d['scheduler']}, {d['agreement']}): {d['working_tables']} working "
                            f"tables in {len(d['working'])} classes{more}",
                            ("class", "tables", "moving views", "worst epochs per n"), rows,
                            f"the base table {d['base']!r}: {base}; each class's table: .tables",
                            "complete" if self.complete else "incomplete")


def _family(family):
    from .families import family_of, resolve_family
    return family_of(family, "family") if isinstance(family, dict) else resolve_family(str(family))


def synthesize(family, *, max_robots: int, properties: Iterable[str] = ("P1", "P2", "P3"),
               scheduler: str = "ssync", agreement: str = "one-axis", multiplicity: bool = False,
               engine: str | None = None, limit: int | None = None,
               progress: Callable[[int, int, int], None] | None = None) -> SynthesisResult:
    """Every table of a family for which ``properties`` hold for every swarm of n <=
    ``max_robots`` (``verify synthesize``; needs python-sat).

    Parameters
    ----------
    family : {"no-up", "all"}, path or dict
        A built-in family, a family file, or its document
        (``{"base": "paper", "free": {"001100": ["S", "SE", "stay"]}, "mirror": true}``).
    limit : int, optional
        Stop after this many candidates (the result is then not :attr:`~SynthesisResult.complete`).
    progress : callable, optional
        Called after each candidate as ``progress(checked, working classes, clauses)``.

    The other parameters are those of :func:`check`.

    Raises
    ------
    InputError
        A bad family, or python-sat is missing.
    SearchIncomplete
        A candidate's check did not finish (interrupted).

    Examples
    --------
    >>> import verifier
    >>> family = {"name": "se", "base": "paper", "free": {"001000": ["SE", "S", "stay"]}, "mirror": True}
    >>> found = verifier.synthesize(family, max_robots=3)
    >>> [t.to_dict()["rules"]["001000"] for t in found.tables]
    ['SE']
    """
    try:
        import pysat  # noqa: F401 - only to say what is missing
    except ImportError:
        raise InputError("verify synthesize: needs python-sat: pip install -e '.[synthesize]'") from None
    from .synthesize import CheckSettings, synthesis_document
    from .synthesize import synthesize as search
    _model(scheduler, agreement)
    settings = CheckSettings(max_robots, _properties(properties), scheduler, agreement, multiplicity,
                             engine or "compiled")
    report = (lambda s: progress(s.checked, len(s.working), s.clauses)) if progress else None
    started, chosen = started_now(), _family(family)
    doc = synthesis_document(search(chosen, settings, limit=limit, progress=report))
    doc["provenance"] = provenance(chosen.base, started)
    return SynthesisResult(doc)


class ProofResult(_Study):
    """The outcome of :func:`prove`: per property its verdict for every n."""

    def __init__(self, doc: dict, verdicts: dict):
        super().__init__(doc)
        self._verdicts = verdicts

    @property
    def statuses(self) -> dict[str, str]:
        """Property id -> ``proven``, ``violated``, ``inconclusive`` or ``bounded``."""
        return {pid: v.status for pid, v in self._verdicts.items()}

    @property
    def traces(self) -> dict[str, Trace]:
        """Property id -> the replayed counterexample from a patch, for every violated one."""
        return {pid: Trace(v.trace) for pid, v in self._verdicts.items() if v.trace}

    def write_reports(self, directory: str | Path, *, force: bool = False) -> None:
        """Write ``prove.json``, ``prove.html`` and, per violation, its trace files under
        ``prove/`` into the report folder ``directory``, as :meth:`Result.write_reports` does
        (same rules, same errors)."""
        from .prove_report import prove_html
        from .report import write_trace
        from .report_folder import ReportFolder
        with ReportFolder(directory, "prove", force=force) as stage:
            (stage / "prove").mkdir()
            for pid, v in self._verdicts.items():
                if v.trace:
                    write_trace(v.trace, stage / self._doc["properties"][pid]["trace"][:-len(".json")])
            (stage / "prove.json").write_text(json.dumps(self._doc, indent=2) + "\n", encoding="utf-8")
            traces = {pid: v.trace for pid, v in self._verdicts.items() if v.trace}
            (stage / "prove.html").write_text(prove_html(self._doc, traces), encoding="utf-8")

    def text(self, report_dir: str = "reports") -> str:
        """What ``verify prove`` prints, naming the trace files under ``report_dir``."""
        doc = self._doc
        robots = "with multiplicity" if doc["multiplicity"] else "on distinct vertices"
        lines = [f"algorithm {doc['algorithm']!r}, scheduler {doc['scheduler']}, agreement {doc['agreement']}, "
                 f"initial robots {robots}: every n, by cutoff arguments", "",
                 f"{'property':<12} {'claim':<17} {'status':<13} {'cutoff':>6} {'patches':>8}  argument"]
        for pid, p in doc["properties"].items():
            cutoff = "-" if p["cutoff"] is None else str(p["cutoff"])
            lines.append(f"{pid:<12} {p['claim']:<17} {p['status']:<13} {cutoff:>6} {p['patches']:>8}  "
                         f"{p['argument']}")
            if p["trace"]:
                lines.append(f"{'':<12} counterexample from a patch of n = {p['n']}: {report_dir}/{p['trace']}")
            if p["reason"]:
                lines.append(f"{'':<12} {p['reason']}")
        lines += ["", doc["summary_line"]]
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"<ProofResult of {self._doc['algorithm']!r}: {self._doc['summary_line']}>"

    def _repr_html_(self) -> str:
        d = self._doc
        statuses = {p["status"] for p in d["properties"].values()}
        verdict = next((s for s in ("violated", "inconclusive") if s in statuses), "proven where local")
        rows = [(escape(pid), escape(p["claim"]), _coloured(p["status"]), "-" if p["cutoff"] is None else p["cutoff"],
                 p["patches"], f"<code>{escape(f'.traces[{pid!r}]')}</code>" if p["trace"]
                 else escape(p["reason"] or p["argument"]))
                for pid, p in d["properties"].items()]
        return _html_result(verdict, f"algorithm {d['algorithm']!r}, {d['scheduler']}, {d['agreement']}, every n "
                            "by cutoff arguments (bounded: no local argument)",
                            ("property", "claim", "every n", "cutoff", "patches", "counterexample or argument"),
                            rows, d["summary_line"], "proven" if verdict == "proven where local" else None)


def _proof_document(table: RuleTable, verdicts: dict, scheduler: str, agreement: str,
                    multiplicity: bool) -> dict:
    """The ``verify prove --json`` document; a violation's trace is named by its path in
    the report directory."""
    from .locality import every_n_line
    from .properties import PROPERTIES
    claims = {p.id: p.lemma for p in PROPERTIES} | {"P3-deadlock": "Theorem 2", "P3-gathered": "Theorem 2"}
    properties = {}
    for pid, v in verdicts.items():
        properties[pid] = {"status": v.status, "claim": claims[pid], "cutoff": v.cutoff, "patches": v.patches,
                           "trace": f"prove/{pid}-n{v.trace['n']}.json" if v.trace else None,
                           "n": v.trace["n"] if v.trace else None, "argument": v.argument, "reason": v.reason}
    return {"algorithm": table.name, "scheduler": scheduler, "agreement": agreement,
            "multiplicity": multiplicity, "properties": properties,
            "summary_line": every_n_line({pid: v.status for pid, v in verdicts.items()})}


def prove(table="paper", *, scheduler: str = "ssync", agreement: str = "one-axis",
          multiplicity: bool = False) -> ProofResult:
    """The properties whose violations are local, for every n (``verify prove``): each
    property's cutoff, its patches, and ``proven``, ``violated`` (a replayed
    counterexample from a patch), ``inconclusive`` or ``bounded`` (:mod:`verifier.locality`).

    Parameters
    ----------
    table : {"paper"}, path, dict or RuleTable
    scheduler : {"ssync", "fsync"}
    agreement : {"one-axis", "two-axis", "direction-only"}
    multiplicity : bool
        Patches with several robots on a vertex count as initial configurations.

    Raises
    ------
    InputError
        ``scheduler`` is ``async``: a robot may act on a stale view, so nothing is local.

    Examples
    --------
    >>> import verifier
    >>> proof = verifier.prove("paper")
    >>> proof.statuses["L2"], proof.statuses["P3"]
    ('proven', 'bounded')
    >>> verifier.prove("paper", agreement="direction-only").traces["P1e"].n
    4
    """
    from .locality import prove as judge
    rules = RuleTable.resolve(table)
    _model(scheduler, agreement)
    if scheduler == "async":
        raise InputError("verify prove: no cutoff arguments under async (a robot may move on a stale view); "
                         "use --scheduler ssync or fsync")
    started = started_now()
    verdicts = judge(rules, scheduler=scheduler, agreement=agreement, multiplicity=multiplicity)
    doc = _proof_document(rules, verdicts, scheduler, agreement, multiplicity)
    doc["provenance"] = provenance(rules, started)
    stamp([v.trace for v in verdicts.values() if v.trace], doc["provenance"])
    return ProofResult(doc, verdicts)
