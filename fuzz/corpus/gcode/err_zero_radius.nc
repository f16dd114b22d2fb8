; expect: 4 G2 positive radius
G21 G90
G0 X0 Y0
G2 X0 Y0 I0 J0
