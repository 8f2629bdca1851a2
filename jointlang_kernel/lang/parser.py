"""Source text -> syntax tree (nodes.Program), with student-friendly syntax errors.

Parsing is lark LALR over the grammar in grammar.lark.  Before lark sees the text,
:func:`prepare` makes one pass over it that lark cannot do context-free: it blanks comments,
and inside matrix literals it turns element-separating whitespace into ',' and row-ending
newlines into ';' (MATLAB's rule: ``[1 -2]`` has two elements, ``[1 - 2]`` and ``[1-2]``
one).  The pass replaces characters one for one, so offsets into the prepared text are
offsets into the student's text; line and column are computed from the original source.
The nodes are built while lark parses (no parse tree is made), in a lean loop over lark's own
parse table and lexers (see :func:`_run_lark`).
"""

from __future__ import annotations

import bisect
import functools
import re
import threading
from dataclasses import dataclass, field

from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken
from lark.parse_tree_builder import ExpandSingleChild
from lark.parsers.lalr_analysis import Shift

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
        starts = self.starts
        line = bisect.bisect_right(starts, start)          # 1-based
        first = starts[line - 1]
        if end is None or end <= start:
            end = start + 1
        if line == len(starts) or end < starts[line]:     # ends on the same line
            return Span(line, start - first + 1, line, end - first + 1)
        end_line = bisect.bisect_right(starts, end)
        return Span(line, start - first + 1, end_line, end - starts[end_line - 1] + 1)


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

def _cache_file() -> str | bool:
    """Where lark keeps the built parser tables: a per-user cache dir (not the shared temp dir,
    whose files another user could plant), or no cache at all when that is not writable."""
    import hashlib
    import os
    from pathlib import Path

    grammar = Path(__file__).with_name("grammar.lark").read_bytes()
    digest = hashlib.sha256(grammar).hexdigest()[:16]
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "jointlang"
    try:
        base.mkdir(parents=True, exist_ok=True)
        if not os.access(base, os.W_OK):
            return False
    except OSError:
        return False
    return str(base / f"grammar-{digest}.lark")


