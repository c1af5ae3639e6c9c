"""A Promela model of one initial configuration under SSYNC, for SPIN.

This is how robot algorithms are usually model-checked by hand in this field:
labelled robots in absolute coordinates, every round a non-empty subset chosen
nondeterministically, every activated robot looking at the same configuration,
and the property asserted after each round. It checks P1 (connectivity) and that
a gathered configuration stays gathered, so SPIN's verdict and state count can
be set beside ours (``bench/spin.py``). Only frame-invariant tables are
exported: a frame per robot would be one more nondeterministic choice.
"""

from __future__ import annotations

import re

from ..world.grid import OFFSETS
from ..world.rules import RuleTable

__all__ = ["promela_model", "parse_configuration"]


#: How a configuration is written, for the messages of :func:`parse_configuration`.
CONFIGURATION_SYNTAX = "c,h pairs with c + h even, each optionally c,h,count, such as 0,0;0,2;1,1"


def parse_configuration(text: str) -> list[tuple[int, int]]:
    """``"c,h;c,h,k;..."``: vertices (doubled coordinates), optionally with a robot count.

    Raises
    ------
    ValueError
        One line naming the entry that is not so written.
    """
    robots = []
    for part in text.split(";"):
        fields = part.split(",")
        if len(fields) not in (2, 3):
            raise ValueError(f"{part!r} is not c,h or c,h,count (expected {CONFIGURATION_SYNTAX})")
        for field in fields:
            if not re.fullmatch(r"\s*-?[0-9]+\s*", field):
                raise ValueError(f"{field.strip()!r} is not a whole number (expected {CONFIGURATION_SYNTAX})")
        c, h, *count = map(int, fields)
        if (c + h) % 2:
            raise ValueError(f"{part!r}: c + h is odd (expected {CONFIGURATION_SYNTAX})")
        if count and count[0] < 1:
            raise ValueError(f"{part!r}: a vertex holds at least one robot (expected {CONFIGURATION_SYNTAX})")
        robots += [(c, h)] * (count[0] if count else 1)
    return robots


def promela_model(table: RuleTable, robots: list[tuple[int, int]]) -> str:
    """The Promela text; robot ``i`` starts on ``robots[i]``."""
    n = len(robots)
    init = "\n".join(f"    c[{i}] = {c}; h[{i}] = {h};" for i, (c, h) in enumerate(robots))
    rules = "\n".join(f"    table[{v}] = {m};" for v, m in enumerate(table.moves))
    offsets = "\n".join(f"    dc[{d}] = {dc}; dh[{d}] = {dh};" for d, (dc, dh) in enumerate(OFFSETS))
    return f"""/* {table.name}: {n} robots under SSYNC, written by verify export-promela. */
#define N {n}
byte table[64];
int c[N];
int h[N];
byte move[N];
bool gathered;
active proctype rounds() {{
  byte i, j, d, view, reach, top, queue[N];
  int chosen;
  int dc[7], dh[7];
  bool seen[N];
  d_step {{
{init}
{rules}
{offsets}
  }};
  do
  :: d_step {{
       /* every robot looks at the same configuration */
       i = 0;
       do
       :: i < N ->
          view = 0; j = 0;
          do
          :: j < N ->
             d = 0;
             do
             :: d < 6 ->
                if
                :: c[j] - c[i] == dc[d] && h[j] - h[i] == dh[d] -> view = view | (1 << d)
                :: else -> skip
                fi;
                d++
             :: else -> break
             od;
             j++
          :: else -> break
          od;
          move[i] = table[view];
          i++
       :: else -> break
       od;
       gathered = true; i = 1;
       do
       :: i < N -> gathered = gathered && c[i] == c[0] && h[i] == h[0]; i++
       :: else -> break
       od
     }};
     /* a gathered configuration stays gathered */
     i = 0;
     do
     :: i < N -> assert(!gathered || move[i] == 6); i++
     :: else -> break
     od;
     /* the scheduler picks a non-empty subset of robots */
     chosen = 0; i = 0;
     do
     :: i < N ->
        if
        :: chosen = chosen | (1 << i)
        :: skip
        fi;
        i++
     :: else -> break
     od;
     /* the empty choice stands for {{robot 0}}, a subset already generated, so that no
        branch blocks (SPIN would report a blocked branch as an invalid end state) */
     if
     :: chosen == 0 -> chosen = 1
     :: else -> skip
     fi;
     d_step {{
       i = 0;
       do
       :: i < N ->
          if
          :: chosen & (1 << i) -> c[i] = c[i] + dc[move[i]]; h[i] = h[i] + dh[move[i]]
          :: else -> skip
          fi;
          i++
       :: else -> break
       od;
       /* P1: the visibility graph stays connected (breadth first from robot 0) */
       i = 0;
       do
       :: i < N -> seen[i] = false; i++
       :: else -> break
       od;
       seen[0] = true; queue[0] = 0; reach = 1; top = 0;
       do
       :: top < reach ->
          i = queue[top]; top++; j = 0;
          do
          :: j < N ->
             if
             :: !seen[j] && ((c[j] == c[i] && h[j] == h[i])
                             || (c[j] - c[i] == 0 && (h[j] - h[i] == 2 || h[j] - h[i] == -2))
                             || ((c[j] - c[i] == 1 || c[j] - c[i] == -1) && (h[j] - h[i] == 1 || h[j] - h[i] == -1))) ->
                seen[j] = true; queue[reach] = j; reach++
             :: else -> skip
             fi;
             j++
          :: else -> break
          od
       :: else -> break
       od;
       assert(reach == N)
     }}
  od
}}
"""
