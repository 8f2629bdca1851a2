"""Checked tree -> Python ``ast`` -> code object.

Every Python node carries the JointLang line and column of the construct it comes from, so a
run-time error is reported at the student's source position (the interpreter reads the
failing instruction's position from the traceback).  Names are mangled (``jv_`` locals,
``jg_`` globals, ``jf_`` functions, ``jb_`` built-ins, ``_rt_`` run-time helpers), so nothing a
student writes can reach a Python object.  Where the static types are scalar, plain Python
operators are emitted: the scalar fast path calls no helper.
"""

from __future__ import annotations

import ast
import re
from typing import Mapping

from jointlang_kernel.errors import Span
from jointlang_kernel.lang import nodes as N
from jointlang_kernel.lang.builtins import CONSTANTS, MATRIX_FORM, STANDARD_BUILTINS, Builtin
from jointlang_kernel.lang.checker import Unit
from jointlang_kernel.lang.helpers import TOP, helper
from jointlang_kernel.lang.types import Type

I, D, S, M, V = Type.INT, Type.DOUBLE, Type.STRING, Type.MATRIX, Type.VOID

_CMP = {"<": ast.Lt, "<=": ast.LtE, ">": ast.Gt, ">=": ast.GtE, "==": ast.Eq, "!=": ast.NotEq}
_ARITH = {"+": ast.Add, "-": ast.Sub, "*": ast.Mult, "/": ast.Div}
_ELEMENTWISE = {".*": "emul", "./": "ediv", ".^": "epow"}
_MATRIX_OP = {"+": "madd", "-": "msub", "*": "mmul", "/": "mdiv", "^": "mpow"}


def _at(node, span: Span):
    """Give a Python node the JointLang position (columns 0-based, as Python keeps them)."""
    node.lineno = span.line
    node.col_offset = span.col - 1
    node.end_lineno = span.end_line or span.line
    node.end_col_offset = (span.end_col or span.col + 1) - 1
    return node


def _name(py: str, span: Span, store: bool = False) -> ast.Name:
    return _at(ast.Name(py, ast.Store() if store else ast.Load()), span)


def _call(helper: str, args: list[ast.expr], span: Span) -> ast.Call:
    return _at(ast.Call(_name(helper, span), args, []), span)


def _const(v, span: Span) -> ast.Constant:
    return _at(ast.Constant(v), span)


def _simple(e: N.Expr) -> bool:
    return isinstance(e, (N.Name, N.Num))


