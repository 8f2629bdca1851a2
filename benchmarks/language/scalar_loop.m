% 10^6 iterations of scalar arithmetic
s = 0;
for i = 0:999999
  s = s + i * 0.5 - s / 1000.0;
end
printf("%.6f\n", s);
