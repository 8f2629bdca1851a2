"""Source text -> syntax tree (nodes.Program): the parser's front door, and is_complete.

The stages, one module each: :mod:`source` prepares the text (comments, MATLAB's bracket
whitespace) and maps offsets to lines; lark's LALR parser over ``grammar.lark`` runs the
:mod:`builder` inside it, so the nodes are made as it parses; a syntax error is explained by
:mod:`syntax_errors`.  The parser is built once per process, its tables cached per user (or
read from an installation's shared cache).
"""

from __future__ import annotations

import functools
import threading

from lark import Lark
from lark.exceptions import UnexpectedEOF, UnexpectedInput, UnexpectedToken

from jointlang_kernel.errors import JointLangSyntaxError, Span
from jointlang_kernel.lang import nodes as N
from jointlang_kernel.lang.builder import Builder, missing_rules
from jointlang_kernel.lang.keywords import MATLAB_WORDS
from jointlang_kernel.lang.lexer import OneRegexLexer
from jointlang_kernel.lang.limits import MAX_SOURCE_CHARS
from jointlang_kernel.lang.source import Positions, prepare
from jointlang_kernel.lang.syntax_errors import explain
from jointlang_kernel.resources import user_cache_dir

_BUILDER = Builder()
_PARSE_LOCK = threading.Lock()


_OPTIONS = dict(parser="lalr", lexer=OneRegexLexer, maybe_placeholders=False, keep_all_tokens=True)


def tables_name() -> str:
    """The file name of the built parser tables.  It covers all that lark checks before it uses
    the file (the grammar, the options, lark's and Python's versions), so that two installs with
    different parsers never overwrite, or read, each other's."""
    import hashlib
    import sys
    from pathlib import Path

    import lark

    grammar = Path(__file__).with_name("grammar.lark").read_text(encoding="utf-8")
    key = "\n".join([grammar, repr(sorted((k, str(v)) for k, v in _OPTIONS.items())), lark.__version__,
                     str(sys.version_info[:2])])
    return f"grammar-{hashlib.sha256(key.encode()).hexdigest()[:16]}.lark"


def _cache_file() -> str | bool:
    """Where lark keeps the built parser tables: the installation's shared read-only copy when an
    image build made one (:mod:`jointlang_kernel.shared_cache`, which refuses a file another user
    could plant), else the per-user cache dir, or no cache at all when that is not writable."""
    from jointlang_kernel.shared_cache import shared_file

    name = tables_name()
    shared = shared_file(name)
    if shared is not None:
        return str(shared)
    base = user_cache_dir()
    return False if base is None else str(base / name)


def write_tables(folder) -> str:
    """Build the parser tables into ``folder`` (an image's shared cache); the file written."""
    from pathlib import Path

    path = Path(folder) / tables_name()
    path.unlink(missing_ok=True)
    Lark.open("grammar.lark", cache=str(path), **dict(_OPTIONS, rel_to=__file__, transformer=_BUILDER))
    if not path.is_file():
        raise OSError(f"lark did not write its tables to {path}")
    return str(path)


@functools.lru_cache(maxsize=1)
def _lark() -> Lark:
    """The LALR parser with the builder inside it (built once per process; tables cached per user).

    Every grammar rule that is not inlined must have a builder method: a rule without one would
    quietly make a lark Tree where a node belongs, so that is refused here, when the parser is made.
    """
    options = dict(_OPTIONS, rel_to=__file__, transformer=_BUILDER)
    try:
        parser = Lark.open("grammar.lark", cache=_cache_file(), **options)
    except OSError:
        parser = Lark.open("grammar.lark", **options)
    missing = missing_rules(_BUILDER, parser.rules)
    if missing:
        raise RuntimeError(f"the builder has no method for the grammar rules {', '.join(missing)}")
    return parser


@functools.lru_cache(maxsize=1)
def _terminal_texts() -> dict[str, str]:
    """Terminal name -> its fixed text ('SEMICOLON' -> ';'), for the syntax-error explainer."""
    return {t.name: t.pattern.value for t in _lark().terminals if t.pattern.type == "str"}


