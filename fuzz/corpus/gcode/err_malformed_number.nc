; expect: 4 X1.2.3 not a number
G21 G90
G0 X0 Y0
G1 X1.2.3 Y0
