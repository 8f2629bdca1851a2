"""The JointLang syntax tree: plain classes, each with the Span of its source text.

The checker fills in ``ty`` (the static type) on expressions and the Python-level name
(``py``) on names, so the compiler only translates.  :class:`NodeVisitor` is how the checker and
the compiler walk the tree: one ``visit_<Node>`` method per node type, checked when the class is
made.

A node class lists its fields as annotations, in order, those with a default last; the
constructors (``Num(span, value)``, keywords too) and a repr are made for all the classes at once
at the end of this module.  That is what ``@dataclass(eq=False)`` made, one class at a time, but the
dataclass machinery took 20 ms for these 40-odd classes, most of a run's start-up after numpy and
lark; one generated module of constructors takes about 2.  Nodes compare by identity.
"""

from __future__ import annotations

from jointlang_kernel.errors import Span
from jointlang_kernel.lang.types import Type


class Node:
    span: Span

    _fields: tuple[str, ...] = ()     # every field, the inherited ones first (set at the end of the module)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(f'{name}={getattr(self, name)!r}' for name in self._fields)})"


# ---- expressions -------------------------------------------------------------------------

class Expr(Node):
    pass


class Num(Expr):
    value: int | float
    ty: Type | None = None


class Str(Expr):
    value: str
    ty: Type | None = None


class Name(Expr):
    name: str
    ty: Type | None = None
    py: str | None = None         # Python name chosen by the checker
    scope: str | None = None      # "local" | "global" | "const"


class MatrixLit(Expr):
    rows: list[list[Expr]]
    ty: Type | None = None


class Unary(Expr):
    op: str                        # "-" "+" "!"
    operand: Expr
    ty: Type | None = None


class Cast(Expr):
    type: Type                     # C's (int) x or (double) x
    type_span: Span
    operand: Expr
    ty: Type | None = None


class Binary(Expr):
    op: str                        # + - * / % ^ < <= > >= == != && ||
    left: Expr
    right: Expr
    op_span: Span | None = None
    ty: Type | None = None


class AsNumber(Expr):
    """A matrix where a number is needed, taken as MATLAB takes a 1x1 matrix: the checker puts
    it in, the run time checks the size."""
    operand: Expr
    needed_by: str                 # what needs the number, for the size error: "'len2' (a double)"
    hint: str | None = None        # what to write instead, when the place suggests it
    ty: Type | None = None


class Transpose(Expr):
    operand: Expr
    ty: Type | None = None


class Index(Expr):
    target: Expr
    args: list[Expr]
    ty: Type | None = None


class Range(Expr):
    """MATLAB's a:b and a:step:b, a row vector."""
    start: Expr
    step: Expr | None
    stop: Expr
    ty: Type | None = None


class Colon(Expr):
    """A ':' alone as an index, A[:, j]: the whole row or column."""
    ty: Type | None = None


class End(Expr):
    """MATLAB's ``end`` inside an index: the last index of that dimension of the matrix indexed."""
    index: Expr                    # the Index node it belongs to
    position: int                  # which index (0-based) of how many
    count: int
    ty: Type | None = None


class Ternary(Expr):
    """C's cond ? a : b."""
    cond: Expr
    then: Expr
    orelse: Expr
    ty: Type | None = None


class Call(Expr):
    name: str
    name_span: Span
    args: list[Expr]
    ty: Type | None = None
    kind: str | None = None        # "function" | "builtin" | "printf" | "disp" | "assert"


class Assign(Expr):
    op: str                        # "=" "+=" "-=" "*=" "/=" "%="
    target: Expr                   # Name or Index
    value: Expr
    ty: Type | None = None
    op_ty: Type | None = None      # for "+=" ...: the type of ``target OP value`` (the checker's)


class IncDec(Expr):
    op: str                        # "++" or "--"
    prefix: bool
    target: Expr
    ty: Type | None = None


# ---- statements --------------------------------------------------------------------------

class Stmt(Node):
    pass


class Declarator(Node):
    name: str
    init: Expr | None
    py: str | None = None
    scope: str | None = None


class VarDecl(Stmt):
    type: Type
    type_span: Span
    items: list[Declarator]
    const: bool = False            # C's const: the variables cannot be assigned after their declaration


class ExprStmt(Stmt):
    expr: Expr


class Block(Stmt):
    body: list[Stmt]


class If(Stmt):
    cond: Expr
    then: Stmt
    orelse: Stmt | None


class While(Stmt):
    cond: Expr
    body: Stmt


