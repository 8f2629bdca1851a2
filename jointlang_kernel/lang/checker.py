"""Static checks: scopes, types, signatures and returns, all before a program runs.

The checker annotates the tree in place (``ty`` on expressions, Python names on variables)
so the compiler only translates.  It works against an :class:`Environment` that persists
between cells (globals and functions defined earlier) and reports the first problem as a
JointLangCompileError.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from jointlang_kernel.errors import JointLangCompileError, Span
from jointlang_kernel.lang import nodes as N
from jointlang_kernel.lang.builtins import CONSTANTS, MAY_BE_VARIABLES, SPECIAL_FORMS, Builtin, Param, format_signature
from jointlang_kernel.lang.keywords import KEYWORDS, MATLAB_WORDS
from jointlang_kernel.lang.printf import FormatError, count_message, parse_format, type_problem
from jointlang_kernel.lang.runtime import JointLangWarning
from jointlang_kernel.lang.types import Type, article

I, D, S, M, V = Type.INT, Type.DOUBLE, Type.STRING, Type.MATRIX, Type.VOID


@dataclass
class GlobalVar:
    """A global variable an earlier source declared, and the Python name it lives under."""

    name: str
    type: Type
    py: str
    line: int


@dataclass
class FuncSig:
    """A user function's signature, kept between cells so that later calls are checked."""

    name: str
    returns: Type
    params: list[tuple[Type, str]]
    py: str
    line: int
    source: str = ""                           # the source (cell) that defined it, to check it again
    filename: str = ""
    uses: frozenset[str] = frozenset()         # the functions and global variables its body names

    @property
    def signature(self) -> str:
        return format_signature(self.returns, self.name, [Param(n, t) for t, n in self.params])


@dataclass
class Environment:
    """What earlier sources left behind: global variables and functions, by JointLang name."""

    globals: dict[str, GlobalVar] = field(default_factory=dict)
    functions: dict[str, FuncSig] = field(default_factory=dict)

    def copy(self) -> "Environment":
        return Environment(dict(self.globals), dict(self.functions))


@dataclass
class Var:
    """A name in scope while a source is checked."""

    type: Type
    py: str
    scope: str        # "local" | "global"
    line: int


@dataclass
class _Context:
    """One Python function being produced: a JointLang function, or the top-level statements."""

    func: N.FuncDef | None
    used: set[str] = field(default_factory=set)
    assigned_globals: set[str] = field(default_factory=set)
    uses: set[str] = field(default_factory=set)       # functions called and globals named
    scopes: list[dict[str, Var]] = field(default_factory=list)
    loops: int = 0


@dataclass
class Unit:
    """A checked source, ready for the compiler."""

    program: N.Program
    functions: list[N.FuncDef]
    statements: list[N.Node]               # top-level statements and global declarations, in order
    new_globals: list[GlobalVar]
    top_locals_assigned: set[str]
    has_main: bool
    main_py: str | None
    redefined: dict[str, str] = field(default_factory=dict)   # name -> what it is now, when that changed


_COMPARISONS = ("<", "<=", ">", ">=", "==", "!=")
_MATRIX_TEST_HINT = ("only a 1x1 matrix is true or false, and a comparison of matrices is element by element; "
                     "test all(all(A == B)) or any(v > 0), compare elements, e.g. A[1,1] > 0, or two matrices "
                     "with norm(A - B) < 1e-9")


_INT_MAX = 2**31 - 1


def _numeric(t: Type) -> bool:
    return t in (I, D)


