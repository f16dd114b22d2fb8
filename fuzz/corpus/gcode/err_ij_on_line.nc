; expect: 4 I5 belong to arcs
G21 G90
G0 X0 Y0
G1 X10 Y0 I5
