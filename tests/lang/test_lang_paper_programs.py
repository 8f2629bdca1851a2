"""The paper's programs: Examples 1-2 and the matrix work of Assignments 1-2 (robot calls aside)."""

from pathlib import Path

import numpy as np

from jointlang_kernel.lang.interpreter import Interpreter

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def run_file(name: str) -> str:
    out: list[str] = []
    Interpreter(write=out.append).execute((EXAMPLES / name).read_text(), name)
    return "".join(out)


def test_example1_solves_the_three_equations():
    lines = run_file("example1_linear_system.jc").splitlines()
    x, y, z = (float(line.split("=")[1]) for line in lines)
    assert np.allclose([3 * x - 4 * y + z, 2 * x + 3 * z, 5 * y - 3 * z], [7, 4, -7], atol=1e-5)


def test_example2_recursive_factorial():
    assert run_file("example2_factorial.jc") == "The factorial of 5.000000 is 120.000000\n"


ASSIGNMENT1 = """
// cubic position polynomial from 4 constraints, then its velocity polynomial
matrix trajectory(double theta0, double thetaf, double tf) {
    matrix A = [1 0 0 0;
                1 tf tf^2 tf^3;
                0 1 0 0;
                0 1 2*tf 3*tf^2];
    matrix b = [theta0; thetaf; 0; 0];
    matrix c = A^-1 * b;
    matrix v = [c[2,1]; 2*c[3,1]; 3*c[4,1]; 0];
    return v;
}
matrix v1 = trajectory(0, 90, 3);
matrix v2 = trajectory(180, 0, 3);
"""


def test_assignment1_velocity_polynomials():
    it = Interpreter()
    it.execute(ASSIGNMENT1, "assignment1.jc")
    values = {v.name: v.value for v in it.variables()}
    # theta(t) = 30 t^2 - 20/3 t^3 for 0 -> 90 in 3 s; velocity 60 t - 20 t^2
    np.testing.assert_allclose(values["v1"], [[0], [60], [-20], [0]], atol=1e-9)
    np.testing.assert_allclose(values["v2"], [[0], [-120], [40], [0]], atol=1e-9)


ASSIGNMENT2 = """
double a1 = 35;
double a2 = 35;
double theta2(double x, double y) {
    return 180 - acosd((a1*a1 + a2*a2 - x*x - y*y) / (2*a1*a2));
}
double theta1(double x, double y) {
    return -acosd((a1*a1 - a2*a2 + x*x + y*y) / (2*a1*sqrt(x*x + y*y))) + atan2d(y, x);
}
void main() {
    double t1 = theta1(40, 40);
    double t2 = theta2(40, 40);
    double hx = a1*cosd(t1) + a2*cosd(t1 + t2);
    double hy = a1*sind(t1) + a2*sind(t1 + t2);
    printf("%.6f %.6f\\n", hx, hy);
}
"""


def test_assignment2_inverse_kinematics_reaches_the_point():
    out: list[str] = []
    Interpreter(write=out.append).execute(ASSIGNMENT2, "assignment2.jc")
    hx, hy = map(float, "".join(out).split())
    assert abs(hx - 40) < 1e-6 and abs(hy - 40) < 1e-6
