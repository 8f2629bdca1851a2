"""C semantics: integer arithmetic, conversions, control flow, scopes, functions, main()."""

import pytest
from hypothesis import given, strategies as st

from jointlang_kernel.errors import JointLangCompileError, JointLangSyntaxError
from jointlang_kernel.lang.interpreter import Interpreter
from jointlang_kernel.lang.runtime import idiv, imod


@pytest.mark.parametrize("expr, value", [
    ("7 / 2", "3"), ("-7 / 2", "-3"), ("7 / -2", "-3"), ("-7 / -2", "3"),
    ("7 % 3", "1"), ("-7 % 3", "-1"), ("7 % -3", "1"), ("-7 % -3", "-1"),
    ("7 / 2.0", "3.500000"), ("1 + 0.5", "1.500000"),
])
def test_integer_division_truncates_toward_zero_and_remainder_follows_c(run, expr, value):
    fmt = "%f" if "." in value else "%d"
    assert run(f'printf("{fmt}", {expr});') == value


@given(st.integers(-10**6, 10**6), st.integers(-1000, 1000).filter(lambda b: b != 0))
def test_c_division_identity_holds(a, b):
    q, r = idiv(a, b), imod(a, b)
    assert q * b + r == a
    assert abs(r) < abs(b)
    assert r == 0 or (r > 0) == (a > 0)


def test_assigning_double_to_int_truncates(run):
    assert run('int a = 3.9; int b = -3.9; int c; c = 7.99; printf("%d %d %d", a, b, c);') == "3 -3 7"


def test_int_promotes_to_double_in_mixed_arithmetic(run):
    assert run('double x = 1; x = x / 2; int n = 3; printf("%g %g", x, n * 0.5);') == "0.5 1.5"


def test_compound_assignment_keeps_the_variable_type(run):
    assert run('int n = 7; n /= 2; n *= 3; n -= 1; n += 0.9; printf("%d", n);') == "8"


def test_increment_and_decrement_prefix_and_postfix(run):
    assert run('int i = 5; int a = i++; int b = ++i; int c = i--; printf("%d %d %d %d", a, b, c, i);') == "5 7 7 6"


def test_assignment_is_an_expression(run):
    assert run('int a; int b; a = b = 4; printf("%d %d", a, b);') == "4 4"


def test_comparisons_and_logic_yield_ints(run):
    assert run('int t = 3 > 2; int f = 2 > 3; int n = !5; printf("%d %d %d %d", t, f, n, (1 < 2) + (2 < 3));') == "1 0 0 2"


def test_logical_operators_short_circuit(run):
    src = """
    int calls = 0;
    int bump() { calls++; return 1; }
    if (0 && bump()) {}
    if (1 || bump()) {}
    printf("%d", calls);
    """
    assert run(src) == "0"


def test_while_break_continue(run):
    src = "int i = 0; int s = 0; while (1) { i++; if (i > 10) break; if (i % 2) continue; s += i; } printf(\"%d\", s);"
    assert run(src) == "30"


def test_for_loop_continue_still_runs_the_step(run):
    src = "int s = 0; int i; for (i = 0; i < 10; i++) { if (i % 3 == 0) continue; s += i; } printf(\"%d %d\", s, i);"
    assert run(src) == "27 10"


def test_for_loop_with_declared_counter_and_every_step_form(run):
    src = """
    for (int i = 1; i <= 3; i++) printf("%d", i);
    for (int i = 3; i >= 1; i--) printf("%d", i);
    for (int i = 0; i < 9; i += 4) printf("%d", i);
    for (int i = 0; i < 3; i++) { i = i + 1; printf("%d", i); }
    for (;;) { printf("!"); break; }
    """
    assert run(src) == "123321048" + "13" + "!"


def test_loop_bound_is_reevaluated_like_c(run):
    src = "int n = 3; int k = 0; for (int i = 0; i < n; i++) { if (i == 0) n = 5; k++; } printf(\"%d\", k);"
    assert run(src) == "5"


def test_block_scopes_shadow_and_end(run):
    src = """
    int x = 1;
    void f() {
        printf("%d", x);
        { int x = 2; printf("%d", x); { double x = 3.5; printf("%g", x); } printf("%d", x); }
        printf("%d", x);
    }
    f();
    """
    assert run(src) == "123.521"


def test_globals_are_shared_with_functions(run):
    src = "int count = 0; void tick() { count = count + 1; } tick(); tick(); printf(\"%d\", count);"
    assert run(src) == "2"


