"""Source text -> syntax tree (nodes.Program), with student-friendly syntax errors.

Parsing is lark LALR over the grammar in grammar.lark.  Before lark sees the text,
:func:`prepare` makes one pass over it that lark cannot do context-free: it blanks comments,
and inside matrix literals it turns element-separating whitespace into ',' and row-ending
newlines into ';' (MATLAB's rule: ``[1 -2]`` has two elements, ``[1 - 2]`` and ``[1-2]``
one).  The pass replaces characters one for one, so offsets into the prepared text are
offsets into the student's text; line and column are computed from the original source.
"""

from __future__ import annotations

import bisect
import functools
import re
from dataclasses import dataclass, field

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken, VisitError

from jointlang_kernel.errors import JointLangSyntaxError, Span
from jointlang_kernel.lang import nodes as N
from jointlang_kernel.lang.keywords import C_ONLY_WORDS, KEYWORDS
from jointlang_kernel.lang.types import TYPE_NAMES


# ---- positions ---------------------------------------------------------------------------

class Positions:
    """Maps character offsets of a source text to 1-based (line, column)."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.starts = [0] + [m.end() for m in re.finditer("\n", source)]

    def line_col(self, offset: int) -> tuple[int, int]:
        line = bisect.bisect_right(self.starts, offset) - 1
        return line + 1, offset - self.starts[line] + 1

    def span(self, start: int, end: int | None = None) -> Span:
        line, col = self.line_col(start)
        if end is None or end <= start:
            end = start + 1
        end_line, end_col = self.line_col(end)
        return Span(line, col, end_line, end_col)


# ---- the pre-pass ------------------------------------------------------------------------

@dataclass
class Prepared:
    """The text lark parses, plus what the pre-pass learned about brackets, strings, comments."""

    text: str
    open: list[tuple[str, int]] = field(default_factory=list)   # still-open brackets at the end
    mismatch: tuple[int, str, str | None, int | None] | None = None  # (offset, closer, opener, opener offset)
    unclosed_string: int | None = None
    unclosed_comment: int | None = None


_CLOSER = {")": "(", "]": "[", "}": "{"}
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NUMBER = re.compile(r"(\d+\.\d*|\.\d+|\d+)([eE][+-]?\d+)?")


def prepare(source: str) -> Prepared:
    """Blank comments and make MATLAB's bracket whitespace rule explicit (see module doc)."""
    out = list(source)
    n = len(source)
    stack: list[tuple[str, int, str]] = []      # (char, offset, kind) kind: { ( index matrix
    result = Prepared(text="")
    prev = "start"                               # value | open | op | kw | sep | start
    pending: list[int] = []                      # offsets of whitespace since the last token
    i = 0
    while i < n:
        c = source[i]
        if c in " \t\r\n\f\v":
            pending.append(i)
            i += 1
            continue
        if c == "/" and i + 1 < n and source[i + 1] == "/":
            j = source.find("\n", i)
            j = n if j < 0 else j
            for k in range(i, j):
                out[k] = " "
                pending.append(k)
            i = j
            continue
        if c == "/" and i + 1 < n and source[i + 1] == "*":
            j = source.find("*/", i + 2)
            if j < 0:
                result.unclosed_comment = i
                j = n
            else:
                j += 2
            for k in range(i, j):
                if out[k] != "\n":
                    out[k] = " "
                pending.append(k)
            i = j
            continue
        # a token starts at i: apply the matrix-literal whitespace rule first
        in_matrix = bool(stack) and stack[-1][2] == "matrix"
        if in_matrix and pending and prev == "value":
            newline = next((k for k in pending if source[k] == "\n"), None)
            if newline is not None and c not in "];,":
                out[newline] = ";"
                prev = "sep"
            elif _starts_element(source, i):
                out[pending[-1]] = ","
                prev = "sep"
        had_space = bool(pending)
        pending = []
        if c == '"':
            j = i + 1
            while j < n and source[j] != '"' and source[j] != "\n":
                j += 2 if source[j] == "\\" else 1
            if j >= n or source[j] != '"':
                if result.unclosed_string is None:
                    result.unclosed_string = i
                i = min(j, n)
            else:
                i = j + 1
            prev = "value"
            continue
        m = _IDENT.match(source, i)
        if m:
            prev = "kw" if m.group() in KEYWORDS else "value"
            i = m.end()
            continue
        m = _NUMBER.match(source, i)
        if m:
            prev = "value"
            i = m.end()
            continue
        if c == "[":
            index = prev == "value" and not (in_matrix and had_space)
            stack.append((c, i, "index" if index else "matrix"))
            prev = "open"
        elif c in "({":
            stack.append((c, i, c))
            prev = "open"
        elif c in _CLOSER:
            if stack and stack[-1][0] == _CLOSER[c]:
                stack.pop()
            elif result.mismatch is None:
                opener = stack[-1] if stack else None
                result.mismatch = (i, c, opener[0] if opener else None, opener[1] if opener else None)
                if opener and c != "}":
                    stack.pop()
            prev = "value" if c in ")]" else "sep"
        elif c == "'":
            prev = "value"
        elif c in "+-" and i + 1 < n and source[i + 1] == c and prev == "value":
            i += 2            # postfix ++ / -- keep the operand a value
            continue
        else:
            prev = "op"
        i += 1
    result.text = "".join(out)
    result.open = [(ch, off) for ch, off, _ in stack]
    return result