class _Builder:
    """Builds the nodes while lark parses (its inline transformer), every node with the Span of its text.

    The parser keeps every token (``keep_all_tokens``), so each callback sees its rule's first and
    last token.  A callback returns ``(node, start, end)``: the node and the character offsets its
    rule covers, parentheses around it included; a parent's text runs from its first child's start
    to its last child's end.  A node's own span leaves the parentheses out (``(a + b)`` keeps the
    span of ``a + b``), and its parent's span takes them in.  Tokens carry ``start_pos``/``end_pos``.

    Method names are rule names (lark looks them up by name; a terminal's name, e.g. ``NAME``, would
    make a lexer callback).  One instance serves the process; ``_parse_prepared`` gives it the
    Positions of the text being parsed (under a lock).  A reserved word used as a name is remembered, not raised, so that a
    syntax error anywhere in the source is reported first (the tree is only valid once lark has
    read all of it).
    """

    def __init__(self) -> None:
        self._positions: Positions | None = None
        self.keyword_error: JointLangSyntaxError | None = None

    def _range(self, start: int, end: int) -> Span:
        return self._positions.span(start, end)

    def _tok(self, tok: Token) -> Span:
        return self._positions.span(tok.start_pos, tok.end_pos)

    def _not_keyword(self, tok: Token) -> None:
        if self.keyword_error is None and tok in KEYWORDS:
            self.keyword_error = JointLangSyntaxError(
                f"'{tok}' is a reserved word and cannot be used as a name", self._tok(tok), hint="choose another name")

    # program structure
    def start(self, children):
        span = self._range(children[0][1], children[-1][2]) if children else Span(1, 1, 1, 1)
        final = children.pop()[0].expr if children and type(children[-1][0]) is _Final else None
        return N.Program(span, [c[0] for c in children], final)

    def final_expr(self, children):
        expr, s, e = children[0]
        return _Final(expr), s, e

    def funcdef(self, children):
        tok, name = children[0], children[1]
        self._not_keyword(name)
        params = children[3] if len(children) == 6 else []
        body, _, end = children[-1]
        return (N.FuncDef(self._range(tok.start_pos, end), TYPE_NAMES[tok], str(name), self._tok(name), params, body),
                tok.start_pos, end)

    def params(self, children):
        return children[::2]

    def param(self, children):
        tok, name = children
        self._not_keyword(name)
        return N.Param(self._range(tok.start_pos, name.end_pos), TYPE_NAMES[tok], str(name))

    def type_(self, children):
        return children[0]

    def decl_stmt(self, children):
        decl, semi = children
        return decl[0], decl[1], semi.end_pos

    def decl(self, children):
        tok = children[0]
        end = children[-1][2]
        return (N.VarDecl(self._range(tok.start_pos, end), TYPE_NAMES[tok], self._tok(tok),
                          [c[0] for c in children[1::2]]), tok.start_pos, end)

    def declarator(self, children):
        name = children[0]
        self._not_keyword(name)
        if len(children) == 1:
            return N.Declarator(self._tok(name), str(name), None), name.start_pos, name.end_pos
        init, _, end = children[2]
        return N.Declarator(self._tok(name), str(name), init), name.start_pos, end

    def block(self, children):
        lb, rb = children[0], children[-1]
        return (N.Block(self._range(lb.start_pos, rb.end_pos), [c[0] for c in children[1:-1]]),
                lb.start_pos, rb.end_pos)

    def if_stmt(self, children):
        tok = children[0]
        then, _, end = children[4]
        orelse = None
        if len(children) > 5:
            orelse, _, end = children[6]
        return N.If(self._range(tok.start_pos, end), children[2][0], then, orelse), tok.start_pos, end

    def while_stmt(self, children):
        tok = children[0]
        body, _, end = children[4]
        return N.While(self._range(tok.start_pos, end), children[2][0], body), tok.start_pos, end

    def for_stmt(self, children):
        tok = children[0]
        body, _, end = children[8]
        return (N.For(self._range(tok.start_pos, end), children[2], children[4], children[6], body),
                tok.start_pos, end)

    def for_init(self, children):
        if not children:
            return None
        c = children[0][0]
        return c if type(c) is N.VarDecl else N.ExprStmt(c.span, c)

    def for_cond(self, children):
        return children[0][0] if children else None

    for_step = for_cond

    def _first_to_last(self, children):
        """A statement spanning its tokens: break ; / continue ; / ;"""
        s, e = children[0].start_pos, children[-1].end_pos
        return self._range(s, e), s, e

    def break_stmt(self, children):
        span, s, e = self._first_to_last(children)
        return N.Break(span), s, e

    def continue_stmt(self, children):
        span, s, e = self._first_to_last(children)
        return N.Continue(span), s, e

    def empty_stmt(self, children):
        span, s, e = self._first_to_last(children)
        return N.Empty(span), s, e

    def return_stmt(self, children):
        s, e = children[0].start_pos, children[-1].end_pos
        return N.Return(self._range(s, e), children[1][0] if len(children) == 3 else None), s, e

    def expr_stmt(self, children):
        (expr, s, _), semi = children
        return N.ExprStmt(self._range(s, semi.end_pos), expr), s, semi.end_pos

    # expressions
    def assign(self, children):
        (target, s, _), op, (value, _, e) = children
        return N.Assign(self._range(s, e), op, target, value), s, e

    def assign_op(self, children):
        return str(children[0])

    def _op(self, children):
        tok = children[0]
        return str(tok), self._tok(tok)

    or_op = and_op = eq_op = rel_op = add_op = mul_op = pow_op = _op

    def binop(self, children):
        (left, s, _), (op, opspan), (right, _, e) = children
        return N.Binary(self._range(s, e), op, left, right, opspan), s, e

    def neg(self, children):
        tok, (operand, _, e) = children
        return N.Unary(self._range(tok.start_pos, e), "-", operand), tok.start_pos, e

    def pos(self, children):
        tok, (operand, _, e) = children
        return N.Unary(self._range(tok.start_pos, e), "+", operand), tok.start_pos, e

    def not_(self, children):
        tok, (operand, _, e) = children
        return N.Unary(self._range(tok.start_pos, e), "!", operand), tok.start_pos, e

    def preinc(self, children):
        tok, (target, _, e) = children
        return N.IncDec(self._range(tok.start_pos, e), "++", True, target), tok.start_pos, e

    def predec(self, children):
        tok, (target, _, e) = children
        return N.IncDec(self._range(tok.start_pos, e), "--", True, target), tok.start_pos, e

    def postinc(self, children):
        (target, s, _), tok = children
        return N.IncDec(self._range(s, tok.end_pos), "++", False, target), s, tok.end_pos

    def postdec(self, children):
        (target, s, _), tok = children
        return N.IncDec(self._range(s, tok.end_pos), "--", False, target), s, tok.end_pos

    def index(self, children):
        (target, s, _), _, args, close = children
        return N.Index(self._range(s, close.end_pos), target, args), s, close.end_pos

    def transpose(self, children):
        (operand, s, _), tok = children
        return N.Transpose(self._range(s, tok.end_pos), operand), s, tok.end_pos

    def number(self, children):
        tok = children[0]
        value: int | float = float(tok) if ("." in tok or "e" in tok or "E" in tok) else int(tok)
        return N.Num(self._tok(tok), value), tok.start_pos, tok.end_pos

    def string(self, children):
        tok = children[0]
        return N.Str(self._tok(tok), _unescape(tok[1:-1])), tok.start_pos, tok.end_pos

    def name(self, children):
        tok = children[0]
        self._not_keyword(tok)
        return N.Name(self._tok(tok), str(tok)), tok.start_pos, tok.end_pos

    def call(self, children):
        name, close = children[0], children[-1]
        self._not_keyword(name)
        args = children[2] if len(children) == 4 else []
        return (N.Call(self._range(name.start_pos, close.end_pos), str(name), self._tok(name), args),
                name.start_pos, close.end_pos)

    def primary(self, children):
        """( expr ): the inner node, with the parentheses in its extent."""
        return children[1][0], children[0].start_pos, children[2].end_pos

    def matrix(self, children):
        lb, rb = children[0], children[-1]
        return (N.MatrixLit(self._range(lb.start_pos, rb.end_pos), [r for r in children if type(r) is list]),
                lb.start_pos, rb.end_pos)

    def args(self, children):
        return [c[0] for c in children[::2]]

    row = args


