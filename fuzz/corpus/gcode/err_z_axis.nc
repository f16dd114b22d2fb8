; expect: 4 Z-1 XY plane
G21 G90
G0 X0 Y0
G1 X5 Z-1
