"""Certificates of ``verify prove --certificate FILE``: what the arguments of
:mod:`verifier.studies.locality` checked, written so that
:mod:`verifier.studies.certificate_check` can re-validate it without this package's
patch generators (docs/proofs.md, "Certificates").

A certificate holds the rule table (its 64 moves and their SHA-256), the scheduler, the
agreement and whether several robots on a vertex start; then for each claim of
:func:`verifier.studies.locality.prove` its status, its premises and what its argument
read:

- a **patch argument** lists each patch, its robots as ``[c, h, frame, count, activated,
  of interest]``, whether it holds two robots on a vertex, and its outcome (``holds``,
  ``fails`` locally, or ``counterexample``: :func:`~verifier.studies.locality.outcome`).
  An argument of more than :data:`EXPLICIT_LIMIT` patches (P1e and P1 with explicit
  frames) records their count and the SHA-256 of their canonical listing
  (:func:`canonical_listing`) instead, and lists explicitly only the patches whose
  outcome is not ``holds``;
- **P2** lists each (half-plane, slack set, view, frame) case of its condition with its
  outcome, and the patch of each case that moves across;
- the **chains** (P3-livelock's potential, P4, P3 from its halves, P5's cone) name their
  premises;
- **P4's lower bound** lists every parametric witness (a line of robots in one direction)
  with the patch of each of its robot types (anchor, middle, far end: every robot
  activated, in the first frame), the moves the witness allows and whether the type makes one,
  and the bound (``n-1``) when some witness holds.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from ..errors import InputError
from ..models.fsync import FsyncModel
from ..models.ssync import SsyncModel
from ..traces.provenance import table_digest
from ..world.configuration import FRAME_NAMES
from ..world.grid import MOVE_NAMES, view_key
from ..world.rules import RuleTable, table_document
from .locality import (
    ARGUMENTS,
    HALF_PLANES,
    POTENTIALS,
    WITNESSES,
    Patch,
    Verdict,
    escapes,
    outcome,
    plane_cases,
    witness_cases,
)

__all__ = ["FORMAT", "EXPLICIT_LIMIT", "canonical_listing", "certificate", "write_certificate",
           "check_certificate_path"]

#: The certificate format's version (the document's ``certificate`` field): 2 adds P4's
#: witnesses and P5's cone.
FORMAT = 2
#: The most patches an argument lists one by one; above it, their count and a digest.
EXPLICIT_LIMIT = 5000
#: The arguments whose two robots of interest are groups 0 and 1 (an edge); elsewhere the
#: robots of interest are those on the patch's vertex (0, 0).
_EDGE_ARGUMENTS = ("P1e", "P1")


def _rows(argument_id: str, patch: Patch) -> list[list]:
    """A patch's robots, ``[c, h, frame, count, activated, of interest]`` per group."""
    activated = dict(patch.action)
    return [[c, h, FRAME_NAMES[f], k, activated.get(i, 0),
             (c, h) == (0, 0) or (argument_id in _EDGE_ARGUMENTS and i == 1)]
            for i, (c, h, f, k) in enumerate(patch.groups)]


def canonical_listing(patches) -> str:
    """The canonical listing of patches ``(robots, several)``: one compact JSON line
    ``[sorted robots, several]`` per patch, lines sorted; its SHA-256 is what a certificate
    records for an argument of more than :data:`EXPLICIT_LIMIT` patches."""
    lines = sorted(json.dumps([sorted(robots), several], separators=(",", ":")) for robots, several in patches)
    return "".join(line + "\n" for line in lines)


def _argument_record(argument, verdict: Verdict, ssync, model, limit: int) -> dict:
    patches = list(argument.patches(ssync.frames))
    listed = [{"robots": _rows(argument.id, p), "several": p.several, "outcome": outcome(argument, ssync, model, p)}
              for p in patches]
    record = {"status": verdict.status, "method": "patches", "premises": list(argument.premises),
              "cutoff": verdict.cutoff, "count": len(listed)}
    if len(listed) <= limit:
        return record | {"listing": "explicit", "patches": listed}
    digest = hashlib.sha256(canonical_listing((p["robots"], p["several"]) for p in listed).encode()).hexdigest()
    return record | {"listing": "sha256", "sha256": digest,
                     "patches": [p for p in listed if p["outcome"] != "holds"]}