class _Final:
    """A cell's last bare expression, on its way to the Program."""

    __slots__ = ("expr",)

    def __init__(self, expr: N.Expr) -> None:
        self.expr = expr


_BUILDER = _Builder()
_PARSE_LOCK = threading.Lock()


@functools.lru_cache(maxsize=1)
def _lark() -> Lark:
    """The LALR parser (built once per process; the tables are cached per user when possible).

    It builds the nodes as it parses (``transformer=_BUILDER``): no parse tree is made, and the
    spans come from the tokens each rule keeps.
    """
    options = dict(rel_to=__file__, parser="lalr", propagate_positions=False, maybe_placeholders=False,
                   keep_all_tokens=True, transformer=_BUILDER)
    try:
        return Lark.open("grammar.lark", cache=_cache_file(), **options)
    except OSError:
        return Lark.open("grammar.lark", **options)


@functools.lru_cache(maxsize=1)
def _lean_setup(parser: Lark):
    """(parse table, per-state scanners) for _run_lark, or None when lark is not laid out as expected."""
    try:
        probe = parser.parse_interactive("")
        conf = probe.parser_state.parse_conf
        callbacks = conf.callbacks
        if any(isinstance(k, str) for k in callbacks):      # terminal callbacks: leave it to lark
            return None
        table = {}
        for state, row in conf.states.items():
            lean = {}
            for symbol, (action, arg) in row.items():
                if action is Shift:
                    lean[symbol] = (True, arg)
                else:
                    callback = callbacks[arg]
                    size = len(arg.expansion)
                    unit = size == 1 and type(callback) is ExpandSingleChild
                    lean[symbol] = (False, (size, None if unit else callback, arg.origin.name))
            table[state] = lean
        lexers = probe.lexer_thread.lexer.lexers          # the contextual lexer's, by parser state
        if set(lexers) != set(table):
            return None
        scanners = _Scanners(lexers)
        scanners[conf.start_state]                         # lark's scanner is laid out as expected
        return table, scanners, {}
    except Exception:   # pragma: no cover - another lark version
        return None


class _Scanners(dict):
    """Parser state -> (match, ignored types, callbacks, types that can hold a newline) of the
    contextual lexer's lexer for that state, made on first use (as lark builds them)."""

    def __init__(self, lexers: dict) -> None:
        super().__init__()
        self._lexers = lexers

    def __missing__(self, state):
        lexer = self._lexers[state]
        scanner = lexer.scanner
        patterns = [p.match for p in scanner._mres]
        if len(patterns) == 1:
            match = patterns[0]
        else:   # pragma: no cover - lark splits a scanner only past 100 terminals
            def match(text, pos):
                for one in patterns:
                    found = one(text, pos)
                    if found is not None:
                        return found
                return None
        entry = self[state] = (match, lexer.ignore_types, lexer.callback, lexer.newline_types)
        return entry


def _after_units(table: dict, top, below, kind: str):
    """The state after the unit reductions that token ``kind`` causes on top of ``below``.

    Each unit reduction pops ``top`` and pushes the goto of ``below`` for its rule, so the chain
    depends on these three only (_run_lark remembers it).  Stops where the next action is a shift,
    another reduction, or missing (a syntax error, raised from that state).
    """
    state = top
    while True:
        action = table[state].get(kind)
        if action is None or action[0] or action[1][1] is not None:
            return state
        state = table[below][action[1][2]][1]


