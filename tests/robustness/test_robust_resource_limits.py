"""Resource bombs: each gives a clear JointLang error or completes; the process lives on and its
memory returns near where it was.

The bombs run one after another in one child process (bomb_child.py) under an address-space
limit of 4 GB, so a bomb that slips past the language's limits cannot take the machine's memory.
The limits themselves are documented in docs/limits.md.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest
from reliability import record

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
ADDRESS_SPACE = 4 * 1024**3
RSS_SLACK_MB = 60.0

# name -> (program, CPU seconds allowed, expected outcome, text the error or the output must contain)
BOMBS = {
    "huge zeros": ("matrix A = zeros(100000, 100000);", 5, "JointLangRuntimeError", "more than the limit of 10000000"),
    "huge ones then eye": ("matrix A = ones(40000, 40000); matrix B = eye(5000);", 5, "JointLangRuntimeError",
                           "more than the limit"),
    "largest allowed matrix": ("matrix A = ones(3000, 3000); A = A + 1; A[3000, 3000]", 10, "completed", "2"),
    "outer product past the limit": ("matrix a = ones(15000, 1); matrix b = a * a'; rows(b)", 10,
                                     "JointLangRuntimeError", "more than the limit"),
    "matrix doubling in a loop": ("matrix A = [1]; int i; for (i = 0; i < 60; i++) { A = [A, A]; }", 10,
                                  "JointLangRuntimeError", "more than the limit"),
    "vector growth in a loop": ("matrix v; int i; for (i = 1; i <= 20000; i++) { v[i] = i; } cols(v)", 20,
                                "completed", "20000"),
    "element far past the end": ("matrix v = [1 2 3]; v[50000000] = 1;", 5, "JointLangRuntimeError",
                                 "more than the limit"),
    "infinite recursion": ("int down(int n) { return down(n + 1); } down(0)", 10, "JointLangRuntimeError",
                           "too many nested function calls"),
    "recursion within the limit": ("int depth(int n) { if (n == 0) return 0; return 1 + depth(n - 1); } depth(700)",
                                   10, "completed", "700"),
    "deeply nested expression": ("int x = " + "(" * 20000 + "1" + ")" * 20000 + "; x", 10,
                                 ("completed", "JointLangCompileError"), ("1", "nested too deeply")),
    "deeply nested blocks": ("void main() " + "{" * 5000 + "}" * 5000, 10, "JointLangCompileError",
                             "nested too deeply"),
    "10^7-iteration loop": ("int s = 0; int i; for (i = 0; i < 10000000; i++) { s = (s + i) % 1000007; } s", 40,
                            "completed", "2485"),
    "10^7-iteration while loop": ("int n = 0; while (n < 10000000) { n = n + 1; } n", 40, "completed", "10000000"),
    "huge printf output": ('int i; for (i = 0; i < 300000; i++) { printf("line %d of the output\\n", i); }', 20,
                           "completed", "line 299999 of the output"),
    "printf width bomb": ('printf("%1000000000d", 1);', 5, "JointLangCompileError", "width"),
    "printf precision bomb": ('string f = "%.1000000000f"; printf(f, 1.0);', 5, "JointLangRuntimeError",
                              "precision"),
    "enormous string literal": ('string s = "' + "x" * 2_000_000 + '"; printf("%s|", s);', 10, "completed", "xxx|"),
    "string concatenation": ('string s = "ab"; int i; for (i = 0; i < 64; i++) { s = s + s; }', 5,
                             "JointLangCompileError", "cannot be used with a string"),
    "int squaring": ("int x = 3; int i; for (i = 0; i < 64; i++) { x = x * x; }", 10, "JointLangRuntimeError",
                     "does not fit in C's 32-bit int"),
    "printing a 5000-digit int": ('int x = 1; int i; for (i = 0; i < 5000; i++) { x = x * 10; } printf("%d", x);',
                                  10, None, None),
}


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))


@pytest.fixture(scope="module")
def reports():
    bombs = [{"name": n, "source": src, "cpu_seconds": cpu} for n, (src, cpu, _, _) in BOMBS.items()]
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONPATH=str(REPO))
    proc = subprocess.run([sys.executable, str(HERE / "bomb_child.py")], input=json.dumps(bombs), text=True,
                          capture_output=True, timeout=240, env=env, preexec_fn=_limit_memory)
    lines = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    by_name = {r["name"]: r for r in lines if "name" in r}
    alive = any(r.get("alive") for r in lines)
    if by_name:
        baseline = min(r["rss_before"] for r in by_name.values())
        after = max(r["rss_after"] for r in by_name.values())
        record("resource limits", "bombs run", len(by_name))
        record("resource limits", "bombs ending in a clear error or completing",
               sum(r["outcome"].startswith("JointLang") or r["outcome"] == "completed" for r in by_name.values()))
        record("resource limits", "RSS baseline", baseline, "MB")
        record("resource limits", "RSS after all bombs (max)", after, "MB")
        record("resource limits", "RSS after bombs vs baseline", after - baseline, "MB")
        loop = by_name.get("10^7-iteration loop")
        if loop:
            record("resource limits", "10^7-iteration loop", loop["seconds"], "s")
    return {"by_name": by_name, "alive": alive, "returncode": proc.returncode, "stderr": proc.stderr[-3000:]}


def test_the_process_survives_every_bomb(reports):
    assert reports["returncode"] == 0 and reports["alive"], reports["stderr"]
    assert set(reports["by_name"]) == set(BOMBS)


@pytest.mark.parametrize("name", [n for n, spec in BOMBS.items() if spec[2] is not None])
def test_bomb_gives_a_clear_error_or_completes(reports, name):
    source, _, expected, text = BOMBS[name]
    r = reports["by_name"].get(name)
    assert r is not None, reports["stderr"]
    if isinstance(expected, tuple):          # either outcome is fine, each with its own text
        assert r["outcome"] in expected, r
        expected, text = r["outcome"], text[expected.index(r["outcome"])]
    assert r["outcome"] == expected, r
    if expected == "completed":
        shown = r["tail"] if r["printed"] else str(r["value"])
        assert text in shown, r
    else:
        assert text in r["error"], r["error"]
        assert "problem in JointLang itself" not in r["error"]
        assert r["error"].startswith("bomb.jc:"), r["error"]   # located in the program


def test_an_int_growing_to_5000_digits_stops_where_it_leaves_cs_32_bits(reports):
    r = reports["by_name"]["printing a 5000-digit int"]
    assert r["outcome"] == "JointLangRuntimeError", r
    assert "problem in JointLang itself" not in r["error"] and "32-bit int" in r["error"], r["error"]


@pytest.mark.parametrize("name", list(BOMBS))
def test_memory_returns_near_its_baseline_after_the_bomb(reports, name):
    r = reports["by_name"].get(name)
    assert r is not None, reports["stderr"]
    assert r["rss_after"] - r["rss_before"] < RSS_SLACK_MB, r


def test_an_instructor_sets_the_limits_through_the_environment(monkeypatch):
    from jointlang_kernel.errors import JointLangRuntimeError
    from jointlang_kernel.session import Session

    monkeypatch.setenv("JOINTLANG_MAX_ELEMENTS", "1000")
    monkeypatch.setenv("JOINTLANG_MAX_DEPTH", "30")
    session = Session(write=lambda s: None)
    session.execute("matrix A = zeros(10, 100);")
    with pytest.raises(JointLangRuntimeError, match="more than the limit of 1000"):
        session.execute("matrix B = zeros(10, 101);")
    with pytest.raises(JointLangRuntimeError, match="the limit is 30"):
        session.execute("int down(int n) { return down(n + 1); } void main() { down(0); }")


def test_a_bad_limit_in_the_environment_warns_and_keeps_the_default(monkeypatch):
    from jointlang_kernel.lang.limits import Limits
    from jointlang_kernel.session import Session

    warnings = []
    monkeypatch.setenv("JOINTLANG_MAX_ELEMENTS", "lots")
    monkeypatch.setenv("JOINTLANG_MAX_DEPTH", "-3")
    session = Session(write=lambda s: None, warn=warnings.append)
    assert session.interpreter.limits == Limits()
    assert len(warnings) == 2 and "JOINTLANG_MAX_ELEMENTS='lots'" in warnings[0]
