"""Counterexample traces as documents (docs/spec.md §8): building and loading them, their
provenance, and replaying them independently of every explorer."""

__all__ = ["document", "provenance", "replay"]