def _starts_element(source: str, i: int) -> bool:
    """Does the token at i begin a new matrix element after whitespace (MATLAB's rule)?"""
    c = source[i]
    nxt = source[i + 1] if i + 1 < len(source) else ""
    if c.isalnum() or c in "_([\"":
        return True
    if c == "." and nxt.isdigit():
        return True
    if c == "!" and nxt != "=":
        return True
    if c in "+-":
        return nxt not in " \t\r\n\f\v=" and nxt != c and nxt != ""
    return False


# ---- lark --------------------------------------------------------------------------------

@functools.lru_cache(maxsize=1)
def _lark() -> Lark:
    """The LALR parser; lark caches the built tables in the temp dir and survives if it cannot."""
    try:
        return Lark.open("grammar.lark", rel_to=__file__, parser="lalr", propagate_positions=True,
                         maybe_placeholders=False, cache=True)
    except OSError:
        return Lark.open("grammar.lark", rel_to=__file__, parser="lalr", propagate_positions=True,
                         maybe_placeholders=False)


_ESCAPES = re.compile(r'\\(x[0-9A-Fa-f]{1,2}|[0-7]{1,3}|.)', re.S)
_SIMPLE_ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "\\": "\\", '"': '"', "'": "'", "a": "\a",
                   "b": "\b", "f": "\f", "v": "\v", "0": "\0", "?": "?"}


