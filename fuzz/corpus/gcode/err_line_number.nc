; expect: 2 N1.5 non-negative integer
N1.5 G21
