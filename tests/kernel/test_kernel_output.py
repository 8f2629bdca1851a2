"""Output throttling keeps a runaway cell from flooding the browser."""

from jointlang_kernel.kernel.output import ThrottledWriter


def make(**kwargs):
    out, notes = [], []
    return ThrottledWriter(out.append, notice_sink=notes.append, **kwargs), out, notes


def test_output_under_the_budget_passes_through_unchanged():
    w, out, notes = make(max_lines=10)
    for i in range(5):
        w(f"{i}\n")
    w.finish()
    assert "".join(out) == "0\n1\n2\n3\n4\n" and not notes


def test_a_hundred_thousand_lines_are_cut_to_head_tail_and_one_notice():
    w, out, notes = make(max_lines=100, tail_lines=3)
    for i in range(100_000):
        w(f"line {i}\n")
    w.finish()
    text = "".join(out)
    lines = text.splitlines()
    assert lines[:2] == ["line 0", "line 1"] and lines[99] == "line 99"
    assert lines[-3:] == ["line 99997", "line 99998", "line 99999"]
    assert len(lines) == 103
    assert len(notes) == 1 and "99897 lines not shown" in notes[0]


def test_character_budget_cuts_one_huge_line():
    w, out, notes = make(max_chars=1000)
    w("x" * 5000)
    w.finish()
    assert out[0] == "x" * 1000
    assert "".join(out[1:]) == "x" * 2000    # only the end of an endless line is kept


def test_budget_resets_for_the_next_cell():
    w, out, _ = make(max_lines=2, tail_lines=0)
    for i in range(10):
        w(f"{i}\n")
    w.finish()
    out.clear()
    w("again\n")
    w.finish()
    assert out == ["again\n"]


def test_write_spanning_the_limit_forwards_whole_lines_up_to_it():
    w, out, notes = make(max_lines=3, tail_lines=0)
    w("a\nb\nc\nd\ne\n")
    w.finish()
    assert out[0] == "a\nb\nc\n"
    assert "2 lines not shown" in notes[0]
