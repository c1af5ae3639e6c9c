"""Exhaustive model checker for oblivious robot gathering on the infinite triangular grid."""

__version__ = "0.1.0"
