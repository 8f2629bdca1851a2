"""The Pygments lexer highlights what a student writes, and is reachable by name."""

import tomllib
from importlib import import_module
from pathlib import Path

from pygments.token import Comment, Keyword, Name, Number, Operator, String, Error

from jointlang_kernel.kernel.lexer import KEYWORD_WORDS, TYPE_WORDS, JointLangLexer, builtin_words, constant_words

REPO = Path(__file__).resolve().parents[2]


def tokens(source):
    return [(t, v) for t, v in JointLangLexer().get_tokens(source) if v.strip()]


def kind_of(source, text):
    return next(t for t, v in tokens(source) if v == text)


def test_types_keywords_numbers_strings_comments_get_their_token_kinds():
    src = 'int n = 3; double x = 1.5e-3; matrix A = [1 2; 3 4]; // note\nif (n > 2) { printf("%d\\n", n); } /* end */'
    assert kind_of(src, "int") is Keyword.Type
    assert kind_of(src, "matrix") is Keyword.Type
    assert kind_of(src, "if") is Keyword
    assert kind_of(src, "3") is Number.Integer
    assert kind_of(src, "1.5e-3") is Number.Float
    assert kind_of(src, "// note") is Comment.Single
    assert kind_of(src, "%d") is String.Interpol
    assert kind_of(src, "printf") is Name.Builtin
    assert any(t is Comment.Multiline for t, _ in tokens(src))


def test_magic_line_is_highlighted_but_modulo_is_an_operator():
    assert kind_of("%arm puma560\nint x = 7 % 3;", "%arm") is Keyword.Pseudo
    assert kind_of("int x = 7 % 3;", "%") is Operator


def test_transpose_quote_is_an_operator_not_a_string():
    assert kind_of("matrix B = A';", "'") is Operator


def test_user_function_call_is_a_function_name():
    assert kind_of("double y = square(2.0);", "square") is Name.Function


def test_no_error_tokens_on_a_typical_program():
    src = 'matrix c = [0; 0; 30; -20];\nvoid main() {\n  PushJointPoly(1, c, 3.0);\n  StartTimer();\n}\n'
    assert not [v for t, v in JointLangLexer().get_tokens(src) if t is Error]


def _completions(word, session=None):
    from jointlang_kernel.kernel.completion import complete

    return complete(word, len(word), session)[0]


def test_every_language_keyword_is_highlighted_completed_and_explained():
    """lang/keywords.py declares each keyword with its help line; the lexer, completion and
    Shift-Tab take them from there, and highlight no other word as a keyword."""
    from jointlang_kernel.kernel.inspection import describe
    from jointlang_kernel.kernel.magics import MAGICS
    from jointlang_kernel.lang.keywords import C_ONLY_WORDS, KEYWORD_DOCS, KEYWORDS, TYPE_KEYWORDS

    for word in KEYWORDS:
        assert tokens(word) == [(Keyword.Type if word in TYPE_KEYWORDS else Keyword, word)]
        assert (word, "keyword") in _completions(word)
        assert describe(word, None, MAGICS) == KEYWORD_DOCS[word]
    assert (set(TYPE_WORDS), set(KEYWORD_WORDS)) == (TYPE_KEYWORDS, KEYWORDS - TYPE_KEYWORDS)
    for word in set(C_ONLY_WORDS) - KEYWORDS:
        assert tokens(word) == [(Name, word)] and (word, "keyword") not in _completions(word)


def test_every_standard_builtin_and_constant_is_highlighted_and_completed():
    from jointlang_kernel.lang.builtins import CONSTANTS, STANDARD_BUILTINS

    for name in STANDARD_BUILTINS:
        assert tokens(name) == [(Name.Builtin, name)]
        assert (name, "function") in _completions(name)
    for name in CONSTANTS:
        assert tokens(name) == [(Keyword.Constant, name)]
        assert (name, "constant") in _completions(name)
    assert set(constant_words()) == set(CONSTANTS)


def test_entry_point_in_pyproject_names_this_lexer():
    data = tomllib.loads((REPO / "pyproject.toml").read_text())
    target = data["project"]["entry-points"]["pygments.lexers"]["jointlang"]
    module, _, attr = target.partition(":")
    assert getattr(import_module(module), attr) is JointLangLexer
    assert "jointlang" in JointLangLexer.aliases


def test_every_robot_builtin_is_highlighted_and_completed_and_no_other_word():
    """A built-in is one declaration: the lexer's list is exactly what a session can call."""
    from jointlang_kernel.session import Session

    session = Session(write=lambda text: None)
    builtins = set(session.interpreter.builtins)
    assert set(builtin_words()) == builtins
    for name in builtins:
        assert tokens(name) == [(Name.Builtin, name)]
        assert (name, "function") in _completions(name, session)
