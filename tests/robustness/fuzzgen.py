"""A hypothesis strategy for well-typed JointLang programs, each with its Python translation.

``programs(matrices=False)`` draws a :class:`Program`: JointLang source built from the grammar's
constructs (global and local declarations, int/double arithmetic with C integer semantics,
comparisons and short-circuit logic, if/else, bounded while and for loops with break and
continue, functions with int/double parameters, printf) and the same program written in Python
by this module, independently of the interpreter.  Every loop is bounded by construction (loop
counters and loop bounds are read-only in the body; bounds are small literals), so a program
always terminates.  With ``matrices=True`` matrix statements are mixed in as well; those programs
have no Python translation (``python is None``) and are for the fuzz tests only.

The Python reference semantics (C's, as the language documents them):
int / int truncates toward zero, % has the sign of the dividend, '^' is C's pow (a double),
storing a double in an int truncates (a non-finite one is an error), '/' and '%' by zero are
errors, && and || short-circuit and give 0 or 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from hypothesis import strategies as st

INT, DOUBLE, MATRIX = "int", "double", "matrix"

INT_LITERALS = ["0", "1", "2", "3", "5", "7", "10", "12", "100", "255", "1000", "65536", "2147483647"]
DOUBLE_LITERALS = ["0.0", "0.5", "1.5", "2.25", "3.0", "0.1", "10.0", "2.5e3", "1.0e-3", "7.75", "1.0e300", "1.0e308"]


class RefError(Exception):
    """The reference program stopped with a run-time error (the interpreter must too)."""


def _to_int(x):
    if isinstance(x, int):
        return x
    if not math.isfinite(x):
        raise RefError("non-finite to int")
    return int(x)


def _cdiv(a, b):
    if b == 0:
        raise RefError("int division by zero")
    q = abs(a) // abs(b)
    return q if (a < 0) == (b < 0) else -q


def _cmod(a, b):
    if b == 0:
        raise RefError("int remainder by zero")
    r = abs(a) % abs(b)
    return -r if a < 0 else r


def _fdiv(a, b):
    if b == 0:
        raise RefError("division by zero")
    return float(a) / float(b)


def _cpow(a, b):
    try:
        return math.pow(float(a), float(b))
    except (ValueError, OverflowError) as exc:
        raise RefError(str(exc)) from None


def _math1(f):
    def g(x):
        try:
            return float(f(float(x)))
        except (ValueError, OverflowError) as exc:
            raise RefError(str(exc)) from None
    return g


def _c_rounding(f):
    """C's floor/ceil: a whole number, and a NaN or an infinity stays what it is."""
    def g(x):
        x = float(x)
        return float(f(x)) if math.isfinite(x) else x
    return g


def _csqrt(x):
    if float(x) < 0:
        raise RefError("sqrt of a negative number")
    return math.sqrt(float(x))


def _cfmod(x, y):
    if float(y) == 0:
        raise RefError("fmod by zero")
    try:
        return math.fmod(float(x), float(y))
    except ValueError as exc:
        raise RefError(str(exc)) from None


def _cexp(x):
    try:
        return math.exp(float(x))
    except OverflowError as exc:
        raise RefError(str(exc)) from None


REFERENCE_HELPERS = {
    "to_int": _to_int, "cdiv": _cdiv, "cmod": _cmod, "fdiv": _fdiv, "cpow": _cpow, "csqrt": _csqrt,
    "cfmod": _cfmod, "cexp": _cexp, "cfloor": _c_rounding(math.floor), "cceil": _c_rounding(math.ceil),
    "csin": _math1(math.sin), "ccos": _math1(math.cos), "cabs": _math1(abs), "math": math,
}

# JointLang built-in -> (arity, reference helper)
SCALAR_BUILTINS = {"sqrt": (1, "csqrt"), "abs": (1, "cabs"), "floor": (1, "cfloor"), "ceil": (1, "cceil"),
                   "sin": (1, "csin"), "cos": (1, "ccos"), "exp": (1, "cexp"), "fmod": (2, "cfmod")}


@dataclass
class Program:
    source: str
    python: str | None              # Python translation (scalar programs only)
    features: frozenset[str] = frozenset()

    def reference_output(self) -> tuple[str, bool]:
        """What the Python translation prints, and whether it stopped with a run-time error."""
        out: list[str] = []
        env = dict(REFERENCE_HELPERS)
        env["out"] = out
        try:
            exec(compile(self.python, "<reference>", "exec"), env)
            env["jl_main"]()
        except (RefError, OverflowError, ZeroDivisionError):
            return "".join(out), True
        return "".join(out), False


