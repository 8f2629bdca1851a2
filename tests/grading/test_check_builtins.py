"""check, checkBetween and checkMatrix, the built-ins of graded check cells, in a real jointlang kernel
(jupyter_client): what a student sees when a check passes, when it fails, and the release's stub."""

from __future__ import annotations

import kernels
import pytest

REPO = kernels.REPO
STUB = '// YOUR CODE HERE\nassert(0, "not done yet: write your code here, in place of this line");'


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    manager, kc = kernels.start("jointlang", REPO, tmp_path_factory.mktemp("ipython"))
    yield kc
    kc.stop_channels()
    manager.shutdown_kernel(now=True)


def run(kc, code: str) -> dict:
    """stdout, stderr and the error text of one cell."""
    _, messages = kernels.run(kc, code)
    errors = [kernels.plain(m["content"]["traceback"]) for m in messages if m["msg_type"] == "error"]
    return {"stdout": kernels.stream(messages, "stdout"), "stderr": kernels.stream(messages, "stderr"),
            "error": errors[-1] if errors else ""}


def test_a_failing_check_says_what_went_wrong(client):
    out = run(client, "%arm two_link_planar\ncheck(\"joint 1 final angle\", GetJointAngle(1), 90, 0.5);")
    assert "joint 1 final angle: got 0.000, expected 90 ± 0.5" in out["error"]
    assert "<cell>" not in out["error"] or ":2:" in out["error"], "the error points at the check's line"
    assert "Traceback" not in out["error"]


def test_a_passing_check_prints_one_line(client):
    out = run(client, 'check("joint 1 final angle", 89.9, 90, 0.5);\n'
                      'checkBetween("ticks of the approach", 42, 11, 199);\n'
                      'checkMatrix("A", [1, 2; 3, 4], [1, 2; 3, 4.01], 0.05);')
    assert out == {"stdout": "✓ joint 1 final angle: 89.900\n✓ ticks of the approach: 42.000\n✓ A: 2x2, within 0.05\n",
                   "stderr": "", "error": ""}


@pytest.mark.parametrize("code, message", [
    ('checkMatrix("A for tf = 3", zeros(0, 0), eye(4), 1e-9);', "A for tf = 3: got a 0x0 matrix, expected 4x4"),
    ('checkMatrix("c1", [0; 0; 30; -6], [0; 0; 30; -20.0/3], 1e-9);',
     "c1: element (4,1) is -6.000, expected -6.66667 ± 1e-09"),
    ('checkBetween("lowest ink, y in cm", 30, 35, 60);', "lowest ink, y in cm: got 30.000, expected between 35 and 60"),
    ('check("x", 1, 1, -1);', "check needs a tolerance of 0 or more, not -1"),
    ('checkBetween("x", 1, 2, 1);', "checkBetween needs low <= high, not 2 and 1"),
    ('checkMatrix("x", [1], [1], -0.5);', "checkMatrix needs a tolerance of 0 or more, not -0.5"),
])
def test_check_errors_read_as_sentences(client, code, message):
    out = run(client, code)
    assert message in out["error"], out["error"]
    assert "Traceback" not in out["error"] and "JointLangRuntimeError" not in out["error"]


def test_a_nan_never_passes(client):
    out = run(client, 'double nan = 1e308 * 10 - 1e308 * 10;\ncheck("x", nan, 1, 1e300);')
    assert "x: got nan, expected 1 ± 1e+300" in out["error"]


def test_the_release_stub_stops_with_not_done_yet(client):
    out = run(client, f"matrix derivative(matrix c)\n{{\n    matrix v;\n    {STUB.replace(chr(10), chr(10) + '    ')}\n"
                      "    return v;\n}\nderivative([1; 2])")
    assert "not done yet: write your code here, in place of this line" in out["error"]
    assert out["stderr"] == ""


def test_help_shows_the_check_docs(client):
    out = run(client, "%help checkMatrix")
    text = out["stdout"] + out["error"]
    assert "void checkMatrix(string what, matrix actual, matrix expected, double tol)" in text
    assert "element furthest from its expected value" in text


def test_the_language_reference_lists_the_check_built_ins():
    from jointlang_kernel.lang.builtins import STANDARD_BUILTINS

    readme = (REPO / "docs" / "language.md").read_text(encoding="utf-8")
    for name in ("check", "checkBetween", "checkMatrix"):
        assert f"| `{STANDARD_BUILTINS[name].signature}` |" in readme
