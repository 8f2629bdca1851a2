"""The lexer lark's LALR parser reads tokens from: one regular expression over the prepared text.

lark's own lexers try the terminals token by token in Python and build each Token through its
general constructor; for a 2,000-line program that was about as long as the parse itself.  The
terminals here are read from the grammar (``lexer_conf``), so the grammar stays their one source:
whitespace is skipped inside the same match as the token after it; the NAME, NUMBER and STRING
patterns come first, then the punctuation, longest first (``<=`` before ``<``, as C's maximal
munch).  A NAME that spells a reserved word is given that word's terminal where the parser can
take it, and stays a NAME where only a name fits (``int int = 3;``), as lark's contextual lexer
does, so that the builder can say "'int' is a reserved word" instead of "unexpected 'int'".

Every token is a lark Token with its offsets into the text.  Its line and column are left None: the
text is the prepared one, whose row-ending newlines inside a matrix literal have become ';', so
only :class:`source.Positions` over the student's own text can tell lines, and the builder and the
syntax-error explainer use that.
"""

from __future__ import annotations

import re

from lark.exceptions import UnexpectedCharacters
from lark.lexer import Lexer, Token
from lark.utils import TextSlice

_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_PATTERN_TERMINALS = ("NUMBER", "NAME", "STRING")   # tried in this order, before punctuation


class _Token(Token):
    """A lark Token built without lark's general constructor (which also handles deprecated
    keyword arguments), so that making one costs a str and a few slot stores."""

    __slots__ = ()

    def __new__(cls, type_, value, start, end):
        self = str.__new__(cls, value)
        self.type = type_
        self.value = value
        self.start_pos = start
        self.end_pos = end
        self.line = self.column = self.end_line = self.end_column = None
        return self


class OneRegexLexer(Lexer):
    """lark's custom-lexer interface: made once from the grammar's terminals; ``lex`` yields tokens
    as the parser asks for them (so the parser's state tells whether a reserved word fits)."""

    __future_interface__ = 2

    def __init__(self, lexer_conf) -> None:
        terminals = {t.name: t.pattern for t in lexer_conf.terminals}
        if len(lexer_conf.ignore) != 1:
            raise RuntimeError("the lexer expects one %ignore terminal (the whitespace)")
        (ignore,) = (terminals[name].to_regexp() for name in lexer_conf.ignore)
        words, punctuation = {}, {}
        for name, pattern in terminals.items():
            if pattern.type == "str":
                (words if _WORD.fullmatch(pattern.value) else punctuation)[pattern.value] = name
        patterns = {name: p for name, p in terminals.items() if p.type == "re" and name not in lexer_conf.ignore}
        if sorted(patterns) != sorted(_PATTERN_TERMINALS):
            raise RuntimeError(f"the lexer expects the pattern terminals {_PATTERN_TERMINALS}, the grammar has {sorted(patterns)}")
        alternatives = [f"(?P<{name}>{patterns[name].to_regexp()})" for name in _PATTERN_TERMINALS]
        alternatives.append("(?P<PUNCT>" + "|".join(re.escape(p) for p in sorted(punctuation, key=len, reverse=True)) + ")")
        skip = f"(?:{ignore})?"
        self._token = re.compile(skip + "(?:" + "|".join(alternatives) + ")")
        self._blanks = re.compile(skip)
        self._rest = re.compile(skip + r"\Z")
        self._words = words
        self._punctuation = punctuation

    def lex(self, lexer_state, parser_state):
        text = lexer_state.text
        if isinstance(text, TextSlice):
            if not text.is_complete_text():
                raise TypeError("the lexer reads whole texts only")
            text = text.text
        actions = parser_state.parse_conf.states
        match, rest = self._token.match, self._rest.match
        words, punctuation = self._words, self._punctuation
        pos = 0
        while True:
            m = match(text, pos)
            if m is None:
                if rest(text, pos):
                    return
                raise UnexpectedCharacters(text, self._blanks.match(text, pos).end(), None, None)
            kind = m.lastgroup
            start, end = m.span(kind)
            value = m.group(kind)
            if kind == "PUNCT":
                kind = punctuation[value]
            elif kind == "NAME" and value in words:
                kind = words[value]
                acceptable = actions[parser_state.position]
                if kind not in acceptable and "NAME" in acceptable:
                    kind = "NAME"
            yield _Token(kind, value, start, end)
            pos = end
