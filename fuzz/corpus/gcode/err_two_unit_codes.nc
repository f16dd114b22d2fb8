; expect: 2 G21 second units code
G20 G21
