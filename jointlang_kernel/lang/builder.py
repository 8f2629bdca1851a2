"""Builds the syntax tree while lark parses: the transformer run inside the LALR parser.

Each grammar rule is a method named after it (or a rule bound to its node class by the small
factories below); lark calls it when it reduces that rule, so no parse tree is ever made.  The
parser keeps every token (``keep_all_tokens``), so each callback sees its rule's first and last
token and every node gets the Span of its text.  A callback returns ``(node, start, end)``: the node
and the character offsets its rule covers, parentheses around it included; a parent's text runs
from its first child's start to its last child's end.  A node's own span leaves the parentheses out
(``(a + b)`` keeps the span of ``a + b``); its parent's span takes them in.

(lark's ``propagate_positions`` fills in ``meta`` on Tree results only, and passes no meta to a
transformer run inside the parser, so the spans come from the tokens.)
"""

from __future__ import annotations

from lark import Token, Transformer

from jointlang_kernel.errors import JointLangSyntaxError, Span
from jointlang_kernel.lang import nodes as N
from jointlang_kernel.lang.keywords import KEYWORDS
from jointlang_kernel.lang.source import EscapeError, Positions, unescape
from jointlang_kernel.lang.types import TYPE_NAMES


_PRECEDENCE = {"||": 1, "&&": 2, "==": 3, "!=": 3, "<": 4, "<=": 4, ">": 4, ">=": 4,
               "+": 5, "-": 5, "*": 6, "/": 6, "%": 6, "\\": 6, ".*": 6, "./": 6,
               ":": 4.5}      # MATLAB's range a:b binds looser than + and tighter than <


def _prefix(cls, op: str, *flags):
    """``OP operand`` -> cls(span, op, [*flags,] operand): unary minus, plus, not, ++x, --x."""
    def build(self, children):
        tok, (operand, _, e) = children
        return cls(self._range(tok.start_pos, e), op, *flags, operand), tok.start_pos, e
    return build


def _postfix(cls, op: str, *flags):
    """``operand OP`` -> cls(span, op, [*flags,] operand): x++ and x--."""
    def build(self, children):
        (operand, s, _), tok = children
        return cls(self._range(s, tok.end_pos), op, *flags, operand), s, tok.end_pos
    return build


def _tokens_only(cls):
    """A statement of keywords and punctuation only: ``break;``, ``continue;``, ``;``."""
    def build(self, children):
        s, e = children[0].start_pos, children[-1].end_pos
        return cls(self._range(s, e)), s, e
    return build


