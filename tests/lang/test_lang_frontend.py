"""The front end's machinery: spans built while lark parses, a builder method for every rule, error order."""

import gc

import pytest

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.lang import parser as P
from jointlang_kernel.lang.builder import Builder, missing_rules
from jointlang_kernel.lang.interpreter import Interpreter
from jointlang_kernel.lang.parser import completeness, parse


def where(span):
    return span.line, span.col, span.end_line, span.end_col


def test_parentheses_belong_to_the_parent_span_not_the_node_span():
    stmt = parse("y = (a + b) * c;\n").items[0]
    assign = stmt.expr
    assert where(stmt.span) == (1, 1, 1, 17)
    assert where(assign.span) == (1, 1, 1, 16)
    assert where(assign.value.span) == (1, 5, 1, 16)        # (a + b) * c, from the '('
    assert where(assign.value.left.span) == (1, 6, 1, 11)   # a + b, without its parentheses


def test_spans_of_calls_matrices_and_declarations():
    call = parse("f((x), [1 (2)\n 3]);").items[0].expr
    assert where(call.span) == (1, 1, 2, 5)
    assert where(call.args[0].span) == (1, 4, 1, 5)
    assert where(call.args[1].span) == (1, 8, 2, 4)
    assert [[where(x.span) for x in row] for row in call.args[1].rows] == [[(1, 9, 1, 10), (1, 12, 1, 13)], [(2, 2, 2, 3)]]
    program = parse("double x, y = (2);")
    decl = program.items[0]
    assert where(program.span) == (1, 1, 1, 19)             # the program takes in the ';'
    assert where(decl.span) == (1, 1, 1, 18)                # the declaration does not
    assert [where(d.span) for d in decl.items] == [(1, 8, 1, 9), (1, 11, 1, 12)]


@pytest.mark.parametrize("src, headline", [
    ("x = int; y = ;", "t.jc:1:14: error: unexpected ';'; expected an expression"),
    ("x = int;", "t.jc:1:5: error: 'int' is a reserved word and cannot be used as a name"),
    ("(a)", "t.jc:1:3: error: missing ';' at the end of the statement"),
    ("int f(int n) {\n  return (n)\n}", "t.jc:2:13: error: missing ';' at the end of the statement"),
])
def test_a_syntax_error_anywhere_comes_before_a_reserved_word_used_as_a_name(src, headline):
    with pytest.raises(JointLangError) as info:
        parse(src, "t.jc")
    assert info.value.headline() == headline


def test_completeness_of_a_reserved_word_used_as_a_name():
    assert completeness("x = int;") == ("invalid", "")
    assert completeness("x = (1 +") == ("incomplete", "")
    assert completeness("int y = 2;") == ("complete", "")


def test_every_grammar_rule_that_makes_a_node_has_a_builder_method():
    rules = P._lark().rules
    assert missing_rules(Builder(), rules) == []

    class WithoutBinop(Builder):
        binop = None

    assert missing_rules(WithoutBinop(), rules) == ["binop"]


def test_the_collector_is_back_on_after_compiling_even_after_an_error():
    assert gc.isenabled()
    Interpreter().check("int x = 1;")
    assert gc.isenabled()
    with pytest.raises(JointLangError):
        Interpreter().check("int x = ;")
    assert gc.isenabled()
    gc.disable()
    try:
        Interpreter().check("int x = 1;")
        assert not gc.isenabled()
    finally:
        gc.enable()


def _grouping(e):
    if type(e).__name__ == "Binary":
        return f"({_grouping(e.left)} {e.op} {_grouping(e.right)})"
    return e.name


@pytest.mark.parametrize("src, grouped", [
    ("a || b && c == d < e + f * g", "(a || (b && (c == (d < (e + (f * g))))))"),
    ("a * b + c * d - e / f % g", "(((a * b) + (c * d)) - ((e / f) % g))"),
    ("a - b - c + d", "(((a - b) - c) + d)"),
    ("a < b == c > d", "((a < b) == (c > d))"),
    ("a && b || c && d", "((a && b) || (c && d))"),
    ("a == b != c", "((a == b) != c)"),
])
def test_binary_operators_group_by_cs_precedence_left_to_right(src, grouped):
    assert _grouping(parse(f"x = {src};").items[0].expr.value) == grouped


def test_an_operator_chain_spans_from_its_first_operand_to_its_last():
    e = parse("x = a + b * c;").items[0].expr.value
    assert where(e.span) == (1, 5, 1, 14)
    assert where(e.right.span) == (1, 9, 1, 14)
    assert where(e.op_span) == (1, 7, 1, 8)