def _polygon_record(verdict: Verdict, ssync, model) -> dict:
    cases = []
    for plane in HALF_PLANES:
        for cells, view, f, patch in plane_cases(ssync, plane):
            case = {"plane": plane.id, "beyond": [MOVE_NAMES[d] for d in sorted(cells)], "view": view_key(view),
                    "frame": FRAME_NAMES[f], "outcome": "holds"}
            if patch is not None:
                case["outcome"] = "counterexample" if escapes(model, patch, plane) else "fails"
                case["robots"] = _rows("P2", patch)
            cases.append(case)
    return {"status": verdict.status, "method": "half-planes", "premises": [], "cutoff": verdict.cutoff,
            "count": len(cases), "parts": verdict.parts, "cases": cases}


def _witness_record(verdict: Verdict, ssync) -> dict:
    """P4's lower bound: every witness of :data:`~verifier.studies.locality.WITNESSES`, each
    robot type's patch (every robot activated: one FSYNC round), the moves it allows and
    whether the robot makes one."""
    witnesses = []
    for witness in WITNESSES:
        types = [{"type": name, "robots": _rows("P4", patch), "allowed": [MOVE_NAMES[m] for m in allowed],
                  "outcome": "holds" if holds else "fails"}
                 for name, patch, allowed, holds in witness_cases(ssync, witness)]
        witnesses.append({"id": witness.id, "direction": MOVE_NAMES[witness.direction], "types": types})
    return {"lower_bound": verdict.lower, "witnesses": witnesses}


def _chain_record(pid: str, verdict: Verdict) -> dict:
    record = {"status": verdict.status, "premises": list(verdict.premises)}
    if pid == "P3-livelock":
        found = next((p for p in POTENTIALS if p.premises == verdict.premises), None)
        return record | {"method": "potential", "potential": found.id if found else None}
    if pid == "P4":
        return record | {"method": "chain", "bound": verdict.bound}
    if pid == "P3":
        return record | {"method": "halves"}
    if pid == "P5":
        return record | {"method": "cone"}
    raise ValueError(f"no certificate record for {pid}")


def certificate(table: RuleTable, verdicts: dict[str, Verdict], *, scheduler: str, agreement: str,
                multiplicity: bool, limit: int = EXPLICIT_LIMIT) -> dict:
    """The certificate of :func:`verifier.studies.locality.prove`'s ``verdicts`` for
    ``table`` under the setting they were proven in; ``limit`` is the most patches an
    argument lists one by one."""
    ssync = SsyncModel(table, agreement, symmetry=False)
    model = ssync if scheduler == "ssync" else FsyncModel(table, agreement, symmetry=False)
    arguments = {a.id: a for a in ARGUMENTS}
    claims = {}
    for pid, verdict in verdicts.items():
        if pid in arguments:
            claims[pid] = _argument_record(arguments[pid], verdict, ssync, model, limit)
        elif pid == "P2":
            claims[pid] = _polygon_record(verdict, ssync, model)
        else:
            claims[pid] = _chain_record(pid, verdict)
    claims["P4"] |= _witness_record(verdicts["P4"], ssync)
    return {"certificate": FORMAT, "algorithm": table.name, "table": table_document(table),
            "table_sha256": table_digest(table), "scheduler": scheduler, "agreement": agreement,
            "multiplicity": multiplicity, "frames": [FRAME_NAMES[f] for f in ssync.frames], "claims": claims}


def write_certificate(doc: dict, path: str | Path) -> None:
    """Write a certificate as compact JSON (one line: P1e's patches alone are 2,304 for the
    paper's table, and indenting them would triple the file).

    An existing file is replaced only when it is a certificate (a JSON object with the
    ``certificate`` tag): a file the tool did not write is never overwritten.

    Raises
    ------
    InputError
        ``path`` holds something else.
    """
    path = Path(path)
    check_certificate_path(path)
    path.write_text(json.dumps(doc, separators=(",", ":")) + "\n", encoding="utf-8")


def check_certificate_path(path: str | Path) -> None:
    """Refuse (``InputError``) a path that holds a file other than a certificate: checked by
    ``verify prove --certificate`` before it proves anything, and again when it writes."""
    path = Path(path)
    if path.exists() and not _is_certificate(path):
        raise InputError(f"{path} exists and is not a certificate verify wrote: choose another file")


def _is_certificate(path: Path) -> bool:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return False
    return isinstance(doc, dict) and "certificate" in doc
