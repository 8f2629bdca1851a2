"""The built-in table contract: typed signatures, docs, math in radians and degrees, extension."""

import math

import numpy as np
import pytest

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.lang.builtins import STANDARD_BUILTINS, Builtin, Param
from jointlang_kernel.lang.interpreter import Interpreter
from jointlang_kernel.lang.types import Type

REQUIRED = ("printf disp sin cos tan asin acos atan atan2 sind cosd tand asind acosd atand atan2d sqrt abs exp log "
            "log10 pow floor ceil round fmod min max deg2rad rad2deg zeros ones eye inv det transpose rows cols norm "
            "assert").split()


def test_every_builtin_named_in_the_language_exists_with_a_doc():
    for name in REQUIRED:
        b = STANDARD_BUILTINS[name]
        assert b.name == name and b.doc.strip() and b.doc.endswith(".")


def test_signature_text():
    assert STANDARD_BUILTINS["atan2"].signature == "double atan2(double y, double x)"
    assert STANDARD_BUILTINS["zeros"].signature == "matrix zeros(int rows, int cols)"
    assert STANDARD_BUILTINS["printf"].signature == "void printf(string format, ...)"


@pytest.mark.parametrize("expr, expected", [
    ("sin(pi / 2)", 1.0), ("cosd(60)", 0.5), ("tand(45)", 1.0), ("asind(1)", 90.0), ("acosd(0)", 90.0),
    ("atand(1)", 45.0), ("atan2d(1, -1)", 135.0), ("atan2(1, 0)", math.pi / 2), ("sqrt(16)", 4.0),
    ("abs(-2.5)", 2.5), ("exp(0)", 1.0), ("log(1)", 0.0), ("log10(1000)", 3.0), ("pow(2, 10)", 1024.0),
    ("floor(-1.5)", -2.0), ("ceil(1.2)", 2.0), ("round(2.5)", 3.0), ("round(-2.5)", -3.0), ("fmod(-7, 3)", -1.0),
    ("min(2, 3)", 2.0), ("max(2, 3)", 3.0), ("deg2rad(180)", math.pi), ("rad2deg(pi)", 180.0),
])
def test_math_builtins(expr, expected):
    r = Interpreter().execute(expr, cell=True)
    assert r.type is Type.DOUBLE
    assert r.value == pytest.approx(expected, abs=1e-12)


def test_int_arguments_reach_double_parameters_as_floats():
    seen = []
    probe = Builtin("probe", (Param("x", Type.DOUBLE), Param("n", Type.INT)), Type.VOID, "Records its arguments.",
                    lambda x, n: seen.append((x, n)))
    Interpreter({"probe": probe}).execute("probe(3, 2.9);")
    assert seen == [(3.0, 2)] and type(seen[0][0]) is float


def test_extra_builtins_with_optional_parameters_and_matrix_results():
    calls = []

    def push(joint, c, duration=1.0):
        calls.append((joint, c.tolist(), duration))

    builtins = {
        "PushJointPoly": Builtin("PushJointPoly", (Param("joint", Type.INT), Param("c", Type.MATRIX),
                                                   Param("duration", Type.DOUBLE)), Type.VOID,
                                 "Queues a velocity polynomial.", push, required=2),
        "GetAngles": Builtin("GetAngles", (), Type.MATRIX, "The joint angles.", lambda: [10, 20]),
    }
    it = Interpreter(builtins)
    it.execute("matrix c = [0; 1]; PushJointPoly(1, c); PushJointPoly(2, c, 3); c[1] = 5;")
    assert calls == [(1, [[0.0], [1.0]], 1.0), (2, [[0.0], [1.0]], 3.0)]
    r = it.execute("GetAngles()", cell=True)
    np.testing.assert_array_equal(r.value, [[10], [20]])


def test_a_builtin_error_becomes_a_located_jointlang_error():
    def fail(j):
        raise JointLangRuntimeError(f"joint {j} does not exist", hint="joints are numbered from 1")
    it = Interpreter({"Home": Builtin("Home", (Param("joint", Type.INT),), Type.VOID, "Homes a joint.", fail)})
    with pytest.raises(JointLangRuntimeError) as info:
        it.execute("int j = 9;\nHome(j);", "arm.jc")
    assert info.value.headline() == "arm.jc:2:1: error: joint 9 does not exist"
    assert info.value.hint == "joints are numbered from 1"


def test_check_lines_go_to_the_interpreters_output_not_to_sys_stdout(capsys):
    from jointlang_kernel.lang.interpreter import Interpreter

    out = []
    Interpreter(write=out.append).execute('check("a", 1.0, 1.0, 0.1); checkMatrix("m", [1 2], [1 2], 0.1);\n'
                                          'checkBetween("b", 2, 1, 3);')
    assert out == ["\u2713 a: 1.000\n", "\u2713 m: 1x2, within 0.1\n", "\u2713 b: 2.000\n"]
    assert capsys.readouterr().out == ""