def test_functions_can_be_called_before_their_definition_and_recurse(run):
    src = """
    printf("%d %d", fact(5), fib(10));
    int fact(int n) { if (n <= 1) return 1; return n * fact(n - 1); }
    int fib(int n) { if (n < 2) return n; return fib(n - 1) + fib(n - 2); }
    """
    assert run(src) == "120 55"


def test_int_arguments_promote_to_double_parameters(run):
    assert run('double half(double x) { return x / 2; } printf("%g", half(3));') == "1.5"


def test_double_return_value_converts_to_int_return_type(run):
    assert run('int f() { return 2.7; } printf("%d", f());') == "2"


def test_functions_can_return_matrices(run):
    assert run('matrix twice(matrix a) { return 2 * a; } disp(twice([1 2]));').split() == ["2", "4"]


def test_matrix_arguments_are_passed_by_value(run):
    src = """
    void clobber(matrix m) { m[1,1] = 99; }
    matrix A = [1 2; 3 4];
    clobber(A);
    printf("%g", A[1,1]);
    """
    assert run(src) == "1"


def test_matrix_assignment_copies(run):
    src = "matrix A = [1 2]; matrix B = A; B[1] = 5; matrix C = A'; C[1] = 7; printf(\"%g %g %g\", A[1], B[1], C[1]);"
    assert run(src) == "1 5 7"


def test_returned_global_matrix_is_a_copy(run):
    src = "matrix G = [1 2]; matrix get() { return G; } matrix L = get(); L[1] = 9; printf(\"%g\", G[1]);"
    assert run(src) == "1"


def test_main_runs_after_top_level_statements(run):
    src = 'void main() { printf("main "); }\nprintf("top ");'
    assert run(src) == "top main "


def test_globals_declared_later_are_zero_initialised_for_earlier_calls(run):
    src = 'void show() { printf("%d ", later); }\nint later = 5;\nshow();'
    # show is defined before 'later' is declared: C rejects that use
    err = run.error(src)
    assert "before its declaration" in err.message


def test_uninitialised_variables_start_at_zero(run):
    assert run('int i; double d; string s; matrix m; printf("%d %g [%s] %d", i, d, s, rows(m));') == "0 0 [] 0"


def test_string_variables_and_equality(run):
    assert run('string a = "hi"; string b = "hi"; if (a == b) printf("%s!", a);') == "hi!"


def test_remainder_assignment_and_global_increment_inside_a_function(run):
    src = "int g = 1; int bump() { int y = g++; return y + (g = g + 10); } int d = 7; d %= 4; printf(\"%d %d %d\", bump(), g, d);"
    assert run(src) == "13 12 3"


def test_functions_can_update_global_matrix_elements(run):
    assert run("matrix M = [1 2; 3 4]; void setm() { M[1,1] = 9; M[2,2] += 1; } setm(); printf(\"%g %g\", M[1,1], M[2,2]);") == "9 5"


def test_nested_loops_continue_the_inner_loop(run):
    src = "int k = 0; for (int i = 0; i < 3; i++) for (int j = 0; j < 3; j++) { if (j == 1) continue; k += 1; } printf(\"%d\", k);"
    assert run(src) == "6"


def test_one_declaration_can_declare_several_variables(run):
    assert run('double x, y = 2; int a = 1, b, c = a + 2; printf("%g %g %d %d %d", x, y, a, b, c);') == "0 2 1 0 3"


def test_c_void_parameter_list_means_no_parameters(run):
    assert run('int main(void) { printf("%d\\n", twice()); return 0; }\nint twice(void) { return 2 * 3; }') == "6\n"


def test_a_void_parameter_list_takes_no_arguments():
    with pytest.raises(JointLangCompileError) as info:
        Interpreter().check("int f(void) { return 1; }\nint x = f(2);", "t.jc")
    assert info.value.message == "'f' takes 0 arguments, but 1 were given"


def test_numbers_with_leading_zeros_where_c_agrees_are_accepted(run):
    assert run('printf("%d %d %g\\n", 007 + 00, 0, 010.5);') == "7 0 10.5\n"


@pytest.mark.parametrize("literal, hint", [
    ("010", "write 8 for C's value, or 10 without the leading zero"),
    ("0777", "write 511 for C's value, or 777 without the leading zero"),
    ("019", "write 19 without the leading zero"),
])
def test_a_c_octal_number_is_a_clear_error(literal, hint):
    with pytest.raises(JointLangSyntaxError) as info:
        Interpreter().check(f"int x = {literal};", "t.jc")
    assert info.value.hint == hint
    assert (info.value.span.col, info.value.span.end_col) == (9, 9 + len(literal))
