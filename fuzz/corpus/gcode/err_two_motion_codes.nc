; expect: 4 G1 second motion code
G21 G90
G0 X0 Y0
G0 G1 X1
