; expect: 4 X2 appears twice
G21 G90
G0 X0 Y0
G1 X1 X2
