\ LinearProgram written by navopt
Minimize
 obj: flow[0] + 5 flow[1] + flow[2]
Subject To
 conservation[0]: flow[0] + flow[1] = 2
 conservation[1]: - flow[0] + flow[2] = 0
 conservation[2]: - flow[1] - flow[2] = -2
Bounds
 0 <= flow[0] <= 1
 0 <= flow[1] <= 1
 0 <= flow[2] <= 1
End
