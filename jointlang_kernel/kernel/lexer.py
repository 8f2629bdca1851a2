"""Pygments lexer for JointLang, so nbconvert's HTML, Sphinx and the kernel's own
rich output highlight cells the way the notebook does.

It is registered as the ``jointlang`` lexer through the ``pygments.lexers`` entry
point in ``pyproject.toml``. Its word lists are the language's own declarations (the
keywords of lang/keywords.py, the built-ins and constants of lang/builtins.py and the
robot interface of robot/builtins.py), read when the lexer is first used: importing it
(as Pygments does to list its plugins) loads nothing of the interpreter.
"""

from __future__ import annotations

from typing import Callable

from pygments.lexer import RegexLexer, bygroups, words
from pygments.token import Comment, Keyword, Name, Number, Operator, Punctuation, String, Text, Whitespace

from jointlang_kernel.lang.keywords import KEYWORDS, TYPE_KEYWORDS

__all__ = ["JointLangLexer", "KEYWORD_WORDS", "TYPE_WORDS", "builtin_words", "constant_words"]

#: Reserved words of the statement language (C's control flow).
KEYWORD_WORDS = tuple(sorted(KEYWORDS - TYPE_KEYWORDS))   # control words and qualifiers

#: The value types.
TYPE_WORDS = tuple(sorted(TYPE_KEYWORDS))


def constant_words() -> tuple[str, ...]:
    """The named constants (``pi``)."""
    from jointlang_kernel.lang.builtins import CONSTANTS

    return tuple(sorted(CONSTANTS))


def builtin_words() -> tuple[str, ...]:
    """The built-in functions: the standard library (with the printf/disp/assert special forms)
    and the robot interface (its built-ins are those robot/builtins.py documents)."""
    from jointlang_kernel.lang.builtins import STANDARD_BUILTINS
    from jointlang_kernel.robot.builtins import DOCS

    return tuple(sorted({*STANDARD_BUILTINS, *DOCS}))


class _declared(words):
    """A word list read from its declaration when Pygments first builds the lexer's rules."""

    def __init__(self, read: Callable[[], tuple[str, ...]]) -> None:
        super().__init__((), suffix=r"\b")
        self.read = read

    def get(self) -> str:
        self.words = self.read()
        return super().get()


class JointLangLexer(RegexLexer):
    """Lexer for JointLang cells and ``.jc`` files (C statements, MATLAB matrices, ``%`` magics)."""

    name = "JointLang"
    aliases = ["jointlang", "jc"]
    filenames = ["*.jc"]
    mimetypes = ["text/x-jointlang"]
    url = "https://github.com/jointlang/jointlang"

    tokens = {
        "root": [
            # a magic line: `%name args` at the start of a line
            (r"^([ \t]*)(%[A-Za-z_]\w*)([^\n]*)", bygroups(Whitespace, Keyword.Pseudo, Text)),
            (r"\n", Whitespace),
            (r"[ \t\r\f\v]+", Whitespace),
            (r"//[^\n]*", Comment.Single),
            (r"/\*", Comment.Multiline, "comment"),
            (r"#[^\n]*", Comment.Preproc),
            (r'"', String.Double, "string"),
            (r"(\d+\.\d*|\.\d+)([eE][+-]?\d+)?", Number.Float),
            (r"\d+[eE][+-]?\d+", Number.Float),
            (r"0[xX][0-9a-fA-F]+", Number.Hex),
            (r"\d+", Number.Integer),
            (words(KEYWORD_WORDS, suffix=r"\b"), Keyword),
            (words(TYPE_WORDS, suffix=r"\b"), Keyword.Type),
            (_declared(constant_words), Keyword.Constant),
            (_declared(builtin_words), Name.Builtin),
            (r"[A-Za-z_]\w*(?=\s*\()", Name.Function),
            (r"[A-Za-z_]\w*", Name),
            (r"\.\*|\./|\.\^|\.'|==|!=|<=|>=|&&|\|\||\+\+|--|[-+*/%^=<>!&|~:']", Operator),
            (r"[()\[\]{};,.]", Punctuation),
            (r".", Text),
        ],
        "comment": [
            (r"[^*]+", Comment.Multiline),
            (r"\*/", Comment.Multiline, "#pop"),
            (r"\*", Comment.Multiline),
        ],
        "string": [
            (r'\\.', String.Escape),
            (r'%[-+ #0]*\d*(\.\d+)?[diouxXeEfFgGsc%]', String.Interpol),
            (r'[^"\\%\n]+', String.Double),
            (r"%", String.Double),
            (r'"', String.Double, "#pop"),
            (r"\n", String.Double, "#pop"),
        ],
    }
