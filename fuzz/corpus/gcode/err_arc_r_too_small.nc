; expect: 4 R4 longer than the diameter
G21 G90
G0 X0 Y0
G3 X10 Y0 R4
