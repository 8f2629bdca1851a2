# 10^5 appends to a list that grows one element at a time
v = []
for k in range(1, 100001):
    v.append(k * 0.5)
print("%.6f" % v[99999])
