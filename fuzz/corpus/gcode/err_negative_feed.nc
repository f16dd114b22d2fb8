; expect: 4 F-5 positive
G21 G90
G0 X0 Y0
G1 X1 F-5
