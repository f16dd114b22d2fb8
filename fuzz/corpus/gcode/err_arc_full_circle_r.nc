; expect: 4 R4 full circle
G21 G90
G0 X0 Y0
G3 X0 Y0 R4
