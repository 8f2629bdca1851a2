"""The Pygments lexer highlights what a student writes, and is reachable by name."""

import tomllib
from importlib import import_module
from pathlib import Path

from pygments.token import Comment, Keyword, Name, Number, Operator, String, Error

from jointlang_kernel.kernel.lexer import BUILTIN_WORDS, KEYWORD_WORDS, TYPE_WORDS, JointLangLexer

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


def test_every_language_keyword_is_highlighted():
    from jointlang_kernel.lang.keywords import CONTROL_KEYWORDS, TYPE_KEYWORDS

    assert set(TYPE_KEYWORDS) == set(TYPE_WORDS)
    assert set(CONTROL_KEYWORDS) == set(KEYWORD_WORDS)


def test_every_standard_builtin_is_highlighted():
    from jointlang_kernel.lang.builtins import STANDARD_BUILTINS

    assert set(STANDARD_BUILTINS) <= set(BUILTIN_WORDS)


def test_entry_point_in_pyproject_names_this_lexer():
    data = tomllib.loads((REPO / "pyproject.toml").read_text())
    target = data["project"]["entry-points"]["pygments.lexers"]["jointlang"]
    module, _, attr = target.partition(":")
    assert getattr(import_module(module), attr) is JointLangLexer
    assert "jointlang" in JointLangLexer.aliases


def test_every_robot_builtin_is_highlighted():
    from jointlang_kernel.session import Session

    assert set(Session().interpreter.builtins) <= set(BUILTIN_WORDS)
