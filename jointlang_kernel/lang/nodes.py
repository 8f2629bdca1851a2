"""The JointLang syntax tree: plain dataclasses, each with the Span of its source text.

The checker fills in ``ty`` (the static type) on expressions and the Python-level name
(``py``) on names, so the compiler only translates.  :class:`NodeVisitor` is how the checker and
the compiler walk the tree: one ``visit_<Node>`` method per node type, checked when the class is
made.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from jointlang_kernel.errors import Span
from jointlang_kernel.lang.types import Type


@dataclass(eq=False)
class Node:
    span: Span


# ---- expressions -------------------------------------------------------------------------

@dataclass(eq=False)
class Expr(Node):
    pass


@dataclass(eq=False)
class Num(Expr):
    value: int | float
    ty: Type | None = None


@dataclass(eq=False)
class Str(Expr):
    value: str
    ty: Type | None = None


@dataclass(eq=False)
class Name(Expr):
    name: str
    ty: Type | None = None
    py: str | None = None         # Python name chosen by the checker
    scope: str | None = None      # "local" | "global" | "const"


@dataclass(eq=False)
class MatrixLit(Expr):
    rows: list[list[Expr]]
    ty: Type | None = None


@dataclass(eq=False)
class Unary(Expr):
    op: str                        # "-" "+" "!"
    operand: Expr
    ty: Type | None = None


@dataclass(eq=False)
class Cast(Expr):
    type: Type                     # C's (int) x or (double) x
    type_span: Span
    operand: Expr
    ty: Type | None = None


@dataclass(eq=False)
class Binary(Expr):
    op: str                        # + - * / % ^ < <= > >= == != && ||
    left: Expr
    right: Expr
    op_span: Span | None = None
    ty: Type | None = None


@dataclass(eq=False)
class AsNumber(Expr):
    """A matrix where a number is needed, taken as MATLAB takes a 1x1 matrix: the checker puts
    it in, the run time checks the size."""
    operand: Expr
    needed_by: str                 # what needs the number, for the size error: "'len2' (a double)"
    hint: str | None = None        # what to write instead, when the place suggests it
    ty: Type | None = None


@dataclass(eq=False)
class Transpose(Expr):
    operand: Expr
    ty: Type | None = None


@dataclass(eq=False)
class Index(Expr):
    target: Expr
    args: list[Expr]
    ty: Type | None = None


@dataclass(eq=False)
class Call(Expr):
    name: str
    name_span: Span
    args: list[Expr]
    ty: Type | None = None
    kind: str | None = None        # "function" | "builtin" | "printf" | "disp" | "assert"


@dataclass(eq=False)
class Assign(Expr):
    op: str                        # "=" "+=" "-=" "*=" "/=" "%="
    target: Expr                   # Name or Index
    value: Expr
    ty: Type | None = None
    op_ty: Type | None = None      # for "+=" ...: the type of ``target OP value`` (the checker's)


@dataclass(eq=False)
class IncDec(Expr):
    op: str                        # "++" or "--"
    prefix: bool
    target: Expr
    ty: Type | None = None


# ---- statements --------------------------------------------------------------------------

@dataclass(eq=False)
class Stmt(Node):
    pass


@dataclass(eq=False)
class Declarator(Node):
    name: str
    init: Expr | None
    py: str | None = None
    scope: str | None = None


@dataclass(eq=False)
class VarDecl(Stmt):
    type: Type
    type_span: Span
    items: list[Declarator]


@dataclass(eq=False)
class ExprStmt(Stmt):
    expr: Expr


@dataclass(eq=False)
class Block(Stmt):
    body: list[Stmt]


@dataclass(eq=False)
class If(Stmt):
    cond: Expr
    then: Stmt
    orelse: Stmt | None


@dataclass(eq=False)
class While(Stmt):
    cond: Expr
    body: Stmt


@dataclass(eq=False)
class For(Stmt):
    init: Stmt | None              # VarDecl or ExprStmt
    cond: Expr | None
    step: Expr | None
    body: Stmt


@dataclass(eq=False)
class Break(Stmt):
    pass


@dataclass(eq=False)
class Continue(Stmt):
    pass


@dataclass(eq=False)
class Return(Stmt):
    value: Expr | None


@dataclass(eq=False)
class Empty(Stmt):
    pass


@dataclass(eq=False)
class Param(Node):
    type: Type
    name: str
    py: str | None = None


@dataclass(eq=False)
class FuncDef(Node):
    returns: Type
    name: str
    name_span: Span
    params: list[Param]
    body: Block
    locals: list[str] = field(default_factory=list)   # Python local names (filled by the checker)


@dataclass(eq=False)
class Program(Node):
    items: list[Node]              # FuncDef, VarDecl (global) and statements, in source order
    final: Expr | None = None      # a last bare expression without ';' (cells only)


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
