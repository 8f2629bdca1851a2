"""``%load_ext jointlang_kernel`` in a real IPython kernel (the ``python3`` kernelspec), over
jupyter_client: the magics, one session across cells, JointLang errors instead of Python
tracebacks, figures, exports read back by Octave, the live view's widget, the Python API,
``--out``, and an interrupt that is the e-stop."""

import ast
import shutil
import subprocess

import pytest
from kernels import WIDGET_MIME, displayed, ok, plain, reply_to, run, start, start_running, stream, wait_idle

MOVE = "matrix c = [10];\nPushJointPoly(1, c, 1.0);\nStopTimerAt(1.0);\nStartTimer();"


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("notebook")


@pytest.fixture(scope="module")
def kc(workdir, tmp_path_factory):
    km, kc = start("python3", workdir, tmp_path_factory.mktemp("ipython"))
    ok(kc, "%load_ext jointlang_kernel")
    yield kc
    kc.stop_channels()
    km.shutdown_kernel(now=True)


def test_a_cell_magic_runs_a_jointlang_cell_and_shows_its_output_and_result(kc):
    messages = ok(kc, '%%jointlang\nmatrix A = [1 2; 3 4];\nprintf("rows %d\\n", rows(A));\nA')
    assert stream(messages) == "rows 2\n"
    assert displayed(messages, "text/plain") == ["   1   2\n   3   4"]
    assert "<table" in displayed(messages, "text/html")[0]


def test_the_session_is_kept_across_cells_and_shared_by_both_magics(kc):
    ok(kc, "%%jointlang\nint kept = 41;")
    ok(kc, "%jointlang kept = kept + 1;")
    assert displayed(ok(kc, "%jointlang kept"), "text/plain") == ["42"]
    assert "kept  int" in stream(ok(kc, "%jointlang %whos"))


def test_jointlang_magics_work_inside_the_cell_magic(kc):
    messages = ok(kc, "%%jointlang\n%arm three_link_planar\nint n = 3;\n%arm two_link_planar")
    assert stream(messages) == ("arm 'three_link_planar' loaded: 3 joints (revolute, revolute, revolute), at home\n"
                                "arm 'two_link_planar' loaded: 2 joints (revolute, revolute), at home\n")


def test_an_error_fails_the_cell_with_the_jointlang_error_and_no_python_traceback(kc):
    reply, messages = run(kc, "%%jointlang\nint fine = 1;\n  zqxwv = 2;")
    content = reply["content"]
    assert content["status"] == "error"
    assert content["ename"] == "JointLangCompileError"
    count = content["execution_count"]
    text = plain(content["traceback"])
    # line 1 is the %%jointlang line: the error is on the cell's line 3, column 3
    assert text == (f"In[{count}]:3:3: error: 'zqxwv' is not declared\n"
                    "    3 |   zqxwv = 2;\n"
                    "      |   ^^^^^\n"
                    "hint: declare it first, e.g. 'int zqxwv;'\n"
                    "note: in a notebook, a variable another cell declares exists only once that cell has run: "
                    "if a cell declares 'zqxwv', run it first")
    errors = [m for m in messages if m["msg_type"] == "error"]
    assert len(errors) == 1 and plain(errors[0]["content"]["traceback"]) == text
    assert "Traceback" not in text and ".py" not in text


def test_a_magics_error_points_into_the_cell(kc):
    reply, _ = run(kc, "%%jointlang\nint a = 1;\n%arm nosuch")
    text = plain(reply["content"]["traceback"])
    assert text.startswith(f"In[{reply['content']['execution_count']}]:3:6: error: there is no arm called 'nosuch'")
    assert "      |      ^^^^^^" in text


def test_the_line_magic_counts_columns_in_its_statement(kc):
    reply, _ = run(kc, "%jointlang 1 + nothing_here")
    text = plain(reply["content"]["traceback"])
    assert text.splitlines()[0] == f"In[{reply['content']['execution_count']}]:1:5: error: 'nothing_here' is not declared"


def test_bad_options_of_the_cell_magic_are_a_jointlang_error(kc):
    reply, _ = run(kc, "%%jointlang --outt r\nint x;")
    assert reply["content"]["status"] == "error"
    assert plain(reply["content"]["traceback"]) == ("error: %%jointlang takes only --out NAME, not '--outt r'\n"
                                                    "hint: usage: %%jointlang [--out NAME]")


def test_python_reads_and_sets_variables(kc):
    ok(kc, '%%jointlang\nmatrix M = [1.5 2; 3 4];\ndouble d = 0.25;\nstring s = "text";')
    messages = ok(kc, "import numpy as np, jointlang_kernel as jl\n"
                      "v = jl.variables()\n"
                      "print(type(v['M']).__name__, v['M'].shape, v['M'].tolist(), v['d'], v['s'])")
    assert stream(messages) == "ndarray (2, 2) [[1.5, 2.0], [3.0, 4.0]] 0.25 text\n"
    ok(kc, "jl.set_variable('target', np.array([[30.0, -45.5], [1e-9, 2]]))\n"
           "jl.set_variable('d', 0.125)\n"
           "jl.set_variable('label', 'a \"quoted\"\\nline')\n"
           "jl.set_variable('count', 7)")
    messages = ok(kc, '%%jointlang\nprintf("%g %g %g %g|%s|%d\\n", target[1, 1], target[1, 2], target[2, 1], d, label, count);')
    assert stream(messages) == '30 -45.5 1e-09 0.125|a "quoted"\nline|7\n'
    assert stream(ok(kc, "print(jl.get_variable('target').tolist())")) == "[[30.0, -45.5], [1e-09, 2.0]]\n"


