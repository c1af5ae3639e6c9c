"""Studies built on checking: single-view mutants, Theorem 1's impossibility, synthesis of
rule tables, cutoff proofs of the local lemmas for every n, Promela export, one
start's whole state graph, and simulations of large swarms."""

__all__ = ["mutants", "impossibility", "synthesize", "locality", "certificate", "certificate_check", "promela",
           "state_graph", "simulate"]
