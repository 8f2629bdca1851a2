# 10^6 iterations of scalar arithmetic
def main():
    s = 0.0
    for i in range(1000000):
        s = s + i * 0.5 - s / 1000.0
    print("%.6f" % s)


main()
