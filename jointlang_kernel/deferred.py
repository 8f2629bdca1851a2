"""numpy, imported when a name of it is first used.

A scalar program (``jointlang run`` of a loop or a recursion) never needs numpy, and importing it is
about 0.1 s, the largest part of such a run's start-up.  The language and robot modules write
``from jointlang_kernel.deferred import numpy as np`` and use ``np`` as they would numpy; the first
``np.NAME`` imports numpy, copies its names in and makes ``np`` a plain module, so every later
``np.NAME`` is a plain module attribute lookup, as fast as numpy's own (a name numpy makes on demand,
such as ``np.testing``, goes to numpy's own module ``__getattr__``, copied in with the rest).
``sys.modules`` is not touched: there is one numpy.  ``when_imported`` runs a function right after
the import, in the importing thread (the interpreter quiets numpy's floating-point warnings for a
program that imported it while it runs).
"""

from __future__ import annotations

import importlib
import threading
import types
from typing import Callable

_LOCK = threading.Lock()


class _Deferred(types.ModuleType):
    """Stands for a module until one of its names is asked for; then imports it and takes its names."""

    def __getattr__(self, name: str):
        with _LOCK:   # two threads asking first import it once (the import system's own lock) and copy once
            first = not imported(self)
            real = importlib.import_module(self.__name__)
            self.__dict__.update(real.__dict__)
            self.__class__ = types.ModuleType   # a plain module from now on: its lookups cost what numpy's do
        if first:
            for hook in _HOOKS.get(self.__name__, ()):
                hook()
        return getattr(real, name)


_HOOKS: dict[str, list[Callable[[], None]]] = {}


def imported(module: _Deferred) -> bool:
    """Whether ``module`` has been imported (its names are in)."""
    return "__file__" in module.__dict__


def when_imported(module: _Deferred, hook: Callable[[], None]) -> None:
    """Call ``hook()`` right after ``module`` is imported through its deferred name, in that thread."""
    _HOOKS.setdefault(module.__name__, []).append(hook)


numpy = _Deferred("numpy")
