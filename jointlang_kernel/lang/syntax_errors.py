"""The student-facing syntax error: lark's UnexpectedInput turned into one clear sentence.

The first problem wins, and the explainer looks for it in the order a student would: a bracket
that closes the wrong opener; a character that is not JointLang (``#``, ``&``, ``'``...); a MATLAB
``%`` comment; a bracket never closed; a missing ';' at a line's end; C words JointLang does not
have (``switch``, ``do`` ...) and C arrays; then lark's "unexpected X; expected Y", with the
expected tokens said in words ("an expression", "an operator") and the closers no open bracket
could use left out.
"""

from __future__ import annotations

import re
from typing import Mapping

from lark import Token
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from jointlang_kernel.errors import JointLangSyntaxError
from jointlang_kernel.lang.keywords import C_ONLY_WORDS, MATLAB_WORDS
from jointlang_kernel.lang.source import IDENT, Positions, Prepared, prepare
from jointlang_kernel.lang.types import TYPE_NAMES


_WORDS = {"NAME": "a name", "NUMBER": "a number", "STRING": "a string", "$END": "the end of the input"}
_EXPR_START = {"NAME", "NUMBER", "STRING"}
_OPERATORS = {"+", "-", "*", "/", "%", "^", "<", "<=", ">", ">=", "==", "!=", "&&", "||", "=", "+=", "-=", "*=", "/=", "%="}


def _expected_words(expected: set[str], text_of) -> str:
    names = set(expected)
    words: list[str] = []
    if _EXPR_START <= names:
        names -= _EXPR_START
        names -= {t for t in list(names) if text_of(t) in ("(", "[", "-", "+", "!", "++", "--")}
        words.append("an expression")
    operators = {t for t in names if text_of(t) in _OPERATORS}
    if len(operators) > 3:
        names -= operators
        names -= {t for t in list(names) if text_of(t) in ("[", "'", "++", "--")}
        words.append("an operator")
    types = {t for t in names if text_of(t) in ("int", "double", "string", "matrix", "void")}
    if len(types) == 5:
        names -= types
        words.append("a type")
    texts = []
    for t in sorted(names):
        if t in _WORDS:
            words.append(_WORDS[t])
        else:
            text = text_of(t)
            texts.append(f"'{text}'" if text is not None else t.lower())
    order = {"';'": 0, "')'": 1, "']'": 2, "'}'": 3, "','": 4}
    texts.sort(key=lambda s: (order.get(s, 10), s))
    words = texts[:6] + words if "';'" in texts or "')'" in texts else words + texts[:6]
    if len(words) == 1:
        return words[0]
    return ", ".join(words[:-1]) + " or " + words[-1]


def _describe(tok: Token) -> str:
    if tok.type == "$END":
        return "end of input"
    if tok.type == "NAME":
        return f"name '{tok}'"
    if tok.type == "NUMBER":
        return f"number {tok}"
    if tok.type == "STRING":
        return f"string {tok}"
    return f"'{tok}'"


def _previous_token_end(text: str, offset: int) -> int | None:
    """Offset just after the last non-blank character before ``offset`` in the prepared text."""
    j = offset - 1
    while j >= 0 and text[j] in " \t\r\n\f\v":
        j -= 1
    return j + 1 if j >= 0 else None


_COMMENT_HINT = "JointLang comments start with '//' (or are written /* ... */); '%' is C's remainder operator"


def _percent_comment(tok: Token, text: str, source: str) -> int | None:
    """The offset of a MATLAB-style '%' comment the parser stopped at, if it did: a '%' where a
    statement begins (a line's start, or after ';', '{' or '}')."""
    if tok.type == "$END" or str(tok) != "%":
        return None
    before = _previous_token_end(text, tok.start_pos)
    if before is None or text[before - 1] in ";{}":
        return tok.start_pos
    return None


def _percent_on_line(text: str, source: str, at: int) -> bool:
    """Is there a '%' before offset ``at`` on its line, outside strings (a comment, MATLAB-style)?"""
    line_start = source.rfind("\n", 0, at) + 1
    in_string = False
    for k in range(line_start, min(at, len(text))):
        c = text[k]
        if c == '"' and (k == 0 or text[k - 1] != "\\"):
            in_string = not in_string
        elif c == "%" and not in_string:
            return True
    return False


_MATLAB_END = re.compile(r"^[ \t]*(end)[ \t]*;?[ \t]*$", re.M)


def _single_quoted(tok: Token, expected: set[str], text_of, source: str) -> tuple | None:
    """(message, start, end, hint) for a MATLAB string 'text' or a C character 'A' where an
    expression should start (JointLang reads a ' there as a misplaced transpose)."""
    if tok.type == "$END" or str(tok) != "'" or "NAME" not in expected:
        return None
    line_end = source.find("\n", tok.start_pos)
    close = source.find("'", tok.start_pos + 1, len(source) if line_end < 0 else line_end)
    if close < 0:
        return None
    inside = source[tok.start_pos + 1:close]
    if len(inside) == 1 or (len(inside) == 2 and inside[0] == "\\"):
        code = f", e.g. {ord(inside)}" if len(inside) == 1 else ""
        return (f"JointLang has no character literals like '{inside}'", tok.start_pos, close + 1,
                f'use a string "{inside}", or the character\'s number{code}')
    return ("strings are written in double quotes in JointLang, not single quotes", tok.start_pos, close + 1,
            f'write "{inside}"')