class DoWhile(Stmt):
    """C's do { ... } while (cond);: the body once, then again while cond holds."""
    body: Stmt
    cond: Expr


class Prototype(Stmt):
    """C's declaration of a function, ``double f(double);``: checked against its definition."""
    returns: Type
    name: str
    name_span: Span
    params: list[Param]


class For(Stmt):
    init: Stmt | None              # VarDecl or ExprStmt
    cond: Expr | None
    step: Expr | None
    body: Stmt


class Break(Stmt):
    pass


class Continue(Stmt):
    pass


class Return(Stmt):
    value: Expr | None


class Empty(Stmt):
    pass


class Param(Node):
    type: Type
    name: str | None               # None only in a prototype
    py: str | None = None
    const: bool = False


class FuncDef(Node):
    returns: Type
    name: str
    name_span: Span
    params: list[Param]
    body: Block


class Program(Node):
    items: list[Node]              # FuncDef, VarDecl (global) and statements, in source order
    final: Expr | None = None      # a last bare expression without ';' (cells only)


# ---- constructors ----------------------------------------------------------------------

def fields(cls: type) -> list[tuple[str, str]]:
    """(name, annotation text) of each field of a node class, the inherited ones first."""
    out: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        out.update(vars(klass).get("__annotations__", {}))
    out.pop("_fields", None)
    return list(out.items())


def _make_constructors() -> None:
    """Give every node class its ``__init__``, all compiled as one module (see the module doc)."""
    classes = [Node, *_subclasses(Node)]
    source, defaults = [], {}
    for cls in classes:
        names = [name for name, _ in fields(cls)]
        params = []
        for name in names:
            if name in vars(cls) or any(name in vars(k) for k in cls.__mro__[1:]):
                default = getattr(cls, name)
                defaults[f"_{cls.__name__}_{name}"] = default
                params.append(f"{name}=_{cls.__name__}_{name}")
            elif params and "=" in params[-1]:
                raise TypeError(f"{cls.__name__}.{name}: a field without a default follows one with a default")
            else:
                params.append(name)
        body = "".join(f"\n    self.{name} = {name}" for name in names) or "\n    pass"
        source.append(f"def _init_{cls.__name__}(self, {', '.join(params)}):{body}\n")
    namespace = dict(defaults)
    exec(compile("\n".join(source), __file__ + ":constructors", "exec"), namespace)
    for cls in classes:
        cls._fields = tuple(name for name, _ in fields(cls))
        init = namespace[f"_init_{cls.__name__}"]
        init.__qualname__ = f"{cls.__name__}.__init__"
        cls.__init__ = init


def _subclasses(base: type) -> list[type]:
    out = []
    for sub in base.__subclasses__():
        out += [sub, *_subclasses(sub)]
    return out


_make_constructors()


# ---- walking the tree --------------------------------------------------------------------

def _leaves(base: type) -> list[type]:
    """The node types under ``base`` that the parser makes (the classes without subclasses)."""
    out, todo = [], [base]
    while todo:
        cls = todo.pop()
        subs = cls.__subclasses__()
        if subs:
            todo.extend(subs)
        else:
            out.append(cls)
    return sorted(out, key=lambda c: c.__name__)


class NodeVisitor:
    """Dispatch by node type, as pylox does: ``visit(node)`` calls ``visit_<NodeClass>(node)``.

    A subclass names the families it walks (``class Checker(NodeVisitor, covers=(Stmt, Expr))``);
    when the class is made, every node type of those families must have its method and every
    ``visit_`` method must name a node type, so a new node cannot be forgotten in one walker.
    """

    _visitors: dict[type, object] = {}

    def __init_subclass__(cls, covers: tuple[type, ...] = (), **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        nodes = {c.__name__: c for c in _leaves(Node)}
        stray = sorted(k for k in vars(cls) if k.startswith("visit_") and k[6:] not in nodes)
        if stray:
            raise TypeError(f"{cls.__name__}: {', '.join(stray)} name no node type")
        missing = [c.__name__ for base in covers for c in _leaves(base) if not hasattr(cls, "visit_" + c.__name__)]
        if missing:
            raise TypeError(f"{cls.__name__} has no visit_ method for {', '.join(missing)}")
        cls._visitors = {c: getattr(cls, "visit_" + name) for name, c in nodes.items() if hasattr(cls, "visit_" + name)}

    def visit(self, node: Node):
        return self._visitors[type(node)](self, node)
