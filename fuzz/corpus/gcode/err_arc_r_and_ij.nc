; expect: 4 R5 either R or I/J
G21 G90
G0 X0 Y0
G2 X10 Y0 I5 R5
