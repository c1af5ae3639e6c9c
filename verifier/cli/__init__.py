"""The ``verify`` command line (docs/spec.md §9 exit codes; stdout for results, stderr for progress).

One module per subcommand group; each command parses its arguments, calls the public
API (:mod:`verifier.api`; ``enumerate``, ``export-promela`` and ``graph``, which it does
not offer, the library modules) and prints. ``verify --max-robots N`` is
:mod:`verifier.cli.check`.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading

from ..check import interrupted
from ..errors import ExitCode, InputError, SearchIncomplete
from .check import _check_parser, cmd_check
from .common import EXIT_CODES_HELP, _trace_parser
from .graph import _graph_parser, cmd_graph
from .info import _enumerate_parser, _table_parser, cmd_enumerate, cmd_table
from .studies import (
    _impossibility_parser,
    _mutants_parser,
    _promela_parser,
    cmd_export_promela,
    cmd_impossibility,
    cmd_mutants,
)
from .proofs import _prove_parser, cmd_prove
from .synthesis import _synthesize_parser, cmd_synthesize
from .traces import _show_parser, cmd_replay, cmd_show

__all__ = ["main"]


SUBCOMMANDS = {
    "enumerate": (_enumerate_parser, cmd_enumerate),
    "table": (_table_parser, cmd_table),
    "replay": (lambda: _trace_parser("replay", "Re-execute a trace with the simple simulator; "
                                     "exit 0 only if it is legal and shows its violation."), cmd_replay),
    "show": (_show_parser, cmd_show),
    "mutants": (_mutants_parser, cmd_mutants),
    "impossibility": (_impossibility_parser, cmd_impossibility),
    "export-promela": (_promela_parser, cmd_export_promela),
    "graph": (_graph_parser, cmd_graph),
    "synthesize": (_synthesize_parser, cmd_synthesize),
    "prove": (_prove_parser, cmd_prove),
}


def _top_help() -> str:
    return ("usage: verify --max-robots N [options]   check every swarm of up to N robots\n"
            "       verify COMMAND [options]\n\n"
            "Exhaustive model checker for robot gathering on the triangular grid.\n\n"
            "commands:\n"
            "  enumerate   count initial configurations (verify enumerate --max-robots N)\n"
            "  table       show a rule table (verify table [--algorithm paper|FILE] [--json])\n"
            "  replay      re-execute a counterexample trace (verify replay TRACE.json)\n"
            "  show        print or draw a trace (verify show TRACE.json [--svg OUT.svg] [--html OUT.html])\n"
            "  mutants     check every single-view mutant (verify mutants --max-robots N)\n"
            "  impossibility  Theorem 1 over all 7^6 two-robot tables (verify impossibility [--json])\n"
            "  export-promela a Promela model of one configuration for SPIN (verify export-promela --config ...)\n"
            "  graph       one start's whole state graph, drawn or as GraphML/DOT (verify graph --config ...)\n"
            "  synthesize  every table of a family that works up to N (verify synthesize --family no-up --max-robots N)\n"
            "  prove       the local lemmas for every n, by cutoff arguments (verify prove [--json])\n\n"
            "Run 'verify --help-check' or 'verify COMMAND --help' for the options.\n\n" + EXIT_CODES_HELP)


#: The signals that stop a command as Ctrl-C (SIGINT) does: a batch system's walltime
#: (SLURM, CI runners send SIGTERM) and a closed terminal (SIGHUP).
STOP_SIGNALS = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP") if hasattr(signal, name))


def _interrupt(signum, frame):
    # A KeyboardInterrupt naming the signal: a run stops where Ctrl-C stops it, as
    # incomplete, and still writes its report.
    raise KeyboardInterrupt(signal.Signals(signum).name)


@contextlib.contextmanager
def _stop_signals_interrupt():
    """Within the block, :data:`STOP_SIGNALS` raise KeyboardInterrupt; the handlers before
    it are restored after it (``main`` is also called in-process, by tests and scripts).
    Handlers can be set only in the main thread; elsewhere the block changes nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {sig: signal.signal(sig, _interrupt) for sig in STOP_SIGNALS}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            # None: a handler not set from Python, which cannot be restored; the default is.
            signal.signal(sig, signal.SIG_DFL if handler is None else handler)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``verify``; returns the exit status (docs/spec.md §9). SIGTERM and
    SIGHUP stop it as SIGINT does: a run ends incomplete with its report, exit 3."""
    argv = sys.argv[1:] if argv is None else list(argv)
    with _stop_signals_interrupt():
        return _main(argv)


def _main(argv: list[str]) -> int:
    try:
        if not argv or argv[0] in ("-h", "--help"):
            print(_top_help())
            return ExitCode.HOLDS if argv else ExitCode.USAGE
        if argv[0] == "--help-check":
            _check_parser().print_help()
            return ExitCode.HOLDS
        if argv[0].startswith("-"):
            return int(cmd_check(_check_parser().parse_args(argv)))
        if argv[0] not in SUBCOMMANDS:
            raise InputError(f"verify: unknown command {argv[0]!r} (try 'verify --help')")
        make_parser, command = SUBCOMMANDS[argv[0]]
        return int(command(make_parser().parse_args(argv[1:])))
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return ExitCode.USAGE
    except SearchIncomplete as exc:
        print(f"incomplete: {exc}", file=sys.stderr)
        return ExitCode.INCOMPLETE
    except KeyboardInterrupt as exc:
        print(f"incomplete: {interrupted(exc)}", file=sys.stderr)
        return ExitCode.INCOMPLETE
    except BrokenPipeError:
        return ExitCode.HOLDS
    except (FileNotFoundError, NotADirectoryError, IsADirectoryError, PermissionError) as exc:
        # A report directory or output file that cannot be written (reading is checked
        # where files are read, with messages of their own).
        print(f"error: {exc.filename}: {exc.strerror}", file=sys.stderr)
        return ExitCode.USAGE
