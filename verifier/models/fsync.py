"""The fully synchronous scheduler (docs/spec.md §5 ``fsync``): every robot is activated every round.

The model is :class:`verifier.models.ssync.SsyncModel` with one successor per state: the
round that activates everybody. A cycle of such rounds is followed by the only
schedule there is, which activates every robot every round, so every cycle
among non-gathered states is a livelock; under FSYNC an epoch is a round.
"""

from __future__ import annotations

from ..world.grid import STAY
from .ssync import SsyncModel

__all__ = ["FsyncModel"]


class FsyncModel(SsyncModel):
    scheduler = "fsync"

    @staticmethod
    def everybody(state):
        return tuple((i, g[3]) for i, g in enumerate(state))

    def successors(self, state):
        moves = self.moves(state)
        if all(m == STAY for m in moves):
            return []
        action = self.everybody(state)
        nxt, transform = self.canonical(self.after(state, moves, action))
        return [((action, transform), nxt)]

    def witness_action(self, state, group: int):
        """The only round there is activates ``group`` together with everybody else."""
        return self.everybody(state)

    def fair_cycle(self, members, swarm):
        """Follow the deterministic run from the labelled robots until a configuration repeats."""
        swarm = swarm.copy()
        everyone = list(range(len(swarm.positions)))
        seen: dict = {}
        rounds = []
        while True:
            h0, c0 = min((h, c) for c, h in swarm.positions)
            key = tuple((c - c0, h - h0) for c, h in swarm.positions)
            if key in seen:
                k = seen[key]
                return rounds[:k], rounds[k:]
            seen[key] = len(rounds)
            swarm.step(self.table, everyone)
            rounds.append(tuple(everyone))