_WARM_UP = """double f(double x) { if (x > 1 && x < 3) return x * 2; else return -x; }
matrix A = [1 -2; 3 4]'; int n = 0; string s = "a";
for (int i = 1; i <= 3; i++) { n += i % 2; while (n > 5) { n--; break; } continue; }
A[1,2] = A' * A ^ -1 + f(2.5) / (n - 1); printf("%d %s", n, s); disp(!A[1,1] || n != 2);
"""


@functools.lru_cache(maxsize=1)
def warm_up() -> None:
    """Build the parser and the lexers of its common states now (lark makes each state's lexer on
    first use, a regex compile each), so that a kernel's first cell does not pay for them."""
    parse(_WARM_UP, "<warm-up>")


def _parse_prepared(text: str, pos: Positions) -> tuple[N.Program, JointLangSyntaxError | None]:
    """Parse prepared text into nodes; also the first reserved word used as a name, if any.

    Raises lark's UnexpectedInput for a syntax error.
    """
    parser = _lark()
    with _PARSE_LOCK:
        _BUILDER.parsing(pos)
        try:
            return parser.parse(text), _BUILDER.first_problem
        finally:
            _BUILDER.parsing(None)


def parse(source: str, filename: str = "<cell>", *, cell: bool = False) -> N.Program:
    """Parse a whole source; raises JointLangSyntaxError with the first problem found."""
    if len(source) > MAX_SOURCE_CHARS:
        raise JointLangSyntaxError(f"the program has {len(source):,} characters, more than the limit of "
                                   f"{MAX_SOURCE_CHARS:,}", hint="a program this long is data: compute it in a "
                                   "loop instead of writing it out", source=None, filename=filename)
    pos = Positions(source)
    prep = prepare(source)
    if prep.oversized is not None:
        offset, what, limit = prep.oversized
        raise JointLangSyntaxError(f"this {what} literal is longer than the limit of {limit:,} characters",
                                   pos.span(offset), hint="write shorter literals, or compute the value in a loop",
                                   source=source, filename=filename)
    if prep.unclosed_comment is not None:
        raise JointLangSyntaxError("comment '/*' is never closed", pos.span(prep.unclosed_comment, prep.unclosed_comment + 2),
                                   hint="end the comment with '*/'", source=source, filename=filename)
    if prep.unclosed_string is not None:
        raise JointLangSyntaxError("string is not closed on this line", pos.span(prep.unclosed_string),
                                   hint="add the closing '\"'; to continue a string on the next line write '\\n' inside it",
                                   source=source, filename=filename)
    try:
        program, first_problem = _parse_prepared(prep.text, pos)
    except UnexpectedInput as exc:
        raise explain(exc, source, prep, pos, filename, _terminal_texts()) from None
    if first_problem is not None:
        raise first_problem.located(None, source, filename)
    if program.final is not None and not cell:
        if isinstance(program.final, N.Name) and program.final.name == "end":
            raise JointLangSyntaxError("'end' does not close a block in JointLang (it is MATLAB's)", program.final.span,
                                       hint=MATLAB_WORDS["end"], source=source, filename=filename)
        end = program.final.span
        raise JointLangSyntaxError("missing ';' at the end of the statement",
                                   Span(end.end_line, end.end_col, end.end_line, end.end_col + 1),
                                   source=source, filename=filename)
    return program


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
        _, first_problem = _parse_prepared(prep.text, Positions(source))
    except UnexpectedInput as exc:
        at_end = isinstance(exc, UnexpectedEOF) or (isinstance(exc, UnexpectedToken) and exc.token.type == "$END")
        if at_end:
            stripped = source.rstrip()
            if stripped.endswith((")", "else", "=", ",", "+", "-", "*", "/", "\\", "&&", "||", "<", ">", "^", "!")):
                return "incomplete", indent
        return "invalid", ""
    # what parse(source, cell=True) would add: a reserved word used as a name
    if first_problem is not None:
        return "invalid", ""
    return "complete", ""
