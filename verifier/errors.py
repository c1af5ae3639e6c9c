"""Exit codes (SPEC §9), the error type that the CLI turns into a one-line message, and
the loss of a cluster worker (which ends a run incomplete)."""

from enum import IntEnum

__all__ = ["ExitCode", "InputError", "WorkerLost"]


class ExitCode(IntEnum):
    """Exit status of ``verify`` (SPEC §9)."""

    HOLDS = 0
    VIOLATED = 1
    USAGE = 2
    INCOMPLETE = 3


class InputError(Exception):
    """Bad input from the user: the CLI prints the message on one line and exits 2."""


class WorkerLost(Exception):
    """A cluster worker left during a search and it could not be started again
    (:mod:`verifier.cluster`); the message names the worker and the n."""