class Builder(Transformer):
    """One instance serves the process (lark keeps it in its parse table callbacks); the parser
    gives it the Positions of the text being parsed, under a lock, with :meth:`parsing`.

    A problem the grammar lets through (a reserved word used as a name, C's octal ``010``) is
    remembered, not raised, so that a syntax error anywhere in the source is reported first (the
    tree is only valid once lark has read all of it).
    """

    def __init__(self) -> None:
        super().__init__(visit_tokens=False)
        self._positions: Positions | None = None
        self.first_problem: JointLangSyntaxError | None = None

    def parsing(self, positions: Positions | None) -> None:
        """Start (or, with None, end) the build of one text's tree."""
        self._positions = positions
        self.first_problem = None

    def _range(self, start: int, end: int) -> Span:
        return self._positions.span(start, end)

    def _tok(self, tok: Token) -> Span:
        return self._positions.span(tok.start_pos, tok.end_pos)

    def _problem(self, message: str, tok: Token, hint: str) -> None:
        """Remember the first problem the grammar accepts but JointLang does not."""
        if self.first_problem is None:
            self.first_problem = JointLangSyntaxError(message, self._tok(tok), hint=hint)

    def _not_keyword(self, tok: Token) -> None:
        if self.first_problem is None and tok in KEYWORDS:
            self._problem(f"'{tok}' is a reserved word and cannot be used as a name", tok, "choose another name")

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
        params = (children[3] if len(children) == 6 else []) or []
        for k, p in enumerate(params, 1):
            if p.name is None and self.first_problem is None:
                self.first_problem = JointLangSyntaxError(
                    f"parameter {k} of '{name}' needs a name (only a prototype may leave it out)", p.span,
                    hint=f"write e.g. '{p.type} x'")
        body, _, end = children[-1]
        return (N.FuncDef(self._range(tok.start_pos, end), TYPE_NAMES[tok], str(name), self._tok(name), params, body),
                tok.start_pos, end)

    def params(self, children):
        """The parameters; C's ``f(void)`` (one nameless void) is none."""
        out = children[::2]
        if len(out) == 1 and out[0].type is TYPE_NAMES["void"] and out[0].name is None and not out[0].const:
            return []
        return out

    def param(self, children):
        const = children[0] if children[0].type == "CONST" else None
        rest = children[1:] if const is not None else children
        tok, name = rest[0], (rest[1] if len(rest) > 1 else None)
        first = const if const is not None else tok
        if name is not None:
            self._not_keyword(name)
        last = name if name is not None else tok
        return N.Param(self._range(first.start_pos, last.end_pos), TYPE_NAMES[tok], None if name is None else str(name),
                       const=const is not None)

    def prototype(self, children):
        tok, name = children[0], children[1]
        self._not_keyword(name)
        params = children[3] if len(children) == 6 else []
        semi = children[-1]
        return (N.Prototype(self._range(tok.start_pos, semi.end_pos), TYPE_NAMES[tok], str(name), self._tok(name),
                            params), tok.start_pos, semi.end_pos)

    def do_stmt(self, children):
        tok, (body, _, _), semi = children[0], children[1], children[-1]
        return N.DoWhile(self._range(tok.start_pos, semi.end_pos), body, children[4][0]), tok.start_pos, semi.end_pos

    def type_(self, children):
        return children[0]

    def decl_stmt(self, children):
        decl, semi = children
        return decl[0], decl[1], semi.end_pos

    def decl(self, children):
        const = children[0] if type(children[0]) is not tuple and children[0].type == "CONST" else None
        if const is not None:
            children = children[1:]
        tok = children[0]
        end = children[-1][2]
        first = const if const is not None else tok
        return (N.VarDecl(self._range(first.start_pos, end), TYPE_NAMES[tok], self._tok(tok),
                          [c[0] for c in children[1::2]], const is not None), first.start_pos, end)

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

    pow_op = _op

    neg, pos, not_ = _prefix(N.Unary, "-"), _prefix(N.Unary, "+"), _prefix(N.Unary, "!")
    preinc, predec = _prefix(N.IncDec, "++", True), _prefix(N.IncDec, "--", True)
    postinc, postdec = _postfix(N.IncDec, "++", False), _postfix(N.IncDec, "--", False)
    break_stmt, continue_stmt, empty_stmt = _tokens_only(N.Break), _tokens_only(N.Continue), _tokens_only(N.Empty)

    def cast(self, children):
        lp, tok, _, (operand, _, e) = children
        return N.Cast(self._range(lp.start_pos, e), TYPE_NAMES[tok], self._tok(tok), operand), lp.start_pos, e

    def binop_chain(self, children):
        """``a OP b OP c ...`` -> nested Binary nodes by C's precedence, each level left-associative;
        C's ``c ? a : b`` (the lowest, split first) and MATLAB's ranges ``a:b``, ``a:s:b``."""
        return self._chain(children[0::2], list(children[1::2]))

    def _chain(self, operands, toks):
        if "?" in toks:
            q = toks.index("?")
            depth = 0
            for j in range(q + 1, len(toks)):
                if toks[j] == "?":
                    depth += 1
                elif toks[j] == ":":
                    if depth == 0:
                        break
                    depth -= 1
            else:
                self._problem("'?' needs its ':' (C's cond ? a : b)", toks[q], "write cond ? a : b")
                return self._chain(operands[:q + 1], toks[:q])      # the tree is not used
            cond, s, _ = self._chain(operands[:q + 1], toks[:q])
            then = self._chain(operands[q + 1:j + 1], toks[q + 1:j])[0]
            orelse, _, e = self._chain(operands[j + 1:], toks[j + 1:])
            return N.Ternary(self._range(s, e), cond, then, orelse), s, e
        if len(toks) == 0:
            return operands[0]
        ops = [(str(tok), self._tok(tok)) for tok in toks]
        out, pending = [operands[0]], []
        ranges = set()          # the ranges made here (a parenthesised (a:b) is not a:b's start)

        def combine():
            op, opspan = pending.pop()
            right, _, e = out.pop()
            left, s, _ = out.pop()
            if op == ":":
                if type(left) is N.Range and id(left) in ranges and left.step is None:
                    node = N.Range(self._range(s, e), left.start, left.stop, right)
                else:
                    node = N.Range(self._range(s, e), left, None, right)
                ranges.add(id(node))
                out.append((node, s, e))
                return
            out.append((N.Binary(self._range(s, e), op, left, right, opspan), s, e))

        for (op, opspan), operand in zip(ops, operands[1:]):
            while pending and _PRECEDENCE[pending[-1][0]] >= _PRECEDENCE[op]:
                combine()
            pending.append((op, opspan))
            out.append(operand)
        while pending:
            combine()
        return out[0]

    def binop(self, children):
        (left, s, _), (op, opspan), (right, _, e) = children
        return N.Binary(self._range(s, e), op, left, right, opspan), s, e

    def index(self, children):
        (target, s, _), _, args, close = children
        return N.Index(self._range(s, close.end_pos), target, args), s, close.end_pos

    def transpose(self, children):
        (operand, s, _), tok = children
        return N.Transpose(self._range(s, tok.end_pos), operand), s, tok.end_pos

    def number(self, children):
        tok = children[0]
        if tok[:2] in ("0x", "0X"):          # C's hexadecimal int, 0x1F is 31
            return N.Num(self._tok(tok), int(tok, 16)), tok.start_pos, tok.end_pos
        value: int | float = float(tok) if ("." in tok or "e" in tok or "E" in tok) else int(tok)
        if type(value) is int and self._positions.source[tok.end_pos:tok.end_pos + 1] == ".":
            value = float(value)     # '5.*c', '9/5./2': C reads the number 5., MATLAB 5 .* c; both a double
        if type(value) is int and tok[0] == "0" and len(tok) > 1:
            self._leading_zero(tok, value)
        return N.Num(self._tok(tok), value), tok.start_pos, tok.end_pos

    def _leading_zero(self, tok: Token, value: int) -> None:
        """C reads ``010`` as octal 8: refuse a leading zero wherever C's value would differ."""
        if set(tok) <= set("01234567"):
            octal = int(tok, 8)
            if octal != value:
                self._problem(f"'{tok}' is an octal number in C (the value {octal}); JointLang has no octal numbers",
                              tok, f"write {octal} for C's value, or {value} without the leading zero")
        else:
            self._problem(f"'{tok}' has a leading zero, which makes it an (invalid) octal number in C", tok,
                          f"write {value} without the leading zero")

    def string(self, children):
        tok = children[0]
        try:
            value = unescape(tok[1:-1])
        except EscapeError as err:
            if self.first_problem is None:
                start = tok.start_pos + 1 + err.offset
                self.first_problem = JointLangSyntaxError(str(err), self._range(start, start + 2), hint=err.hint)
            value = ""
        return N.Str(self._tok(tok), value), tok.start_pos, tok.end_pos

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

    def parenthesized(self, children):
        """( expr ): the inner node, with the parentheses in its extent."""
        return children[1][0], children[0].start_pos, children[2].end_pos

    def matrix(self, children):
        lb, rb = children[0], children[-1]
        return (N.MatrixLit(self._range(lb.start_pos, rb.end_pos), [r for r in children if type(r) is list]),
                lb.start_pos, rb.end_pos)

    def args(self, children):
        return [c[0] for c in children[::2]]

    def row(self, children):
        return [c[0] for c in children[::2]]

    def colon(self, children):
        tok = children[0]
        return N.Colon(self._tok(tok)), tok.start_pos, tok.end_pos


class _Final:
    """A cell's last bare expression, on its way to the Program."""

    __slots__ = ("expr",)

    def __init__(self, expr: N.Expr) -> None:
        self.expr = expr


def missing_rules(builder: Builder, rules) -> list[str]:
    """Grammar rules that would build a lark Tree because the builder has no method for them:
    every rule that is not inlined (``_rule``, or a ``?rule`` alternative of one symbol) needs one."""
    missing = set()
    for rule in rules:
        name = rule.alias or rule.origin.name
        if name.startswith("_") or (rule.options.expand1 and len(rule.expansion) == 1 and not rule.alias):
            continue
        if not callable(getattr(builder, name, None)):
            missing.add(name)
    return sorted(missing)
