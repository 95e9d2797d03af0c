\ LinearProgram written by navopt
Minimize
 obj: 2 flow[0] + 3 flow[1]
Subject To
 conservation[0]: flow[2] + flow[3] = 2
 conservation[1]: flow[0] - flow[2] = 0
 conservation[2]: - flow[0] + flow[4] = 0
 conservation[3]: flow[1] - flow[3] = 0
 conservation[4]: - flow[1] + flow[5] = 0
 conservation[5]: - flow[4] - flow[5] = -2
Bounds
 0 <= flow[0] <= 1
 0 <= flow[1] <= 1
 0 <= flow[2] <= 1
 0 <= flow[3] <= 1
 0 <= flow[4] <= 1
 0 <= flow[5] <= 1
End
