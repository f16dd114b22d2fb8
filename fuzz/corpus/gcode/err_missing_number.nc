; expect: 4 X needs a number
G21 G90
G0 X0 Y0
G1 X Y1
