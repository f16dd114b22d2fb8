; expect: 3 ) without
G21 G90
G0 X0 Y0 oops)
