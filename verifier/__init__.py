"""Exhaustive model checker for oblivious robot gathering on the infinite triangular grid.

The public API is what ``__all__`` lists (:mod:`verifier.api`, docs/api.md
and ``docs/tutorial.md``); every other module and name may change.

>>> import verifier
>>> verifier.check("paper", max_robots=6).status
'holds'
"""

import importlib
import sys
import types

__version__ = "0.1.0"

__all__ = [
    "check", "Result", "PropertyResult", "Trace", "RuleTable",
    "mutants", "MutantsResult", "impossibility", "ImpossibilityResult",
    "synthesize", "SynthesisResult", "prove", "ProofResult",
    "InputError", "TableError", "TraceError", "ReplayError", "SearchIncomplete",
]

#: The module of the package defining each public name, imported at the name's first use:
#: ``import verifier`` stays cheap (no numpy, numba or matplotlib until a check runs).
_HOME = {**dict.fromkeys(("check", "Result", "PropertyResult", "Trace", "mutants", "MutantsResult",
                          "impossibility", "ImpossibilityResult", "synthesize", "SynthesisResult",
                          "prove", "ProofResult"), "api"),
         **dict.fromkeys(("InputError", "TableError", "TraceError", "SearchIncomplete"), "errors"),
         "RuleTable": "rules", "ReplayError": "trace"}


def __getattr__(name: str):
    if name not in _HOME:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_HOME[name]}", __name__), name)
    # Set only if still unset: importing the module ``verifier.check`` (say) sets the
    # attribute ``check`` to that module (callable, below), which stays.
    return globals().setdefault(name, value)


def __dir__():
    return sorted(set(globals()) | set(__all__))


#: Public functions that share their name with a module of the package.
_NAMED_LIKE_MODULES = ("check", "impossibility", "mutants", "synthesize")


class _CallableModule(types.ModuleType):
    """A module named like a public function (``verifier.check``, ...): calling it calls
    the function, so ``verifier.check(...)`` works whether or not the module is loaded."""

    def __call__(self, *args, **kwargs):
        from . import api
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
