"""The static types of JointLang and how values of each type look at run time.

int is a whole number without a fixed width (C's wrap-around never happens; a double that is not
finite cannot be stored in one); double is a Python float; string a str; matrix a 2-D float64
numpy array that is never shared between two variables.
"""

from __future__ import annotations

import enum


class Type(enum.Enum):
    """A JointLang type; ``str(t)`` is the spelling a student writes."""

    INT = "int"
    DOUBLE = "double"
    STRING = "string"
    MATRIX = "matrix"
    VOID = "void"

    def __str__(self) -> str:
        return self.value


TYPE_NAMES = {t.value: t for t in Type}


def article(t: Type) -> str:
    """'an int', 'a double', ... for messages."""
    return f"an {t}" if str(t)[0] in "aeiou" else f"a {t}"
