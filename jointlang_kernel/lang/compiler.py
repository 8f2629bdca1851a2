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
import dataclasses
import math
import re
from typing import Mapping

from jointlang_kernel.errors import JointLangCompileError, Span
from jointlang_kernel.lang import nodes as N
from jointlang_kernel.lang.builtins import STANDARD_BUILTINS, Builtin
from jointlang_kernel.lang.checker import Unit
from jointlang_kernel.lang.types import Type

I, D, S, M, V = Type.INT, Type.DOUBLE, Type.STRING, Type.MATRIX, Type.VOID
TOP = "_rt_top"

_CMP = {"<": ast.Lt, "<=": ast.LtE, ">": ast.Gt, ">=": ast.GtE, "==": ast.Eq, "!=": ast.NotEq}
_ARITH = {"+": ast.Add, "-": ast.Sub, "*": ast.Mult, "/": ast.Div}
_MATRIX_OP = {"+": "_rt_madd", "-": "_rt_msub", "*": "_rt_mmul", "/": "_rt_mdiv", "^": "_rt_mpow"}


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


class Compiler:
    def __init__(self, unit: Unit, functions, builtins: Mapping[str, Builtin], source: str, filename: str) -> None:
        self.unit = unit
        self.functions = functions           # JointLang name -> checker.FuncSig
        self._current_return = V
        self.builtins = builtins
        self.source = source
        self.filename = filename
        self.steps: list[list[ast.stmt] | None] = []    # for-loop steps, for 'continue'
        self.tmp = 0

    def error(self, message: str, span: Span, hint: str | None = None) -> JointLangCompileError:
        return JointLangCompileError(message, span, hint=hint, source=self.source, filename=self.filename)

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
            if isinstance(s, N.VarDecl):
                top_body.extend(self._decl(s))
            else:
                top_body.extend(self._stmt(s))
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
        for s in f.body.body:
            body.extend(self._decl(s) if isinstance(s, N.VarDecl) else self._stmt(s))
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
        return _call("_rt_empty", [], span)

    def _decl(self, d: N.VarDecl) -> list[ast.stmt]:
        out = []
        for item in d.items:
            value = self._convert(item.init, d.type) if item.init is not None else self._zero(d.type, item.span)
            out.append(_at(ast.Assign([_name(item.py, item.span, True)], value), item.span))
        return out

    def _stmts(self, s: N.Node) -> list[ast.stmt]:
        if isinstance(s, N.VarDecl):
            return self._decl(s)
        return self._stmt(s)

    def _body(self, s: N.Node) -> list[ast.stmt]:
        out = self._stmts(s)
        return out or [_at(ast.Pass(), s.span)]

    def _stmt(self, s: N.Node) -> list[ast.stmt]:
        if isinstance(s, N.ExprStmt):
            return self._expr_stmt(s.expr)
        if isinstance(s, N.Block):
            out = []
            for x in s.body:
                out.extend(self._stmts(x))
            return out
        if isinstance(s, N.If):
            orelse = self._body(s.orelse) if s.orelse is not None else []
            return [_at(ast.If(self._cond(s.cond), self._body(s.then), orelse), s.span)]
        if isinstance(s, N.While):
            self.steps.append(None)
            body = self._body(s.body)
            self.steps.pop()
            return [_at(ast.While(self._cond(s.cond), body, []), s.span)]
        if isinstance(s, N.For):
            return self._for(s)
        if isinstance(s, N.Break):
            return [_at(ast.Break(), s.span)]
        if isinstance(s, N.Continue):
            step = self.steps[-1] if self.steps else None
            return [*(step or []), _at(ast.Continue(), s.span)]
        if isinstance(s, N.Return):
            f_ret = self._current_return
            value = self._convert(s.value, f_ret) if s.value is not None else None
            return [_at(ast.Return(value), s.span)]
        if isinstance(s, N.Empty):
            return []
        raise self.error("this statement is not supported", s.span)  # pragma: no cover

    def _for(self, s: N.For) -> list[ast.stmt]:
        fast = self._range_loop(s)
        if fast is not None:
            return fast
        out: list[ast.stmt] = []
        if isinstance(s.init, N.VarDecl):
            out.extend(self._decl(s.init))
        elif s.init is not None:
            out.extend(self._expr_stmt(s.init.expr))
        step = self._expr_stmt(s.step) if s.step is not None else []
        self.steps.append(step)
        body = self._stmts(s.body)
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
        rng = _call("_rt_range", [self._value(d.init), stop, _const(delta, st.span)], s.span)
        self.steps.append(None)
        body = self._body(s.body)
        self.steps.pop()
        return [_at(ast.For(_name(d.py, d.span, True), rng, body, []), s.span)]

    def _expr_stmt(self, e: N.Expr) -> list[ast.stmt]:
        if isinstance(e, N.Assign):
            return self._assign_stmt(e)
        if isinstance(e, N.IncDec):
            one = N.Num(e.span, 1)
            one.ty = I
            return self._assign_stmt(N.Assign(e.span, "+=" if e.op == "++" else "-=", e.target, one, e.ty))
        return [_at(ast.Expr(self._value(e, allow_void=True)), e.span)]

    def _assign_stmt(self, e: N.Assign) -> list[ast.stmt]:
        t = e.target
        if isinstance(t, N.Name):
            return [_at(ast.Assign([_name(t.py, t.span, True)], self._assigned_value(e)), e.span)]
        # element assignment: A = _rt_set(A, i, [j,] value)
        pre: list[ast.stmt] = []
        idx = []
        for a in t.args:
            if _simple(a):
                idx.append(self._value(a))
            else:
                self.tmp += 1
                tmp = f"_rt_t{self.tmp}"
                pre.append(_at(ast.Assign([_name(tmp, a.span, True)], self._value(a)), a.span))
                idx.append(_name(tmp, a.span))
        arr = t.target
        setter = "_rt_set1" if len(idx) == 1 else "_rt_set2"
        getter = "_rt_get1" if len(idx) == 1 else "_rt_get2"
        if e.op == "=":
            value = self._value(e.value)
        else:
            current = _call(getter, [self._value(arr), *idx], t.span)
            value = self._arith(e.op[0], current, D, self._value(e.value), e.value.ty, e.span)
        call = _call(setter, [self._value(arr), *idx, value], e.span)
        return pre + [_at(ast.Assign([_name(arr.py, arr.span, True)], call), e.span)]

    def _assigned_value(self, e: N.Assign) -> ast.expr:
        """The value stored by a name assignment, with C's conversion to the variable's type."""
        t = e.target
        if e.op == "=":
            return self._convert(e.value, t.ty)
        op = e.op[0]
        rt = _result_type(op, t.ty, e.value.ty)
        value = self._arith(op, self._value(t), t.ty, self._value(e.value), e.value.ty, e.span)
        return self._convert_py(value, rt, t.ty, e.span)

    # ---- expressions -----------------------------------------------------------------------
    def _convert(self, e: N.Expr, target: Type) -> ast.expr:
        """e as a value of type target: int<->double conversions, and matrices copied."""
        if target is D and isinstance(e, N.Num):
            return _const(float(e.value), e.span)
        return self._convert_py(self._value(e, copy=True), e.ty, target, e.span)

    def _convert_py(self, value: ast.expr, have: Type, want: Type, span: Span) -> ast.expr:
        if want is I and have is D:
            return _call("_rt_to_int", [value], span)
        if want is D and have is I:
            return _call("_rt_float", [value], span)
        return value

    def _cond(self, e: N.Expr) -> ast.expr:
        """e as a Python truth value (comparisons and logic stay bools here)."""
        if isinstance(e, N.Binary) and e.op in _CMP:
            return self._compare(e)
        if isinstance(e, N.Binary) and e.op in ("&&", "||"):
            op = ast.And() if e.op == "&&" else ast.Or()
            return _at(ast.BoolOp(op, [self._cond(e.left), self._cond(e.right)]), e.span)
        if isinstance(e, N.Unary) and e.op == "!":
            return _at(ast.UnaryOp(ast.Not(), self._cond(e.operand)), e.span)
        return self._value(e)

    def _compare(self, e: N.Binary) -> ast.expr:
        return _at(ast.Compare(self._value(e.left), [_CMP[e.op]()], [self._value(e.right)]), e.span)

    def _as_int(self, cond: ast.expr, span: Span) -> ast.expr:
        return _at(ast.IfExp(cond, _const(1, span), _const(0, span)), span)

    def _value(self, e: N.Expr, *, copy: bool = False, allow_void: bool = False) -> ast.expr:
        """e as a Python value; copy=True copies a matrix variable (values are never shared)."""
        if isinstance(e, N.Num):
            return _const(e.value, e.span)
        if isinstance(e, N.Str):
            return _const(e.value, e.span)
        if isinstance(e, N.Name):
            if e.scope == "const":
                return _const(math.pi, e.span)
            node = _name(e.py, e.span)
            if copy and e.ty is M:
                return _at(ast.Call(_at(ast.Attribute(node, "copy", ast.Load()), e.span), [], []), e.span)
            return node
        if isinstance(e, N.MatrixLit):
            return self._matrix(e)
        if isinstance(e, N.Unary):
            if e.op == "!":
                return self._as_int(_at(ast.UnaryOp(ast.Not(), self._cond(e.operand)), e.span), e.span)
            operand = self._value(e.operand)
            if e.op == "+":
                return operand
            if e.ty is M:
                return _call("_rt_mneg", [operand], e.span)
            if isinstance(operand, ast.Constant):
                return _const(-operand.value, e.span)
            return _at(ast.UnaryOp(ast.USub(), operand), e.span)
        if isinstance(e, N.Binary):
            if e.op in _CMP:
                return self._as_int(self._compare(e), e.span)
            if e.op in ("&&", "||"):
                return self._as_int(self._cond(e), e.span)
            inverse_of = _inverse_operand(e.left)
            if e.op == "*" and inverse_of is not None and e.right.ty is M:
                return _call("_rt_solve", [self._value(inverse_of), self._value(e.right)], e.span)
            if e.op == "^" and e.ty is M and _is_minus_one(e.right):
                return _call("_rt_inverse", [self._value(e.left)], e.span)
            return self._arith(e.op, self._value(e.left), e.left.ty, self._value(e.right), e.right.ty, e.span,
                               e.op_span)
        if isinstance(e, N.Transpose):
            operand = self._value(e.operand)
            return _call("_rt_mtranspose", [operand], e.span) if e.ty is M else operand
        if isinstance(e, N.Index):
            getter = "_rt_get1" if len(e.args) == 1 else "_rt_get2"
            return _call(getter, [self._value(e.target), *[self._value(a) for a in e.args]], e.span)
        if isinstance(e, N.Call):
            return self._call_expr(e)
        if isinstance(e, N.Assign):
            if not isinstance(e.target, N.Name):
                raise self.error("an element assignment cannot be used inside an expression", e.span,
                                 hint="write it as a statement of its own: A[i,j] = x;")
            value = self._assigned_value(e)
            return _at(ast.NamedExpr(_name(e.target.py, e.target.span, True), value), e.span)
        if isinstance(e, N.IncDec):
            if not isinstance(e.target, N.Name):
                raise self.error(f"'{e.op}' on a matrix element cannot be used inside an expression", e.span,
                                 hint="write it as a statement of its own: A[i,j]++;")
            t = e.target
            one = _const(1, e.span)
            new = _at(ast.BinOp(_name(t.py, t.span), ast.Add() if e.op == "++" else ast.Sub(), one), e.span)
            walrus = _at(ast.NamedExpr(_name(t.py, t.span, True), new), e.span)
            if e.prefix:
                return walrus
            back = ast.Sub() if e.op == "++" else ast.Add()
            return _at(ast.BinOp(walrus, back, _const(1, e.span)), e.span)
        raise self.error("this expression is not supported", e.span)  # pragma: no cover

    def _arith(self, op: str, left: ast.expr, lt: Type, right: ast.expr, rt: Type, span: Span,
               op_span: Span | None = None) -> ast.expr:
        if M in (lt, rt):
            if op == "^":
                return _call("_rt_mpow", [left, right], span)
            return _call(_MATRIX_OP[op], [left, right], span)
        if op == "^":
            return _call("_rt_spow", [left, right], span)
        if op == "%":
            return _call("_rt_imod", [left, right], span)
        if op == "/" and lt is I and rt is I:
            return _call("_rt_idiv", [left, right], span)
        if op == "*" and lt is I and rt is I:
            return _call("_rt_imul", [left, right], span)
        return _at(ast.BinOp(left, _ARITH[op](), right), span)

    def _matrix(self, e: N.MatrixLit) -> ast.expr:
        rows = [r for r in e.rows]
        scalar = all(x.ty in (I, D) for r in rows for x in r)
        if scalar and rows:
            lists = [_at(ast.List([self._value(x) for x in r], ast.Load()), e.span) for r in rows]
            if len(lists) == 1:
                return _call("_rt_row", [lists[0]], e.span)
            return _call("_rt_matrix", [_at(ast.List(lists, ast.Load()), e.span)], e.span)
        lists = [_at(ast.List([self._value(x) for x in r], ast.Load()), e.span) for r in rows]
        return _call("_rt_concat", [_at(ast.List(lists, ast.Load()), e.span)], e.span)

    def _call_expr(self, e: N.Call) -> ast.expr:
        if e.kind == "printf":
            args = [self._value(a) for a in e.args]
            text = _call("_rt_sprintf", args, e.span)
            return _call("_rt_write", [text], e.span)
        if e.kind == "disp":
            a = e.args[0]
            return _call("_rt_disp", [self._value(a), _const(a.ty.value, a.span)], e.span)
        if e.kind == "assert":
            args = [self._value(e.args[0])]
            if len(e.args) > 1:
                args.append(self._value(e.args[1]))
            return _call("_rt_assert", args, e.span)
        if e.kind == "function":
            sig = self.functions[e.name]
            args = [self._convert(a, pt) for a, (pt, _) in zip(e.args, sig.params)]
            return _at(ast.Call(_name(sig.py, e.name_span), args, []), e.span)
        b = self.builtins[e.name]
        args = [self._convert(a, p.type) for a, p in zip(e.args, b.params)]
        call = _at(ast.Call(_name("jb_" + e.name, e.name_span), args, []), e.span)
        if STANDARD_BUILTINS.get(e.name) is b:
            return call
        if b.returns is M:
            return _call("_rt_as_matrix", [call], e.span)
        if b.returns is I:
            return _call("_rt_to_int", [call], e.span)
        if b.returns is D:
            return _call("_rt_float", [call], e.span)
        return call


