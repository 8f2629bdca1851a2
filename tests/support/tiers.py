"""The fast tier's share of a long parameter list: every ``every``-th case runs in the plain
``python -m pytest``, the rest carry the ``slow`` marker (and the suite's own) and run with ``--all``."""

from __future__ import annotations

from typing import Iterable

import pytest


def sampled(params: Iterable, every: int, *marks: pytest.MarkDecorator) -> list:
    """``params`` (``pytest.param`` sets) with all but the 1st, ``every+1``-th, ... marked slow."""
    slow = (pytest.mark.slow, *marks)
    out = []
    for n, param in enumerate(params):
        if n % every:
            param = pytest.param(*param.values, id=param.id, marks=(*param.marks, *slow))
        out.append(param)
    return out