class _Builder(Transformer):
    """lark tree -> nodes, every node with the Span of its text."""

    def __init__(self, pos: Positions) -> None:
        super().__init__()
        self._positions = pos

    def _span(self, meta) -> Span:
        return self._positions.span(meta.start_pos, meta.end_pos)

    def _tok(self, tok: Token) -> Span:
        return self._positions.span(tok.start_pos, tok.end_pos)

    # program structure
    @v_args(meta=True)
    def start(self, meta, children):
        final = None
        if children and isinstance(children[-1], tuple) and children[-1][0] == "final":
            final = children.pop()[1]
        span = self._span(meta) if not meta.empty else Span(1, 1, 1, 1)
        return N.Program(span, children, final)

    def final_expr(self, children):
        return ("final", children[0])

    @v_args(meta=True)
    def funcdef(self, meta, children):
        rtype, rspan = children[0]
        name = children[1]
        self._not_keyword(name)
        params = children[2] if len(children) == 4 else []
        body = children[-1]
        return N.FuncDef(self._span(meta), rtype, str(name), self._tok(name), params, body)

    def params(self, children):
        return list(children)

    @v_args(meta=True)
    def param(self, meta, children):
        (ptype, _), name = children
        self._not_keyword(name)
        return N.Param(self._span(meta), ptype, str(name))

    def type_(self, children):
        tok = children[0]
        return TYPE_NAMES[str(tok)], self._tok(tok)

    def decl_stmt(self, children):
        return children[0]

    @v_args(meta=True)
    def decl(self, meta, children):
        (dtype, tspan), *items = children
        return N.VarDecl(self._span(meta), dtype, tspan, items)

    @v_args(meta=True)
    def declarator(self, meta, children):
        name = children[0]
        self._not_keyword(name)
        init = children[1] if len(children) > 1 else None
        return N.Declarator(self._tok(name), str(name), init)

    @v_args(meta=True)
    def block(self, meta, children):
        return N.Block(self._span(meta), list(children))

    @v_args(meta=True)
    def if_stmt(self, meta, children):
        orelse = children[2] if len(children) > 2 else None
        return N.If(self._span(meta), children[0], children[1], orelse)

    @v_args(meta=True)
    def while_stmt(self, meta, children):
        return N.While(self._span(meta), children[0], children[1])

    @v_args(meta=True)
    def for_stmt(self, meta, children):
        init, cond, step, body = children
        return N.For(self._span(meta), init, cond, step, body)

    @v_args(meta=True)
    def for_init(self, meta, children):
        if not children:
            return None
        c = children[0]
        return c if isinstance(c, N.VarDecl) else N.ExprStmt(c.span, c)

    def for_cond(self, children):
        return children[0] if children else None

    for_step = for_cond

    @v_args(meta=True)
    def break_stmt(self, meta, children):
        return N.Break(self._span(meta))

    @v_args(meta=True)
    def continue_stmt(self, meta, children):
        return N.Continue(self._span(meta))

    @v_args(meta=True)
    def return_stmt(self, meta, children):
        return N.Return(self._span(meta), children[0] if children else None)

    @v_args(meta=True)
    def expr_stmt(self, meta, children):
        return N.ExprStmt(self._span(meta), children[0])

    @v_args(meta=True)
    def empty_stmt(self, meta, children):
        return N.Empty(self._span(meta))

    # expressions
    @v_args(meta=True)
    def assign(self, meta, children):
        target, op, value = children
        return N.Assign(self._span(meta), op, target, value)

    def assign_op(self, children):
        return str(children[0])

    def _op(self, children):
        return (str(children[0]), self._tok(children[0]))

    or_op = and_op = eq_op = rel_op = add_op = mul_op = pow_op = _op

    @v_args(meta=True)
    def binop(self, meta, children):
        left, (op, opspan), right = children
        return N.Binary(self._span(meta), op, left, right, opspan)

    @v_args(meta=True)
    def neg(self, meta, children):
        return N.Unary(self._span(meta), "-", children[0])

    @v_args(meta=True)
    def pos(self, meta, children):
        return N.Unary(self._span(meta), "+", children[0])

    @v_args(meta=True)
    def not_(self, meta, children):
        return N.Unary(self._span(meta), "!", children[0])

    @v_args(meta=True)
    def preinc(self, meta, children):
        return N.IncDec(self._span(meta), "++", True, children[0])

    @v_args(meta=True)
    def predec(self, meta, children):
        return N.IncDec(self._span(meta), "--", True, children[0])

    @v_args(meta=True)
    def postinc(self, meta, children):
        return N.IncDec(self._span(meta), "++", False, children[0])

    @v_args(meta=True)
    def postdec(self, meta, children):
        return N.IncDec(self._span(meta), "--", False, children[0])

    @v_args(meta=True)
    def index(self, meta, children):
        return N.Index(self._span(meta), children[0], children[1])

    @v_args(meta=True)
    def transpose(self, meta, children):
        return N.Transpose(self._span(meta), children[0])

    @v_args(meta=True)
    def number(self, meta, children):
        text = str(children[0])
        value: int | float = float(text) if any(ch in text for ch in ".eE") else int(text)
        return N.Num(self._tok(children[0]), value)

    @v_args(meta=True)
    def string(self, meta, children):
        tok = children[0]
        return N.Str(self._tok(tok), _unescape(str(tok)[1:-1]))

    def _not_keyword(self, tok: Token) -> None:
        if str(tok) in KEYWORDS:
            raise JointLangSyntaxError(f"'{tok}' is a reserved word and cannot be used as a name", self._tok(tok),
                                       hint="choose another name")

    @v_args(meta=True)
    def name(self, meta, children):
        self._not_keyword(children[0])
        return N.Name(self._tok(children[0]), str(children[0]))

    @v_args(meta=True)
    def call(self, meta, children):
        name = children[0]
        self._not_keyword(name)
        args = children[1] if len(children) > 1 else []
        return N.Call(self._span(meta), str(name), self._tok(name), args)

    @v_args(meta=True)
    def matrix(self, meta, children):
        return N.MatrixLit(self._span(meta), [r for r in children])

    def args(self, children):
        return list(children)

    row = args


