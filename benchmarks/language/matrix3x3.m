% 10^5 3x3 matrix products and solves
A = [4 -2 1; 3 6 -4; 2 1 8];
B = [1 2 3; 0 1 4; 5 6 0];
b = [12; -25; 32];
for k = 1:100000
  C = A * B;
  x = A^-1 * b;
end
printf("%.6f %.6f\n", C(2,2), x(1,1));
