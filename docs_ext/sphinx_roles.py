"""A griffe extension for the documentation site: Sphinx roles in docstrings shown as code.

The package's numpydoc docstrings refer to other names with Sphinx roles
(``:func:`check```, ``:class:`~verifier.world.rules.RuleTable```), which mkdocstrings does not
read and would print as they are. This extension, loaded by ``mkdocs.yml``, turns each into
the name as Sphinx shows it, in code: ``check``, ``RuleTable`` (a leading ``~`` keeps the
last component; ``title <target>`` keeps the title). The docstrings themselves stay as they
are.
"""

from __future__ import annotations

import re

import griffe

__all__ = ["SphinxRoles", "plain"]

_ROLE = re.compile(r":(?:py:)?(?:func|class|mod|attr|data|meth|exc|obj):`(~?)([^`<]*?)\s*(?:<([^>`]+)>)?`")


def _shown(match: re.Match) -> str:
    tilde, text, target = match.groups()
    if target:
        return f"`{text}`"
    return f"`{text.rsplit('.', 1)[-1] if tilde else text}`"


def plain(text: str) -> str:
    """``text`` with every Sphinx cross-reference role replaced by the name it shows, in code.

    >>> plain("see :func:`check` and :class:`~verifier.world.rules.RuleTable`")
    'see `check` and `RuleTable`'
    """
    return _ROLE.sub(_shown, text)


class SphinxRoles(griffe.Extension):
    """Rewrite each object's docstring once griffe has loaded the package."""

    def on_object(self, *, obj: griffe.Object, **kwargs) -> None:
        if not obj.is_alias and obj.docstring is not None:
            obj.docstring.value = plain(obj.docstring.value)
