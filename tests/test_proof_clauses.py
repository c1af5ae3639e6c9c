"""``verify prove``'s arguments as clauses (verifier/studies/proof_clauses.py): a table
satisfies a claim's clauses exactly when :func:`prove` says the claim is proven."""

import random

import pytest

from verifier.studies.locality import prove
from verifier.studies.proof_clauses import CLAIMS, PROOF_OF, compile_arguments, proof_clauses
from verifier.world.families import family_of, resolve_family

pysat = pytest.importorskip("pysat.solvers")

#: Untied views with every move but N: tables that do not commute with the mirror.
UNTIED = family_of({"name": "untied", "base": "paper", "mirror": False,
                    "free": {k: ["S", "SE", "SW", "NE", "NW", "stay"]
                             for k in ("001000", "000010", "000100", "011000", "000110", "001100")}}, "untied")


def _models(clauses, variables, rng, count):
    """Up to ``count`` distinct models of ``clauses``, found with random phases."""
    out = []
    with pysat.Solver(name="cadical153", bootstrap_with=variables.exactly_one() + [list(c) for c in clauses]) as s:
        while len(out) < count:
            s.set_phases([v if rng.random() < 0.5 else -v for v in range(1, variables.count + 1)])
            if not s.solve():
                break
            picks = variables.picks(s.get_model())
            out.append(picks)
            s.add_clause([-lit for lit in variables.literals(picks)])
    return out


def _tables(family, cnf, rng, per_claim=1, mutants=1, uniform=2):
    """Tables near every claim's boundary: models of each claim's clauses and of them all,
    single-choice mutants of each model, and uniformly random tables."""
    models = _models(cnf.formula(PROOF_OF), cnf.variables, rng, per_claim)
    for pid in PROOF_OF:
        models += _models(cnf.formula([pid]), cnf.variables, rng, per_claim)
    out = list(models)
    for picks in models:
        for _ in range(mutants):
            q = list(picks)
            c = rng.randrange(len(q))
            q[c] = rng.randrange(len(family.choices[c].options))
            out.append(q)
    out += [[rng.randrange(len(c.options)) for c in family.choices] for _ in range(uniform)]
    return out


@pytest.mark.parametrize("family, agreement", [
    (resolve_family("no-up"), "one-axis"),
    pytest.param(resolve_family("all"), "one-axis", marks=pytest.mark.slow),
    pytest.param(resolve_family("all"), "direction-only", marks=pytest.mark.slow),
    (UNTIED, "one-axis"),
    (UNTIED, "two-axis"),
])
def test_a_table_satisfies_the_clauses_exactly_when_prove_says_proven(family, agreement):
    cnf = proof_clauses(family, agreement)
    rng = random.Random(f"{family.name} {agreement}")
    seen = {pid: set() for pid in PROOF_OF}
    for picks in _tables(family, cnf, rng):
        verdicts = prove(family.table(picks), agreement=agreement)
        for pid, holds in cnf.proven(picks).items():
            assert holds == (verdicts[pid].status == "proven"), (pid, picks)
            seen[pid].add(holds)
    # Not a vacuous agreement: every claim with a model was seen proven, and some claim not.
    assert all(True in seen[pid] for pid in PROOF_OF if _models(cnf.formula([pid]), cnf.variables, rng, 1))
    assert any(False in answers for answers in seen.values())


def test_the_paper_table_is_proven_and_every_clause_is_an_argument_of_a_claim():
    family = resolve_family("no-up")
    cnf = compile_arguments(family)
    base = [c.options.index(family.base.moves[c.view]) for c in family.choices]
    assert all(cnf.proven(base).values())
    # P1e's patches read two views jointly: some clauses have two literals, none more.
    assert {len(c) for c in cnf.clauses["P1e"]} == {1, 2}
    assert max(len(c) for cs in cnf.clauses.values() for c in cs) == 2
    assert set(cnf.clauses) == {a for args in PROOF_OF.values() for a in args}
    assert set(CLAIMS) == set(PROOF_OF) == set(prove(family.base))


def test_a_view_outside_the_family_that_fails_empties_the_formula():
    # The base table below moves the empty view: P3's gathered half fails whatever the free view does.
    doc = {"name": "moves", "base": "paper", "mirror": True, "free": {"001000": ["SE", "S"]}}
    family = family_of(doc, "moves")
    moved = family.base.moves[:0] + (3,) + family.base.moves[1:]
    family = type(family)(family.name, type(family.base)("moved", moved), family.choices, True)
    cnf = compile_arguments(family)
    assert () in cnf.clauses["P3-gathered"]
    assert not any(cnf.proven([k]).get("P3") for k in range(2))


def _picks(family, table):
    """The options of ``table`` in ``family`` (every free view's move must be one of them)."""
    return [c.options.index(table.moves[c.view]) for c in family.choices]


@pytest.mark.parametrize("step", [7, pytest.param(1, marks=pytest.mark.slow)])
def test_every_single_view_mutant_of_algorithm_1_is_judged_as_prove_judges_it(step):
    from verifier.studies.mutants import single_view_mutants
    family = resolve_family("all")
    cnf = proof_clauses(family)
    mutants = [m for m in single_view_mutants(family.base) if m.view != 0][::step]
    answers = set()
    for mutant in mutants:
        verdicts = prove(mutant.table)
        for pid, holds in cnf.proven(_picks(family, mutant.table)).items():
            assert holds == (verdicts[pid].status == "proven"), (mutant.table.name, pid)
            answers.add((pid, holds))
    assert ("P3", True) in answers and ("P3", False) in answers


def test_the_clauses_do_not_depend_on_the_scheduler_or_multiplicity():
    # A local failure is judged under SSYNC whatever the run's scheduler; FSYNC and
    # --multiplicity only decide violated against inconclusive.
    family = resolve_family("no-up")
    cnf = proof_clauses(family)
    rng = random.Random(3)
    for picks in _models(cnf.formula(["P1"]), cnf.variables, rng, 3):
        table = family.table(picks)
        proven = {pid: v.status == "proven" for pid, v in prove(table).items()}
        for options in ({"scheduler": "fsync"}, {"multiplicity": True}):
            assert proven == {pid: v.status == "proven" for pid, v in prove(table, **options).items()}


def test_an_argument_whose_local_failure_the_clauses_do_not_know_is_refused(monkeypatch):
    # Its clauses would test the SSYNC check instead of its own failure: a table could come
    # out proven that verify prove does not prove.
    import verifier.studies.proof_clauses as pc
    from verifier.checking.scans import InternalError
    strange = pc.ARGUMENTS[-1]._replace(id="L7", fails=lambda ssync, patch: False)
    monkeypatch.setattr(pc, "ARGUMENTS", pc.ARGUMENTS + (strange,))
    with pytest.raises(InternalError, match="L7"):
        pc.compile_arguments(resolve_family("no-up"))
