"""The documentation: the mkdocs site builds with every link, anchor and docstring resolving;
README.md stays a front page whose links work on GitHub; the CLI reference lists every option
``verify --help`` lists; the API page documents every public name."""

import contextlib
import importlib
import importlib.util
import io
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import verifier
from verifier.cli import SUBCOMMANDS, main

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
DOCS = ROOT / "docs"

#: Inline links and images, ``[text](target)`` and ``![alt](target "title")``, and reference
#: definitions, ``[label]: target``.
_LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)|^\s*\[[^\]]+\]:\s*(\S+)", re.M)
_FENCE = re.compile(r"^```[^\n]*\n(.*?)^```", re.M | re.S)


def _needs_docs_tools():
    for module in ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python"):
        if importlib.util.find_spec(module.split(".")[0]) is None or importlib.util.find_spec(module) is None:
            pytest.skip(f"{module} is not installed: pip install -e '.[docs]'")


def test_the_site_builds_strictly(tmp_path):
    _needs_docs_tools()
    # NO_MKDOCS_2_WARNING: mkdocs-material's notice about MkDocs 2, not a warning of the build.
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(tmp_path / "site")],
                          cwd=ROOT, env=env, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stdout + done.stderr
    assert (tmp_path / "site" / "api" / "index.html").read_text(encoding="utf-8").count('id="verifier.') > 18


def _relative_links(text: str) -> list[str]:
    targets = [inline or reference for inline, reference in _LINK.findall(text)]
    return [t for t in targets if not re.match(r"[a-z][a-z0-9+.-]*:", t) and not t.startswith("#")]


def test_every_relative_link_of_the_readme_names_a_file_of_the_repository():
    # GitHub shows README.md outside the site, so its links are paths in the repository.
    links = _relative_links(README.read_text(encoding="utf-8"))
    assert "docs/guide.md" in links and "docs/counterexample-livelock.svg" in links
    for link in links:
        path = (ROOT / link.split("#", 1)[0]).resolve()
        assert path.is_relative_to(ROOT) and path.exists(), f"README.md links to {link}, which is not there"


def test_link_finder_sees_inline_links_images_and_references():
    text = "[a](docs/a.md#x) ![b](b.svg \"t\") [c](https://e.org) [d](#top)\n[e]: docs/e.md\n"
    assert _relative_links(text) == ["docs/a.md#x", "b.svg", "docs/e.md"]


def test_the_readme_is_a_front_page():
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 200
    # The two commands for a fresh machine; CI (.ci/run) runs the second as it is written.
    assert "    pip install -e . && verify --max-robots 7\n" in text
    assert "    pip install -e '.[test]' && pytest\n" in text
    assert "pip install -e '.[test]' && pytest" in (ROOT / ".ci" / "run").read_text(encoding="utf-8")


def test_the_site_home_shows_what_the_readme_shows():
    readme = _FENCE.findall(README.read_text(encoding="utf-8"))
    assert readme and readme == _FENCE.findall((DOCS / "index.md").read_text(encoding="utf-8"))


def _help(*argv: str) -> str:
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        try:
            main(list(argv))
        except SystemExit:
            pass
    return out.getvalue()


def _options(help_text: str) -> set[str]:
    """The option strings of a help text: its lines that start (after two spaces) with '-'."""
    found = set()
    for line in help_text.splitlines():
        if re.match(r"  -", line):
            found.update(re.findall(r"(?<![\w-])(--?[A-Za-z][\w-]*)", re.split(r"\s{2,}", line.strip())[0]))
    return found


def _cli_sections() -> dict[str, str]:
    """docs/cli.md's sections ``## verify`` and ``## verify COMMAND``, by command ('' for verify)."""
    text = (DOCS / "cli.md").read_text(encoding="utf-8")
    parts = re.split(r"^## verify\b ?(.*)$", text, flags=re.M)
    return {name.strip(): body for name, body in zip(parts[1::2], parts[2::2])}


def test_the_cli_reference_has_a_section_for_every_command():
    assert set(_cli_sections()) == {"", *SUBCOMMANDS}


@pytest.mark.parametrize("command", ["", *SUBCOMMANDS])
def test_the_cli_reference_lists_every_option_of_the_help(command):
    if command:
        text = _help(command, "--help")
    else:
        text = _help("--help")
        if "--help-check" in text:
            text += _help("--help-check")
    options = _options(text)
    assert "--help" in options
    section = _cli_sections()[command]
    missing = sorted(o for o in options if not re.search(rf"(?<![\w-]){re.escape(o)}(?![\w-])", section))
    assert not missing, f"docs/cli.md's 'verify {command}' does not list {', '.join(missing)}"


def test_the_api_page_documents_every_public_name():
    paths = re.findall(r"^::: (\S+)$", (DOCS / "api.md").read_text(encoding="utf-8"), flags=re.M)
    by_name = {path.rpartition(".")[2]: path for path in paths}
    assert set(by_name) == set(verifier.__all__)
    for name, path in by_name.items():
        module, _, attribute = path.rpartition(".")
        documented = getattr(importlib.import_module(module), attribute)
        assert documented is getattr(verifier, name), path


def test_sphinx_roles_show_as_code_on_the_site():
    pytest.importorskip("griffe", reason="pip install -e '.[docs]'")
    spec = importlib.util.spec_from_file_location("sphinx_roles", ROOT / "docs_ext" / "sphinx_roles.py")
    roles = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(roles)
    assert roles.plain(":func:`check`, :class:`~verifier.world.rules.RuleTable`, :meth:`the title <a.b>`, "
                       ":mod:`verifier.api`, ``x``") == "`check`, `RuleTable`, `the title`, `verifier.api`, ``x``"