class Compiler(N.NodeVisitor, covers=(N.Stmt, N.Expr)):
    """A ``visit_<Stmt>`` gives a list of Python statements, a ``visit_<Expr>`` one Python expression.

    It reads the types the checker left on the nodes and raises nothing: every error a student
    can make is the checker's.
    """

    def __init__(self, unit: Unit, functions, builtins: Mapping[str, Builtin]) -> None:
        self.unit = unit
        self.functions = functions           # JointLang name -> checker.FuncSig
        self._current_return = V
        self.builtins = builtins
        self.steps: list[list[ast.stmt] | None] = []    # for-loop steps, for 'continue'
        self.tmp = 0
        self.bounds: dict[str, tuple[int, int]] = {}     # int variables' known range (Python name -> lo, hi)
        self._fixed: set[str] = set()                    # the function's int variables it never assigns
        self._indexed: list[tuple[ast.expr, int, int]] = []   # (the matrix, which index, of how many): 'end' 

    # ---- module ----------------------------------------------------------------------------
    def module(self) -> ast.Module:
        body: list[ast.stmt] = []
        for f in self.unit.functions:
            body.append(self._function(f))
        top_span = self.unit.program.span
        top_body: list[ast.stmt] = []
        if self.unit.top_locals_assigned:
            top_body.append(_at(ast.Global(sorted(self.unit.top_locals_assigned)), top_span))
        for s in self.unit.statements:
            top_body.extend(self.visit(s))
        final = self.unit.program.final
        if final is not None:
            top_body.append(_at(ast.Return(self._value(final)), final.span))
        if not top_body:
            top_body.append(_at(ast.Pass(), top_span))
        body.append(self._funcdef(TOP, [], top_body, top_span))
        # every node is positioned where it is made (_at), so no ast.fix_missing_locations pass
        return ast.Module(body, [])

    def _funcdef(self, name: str, params: list[str], body: list[ast.stmt], span: Span) -> ast.FunctionDef:
        args = ast.arguments(posonlyargs=[], args=[ast.arg(p) for p in params], vararg=None, kwonlyargs=[],
                             kw_defaults=[], kwarg=None, defaults=[])
        for a in args.args:
            _at(a, span)
        return _at(ast.FunctionDef(name, args, body, [], None), span)

    def _function(self, f: N.FuncDef) -> ast.FunctionDef:
        self._current_return = f.returns
        body: list[ast.stmt] = []
        if f.globals_assigned:
            body.append(_at(ast.Global(sorted(f.globals_assigned)), f.span))
        assigned = _assigned_names(f.body)
        self._fixed = {p.py for p in f.params if p.type is I and p.py not in assigned}
        body.extend(self._statements(f.body.body))
        self._fixed = set()
        if not body:
            body.append(_at(ast.Pass(), f.body.span))
        self._current_return = V
        return self._funcdef("jf_" + f.name, [p.py for p in f.params], body, f.name_span)

    # ---- statements ------------------------------------------------------------------------
    def _zero(self, t: Type, span: Span) -> ast.expr:
        if t is I:
            return _const(0, span)
        if t is D:
            return _const(0.0, span)
        if t is S:
            return _const("", span)
        return _call(helper("empty"), [], span)

    def visit_VarDecl(self, d: N.VarDecl) -> list[ast.stmt]:
        out = []
        for item in d.items:
            value = self._convert(item.init, d.type) if item.init is not None else self._zero(d.type, item.span)
            out.append(_at(ast.Assign([_name(item.py, item.span, True)], value), item.span))
        return out

    def _body(self, s: N.Node) -> list[ast.stmt]:
        out = self.visit(s)
        return out or [_at(ast.Pass(), s.span)]

    def visit_ExprStmt(self, s: N.ExprStmt) -> list[ast.stmt]:
        return self._expr_stmt(s.expr)

    def visit_Block(self, s: N.Block) -> list[ast.stmt]:
        return self._statements(s.body)

    def _statements(self, body: list[N.Node]) -> list[ast.stmt]:
        """A block's statements; after ``if (n < 2) return ...;`` on a parameter the function never
        assigns, the rest of the block knows n >= 2 (so fib(n - 1) needs no int range check)."""
        out: list[ast.stmt] = []
        saved = dict(self.bounds)
        for x in body:
            out.extend(self.visit(x))
            if type(x) is N.If and x.orelse is None and _always_returns(x.then):
                self._learn_from_guard(x.cond)
        self.bounds = saved
        return out

    def _learn_from_guard(self, c: N.Expr) -> None:
        if not (type(c) is N.Binary and c.op in ("<", "<=", ">", ">=") and type(c.left) is N.Name
                and c.left.py in self._fixed and type(c.right) is N.Num and type(c.right.value) is int):
            return
        k = c.right.value
        lo, hi = self.bounds.get(c.left.py, (_INT_MIN, _INT_MAX))
        if c.op == "<":
            lo = max(lo, k)
        elif c.op == "<=":
            lo = max(lo, k + 1)
        elif c.op == ">":
            hi = min(hi, k)
        else:
            hi = min(hi, k - 1)
        self.bounds[c.left.py] = (lo, hi)

    def _known_in_range(self, e: N.Expr) -> bool:
        """_in_int_range, or ``n + c`` / ``n - c`` with n's known range keeping it inside C's int."""
        if _in_int_range(e):
            return True
        if not (type(e) is N.Binary and e.op in ("+", "-") and type(e.left) is N.Name and type(e.right) is N.Num):
            return False
        known = self.bounds.get(e.left.py)
        if known is None or type(e.right.value) is not int:
            return False
        c = e.right.value if e.op == "+" else -e.right.value
        return _INT_MIN <= known[0] + c and known[1] + c <= _INT_MAX

    def visit_If(self, s: N.If) -> list[ast.stmt]:
        orelse = self._body(s.orelse) if s.orelse is not None else []
        return [_at(ast.If(self._cond(s.cond), self._body(s.then), orelse), s.span)]

    def visit_While(self, s: N.While) -> list[ast.stmt]:
        self.steps.append(None)
        body = self._body(s.body)
        self.steps.pop()
        return [_at(ast.While(self._cond(s.cond), body, []), s.span)]

    def visit_DoWhile(self, s: N.DoWhile) -> list[ast.stmt]:
        """``first = True; while first or cond: first = False; body``: 'continue' goes to the test."""
        self.tmp += 1
        first = f"_rt_t{self.tmp}"
        self.steps.append(None)
        body = self._body(s.body)
        self.steps.pop()
        test = _at(ast.BoolOp(ast.Or(), [_name(first, s.span), self._cond(s.cond)]), s.span)
        clear = _at(ast.Assign([_name(first, s.span, True)], _const(False, s.span)), s.span)
        return [_at(ast.Assign([_name(first, s.span, True)], _const(True, s.span)), s.span),
                _at(ast.While(test, [clear, *body], []), s.span)]

    def visit_Prototype(self, s: N.Prototype) -> list[ast.stmt]:
        return []

    def visit_Break(self, s: N.Break) -> list[ast.stmt]:
        return [_at(ast.Break(), s.span)]

    def visit_Continue(self, s: N.Continue) -> list[ast.stmt]:
        step = self.steps[-1] if self.steps else None
        return [*(step or []), _at(ast.Continue(), s.span)]

    def visit_Return(self, s: N.Return) -> list[ast.stmt]:
        value = None
        if s.value is not None:     # an int result is checked where the caller uses it
            unchecked = s.value.ty is I and self._current_return is I
            value = self._value(s.value) if unchecked else self._convert(s.value, self._current_return)
        return [_at(ast.Return(value), s.span)]

    def visit_Empty(self, s: N.Empty) -> list[ast.stmt]:
        return []

    def visit_For(self, s: N.For) -> list[ast.stmt]:
        fast = self._range_loop(s)
        if fast is not None:
            return fast
        out: list[ast.stmt] = []
        if isinstance(s.init, N.VarDecl):
            out.extend(self.visit_VarDecl(s.init))
        elif s.init is not None:
            out.extend(self._expr_stmt(s.init.expr))
        step = self._expr_stmt(s.step) if s.step is not None else []
        self.steps.append(step)
        body = self.visit(s.body)
        self.steps.pop()
        cond = self._cond(s.cond) if s.cond is not None else _const(True, s.span)
        out.append(_at(ast.While(cond, body + step or [_at(ast.Pass(), s.span)], []), s.span))
        return out

    def _range_loop(self, s: N.For) -> list[ast.stmt] | None:
        """``for (int i = a; i < b; i++)`` with i and b untouched in the body -> ``for i in range``."""
        if not (isinstance(s.init, N.VarDecl) and len(s.init.items) == 1 and s.init.type is I):
            return None
        d = s.init.items[0]
        if d.init is None or d.init.ty is not I:
            return None
        c = s.cond
        if not (isinstance(c, N.Binary) and c.op in ("<", "<=", ">", ">=") and isinstance(c.left, N.Name)
                and c.left.py == d.py and c.right.ty is I):
            return None
        bound = c.right
        if not (isinstance(bound, N.Num) or (isinstance(bound, N.Name) and bound.scope == "local")):
            return None
        st = s.step
        delta = None
        if isinstance(st, N.IncDec) and isinstance(st.target, N.Name) and st.target.py == d.py:
            delta = 1 if st.op == "++" else -1
        elif (isinstance(st, N.Assign) and st.op in ("+=", "-=") and isinstance(st.target, N.Name)
              and st.target.py == d.py and isinstance(st.value, N.Num) and isinstance(st.value.value, int)
              and st.value.value != 0):
            delta = st.value.value if st.op == "+=" else -st.value.value
        if delta is None or (delta > 0) != (c.op in ("<", "<=")):
            return None
        assigned = _assigned_names(s.body)
        if d.py in assigned or (isinstance(bound, N.Name) and bound.py in assigned):
            return None
        stop = self._value(bound)
        if c.op == "<=":
            stop = _at(ast.BinOp(stop, ast.Add(), _const(1, bound.span)), bound.span)
        elif c.op == ">=":
            stop = _at(ast.BinOp(stop, ast.Sub(), _const(1, bound.span)), bound.span)
        rng = _call(helper("range"), [self._value(d.init), stop, _const(delta, st.span)], s.span)
        start = d.init.value if type(d.init) is N.Num else None
        end = bound.value if type(bound) is N.Num else None
        if delta > 0:     # i from its start up to the bound (at most INT_MAX - 1 for i < n)
            lo = start if start is not None else _INT_MIN
            hi = (end if end is not None else _INT_MAX) - (1 if c.op == "<" else 0)
        else:
            hi = start if start is not None else _INT_MAX
            lo = (end if end is not None else _INT_MIN) + (1 if c.op == ">" else 0)
        saved = self.bounds.get(d.py)
        self.bounds[d.py] = (lo, hi)
        self.steps.append(None)
        body = self._body(s.body)
        self.steps.pop()
        if saved is None:
            self.bounds.pop(d.py, None)
        else:
            self.bounds[d.py] = saved
        return [_at(ast.For(_name(d.py, d.span, True), rng, body, []), s.span)]

    def _expr_stmt(self, e: N.Expr) -> list[ast.stmt]:
        if isinstance(e, N.Assign):
            return self._assign_stmt(e)
        if isinstance(e, N.IncDec):
            one = N.Num(e.span, 1)
            one.ty = I
            return self._assign_stmt(N.Assign(e.span, "+=" if e.op == "++" else "-=", e.target, one, e.ty, e.ty))
        return [_at(ast.Expr(self._value(e)), e.span)]

    def _assign_stmt(self, e: N.Assign) -> list[ast.stmt]:
        t = e.target
        if isinstance(t, N.Name):
            return [_at(ast.Assign([_name(t.py, t.span, True)], self._assigned_value(e)), e.span)]
        if t.ty is M or _mentions_end(t.args):      # a part of the matrix, or an index with 'end'
            arr = t.target
            args = self._index_args(t, self._value(arr))
            value = self._int_value(e.value)
            if t.ty is M:
                call = _call(helper("index_set"), [self._value(arr), _at(ast.Tuple(args, ast.Load()), e.span),
                                                   value], e.span)
                return [_at(ast.Assign([_name(arr.py, arr.span, True)], call), e.span)]
            if e.op != "=":
                getter = helper("get1") if len(args) == 1 else helper("get2")
                current = _call(getter, [self._value(arr), *args], t.span)
                value = self._arith(e.op[0], current, D, value, e.value.ty, e.span)
            setter = helper("set1") if len(args) == 1 else helper("set2")
            call = _call(setter, [self._value(arr), *args, value], e.span)
            return [_at(ast.Assign([_name(arr.py, arr.span, True)], call), e.span)]
        # element assignment: A = _rt_set(A, i, [j,] value)
        pre: list[ast.stmt] = []
        idx = []
        for a in t.args:
            if _simple(a):
                idx.append(self._value(a))
            else:
                self.tmp += 1
                tmp = f"_rt_t{self.tmp}"
                pre.append(_at(ast.Assign([_name(tmp, a.span, True)], self._int_value(a)), a.span))
                idx.append(_name(tmp, a.span))
        arr = t.target
        setter = helper("set1") if len(idx) == 1 else helper("set2")
        getter = helper("get1") if len(idx) == 1 else helper("get2")
        if e.op == "=":
            value = self._int_value(e.value)
        else:
            current = _call(getter, [self._value(arr), *idx], t.span)
            value = self._arith(e.op[0], current, D, self._int_value(e.value), e.value.ty, e.span)
        call = _call(setter, [self._value(arr), *idx, value], e.span)
        return pre + [_at(ast.Assign([_name(arr.py, arr.span, True)], call), e.span)]

    def _assigned_value(self, e: N.Assign) -> ast.expr:
        """The value stored by a name assignment, with C's conversion to the variable's type."""
        t = e.target
        if e.op == "=":
            return self._convert(e.value, t.ty)
        int_ring = t.ty is I and e.value.ty is I and e.op[0] in "+-*"
        right = self._value(e.value) if int_ring else self._int_value(e.value)
        value = self._arith(e.op[0], self._value(t), t.ty, right, e.value.ty, e.span)
        if t.ty is I and e.op_ty is I and e.op[0] in "+-":
            return self._int_checked(value, e.span)
        return self._convert_py(value, e.op_ty, t.ty, e.span)

    # ---- expressions -----------------------------------------------------------------------
    def _convert(self, e: N.Expr, target: Type, at: Span | None = None) -> ast.expr:
        """e as a value of type target: int<->double conversions, and matrices copied; an int
        checked to be in C's range (a failed check is shown at ``at``, if given)."""
        if target is D and isinstance(e, N.Num):
            return _const(float(e.value), e.span)
        if e.ty is I and target is not V:
            value = self._value(e)
            if not self._known_in_range(e):
                value = self._int_checked(value, at or e.span)
            return self._convert_py(value, I, target, e.span)
        return self._convert_py(self._value(e, copy=True), e.ty, target, e.span)

    def _convert_py(self, value: ast.expr, have: Type, want: Type, span: Span) -> ast.expr:
        if want is I and have is D:
            return _call(helper("to_int"), [value], span)
        if want is D and have is I:
            return _call(helper("float"), [value], span)
        return value

    def _int_value(self, e: N.Expr) -> ast.expr:
        """e's value, checked to be inside C's int where the compiler cannot prove it is."""
        value = self._value(e)
        if e.ty is not I or self._known_in_range(e):
            return value
        return self._int_checked(value, e.span)

    def _int_checked(self, value: ast.expr, span: Span) -> ast.expr:
        """``(v if MIN <= (v := value) <= MAX else _rt_int_overflow(v))``: two comparisons inline."""
        store = _at(ast.NamedExpr(_name("_rt_v", span, True), value), span)
        test = _at(ast.Compare(_const(_INT_MIN, span), [ast.LtE(), ast.LtE()], [store, _const(_INT_MAX, span)]), span)
        fail = _call(helper("int_overflow"), [_name("_rt_v", span)], span)
        return _at(ast.IfExp(test, _name("_rt_v", span), fail), span)

    def _cond(self, e: N.Expr) -> ast.expr:
        """e as a Python truth value (comparisons and logic stay bools here)."""
        if isinstance(e, N.Binary) and e.op in _CMP:
            return self._compare(e)
        if isinstance(e, N.Binary) and e.op in ("&&", "||"):
            op = ast.And() if e.op == "&&" else ast.Or()
            return _at(ast.BoolOp(op, [self._cond(e.left), self._cond(e.right)]), e.span)
        if isinstance(e, N.Unary) and e.op == "!":
            return _at(ast.UnaryOp(ast.Not(), self._cond(e.operand)), e.span)
        return self._int_value(e)

    def _compare(self, e: N.Binary) -> ast.expr:
        return _at(ast.Compare(self._int_value(e.left), [_CMP[e.op]()], [self._int_value(e.right)]), e.span)

    def _as_int(self, cond: ast.expr, span: Span) -> ast.expr:
        return _at(ast.IfExp(cond, _const(1, span), _const(0, span)), span)

    def _value(self, e: N.Expr, *, copy: bool = False) -> ast.expr:
        """e as a Python value; copy=True copies a matrix variable (values are never shared)."""
        if copy and e.ty is M and _may_alias(e):
            node = _name(e.py, e.span) if type(e) is N.Name else self.visit(e)
            return _at(ast.Call(_at(ast.Attribute(node, "copy", ast.Load()), e.span), [], []), e.span)
        return self.visit(e)

    def visit_Num(self, e: N.Num) -> ast.expr:
        return _const(e.value, e.span)

    def visit_Str(self, e: N.Str) -> ast.expr:
        return _const(e.value, e.span)

    def visit_Name(self, e: N.Name) -> ast.expr:
        if e.scope == "end":
            matrix, k, n = self._indexed[-1]
            return _call(helper("end"), [matrix, _const(k, e.span), _const(n, e.span)], e.span)
        if e.scope == "const":
            return _const(CONSTANTS[e.name].value, e.span)
        return _name(e.py, e.span)

    def visit_MatrixLit(self, e: N.MatrixLit) -> ast.expr:
        return self._matrix(e)

    def visit_Unary(self, e: N.Unary) -> ast.expr:
        if e.op == "!":
            return self._as_int(_at(ast.UnaryOp(ast.Not(), self._cond(e.operand)), e.span), e.span)
        operand = self._value(e.operand)
        if e.op == "+":
            return operand
        if e.ty is M:
            return _call(helper("mneg"), [operand], e.span)
        if isinstance(operand, ast.Constant):
            return _const(-operand.value, e.span)
        return _at(ast.UnaryOp(ast.USub(), operand), e.span)

    def visit_Binary(self, e: N.Binary) -> ast.expr:
        if e.op in _CMP and e.ty is M:
            args = [self._int_value(e.left), self._int_value(e.right), _const(e.op, e.span)]
            return _call(helper("ecompare"), args, e.span)
        if e.op in _CMP:
            return self._as_int(self._compare(e), e.span)
        if e.op in ("&&", "||"):
            return self._as_int(self._cond(e), e.span)
        if e.op == "\\":
            return self._left_division(e)
        if e.op in _ELEMENTWISE:
            return self._elementwise(e)
        inverse_of = _inverse_operand(e.left)
        if e.op == "*" and inverse_of is not None and e.right.ty is M:
            return _call(helper("solve"), [self._value(inverse_of), self._value(e.right)], e.span)
        if e.op == "/" and e.left.ty is M and e.right.ty is M:
            return _call(helper("right_divide"), [self._value(e.left), self._value(e.right)], e.span)
        if e.op == "^" and e.ty is M and _is_minus_one(e.right):
            return _call(helper("inverse"), [self._value(e.left)], e.span)
        if e.op in ("+", "-", "*") and e.left.ty is I and e.right.ty is I:   # exact modulo 2^32
            left, right = self._value(e.left), self._value(e.right)
        else:
            left, right = self._int_value(e.left), self._int_value(e.right)
        return self._arith(e.op, left, e.left.ty, right, e.right.ty, e.span, e.op_span)

    def visit_Cast(self, e: N.Cast) -> ast.expr:
        return self._convert(e.operand, e.type)

    def _elementwise(self, e: N.Binary) -> ast.expr:
        """``.*`` ``./`` ``.^``: a helper when a matrix is involved, else the scalar operator
        (``./`` of two ints is MATLAB's division, a double)."""
        left, right = self._int_value(e.left), self._int_value(e.right)
        if e.ty is M:
            return _call(helper(_ELEMENTWISE[e.op]), [left, right], e.span)
        if e.op == "./":
            left = _call(helper("float"), [left], e.span) if e.left.ty is I else left
            return self._arith("/", left, D, right, e.right.ty, e.span, e.op_span)
        return self._arith(e.op[1], left, e.left.ty, right, e.right.ty, e.span, e.op_span)

    def _left_division(self, e: N.Binary) -> ast.expr:
        """MATLAB's ``A \\ b``, computed as ``A^-1 * b`` is: a linear solve for a matrix A."""
        left, right = self._int_value(e.left), self._int_value(e.right)
        if e.left.ty is M:
            return _call(helper("left_divide"), [left, right], e.span)
        return _call(helper("ldiv"), [left, right], e.span)    # s \ x is x / s, one rounding

    def visit_AsNumber(self, e: N.AsNumber) -> ast.expr:
        args = [self._value(e.operand), _const(e.needed_by, e.span)]
        if e.hint is not None:
            args.append(_const(e.hint, e.span))
        return _call(helper("scalar"), args, e.span)

    def visit_Transpose(self, e: N.Transpose) -> ast.expr:
        operand = self._value(e.operand)
        return _call(helper("mtranspose"), [operand], e.span) if e.ty is M else operand

    def visit_Index(self, e: N.Index) -> ast.expr:
        target = self._value(e.target)
        ref = target
        if _mentions_end(e.args) and type(e.target) is not N.Name:
            self.tmp += 1
            tmp = f"_rt_t{self.tmp}"
            target = _at(ast.NamedExpr(_name(tmp, e.span, True), target), e.span)
            ref = _name(tmp, e.span)
        args = self._index_args(e, ref)
        if e.ty is D:
            getter = helper("get1") if len(e.args) == 1 else helper("get2")
            return _call(getter, [target, *args], e.span)
        return _call(helper("index"), [target, _at(ast.Tuple(args, ast.Load()), e.span)], e.span)

    def _index_args(self, e: N.Index, matrix: ast.expr) -> list[ast.expr]:
        """The indices of A[...]: 'end' in them is A's last index, ':' is None, a mask is marked."""
        out = []
        n = len(e.args)
        for k, a in enumerate(e.args):
            self._indexed.append((matrix, k, n))
            if type(a) is N.Colon:
                value = _const(None, a.span)
            elif a.ty is M and _is_mask(a):
                value = _call(helper("mask"), [self._value(a)], a.span)
            else:
                value = self._int_value(a)
            self._indexed.pop()
            out.append(value)
        return out

    def visit_Range(self, e: N.Range) -> ast.expr:
        step = self._int_value(e.step) if e.step is not None else _const(1, e.span)
        return _call(helper("span"), [self._int_value(e.start), step, self._int_value(e.stop)], e.span)

    def visit_Colon(self, e: N.Colon) -> ast.expr:      # only inside an index, where _index_args takes it
        return _const(None, e.span)

    def visit_End(self, e: N.End) -> ast.expr:          # the checker marks 'end' on its Name instead
        return _const(None, e.span)

    def visit_Ternary(self, e: N.Ternary) -> ast.expr:
        if e.ty is D:
            then, orelse = self._convert(e.then, D), self._convert(e.orelse, D)
        else:
            then, orelse = self._value(e.then, copy=True), self._value(e.orelse, copy=True)
        return _at(ast.IfExp(self._cond(e.cond), then, orelse), e.span)

    def visit_Assign(self, e: N.Assign) -> ast.expr:
        """A name assignment used as a value (the checker allows no element assignment here)."""
        value = self._assigned_value(e)
        return _at(ast.NamedExpr(_name(e.target.py, e.target.span, True), value), e.span)

    def visit_IncDec(self, e: N.IncDec) -> ast.expr:
        """``++x`` / ``x++`` used as a value, on a name (the checker allows no element here)."""
        t = e.target
        one = _const(1, e.span)
        new = _at(ast.BinOp(_name(t.py, t.span), ast.Add() if e.op == "++" else ast.Sub(), one), e.span)
        if e.ty is I:
            new = self._int_checked(new, e.span)
        walrus = _at(ast.NamedExpr(_name(t.py, t.span, True), new), e.span)
        if e.prefix:
            return walrus
        if e.ty is not I:
            # a double's old value is kept, not rebuilt as (x + 1) - 1, which rounds: (old, x := old + 1)[0]
            self.tmp += 1
            old = f"_rt_t{self.tmp}"
            keep = _at(ast.NamedExpr(_name(old, t.span, True), _name(t.py, t.span)), e.span)
            new = _at(ast.BinOp(_name(old, t.span), ast.Add() if e.op == "++" else ast.Sub(), one), e.span)
            walrus = _at(ast.NamedExpr(_name(t.py, t.span, True), new), e.span)
            pair = _at(ast.Tuple([keep, walrus], ast.Load()), e.span)
            return _at(ast.Subscript(pair, _const(0, e.span), ast.Load()), e.span)
        back = ast.Sub() if e.op == "++" else ast.Add()
        return _at(ast.BinOp(walrus, back, _const(1, e.span)), e.span)

    def _arith(self, op: str, left: ast.expr, lt: Type, right: ast.expr, rt: Type, span: Span,
               op_span: Span | None = None) -> ast.expr:
        if M in (lt, rt):
            if op == "^":
                return _call(helper("mpow"), [left, right], span)
            return _call(helper(_MATRIX_OP[op]), [left, right], span)
        if op == "^":
            return _call(helper("spow"), [left, right], span)
        if op == "%":
            return _call(helper("imod"), [left, right], span)
        if op == "/" and lt is I and rt is I:
            return _call(helper("idiv"), [left, right], span)
        if op == "*" and lt is I and rt is I:
            return _call(helper("imul"), [left, right], span)
        return _at(ast.BinOp(left, _ARITH[op](), right), span)

    def _matrix(self, e: N.MatrixLit) -> ast.expr:
        rows = [r for r in e.rows]
        scalar = all(x.ty in (I, D) for r in rows for x in r)
        if scalar and rows:
            lists = [_at(ast.List([self._int_value(x) for x in r], ast.Load()), e.span) for r in rows]
            if len(lists) == 1:
                return _call(helper("row"), [lists[0]], e.span)
            return _call(helper("matrix"), [_at(ast.List(lists, ast.Load()), e.span)], e.span)
        lists = [_at(ast.List([self._int_value(x) for x in r], ast.Load()), e.span) for r in rows]
        return _call(helper("concat"), [_at(ast.List(lists, ast.Load()), e.span)], e.span)

    def visit_Call(self, e: N.Call) -> ast.expr:
        if e.kind == "printf_matrix":
            text = _call(helper("sprintf_cycle"), [self._int_value(a) for a in e.args], e.span)
            return _call(helper("write"), [text], e.span)
        if e.kind == "printf":
            args = [self._int_value(a) for a in e.args]
            text = _call(helper("sprintf"), args, e.span)
            return _call(helper("write"), [text], e.span)
        if e.kind == "disp":
            a = e.args[0]
            return _call(helper("disp"), [self._int_value(a), _const(a.ty.value, a.span)], e.span)
        if e.kind == "assert":
            args = [self._int_value(e.args[0])]
            if len(e.args) > 1:
                args.append(self._value(e.args[1]))
            return _call(helper("assert"), args, e.span)
        if e.kind == "function":
            sig = self.functions[e.name]
            # an argument's check is placed at the call: the check is where a too-deep recursion is found
            args = [self._convert(a, pt, e.span) for a, (pt, _) in zip(e.args, sig.params)]
            return _at(ast.Call(_name(sig.py, e.name_span), args, []), e.span)
        if e.kind == "builtin_matrix":
            args = [self._int_value(a) for a in e.args]
            return _at(ast.Call(_name(MATRIX_FORM + e.name, e.name_span), args, []), e.span)
        b = self.builtins[e.name]
        args = [self._convert(a, p.type) for a, p in zip(e.args, b.params)]
        call = _at(ast.Call(_name("jb_" + e.name, e.name_span), args, []), e.span)
        if b.prints:
            return _call(helper("write"), [call], e.span)
        if STANDARD_BUILTINS.get(e.name) is b:
            return call
        if b.returns is M:
            return _call(helper("as_matrix"), [call], e.span)
        if b.returns is I:
            return _call(helper("to_int"), [call], e.span)
        if b.returns is D:
            return _call(helper("float"), [call], e.span)
        return call


