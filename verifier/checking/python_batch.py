"""The python engine's batch: explore from some initial configurations with the readable
explorer (:func:`verifier.explore.explore` over the scheduler models) and scan the graph
for every wanted property. It is the oracle that :mod:`verifier.checking.compiled_batch`
is tested against."""

from __future__ import annotations

import hashlib

import numpy as np

from ..explore import explore
from .scans import Finder, batch_epochs, scan_gathering, scan_livelock, scan_polygon, scan_states
from .spec import BatchResult, RunSpec

__all__ = ["check_batch", "state_digests"]


def state_digests(states) -> np.ndarray:
    """A 128-bit digest (two uint64) of each python state's ``repr``: distinct states
    collide with probability below 2**-64 for the largest runs (10**9 states)."""
    out = np.zeros((len(states), 2), dtype=np.uint64)
    for i, state in enumerate(states):
        out[i] = np.frombuffer(hashlib.blake2b(repr(state).encode(), digest_size=16).digest(), dtype=np.uint64)
    return out


def check_batch(spec: RunSpec, n: int, initial: list, wanted: frozenset, epochs_blocked: bool) -> BatchResult:
    """Explore from ``initial`` (states of ``n`` robots) in one thread and check every wanted property."""
    model = spec.model()
    graph = explore(model, initial, spec.limits)
    finder = Finder(wanted, model, n)
    scan_states(finder, model, graph)
    if finder.want("P2"):
        scan_polygon(finder, model, graph)
    if finder.want("P5"):
        scan_gathering(finder, model, graph)
    if "P3" in finder.wanted:
        scan_livelock(finder, model, graph)
    sizes = (len(graph.states), graph.transitions)
    digests = state_digests(graph.states)
    epochs = None
    if spec.measure_epochs and not epochs_blocked:
        del graph  # the epoch graph is the larger one; let the state graph go first
        epochs = batch_epochs(finder, model, initial, n, spec.limits)
    return BatchResult(len(initial), *sizes, finder.found, epochs, digests)