class Checker(N.NodeVisitor, covers=(N.Stmt, N.Expr)):
    def __init__(self, env: Environment, builtins: Mapping[str, Builtin], source: str, filename: str,
                 *, cell: bool) -> None:
        self.env = env
        self.builtins = builtins
        self.source = source
        self.filename = filename
        self.cell = cell
        self.ctx: _Context = _Context(None)
        self.top = self.ctx
        self.source_globals: dict[str, int] = {}    # declared anywhere in this source -> line
        self.declared_here: set[str] = set()
        self._statement: N.Expr | None = None       # the expression of the statement being checked
        self._indexing = 0                           # how deep inside A[...] (where 'end' is A's last index)
        self._consts: set[str] = set()               # Python names of the const variables checked so far
        self.warnings: list[JointLangWarning] = []  # legal but almost surely not meant; shown before the run

    # ---- errors ----------------------------------------------------------------------------
    def error(self, message: str, span: Span, hint: str | None = None) -> JointLangCompileError:
        return JointLangCompileError(message, span, hint=hint, source=self.source, filename=self.filename)

    def warning(self, message: str, span: Span, hint: str | None = None) -> None:
        if any(w.span == span and w.message == message for w in self.warnings):
            return      # an argument checked for two forms of a built-in (sin(x) and sin(A))
        self.warnings.append(JointLangWarning(message, span, hint=hint, source=self.source, filename=self.filename))

    # ---- entry -----------------------------------------------------------------------------
    def check(self, program: N.Program) -> Unit:
        before = (dict(self.env.functions), dict(self.env.globals))
        funcs = [it for it in program.items if isinstance(it, N.FuncDef)]
        self._collect_signatures(funcs)
        for it in program.items:
            if isinstance(it, N.VarDecl):
                for d in it.items:
                    self.source_globals.setdefault(d.name, d.span.line)
        statements: list[N.Node] = []
        new_globals: list[GlobalVar] = []
        self.declared_here: set[str] = set()
        for it in program.items:
            if isinstance(it, N.FuncDef):
                self._function(it)
            elif isinstance(it, N.VarDecl):
                new_globals.extend(self._global_decl(it))
                statements.append(it)
            else:
                self._stmt(it)
                statements.append(it)
        if program.final is not None:
            self._expr(program.final, allow_void=True)
        main = self.env.functions.get("main")
        has_main = any(f.name == "main" for f in funcs)
        return Unit(program, funcs, statements, new_globals, self.top.assigned_globals, has_main,
                    main.py if has_main and main else None, self._redefined(*before))

    def _redefined(self, functions: dict[str, FuncSig], globals_: dict[str, GlobalVar]) -> dict[str, str]:
        """The names this source gave a new signature or type (or turned from a function into
        a variable, or back): what earlier functions that use them must be checked against."""
        def shape(name, fs, gs):
            if name in fs:
                return ("function", fs[name].returns, tuple(t for t, _ in fs[name].params))
            return ("variable", gs[name].type) if name in gs else None

        out = {}
        for name in (set(functions) | set(globals_)) & (set(self.env.functions) | set(self.env.globals)):
            if shape(name, functions, globals_) != shape(name, self.env.functions, self.env.globals):
                if name in self.env.functions:
                    out[name] = f"'{name}' is now {self.env.functions[name].signature}"
                else:
                    out[name] = f"'{name}' is now {article(self.env.globals[name].type)} variable"
        return out

    def check_again(self, f: N.FuncDef) -> None:
        """Check an earlier source's function against today's environment (a name it uses was
        redefined); raises its first error as a JointLangCompileError."""
        old = self.env.functions[f.name]
        self.env.functions[f.name] = FuncSig(old.name, old.returns, old.params, old.py, old.line, old.source,
                                             old.filename)      # a copy: _function records its new uses
        self._function(f)

    # ---- declarations ----------------------------------------------------------------------
    def _check_new_name(self, name: str, span: Span, what: str) -> None:
        if name in MAY_BE_VARIABLES and what != "function":
            return
        if name in self.builtins or name in SPECIAL_FORMS:
            raise self.error(f"'{name}' is a built-in function and cannot be used as a {what} name", span,
                             hint=f"choose another name, e.g. 'my_{name}'")
        if name in KEYWORDS:
            raise self.error(f"'{name}' is a reserved word", span)

    def _collect_signatures(self, funcs: list[N.FuncDef]) -> None:
        seen: dict[str, N.FuncDef] = {}
        for f in funcs:
            self._check_new_name(f.name, f.name_span, "function")
            if f.name in seen:
                raise self.error(f"function '{f.name}' is already defined at line {seen[f.name].name_span.line}",
                                 f.name_span, hint="give one of them another name")
            seen[f.name] = f
            if f.name in self.env.functions and not self.cell:
                raise self.error(f"function '{f.name}' is already defined", f.name_span,
                                 hint="give it another name")
            if f.name in self.env.globals:
                if not self.cell:
                    raise self.error(f"'{f.name}' is already a variable", f.name_span, hint="give the function another name")
                del self.env.globals[f.name]
            names = set()
            for p in f.params:
                if p.type is V:
                    raise self.error(f"parameter '{p.name}' cannot be void", p.span, hint="use int, double, string or matrix")
                if p.name in names:
                    raise self.error(f"parameter '{p.name}' appears twice in '{f.name}'", p.span)
                names.add(p.name)
            if f.name == "main" and f.params:
                raise self.error("main() must not take parameters", f.params[0].span,
                                 hint="write 'void main() { ... }'")
            self.env.functions[f.name] = FuncSig(f.name, f.returns, [(p.type, p.name) for p in f.params],
                                                 "jf_" + f.name, f.name_span.line, self.source, self.filename)

    def _global_decl(self, decl: N.VarDecl) -> list[GlobalVar]:
        if decl.type is V:
            raise self.error("a variable cannot be void", decl.type_span, hint="use int, double, string or matrix")
        out = []
        for d in decl.items:
            self._check_new_name(d.name, d.span, "variable")
            if d.name in self.declared_here:
                raise self.error(f"'{d.name}' is already declared at line {self.env.globals[d.name].line}", d.span,
                                 hint="declare each variable once; to change it, assign to it")
            if d.name in self.env.functions and d.name not in self.env.globals:
                raise self.error(f"'{d.name}' is already a function", d.span, hint="give the variable another name")
            if d.name in self.env.globals and not self.cell:
                raise self.error(f"'{d.name}' is already declared", d.span,
                                 hint="declare each variable once; to change it, assign to it")
            if d.init is not None:
                self._expr(d.init)
                d.init = self._assignable(decl.type, d.init, f"'{d.name}'")
            g = GlobalVar(d.name, decl.type, "jg_" + d.name, d.span.line)
            if decl.const:
                self._consts.add(g.py)
            else:
                self._consts.discard(g.py)
            self.env.globals[d.name] = g
            self.declared_here.add(d.name)
            d.py, d.scope = g.py, "global"
            self.top.assigned_globals.add(g.py)
            out.append(g)
        return out

    def _local_decl(self, decl: N.VarDecl) -> None:
        if decl.type is V:
            raise self.error("a variable cannot be void", decl.type_span, hint="use int, double, string or matrix")
        scope = self.ctx.scopes[-1]
        for d in decl.items:
            self._check_new_name(d.name, d.span, "variable")
            if d.name in scope:
                raise self.error(f"'{d.name}' is already declared in this block at line {scope[d.name].line}", d.span,
                                 hint="declare each variable once; to change it, assign to it")
            if d.init is not None:
                self._expr(d.init)
                d.init = self._assignable(decl.type, d.init, f"'{d.name}'")
            py = "jv_" + d.name
            k = 1
            while py in self.ctx.used:
                k += 1
                py = f"jv_{d.name}_{k}"
            self.ctx.used.add(py)
            if decl.const:
                self._consts.add(py)
            scope[d.name] = Var(decl.type, py, "local", d.span.line)
            d.py, d.scope = py, "local"

    # ---- functions -------------------------------------------------------------------------
    def _function(self, f: N.FuncDef) -> None:
        outer = self.ctx
        self.ctx = _Context(f)
        params = {}
        for p in f.params:
            self._check_new_name(p.name, p.span, "parameter")
            p.py = "jv_" + p.name
            self.ctx.used.add(p.py)
            if p.const:
                self._consts.add(p.py)
            params[p.name] = Var(p.type, p.py, "local", p.span.line)
        self.ctx.scopes.append(params)
        self._block(f.body)
        if f.returns is not V and not self._returns(f.body):
            end = f.body.span
            raise self.error(f"function '{f.name}' can reach its end without returning {article(f.returns)}",
                             Span(end.end_line, end.end_col - 1, end.end_line, end.end_col),
                             hint=f"add 'return ...;' so that every path through '{f.name}' returns {article(f.returns)}")
        f.globals_assigned = set(self.ctx.assigned_globals)
        sig = self.env.functions.get(f.name)
        if sig is not None and sig.source is self.source:
            sig.uses = frozenset(self.ctx.uses)
        self.ctx = outer

    def _returns(self, s: N.Node | None) -> bool:
        """Does every path through s end in a return (C's 'control reaches end' check)?"""
        if isinstance(s, N.Return):
            return True
        if isinstance(s, N.Block):
            return any(self._returns(x) for x in s.body)
        if isinstance(s, N.If):
            return s.orelse is not None and self._returns(s.then) and self._returns(s.orelse)
        if isinstance(s, (N.While, N.For)):
            cond = s.cond
            forever = cond is None or (isinstance(cond, N.Num) and cond.value != 0)
            return forever and not self._breaks(s.body)
        return False

    def _breaks(self, s: N.Node | None) -> bool:
        if isinstance(s, N.Break):
            return True
        if isinstance(s, N.Block):
            return any(self._breaks(x) for x in s.body)
        if isinstance(s, N.If):
            return self._breaks(s.then) or self._breaks(s.orelse)
        return False

    # ---- statements ------------------------------------------------------------------------
    def _block(self, b: N.Block) -> None:
        self.ctx.scopes.append({})
        for s in b.body:
            if isinstance(s, N.VarDecl):
                self._local_decl(s)
            else:
                self._stmt(s)
        self.ctx.scopes.pop()

    def _stmt(self, s: N.Node) -> None:
        self.visit(s)

    def visit_ExprStmt(self, s: N.ExprStmt) -> None:
        self._statement_expr(s.expr)

    def visit_Block(self, s: N.Block) -> None:
        self._block(s)

    def visit_VarDecl(self, s: N.VarDecl) -> None:
        self._local_decl(s)

    def visit_If(self, s: N.If) -> None:
        s.cond = self._cond(s.cond, "if")
        self._empty_body(s.then, "if")
        self._sub(s.then)
        if s.orelse is not None:
            self._sub(s.orelse)

    def visit_While(self, s: N.While) -> None:
        s.cond = self._cond(s.cond, "while")
        self._empty_body(s.body, "while")
        self._loop_body(s.body)

    def visit_DoWhile(self, s: N.DoWhile) -> None:
        self._loop_body(s.body)
        s.cond = self._cond(s.cond, "do ... while")

    def visit_Prototype(self, s: N.Prototype) -> None:
        """A C prototype: JointLang needs none (functions may come in any order), but one that is
        written must agree with the definition, as gcc requires."""
        sig = self.env.functions.get(s.name)
        if sig is None:
            raise self.error(f"'{s.name}' is declared here but never defined", s.name_span,
                             hint="define the function with its body; JointLang needs no prototypes "
                                  "(functions may be defined in any order)")
        mine = [p.type for p in s.params]
        theirs = [t for t, _ in sig.params]
        if s.returns is not sig.returns or mine != theirs:
            shown = ", ".join(str(t) for t in mine) or "void"
            raise self.error(f"conflicting types for '{s.name}': declared {s.returns} {s.name}({shown}), "
                             f"defined {sig.signature}", s.name_span,
                             hint="make the prototype agree with the definition, or remove it")

    def visit_For(self, s: N.For) -> None:
        self.ctx.scopes.append({})
        if isinstance(s.init, N.VarDecl):
            self._local_decl(s.init)
        elif s.init is not None:
            self._statement_expr(s.init.expr)
        if s.cond is not None:
            s.cond = self._cond(s.cond, "for")
        if s.step is not None:
            self._statement_expr(s.step)
        self._empty_body(s.body, "for")
        self._loop_body(s.body)
        self.ctx.scopes.pop()

    def _loop_body(self, body: N.Node) -> None:
        self.ctx.loops += 1
        self._sub(body)
        self.ctx.loops -= 1

    def visit_Break(self, s: N.Break) -> None:
        self._in_loop(s, "break")

    def visit_Continue(self, s: N.Continue) -> None:
        self._in_loop(s, "continue")

    def _in_loop(self, s: N.Node, word: str) -> None:
        if self.ctx.loops == 0:
            raise self.error(f"'{word}' can only be used inside a loop", s.span)

    def visit_Empty(self, s: N.Empty) -> None:
        pass

    def _statement_expr(self, e: N.Expr) -> None:
        """An expression whose value is dropped (``x = 1;``, a for's init and step): the one place
        an element assignment ``A[i] = x`` or ``A[i]++`` may stand."""
        self._statement = e
        self._expr(e, allow_void=True)

    def _sub(self, s: N.Node) -> None:
        """A statement that is the body of an if/while/for: a declaration gets its own scope."""
        if isinstance(s, N.VarDecl):
            self.ctx.scopes.append({})
            self._local_decl(s)
            self.ctx.scopes.pop()
        else:
            self._stmt(s)

    def _empty_body(self, body: N.Node, word: str) -> None:
        """``if (x > 5);``: the ';' is the whole body, and the block below runs every time.  A
        loop's ';' apart from the ')' (``for (...) ;``, or on a line of its own) is C's way to say
        an empty loop body is meant, and does not warn."""
        if not isinstance(body, N.Empty):
            return
        stuck = body.span.col > 1 and self.source.split("\n")[body.span.line - 1][body.span.col - 2] == ")"
        if word == "if" or stuck:
            self.warning(f"the ';' right after '{word} (...)' is its whole body, so it does nothing", body.span,
                         hint=f"remove the ';' so that the statement or {{ ... }} that follows belongs to the '{word}'")

    def _cond(self, e: N.Expr, word: str) -> N.Expr:
        if isinstance(e, N.Assign) and e.op == "=":
            what = f"'{e.target.name}'" if isinstance(e.target, N.Name) else "an element"
            self.warning(f"the condition of '{word}' assigns to {what} ('=') instead of comparing",
                         self._operator_span(e), hint="to compare, write '=='")
        t = self._expr(e)
        if t is M:
            return self._number(e, f"the condition of '{word}'", _MATRIX_TEST_HINT)
        if not _numeric(t):
            raise self.error(f"the condition of '{word}' must be a number, not {article(t)}", e.span)
        return e

    def visit_Return(self, s: N.Return) -> None:
        f = self.ctx.func
        if f is None:
            raise self.error("'return' can only be used inside a function", s.span)
        if f.returns is V:
            if s.value is not None:
                self._expr(s.value, allow_void=True)
                raise self.error(f"void function '{f.name}' cannot return a value", s.value.span,
                                 hint=f"remove the value, or declare '{f.name}' with the type it returns")
            return
        if s.value is None:
            raise self.error(f"function '{f.name}' must return {article(f.returns)}", s.span,
                             hint=f"write 'return value;' with {article(f.returns)} value")
        self._expr(s.value)
        if _numeric(f.returns):
            s.value = self._number(s.value, f"the value returned by '{f.name}' ({article(f.returns)})")
        t = s.value.ty
        if not (t is f.returns or (_numeric(t) and _numeric(f.returns))):
            raise self.error(f"function '{f.name}' must return {article(f.returns)}, but this is {article(t)}",
                             s.value.span)

    # ---- expressions -----------------------------------------------------------------------
    def _int_division_as_double(self, e: N.Expr) -> None:
        """Warn at each int / int inside an int expression whose value becomes a double: C truncates
        (1/2 is 0), where a MATLAB habit expects 0.5.  The rule stays C's; the warning says so."""
        todo = [e]
        while todo:
            x = todo.pop()
            if x.ty is not I:
                continue
            cls = type(x)
            if cls is N.Binary and x.op in ("+", "-", "*", "/", "%"):
                if x.op == "/":
                    text = self._text(x.span)
                    self.warning(f"'{text}' divides two ints, which truncates as in C ({_truncated(x)}), and the "
                                 "result is used as a double here", x.op_span or x.span,
                                 hint="write a double on one side for the division MATLAB does, e.g. 1.0/2, 1./k "
                                      "or (double) a / b")
                todo.extend((x.left, x.right))
            elif cls is N.Unary and x.op in "+-":
                todo.append(x.operand)

    def _text(self, span: Span) -> str:
        """The source text of a one-line span (else a shortened form)."""
        if span.end_line not in (None, span.line):
            return "..."
        return self.source.split("\n")[span.line - 1][span.col - 1:(span.end_col or span.col + 1) - 1]

    def _assignable(self, target: Type, value: N.Expr, what: str) -> N.Expr:
        """value as stored in a place of type target (a matrix in a number: MATLAB's 1x1 rule)."""
        t = value.ty
        if t is I and target in (D, M):
            self._int_division_as_double(value)
        if t is target or (_numeric(t) and _numeric(target)):
            return value
        if _numeric(target) and t is M:
            return self._number(value, f"{what} ({article(target)})")
        hint = "write [x] for a 1x1 matrix" if target is M and _numeric(t) else None
        raise self.error(f"cannot store {article(t)} in {what}, which is {article(target)}", value.span, hint=hint)

    def _number(self, e: N.Expr, needed_by: str, hint: str | None = None) -> N.Expr:
        """e where one number is needed: a matrix is taken as MATLAB takes it (a 1x1 matrix is
        a scalar), with its size checked when the program runs."""
        if e.ty is not M:
            return e
        wrapped = N.AsNumber(e.span, e, needed_by, hint)
        wrapped.ty = D
        return wrapped

    def _lookup(self, name: str) -> Var | None:
        for scope in reversed(self.ctx.scopes):
            if name in scope:
                return scope[name]
        g = self.env.globals.get(name)
        if g is not None:
            if name in self.source_globals and name not in self.declared_here:
                return None
            self.ctx.uses.add(name)
            return Var(g.type, g.py, "global", g.line)
        return None

    def _all_names(self) -> list[str]:
        names = set(self.env.globals) | set(self.env.functions) | set(self.builtins) | set(CONSTANTS) | SPECIAL_FORMS
        for scope in self.ctx.scopes:
            names |= set(scope)
        return sorted(names)

    def _undeclared(self, name: str, span: Span, as_type: Type | None = None) -> JointLangCompileError:
        close = _close_match(name, self._all_names())
        if name in self.source_globals and name not in self.declared_here:
            return self.error(f"'{name}' is used before its declaration at line {self.source_globals[name]}", span,
                              hint="move the declaration above its first use")
        if name in MATLAB_WORDS:
            hint = MATLAB_WORDS[name]
        elif close:
            hint = f"did you mean '{close[0]}'?"
        else:
            hint = f"declare it first, e.g. '{as_type or 'double'} {name};'"
        err = self.error(f"'{name}' is not declared", span, hint=hint)
        if self.cell and name not in MATLAB_WORDS:
            err.notes = (f"in a notebook, a variable another cell declares exists only once that cell has run: "
                         f"if a cell declares '{name}', run it first",)
        return err

    def _var(self, e: N.Name, as_type: Type | None = None) -> Var:
        v = self._lookup(e.name)
        if v is None:
            if e.name in CONSTANTS:
                raise self.error(f"'{e.name}' is a constant and cannot be changed", e.span)
            if e.name in self.env.functions or e.name in self.builtins or e.name in SPECIAL_FORMS:
                raise self.error(f"'{e.name}' is a function, not a variable", e.span)
            raise self._undeclared(e.name, e.span, as_type)
        e.py, e.scope, e.ty = v.py, v.scope, v.type
        return v

    def _note_assigned(self, v: Var) -> None:
        if v.scope == "global":
            self.ctx.assigned_globals.add(v.py)

    def _expr(self, e: N.Expr, allow_void: bool = False) -> Type:
        t = self.visit(e)
        e.ty = t
        if t is V and not allow_void:
            name = e.name if isinstance(e, N.Call) else "this"
            raise self.error(f"'{name}' returns nothing (void), so its result cannot be used", e.span)
        return t

    def visit_Num(self, e: N.Num) -> Type:
        if isinstance(e.value, int):
            if e.value > _INT_MAX:
                raise self.error(f"{e.value} does not fit in an int: C's int holds -2147483648 to 2147483647",
                                 e.span, hint=f"write {e.value}.0 for a double")
            return I
        return D

    def visit_Str(self, e: N.Str) -> Type:
        return S

    def visit_Name(self, e: N.Name) -> Type:
        v = self._lookup(e.name)
        if v is not None:
            e.py, e.scope = v.py, v.scope
            return v.type
        if e.name == "end" and self._indexing:
            e.scope = "end"         # MATLAB's last index of the matrix being indexed
            return I
        if e.name in CONSTANTS:
            e.scope = "const"
            return CONSTANTS[e.name].type
        if e.name in self.env.functions or e.name in self.builtins or e.name in SPECIAL_FORMS:
            raise self.error(f"'{e.name}' is a function; call it with parentheses, e.g. {e.name}(...)", e.span)
        raise self._undeclared(e.name, e.span)

    def visit_MatrixLit(self, e: N.MatrixLit) -> Type:
        for r in e.rows:
            for x in r:
                t = self._expr(x)
                if t is S:
                    raise self.error("a matrix holds numbers; a string cannot be an element", x.span)
                if t is I:
                    self._int_division_as_double(x)
        return M

    def visit_Unary(self, e: N.Unary) -> Type:
        if e.op == "-" and type(e.operand) is N.Num and e.operand.value == _INT_MAX + 1:
            e.operand.ty = I            # -2147483648, C's INT_MIN
            return I
        t = self._expr(e.operand)
        if e.op == "!":
            e.operand = self._number(e.operand, "'!'")
            t = e.operand.ty
            if not _numeric(t):
                raise self.error(f"'!' needs a number, not {article(t)}", e.span,
                                 hint="a matrix is not true or false; test its elements or its size" if t is M else None)
            return I
        if t is S:
            raise self.error(f"unary '{e.op}' cannot be used with a string", e.span)
        return t

    def visit_Cast(self, e: N.Cast) -> Type:
        """C's (int) x truncates toward zero, (double) x converts; only numbers are cast."""
        if e.type not in (I, D):
            raise self.error(f"JointLang has no ({e.type}) cast; only (int) and (double)", e.type_span,
                             hint="a cast converts a number: (int) x or (double) n")
        self._expr(e.operand)
        e.operand = self._number(e.operand, f"the ({e.type}) cast")
        t = e.operand.ty
        if not _numeric(t):
            raise self.error(f"cannot cast {article(t)} to {e.type}; a cast converts a number", e.operand.span)
        return e.type

    def visit_AsNumber(self, e: N.AsNumber) -> Type:
        return D

    def visit_Transpose(self, e: N.Transpose) -> Type:
        t = self._expr(e.operand)
        if t is S:
            raise self.error("a string cannot be transposed", e.span, hint="the ' operator transposes a matrix; strings use double quotes")
        return t

    def visit_IncDec(self, e: N.IncDec) -> Type:
        t = self._target(e.target)
        if not _numeric(t):
            raise self.error(f"'{e.op}' needs an int or a double, not {article(t)}", e.span)
        if isinstance(e.target, N.Index) and e is not self._statement:
            raise self.error(f"'{e.op}' on a matrix element cannot be used inside an expression", e.span,
                             hint="write it as a statement of its own: A[i,j]++;")
        return t

    def _target(self, target: N.Expr, as_type: Type | None = None) -> Type:
        """An assignable place: a variable or an element of a matrix variable."""
        if isinstance(target, N.Name):
            v = self._var(target, as_type)
            if v.py in self._consts:
                raise self.error(f"assignment of read-only variable '{target.name}' (it is const)", target.span,
                                 hint=f"remove 'const' from the declaration of '{target.name}' at line {v.line} "
                                      "to change it")
            self._note_assigned(v)
            return v.type
        if isinstance(target, N.Index) and isinstance(target.target, N.Name):
            v = self._var(target.target)
            if v.py in self._consts:
                raise self.error(f"assignment to an element of read-only '{target.target.name}' (it is const)",
                                 target.span, hint=f"remove 'const' from the declaration of '{target.target.name}'")
            self._note_assigned(v)
            target.ty = self.visit_Index(target)
            return target.ty            # D for one element, M for a part (A[1:2, :] = ...)
        raise self.error("only a variable or a matrix element A[i,j] can be assigned to", target.span)

    def visit_Assign(self, e: N.Assign) -> Type:
        vt = self._expr(e.value)
        t = self._target(e.target, vt)
        if _numeric(t) and vt is M and e.op != "=":
            e.value = self._number(e.value, f"'{e.op}'")
            vt = D
        what = f"'{e.target.name}'" if isinstance(e.target, N.Name) else "a matrix element"
        if isinstance(e.target, N.Index) and t is M:
            if e.op != "=":
                raise self.error(f"'{e.op}' on a part of a matrix is not in JointLang", e.span,
                                 hint="write it out: A[1:2, :] = A[1:2, :] + x;")
            if not (_numeric(vt) or vt is M):
                raise self.error(f"a part of a matrix takes numbers, not {article(vt)}", e.value.span)
            if e is not self._statement:
                raise self.error("an element assignment cannot be used inside an expression", e.span,
                                 hint="write it as a statement of its own: A[i,j] = x;")
            return t
        if e.op == "=":
            if isinstance(e.target, N.Index) and not _numeric(vt):
                if vt is not M:
                    raise self.error(f"a matrix element holds one number, not {article(vt)}", e.value.span)
                what = "the matrix element"
            e.value = self._assignable(t, e.value, what)
        else:
            fake = N.Binary(e.span, e.op[0], e.target, e.value, e.span)
            e.op_ty = self._binary_types(fake, t, vt)
            if vt is I and t is not I:
                self._int_division_as_double(e.value)
            if not (e.op_ty is t or (_numeric(e.op_ty) and _numeric(t))):
                raise self.error(f"'{e.op}' would make {what} {article(e.op_ty)}, but it is {article(t)}", e.span)
        if isinstance(e.target, N.Index) and e is not self._statement:
            raise self.error("an element assignment cannot be used inside an expression", e.span,
                             hint="write it as a statement of its own: A[i,j] = x;")
        return t

    def visit_Index(self, e: N.Index) -> Type:
        t = self._expr(e.target)
        if t is not M:
            raise self.error(f"only a matrix can be indexed; this is {article(t)}", e.target.span)
        if len(e.args) not in (1, 2):
            raise self.error(f"a matrix takes one index v[k] or two A[i,j], not {len(e.args)}", e.span)
        one = True
        self._indexing += 1
        try:
            for a in e.args:
                at = self._expr(a)
                if at is M:
                    one = False     # a range, a vector of indices, ':' or a mask: a part of the matrix
                elif not _numeric(at):
                    raise self.error(f"an index must be a number, not {article(at)}", a.span)
        finally:
            self._indexing -= 1
        return D if one else M

    def visit_Range(self, e: N.Range) -> Type:
        for name in ("start", "step", "stop"):
            part = getattr(e, name)
            if part is None:
                continue
            self._expr(part)
            part = self._number(part, "a range's " + name)
            setattr(e, name, part)
            if not _numeric(part.ty):
                raise self.error(f"a range a:b needs numbers, not {article(part.ty)}", part.span)
        return M

    def visit_Colon(self, e: N.Colon) -> Type:
        if not self._indexing:
            raise self.error("':' alone stands for a whole row or column, so only inside an index: A[:, j]", e.span)
        return M

    def visit_End(self, e: N.End) -> Type:
        return I

    def visit_Ternary(self, e: N.Ternary) -> Type:
        e.cond = self._cond(e.cond, "?:")
        a, b = self._expr(e.then), self._expr(e.orelse)
        if a is b:
            return a
        if _numeric(a) and _numeric(b):
            return D
        raise self.error(f"the two results of '?:' must have one type, not {article(a)} and {article(b)}", e.span)

    def visit_Binary(self, e: N.Binary) -> Type:
        lt = self._expr(e.left)
        rt = self._expr(e.right)
        if e.op in _COMPARISONS and M in (lt, rt) and S not in (lt, rt) and V not in (lt, rt):
            return M        # MATLAB's element-wise comparison: a matrix of 0 and 1 (a mask, v[v > 0])
        if S not in (lt, rt):
            if e.op in ("&&", "||"):   # a 1x1 matrix is true or false as its number
                e.left = self._number(e.left, f"the left side of '{e.op}'", _MATRIX_TEST_HINT)
                e.right = self._number(e.right, f"the right side of '{e.op}'", _MATRIX_TEST_HINT)
            elif e.op == "/" and lt is M and rt is M:
                return M        # MATLAB's A / B, the solution X of X*B = A
            elif e.op in ("/", "^"):
                e.right = self._number(e.right, "the divisor of '/'" if e.op == "/" else "the exponent of '^'")
            lt, rt = e.left.ty, e.right.ty
        t = self._binary_types(e, lt, rt)
        if t is not I and e.op not in _COMPARISONS and e.op not in ("&&", "||"):
            for side in (e.left, e.right):
                if side.ty is I:
                    self._int_division_as_double(side)
        return t

    def _binary_types(self, e: N.Binary, lt: Type, rt: Type) -> Type:
        op = e.op
        where = e.op_span or e.span
        if op in ("&&", "||"):
            for side, t in ((e.left, lt), (e.right, rt)):
                if not _numeric(t):
                    raise self.error(f"'{op}' needs numbers on both sides, not {article(t)}", side.span)
            return I
        if op in ("<", "<=", ">", ">=", "==", "!="):
            if _numeric(lt) and _numeric(rt):
                return I
            if lt is S and rt is S and op in ("==", "!="):
                return I
            if M in (lt, rt):
                raise self.error(f"matrices cannot be compared with '{op}'", where,
                                 hint="compare elements, e.g. A[1,1] " + op + " B[1,1], or sizes with rows(A) and cols(A); "
                                      "to test equality use norm(A - B) < 1e-9")
            raise self.error(f"cannot compare {article(lt)} with {article(rt)} using '{op}'", where)
        if S in (lt, rt):
            raise self.error(f"'{op}' cannot be used with a string", where,
                             hint="to print text and numbers together, use printf(\"%s %d\", s, n)")
        if lt is V or rt is V:
            raise self.error(f"'{op}' needs values on both sides", where)
        if op in ("+", "-", "*"):
            if M in (lt, rt):
                return M
            return I if lt is I and rt is I else D
        if op in (".*", "./", ".^"):     # MATLAB's element-wise operators
            if M in (lt, rt):
                return M
            return I if op == ".*" and lt is I and rt is I else D
        if op == "\\":      # MATLAB's left division: A \ b is A^-1 * b
            inverted = M if lt is M else D
            return M if M in (inverted, rt) else D
        if op == "/":
            if rt is M:
                raise self.error("'/=' cannot divide by a matrix", where,
                                 hint="write A = A / B for MATLAB's right division, or A / s to divide by a number")
            if lt is M:
                return M
            return I if lt is I and rt is I else D
        if op == "%":
            if M in (lt, rt):
                raise self.error("'%' cannot be used with matrices", where)
            if lt is not I or rt is not I:
                raise self.error("'%' needs two ints", where, hint="for doubles use fmod(x, y)")
            return I
        if op == "^":
            if rt is M:
                raise self.error("the exponent of '^' must be a number, not a matrix", e.right.span)
            if lt is M:
                return M
            return D
        raise self.error(f"unknown operator '{op}'", where)  # pragma: no cover

    def _operator_span(self, e: N.Assign) -> Span:
        """Where the '=' of an assignment stands (between its target and its value)."""
        line = e.target.span.end_line or e.target.span.line
        if line == e.value.span.line:
            text = self.source.split("\n")[line - 1]
            col = text.find(e.op, (e.target.span.end_col or e.target.span.col) - 1, e.value.span.col - 1)
            if col >= 0:
                return Span(line, col + 1, line, col + 1 + len(e.op))
        return e.span

    def _args_text(self, e: N.Call) -> str | None:
        """The arguments of a call as the student typed them (when they are on one line)."""
        if not e.args:
            return None
        first, last = e.args[0].span, e.args[-1].span
        if first.line != last.line or last.end_line != first.line or last.end_col is None:
            return None
        return self.source.split("\n")[first.line - 1][first.col - 1:last.end_col - 1]

    def visit_Call(self, e: N.Call) -> Type:
        name = e.name
        v = self._lookup(name)
        if v is not None:
            hint = None
            if v.type is Type.MATRIX:
                hint = f"index a matrix with square brackets, as in {name}[{self._args_text(e) or 'i'}] (indices start at 1)"
            raise self.error(f"'{name}' is a variable ({article(v.type)}), not a function", e.name_span, hint=hint)
        if name == "printf":
            return self._printf(e)
        if name == "disp":
            e.kind = "disp"
            if len(e.args) != 1:
                raise self.error(f"disp takes one value, not {len(e.args)}", e.span, hint="disp(x); to print several values use printf")
            self._expr(e.args[0])
            return V
        if name == "assert":
            e.kind = "assert"
            if len(e.args) not in (1, 2):
                raise self.error(f"assert takes a condition and a message, not {len(e.args)} values", e.span,
                                 hint='assert(x > 0, "x must be positive");')
            e.args[0] = self._cond(e.args[0], "assert")
            if len(e.args) == 2 and self._expr(e.args[1]) is not S:
                raise self.error("the message of assert must be a string", e.args[1].span)
            return V
        if name in self.env.functions:
            sig = self.env.functions[name]
            e.kind = "function"
            self.ctx.uses.add(name)
            params = sig.params
            lo = hi = len(params)
            returns, signature = sig.returns, sig.signature
        elif name in self.builtins:
            b = self.builtins[name]
            e.kind = "builtin"
            if b.on_matrix is not None and self._matrix_form(e, b):
                return M
            params = [(p.type, p.name) for p in b.params]
            lo, hi = b.min_args, len(params)
            returns, signature = b.returns, b.signature
            if b.returns_with_all is not None and len(e.args) == hi:
                returns = b.returns_with_all
        else:
            close = _close_match(name, sorted(set(self.env.functions) | set(self.builtins) | SPECIAL_FORMS))
            hint = f"did you mean '{close[0]}'?" if close else "define the function in your program, or check its spelling"
            raise self.error(f"'{name}' is not a function or built-in", e.name_span, hint=hint)
        if not lo <= len(e.args) <= hi:
            want = f"{lo}" if lo == hi else f"{lo} to {hi}"
            arguments = "argument" if hi == 1 else "arguments"
            raise self.error(f"'{name}' takes {want} {arguments}, but {len(e.args)} were given", e.span,
                             hint=f"'{name}' is {signature}")
        for k, (a, (pt, pn)) in enumerate(zip(e.args, params), 1):
            self._expr(a)
            if _numeric(pt):
                a = e.args[k - 1] = self._number(a, f"argument {k} of '{name}' ({pn})")
                if pt is D and a.ty is I:
                    self._int_division_as_double(a)
            at = a.ty
            if not (at is pt or (_numeric(at) and _numeric(pt))):
                raise self.error(f"argument {k} of '{name}' ({pn}) must be {article(pt)}, but this is {article(at)}",
                                 a.span, hint=f"'{name}' is {signature}")
        return returns

    def _matrix_form(self, e: N.Call, b) -> bool:
        """A built-in with a matrix form (sin(t), max(v), mod(A, 2)) called with a matrix argument:
        that form, whose result is a matrix.  False (nothing visited) when no argument is a matrix."""
        if M not in [self._expr(a) for a in e.args]:
            for a in e.args:        # visited again by the scalar form's checks
                a.ty = None
            return False
        if not b.matrix_required <= len(e.args) <= len(b.params):
            want = f"{b.matrix_required} to {len(b.params)}" if b.matrix_required < len(b.params) else f"{len(b.params)}"
            raise self.error(f"'{e.name}' takes {want} arguments, but {len(e.args)} were given", e.span,
                             hint=f"'{e.name}' is {b.signature}, and takes matrices too")
        for k, a in enumerate(e.args, 1):
            if not _numeric(a.ty) and a.ty is not M:
                raise self.error(f"argument {k} of '{e.name}' must be a number or a matrix, not {article(a.ty)}", a.span)
        e.kind = "builtin_matrix"
        return True

    def _printf(self, e: N.Call) -> Type:
        e.kind = "printf"
        if not e.args:
            raise self.error("printf needs a format string", e.span, hint='printf("x = %f\\n", x);')
        for a in e.args:
            self._expr(a)
        if M in [a.ty for a in e.args[1:]]:
            return self._printf_cycling(e)
        e.args[1:] = [self._number(a, f"argument {k} of printf") for k, a in enumerate(e.args[1:], 2)]
        types = [a.ty for a in e.args]
        if types[0] is not S:
            raise self.error(f"the first argument of printf must be a format string, not {article(types[0])}",
                             e.args[0].span, hint='printf("%f\\n", x);')
        fmt = e.args[0]
        if isinstance(fmt, N.Str):
            try:
                f = parse_format(fmt.value)
            except FormatError as exc:
                raise self.error(str(exc), fmt.span) from None
            convs = f.conversions
            if len(convs) != len(e.args) - 1:
                span = e.args[len(convs) + 1].span if len(e.args) - 1 > len(convs) else e.span
                raise self.error(count_message(len(convs), len(e.args) - 1), span)
            for k, (conv, a, t) in enumerate(zip(convs, e.args[1:], types[1:]), 1):
                problem = type_problem(conv, t, k)
                if problem:
                    raise self.error(problem, a.span)
        return V


    def _printf_cycling(self, e: N.Call) -> Type:
        """printf with a matrix argument, as Octave's: the elements (column by column) and the other
        values in one list, the format used again and again until the list is used up."""
        e.kind = "printf_matrix"
        if e.args[0].ty is not S:
            raise self.error(f"the first argument of printf must be a format string, not {article(e.args[0].ty)}",
                             e.args[0].span, hint='printf("%f\\n", x);')
        if isinstance(e.args[0], N.Str):
            try:
                parse_format(e.args[0].value)
            except FormatError as exc:
                raise self.error(str(exc), e.args[0].span) from None
        for a in e.args[1:]:
            if a.ty is V:
                raise self.error("printf cannot print nothing (void)", a.span)
        return V


def _truncated(e: N.Binary) -> str:
    """'1/2 is 0' for two literals, else 'the fraction is dropped'."""
    if type(e.left) is N.Num and type(e.right) is N.Num and e.right.value != 0:
        a, b = e.left.value, e.right.value
        q = abs(a) // abs(b) * (1 if (a < 0) == (b < 0) else -1)
        return f"{a}/{b} is {q}"
    return "the fraction is dropped"


def _close_match(name: str, names: list[str]) -> list[str]:
    """The known name nearest to a misspelt one, for "did you mean"; difflib is imported only when a
    program has such an error (a command-line run that has none does not load it)."""
    import difflib

    return difflib.get_close_matches(name, names, n=1, cutoff=0.6)
