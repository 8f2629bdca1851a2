"""Where the data files shipped with the package live.

In a wheel, ``arms/`` and ``widgets/`` are copied into the package; in a source
checkout (editable install, tests run from the repository) they sit beside it.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def _data_dir(name: str) -> Path:
    inside = _PACKAGE / name
    if inside.is_dir():
        return inside
    return _PACKAGE.parent / name


def arms_dir() -> Path:
    """The folder holding the shipped arm models (``*.toml``)."""
    return _data_dir("arms")


def widgets_dir() -> Path:
    """The folder holding the viewer's front-end sources."""
    return _data_dir("widgets")
