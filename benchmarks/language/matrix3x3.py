# 10^5 3x3 matrix products and solves
import numpy as np


def main():
    A = np.array([[4, -2, 1], [3, 6, -4], [2, 1, 8]], dtype=float)
    B = np.array([[1, 2, 3], [0, 1, 4], [5, 6, 0]], dtype=float)
    b = np.array([[12], [-25], [32]], dtype=float)
    for k in range(100000):
        C = A @ B
        x = np.linalg.inv(A) @ b
    print("%.6f %.6f" % (C[1, 1], x[0, 0]))


main()
