"""Exit codes (SPEC §9) and the one error type that the CLI turns into a one-line message."""

from enum import IntEnum

__all__ = ["ExitCode", "InputError"]


class ExitCode(IntEnum):
    """Exit status of ``verify`` (SPEC §9)."""

    HOLDS = 0
    VIOLATED = 1
    USAGE = 2
    INCOMPLETE = 3


class InputError(Exception):
    """Bad input from the user: the CLI prints the message on one line and exits 2."""
