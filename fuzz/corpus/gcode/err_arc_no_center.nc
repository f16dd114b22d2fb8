; expect: 4 G2 needs I, J
G21 G90
G0 X0 Y0
G2 X10 Y0
