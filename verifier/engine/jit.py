"""numba's ``njit`` and ``prange`` for the engine's kernels, and a note before they compile.

Every kernel is compiled on its first call and cached on disk (``cache=True``); only
the first run, or one after the engine's source changed, compiles, for about 30 s that
would otherwise pass in silence. numba broadcasts a ``numba:compile`` event only when it
compiles (a kernel loaded from its cache broadcasts none), so listening to it is an
exact test of a cold cache: a warm start prints nothing, and neither does anything that
calls no kernel (the python engine, the commands that do not check).
"""

from __future__ import annotations

import sys

from numba import njit, prange
from numba.core import event

__all__ = ["NOTE", "njit", "prange"]

#: The line printed on stderr before the first kernel compiles (bench/results.md has the figures).
NOTE = "compiling the engine once, about 30 s; later runs start in about 2 s"


def _kernel_name(dispatcher) -> str | None:
    """``module.function`` of one of the engine's kernels; None for anything else (numba
    compiles overloads of its own on the way, and user code may use numba too)."""
    func = dispatcher.py_func
    package, _, module = func.__module__.rpartition(".")
    return f"{module}.{func.__name__}" if package == __package__ else None


class CompileNotice(event.Listener):
    """Prints :data:`NOTE` on stderr when the first kernel starts compiling and, on a
    terminal, a bar while each kernel called from python compiles, counting it and the
    kernels it calls (each is compiled with it)."""

    def __init__(self):
        self.noted = False
        self.depth = 0
        self.bar = None

    def on_start(self, ev):
        name = _kernel_name(ev.data["dispatcher"])
        if name is None:
            return
        from tqdm import tqdm
        if not self.noted:
            self.noted = True
            tqdm.write(NOTE, file=sys.stderr)
        if self.depth == 0:
            self.bar = tqdm(desc=f"compiling {name}", bar_format="{desc}: {n} kernels [{elapsed}]",
                            disable=None, file=sys.stderr, leave=False)
        self.depth += 1

    def on_end(self, ev):
        if _kernel_name(ev.data["dispatcher"]) is None:
            return
        self.depth -= 1
        self.bar.update()
        if self.depth == 0:
            self.bar.close()
            self.bar = None


event.register("numba:compile", CompileNotice())
