"""What may differ between two runs of the same check (docs/spec.md §11): the timing
fields ``seconds`` and ``started_utc``, and, when two runs differ only in where they
write (``--report-dir``, ``--checkpoint``, ``--jobs``), the command line they record."""

import re

_JSON = [(re.compile(r'("seconds": )[0-9.]+'), r"\1T"),
         (re.compile(r'("started_utc": )"[^"]*"'), r'\1"T"'),
         (re.compile(r'("command_line": )(null|\[[^\]]*\])', re.S), r"\1C")]
_MARKDOWN = [(re.compile(r"\| [0-9.]+ \|\n"), "| T |\n"), (re.compile(r"\nProvenance: .*\n"), "\nProvenance: P\n")]


def without_timings(text: str) -> str:
    """A report document's text with its timings and command line masked."""
    for pattern, replacement in _JSON:
        text = pattern.sub(replacement, text)
    return text


def markdown_without_timings(text: str) -> str:
    """``summary.md`` with its seconds column and provenance line masked."""
    for pattern, replacement in _MARKDOWN:
        text = pattern.sub(replacement, text)
    return text
