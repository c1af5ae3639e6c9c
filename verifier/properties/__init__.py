"""What is checked: the catalog of properties (docs/spec.md §7) with, for each, every place
that implements it, the local predicates of the paper's lemmas on one round, and the
global checks (Lemma 7's bounding polygon, Theorem 2's livelock freedom, the follow-up's
fixed gathering point)."""

__all__ = ["catalog", "local", "polygon", "livelock", "gathering_point"]
