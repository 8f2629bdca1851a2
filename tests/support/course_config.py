"""The course's nbgrader configuration as the tests read it: one place for what nbgrader lets pass."""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"


@lru_cache(maxsize=1)
def course_config():
    """notebooks/nbgrader_config.py, loaded as nbgrader loads it."""
    from traitlets.config.loader import PyFileConfigLoader

    return PyFileConfigLoader("nbgrader_config.py", path=str(NOTEBOOKS)).load_config()


def ignore_pattern() -> str:
    """The stderr the course's IgnorePattern drops: JointLang's warnings, located or not."""
    return course_config().IgnorePattern.pattern


def is_warning(text: str) -> bool:
    """Whether nbgrader, configured as the course is, drops ``text`` from stderr."""
    return re.search(ignore_pattern(), text) is not None
