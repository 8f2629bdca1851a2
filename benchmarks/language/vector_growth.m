% 10^5 appends to a vector that grows one element at a time
v = [];
for k = 1:100000
    v(k) = k * 0.5;
end
printf("%.6f\n", v(100000));
