"""The ``verify`` command line (docs/spec.md §9 exit codes; stdout for results, stderr for progress).

One module per subcommand group; each command parses its arguments, calls the public
API (:mod:`verifier.api`; ``enumerate``, ``export-promela`` and ``graph``, which it does
not offer, the library modules) and prints. ``verify --max-robots N`` is
:mod:`verifier.cli.check`.
"""

from __future__ import annotations

import importlib
import sys

from ..errors import ExitCode, InputError, SearchIncomplete
from .check import _check_parser, cmd_check
from .common import EXIT_CODES_HELP, _trace_parser

__all__ = ["main"]


def _replay_parser():
    return _trace_parser("replay", "Re-execute a trace with the simple simulator; "
                         "exit 0 only if it is legal and shows its violation.")


#: Each subcommand's module (in this package), parser and command, imported only when that
#: subcommand runs: ``verify --max-robots N`` does not pay for networkx, pysat and the studies.
SUBCOMMANDS = {
    "enumerate": ("info", "_enumerate_parser", "cmd_enumerate"),
    "table": ("info", "_table_parser", "cmd_table"),
    "replay": ("traces", _replay_parser, "cmd_replay"),
    "show": ("traces", "_show_parser", "cmd_show"),
    "mutants": ("studies", "_mutants_parser", "cmd_mutants"),
    "impossibility": ("studies", "_impossibility_parser", "cmd_impossibility"),
    "export-promela": ("studies", "_promela_parser", "cmd_export_promela"),
    "graph": ("graph", "_graph_parser", "cmd_graph"),
    "synthesize": ("synthesis", "_synthesize_parser", "cmd_synthesize"),
    "prove": ("proofs", "_prove_parser", "cmd_prove"),
}


def _subcommand(name: str):
    """The parser factory and the command function of subcommand ``name`` (its module imported)."""
    module, parser, command = SUBCOMMANDS[name]
    module = importlib.import_module(f".{module}", __name__)
    return (parser if callable(parser) else getattr(module, parser)), getattr(module, command)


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


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``verify``; returns the exit status (docs/spec.md §9)."""
    argv = sys.argv[1:] if argv is None else list(argv)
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
        make_parser, command = _subcommand(argv[0])
        return int(command(make_parser().parse_args(argv[1:])))
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return ExitCode.USAGE
    except SearchIncomplete as exc:
        print(f"incomplete: {exc}", file=sys.stderr)
        return ExitCode.INCOMPLETE
    except KeyboardInterrupt:
        print("incomplete: interrupted", file=sys.stderr)
        return ExitCode.INCOMPLETE
    except BrokenPipeError:
        return ExitCode.HOLDS
    except (FileNotFoundError, NotADirectoryError, IsADirectoryError, PermissionError) as exc:
        # A report directory or output file that cannot be written (reading is checked
        # where files are read, with messages of their own).
        print(f"error: {exc.filename}: {exc.strerror}", file=sys.stderr)
        return ExitCode.USAGE
