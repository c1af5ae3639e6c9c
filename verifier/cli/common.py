"""What the subcommands share: the one-line argparse, argument types, progress bars."""

from __future__ import annotations

import argparse
import sys

from tqdm import tqdm

from ..batches import ENGINES, MODELS
from ..errors import InputError
from ..grid import AGREEMENT_FRAMES
from ..properties import PROPERTY_IDS
from ..report_folder import MANIFEST, ReportFolder, check_folder_name

EXIT_CODES_HELP = """exit status:
  0  every checked property holds over the complete search
  1  a property is violated (counterexample written)
  2  usage or input error
  3  incomplete search (interrupted or a limit reached)"""


MAX_ROBOTS = 31


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line (docs/spec.md §9: exit 2, no traceback)."""

    def error(self, message):
        raise InputError(f"{self.prog}: {message}")


def _robot_count(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if not 1 <= n <= MAX_ROBOTS:
        raise argparse.ArgumentTypeError(f"{n} is outside 1..{MAX_ROBOTS}")
    return n


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is not positive")
    return value


def _memory(text: str) -> int:
    units = {"K": 2**10, "M": 2**20, "G": 2**30}
    scale = units.get(text[-1:].upper(), 1)
    digits = text[:-1] if scale > 1 else text
    try:
        value = float(digits)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a size such as 16G or 500M") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not positive")
    return int(value * scale)


def _property_list(text: str) -> tuple[str, ...]:
    wanted = tuple(p.strip() for p in text.split(",") if p.strip())
    unknown = [p for p in wanted if p not in PROPERTY_IDS]
    if unknown or not wanted:
        raise argparse.ArgumentTypeError(
            f"unknown property {unknown[0] if unknown else text!r} (known: {', '.join(PROPERTY_IDS)})")
    return tuple(p for p in PROPERTY_IDS if p in wanted)


def _folder_name(text: str) -> str:
    try:
        return check_folder_name(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _report_options(p, what: str) -> None:
    """``--report-dir`` and ``--force`` (:mod:`verifier.report_folder`)."""
    p.add_argument("--report-dir", type=_folder_name, default="reports", metavar="DIR",
                   help=f"write {what} into DIR (default: reports), listed in DIR/{MANIFEST}; the files "
                        f"this command wrote there last time and not now are removed, no others")
    p.add_argument("--force", action="store_true",
                   help=f"write into DIR even though it holds files and no {MANIFEST} (refused "
                        f"otherwise): files of the same names are overwritten, none is deleted")


def _check_report_folder(args, writer: str) -> None:
    """Refuse a report folder that cannot be written before the run, not after it."""
    ReportFolder(args.report_dir, writer, force=args.force).check()


def _progress(desc: str):
    return tqdm(desc=desc, unit=" configs", unit_scale=True, disable=None, file=sys.stderr,
                leave=False)




def _trace_parser(name: str, text: str) -> _Parser:
    p = _Parser(prog=f"verify {name}", description=text)
    p.add_argument("trace", metavar="TRACE.json")
    return p


def _model_options(p, properties_help: str, engine_help: str):
    """The options that say what is checked: robots, algorithm, scheduler, agreement,
    multiplicity, properties, engine (``verify`` and ``verify mutants``)."""
    p.add_argument("--max-robots", type=_robot_count, required=True, metavar="N")
    p.add_argument("--algorithm", default="paper", metavar="paper|FILE.json")
    p.add_argument("--scheduler", default="ssync", choices=tuple(MODELS))
    p.add_argument("--agreement", default="one-axis", choices=tuple(AGREEMENT_FRAMES))
    p.add_argument("--multiplicity", action="store_true",
                   help="also start from n robots on k < n vertices (every vertex holding one or more)")
    p.add_argument("--properties", type=_property_list, default=PROPERTY_IDS, metavar="P1,P2,...",
                   help=f"check only these ({','.join(PROPERTY_IDS)}); {properties_help}")
    p.add_argument("--engine", default="compiled", choices=ENGINES, help=engine_help)
