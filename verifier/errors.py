"""Exit codes (docs/spec.md §9), the error types that the CLI turns into a one-line message (exit 2
for bad input, 3 for a search that did not finish), and the loss of a cluster worker
(which ends a run incomplete)."""

from enum import IntEnum

__all__ = ["ExitCode", "InputError", "TableError", "TraceError", "SearchIncomplete", "WorkerLost"]


class ExitCode(IntEnum):
    """Exit status of ``verify`` (docs/spec.md §9)."""

    HOLDS = 0
    VIOLATED = 1
    USAGE = 2
    INCOMPLETE = 3


class InputError(Exception):
    """Bad input from the user: the CLI prints the message on one line and exits 2."""


class TableError(InputError):
    """A rule table that cannot be read or is not a valid docs/spec.md §3 table; the message
    names the file (or other source) and the entry."""


class TraceError(InputError):
    """A file that cannot be read as a counterexample trace (docs/spec.md §8)."""


class SearchIncomplete(Exception):
    """A study that needed a complete search and did not get one (interrupted, a limit
    reached): the CLI prints ``incomplete: <message>`` and exits 3. A single run is not
    an error when incomplete: its result says ``incomplete``."""


class WorkerLost(Exception):
    """A cluster worker left during a search and it could not be started again
    (:mod:`verifier.checking.cluster`); the message names the worker and the n."""
