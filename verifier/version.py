"""The source tree's version (``pyproject.toml`` says the same; an installed package's
metadata wins, :func:`verifier.traces.provenance.tool_version`)."""

__version__ = "0.1.0"
