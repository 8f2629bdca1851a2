"""C's casts and (void) parameter lists, each program run by gcc too (installed by .ci/run) and the
outputs compared."""

import subprocess

import pytest

from jointlang_kernel.errors import JointLangCompileError
from jointlang_kernel.lang.interpreter import Interpreter

PROGRAMS = {
    "casts": """int main(void) {
    int n = 7;
    double h = (double) n / 2;
    int k = (int) -2.7;
    printf("%g %d %d %g\\n", h, k, (int) 2.9 * 2, (double) 7 / 2);
    double d = (int) 3.5 + 0.25;
    printf("%g %d %d\\n", d, (int) 1e9 / 3, -(int) 7.9 % 3);
    return 0;
}
""",
    "void_parameters": """int answer(void) {
    return 6 * 7;
}

int main(void) {
    printf("%d %d\\n", answer(), (int) ((double) answer() / 4));
    return 0;
}
""",
}


def gcc_output(tmp_path, name: str, body: str) -> str:
    source = tmp_path / f"{name}.c"
    binary = tmp_path / name
    source.write_text("#include <stdio.h>\n" + body)
    subprocess.run(["gcc", "-std=c99", "-Wall", "-Werror", "-o", str(binary), str(source)], check=True,
                   capture_output=True, text=True, timeout=120)
    return subprocess.run([str(binary)], check=True, capture_output=True, text=True, timeout=60).stdout


@pytest.mark.parametrize("name", sorted(PROGRAMS))
def test_the_program_prints_what_gcc_prints(tmp_path, name):
    out: list[str] = []
    Interpreter(write=out.append).execute(PROGRAMS[name], f"{name}.jc")
    assert "".join(out) == gcc_output(tmp_path, name, PROGRAMS[name])


@pytest.mark.parametrize("source, message", [
    ("int k = (string) 3;", "JointLang has no (string) cast; only (int) and (double)"),
    ('int k = (int) "3";', "cannot cast a string to int; a cast converts a number"),
])
def test_a_cast_jointlang_does_not_have_is_a_clear_error(source, message):
    with pytest.raises(JointLangCompileError) as info:
        Interpreter().check(source, "t.jc")
    assert info.value.message == message