def _is_minus_one(e: N.Expr) -> bool:
    return (isinstance(e, N.Unary) and e.op == "-" and isinstance(e.operand, N.Num) and e.operand.value == 1) or (
        isinstance(e, N.Num) and e.value == -1)


def _inverse_operand(e: N.Expr) -> N.Expr | None:
    """X for an expression written X^-1 with X a matrix (so X^-1 * B can be a solve)."""
    if isinstance(e, N.Binary) and e.op == "^" and e.left.ty is M and _is_minus_one(e.right):
        return e.left
    return None


def _result_type(op: str, lt: Type, rt: Type) -> Type:
    if M in (lt, rt):
        return M
    if op == "^":
        return D
    return I if lt is I and rt is I else D


def _child_fields() -> dict[type, tuple[str, ...]]:
    """For each node class, the fields that can hold nodes (or lists of them), from nodes.py's annotations."""
    classes = {name: cls for name, cls in vars(N).items() if isinstance(cls, type) and issubclass(cls, N.Node)}
    return {cls: tuple(f.name for f in dataclasses.fields(cls) if set(re.findall(r"\w+", str(f.type))) & classes.keys())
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


def compile_unit(unit: Unit, env_functions, builtins: Mapping[str, Builtin], source: str, filename: str,
                 code_name: str):
    """The code object that defines the unit's functions and its top-level function _rt_top."""
    mod = Compiler(unit, env_functions, builtins, source, filename).module()
    return compile(mod, code_name, "exec")