_INT_MIN, _INT_MAX = -2**31, 2**31 - 1
_PROVEN_BINARY = frozenset({"<", "<=", ">", ">=", "==", "!=", "&&", "||", "*", "/", "%"})


def _in_int_range(e: N.Expr) -> bool:
    """Is an int expression's value known to be inside C's 32-bit int?  Variables are (every store
    is checked), so are comparisons and the helpers that check their own result (*, /, %, casts,
    built-ins).  Sums and differences and a user function's result (its return is not checked) are
    not: they are checked where they are used.  Wrapping arithmetic is exact modulo 2^32, so a sum
    whose final value fits prints what gcc prints however its parts overflowed."""
    while True:
        cls = type(e)
        if cls is N.Num:
            return _INT_MIN <= e.value <= _INT_MAX
        if cls is N.Name or cls is N.Cast or cls is N.Assign or cls is N.IncDec:
            return True
        if cls is N.Binary:
            return e.op in _PROVEN_BINARY
        if cls is N.Unary:
            if e.op == "!":
                return True
            if e.op == "+":
                e = e.operand
                continue
            return type(e.operand) is N.Num and _INT_MIN <= -e.operand.value <= _INT_MAX
        if cls is N.Call:
            return e.kind != "function"
        return False


def _mentions_end(args: list[N.Expr]) -> bool:
    """Does an index use MATLAB's 'end' (outside any inner index, which has its own)?"""
    todo = list(args)
    while todo:
        x = todo.pop()
        cls = type(x)
        if cls is N.Name:
            if x.scope == "end":
                return True
        elif cls is N.Index:
            todo.append(x.target)
        elif cls is not list and x is not None:
            for f in _CHILD_FIELDS.get(cls, ()):
                v = getattr(x, f)
                if type(v) is list:
                    todo.extend(v)
                elif v is not None:
                    todo.append(v)
    return False