def _unescape(body: str) -> str:
    def repl(m: re.Match) -> str:
        e = m.group(1)
        if e in _SIMPLE_ESCAPES:
            return _SIMPLE_ESCAPES[e]
        if e[0] == "x":
            return chr(int(e[1:], 16))
        if e[0] in "01234567":
            return chr(int(e, 8))
        return e
    return _ESCAPES.sub(repl, body)


# ---- parse -------------------------------------------------------------------------------

def parse(source: str, filename: str = "<cell>", *, cell: bool = False) -> N.Program:
    """Parse a whole source; raises JointLangSyntaxError with the first problem found."""
    pos = Positions(source)
    prep = prepare(source)
    if prep.unclosed_comment is not None:
        raise JointLangSyntaxError("comment '/*' is never closed", pos.span(prep.unclosed_comment, prep.unclosed_comment + 2),
                                   hint="end the comment with '*/'", source=source, filename=filename)
    if prep.unclosed_string is not None:
        raise JointLangSyntaxError("string is not closed on this line", pos.span(prep.unclosed_string),
                                   hint="add the closing '\"'; to continue a string on the next line write '\\n' inside it",
                                   source=source, filename=filename)
    try:
        tree = _lark().parse(prep.text)
        program = _Builder(pos).transform(tree)
    except UnexpectedInput as exc:
        raise _syntax_error(exc, source, prep, pos, filename) from None
    except VisitError as exc:   # an error raised while building nodes
        err = exc.orig_exc
        if isinstance(err, JointLangSyntaxError):
            raise err.located(None, source, filename) from None
        raise err from None
    if program.final is not None and not cell:
        end = program.final.span
        raise JointLangSyntaxError("missing ';' at the end of the statement",
                                   Span(end.end_line, end.end_col, end.end_line, end.end_col + 1),
                                   source=source, filename=filename)
    return program


_WORDS = {"NAME": "a name", "NUMBER": "a number", "STRING": "a string", "$END": "the end of the input"}
_EXPR_START = {"NAME", "NUMBER", "STRING"}
_OPERATORS = {"+", "-", "*", "/", "%", "^", "<", "<=", ">", ">=", "==", "!=", "&&", "||", "=", "+=", "-=", "*=", "/=", "%="}


def _terminal_text(name: str) -> str | None:
    try:
        term = _lark().get_terminal(name)
    except KeyError:
        return None
    if term.pattern.type == "str":
        return term.pattern.value
    return None


def _expected_words(expected: set[str]) -> str:
    names = set(expected)
    words: list[str] = []
    if _EXPR_START <= names:
        names -= _EXPR_START
        names -= {t for t in list(names) if _terminal_text(t) in ("(", "[", "-", "+", "!", "++", "--")}
        words.append("an expression")
    operators = {t for t in names if _terminal_text(t) in _OPERATORS}
    if len(operators) > 3:
        names -= operators
        names -= {t for t in list(names) if _terminal_text(t) in ("[", "'", "++", "--")}
        words.append("an operator")
    types = {t for t in names if _terminal_text(t) in ("int", "double", "string", "matrix", "void")}
    if len(types) == 5:
        names -= types
        words.append("a type")
    texts = []
    for t in sorted(names):
        if t in _WORDS:
            words.append(_WORDS[t])
        else:
            text = _terminal_text(t)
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


