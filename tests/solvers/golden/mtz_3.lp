\ LinearProgram written by navopt
Minimize
 obj: x[0] + 2 x[1] + x[2] + x[3] + 2 x[4] + x[5]
Subject To
 out[0]: x[0] + x[1] = 1
 out[1]: x[2] + x[3] = 1
 out[2]: x[4] + x[5] = 1
 in[0]: x[2] + x[4] = 1
 in[1]: x[0] + x[5] = 1
 in[2]: x[1] + x[3] = 1
 r6: 2 x[3] + u[0] - u[1] <= 1
 r7: 2 x[5] - u[0] + u[1] <= 1
Bounds
 0 <= x[0] <= 1
 0 <= x[1] <= 1
 0 <= x[2] <= 1
 0 <= x[3] <= 1
 0 <= x[4] <= 1
 0 <= x[5] <= 1
 1 <= u[0] <= 2
 1 <= u[1] <= 2
General
 x[0] x[1] x[2] x[3] x[4] x[5]
End