def test_a_bad_value_from_python_is_a_jointlang_error_not_a_traceback(kc):
    for code, message in [("jl.get_variable('absent')", "error: 'absent' is not a JointLang variable"),
                          ("jl.set_variable('x', float('nan'))", "error: nan cannot be given to JointLang"),
                          ("jl.set_variable('x', {})", "error: a dict cannot be a JointLang value")]:
        reply, _ = run(kc, code)
        assert reply["content"]["status"] == "error"
        text = plain(reply["content"]["traceback"])
        assert text.splitlines()[0] == message and "Traceback" not in text


@pytest.mark.slow
@pytest.mark.extension
def test_out_binds_the_recording_to_a_python_variable_and_octave_reads_the_same_run(kc, workdir):
    messages = ok(kc, f"%%jointlang --out rec\n%arm two_link_planar\n{MOVE}\n%export m run.m")
    assert stream(messages).endswith("wrote run.m\n")
    shapes = stream(ok(kc, "print([type(getattr(rec, k)).__name__ for k in ('t', 'pos', 'vel', 'acc', 'hand')], "
                           "rec.t.shape, rec.pos.shape, rec.hand.shape, rec.end_reason, repr(float(rec.pos[-1, 0])))"))
    names, *rest = shapes.rsplit("]", 1)
    assert names == "['ndarray', 'ndarray', 'ndarray', 'ndarray', 'ndarray'"
    last = ast.literal_eval(rest[0].split()[-1])
    assert rest[0].split()[:-1] == ["(11,)", "(11,", "2)", "(11,", "3)", "stopped"]
    assert stream(ok(kc, "print(jl.recording().pos.tolist() == rec.pos.tolist())")) == "True\n"
    if shutil.which("octave-cli") is None:
        pytest.fail("GNU Octave (octave-cli) is needed to read the export back")
    proc = subprocess.run(["octave-cli", "--no-gui", "--norc", "--eval",
                           "source('run.m'); printf('%d %d %.17g\\n', size(pos, 1), size(pos, 2), pos(end, 1));"],
                          cwd=workdir, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    rows, cols, value = proc.stdout.split()
    assert (int(rows), int(cols), float(value)) == (11, 2, float(last))


@pytest.mark.slow
@pytest.mark.extension
def test_plots_and_the_html_export(kc, workdir):
    ok(kc, f"%%jointlang\n{MOVE}")
    figures = displayed(ok(kc, "%jointlang %plot"), "image/png")
    assert figures and all(png.startswith("iVBORw0KGgo") for png in figures)
    assert displayed(ok(kc, f"%%jointlang\n{MOVE}\nPlot();"), "image/png")
    assert stream(ok(kc, "%jointlang %export html replay.html")) == "wrote replay.html\n"
    page = (workdir / "replay.html").read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>") and "two_link_planar" in page


def test_the_live_view_is_the_anywidget_of_the_kernel(kc):
    messages = ok(kc, "%jointlang %view")
    views = displayed(messages, WIDGET_MIME)
    assert len(views) == 1
    opened = [m for m in messages if m["msg_type"] == "comm_open"]
    assert any(m["content"]["comm_id"] == views[0]["model_id"] for m in opened)
    # the panel holds two anywidgets with their JavaScript modules: the controls and the 3D view
    assert [m["content"]["data"]["state"]["_model_name"] for m in opened
            if "_esm" in m["content"]["data"]["state"]] == ["AnyModel", "AnyModel"]


@pytest.mark.slow
@pytest.mark.extension
def test_interrupt_during_a_paced_run_is_the_emergency_stop(tmp_path):
    km, kc = start("python3", tmp_path, tmp_path / "ipython", speed="1")
    try:
        ok(kc, "%load_ext jointlang_kernel")
        ok(kc, "%jointlang %view")
        msg_id = start_running(kc, "%%jointlang\nmatrix c = [10];\nPushJointPoly(1, c, 60.0);\n"
                                   "StopTimerAt(60.0);\nStartTimer();", settle=1.0)
        km.interrupt_kernel()
        reply = reply_to(kc, msg_id)
        assert reply["content"]["ename"] == "EmergencyStop"
        assert "recording up to this moment is kept" in plain(reply["content"]["traceback"])
        assert "Traceback" not in plain(reply["content"]["traceback"])
        wait_idle(kc, msg_id)
        angle = float(displayed(ok(kc, "%jointlang GetJointAngle(1)"), "text/plain")[0])
        assert 0 < angle < 600
        assert stream(ok(kc, "print(jl_ok := 1)")) == "1\n"   # the Python kernel is unharmed
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)
