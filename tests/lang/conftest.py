"""Helpers shared by the language tests: run a program, capture output, catch its error."""

from __future__ import annotations

import pytest

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.lang.interpreter import Interpreter


class Runner:
    def __init__(self) -> None:
        self.out: list[str] = []
        self.interp = Interpreter(write=self.out.append)

    def __call__(self, source: str, *, cell: bool = False):
        """Run source in a fresh interpreter and return what it printed."""
        self.out.clear()
        self.interp.reset()
        self.interp.execute(source, "prog.jc", cell=cell)
        return "".join(self.out)

    def error(self, source: str, *, cell: bool = False) -> JointLangError:
        """Run source, which must fail, and return the error."""
        self.out.clear()
        self.interp.reset()
        with pytest.raises(JointLangError) as info:
            self.interp.execute(source, "prog.jc", cell=cell)
        return info.value


@pytest.fixture
def run() -> Runner:
    return Runner()