@dataclass
class _Func:
    name: str
    returns: str
    params: list[tuple[str, str]]


@dataclass
class _Scope:
    vars: dict[str, str] = field(default_factory=dict)      # name -> type
    readonly: set[str] = field(default_factory=set)


class _Gen:
    """Draws one program, writing JointLang and Python side by side."""

    def __init__(self, draw, matrices: bool) -> None:
        self.draw = draw
        self.matrices = matrices
        self.jl: list[str] = []
        self.py: list[str] = []
        self.counter = 0
        self.funcs: list[_Func] = []
        self.globals: dict[str, str] = {}
        self.features: set[str] = set()
        self.scopes: list[_Scope] = []
        self.loops: list[str | None] = []    # per enclosing loop: the Python step for 'continue' (or None)
        self.in_function: _Func | None = None

    # ---- helpers ---------------------------------------------------------------------------
    def fresh(self, prefix: str) -> str:
        self.counter += 1
        return f"{prefix}{self.counter}"

    def visible(self) -> dict[str, str]:
        out = dict(self.globals)
        for s in self.scopes:
            out.update(s.vars)
        return out

    def readonly(self) -> set[str]:
        out: set[str] = set()
        for s in self.scopes:
            out |= s.readonly
        return out

    def emit(self, depth: int, jl: str, py: str | None) -> None:
        self.jl.append("    " * depth + jl)
        if py is not None:
            for line in py.split("\n"):
                self.py.append("    " * depth + line)

    def choice(self, seq):
        return self.draw(st.sampled_from(list(seq)))

    def coin(self, p: float = 0.5) -> bool:
        return self.draw(st.floats(0, 1)) < p

    # ---- expressions -------------------------------------------------------------------------
    def expr(self, want: str | None, depth: int) -> tuple[str, str, str]:
        """(jointlang, python, type); want None = int or double."""
        if want is None:
            want = self.choice([INT, DOUBLE])
        if depth <= 0 or self.coin(0.3):
            return self.leaf(want)
        kinds = ["arith", "arith", "neg", "call"]
        if want == INT:
            kinds += ["mod", "cmp", "logic", "not", "intdiv"]
        else:
            kinds += ["div", "pow", "builtin"]
        kind = self.choice(kinds)
        if kind == "arith":
            op = self.choice("+-*")
            if want == INT:
                a, b = self.expr(INT, depth - 1), self.expr(INT, depth - 1)
            else:
                a = self.expr(None, depth - 1)
                b = self.expr(DOUBLE if a[2] == INT else None, depth - 1)
                if self.coin():
                    a, b = b, a
            return f"({a[0]} {op} {b[0]})", f"({a[1]} {op} {b[1]})", want
        if kind == "neg":
            a = self.expr(want, depth - 1)
            return f"(-{a[0]})", f"(-{a[1]})", want
        if kind == "intdiv":
            a, b = self.expr(INT, depth - 1), self.expr(INT, depth - 1)
            self.features.add("intdiv")
            return f"({a[0]} / {b[0]})", f"cdiv({a[1]}, {b[1]})", INT
        if kind == "mod":
            a, b = self.expr(INT, depth - 1), self.expr(INT, depth - 1)
            self.features.add("mod")
            return f"({a[0]} % {b[0]})", f"cmod({a[1]}, {b[1]})", INT
        if kind == "div":
            a = self.expr(None, depth - 1)
            b = self.expr(DOUBLE if a[2] == INT else None, depth - 1)
            return f"({a[0]} / {b[0]})", f"fdiv({a[1]}, {b[1]})", DOUBLE
        if kind == "pow":
            a, b = self.expr(None, depth - 1), self.expr(None, depth - 1)
            return f"({a[0]} ^ {b[0]})", f"cpow({a[1]}, {b[1]})", DOUBLE
        if kind == "cmp":
            a, b = self.expr(None, depth - 1), self.expr(None, depth - 1)
            op = self.choice(["<", "<=", ">", ">=", "==", "!="])
            return f"({a[0]} {op} {b[0]})", f"(1 if ({a[1]} {op} {b[1]}) else 0)", INT
        if kind == "logic":
            a, b = self.expr(None, depth - 1), self.expr(None, depth - 1)
            op = self.choice(["&&", "||"])
            pyop = "and" if op == "&&" else "or"
            self.features.add("logic")
            return f"({a[0]} {op} {b[0]})", f"(1 if (({a[1]}) != 0 {pyop} ({b[1]}) != 0) else 0)", INT
        if kind == "not":
            a = self.expr(None, depth - 1)
            return f"(!{a[0]})", f"(1 if ({a[1]}) == 0 else 0)", INT
        if kind == "builtin":
            name = self.choice(sorted(SCALAR_BUILTINS))
            arity, helper = SCALAR_BUILTINS[name]
            args = [self.expr(None, depth - 1) for _ in range(arity)]
            self.features.add("builtin")
            return (f"{name}({', '.join(a[0] for a in args)})", f"{helper}({', '.join(a[1] for a in args)})", DOUBLE)
        # a call of a function defined earlier, returning the wanted type (or a leaf if there is none)
        funcs = [f for f in self.funcs if f.returns == want and f is not self.in_function]
        if not funcs:
            return self.leaf(want)
        f = self.choice(funcs)
        jl_args, py_args = [], []
        for ptype, _ in f.params:
            a = self.expr(None, depth - 1)
            jl_args.append(a[0])
            py_args.append(self.convert(a[1], a[2], ptype))
        self.features.add("call")
        return f"{f.name}({', '.join(jl_args)})", f"{f.name}({', '.join(py_args)})", want

    def leaf(self, want: str) -> tuple[str, str, str]:
        names = [n for n, t in self.visible().items() if t == want]
        if names and self.coin(0.6):
            n = self.choice(sorted(names))
            return n, n, want
        if want == INT:
            v = self.choice(INT_LITERALS)
            return v, v, INT
        if self.coin(0.1):
            return "pi", "math.pi", DOUBLE
        v = self.choice(DOUBLE_LITERALS)
        return v, v, DOUBLE

    @staticmethod
    def convert(py: str, have: str, want: str) -> str:
        if want == INT and have == DOUBLE:
            return f"to_int({py})"
        if want == DOUBLE and have == INT:
            return f"float({py})"
        return py

    # ---- statements --------------------------------------------------------------------------
    def block(self, depth: int, nest: int, count: int | None = None) -> None:
        self.scopes.append(_Scope())
        n = count if count is not None else self.draw(st.integers(1, 4))
        for _ in range(n):
            self.stmt(depth, nest)
        self.scopes.pop()

    def assignable(self) -> list[tuple[str, str]]:
        ro = self.readonly()
        return sorted((n, t) for n, t in self.visible().items() if n not in ro and t in (INT, DOUBLE))

    def stmt(self, depth: int, nest: int) -> None:
        kinds = ["decl", "assign", "assign", "print", "compound", "incdec"]
        if nest > 0:
            kinds += ["if", "while", "for", "for_range"]
        if self.loops:
            kinds += ["break", "continue"]
        if self.matrices:
            kinds += ["matrix"] * 3
        kind = self.choice(kinds)
        getattr(self, "s_" + kind)(depth, nest)

    def s_decl(self, depth, nest):
        t = self.choice([INT, DOUBLE])
        name = self.fresh("v")
        e = self.expr(None, 2)
        self.emit(depth, f"{t} {name} = {e[0]};", f"{name} = {self.convert(e[1], e[2], t)}")
        self.scopes[-1].vars[name] = t

    def s_assign(self, depth, nest):
        targets = self.assignable()
        if not targets:
            return self.s_decl(depth, nest)
        name, t = self.choice(targets)
        e = self.expr(None, 3)
        self.emit(depth, f"{name} = {e[0]};", f"{name} = {self.convert(e[1], e[2], t)}")

    def s_compound(self, depth, nest):
        targets = self.assignable()
        if not targets:
            return self.s_decl(depth, nest)
        name, t = self.choice(targets)
        ops = ["+=", "-=", "*=", "/="] + (["%="] if t == INT else [])
        op = self.choice(ops)
        e = self.expr(INT if op == "%=" else None, 2)
        both_int = t == INT and e[2] == INT
        if op == "/=":
            value = f"cdiv({name}, {e[1]})" if both_int else f"fdiv({name}, {e[1]})"
        elif op == "%=":
            value = f"cmod({name}, {e[1]})"
        else:
            value = f"({name} {op[0]} {e[1]})"
        have = INT if both_int else DOUBLE
        self.features.add("compound")
        self.emit(depth, f"{name} {op} {e[0]};", f"{name} = {self.convert(value, have, t)}")

    def s_incdec(self, depth, nest):
        targets = self.assignable()
        if not targets:
            return self.s_decl(depth, nest)
        name, t = self.choice(targets)
        op = self.choice(["++", "--"])
        jl = self.choice([f"{name}{op};", f"{op}{name};"])
        self.emit(depth, jl, f"{name} = {name} {op[0]} 1")

    def s_print(self, depth, nest):
        e = self.expr(None, 3)
        if e[2] == INT:
            fmt = self.choice(["%d", "%i", "%5d", "%-3d|"])
            conv = e[1]
        else:
            fmt = self.choice(["%.17g", "%f", "%.3e", "%g"])
            conv = f"float({e[1]})"
        self.emit(depth, f'printf("{fmt}\\n", {e[0]});', f'out.append("{fmt}\\n" % ({conv},))')

    def s_if(self, depth, nest):
        c = self.expr(None, 3)
        self.emit(depth, f"if ({c[0]}) {{", f"if ({c[1]}) != 0:\n    pass")
        self.block(depth + 1, nest - 1)
        if self.coin():
            self.emit(depth, "} else {", "else:\n    pass")
            self.block(depth + 1, nest - 1)
        self.emit(depth, "}", None)
        self.features.add("if")

    def s_while(self, depth, nest):
        w = self.fresh("w")
        bound = self.choice(["0", "1", "2", "3", "5"])
        self.emit(depth, f"int {w} = 0;", f"{w} = 0")
        self.scopes[-1].vars[w] = INT
        self.scopes[-1].readonly.add(w)
        self.emit(depth, f"while ({w} < {bound}) {{", f"while {w} < {bound}:")
        self.emit(depth + 1, f"{w}++;", f"{w} = {w} + 1")
        self.loops.append(None)
        self.block(depth + 1, nest - 1)
        self.loops.pop()
        self.emit(depth, "}", None)
        self.features.add("while")

    def s_for(self, depth, nest):
        """A general for loop with a counter declared before it (kept after the loop, as in C)."""
        c = self.fresh("c")
        start = self.choice(["0", "1", "2"])
        bound = self.choice(["0", "1", "3", "4"])
        step = self.choice(["1", "2"])
        self.emit(depth, f"int {c};", f"{c} = 0")
        self.scopes[-1].vars[c] = INT
        self.scopes[-1].readonly.add(c)
        jl_step = f"{c}++" if step == "1" and self.coin() else f"{c} += {step}"
        self.emit(depth, f"for ({c} = {start}; {c} < {bound}; {jl_step}) {{",
                  f"{c} = {start}\nwhile {c} < {bound}:")
        py_step = f"{c} = {c} + {step}"
        self.loops.append(py_step)
        self.block(depth + 1, nest - 1)
        self.loops.pop()
        self.emit(depth + 1, "", py_step)
        self.emit(depth, "}", None)
        self.features.add("for")

    def s_for_range(self, depth, nest):
        """``for (int i = a; i < n; i++)``: the shape the compiler turns into a Python range."""
        c = self.fresh("i")
        n = self.fresh("n")
        op, start, step = self.choice([("<", "0", "++"), ("<=", "1", "++"), (">", "4", "--"), (">=", "3", "--")])
        limit = self.choice(["0", "2", "4"])
        self.emit(depth, f"int {n} = {limit};", f"{n} = {limit}")
        self.scopes[-1].vars[n] = INT
        self.scopes[-1].readonly.add(n)
        self.emit(depth, f"for (int {c} = {start}; {c} {op} {n}; {c}{step}) {{",
                  f"{c} = {start}\nwhile {c} {op} {n}:")
        py_step = f"{c} = {c} {step[0]} 1"
        self.scopes.append(_Scope({c: INT}, {c}))
        self.loops.append(py_step)
        self.block(depth + 1, nest - 1)
        if self.coin(0.3):
            # the bound changes inside the body: C re-evaluates the condition every time
            v = self.choice(["0", "1", "3"])
            self.emit(depth + 1, f"{n} = {v};", f"{n} = {v}")
        self.loops.pop()
        self.scopes.pop()
        self.emit(depth + 1, "", py_step)
        self.emit(depth, "}", None)
        self.features.add("for")

    def s_break(self, depth, nest):
        c = self.expr(INT, 2)
        self.emit(depth, f"if ({c[0]}) break;", f"if ({c[1]}) != 0:\n    break")
        self.features.add("break")

    def s_continue(self, depth, nest):
        c = self.expr(INT, 2)
        step = self.loops[-1]
        py = f"if ({c[1]}) != 0:\n" + (f"    {step}\n" if step else "") + "    continue"
        self.emit(depth, f"if ({c[0]}) continue;", py)
        self.features.add("continue")

    # ---- matrices (fuzz only: no Python translation) -------------------------------------------
    def mat_expr(self, depth: int) -> str:
        mats = [n for n, t in self.visible().items() if t == MATRIX]
        options = ["lit", "zeros", "eye"] + (["var", "var", "mul", "add", "transpose", "inv", "scale", "solve"] if mats else [])
        kind = self.choice(options)
        num = lambda: self.expr(None, 1)[0]  # noqa: E731
        if kind == "lit" or depth <= 0 and kind not in ("var",):
            r, c = self.draw(st.integers(1, 3)), self.draw(st.integers(1, 3))
            sep = self.choice([", ", " "])
            rows = ["%s" % sep.join(num() if sep == ", " else f"({num()})" for _ in range(c)) for _ in range(r)]
            return "[" + "; ".join(rows) + "]"
        if kind == "zeros":
            return f"{self.choice(['zeros', 'ones'])}({self.choice('0123')}, {self.choice('123')})"
        if kind == "eye":
            return f"eye({self.choice('123')})"
        m = self.choice(sorted(mats))
        if kind == "var":
            return m
        if kind == "mul":
            return f"({m} * {self.mat_expr(depth - 1)})"
        if kind == "add":
            return f"({m} {self.choice('+-')} {self.mat_expr(depth - 1)})"
        if kind == "transpose":
            return f"{m}'"
        if kind == "inv":
            return f"inv({m})"
        if kind == "scale":
            return f"({num()} * {m})"
        return f"({m}^-1 * {self.mat_expr(depth - 1)})"

    def s_matrix(self, depth, nest):
        self.features.add("matrix")
        mats = sorted(n for n, t in self.visible().items() if t == MATRIX)
        kind = self.choice(["decl", "decl"] + (["assign", "elem", "disp", "print", "grow", "size"] if mats else []))
        if kind == "decl":
            name = self.fresh("m")
            self.emit(depth, f"matrix {name} = {self.mat_expr(2)};", "pass")
            self.scopes[-1].vars[name] = MATRIX
            return
        m = self.choice(mats)
        idx = lambda: self.choice(["1", "2", "3"])  # noqa: E731
        if kind == "assign":
            line = f"{m} = {self.mat_expr(2)};"
        elif kind == "elem":
            line = f"{m}[{idx()}, {idx()}] = {self.expr(None, 1)[0]};"
        elif kind == "grow":
            line = f"{m}[{self.choice(['1', '4', '9'])}] = {self.expr(None, 1)[0]};"
        elif kind == "disp":
            line = f"disp({m});"
        elif kind == "size":
            line = f'printf("%d %d\\n", rows({m}), cols({m}));'
        else:
            line = f'printf("%g\\n", {m}[{idx()}, {idx()}]);'
        self.emit(depth, line, "pass")

    # ---- functions and the whole program ---------------------------------------------------------
    def function(self) -> None:
        name = self.fresh("f")
        returns = self.choice([INT, DOUBLE])
        params = [(self.choice([INT, DOUBLE]), self.fresh("p")) for _ in range(self.draw(st.integers(0, 3)))]
        f = _Func(name, returns, params)
        self.in_function = f
        self.emit(0, f"{returns} {name}({', '.join(f'{t} {p}' for t, p in params)}) {{", None)
        self.py.append(f"def {name}({', '.join(p for _, p in params)}):")
        self.py.append("    global " + ", ".join(["_unused_", *self.globals]))
        self.scopes.append(_Scope({p: t for t, p in params}))
        self.block(1, 1, self.draw(st.integers(0, 3)))
        r = self.expr(None, 2)
        self.emit(1, f"return {r[0]};", f"return {self.convert(r[1], r[2], returns)}")
        self.scopes.pop()
        self.emit(0, "}", None)
        self.in_function = None
        self.funcs.append(f)
        self.features.add("function")

    def program(self) -> Program:
        for _ in range(self.draw(st.integers(0, 2))):
            t = self.choice([INT, DOUBLE])
            name = self.fresh("g")
            lit = self.choice(INT_LITERALS if t == INT else DOUBLE_LITERALS)
            self.jl.append(f"{t} {name} = {lit};")
            self.py.append(f"{name} = {lit}")
            self.globals[name] = t
        for _ in range(self.draw(st.integers(0, 2))):
            self.function()
        self.jl.append("void main() {")
        self.py.append("def jl_main():")
        self.py.append("    global " + ", ".join(["_unused_", *self.globals]))
        self.scopes.append(_Scope())
        self.block(1, 2, self.draw(st.integers(1, 6)))
        self.scopes.pop()
        self.jl.append("}")
        python = None if self.matrices else "\n".join(self.py) + "\n"
        return Program("\n".join(self.jl) + "\n", python, frozenset(self.features))


@st.composite
def programs(draw, matrices: bool = False) -> Program:
    return _Gen(draw, matrices).program()
