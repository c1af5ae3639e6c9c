"""Theorem 1 by exhaustion: two adjacent robots with 1-hop vision cannot gather under FSYNC
unless they agree on the orientation of an axis.

Two robots that see each other have, between them, only the six views with one
occupied neighbour, so an algorithm for them is a choice of one of 7 moves for
each of those views (the empty view stays): 7^6 = 117,649 tables. A table
*works* for an agreement level if, for every pair of frames the adversary may
give the two robots and every relative position, the FSYNC run gathers them.
The run of two robots is a walk on their relative position: it gathers, or
leaves distance 1 (disconnection), or within six rounds revisits a position
(a cycle it never leaves), so seven rounds decide it. All tables are run at
once with numpy.
"""

from __future__ import annotations

from itertools import product

import numpy as np

from ..world.grid import AGREEMENT_FRAMES, FRAMES, MOVE_NAMES, OFFSETS, STAY, view_key

__all__ = ["all_tables", "run_case", "impossibility", "TOTAL_TABLES"]

TOTAL_TABLES = 7 ** 6
_GATHERED, _APART = 6, 7


def all_tables() -> np.ndarray:
    """Every table as a row of six moves: entry ``d`` is the move for "only ``d`` occupied"."""
    return np.array(list(product(range(7), repeat=6)), dtype=np.int8)


def _direction_lookup():
    lookup = np.full((9, 17), _APART, dtype=np.int8)
    for d in range(6):
        dc, dh = OFFSETS[d]
        lookup[dc + 4, dh + 8] = d
    lookup[4, 8] = _GATHERED
    return lookup


_LOOKUP = _direction_lookup()
_DC = np.array([o[0] for o in OFFSETS], dtype=np.int16)
_DH = np.array([o[1] for o in OFFSETS], dtype=np.int16)


def _perm(frame: str) -> np.ndarray:
    return np.array(list(FRAMES[frame]) + [STAY], dtype=np.int8)


def run_case(tables: np.ndarray, frame_a: str, frame_b: str, start: int) -> np.ndarray:
    """Outcome per table of the FSYNC run with robot B at direction ``start`` of robot A:
    0 gathered, 1 disconnected, 2 cycle."""
    pa, pb = _perm(frame_a), _perm(frame_b)
    count = len(tables)
    dc = np.full(count, OFFSETS[start][0], dtype=np.int16)
    dh = np.full(count, OFFSETS[start][1], dtype=np.int16)
    outcome = np.full(count, 2, dtype=np.int8)
    live = np.ones(count, dtype=bool)
    rows = np.arange(count)
    for _ in range(7):
        d = _LOOKUP[np.clip(dc + 4, 0, 8), np.clip(dh + 8, 0, 16)].astype(np.int64)
        far = (np.abs(dc) > 4) | (np.abs(dh) > 8)
        d[far] = _APART
        outcome[live & (d == _GATHERED)] = 0
        outcome[live & (d == _APART)] = 1
        live &= d < 6
        if not live.any():
            break
        dl = np.where(live, d, 0)
        # A sees B in direction d, B sees A in direction d + 3; each looks through its
        # frame, applies the table, and maps the move back.
        move_a = pa[tables[rows, pa[dl]]]
        move_b = pb[tables[rows, pb[(dl + 3) % 6]]]
        dc = np.where(live, dc + _DC[move_b] - _DC[move_a], dc)
        dh = np.where(live, dh + _DH[move_b] - _DH[move_a], dh)
    return outcome


def impossibility(examples_per_level: int = 3) -> dict:
    """Count the working tables of each agreement level; the examples are, per level, the
    first ``examples_per_level`` failing tables (with the case that fails each) and the
    first ``examples_per_level`` working ones."""
    tables = all_tables()
    working, examples = {}, []
    for level in ("direction-only", "one-axis", "two-axis"):
        frames = AGREEMENT_FRAMES[level]
        first_failure = np.full(len(tables), -1, dtype=np.int64)
        failure_kind = np.zeros(len(tables), dtype=np.int8)
        cases = [(fa, fb, d) for fa in frames for fb in frames for d in range(6)]
        for k, (fa, fb, d) in enumerate(cases):
            # Only the tables no earlier case failed (a table's first failing case is the
            # one reported): after a few cases few are left, which makes the study ~20x faster.
            alive = np.flatnonzero(first_failure < 0)
            outcome = run_case(tables[alive], fa, fb, d)
            failed = outcome != 0
            first_failure[alive[failed]] = k
            failure_kind[alive[failed]] = outcome[failed]
        ok = first_failure < 0
        working[level] = int(ok.sum())
        for t in np.flatnonzero(~ok)[:examples_per_level]:
            fa, fb, d = cases[first_failure[t]]
            examples.append({"agreement": level, "table": _table_doc(tables[t]), "works": False,
                             "frames": [fa, fb], "start": MOVE_NAMES[d],
                             "failure": "disconnection" if failure_kind[t] == 1 else "cycle"})
        for t in np.flatnonzero(ok)[:examples_per_level]:
            examples.append({"agreement": level, "table": _table_doc(tables[t]), "works": True})
    return {"total_tables": len(tables), "working": working, "examples": examples,
            "theorem_1_confirmed": working["direction-only"] == 0}


def _table_doc(row) -> dict:
    """The six views (only one neighbour occupied) and their moves, as docs/spec.md §3 keys."""
    return {view_key(1 << d): MOVE_NAMES[int(row[d])] for d in range(6)}