def _run_lark(parser: Lark, text: str):
    """What ``parser.parse(text)`` returns (or raises), lexing and parsing in one lean loop.

    lark's own loop hashes and compares ``Rule`` objects in Python on every reduction and calls a
    wrapper for every unit rule (``?expr: assign`` ...), about 3.6 reductions per token here, and
    its lexer goes through several calls per token.  This loop reads a copy of lark's table whose
    reduce entries are resolved up front to (size, callback, rule name) -- a chain of unit rules
    that only pass their child on (callback None) is one remembered change of state -- and matches with the regex of lark's
    contextual lexer for the parser's state, making the Tokens lark makes.  Where no terminal
    matches, lark's own lexer is resumed at that point and raises its own error; the end of the
    input is fed through lark's ParserState.
    """
    setup = _lean_setup(parser)
    if setup is None:    # pragma: no cover - another lark version
        return parser.parse(text)
    table, scanners, units = setup
    interactive = parser.parse_interactive(text)
    lexer_thread = interactive.lexer_thread
    lexer_state = lexer_thread.state
    state = interactive.parser_state
    conf = state.parse_conf
    state_stack = state.state_stack
    value_stack = state.value_stack
    pos, line, line_start = 0, 1, 0
    end = len(text)
    token = None
    while pos < end:
        match, ignore, callbacks, newline_types = scanners[state_stack[-1]]
        found = match(text, pos)
        if found is None:
            counter = lexer_state.line_ctr
            counter.char_pos, counter.line, counter.line_start_pos = pos, line, line_start
            counter.column = pos - line_start + 1
            lexer_state.last_token = token
            next(iter(lexer_thread.lex(state)))      # raises lark's UnexpectedCharacters / UnexpectedToken
            raise RuntimeError("the lexer disagrees with lark's")   # pragma: no cover
        value, kind = found.group(), found.lastgroup
        start, start_line, start_col = pos, line, pos - line_start + 1
        if kind in newline_types:
            newlines = value.count("\n")
            if newlines:
                line += newlines
                line_start = pos + value.rindex("\n") + 1
        pos += len(value)
        if kind in ignore and kind not in callbacks:
            continue
        made = Token(kind, value, start, start_line, start_col, line, pos - line_start + 1, pos)
        if kind in callbacks:
            made = callbacks[kind](made)        # e.g. a NAME that is a keyword here
            if kind in ignore:
                continue
            kind = made.type
        token = made
        while True:                             # shift the token, after the reductions it completes
            top = state_stack[-1]
            try:
                shift, arg = table[top][kind]
            except KeyError:
                expected = {s for s in conf.states[top].keys() if s.isupper()}
                raise UnexpectedToken(token, expected, state=state, interactive_parser=None) from None
            if shift:
                state_stack.append(arg)
                value_stack.append(token)
                break
            size, callback, origin = arg
            if callback is None:                # unit rules: the value stays, only the state changes
                key = (top, state_stack[-2], kind)
                after = units.get(key)
                if after is None:
                    after = units[key] = _after_units(table, top, state_stack[-2], kind)
                state_stack[-1] = after
                continue
            if size:
                children = value_stack[-size:]
                del state_stack[-size:]
                del value_stack[-size:]
                value_stack.append(callback(children))
            else:
                value_stack.append(callback([]))
            state_stack.append(table[state_stack[-1]][origin][1])
    end_token = Token.new_borrow_pos("$END", "", token) if token else Token("$END", "", 0, 1, 1)
    return state.feed_token(end_token, True)


def _parse_prepared(text: str, pos: Positions) -> tuple[N.Program, JointLangSyntaxError | None]:
    """Parse prepared text into nodes; also the first reserved word used as a name, if any.

    Raises lark's UnexpectedInput for a syntax error.
    """
    parser = _lark()
    with _PARSE_LOCK:
        _BUILDER._positions = pos
        _BUILDER.keyword_error = None
        try:
            return _run_lark(parser, text), _BUILDER.keyword_error
        finally:
            _BUILDER._positions = None
            _BUILDER.keyword_error = None


_ESCAPES = re.compile(r'\\(x[0-9A-Fa-f]{1,2}|[0-7]{1,3}|.)', re.S)
_SIMPLE_ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "\\": "\\", '"': '"', "'": "'", "a": "\a",
                   "b": "\b", "f": "\f", "v": "\v", "0": "\0", "?": "?"}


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
        program, keyword_error = _parse_prepared(prep.text, pos)
    except UnexpectedInput as exc:
        raise _syntax_error(exc, source, prep, pos, filename) from None
    if keyword_error is not None:
        raise keyword_error.located(None, source, filename)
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
        _, keyword_error = _parse_prepared(prep.text, Positions(source))
    except UnexpectedInput as exc:
        at_end = isinstance(exc, UnexpectedEOF) or (isinstance(exc, UnexpectedToken) and exc.token.type == "$END")
        if at_end:
            stripped = source.rstrip()
            if stripped.endswith((")", "else", "=", ",", "+", "-", "*", "/", "&&", "||", "<", ">", "^", "!")):
                return "incomplete", indent
        return "invalid", ""
    # what parse(source, cell=True) would add: a reserved word used as a name
    if keyword_error is not None:
        return "invalid", ""
    return "complete", ""
