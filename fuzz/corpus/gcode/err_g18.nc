; expect: 3 G18 XY plane (G17)
G21
G18