def _is_mask(e: N.Expr) -> bool:
    """A matrix of 0 and 1 meant as MATLAB's logical index: a comparison, isnan or isinf."""
    return (type(e) is N.Binary and e.op in _CMP) or (type(e) is N.Call and e.name in ("isnan", "isinf"))


def _always_returns(s: N.Node) -> bool:
    """Is s a return, or a block that ends with one?"""
    while type(s) is N.Block and s.body:
        s = s.body[-1]
    return type(s) is N.Return


def _may_alias(e: N.Expr) -> bool:
    """Can e's value be a variable's own matrix (A, +A, B = A), which a store must copy?  Every
    other matrix expression builds a new one."""
    while True:
        cls = type(e)
        if cls is N.Name or cls is N.Assign:
            return True
        if cls is N.Unary and e.op == "+":
            e = e.operand
            continue
        return False


def _is_minus_one(e: N.Expr) -> bool:
    return (isinstance(e, N.Unary) and e.op == "-" and isinstance(e.operand, N.Num) and e.operand.value == 1) or (
        isinstance(e, N.Num) and e.value == -1)


def _inverse_operand(e: N.Expr) -> N.Expr | None:
    """X for an expression written X^-1 with X a matrix (so X^-1 * B can be a solve)."""
    if isinstance(e, N.Binary) and e.op == "^" and e.left.ty is M and _is_minus_one(e.right):
        return e.left
    return None


