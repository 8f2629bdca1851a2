"""Cells mix magic lines and code; code keeps its line numbers."""

from jointlang_kernel.kernel.cells import code_only, split_cell


def test_magic_lines_and_code_come_out_in_order():
    segs = split_cell("%arm puma560\nint x = 1;\nx = 2;\n%plot")
    assert [(s.kind, s.line) for s in segs] == [("magic", 1), ("code", 2), ("magic", 4)]
    assert segs[1].padded().split("\n")[1] == "int x = 1;"


def test_percent_inside_an_open_expression_or_comment_is_not_a_magic():
    segs = split_cell("int y = (7\n%x);\n/* a comment\n%plot\n*/")
    assert [s.kind for s in segs] == ["code"]


def test_indented_magic_reports_its_column():
    (seg,) = split_cell("   %speed 2")
    assert seg.kind == "magic" and seg.col == 4 and seg.text == "%speed 2"


def test_string_with_brace_does_not_hide_a_later_magic():
    segs = split_cell('printf("{ (");\n%whos')
    assert [s.kind for s in segs] == ["code", "magic"]


def test_code_only_blanks_magic_lines_and_keeps_line_count():
    src = "%arm x\nint a = 1;\n%plot"
    assert code_only(src) == "\nint a = 1;\n"