def _syntax_error(exc: UnexpectedInput, source: str, prep: Prepared, pos: Positions, filename: str) -> JointLangSyntaxError:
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
        }.get(ch)
        return err(f"unexpected character '{ch}'", exc.pos_in_stream, hint=hint)

    if isinstance(exc, UnexpectedEOF):
        expected = set(exc.expected)
        tok = Token("$END", "")
        at = len(source)
    else:
        expected = set(exc.expected)
        tok = exc.token

    if tok.type == "$END" and prep.open:
        ch, off = prep.open[-1]
        want = {"(": ")", "[": "]", "{": "}"}[ch]
        what = {"{": "block", "(": "parenthesis", "[": "bracket"}[ch]
        return err(f"this '{ch}' is never closed", off, hint=f"add '{want}' to close the {what}")

    start = len(source) if tok.type == "$END" else tok.start_pos
    semi = any(_terminal_text(t) == ";" for t in expected)
    prev_end = _previous_token_end(prep.text, start)
    if semi and prev_end is not None:
        prev_line = pos.line_col(prev_end - 1)[0]
        tok_line = pos.line_col(start)[0] if start < len(source) else prev_line + 1
        if tok_line > prev_line or tok.type == "$END" or str(tok) == "}":
            return err("missing ';' at the end of the statement", prev_end)

    if tok.type != "$END" and any(_terminal_text(t) == ")" for t in expected) and str(tok) in (";", "{", "}"):
        opens = [off for ch, off in prep.open if ch == "(" and off < start]
        if opens:
            ol, oc = pos.line_col(opens[-1])
            return err(f"missing ')' to close the '(' at line {ol}, column {oc}", start, start + 1)

    if str(tok) == "else" and tok.type != "STRING":
        return err("'else' without a matching 'if'", start, start + 4,
                   hint="an 'else' must directly follow the statement or block of an 'if'")

    # the first word of the statement the error is in: 'switch (x) {', 'do {' ...
    stmt_start = max(prep.text.rfind(ch, 0, start) for ch in ";{}") + 1
    first = _IDENT.match(prep.text[stmt_start:start].lstrip())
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
    if tok.type == "NAME" and str(tok) in C_ONLY_WORDS:
        return err(f"'{tok}' is not part of JointLang", tok.start_pos, tok.end_pos, hint=C_ONLY_WORDS[str(tok)])

    end = start + max(1, len(str(tok))) if tok.type != "$END" else None
    # LALR merges states, so closers can be listed that no bracket open here could use
    inner = prepare(source[:start]).open
    innermost = inner[-1][0] if inner else None
    drop = {")": innermost != "(", "]": innermost != "[", ",": innermost not in ("(", "[")}
    expected = {t for t in expected if not drop.get(_terminal_text(t) or "", False)} or expected
    message = f"unexpected {_describe(tok)}; expected {_expected_words(expected)}"
    hint = None
    if str(tok) == "else":
        hint = "an 'else' must follow the statement or block of an 'if'"
    elif str(tok) == "=" and any(_terminal_text(t) == "==" for t in expected):
        hint = "to compare, write '=='"
    return err(message, start, end, hint=hint)


# ---- completeness (the kernel's is_complete) ---------------------------------------------

def completeness(source: str) -> tuple[str, str]:
    """("complete" | "incomplete" | "invalid", indent) for a console's is_complete request.

    Incomplete while a brace, bracket, parenthesis, string or comment is open, or the input ends where
    more input could finish it; invalid when no further input can fix it.
    """
    prep = prepare(source)
    depth = sum(1 for ch, _ in prep.open if ch == "{")
    indent = "    " * depth
    if prep.mismatch is not None:
        return "invalid", ""
    if prep.unclosed_comment is not None or prep.unclosed_string is not None:
        return "incomplete", indent
    if prep.open:
        return "incomplete", indent
    try:
        _lark().parse(prep.text)
    except UnexpectedInput as exc:
        at_end = isinstance(exc, UnexpectedEOF) or (isinstance(exc, UnexpectedToken) and exc.token.type == "$END")
        if at_end:
            stripped = source.rstrip()
            if stripped.endswith((")", "else", "=", ",", "+", "-", "*", "/", "&&", "||", "<", ">", "^", "!")):
                return "incomplete", indent
        return "invalid", ""
    try:
        parse(source, cell=True)
    except JointLangSyntaxError:
        return "invalid", ""
    return "complete", ""