def _for_comma(prep: Prepared, start: int) -> int | None:
    """The first ',' at the top of the 'for (' the error is in, when no ';' came before it:
    C's three parts written with commas."""
    inner = prepare(prep.text[:start]).open
    if not inner or inner[-1][0] != "(":
        return None
    paren = inner[-1][1]
    head = prep.text[:paren].rstrip()
    if not (head.endswith("for") and (len(head) == 3 or not (head[-4].isalnum() or head[-4] == "_"))):
        return None
    depth = 0
    for k in range(paren + 1, min(start + 1, len(prep.text))):
        c = prep.text[k]
        if c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
        elif c == ";" and depth == 0:
            return None
        elif c == "," and depth == 0:
            return k
    return None


_PARENTHESISED = {
    "for": "write for (int i = 1; i <= 3; i++) { ... } for MATLAB's for i = 1:3 ... end",
    "if": "write if (x > 0) { ... } else { ... }",
    "while": "write while (x > 0) { ... }",
}


def explain(exc: UnexpectedInput, source: str, prep: Prepared, pos: Positions, filename: str,
            terminals: Mapping[str, str]) -> JointLangSyntaxError:
    """The JointLangSyntaxError for lark's ``exc`` on ``source``; ``terminals`` maps each terminal
    of the grammar that is a fixed string (``SEMICOLON`` ...) to its text."""
    text_of = terminals.get

    def err(message, start, end=None, hint=None):
        return JointLangSyntaxError(message, pos.span(start, end), hint=hint, source=source, filename=filename)

    at = getattr(exc, "pos_in_stream", None)
    if isinstance(exc, UnexpectedToken) and exc.token.type == "$END":
        at = len(source)
    if at is None:
        at = len(source)
    if prep.mismatch is not None and prep.mismatch[0] <= at:
        off, closer, opener, opener_off = prep.mismatch
        if opener is None:
            return err(f"'{closer}' has no matching opening '{ {')': '(', ']': '[', '}': '{'}[closer]}'", off,
                       hint="remove it, or add the opening bracket it closes")
        want = {"(": ")", "[": "]", "{": "}"}[opener]
        ol, oc = pos.line_col(opener_off)
        return err(f"'{closer}' does not match the '{opener}' opened at line {ol}, column {oc}", off,
                   hint=f"close the '{opener}' with '{want}' first")

    if isinstance(exc, UnexpectedCharacters):
        ch = source[exc.pos_in_stream] if exc.pos_in_stream < len(source) else ""
        hint = {
            "#": "JointLang has no preprocessor; remove '#include' and '#define' lines",
            "&": "the logical 'and' is '&&' (JointLang has no pointers or bitwise operators)",
            "|": "the logical 'or' is '||'",
            "'": "strings use double quotes: \"text\"",
            "~": "MATLAB's '~=' is '!=' in JointLang and its '~x' is '!x' (JointLang has no bitwise operators)",
        }.get(ch)
        return err(f"unexpected character '{ch}'", exc.pos_in_stream, hint=hint)

    if isinstance(exc, UnexpectedEOF):
        expected = set(exc.expected)
        tok = Token("$END", "")
        at = len(source)
    else:
        expected = set(exc.expected)
        tok = exc.token

    comment = _percent_comment(tok, prep.text, source)
    if comment is not None:
        return err("'%' does not start a comment in JointLang", comment, comment + 1, hint=_COMMENT_HINT)

    quoted = _single_quoted(tok, expected, text_of, source)
    if quoted is not None:
        return err(*quoted)

    start = len(source) if tok.type == "$END" else tok.start_pos
    stmt_start = max(prep.text.rfind(ch, 0, start) for ch in ";{}") + 1
    if prep.text[stmt_start:start].strip() == "end":
        off = prep.text.index("end", stmt_start)
        return err("'end' does not close a block in JointLang (it is MATLAB's)", off, off + 3,
                   hint=MATLAB_WORDS["end"])

    for_comma = _for_comma(prep, start)
    if for_comma is not None:
        return err("the three parts of a 'for' are separated by ';', not ','", for_comma, for_comma + 1,
                   hint="for (int i = 0; i < 3; i++) { ... }")

    if tok.type == "$END" and prep.open:
        ch, off = prep.open[-1]
        if ch == "{":
            matlab_end = _MATLAB_END.search(prep.text, off)
            if matlab_end is not None:
                return err("'end' does not close a block in JointLang (it is MATLAB's)", matlab_end.start(1),
                           matlab_end.end(1), hint=MATLAB_WORDS["end"])
        want = {"(": ")", "[": "]", "{": "}"}[ch]
        what = {"{": "block", "(": "parenthesis", "[": "bracket"}[ch]
        return err(f"this '{ch}' is never closed", off, hint=f"add '{want}' to close the {what}")

    semi = any(text_of(t) == ";" for t in expected)
    prev_end = _previous_token_end(prep.text, start)
    if semi and prev_end is not None:
        prev_line = pos.line_col(prev_end - 1)[0]
        tok_line = pos.line_col(start)[0] if start < len(source) else prev_line + 1
        if tok_line > prev_line or tok.type == "$END" or str(tok) == "}":
            return err("missing ';' at the end of the statement", prev_end)

    if tok.type != "$END" and any(text_of(t) == ")" for t in expected) and str(tok) in (";", "{", "}"):
        opens = [off for ch, off in prep.open if ch == "(" and off < start]
        if opens:
            ol, oc = pos.line_col(opens[-1])
            return err(f"missing ')' to close the '(' at line {ol}, column {oc}", start, start + 1)

    if str(tok) == "else" and tok.type != "STRING":
        return err("'else' without a matching 'if'", start, start + 4,
                   hint="an 'else' must directly follow the statement or block of an 'if'")

    # the first word of the statement the error is in: 'switch (x) {', 'do {' ...
    first = IDENT.match(prep.text[stmt_start:start].lstrip())
    if first and first.group() in _PARENTHESISED:
        word = first.group()
        off = stmt_start + (len(prep.text[stmt_start:start]) - len(prep.text[stmt_start:start].lstrip()))
        after = prep.text[off + len(word):].lstrip()
        if not after.startswith("("):
            return err(f"'{word}' needs its condition in parentheses (MATLAB's '{word} x ... end' is not JointLang)",
                       off, off + len(word), hint=_PARENTHESISED[word])
    if str(tok) in ("<", ">") and tok.type != "STRING" and start > 0 and prep.text[start - 1] == str(tok):
        return err(f"JointLang has no bit shift '{tok}{tok}'", start - 1, start + 1,
                   hint="multiply by 2^k (or divide and truncate) instead; JointLang has no bitwise operators")
    if first and first.group() in MATLAB_WORDS:
        off = stmt_start + (len(prep.text[stmt_start:start]) - len(prep.text[stmt_start:start].lstrip()))
        word = first.group()
        return err(f"'{word}' is MATLAB's, not JointLang's", off, off + len(word), hint=MATLAB_WORDS[word])
    if first and first.group() in C_ONLY_WORDS:
        off = stmt_start + (len(prep.text[stmt_start:start]) - len(prep.text[stmt_start:start].lstrip()))
        return err(f"'{first.group()}' is not part of JointLang", off, off + len(first.group()),
                   hint=C_ONLY_WORDS[first.group()])

    if str(tok) == "[" and tok.type != "STRING" and first and first.group() in TYPE_NAMES:
        return err("JointLang has no C arrays", start, start + 1,
                   hint="use a matrix, e.g. 'matrix a = zeros(3, 1);' and index it as a[k]")

    if tok.type == "NAME" and prev_end is not None:
        word_start = prev_end
        while word_start > 0 and (prep.text[word_start - 1].isalnum() or prep.text[word_start - 1] == "_"):
            word_start -= 1
        word = prep.text[word_start:prev_end]
        if word == "else":
            return err("'else' without a matching 'if'", word_start, prev_end,
                       hint="an 'else' must directly follow the statement or block of an 'if'")
        if word in C_ONLY_WORDS:
            return err(f"'{word}' is not part of JointLang", word_start, prev_end, hint=C_ONLY_WORDS[word])
        if word.lower() in TYPE_NAMES and word != word.lower():
            return err(f"'{word}' is not a type; JointLang's types are written in lower case", word_start, prev_end,
                       hint=f"write '{word.lower()} {tok}'")
    if tok.type == "NAME" and str(tok) in C_ONLY_WORDS:
        return err(f"'{tok}' is not part of JointLang", tok.start_pos, tok.end_pos, hint=C_ONLY_WORDS[str(tok)])

    end = start + max(1, len(str(tok))) if tok.type != "$END" else None
    # LALR merges states, so closers can be listed that no bracket open here could use
    inner = prepare(source[:start]).open
    innermost = inner[-1][0] if inner else None
    drop = {")": innermost != "(", "]": innermost != "[", ",": innermost not in ("(", "[")}
    expected = {t for t in expected if not drop.get(text_of(t) or "", False)} or expected
    message = f"unexpected {_describe(tok)}; expected {_expected_words(expected, text_of)}"
    hint = None
    if _percent_on_line(prep.text, source, start):
        hint = "if the '%' on this line starts a comment: " + _COMMENT_HINT
    elif str(tok) == "else":
        hint = "an 'else' must follow the statement or block of an 'if'"
    elif str(tok) == "=" and any(text_of(t) == "==" for t in expected):
        hint = "to compare, write '=='"
    return err(message, start, end, hint=hint)
