"""JointLang: joint-level robot programming in a C language with MATLAB matrix syntax.

In a Python notebook, ``%load_ext jointlang_kernel`` adds ``%%jointlang`` and ``%jointlang``;
``variables``, ``get_variable``, ``set_variable``, ``recording`` and ``session`` reach the
session from Python (see :mod:`jointlang_kernel.ipython`). They are imported on first use, so
importing the package (as the kernel does at start-up) stays cheap.
"""

try:  # written from the git tag when the package is built or installed (hatch-vcs)
    from jointlang_kernel._version import __version__
except ImportError:  # a checkout imported in place, never built nor installed
    __version__ = "0+unknown"

_PYTHON_API = ("variables", "get_variable", "set_variable", "recording", "session", "Run")


def load_ipython_extension(ipython) -> None:
    """``%load_ext jointlang_kernel``: register the ``%%jointlang`` and ``%jointlang`` magics."""
    from jointlang_kernel.ipython import load_ipython_extension as load

    load(ipython)


def __getattr__(name: str):
    if name in _PYTHON_API:
        from jointlang_kernel import ipython

        return getattr(ipython, name)
    raise AttributeError(f"module 'jointlang_kernel' has no attribute '{name}'")