def _child_fields() -> dict[type, tuple[str, ...]]:
    """For each node class, the fields that can hold nodes (or lists of them), from nodes.py's annotations."""
    classes = {name: cls for name, cls in vars(N).items() if isinstance(cls, type) and issubclass(cls, N.Node)}
    return {cls: tuple(name for name, kind in N.fields(cls) if set(re.findall(r"\w+", kind)) & classes.keys())
            for cls in classes.values()}


_CHILD_FIELDS = _child_fields()


def _assigned_names(s: N.Node | None) -> set[str]:
    """Python names of the variables a statement may assign to."""
    out: set[str] = set()
    todo: list = [s]
    pop, push, extend = todo.pop, todo.append, todo.extend
    while todo:
        x = pop()
        cls = type(x)
        if cls is list:
            extend(x)
            continue
        if x is None:
            continue
        if cls is N.Assign or cls is N.IncDec:
            t = x.target
            if isinstance(t, N.Name):
                out.add(t.py)
            elif isinstance(t, N.Index) and isinstance(t.target, N.Name):
                out.add(t.target.py)
        elif cls is N.Declarator:
            out.add(x.py)
        for f in _CHILD_FIELDS[cls]:
            push(getattr(x, f))
    return out


def compile_unit(unit: Unit, env_functions, builtins: Mapping[str, Builtin], code_name: str):
    """The code object that defines the unit's functions and its top-level function (helpers.TOP)."""
    mod = Compiler(unit, env_functions, builtins).module()
    return compile(mod, code_name, "exec")
