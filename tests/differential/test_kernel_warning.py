"""Warnings reach a notebook through the real kernel: on the stderr stream, starting with
``warning: ``, with LINE:COL and the caret, while the cell goes on and succeeds."""

from __future__ import annotations

import kernels


def _run_cell(kc, code: str) -> tuple[dict, dict]:
    reply, messages = kernels.run(kc, code, timeout=120)
    return reply, {"stdout": kernels.stream(messages, "stdout"), "stderr": kernels.stream(messages, "stderr")}


def test_the_kernel_shows_run_time_and_compile_time_warnings_on_stderr_and_the_cells_succeed(tmp_path):
    km, kc = kernels.start("jointlang", tmp_path, tmp_path)
    try:
        reply, streams = _run_cell(kc, 'matrix C = [1 1; 1 1 + 2^-52];\nmatrix x = inv(C);\n'
                                       'printf("after %d\\n", rows(x));')
        warned, warned_streams = _run_cell(kc, 'int k = 1;\nif (k = 2) printf("k is %d\\n", k);')
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)
    assert reply["content"]["status"] == "ok", reply["content"]
    assert streams["stdout"] == "after 2\n"
    lines = streams["stderr"].splitlines()
    assert lines[0].endswith(
        ":2:12: warning: the 2x2 matrix is close to singular or badly scaled, so the result "
        "may be inaccurate (RCOND = 5.551115e-17)"), streams["stderr"]
    assert lines[1].endswith("| matrix x = inv(C);") and lines[2].endswith("|            ^^^^^^"), streams["stderr"]

    assert warned["content"]["status"] == "ok", warned["content"]
    assert warned_streams["stdout"] == "k is 2\n"
    lines = warned_streams["stderr"].splitlines()
    assert lines[0].endswith(
        ":2:7: warning: the condition of 'if' assigns to 'k' ('=') instead of comparing"), warned_streams["stderr"]
    assert lines[1].endswith("| if (k = 2) printf(\"k is %d\\n\", k);") and lines[2].endswith("|       ^")
