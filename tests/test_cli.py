"""The command line's own surface: help that lists every option with its default, --version,
options a command would ignore refused, only accepted choices offered, one-line messages
for malformed arguments, and the line that says where the report went."""

import argparse
import importlib.metadata
import inspect
import json
import re

import pytest

import verifier
from verifier.cli import SUBCOMMANDS, cmd_check, common, main, subcommand, top_parser
from verifier.studies.promela import CONFIGURATION_SYNTAX


def _cli(capsys, *argv):
    """Exit status, stdout and stderr of ``verify ARGV``."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _parsers():
    """(name, parser, command) for ``verify --max-robots N`` and every subcommand."""
    yield "verify", top_parser(), cmd_check
    for name in SUBCOMMANDS:
        make_parser, command = subcommand(name)
        yield name, make_parser(), command


def _options(parser):
    """The optional actions but --help and --version (argparse's own)."""
    return [a for a in parser._actions if a.option_strings
            and not isinstance(a, (argparse._HelpAction, argparse._VersionAction))]


def _option_blocks(help_text: str) -> dict[str, str]:
    """An option's first option string -> its entry in the help, on one line."""
    blocks, current = {}, None
    for line in help_text.splitlines():
        start = re.match(r"  (-[-\w]+)", line)
        if start:
            current = start[1]
            blocks[current] = ""
        elif not line.startswith("   "):
            current = None
        if current:
            blocks[current] += " " + line.strip()
    return {key: " ".join(text.split()) for key, text in blocks.items()}


def _shown(default) -> str:
    return ",".join(default) if isinstance(default, (tuple, list)) else str(default)


# ---------------------------------------------------------------- help and version

def test_help_lists_the_check_options_and_the_commands(capsys):
    code, out, _ = _cli(capsys, "--help")
    assert code == 0
    for option in ("--max-robots N", "--algorithm", "--scheduler", "--report-dir", "--max-memory", "--version"):
        assert f"  {option}" in out
    for command in SUBCOMMANDS:
        assert re.search(rf"^  {command} ", out, re.MULTILINE), command
    assert "exit status:" in out and "help-check" not in out
    assert _cli(capsys, "--help-check") == (0, out, "")
    assert _cli(capsys, "-h") == (0, out, "")
    assert _cli(capsys) == (2, out, "")


@pytest.mark.parametrize("flag", ["--version", "-V"])
def test_version_prints_the_package_version(flag, capsys):
    assert _cli(capsys, flag) == (0, f"verify {importlib.metadata.version('verifier')}\n", "")


def test_version_falls_back_to_the_source_version(monkeypatch, capsys):
    def not_installed(name):
        raise importlib.metadata.PackageNotFoundError(name)
    monkeypatch.setattr(importlib.metadata, "version", not_installed)
    assert _cli(capsys, "--version") == (0, f"verify {verifier.__version__}\n", "")


def test_version_after_options_exits_0(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--max-robots", "3", "--version"])
    assert exc.value.code == 0 and capsys.readouterr().out == f"verify {importlib.metadata.version('verifier')}\n"


@pytest.mark.parametrize("name, parser, command", list(_parsers()), ids=lambda x: x if isinstance(x, str) else "")
def test_every_option_has_help_showing_its_default(name, parser, command):
    blocks = _option_blocks(parser.format_help())
    for action in _options(parser):
        assert action.help and action.help.strip(), (name, action.option_strings)
        block = blocks[action.option_strings[0]]
        if action.default not in (None, False):
            assert f"(default: {_shown(action.default)})" in block, (name, block)
        else:
            assert "(default: None)" not in block and "(default: False)" not in block, (name, block)


@pytest.mark.parametrize("name, parser, command", list(_parsers()), ids=lambda x: x if isinstance(x, str) else "")
def test_every_option_is_read_by_its_command(name, parser, command):
    # An option its command never reads would be accepted and ignored (the shared helpers of
    # verifier.cli.common read some for several commands).
    source = inspect.getsource(inspect.getmodule(command)) + inspect.getsource(common)
    for action in _options(parser) + [a for a in parser._actions if not a.option_strings]:
        assert f"args.{action.dest}" in source, (name, action.dest)


def test_an_option_synthesize_does_not_use_is_an_error(capsys):
    code, out, err = _cli(capsys, "synthesize", "--algorithm", "X", "--family", "no-up", "--max-robots", "2")
    assert (code, out) == (2, "") and err == "error: verify synthesize: unrecognized arguments: --algorithm X\n"


def test_animated_without_svg_is_an_error(capsys):
    code, out, err = _cli(capsys, "show", "trace.json", "--animated")
    assert (code, out) == (2, "") and err.count("\n") == 1 and "--svg" in err


@pytest.mark.parametrize("look", [(), ("--look", "interval"), ("--look", "sweep:N,NE,SE,S,SW,NW")])
def test_prove_refuses_async_with_the_reason_whatever_the_look(capsys, look):
    code, out, err = _cli(capsys, "prove", "--scheduler", "async", *look)
    assert (code, out) == (2, "") and err.count("\n") == 1
    assert "no cutoff arguments under async" in err and "composite view" in err and "stale view" in err


def test_prove_look_needs_async(capsys):
    code, out, err = _cli(capsys, "prove", "--look", "interval")
    assert (code, out) == (2, "") and "needs --scheduler async" in err and err.count("\n") == 1


# ---------------------------------------------------------------- malformed arguments

@pytest.mark.parametrize("command", ["graph", "export-promela"])
@pytest.mark.parametrize("config, message", [
    ("a,b", "'a' is not a whole number"),
    ("0,0;1,x", "'x' is not a whole number"),
    ("0,1", "'0,1': c + h is odd"),
    ("0,0;0,2,0", "'0,2,0': a vertex holds at least one robot"),
    ("0,0;", "'' is not c,h or c,h,count"),
    ("0,0;0,2,1,1", "'0,2,1,1' is not c,h or c,h,count"),
])
def test_a_malformed_config_is_named_in_one_line(command, config, message, capsys):
    code, out, err = _cli(capsys, command, "--config", config)
    assert (code, out) == (2, "")
    assert err == f"error: verify {command}: --config: {message} (expected {CONFIGURATION_SYNTAX})\n"


@pytest.mark.parametrize("argv, message", [
    (["--max-memory", "inf"], "argument --max-memory: 'inf' is not a size such as 16G or 500M"),
    (["--max-memory", "nan"], "argument --max-memory: 'nan' is not a size such as 16G or 500M"),
    (["--max-memory", "1e400"], "argument --max-memory: '1e400' is not a size such as 16G or 500M"),
    (["--max-memory", "0.1"], "argument --max-memory: '0.1' is not positive"),
    (["--max-states", "1_000"], "argument --max-states: '1_000' is not a whole number"),
    (["--jobs", "two"], "argument --jobs: 'two' is not a whole number"),
    (["--properties", ","], "argument --properties: ',' names no property"),
])
def test_a_malformed_value_is_one_line(argv, message, capsys):
    code, out, err = _cli(capsys, "--max-robots", "2", *argv)
    assert (code, out) == (2, "") and err.startswith(f"error: verify: {message}") and err.count("\n") == 1


def test_sizes_take_a_unit():
    parser = top_parser()
    assert parser.parse_args(["--max-robots", "2", "--max-memory", "1.5g"]).max_memory == 3 * 2**29
    assert parser.parse_args(["--max-robots", "2", "--max-memory", "500M"]).max_memory == 500 * 2**20
    assert parser.parse_args(["--max-robots", "2", "--max-memory", "4096"]).max_memory == 4096


# ---------------------------------------------------------------- where the report went

def test_a_run_ends_with_where_its_report_is(tmp_path, capsys):
    reports = tmp_path / "out"
    code, out, _ = _cli(capsys, "--max-robots", "3", "--report-dir", str(reports))
    assert code == 0 and out.splitlines()[-1] == f"report: {reports}/index.html"
    assert out.splitlines()[-2].startswith("Result: holds.") and (reports / "index.html").exists()
    code, out, _ = _cli(capsys, "--max-robots", "3", "--report-dir", str(reports), "--quiet")
    assert out.count("\n") == 1 and out.startswith("Result: holds.")
    code, out, _ = _cli(capsys, "--max-robots", "3", "--report-dir", str(reports), "--json")
    assert json.loads(out)["status"] == "holds"


def test_prove_ends_with_its_report_but_not_with_json(tmp_path, capsys):
    code, out, _ = _cli(capsys, "prove", "--report-dir", str(tmp_path))
    assert code == 0 and out.endswith(f"\nreport: {tmp_path}/prove.html\n") and (tmp_path / "prove.html").exists()
    code, out, _ = _cli(capsys, "prove", "--report-dir", str(tmp_path), "--json")
    assert json.loads(out)["algorithm"] == "paper"


# ---------------------------------------------------------------- wording

def test_impossibility_says_what_its_examples_are():
    found = verifier.impossibility()
    working = found.to_json()["working"]["one-axis"]
    assert f"\nThe first 3 of the {working} one-axis tables that gather (" in found.text()
