"""Exhaustive model checker for oblivious robot gathering on the infinite triangular grid.

The public API is what ``__all__`` lists (:mod:`verifier.api`, docs/api.md
and ``docs/tutorial.md``); every other module and name may change.

>>> import verifier
>>> verifier.check("paper", max_robots=6).status
'holds'
"""

import sys
import types

from . import api
from .api import (
    ImpossibilityResult,
    MutantsResult,
    ProofResult,
    PropertyResult,
    Result,
    SynthesisResult,
    Trace,
    check,
    impossibility,
    mutants,
    prove,
    synthesize,
)
from .errors import InputError, SearchIncomplete, TableError, TraceError
from .rules import RuleTable
from .trace import ReplayError

__version__ = "0.1.0"

__all__ = [
    "check", "Result", "PropertyResult", "Trace", "RuleTable",
    "mutants", "MutantsResult", "impossibility", "ImpossibilityResult",
    "synthesize", "SynthesisResult", "prove", "ProofResult",
    "InputError", "TableError", "TraceError", "ReplayError", "SearchIncomplete",
]

#: Public functions that share their name with a module of the package.
_NAMED_LIKE_MODULES = ("check", "impossibility", "mutants", "synthesize")


class _CallableModule(types.ModuleType):
    """A module named like a public function (``verifier.check``, ...): calling it calls
    the function, so ``verifier.check(...)`` works whether or not the module is loaded."""

    def __call__(self, *args, **kwargs):
        return getattr(api, self.__name__.rpartition(".")[2])(*args, **kwargs)


class _Package(types.ModuleType):
    """The package: importing ``verifier.check`` sets the attribute ``check`` to the module
    (the import system does), which would hide the function; the module is made callable
    instead, and ``verifier.check.run`` still names the module's contents."""

    def __setattr__(self, name, value):
        if name in _NAMED_LIKE_MODULES and isinstance(value, types.ModuleType):
            value.__class__ = _CallableModule
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
